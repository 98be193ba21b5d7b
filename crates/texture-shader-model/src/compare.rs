//! Per-pixel verdicts. The fast path compares the result with the ideal reference; a pixel that
//! misses it is re-checked against every outcome the spec allows there (the CTS approach:
//! gluTextureTestUtil computeTextureLookupDiff). `compare` sees two images, a tolerance and a
//! callback for candidates, nothing else.

use rayon::prelude::*;

use crate::Expect;

/// The colour tolerance, in 8-bit steps, around the reference or around a candidate range.
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    /// The steps either way.
    pub lsb: u8,
    /// Why the steps are allowed.
    pub reason: &'static str,
}

/// Float -> UNORM8 may give either of the two nearest codes (Vulkan "Conversion from
/// Floating-Point to Normalized Fixed-Point": "should" round to nearest, not "must").
pub const OUTPUT_ROUNDING: Tolerance = Tolerance {
    lsb: crate::freedoms::OUTPUT_STEPS,
    reason: "float->UNORM8 output conversion may round either way (Vulkan fundamentals, \
             Conversion from Floating-Point to Normalized Fixed-Point)",
};

/// A comparison's figures and its error mask.
#[derive(Clone, Debug, Default)]
pub struct Comparison {
    /// The image width.
    pub width: u32,
    /// The image height.
    pub height: u32,
    /// Largest |result - reference| over all channels, in 8-bit steps.
    pub max_error: u8,
    /// The mean of every pixel's largest channel error, in 8-bit steps.
    pub mean_error: f64,
    /// Pixels that match no allowed outcome.
    pub failed: usize,
    /// Pixels outside the fast-path tolerance that an allowed outcome accepts.
    pub candidate_accepted: usize,
    /// Of those, pixels whose outcome is unconstrained (a seamless cube corner).
    pub any_accepted: usize,
    /// RGBA8: green = matches the reference, yellow = accepted through a candidate,
    /// blue = unconstrained, red = fails.
    pub mask: Vec<u8>,
    /// Where the first failing pixel is, for the report.
    pub first_failure: Option<(u32, u32)>,
}

impl Comparison {
    /// Whether every pixel matched an allowed outcome.
    pub fn passed(&self) -> bool {
        self.failed == 0
    }

    /// The failing pixel with the most failing neighbours (3 x 3, then 5 x 5): away from a
    /// silhouette, where a failure does not hang on which side of an edge a pixel falls, so a
    /// crop around it (`conform --reduce`) keeps failing. `None` when nothing failed.
    pub fn deepest_failure(&self) -> Option<(u32, u32)> {
        let (w, h) = (self.width as i64, self.height as i64);
        let fails = |x: i64, y: i64| {
            (0..w).contains(&x)
                && (0..h).contains(&y)
                && self.mask[((y * w + x) * 4) as usize..][..4] == FAIL_COLOUR
        };
        let mut best: Option<((u32, u32), usize)> = None;
        for y in 0..h {
            for x in 0..w {
                if !fails(x, y) {
                    continue;
                }
                let count = |r: i64| {
                    (-r..=r)
                        .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
                        .filter(|&(dx, dy)| fails(x + dx, y + dy))
                        .count()
                };
                // The 3 x 3 count first (n5 <= 25 < 32), the 5 x 5 one to break ties.
                let around = 32 * count(1) + count(2);
                if best.is_none_or(|(_, n)| around > n) {
                    best = Some(((x as u32, y as u32), around));
                }
            }
        }
        best.map(|(at, _)| at)
    }
}

/// The error mask's colour for a pixel that matches no allowed outcome.
const FAIL_COLOUR: [u8; 4] = [255, 0, 0, 255];

/// Compares `result` with `reference` (both RGBA8, `width` x `height`). Pixels off by more than
/// `tol` go to `candidates(x, y)` and pass when some outcome contains them, within `tol`.
///
/// Two rows a task on rayon: a pixel's candidates are independent of every other pixel's, and
/// the model's work for a 2 x 2 quad is shared by its four pixels, which one band then holds.
/// A failing frame sends most pixels to `candidates`, and a run of one case (a planted bug,
/// `--reduce`) has no other case beside it to fill the second core.
pub fn compare(
    result: &[u8],
    reference: &[u8],
    width: u32,
    height: u32,
    tol: Tolerance,
    candidates: impl Fn(u32, u32) -> Vec<Expect> + Sync,
) -> Comparison {
    assert_eq!(result.len(), reference.len(), "images of different sizes");
    assert_eq!(
        result.len(),
        (width * height * 4) as usize,
        "image size does not match"
    );
    let row_bytes = (width * 4) as usize;
    let mut mask = vec![0; result.len()];
    let totals = mask
        .par_chunks_mut((2 * row_bytes).max(1))
        .enumerate()
        .map(|(band, mask)| {
            let mut t = Totals::default();
            for (i, mask_row) in mask.chunks_mut(row_bytes).enumerate() {
                let y = (2 * band + i) as u32;
                for x in 0..width {
                    let at = ((y * width + x) * 4) as usize;
                    let colour = t.pixel(
                        (x, y),
                        &result[at..at + 4],
                        &reference[at..at + 4],
                        tol,
                        &candidates,
                    );
                    mask_row[(x * 4) as usize..][..4].copy_from_slice(&colour);
                }
            }
            t
        })
        .reduce(Totals::default, Totals::merge);
    Comparison {
        width,
        height,
        max_error: totals.max_error,
        mean_error: totals.sum as f64 / f64::from(width * height).max(1.0),
        failed: totals.failed,
        candidate_accepted: totals.candidate_accepted,
        any_accepted: totals.any_accepted,
        mask,
        first_failure: totals.first_failure,
    }
}

/// A band's share of a comparison's figures.
#[derive(Default)]
struct Totals {
    max_error: u8,
    sum: u64,
    failed: usize,
    candidate_accepted: usize,
    any_accepted: usize,
    first_failure: Option<(u32, u32)>,
}

impl Totals {
    /// One pixel's verdict, counted; returns its mask colour.
    fn pixel(
        &mut self,
        (x, y): (u32, u32),
        res: &[u8],
        reference: &[u8],
        tol: Tolerance,
        candidates: impl Fn(u32, u32) -> Vec<Expect>,
    ) -> [u8; 4] {
        let err = (0..4)
            .map(|c| res[c].abs_diff(reference[c]))
            .max()
            .unwrap_or(0);
        self.max_error = self.max_error.max(err);
        self.sum += u64::from(err);
        if err <= tol.lsb {
            return [0, 255, 0, 255];
        }
        let res4 = [res[0], res[1], res[2], res[3]];
        match candidates(x, y).iter().find(|e| e.accepts(res4, tol.lsb)) {
            Some(Expect::Any) => {
                self.candidate_accepted += 1;
                self.any_accepted += 1;
                [0, 0, 255, 255]
            }
            Some(_) => {
                self.candidate_accepted += 1;
                [255, 255, 0, 255]
            }
            None => {
                self.failed += 1;
                self.first_failure.get_or_insert((x, y));
                FAIL_COLOUR
            }
        }
    }

    /// The figures of two bands; the first failure is the earlier in row order.
    fn merge(self, other: Self) -> Self {
        let first_failure = match (self.first_failure, other.first_failure) {
            (Some(a), Some(b)) => Some(if (a.1, a.0) <= (b.1, b.0) { a } else { b }),
            (a, b) => a.or(b),
        };
        Totals {
            max_error: self.max_error.max(other.max_error),
            sum: self.sum + other.sum,
            failed: self.failed + other.failed,
            candidate_accepted: self.candidate_accepted + other.candidate_accepted,
            any_accepted: self.any_accepted + other.any_accepted,
            first_failure,
        }
    }
}

//! Per-pixel verdicts. The fast path compares the result with the ideal reference; a pixel that
//! misses it is re-checked against every outcome the spec allows there (the CTS approach:
//! gluTextureTestUtil computeTextureLookupDiff). `compare` sees two images, a tolerance and a
//! callback for candidates, nothing else.

use crate::model::Expect;

/// The colour tolerance, in 8-bit steps, around the reference or around a candidate range.
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    pub lsb: u8,
    pub reason: &'static str,
}

/// Float -> UNORM8 may give either of the two nearest codes (Vulkan "Conversion from
/// Floating-Point to Normalized Fixed-Point": "should" round to nearest, not "must").
pub const OUTPUT_ROUNDING: Tolerance = Tolerance {
    lsb: 1,
    reason: "float->UNORM8 output conversion may round either way (Vulkan fundamentals, \
             Conversion from Floating-Point to Normalized Fixed-Point)",
};

#[derive(Clone, Debug, Default)]
pub struct Comparison {
    pub width: u32,
    pub height: u32,
    /// Largest |result - reference| over all channels, in 8-bit steps.
    pub max_error: u8,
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
pub fn compare(
    result: &[u8],
    reference: &[u8],
    width: u32,
    height: u32,
    tol: Tolerance,
    mut candidates: impl FnMut(u32, u32) -> Vec<Expect>,
) -> Comparison {
    assert_eq!(result.len(), reference.len(), "images of different sizes");
    assert_eq!(
        result.len(),
        (width * height * 4) as usize,
        "image size does not match"
    );
    let mut out = Comparison {
        width,
        height,
        mask: vec![0; result.len()],
        ..Default::default()
    };
    let mut sum = 0u64;
    for y in 0..height {
        for x in 0..width {
            let at = ((y * width + x) * 4) as usize;
            let (res, reference) = (&result[at..at + 4], &reference[at..at + 4]);
            let err = (0..4)
                .map(|c| res[c].abs_diff(reference[c]))
                .max()
                .unwrap_or(0);
            out.max_error = out.max_error.max(err);
            sum += u64::from(err);
            let colour: [u8; 4] = if err <= tol.lsb {
                [0, 255, 0, 255]
            } else {
                let outcomes = candidates(x, y);
                let res4 = [res[0], res[1], res[2], res[3]];
                let accepted = outcomes.iter().find(|e| e.accepts(res4, tol.lsb));
                match accepted {
                    Some(Expect::Any) => {
                        out.candidate_accepted += 1;
                        out.any_accepted += 1;
                        [0, 0, 255, 255]
                    }
                    Some(_) => {
                        out.candidate_accepted += 1;
                        [255, 255, 0, 255]
                    }
                    None => {
                        out.failed += 1;
                        out.first_failure.get_or_insert((x, y));
                        FAIL_COLOUR
                    }
                }
            };
            out.mask[at..at + 4].copy_from_slice(&colour);
        }
    }
    out.mean_error = sum as f64 / f64::from(width * height).max(1.0);
    out
}

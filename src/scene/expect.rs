//! A ported test's own oracle: the colours it expects where, a scene file's `[[expect]]`
//! tables, checked against the GPU's frame in addition to the model.

use anyhow::{ensure, Result};
use serde::{Deserialize, Serialize};

/// `[[expect]] at = [x, y]` (a pixel) or `[x, y, w, h]` (a rectangle), `rgba = [...]`,
/// `tolerance = N` 8-bit steps per channel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expectation {
    pub at: Vec<u32>,
    pub rgba: [u8; 4],
    #[serde(default)]
    pub tolerance: u8,
}

/// What a frame showed against one expectation: the pixel furthest from the wanted colour,
/// its colour and distance (largest channel difference).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExpectOutcome {
    pub at: Vec<u32>,
    pub wanted: [u8; 4],
    pub tolerance: u8,
    pub worst_pixel: [u32; 2],
    pub measured: [u8; 4],
    pub difference: u8,
    pub passed: bool,
    /// Pixels that miss the wanted colour where the spec allows both the frame's colour and
    /// the wanted one (a NEAREST texel boundary, a conversion step): the ported test's oracle
    /// picked one of the outcomes the spec leaves open, so they do not fail the case.
    #[serde(default)]
    pub open: usize,
}

impl Expectation {
    /// (x, y, w, h) of the region.
    fn rect(&self) -> [u32; 4] {
        match self.at[..] {
            [x, y] => [x, y, 1, 1],
            [x, y, w, h] => [x, y, w, h],
            _ => [0, 0, 0, 0],
        }
    }

    /// The region inside a `width` x `height` image and of two or four numbers.
    pub fn validate(&self, i: usize, width: u32, height: u32) -> Result<()> {
        ensure!(
            matches!(self.at.len(), 2 | 4),
            "expect[{i}].at = {:?}: give [x, y] for a pixel or [x, y, w, h] for a rectangle",
            self.at
        );
        let [x, y, w, h] = self.rect();
        ensure!(
            w > 0 && h > 0,
            "expect[{i}].at = {:?}: the rectangle is empty",
            self.at
        );
        ensure!(
            u64::from(x) + u64::from(w) <= u64::from(width)
                && u64::from(y) + u64::from(h) <= u64::from(height),
            "expect[{i}].at = {:?} reaches outside the {width}x{height} image",
            self.at
        );
        Ok(())
    }

    /// The expectation against an RGBA8 frame `width` pixels wide, without the model.
    pub fn check(&self, rgba: &[u8], width: u32) -> ExpectOutcome {
        self.check_with(rgba, width, |_, _, _, _| false)
    }

    /// The expectation against an RGBA8 frame, a pixel that misses it excused where
    /// `allowed(x, y, colour, tolerance)` holds for the frame's colour (tolerance 0) and for
    /// the wanted one (the expectation's): the spec leaves both open there.
    pub fn check_with(
        &self,
        rgba: &[u8],
        width: u32,
        allowed: impl Fn(u32, u32, [u8; 4], u8) -> bool,
    ) -> ExpectOutcome {
        let [x0, y0, w, h] = self.rect();
        let mut worst = ([x0, y0], [0u8; 4], 0u8);
        let (mut failing, mut open) = (0, 0);
        for y in y0..y0 + h {
            for x in x0..x0 + w {
                let at = (y as usize * width as usize + x as usize) * 4;
                let px: [u8; 4] = [rgba[at], rgba[at + 1], rgba[at + 2], rgba[at + 3]];
                let d = (0..4)
                    .map(|c| px[c].abs_diff(self.rgba[c]))
                    .max()
                    .unwrap_or(0);
                if d > self.tolerance {
                    if allowed(x, y, px, 0) && allowed(x, y, self.rgba, self.tolerance) {
                        open += 1;
                    } else {
                        failing += 1;
                    }
                }
                if d > worst.2 || (x, y) == (x0, y0) {
                    worst = ([x, y], px, d.max(worst.2));
                }
            }
        }
        ExpectOutcome {
            at: self.at.clone(),
            wanted: self.rgba,
            tolerance: self.tolerance,
            worst_pixel: worst.0,
            measured: worst.1,
            difference: worst.2,
            passed: failing == 0,
            open,
        }
    }
}

impl std::fmt::Display for ExpectOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "expect {:?}: measured {:?} at {:?}, wanted {:?} +- {} ({})",
            self.at,
            self.measured,
            self.worst_pixel,
            self.wanted,
            self.tolerance,
            match (self.passed, self.open) {
                (false, _) => "FAILS".to_string(),
                (true, 0) => "ok".to_string(),
                (true, n) => format!("ok: {n} pixels miss it where the spec allows both"),
            }
        )
    }
}

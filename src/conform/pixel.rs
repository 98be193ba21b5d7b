//! A failing scene case's pixel as `pixel.json`: the stage program's inputs there, the exact
//! stage values, the colours a conformant implementation may return (the model's candidates)
//! and the colour the device returned; log.txt quotes it.

use std::path::Path;

use anyhow::{Context as _, Result};
use serde::Serialize;

use model::{Expect, ModelFrame, StageValues};

#[derive(Serialize)]
struct PixelRecord {
    pixel: (u32, u32),
    /// The device's RGBA8 colour there.
    device: [u8; 4],
    /// The model's reference colour there (RGBA8).
    reference: [u8; 4],
    /// The interpolated (s, t, r, q) of texture stages 0-3 at the pixel centre, of the
    /// fragment the model keeps there (none where only the background is possible).
    inputs: Option<[[f64; 4]; 4]>,
    /// The f64 truth of every stage value there: texel, n, N', E, R, face, colour.
    truth: Option<StageValues>,
    /// Every colour range the verifier accepts there (0..1 per channel), before the output
    /// rounding of one step.
    allowed: Vec<Expect>,
}

/// Writes `dir/pixel.json` for pixel (x, y) of a failing frame.
pub fn write_pixel(dir: &Path, model: &ModelFrame, rgba: &[u8], (x, y): (u32, u32)) -> Result<()> {
    let i = ((y * model.width + x) * 4) as usize;
    let take = |img: &[u8]| -> [u8; 4] { img[i..i + 4].try_into().unwrap_or_default() };
    let record = PixelRecord {
        pixel: (x, y),
        device: take(rgba),
        reference: take(&model.reference),
        inputs: model.nominal_coordinates(x, y),
        truth: model.truth_at(x, y),
        allowed: model.candidates(x, y),
    };
    let path = dir.join("pixel.json");
    let json = serde_json::to_string_pretty(&record).context("pixel record as JSON")?;
    std::fs::write(&path, json + "\n").with_context(|| format!("write {}", path.display()))
}

//! Result files: PNG images and the failure artefacts of a case.

use std::path::Path;

use anyhow::{Context as _, Result};

/// Writes an RGBA8 image as PNG.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
    }
    image::save_buffer(path, rgba, width, height, image::ExtendedColorType::Rgba8)
        .with_context(|| format!("write {}", path.display()))
}

/// result.png, reference.png and error-mask.png of a failing case, in `dir`.
pub fn write_failure_artefacts(
    dir: &Path,
    frame: &crate::render::Frame,
    reference: &[u8],
    comparison: &crate::compare::Comparison,
) -> Result<()> {
    let (w, h) = (frame.width, frame.height);
    write_png(&dir.join("result.png"), w, h, &frame.rgba)?;
    write_png(&dir.join("reference.png"), w, h, reference)?;
    write_png(&dir.join("error-mask.png"), w, h, &comparison.mask)
}

/// A mask of two RGBA8 images: white where any channel differs, black elsewhere, opaque.
pub fn difference_mask(a: &[u8], b: &[u8]) -> Vec<u8> {
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .flat_map(|(p, q)| {
            let v = if p == q { 0 } else { 255 };
            [v, v, v, 255]
        })
        .collect()
}

/// Writes the probe attachments of a frame as OpenEXR (RGBA32F), one file per stage, named
/// after `model::bounds::STAGES` (operand, dots, eye, lookup), into `dir`.
pub fn write_probes(dir: &Path, frame: &crate::render::Frame) -> Result<Vec<std::path::PathBuf>> {
    let probes = frame
        .probes
        .as_ref()
        .context("the frame was drawn without probes")?;
    std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
    let mut written = Vec::new();
    for (name, probe) in model::bounds::STAGES.iter().zip(probes) {
        let data: Vec<f32> = probe.iter().flatten().copied().collect();
        let shown = false_colour(&data);
        let img = image::Rgba32FImage::from_raw(frame.width, frame.height, data)
            .context("probe size does not match the frame")?;
        let path = dir.join(format!("{name}.exr"));
        img.save(&path)
            .with_context(|| format!("write {}", path.display()))?;
        written.push(path);
        let png = dir.join(format!("{name}-false-colour.png"));
        write_png(&png, frame.width, frame.height, &shown)?;
    }
    Ok(written)
}

/// A probe's values as an image a browser shows (index.html): each of x, y, z mapped from
/// [-1, 1] to [0, 255] (directions, normals and coordinates in texels' range land inside it),
/// a NaN or Inf magenta, alpha opaque.
fn false_colour(data: &[f32]) -> Vec<u8> {
    data.chunks_exact(4)
        .flat_map(|p| {
            if p[..3].iter().any(|v| !v.is_finite()) {
                return [255, 0, 255, 255];
            }
            let c = |v: f32| ((v.clamp(-1.0, 1.0) * 0.5 + 0.5) * 255.0).round() as u8;
            [c(p[0]), c(p[1]), c(p[2]), 255]
        })
        .collect()
}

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
pub fn write_failure_artefacts(dir: &Path, outcome: &crate::CaseOutcome) -> Result<()> {
    let (w, h) = (outcome.frame.width, outcome.frame.height);
    write_png(&dir.join("result.png"), w, h, &outcome.frame.rgba)?;
    write_png(&dir.join("reference.png"), w, h, &outcome.reference)?;
    write_png(&dir.join("error-mask.png"), w, h, &outcome.comparison.mask)
}

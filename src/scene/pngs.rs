//! The user's PNG textures read into the model's texture types: the only place the image codec
//! meets a texture (the model crate takes texels, not files).

use std::path::Path;

use anyhow::{bail, ensure, Context as _, Result};
use glam::DVec3;
use model::texture::{self, CubeMap, HeightField, TexelFormat, Texture2d, FACE_NAMES};

/// Reads a PNG as RGBA8, with an error that names the file and what is wrong with it.
pub fn load_png_rgba8(path: &Path) -> Result<image::RgbaImage> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    decode_png_rgba8(&bytes, &path.display().to_string())
}

/// A square PNG as RGBA8 and its side; `what` names the texture in the error of one that is
/// not square (the height, normal and cube maps are periodic or faces, so square by definition).
fn load_square_png(path: &Path, what: &str) -> Result<(u32, image::RgbaImage)> {
    let img = load_png_rgba8(path)?;
    let (w, h) = img.dimensions();
    ensure!(w == h, "{what} {}: {w}x{h} is not square", path.display());
    Ok((w, img))
}

/// Decodes PNG bytes as RGBA8; `name` names the source in errors. Images over 4096 x 4096 are
/// refused before decoding (the texture cap of scene files).
pub fn decode_png_rgba8(bytes: &[u8], name: &str) -> Result<image::RgbaImage> {
    let format = image::guess_format(bytes).ok();
    ensure!(
        format == Some(image::ImageFormat::Png),
        "{name} is not a PNG file (only PNG textures are supported)"
    );
    let mut reader =
        image::ImageReader::with_format(std::io::Cursor::new(bytes), image::ImageFormat::Png);
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(4096);
    limits.max_image_height = Some(4096);
    reader.limits(limits);
    let img = reader.decode().with_context(|| {
        format!("{name} is not a valid PNG (truncated, corrupt, or larger than 4096 x 4096)")
    })?;
    Ok(img.to_rgba8())
}

/// A square grey PNG (red channel / 255) as heights.
pub fn height_field(path: &Path) -> Result<HeightField> {
    let (w, img) = load_square_png(path, "height map")?;
    Ok(HeightField::from_rgba8(w, img.as_raw()))
}

/// Unit normals from a square RGB8 normal-map PNG, with the map's side.
pub fn normals(path: &Path) -> Result<(u32, Vec<DVec3>)> {
    let (w, img) = load_square_png(path, "normal map")?;
    let name = path.display().to_string();
    Ok((w, texture::normals_from_rgba8(img.as_raw(), &name)?))
}

/// A DSDT PNG (D3D bias) as the DSDT, (ds, dt, 1) and MAG maps.
pub fn dsdt(path: &Path) -> Result<(Texture2d, Texture2d, Texture2d)> {
    let img = load_png_rgba8(path)?;
    let (w, h) = img.dimensions();
    Ok(texture::dsdt_from_rgba8(w, h, img.as_raw()))
}

/// A 2D environment map PNG as RGBA8.
pub fn env_map(path: &Path) -> Result<Texture2d> {
    let img = load_png_rgba8(path)?;
    let (width, height) = img.dimensions();
    Ok(Texture2d {
        width,
        height,
        format: TexelFormat::Rgba8Unorm,
        bytes: img.into_raw(),
    })
}

/// Six PNG files named by `pattern` with `{face}` replaced by px, nx, py, ny, pz, nz.
pub fn cube_map(pattern: &str) -> Result<CubeMap> {
    ensure!(
        pattern.contains("{face}"),
        "cube-map pattern {pattern:?} needs a {{face}} placeholder (px nx py ny pz nz)"
    );
    let mut faces: Vec<Vec<u8>> = Vec::new();
    let mut size = None;
    for name in FACE_NAMES {
        let path = pattern.replace("{face}", name);
        let (w, img) = load_square_png(Path::new(&path), "cube face")?;
        match size {
            None => size = Some(w),
            Some(s) if s != w => {
                bail!("cube face {path} is {w}x{w} but the +X face is {s}x{s}; all six must match")
            }
            Some(_) => {}
        }
        faces.push(img.into_raw());
    }
    let size = size.context("internal: six cube faces were read")?;
    let faces: [Vec<u8>; 6] = faces
        .try_into()
        .map_err(|_| anyhow::anyhow!("internal: six cube faces"))?;
    Ok(CubeMap { size, faces })
}

//! Textures written into a scene file as values (`[textures.normal]`, `.dsdt`, `.env`,
//! `.cube`): exact tiny textures for ported cases, where a PNG would hide the values.

use anyhow::{ensure, Result};
use glam::DVec3;
use serde::{Deserialize, Serialize};

use model::texture::{CubeMap, NormalFormat, TexelFormat, Texture2d};

/// The largest side of an inline texture: they are for exact values, not pictures.
pub const MAX_INLINE: u32 = 256;

/// `size = [w, h]`, `texels` row by row from the top-left: unit vectors `[x, y, z]`, or
/// signed HILO pairs `[hi, lo]` (z = sqrt(1 - hi^2 - lo^2)); encoded in the scene's
/// normal format.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InlineNormal {
    pub size: [u32; 2],
    pub texels: Vec<Vec<f64>>,
}

/// `size = [w, h]`, `texels` of `[ds, dt]` or `[ds, dt, mag]` (ds, dt in [-1, 1], mag in
/// [0, 1], 1 when left out), stored as DSDT8 and MAG8.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InlineDsdt {
    pub size: [u32; 2],
    pub texels: Vec<Vec<f64>>,
}

/// `size = [w, h]`, `texels` of RGBA8 `[r, g, b, a]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InlineRgba {
    pub size: [u32; 2],
    pub texels: Vec<[u8; 4]>,
}

/// `size = n`, `faces` = six lists of n x n RGBA8 texels in the order px nx py ny pz nz.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InlineCube {
    pub size: u32,
    pub faces: Vec<Vec<[u8; 4]>>,
}

fn check_size(what: &str, [w, h]: [u32; 2], texels: usize) -> Result<()> {
    ensure!(
        (1..=MAX_INLINE).contains(&w) && (1..=MAX_INLINE).contains(&h),
        "textures.{what}.size = [{w}, {h}]: each side must be in [1, {MAX_INLINE}]"
    );
    ensure!(
        texels == (w * h) as usize,
        "textures.{what}: {texels} texels for size [{w}, {h}], which needs {}",
        w * h
    );
    Ok(())
}

impl InlineNormal {
    pub fn validate(&self) -> Result<()> {
        check_size("normal", self.size, self.texels.len())?;
        for (i, t) in self.texels.iter().enumerate() {
            ensure!(
                matches!(t.len(), 2 | 3) && t.iter().all(|v| v.is_finite()),
                "textures.normal.texels[{i}] = {t:?}: give [x, y, z] or a HILO pair [hi, lo] of finite numbers"
            );
            ensure!(
                self.vector(t).length() > 0.5,
                "textures.normal.texels[{i}] = {t:?} is not a unit vector"
            );
        }
        Ok(())
    }

    fn vector(&self, t: &[f64]) -> DVec3 {
        match t {
            [x, y, z] => DVec3::new(*x, *y, *z),
            [hi, lo] => DVec3::new(*hi, *lo, (1.0 - hi * hi - lo * lo).max(0.0).sqrt()),
            _ => DVec3::ZERO,
        }
    }

    /// The texels encoded for `format` (RGB8 rounds (n + 1) 127.5, HILO n 32767 ...).
    pub fn texture(&self, format: NormalFormat) -> Texture2d {
        let normals: Vec<DVec3> = self.texels.iter().map(|t| self.vector(t)).collect();
        format.encode_rect(self.size[0], self.size[1], &normals)
    }
}

impl InlineDsdt {
    pub fn validate(&self) -> Result<()> {
        check_size("dsdt", self.size, self.texels.len())?;
        for (i, t) in self.texels.iter().enumerate() {
            let in_range = match t[..] {
                [ds, dt] => ds.abs() <= 1.0 && dt.abs() <= 1.0,
                [ds, dt, mag] => ds.abs() <= 1.0 && dt.abs() <= 1.0 && (0.0..=1.0).contains(&mag),
                _ => false,
            };
            ensure!(
                in_range,
                "textures.dsdt.texels[{i}] = {t:?}: give [ds, dt] or [ds, dt, mag] with ds, dt in [-1, 1] and mag in [0, 1]"
            );
        }
        Ok(())
    }

    /// The DSDT8 map, its (ds, dt, 1) form for DOT_PRODUCT_TEXTURE_2D, and the MAG8 map.
    pub fn textures(&self) -> (Texture2d, Texture2d, Texture2d) {
        let snorm = |v: f64| ((v * 127.0).round().clamp(-127.0, 127.0) as i8) as u8;
        let unorm = |v: f64| (v * 255.0).round().clamp(0.0, 255.0) as u8;
        let tex = |format, bytes| Texture2d {
            width: self.size[0],
            height: self.size[1],
            format,
            bytes,
        };
        let dsdt = self
            .texels
            .iter()
            .flat_map(|t| [snorm(t[0]), snorm(t[1])])
            .collect();
        let one = self
            .texels
            .iter()
            .flat_map(|t| [snorm(t[0]), snorm(t[1]), 127, 127])
            .collect();
        let mag = self
            .texels
            .iter()
            .map(|t| unorm(t.get(2).copied().unwrap_or(1.0)))
            .collect();
        (
            tex(TexelFormat::Rg8Snorm, dsdt),
            tex(TexelFormat::Rgba8Snorm, one),
            tex(TexelFormat::R8Unorm, mag),
        )
    }
}

impl InlineRgba {
    pub fn validate(&self) -> Result<()> {
        check_size("env", self.size, self.texels.len())
    }

    pub fn texture(&self) -> Texture2d {
        Texture2d {
            width: self.size[0],
            height: self.size[1],
            format: TexelFormat::Rgba8Unorm,
            bytes: self.texels.concat(),
        }
    }
}

impl InlineCube {
    pub fn validate(&self) -> Result<()> {
        ensure!(
            self.faces.len() == 6,
            "textures.cube.faces: {} faces, a cube has 6 (px nx py ny pz nz)",
            self.faces.len()
        );
        for face in &self.faces {
            check_size("cube", [self.size, self.size], face.len())?;
        }
        Ok(())
    }

    pub fn cube(&self) -> CubeMap {
        CubeMap {
            size: self.size,
            faces: std::array::from_fn(|f| self.faces[f].concat()),
        }
    }
}

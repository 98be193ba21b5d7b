//! Where each stage's texture comes from: the user's PNG files or inline values, or the
//! procedural height field, normals, DSDT and cube map built from the scene's parameters.

use std::path::PathBuf;

use anyhow::{Context as _, Result};
use glam::DVec3;
use serde::{Deserialize, Serialize};

use model::texture::{self, CubeMap, HeightField, Texture2d};

use super::{inline, pngs, Scene};

impl Scene {
    /// The height field: the user's PNG, or the procedural one.
    pub fn height_field(&self) -> Result<HeightField> {
        match &self.textures.height_map {
            Some(path) => pngs::height_field(path),
            None => Ok(HeightField::procedural(self.normal_map_size, self.seed)),
        }
    }

    /// Unit normals with their grid size: the user's normal map, or the height field's.
    fn normals(&self) -> Result<(u32, Vec<DVec3>)> {
        anyhow::ensure!(
            self.textures.normal.is_none(),
            "textures.normal is the reflect program's normal map; the offset techniques read \
             textures.dsdt (or dsdt_map)"
        );
        match &self.textures.normal_map {
            Some(path) => pngs::normals(path),
            None => {
                let h = self.height_field()?;
                Ok((h.size, h.normals(self.bump.factor())))
            }
        }
    }

    pub fn normal_map(&self) -> Result<Texture2d> {
        if let Some(inline) = &self.textures.normal {
            return Ok(inline.texture(self.normal_format));
        }
        let (size, normals) = self.normals()?;
        Ok(self.normal_format.encode(size, &normals))
    }

    /// Stage 0 of the offset techniques: DSDT (ds, dt), and the MAG map beside it.
    pub fn dsdt_and_mag_maps(&self) -> Result<(Texture2d, Texture2d)> {
        if let Some(inline) = &self.textures.dsdt {
            let (dsdt, _, mag) = inline.textures();
            return Ok((dsdt, mag));
        }
        if let Some(path) = &self.textures.dsdt_map {
            let (dsdt, _, mag) = pngs::dsdt(path)?;
            return Ok((dsdt, mag));
        }
        let (size, normals) = self.normals()?;
        Ok((
            texture::dsdt_map(size, &normals),
            texture::mag_map(&self.height_field()?),
        ))
    }

    /// Stage 0 of DOT_PRODUCT_TEXTURE_2D: (ds, dt, 1).
    pub fn dsdt_one_map(&self) -> Result<Texture2d> {
        if let Some(inline) = &self.textures.dsdt {
            return Ok(inline.textures().1);
        }
        if let Some(path) = &self.textures.dsdt_map {
            return Ok(pngs::dsdt(path)?.1);
        }
        let (size, normals) = self.normals()?;
        Ok(texture::dsdt_one_map(size, &normals))
    }

    pub fn cube_map(&self) -> Result<CubeMap> {
        if let Some(inline) = &self.textures.cube {
            return Ok(inline.cube());
        }
        match &self.textures.cube_faces {
            Some(pattern) => pngs::cube_map(pattern),
            None => Ok(CubeMap::procedural(self.cube_size)),
        }
    }

    /// The 2D environment map: the user's PNG, or a sphere map baked from `cube`.
    pub fn env_map(&self, cube: Option<&CubeMap>) -> Result<Texture2d> {
        if let Some(inline) = &self.textures.env {
            return Ok(inline.texture());
        }
        match &self.textures.env_map {
            Some(path) => pngs::env_map(path),
            None => {
                let cube = cube.context("internal: the sphere-map bake needs the cube map")?;
                Ok(texture::sphere_map(cube, self.env_map_size))
            }
        }
    }
}

/// A user's own textures in place of the procedural ones (PNG files; relative paths are taken
/// from the scene file's folder).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextureSources {
    /// A grey height map (red channel / 255); the normal, DSDT and MAG maps are made from it.
    pub height_map: Option<PathBuf>,
    /// An RGB8 normal map, n = 2c/255 - 1 (EXPAND_NORMAL), re-encoded for `normal_format`.
    pub normal_map: Option<PathBuf>,
    /// Six cube faces: a path with `{face}` standing for px nx py ny pz nz.
    pub cube_faces: Option<String>,
    /// The 2D environment map of the offset techniques.
    pub env_map: Option<PathBuf>,
    /// A DSDT map with the D3D bias: ds = (R - 128)/127, dt = (G - 128)/127, mag = B/255.
    pub dsdt_map: Option<PathBuf>,
    /// Inline textures (`[textures.normal]` ...), written as values: src/scene/inline.rs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normal: Option<inline::InlineNormal>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dsdt: Option<inline::InlineDsdt>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub env: Option<inline::InlineRgba>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cube: Option<inline::InlineCube>,
}

impl TextureSources {
    /// Each inline texture valid, and never beside a PNG of the same texture.
    pub fn validate(&self) -> Result<()> {
        let pairs = [
            (
                self.normal.is_some(),
                self.normal_map.is_some(),
                "normal",
                "normal_map",
            ),
            (
                self.normal.is_some(),
                self.height_map.is_some(),
                "normal",
                "height_map",
            ),
            (
                self.dsdt.is_some(),
                self.dsdt_map.is_some(),
                "dsdt",
                "dsdt_map",
            ),
            (self.env.is_some(), self.env_map.is_some(), "env", "env_map"),
            (
                self.cube.is_some(),
                self.cube_faces.is_some(),
                "cube",
                "cube_faces",
            ),
        ];
        for (inline, png, what, key) in pairs {
            anyhow::ensure!(
                !(inline && png),
                "textures.{what} and textures.{key} both give the same texture: keep one"
            );
        }
        if let Some(t) = &self.normal {
            t.validate()?;
        }
        if let Some(t) = &self.dsdt {
            t.validate()?;
        }
        if let Some(t) = &self.env {
            t.validate()?;
        }
        if let Some(t) = &self.cube {
            t.validate()?;
        }
        Ok(())
    }
}

impl TextureSources {
    pub(super) fn resolve(&mut self, dir: &std::path::Path) {
        for p in [
            &mut self.height_map,
            &mut self.normal_map,
            &mut self.env_map,
            &mut self.dsdt_map,
        ]
        .into_iter()
        .flatten()
        {
            if p.is_relative() {
                *p = dir.join(&*p);
            }
        }
        if let Some(c) = &mut self.cube_faces {
            if std::path::Path::new(c.as_str()).is_relative() {
                *c = dir.join(c.as_str()).display().to_string();
            }
        }
    }
}

//! Where each stage's texture comes from: the user's PNG files, or the procedural height
//! field, normals, DSDT and cube map built from the scene's parameters.

use anyhow::{Context as _, Result};
use glam::DVec3;

use super::Scene;
use crate::texture::{self, CubeMap, HeightField, Texture2d};

impl Scene {
    /// The height field: the user's PNG, or the procedural one.
    pub fn height_field(&self) -> Result<HeightField> {
        match &self.textures.height_map {
            Some(path) => HeightField::from_png(path),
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
            Some(path) => texture::normals_from_png(path),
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
            let (dsdt, _, mag) = texture::dsdt_from_png(path)?;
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
            return Ok(texture::dsdt_from_png(path)?.1);
        }
        let (size, normals) = self.normals()?;
        Ok(texture::dsdt_one_map(size, &normals))
    }

    pub fn cube_map(&self) -> Result<CubeMap> {
        if let Some(inline) = &self.textures.cube {
            return Ok(inline.cube());
        }
        match &self.textures.cube_faces {
            Some(pattern) => CubeMap::from_pngs(pattern),
            None => Ok(CubeMap::procedural(self.cube_size)),
        }
    }

    /// The 2D environment map: the user's PNG, or a sphere map baked from `cube`.
    pub fn env_map(&self, cube: Option<&CubeMap>) -> Result<Texture2d> {
        if let Some(inline) = &self.textures.env {
            return Ok(inline.texture());
        }
        match &self.textures.env_map {
            Some(path) => {
                let img = texture::load_png_rgba8(path)?;
                let (width, height) = img.dimensions();
                let format = texture::TexelFormat::Rgba8Unorm;
                Ok(Texture2d {
                    width,
                    height,
                    format,
                    bytes: img.into_raw(),
                })
            }
            None => {
                let cube = cube.context("internal: the sphere-map bake needs the cube map")?;
                Ok(texture::sphere_map(cube, self.env_map_size))
            }
        }
    }
}

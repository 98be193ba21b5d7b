//! Scene files: a TOML form of [`Scene`], so a user can run their own scene and a failing case
//! can be reproduced from the file it writes.
//!
//! A file names `[mesh] kind` and, optionally, `technique`; every other key overrides the
//! built-in scene of that kind and technique, so a file holds only what differs. Unknown keys,
//! wrong types and out-of-range values are errors that name the key.

use std::path::Path;

use anyhow::{bail, ensure, Context as _, Result};

use super::{MeshSpec, Scene, SceneKind};
use model::program::Technique;
use model::texture::NormalFormat;

/// The largest image the program renders: 4096 x 4096. The CPU model keeps per-pixel coverage
/// lists and the read-back is 4 bytes a pixel; at this size that stays under about 2 GiB.
pub const MAX_PIXELS: u64 = 4096 * 4096;
/// The largest texture side a scene may ask for.
pub const MAX_TEXTURE: u32 = 4096;

/// Overlays `user` onto `base`, table by table.
fn overlay(base: &mut toml::Table, user: toml::Table) {
    for (key, value) in user {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(u)) => overlay(b, u),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

impl Scene {
    /// Parses a scene file; relative texture paths are taken from `dir`.
    pub fn from_toml(text: &str, dir: &Path) -> Result<Self> {
        let user: toml::Table = text.parse().context("not valid TOML")?;
        let kind = match user.get("mesh").and_then(|m| m.get("kind")) {
            Some(toml::Value::String(k)) => SceneKind::parse(k)?,
            Some(other) => bail!("mesh.kind must be a string (quad, sphere, torus, patch), not {other}"),
            None => bail!("the scene needs a [mesh] table with kind = \"quad\", \"sphere\", \"torus\" or \"patch\""),
        };
        let technique = match user.get("technique") {
            Some(toml::Value::String(t)) => Technique::parse(t)?,
            Some(other) => bail!("technique must be a string, not {other}"),
            None => Technique::Reflect,
        };
        if let Some(m) = user.get("offset_matrix").and_then(|m| m.as_table()) {
            ensure!(
                !(m.contains_key("matrix")
                    && (m.contains_key("rotate_degrees") || m.contains_key("scale"))),
                "[offset_matrix] gives matrix and rotate_degrees/scale: give either the four \
                 entries or the rotation and scale, not both"
            );
        }
        let preset = Scene::new(kind, technique, NormalFormat::Rgb8, 256, 256)?;
        let mut table = toml::Table::try_from(&preset).context("serialising the built-in scene")?;
        if kind == SceneKind::Vertices {
            // Explicit vertices replace the mesh whole: no preset vertex may outlive the file's.
            table.remove("mesh");
        }
        // A [mesh] table replaces the preset's parameters only where it names them.
        overlay(&mut table, user);
        let mut scene: Scene = table.try_into().map_err(|e: toml::de::Error| {
            anyhow::anyhow!("{}", e.to_string().trim_end().replace('\n', " "))
        })?;
        scene.textures.resolve(dir);
        scene.validate()?;
        Ok(scene)
    }

    /// Reads and parses a scene file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read scene file {}", path.display()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_toml(&text, dir).with_context(|| format!("scene file {}", path.display()))
    }

    /// The complete scene as TOML; `from_toml` reads it back to the same scene.
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).context("serialising the scene")
    }

    /// Rejects values the program cannot render sensibly, naming the key and the range.
    pub fn validate(&self) -> Result<()> {
        ensure!(
            self.width > 0 && self.height > 0,
            "width and height must be at least 1 (got {}x{})",
            self.width,
            self.height
        );
        ensure!(
            u64::from(self.width) * u64::from(self.height) <= MAX_PIXELS,
            "{}x{} is more than the {MAX_PIXELS}-pixel cap (4096 x 4096) of the CPU model",
            self.width,
            self.height
        );
        for (name, v) in [
            ("normal_map_size", self.normal_map_size),
            ("cube_size", self.cube_size),
            ("env_map_size", self.env_map_size),
        ] {
            ensure!(
                (1..=MAX_TEXTURE).contains(&v),
                "{name} = {v} is outside [1, {MAX_TEXTURE}]"
            );
        }
        self.validate_view()?;
        within("offset_matrix.scale", self.offset_matrix.scale, -8.0, 8.0)?;
        for (i, v) in self
            .offset_matrix
            .matrix
            .unwrap_or_default()
            .into_iter()
            .enumerate()
        {
            within(&format!("offset_matrix.matrix[{i}]"), v, -8.0, 8.0)?;
        }
        within("env_scale", self.env_scale, -8.0, 8.0)?;
        within("mag_scale", self.mag_scale, -1e3, 1e3)?;
        within("mag_bias", self.mag_bias, -1e3, 1e3)?;
        self.mesh.validate()?;
        self.validate_projective()?;
        ensure!(
            !(self.setup == super::Setup::Gpu && self.kind() == SceneKind::Vertices),
            "setup = \"gpu\" runs the vertex program on a mesh's object-space data; \
             [mesh] kind = \"vertices\" gives the stage coordinates themselves, so it takes \
             setup = \"cpu\" (the default)"
        );
        self.textures.validate()?;
        for (i, e) in self.expect.iter().enumerate() {
            e.validate(i, self.width, self.height)?;
        }
        if !self.kind().techniques().contains(&self.technique) {
            Scene::new(self.kind(), self.technique, self.normal_format, 1, 1)?;
        }
        Ok(())
    }

    /// The stages that divide by q have a q that never reaches 0.
    fn validate_projective(&self) -> Result<()> {
        ensure!(
            !self.projective_offset || self.technique.uses_offset_matrix(),
            "projective_offset = true makes the offset stage OFFSET_PROJECTIVE_TEXTURE_2D; \
             technique {} has no offset stage (use offset or offset-scale)",
            self.technique.name()
        );
        if let MeshSpec::Vertices(v) = &self.mesh {
            if self.technique.stages().first() == Some(&model::program::Stage::Texture2d) {
                v.check_divisor(0, "stage 0's TEXTURE_2D fetch (s/q, t/q)")?;
            }
            if self.projective_offset {
                v.check_divisor(1, "OFFSET_PROJECTIVE_TEXTURE_2D (projective_offset)")?;
            }
        }
        Ok(())
    }

    /// The camera and the placement: finite, in range, and an invertible modelview.
    fn validate_view(&self) -> Result<()> {
        let c = &self.camera;
        within("camera.fov_y_degrees", c.fov_y_degrees, 1.0, 170.0)?;
        within("camera.near", c.near, 1e-6, 1e6)?;
        within("camera.far", c.far, 1e-6, 1e7)?;
        ensure!(
            c.far > c.near,
            "camera.far = {} must exceed camera.near = {}",
            c.far,
            c.near
        );
        within("camera.yaw_degrees", c.yaw_degrees, -3600.0, 3600.0)?;
        let p = &self.placement;
        for (i, v) in p.translate.to_array().into_iter().enumerate() {
            within(&format!("placement.translate[{i}]"), v, -1e6, 1e6)?;
        }
        for (i, v) in p.scale.to_array().into_iter().enumerate() {
            finite(&format!("placement.scale[{i}]"), v)?;
            ensure!(
                (1e-6..=1e6).contains(&v.abs()),
                "placement.scale[{i}] = {v}: its magnitude must lie in [1e-6, 1e6] (the modelview must be invertible)"
            );
        }
        for (name, v) in [
            ("placement.rotate_x_degrees", p.rotate_x_degrees),
            ("placement.rotate_y_degrees", p.rotate_y_degrees),
            ("placement.rotate_z_degrees", p.rotate_z_degrees),
            (
                "offset_matrix.rotate_degrees",
                self.offset_matrix.rotate_degrees,
            ),
        ] {
            within(name, v, -3600.0, 3600.0)?;
        }
        Ok(())
    }

    /// After the per-vertex set-up: every vertex must lie in front of the eye, since clipping
    /// is not modelled.
    pub fn check_in_front(&self, clip_w: impl Iterator<Item = f32>) -> Result<()> {
        for w in clip_w {
            ensure!(
                w.is_finite() && w > 0.0,
                "part of the object lies behind the eye (clip w = {w}); move it in front of the \
                 camera (placement.translate with z < 0, and beyond camera.near)"
            );
        }
        Ok(())
    }
}

impl MeshSpec {
    /// The mesh's parameters in range (the segment counts cap the CPU model's work).
    fn validate(&self) -> Result<()> {
        match self {
            MeshSpec::Quad { side } => within("mesh.side", *side, 1e-6, 1e6)?,
            MeshSpec::Sphere { stacks, slices } => {
                ensure!(
                    (2..=1024).contains(stacks),
                    "mesh.stacks = {stacks} is outside [2, 1024]"
                );
                ensure!(
                    (3..=1024).contains(slices),
                    "mesh.slices = {slices} is outside [3, 1024]"
                );
            }
            MeshSpec::Torus {
                core_radius,
                tube_radius,
                segments,
            } => {
                within("mesh.core_radius", *core_radius, 1e-6, 1e6)?;
                within("mesh.tube_radius", *tube_radius, 1e-6, 1e6)?;
                for (i, s) in segments.iter().enumerate() {
                    ensure!(
                        (3..=1024).contains(s),
                        "mesh.segments[{i}] = {s} is outside [3, 1024]"
                    );
                }
            }
            MeshSpec::Patch { time, grid } => {
                within("mesh.time", *time, -1e6, 1e6)?;
                ensure!(
                    (1..=1024).contains(grid),
                    "mesh.grid = {grid} is outside [1, 1024]"
                );
            }
            MeshSpec::Vertices(v) => v.validate()?,
        }
        Ok(())
    }
}

fn finite(name: &str, v: f64) -> Result<()> {
    ensure!(v.is_finite(), "{name} = {v} is not a finite number");
    Ok(())
}

fn within(name: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    finite(name, v)?;
    ensure!(
        (lo..=hi).contains(&v),
        "{name} = {v} is outside [{lo}, {hi}]"
    );
    Ok(())
}

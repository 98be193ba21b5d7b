//! Mip chains built on the CPU, so that a model knows every level exactly: the first step of
//! mip-mapped stage textures (issue 15). The renderer does not draw them yet; each texture
//! still has one level (`Image` in src/vk/memory.rs).
//!
//! Level k is max(1, size >> k) a side (Vulkan "Image Mip Level Sizing"), down to 1 x 1. Each
//! texel of level k + 1 is the box average of the 2 x 2 block below it (of 2 x 1 or 1 x 2 where
//! a side is already 1; an odd side drops its last row or column, as floor(size / 2) does).
//! What is averaged depends on what the texels mean (`MipRule`).

use glam::DVec3;

use super::{CubeMap, TexelFormat, Texture2d};

/// How a level's texels come from the 2 x 2 block below.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MipRule {
    /// Every channel averaged: colours (RGBA8), DSDT (ds, dt), MAG, and signed HILO's (hi, lo).
    /// HILO is averaged in (hi, lo) because that is what its own filtering does: the stage
    /// filters (hi, lo) and rebuilds z from the result (NV_texture_shader, "HILO texture
    /// formats"), so a level holds what LINEAR would fetch at its footprint.
    Average,
    /// An EXPAND_NORMAL (2c - 1) normal map: the decoded normals averaged, then renormalised
    /// and encoded again, so a minified normal stays a unit normal (an average of unit vectors
    /// is shorter, which would dim every reflection as the map shrinks).
    UnitNormal,
}

/// Every stage texture's chain, level 0 first; a texture without one has a single level.
#[derive(Clone, Debug, Default)]
pub struct Chains {
    /// Stage 0's chain.
    pub stage0: Vec<Texture2d>,
    /// MAG's chain.
    pub mag: Vec<Texture2d>,
    /// The 2D environment map's chain.
    pub env: Vec<Texture2d>,
    /// The cube's chain.
    pub cube: Vec<CubeMap>,
}

impl Chains {
    /// The chains of the textures given, stage 0's under its own rule.
    pub fn build(
        stage0: Option<(&Texture2d, MipRule)>,
        mag: Option<&Texture2d>,
        env: Option<&Texture2d>,
        cube: Option<&CubeMap>,
    ) -> Self {
        let chain = |t: Option<&Texture2d>, rule| t.map(|t| mip_chain(t, rule)).unwrap_or_default();
        Self {
            stage0: stage0
                .map(|(t, rule)| mip_chain(t, rule))
                .unwrap_or_default(),
            mag: chain(mag, MipRule::Average),
            env: chain(env, MipRule::Average),
            cube: cube.map(cube_chain).unwrap_or_default(),
        }
    }
}

/// The number of levels of a `width` x `height` chain: floor(log2(max side)) + 1.
pub fn level_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// Side `size` at `level`.
pub fn level_size(size: u32, level: u32) -> u32 {
    (size >> level.min(31)).max(1)
}

/// Every level of `tex`, level 0 first (a copy of `tex`).
pub fn mip_chain(tex: &Texture2d, rule: MipRule) -> Vec<Texture2d> {
    let mut chain = vec![tex.clone()];
    while let Some(last) = chain.last().filter(|t| t.width > 1 || t.height > 1) {
        chain.push(next_level(last, rule));
    }
    chain
}

/// Every level of each face of `cube`, level 0 first: faces are filtered on their own (the
/// seams of a level are the seamless filter's business, not the chain's).
pub fn cube_chain(cube: &CubeMap) -> Vec<CubeMap> {
    let faces: Vec<Vec<Texture2d>> = cube
        .faces
        .iter()
        .map(|f| {
            let face = Texture2d {
                width: cube.size,
                height: cube.size,
                format: TexelFormat::Rgba8Unorm,
                bytes: f.clone(),
            };
            mip_chain(&face, MipRule::Average)
        })
        .collect();
    (0..faces[0].len())
        .map(|level| CubeMap {
            size: faces[0][level].width,
            faces: std::array::from_fn(|f| faces[f][level].bytes.clone()),
        })
        .collect()
}

/// The level below `tex`: each texel the average of its 2 x 2 block.
pub fn next_level(tex: &Texture2d, rule: MipRule) -> Texture2d {
    let (w, h) = (level_size(tex.width, 1), level_size(tex.height, 1));
    // A side of 1 has no pairs: its single row or column is taken once.
    let (dx, dy) = (u32::from(tex.width > 1), u32::from(tex.height > 1));
    let mut bytes = Vec::with_capacity((w * h) as usize * tex.format.bytes_per_texel());
    for y in 0..h {
        for x in 0..w {
            let (x0, y0) = (x * (1 + dx), y * (1 + dy));
            let block =
                [(0, 0), (dx, 0), (0, dy), (dx, dy)].map(|(i, j)| tex.texel(x0 + i, y0 + j));
            tex.format.encode(combine(block, rule), &mut bytes);
        }
    }
    Texture2d {
        width: w,
        height: h,
        format: tex.format,
        bytes,
    }
}

/// The block's texel under `rule`.
fn combine(block: [[f64; 4]; 4], rule: MipRule) -> [f64; 4] {
    let mean: [f64; 4] = std::array::from_fn(|c| block.iter().map(|t| t[c]).sum::<f64>() / 4.0);
    match rule {
        MipRule::Average => mean,
        MipRule::UnitNormal => {
            let n = DVec3::new(
                2.0 * mean[0] - 1.0,
                2.0 * mean[1] - 1.0,
                2.0 * mean[2] - 1.0,
            );
            // Opposite normals cancel: the block then has no direction, and the surface's
            // own normal (0, 0, 1) is what a flat average would show.
            let n = n.try_normalize().unwrap_or(DVec3::Z);
            [
                0.5 * (n.x + 1.0),
                0.5 * (n.y + 1.0),
                0.5 * (n.z + 1.0),
                mean[3],
            ]
        }
    }
}

//! The CPU texture-shader model: the scene's own program, per fragment. It never touches Vulkan.
//!
//! The stage arithmetic ([`stages`]) is generic over the float type: `f32` mirrors the GLSL's
//! order of operations, `f64` is the truth. Sampling ([`sample`]) is done in f64 with explicit
//! filter weights, so the verifier can evaluate the weight extremes an implementation may use.
//!
//! The data flow, a file each: the program interpreted per fragment with every stage value
//! (`shade`), the reference image by the fast path, the same f32 program sampling in f32 across
//! rows and lanes (`fast`), the frame of reference image and the truth on demand (`frame`), the
//! candidate outcomes a result pixel that misses the reference may still be (`verify`), and the
//! per-stage probe bounds (`bounds`).

pub mod bounds;
mod dependent;
pub mod direction;
mod expect;
mod fast;
mod frame;
mod gradients;
pub mod interval;
pub mod lod;
pub mod lod_probe;
mod nominal_lod;
mod quad;
pub mod raster;
pub mod sample;
mod shade;
mod stage_stats;
pub mod stages;
mod verify;
pub mod vertex;

use crate::scene::Vertex;
pub use expect::Expect;
pub use frame::{coordinate_error, to_unorm8, Geometry, Precision};
use raster::Raster;
pub use shade::{levels_of, shade, Levels, Params, SampleChoice, StageValues, Textures};
pub use stages::{decode_normal, reflect_cube_dir, Real};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Filter {
    Nearest,
    Linear,
}

crate::names::named!(Filter, "filter", "filters", {
    Nearest => "nearest",
    Linear => "linear",
});

/// How a lookup blends mip levels (VkSamplerMipmapMode; Vulkan "Texel Mipmap Filtering").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum MipMode {
    /// One level: d = nearest(d').
    Nearest,
    /// Two neighbouring levels, weighted by the fraction of d'.
    #[default]
    Linear,
}

/// A scene's `filter`: the filter within a level and, for the `-mipmap-` names, between levels
/// (the OpenGL names of the demos' glTexParameter(MIN_FILTER)). A plain `linear` or `nearest`
/// blends levels linearly when the scene has mip chains, as the demos' LINEAR_MIPMAP_LINEAR
/// did; without chains every lookup reads the one level there is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TextureFilter {
    Nearest,
    Linear,
    NearestMipmapNearest,
    LinearMipmapNearest,
    NearestMipmapLinear,
    LinearMipmapLinear,
}

crate::names::named!(TextureFilter, "filter", "filters", {
    Nearest => "nearest",
    Linear => "linear",
    NearestMipmapNearest => "nearest-mipmap-nearest",
    LinearMipmapNearest => "linear-mipmap-nearest",
    NearestMipmapLinear => "nearest-mipmap-linear",
    LinearMipmapLinear => "linear-mipmap-linear",
});

impl TextureFilter {
    /// The filter within a level (VkSamplerCreateInfo magFilter = minFilter).
    pub fn texel(self) -> Filter {
        match self {
            Self::Nearest | Self::NearestMipmapNearest | Self::NearestMipmapLinear => {
                Filter::Nearest
            }
            _ => Filter::Linear,
        }
    }

    /// Between levels: nearest only where the name says `-mipmap-nearest`.
    pub fn mip(self) -> MipMode {
        match self {
            Self::NearestMipmapNearest | Self::LinearMipmapNearest => MipMode::Nearest,
            _ => MipMode::Linear,
        }
    }
}

impl From<Filter> for TextureFilter {
    fn from(f: Filter) -> Self {
        match f {
            Filter::Nearest => Self::Nearest,
            Filter::Linear => Self::Linear,
        }
    }
}

/// The model's frame: the reference image (f32 mirror) and, per pixel, enough to verify a
/// result pixel that misses the reference; the truth (f64) on demand (`truth_image`).
pub struct ModelFrame<'a> {
    pub width: u32,
    pub height: u32,
    pub reference: Vec<u8>,
    pub clear: [f64; 4],
    raster: Raster,
    vertices: &'a [Vertex],
    params: Params,
    textures: Textures<'a>,
    precision: Precision,
    /// Each quad's LOD work, shared by its four pixels (`quad::level_spans`).
    quads: std::sync::Mutex<
        std::collections::HashMap<(u32, u32, usize), std::sync::Arc<quad::QuadLod>>,
    >,
}

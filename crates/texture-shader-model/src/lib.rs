//! A CPU model of NV_texture_shader's stage programs, with the colours a conformant Vulkan
//! implementation of the same program may return.
//!
//! The question it answers, for one fragment ([`fragment`]): given the stage program, its
//! textures and sampler state, the interpolated texture coordinates of units 0 to 3 and the
//! device's precision limits, which colours may a conformant implementation return, and what
//! is the exact answer? The stage values along the way (n, N', E, R) come with their
//! intervals. For whole frames, [`ModelFrame`] rasterizes a mesh as the spec allows and gives
//! each pixel's allowed outcomes, the reference image and per-stage probe bounds.
//!
//! One DOT_PRODUCT_REFLECT_CUBE_MAP fragment: a flat normal (0, 0, 1), the identity as the
//! texel matrix and the eye vector E = (0, 0.6, 0.8) in the q coordinates, so the reflection is
//! R = 2 (N.E) N / (N.N) - E = (0, -0.6, 0.8).
//!
//! ```
//! use glam::DVec3;
//! use texture_shader_model::program::Technique;
//! use texture_shader_model::texture::{CubeMap, NormalFormat};
//! use texture_shader_model::{fragment, FragmentInputs, Params, Precision, Textures};
//!
//! let normal_map = NormalFormat::Hilo16.encode(1, &[DVec3::Z]);
//! let cube = CubeMap::procedural(32);
//! let answer = fragment(&FragmentInputs {
//!     program: Params::new(Technique::Reflect, NormalFormat::Hilo16),
//!     textures: Textures::reflect(&normal_map, &cube),
//!     coordinates: [
//!         [0.5, 0.5, 0.0, 1.0], // stage 0: (s, t) of the normal map
//!         [1.0, 0.0, 0.0, 0.0], // stages 1-3: the texel matrix rows in (s, t, r), E in q
//!         [0.0, 1.0, 0.0, 0.6],
//!         [0.0, 0.0, 1.0, 0.8],
//!     ],
//!     precision: Precision::for_device(8, 8),
//! });
//!
//! // The exact reflection, and the interval an f32 implementation's R stays within.
//! let r = answer.exact.r;
//! assert!((r[0] - 0.0).abs() < 1e-12 && (r[1] + 0.6).abs() < 1e-12 && (r[2] - 0.8).abs() < 1e-12);
//! let lookup = answer.stages.lookup.expect("the reflect stage has a direction");
//! assert!((0..3).all(|k| lookup[k].contains(r[k])));
//!
//! // The exact colour is allowed; a colour far from every allowed range is not.
//! assert!(answer.accepts(answer.exact_rgba8()));
//! let [red, green, blue, alpha] = answer.exact_rgba8();
//! assert!(!answer.accepts([255 - red, 255 - green, 255 - blue, alpha]));
//! ```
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

#![deny(missing_docs)]

pub mod bounds;
pub mod compare;
mod dependent;
pub mod direction;
mod expect;
mod fast;
mod fragment;
mod frame;
pub mod freedoms;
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
pub mod verdict;
mod verify;
pub mod vertex;

pub mod inputs;
pub mod json_float;
pub mod names;
pub mod program;
pub mod texture;

#[doc(hidden)]
pub use anyhow;
#[doc(hidden)]
pub use serde;

pub use expect::Expect;
pub use fragment::{fragment, FragmentAnswer, FragmentInputs, OUTPUT_ROUNDING_STEPS};
pub use frame::{coordinate_error, to_unorm8, Geometry, Precision, RELAXABLE};
pub use inputs::{ObjectVertex, SetupBlock, Vertex, VERTEX_PROBE_VECS};
pub use names::Named;
use raster::Raster;
pub use shade::{levels_of, shade, Levels, Params, SampleChoice, StageValues, Textures};
pub use stages::{decode_normal, reflect_cube_dir, Real};

/// The filter within one level (VkSamplerCreateInfo magFilter = minFilter).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Filter {
    /// NEAREST: the texel nearest the coordinates.
    Nearest,
    /// LINEAR: the bilinear blend of the four nearest texels.
    Linear,
}

crate::named!(Filter, "filter", "filters", {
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
    /// NEAREST within a level, one level.
    Nearest,
    /// LINEAR within a level, one level.
    Linear,
    /// GL_NEAREST_MIPMAP_NEAREST.
    NearestMipmapNearest,
    /// GL_LINEAR_MIPMAP_NEAREST.
    LinearMipmapNearest,
    /// GL_NEAREST_MIPMAP_LINEAR.
    NearestMipmapLinear,
    /// GL_LINEAR_MIPMAP_LINEAR.
    LinearMipmapLinear,
}

crate::named!(TextureFilter, "filter", "filters", {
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

    /// The sampler's mipmap mode for a texture of `levels` levels. A plain `nearest` or
    /// `linear` of one level is GL's non-mipmapped filter, which the spec's note in "Samplers"
    /// emulates with VK_SAMPLER_MIPMAP_MODE_NEAREST (and maxLod 0.25): no level blend; with a
    /// chain it blends levels as the demos' LINEAR_MIPMAP_LINEAR did. The `-mipmap-` names
    /// keep their mode on one level too: `nearest-mipmap-linear` of one level is the family
    /// that keeps a LINEAR level blend where δ = 0 in view.
    pub fn mip_on(self, levels: usize) -> MipMode {
        match self {
            Self::Nearest | Self::Linear if levels <= 1 => MipMode::Nearest,
            _ => self.mip(),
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
    /// The framebuffer width in pixels.
    pub width: u32,
    /// The framebuffer height in pixels.
    pub height: u32,
    /// The reference image: the f32 program at every kept fragment, RGBA8.
    pub reference: Vec<u8>,
    /// The colour of pixels no fragment covers.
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

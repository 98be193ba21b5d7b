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
mod fast;
mod frame;
pub mod interval;
pub mod raster;
pub mod sample;
mod shade;
mod stage_stats;
pub mod stages;
mod verify;
pub mod vertex;

use crate::scene::Vertex;
pub use frame::{coordinate_error, to_unorm8, Geometry, Precision};
use raster::Raster;
pub use shade::{shade, Params, SampleChoice, StageValues, Textures};
pub use stages::{decode_normal, reflect_cube_dir, Real};
pub use verify::Expect;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Filter {
    Nearest,
    Linear,
}

crate::names::named!(Filter, "filter", "filters", {
    Nearest => "nearest",
    Linear => "linear",
});

impl Filter {}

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
}

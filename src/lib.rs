//! reflectbump: NVIDIA texture-shader reflective bump mapping on raw Vulkan, checked against a
//! CPU model of the texture-shader math.
//!
//! Data flows one way: a [`scene::Scene`] is prepared once ([`Prepared`]); the GPU path
//! ([`render`]) and the CPU model ([`model`]) both consume it; [`compare`] judges the GPU's
//! image against the model; [`report`] writes the results. This file is the one place that
//! wires those stages together.

pub mod compare;
pub mod model;
pub mod program;
pub mod render;
pub mod report;
pub mod scene;
pub mod texture;
pub mod vk;

use anyhow::{ensure, Result};

use compare::{Comparison, OUTPUT_ROUNDING};
use model::{Filter, ModelFrame, Precision, Textures};
use scene::{Mesh, Scene, Vertex};
use texture::{CubeMap, Texture2d};

/// The clear colour, a neutral grey that no cube face uses.
pub const CLEAR: [f32; 4] = [0.25, 0.25, 0.25, 1.0];

/// A scene turned into the data both paths read: per-vertex texture coordinates and textures.
#[derive(Clone)]
pub struct Prepared {
    pub scene: Scene,
    pub mesh: Mesh,
    pub vertices: Vec<Vertex>,
    pub normal_map: Texture2d,
    pub cube: CubeMap,
    pub filter: Filter,
}

impl Prepared {
    pub fn new(scene: &Scene) -> Self {
        let mesh = scene.mesh();
        let vertices = scene.vertices(&mesh);
        Self {
            scene: scene.clone(),
            vertices,
            mesh,
            normal_map: scene.normal_map(),
            cube: scene.cube_map(),
            filter: Filter::Linear,
        }
    }
}

/// Checks a requested image size against the device, naming the limit.
pub fn check_size(width: u32, height: u32, info: &vk::DeviceInfo) -> Result<()> {
    ensure!(
        width > 0 && height > 0,
        "image size {width}x{height}: both sides must be at least 1"
    );
    let max = info.max_image_dimension_2d;
    ensure!(
        width <= max && height <= max,
        "image size {width}x{height} exceeds the device's maxImageDimension2D = {max}"
    );
    Ok(())
}

/// Draws the prepared scene on the GPU.
pub fn render(ctx: &vk::Context, p: &Prepared) -> Result<render::Frame> {
    check_size(p.scene.width, p.scene.height, &ctx.info)?;
    render::draw(
        ctx,
        &render::DrawInput {
            width: p.scene.width,
            height: p.scene.height,
            vertices: &p.vertices,
            indices: &p.mesh.indices,
            stage0: &p.normal_map,
            cube: &p.cube,
            normal_format: p.scene.normal_format,
            filter: p.filter,
            clear: CLEAR,
        },
    )
}

/// Runs the CPU model over the prepared scene with the device's precision limits.
pub fn model_frame<'a>(p: &'a Prepared, info: &vk::DeviceInfo) -> ModelFrame<'a> {
    ModelFrame::new(
        &p.vertices,
        &p.mesh.indices,
        p.scene.width,
        p.scene.height,
        p.scene.program,
        p.scene.normal_format,
        Textures {
            stage0: &p.normal_map,
            cube: &p.cube,
            filter: p.filter,
        },
        Precision::for_device(info.sub_pixel_precision_bits, info.sub_texel_precision_bits),
        CLEAR.map(f64::from),
    )
}

/// Judges a GPU frame against the model.
pub fn check(model: &ModelFrame, frame: &render::Frame) -> Comparison {
    compare::compare(
        &frame.rgba,
        &model.reference,
        model.width,
        model.height,
        OUTPUT_ROUNDING,
        |x, y| model.candidates(x, y),
    )
}

/// One conformance case's outcome.
pub struct CaseOutcome {
    pub name: String,
    pub comparison: Comparison,
    pub gpu_ms: f64,
    /// Largest difference between the f32-mirror reference and the f64 truth, 8-bit steps.
    pub reference_vs_truth: u8,
    pub frame: render::Frame,
    pub reference: Vec<u8>,
}

/// Renders, models and compares one scene.
pub fn run_case(ctx: &vk::Context, scene: &Scene) -> Result<CaseOutcome> {
    let prepared = Prepared::new(scene);
    let frame = render(ctx, &prepared)?;
    let model = model_frame(&prepared, &ctx.info);
    let comparison = check(&model, &frame);
    let reference_vs_truth = model
        .reference
        .iter()
        .zip(&model.truth)
        .map(|(a, b)| a.abs_diff(*b))
        .max()
        .unwrap_or(0);
    Ok(CaseOutcome {
        name: scene.name(),
        comparison,
        gpu_ms: frame.gpu_ms,
        reference_vs_truth,
        reference: model.reference,
        frame,
    })
}

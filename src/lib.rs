//! reflectbump: NVIDIA texture-shader reflective bump mapping on raw Vulkan, checked against a
//! CPU model of the texture-shader math.
//!
//! Data flows one way: a [`scene::Scene`] is prepared once ([`Prepared`]); the GPU path
//! ([`render`]) and the CPU model ([`model`]) both consume it; [`compare`] judges the GPU's
//! image against the model; [`report`] writes the results. This file holds the steps; the one
//! function that runs a case through all of them, for `conform`, the tests and the gallery
//! alike, is [`conform::run_case`].

pub mod bench;
/// The comparator is the model's, so an image from anywhere gets the same verdict.
pub use model::compare;
pub mod conform;
pub mod gallery;
pub mod render;
pub mod report;
pub mod scene;
pub mod stability;
pub mod view;
pub mod vk;

use anyhow::{ensure, Result};

use model::compare::Comparison;
use model::program::{self, Stage, Technique};
use model::sample::Wrap;
use model::texture::mip::{Chains, MipRule};
use model::texture::{CubeMap, NormalFormat, Texture2d};
use model::{levels_of, Geometry, Levels, ModelFrame, Params, Precision, Textures};
use model::{ObjectVertex, SetupBlock, Vertex};
use render::{
    Bound, TextureRef, BINDING_ENV_2D, BINDING_ENV_CUBE, BINDING_MAG, BINDING_STAGE0_TEXTURE,
};
use scene::{Mesh, Scene, Setup};
use vk::memory::Address;

/// The clear colour, a neutral grey that no cube face uses.
pub const CLEAR: [f32; 4] = [0.25, 0.25, 0.25, 1.0];

/// A scene turned into the data both paths read: per-vertex texture coordinates and the
/// textures of the technique's stages.
#[derive(Clone)]
pub struct Prepared {
    pub scene: Scene,
    pub mesh: Mesh,
    /// What the fragment stages read per vertex: the CPU set-up's output or, with the GPU
    /// set-up, the model's stand-in for the shader's (the exact set-up of its f32 inputs,
    /// rounded once), until `judge_vertices` puts the shader's own in its place.
    pub vertices: Vec<Vertex>,
    /// The GPU set-up's inputs (`setup = "gpu"`), empty with the CPU set-up.
    pub object_vertices: Vec<ObjectVertex>,
    pub setup_block: Option<SetupBlock>,
    /// Stage 0's map: normal map (reflect), DSDT (offset), (ds, dt, 1) (dot-texture-2d).
    pub stage0: Option<Texture2d>,
    /// DSDT_MAG's mag (offset techniques).
    pub mag: Option<Texture2d>,
    /// The environment cube (reflect, per-vertex).
    pub cube: Option<CubeMap>,
    /// The 2D environment map (offset, dot-texture-2d): a sphere map of the same cube.
    pub env: Option<Texture2d>,
    /// Their mip chains (`mipmaps = true`), else empty.
    pub chains: Chains,
}

impl Prepared {
    /// Builds the per-vertex data and loads or makes the technique's textures; errors name
    /// the bad value or file.
    pub fn new(scene: &Scene) -> Result<Self> {
        scene.validate()?;
        let mesh = scene.mesh();
        let (vertices, object_vertices, setup_block) = set_up(scene, &mesh);
        scene.check_in_front(vertices.iter().map(|v| v.clip[3]))?;
        // The 2D techniques read an environment map baked from the cube unless the scene gives
        // its own, so the cube is made only when some stage or the bake needs it.
        let needs_cube = scene.technique.uses_cube()
            || (scene.technique.uses_env_2d()
                && scene.textures.env_map.is_none()
                && scene.textures.env.is_none());
        let cube = if needs_cube {
            Some(scene.cube_map()?)
        } else {
            None
        };
        let env = if scene.technique.uses_env_2d() {
            Some(scene.env_map(cube.as_ref())?)
        } else {
            None
        };
        let (stage0, mag) = match scene.technique {
            Technique::Reflect => (Some(scene.normal_map()?), None),
            Technique::PerVertex => (None, None),
            Technique::Offset | Technique::OffsetScale => {
                let (dsdt, mag) = scene.dsdt_and_mag_maps()?;
                (Some(dsdt), Some(mag))
            }
            Technique::DotTexture2d => (Some(scene.dsdt_one_map()?), None),
        };
        let cube = cube.filter(|_| scene.technique.uses_cube());
        let chains = if scene.mipmaps {
            Chains::build(
                stage0.as_ref().map(|t| (t, stage0_rule(scene))),
                mag.as_ref(),
                env.as_ref(),
                cube.as_ref(),
            )
        } else {
            Chains::default()
        };
        Ok(Self {
            scene: scene.clone(),
            vertices,
            object_vertices,
            setup_block,
            mesh,
            stage0,
            mag,
            cube,
            env,
            chains,
        })
    }

    /// Moves the object: only the per-vertex data depends on the placement, so the textures
    /// stay as they are (the viewer's drag).
    pub fn place(&mut self, placement: scene::Placement) -> Result<()> {
        let mut scene = self.scene.clone();
        scene.placement = placement;
        let (vertices, object_vertices, setup_block) = set_up(&scene, &self.mesh);
        scene.check_in_front(vertices.iter().map(|v| v.clip[3]))?;
        (self.scene, self.vertices) = (scene, vertices);
        (self.object_vertices, self.setup_block) = (object_vertices, setup_block);
        Ok(())
    }

    /// The GPU set-up's inputs for a draw.
    pub fn gpu_setup(&self) -> Option<render::GpuSetup<'_>> {
        self.setup_block.map(|block| render::GpuSetup {
            vertices: &self.object_vertices,
            block,
            patch: self.scene.setup_is_patch(),
            probe: false,
        })
    }

    /// The GPU set-up's `vertex` stage from a probe draw's vertex probe. Once it is in bounds
    /// the shader's own outputs replace the model's stand-in, so the model judges each fragment
    /// stage on the inputs the GPU's fragment stages interpolated; out of bounds (or NaN) they
    /// stay out, and the stage's own failure is the verdict.
    pub fn judge_vertices(
        &mut self,
        probe: &[[[f32; 4]; model::VERTEX_PROBE_VECS]],
    ) -> Option<model::bounds::StageStat> {
        let stage = self.check_vertices(probe)?;
        if stage.non_finite == 0 && stage.max_ratio <= 1.0 {
            self.vertices = probe
                .iter()
                .map(|&[clip, tc0, tc1, tc2, tc3]| Vertex {
                    clip,
                    tc: [tc0, tc1, tc2, tc3],
                })
                .collect();
        }
        Some(stage)
    }

    /// The vertex stage of the GPU set-up: the shader's outputs against their bounds.
    pub fn check_vertices(
        &self,
        probe: &[[[f32; 4]; model::VERTEX_PROBE_VECS]],
    ) -> Option<model::bounds::StageStat> {
        Some(model::vertex::vertex_stage(&self.vertex_measures(probe)?))
    }

    /// Each vertex's outputs against their bounds (GPU set-up only).
    pub fn vertex_measures(
        &self,
        probe: &[[[f32; 4]; model::VERTEX_PROBE_VECS]],
    ) -> Option<Vec<model::vertex::VertexMeasure>> {
        let block = self.setup_block.as_ref()?;
        Some(model::vertex::vertex_measures(
            block,
            &self.object_vertices,
            self.scene.technique,
            self.scene.setup_is_patch(),
            probe,
            (self.scene.width, self.scene.height),
        ))
    }

    fn params(&self) -> Params {
        Params {
            technique: self.scene.technique,
            normal_format: self.scene.normal_format,
            offset_matrix: self.scene.offset_matrix.column_major(),
            reflect_form: self.scene.reflect_form,
            mag_scale: self.scene.mag_scale as f32,
            mag_bias: self.scene.mag_bias as f32,
            projective: self.projective(),
            lod: self.scene.lod,
        }
    }

    /// The program's projective stages: stage 0 divides when some vertex's q0 is not 1 (the
    /// divide by 1 is exact, so the q = 1 program is the same program), the offset stage when
    /// the scene asks for OFFSET_PROJECTIVE_TEXTURE_2D.
    pub fn projective(&self) -> program::Projective {
        let reads_stage0_2d = self.scene.technique.stages().first() == Some(&Stage::Texture2d);
        program::Projective {
            stage0: reads_stage0_2d && self.vertices.iter().any(|v| v.tc[0][3] != 1.0),
            offset: self.scene.projective_offset,
        }
    }
}

/// The per-vertex set-up where the scene runs it: the CPU's vertices, or the GPU set-up's
/// inputs with the model's stand-in for its outputs.
fn set_up(scene: &Scene, mesh: &Mesh) -> (Vec<Vertex>, Vec<ObjectVertex>, Option<SetupBlock>) {
    if scene.setup == Setup::Cpu {
        return (scene.vertices(mesh), Vec::new(), None);
    }
    let object = scene.object_vertices(mesh);
    let block = scene.setup_block();
    let stand_in =
        model::vertex::rounded_outputs(&block, &object, scene.technique, scene.setup_is_patch());
    (stand_in, object, Some(block))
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
    draw(ctx, p, false)
}

/// Draws the prepared scene with the probe variant of its program: the frame carries the
/// stages' intermediate values as well as the colour.
pub fn render_with_probes(ctx: &vk::Context, p: &Prepared) -> Result<render::Frame> {
    draw(ctx, p, true)
}

fn draw(ctx: &vk::Context, p: &Prepared, probes: bool) -> Result<render::Frame> {
    if let Some(seed) = ctx.adversary {
        check_size(p.scene.width, p.scene.height, &ctx.info)?;
        return Ok(adversary_draw(p, seed, probes));
    }
    let textures = bindings(p);
    let mut input = draw_input(ctx, p, &textures, probes, None)?;
    if let Some(setup) = input.setup.as_mut().filter(|_| probes) {
        // A headless probe draw also reads the vertex stage back.
        if !ctx.info.vertex_stores {
            anyhow::bail!(vk::context::SetupError::NotSupported(
                "vertexPipelineStoresAndAtomics (the GPU set-up's vertex probe)".into()
            ));
        }
        setup.probe = true;
    }
    render::draw(ctx, &input)
}

/// Creates a renderer for repeated frames of the prepared scene (the benchmark).
pub fn renderer(
    ctx: &vk::Context,
    p: &Prepared,
    pass: Option<render::Pass>,
) -> Result<render::Renderer> {
    let textures = bindings(p);
    render::Renderer::new(ctx, &draw_input(ctx, p, &textures, false, pass)?)
}

/// The prepared scene drawn with probes, only `probe` taken from the read-back (RGBA32F per
/// pixel).
pub fn render_probe(
    ctx: &vk::Context,
    p: &Prepared,
    probe: render::Probe,
) -> Result<Vec<[f32; 4]>> {
    let renderer = probe_renderer(ctx, p)?;
    let probe = renderer.read_back_probe(ctx, probe);
    renderer.destroy(ctx);
    probe
}

/// A renderer whose frames also fill the probe attachments (the viewer's probe view).
pub fn probe_renderer(ctx: &vk::Context, p: &Prepared) -> Result<render::Renderer> {
    let textures = bindings(p);
    render::Renderer::new(ctx, &draw_input(ctx, p, &textures, true, None)?)
}

/// The SPIR-V size of the fragment program the prepared scene draws with.
pub fn fragment_instructions(
    ctx: &vk::Context,
    p: &Prepared,
    pass: Option<render::Pass>,
) -> Result<render::ProgramSize> {
    let textures = bindings(p);
    Ok(render::fragment_instructions(&draw_input(
        ctx, p, &textures, false, pass,
    )?))
}

/// How stage 0's levels are made: an RGB8 normal map's decoded normals averaged and made unit
/// again; everything else, HILO's (hi, lo) included, averaged as stored (`model::texture::mip`).
fn stage0_rule(scene: &Scene) -> MipRule {
    if scene.technique == Technique::Reflect && scene.normal_format == NormalFormat::Rgb8 {
        MipRule::UnitNormal
    } else {
        MipRule::Average
    }
}

/// The technique's textures and where they bind.
fn bindings(p: &Prepared) -> Vec<Bound<'_>> {
    let mut textures = Vec::new();
    let sampling = p.scene.sampling;
    let scene_wide = p.scene.filter;
    let mut bind = |binding, texture, address, filter| {
        textures.push(Bound {
            binding,
            texture,
            address,
            filter,
            border: sampling.border,
        })
    };
    let (stage0_address, stage0_filter) = (
        sampling.stage0_address(),
        sampling.stage0_filter(scene_wide),
    );
    if let Some(t) = &p.stage0 {
        bind(
            BINDING_STAGE0_TEXTURE,
            TextureRef::D2(levels_of(t, &p.chains.stage0)),
            stage0_address,
            stage0_filter,
        );
    }
    if let Some(t) = &p.mag {
        bind(
            BINDING_MAG,
            TextureRef::D2(levels_of(t, &p.chains.mag)),
            stage0_address,
            stage0_filter,
        );
    }
    if let Some(c) = &p.cube {
        let filter = sampling.cube_filter(scene_wide);
        bind(
            BINDING_ENV_CUBE,
            TextureRef::Cube(levels_of(c, &p.chains.cube)),
            Address::ClampToEdge,
            filter,
        );
    }
    if let Some(t) = &p.env {
        let filter = sampling.env_filter(scene_wide);
        bind(
            BINDING_ENV_2D,
            TextureRef::D2(levels_of(t, &p.chains.env)),
            sampling.env_address(),
            filter,
        );
    }
    textures
}

fn draw_input<'a>(
    ctx: &vk::Context,
    p: &'a Prepared,
    textures: &[Bound<'a>],
    probes: bool,
    pass: Option<render::Pass>,
) -> Result<render::DrawInput<'a>> {
    check_size(p.scene.width, p.scene.height, &ctx.info)?;
    if p.scene.technique == Technique::Reflect
        && p.scene.reflect_form == program::ReflectForm::Fp16
        && !ctx.info.shader_float16
    {
        anyhow::bail!(vk::context::SetupError::NotSupported(
            "shaderFloat16".into()
        ));
    }
    if let Some(cube) = &p.cube {
        let max = ctx.info.max_image_dimension_cube;
        if cube.size > max {
            anyhow::bail!(vk::context::SetupError::NotSupported(format!(
                "a {}-texel cube face: maxImageDimensionCube is {max}",
                cube.size
            )));
        }
    }
    let params = p.params();
    Ok(render::DrawInput {
        width: p.scene.width,
        height: p.scene.height,
        vertices: &p.vertices,
        setup: p.gpu_setup(),
        indices: &p.mesh.indices,
        technique: p.scene.technique,
        normal_format: p.scene.normal_format,
        textures: textures.to_vec(),
        offset: render::OffsetState {
            matrix: params.offset_matrix,
            mag_scale: params.mag_scale,
            mag_bias: params.mag_bias,
        },
        cull_back: p.scene.cull_back_faces(),
        clear: CLEAR,
        probes,
        reflect_form: p.scene.reflect_form,
        projective: p.projective(),
        lod: p.scene.lod,
        pass,
    })
}

/// Runs the CPU model over the prepared scene with the device's precision limits.
pub fn model_frame<'a>(p: &'a Prepared, info: &vk::DeviceInfo) -> ModelFrame<'a> {
    let precision =
        Precision::for_device(info.sub_pixel_precision_bits, info.sub_texel_precision_bits)
            .with_mipmap_bits(info.mipmap_precision_bits);
    model_frame_with(p, precision)
}

/// The prepared scene drawn by the spec's worst-case driver in software (`--device
/// adversary:SEED`): the same program, textures and vertices the model reads, the GPU set-up
/// through the adversary's own vertex stage, and what a probe draw reads back.
pub fn adversary_draw(p: &Prepared, seed: spec_adversary::Seed, probes: bool) -> render::Frame {
    let textures = model_textures(p);
    let adversary = spec_adversary::Adversary::new(seed);
    let draw = adversary.draw_of(p.params(), &textures, spec_adversary::Limits::PROFILE);
    let (vertices, vertex_probe) = match &p.setup_block {
        Some(block) => {
            let (v, probe, _) = spec_adversary::vertex::set_up(
                (seed, u64::MAX),
                block,
                &p.object_vertices,
                (p.scene.technique, p.scene.setup_is_patch()),
            );
            (v, Some(probe))
        }
        None => (p.vertices.clone(), None),
    };
    let frame = adversary.draw(
        &draw,
        &spec_adversary::Geometry {
            vertices: &vertices,
            indices: &p.mesh.indices,
            size: (p.scene.width, p.scene.height),
            cull_back: p.scene.cull_back_faces(),
            clear: CLEAR,
        },
    );
    render::Frame {
        width: frame.width,
        height: frame.height,
        rgba: frame.rgba,
        probes: probes.then_some(frame.probes),
        vertex_probe: vertex_probe.filter(|_| probes),
        gpu_ms: 0.0,
    }
}

/// Runs the CPU model with the given precision limits.
pub fn model_frame_with(p: &Prepared, precision: Precision) -> ModelFrame<'_> {
    ModelFrame::new(
        Geometry {
            vertices: &p.vertices,
            indices: &p.mesh.indices,
            width: p.scene.width,
            height: p.scene.height,
            cull_back: p.scene.cull_back_faces(),
        },
        p.params(),
        model_textures(p),
        precision,
        CLEAR.map(f64::from),
    )
}

/// The textures and sampler state of the prepared scene as the model (and the adversary)
/// read them.
fn model_textures(p: &Prepared) -> Textures<'_> {
    let sampling = &p.scene.sampling;
    Textures {
        stage0: p.stage0.as_ref(),
        mag: p.mag.as_ref(),
        cube: p.cube.as_ref(),
        env: p.env.as_ref(),
        stage0_filter: sampling.stage0_filter(p.scene.filter).texel(),
        env_filter: sampling.env_filter(p.scene.filter).texel(),
        cube_filter: sampling.cube_filter(p.scene.filter).texel(),
        stage0_wrap: Wrap::of(sampling.stage0_address(), sampling.border),
        env_wrap: Wrap::of(sampling.env_address(), sampling.border),
        levels: Levels {
            stage0: &p.chains.stage0,
            mag: &p.chains.mag,
            env: &p.chains.env,
            cube: &p.chains.cube,
            stage0_mip: sampling
                .stage0_filter(p.scene.filter)
                .mip_on(p.chains.stage0.len()),
            env_mip: sampling
                .env_filter(p.scene.filter)
                .mip_on(p.chains.env.len()),
            cube_mip: sampling
                .cube_filter(p.scene.filter)
                .mip_on(p.chains.cube.len()),
        },
    }
}

/// Judges a GPU frame's colours against the model.
pub fn check(model: &ModelFrame, frame: &render::Frame) -> Comparison {
    model::verdict::check(model, &frame.rgba)
}

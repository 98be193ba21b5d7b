//! The adversary's fixtures: small textures of every format the programs read, built from the
//! model's encoders (shared data, as the adversary may share it), and the programs' sampler
//! states, each a `Scene` whose `Textures` both the model and the adversary read.

use glam::DVec3;
use texture_shader_model::program::{Projective, ReflectForm, Technique};
use texture_shader_model::sample::Wrap;
use texture_shader_model::texture::mip::{Chains, MipRule};
use texture_shader_model::texture::{
    dsdt_map, dsdt_one_map, sphere_map, CubeMap, NormalFormat, TexelFormat, Texture2d,
};
use texture_shader_model::{Filter, Levels, MipMode, Params, Textures};

/// A texture set and a program over it.
pub struct Scene {
    pub program: Params,
    pub stage0: Texture2d,
    pub mag: Texture2d,
    pub cube: CubeMap,
    pub env: Texture2d,
    pub filters: [Filter; 3],
    pub mips: [MipMode; 3],
    pub wraps: [Wrap; 2],
    pub label: String,
    /// Every texture's mip chain where the scene is mip-mapped, else empty.
    pub chains: Chains,
}

impl Scene {
    /// The textures as both implementations read them.
    pub fn textures(&self) -> Textures<'_> {
        let t = self.program.technique;
        Textures {
            stage0: (t != Technique::PerVertex).then_some(&self.stage0),
            mag: (t == Technique::OffsetScale).then_some(&self.mag),
            cube: t.uses_cube().then_some(&self.cube),
            env: t.uses_env_2d().then_some(&self.env),
            stage0_filter: self.filters[0],
            env_filter: self.filters[1],
            cube_filter: self.filters[2],
            stage0_wrap: self.wraps[0],
            env_wrap: self.wraps[1],
            levels: Levels {
                stage0: &self.chains.stage0,
                mag: &self.chains.mag,
                env: &self.chains.env,
                cube: &self.chains.cube,
                stage0_mip: self.mips[0],
                env_mip: self.mips[1],
                cube_mip: self.mips[2],
            },
        }
    }
}

/// Normals from the hard distributions: random over the hemisphere, nearly flat, grazing
/// (z near 0), tiny tilts, axis-aligned.
pub fn normals(rng: &mut fastrand::Rng, n: usize) -> Vec<DVec3> {
    (0..n)
        .map(|_| {
            let (x, y) = (rng.f64() * 2.0 - 1.0, rng.f64() * 2.0 - 1.0);
            let v = match rng.u32(0..5) {
                0 => DVec3::new(x, y, 1.0),
                1 => DVec3::new(x * 1e-3, y * 1e-3, 1.0),
                2 => DVec3::new(x, y, 1e-3 * rng.f64()),
                3 => DVec3::new(x * 1e-6, y * 1e-6, 1.0),
                _ => {
                    [DVec3::X, DVec3::Y, DVec3::Z, DVec3::NEG_X][rng.usize(0..4)] + DVec3::Z * 1e-9
                }
            };
            v.normalize()
        })
        .collect()
}

const WRAPS: [Wrap; 4] = [
    Wrap::Repeat,
    Wrap::ClampToEdge,
    Wrap::MirroredRepeat,
    Wrap::Border([0.0, 0.0, 0.0, 1.0]),
];

/// A scene of the program `technique` with every other choice from `rng`, one level a texture.
pub fn scene(rng: &mut fastrand::Rng, technique: Technique) -> Scene {
    scene_of(rng, technique, false)
}

/// The same with every texture's mip chain, each lookup blending levels or taking one.
pub fn mipmapped(rng: &mut fastrand::Rng, technique: Technique) -> Scene {
    scene_of(rng, technique, true)
}

fn scene_of(rng: &mut fastrand::Rng, technique: Technique, mipmaps: bool) -> Scene {
    let size = if mipmaps {
        [16, 32, 64][rng.usize(0..3)]
    } else {
        [4, 8, 16][rng.usize(0..3)]
    };
    let normals = normals(rng, (size * size) as usize);
    let formats = [
        NormalFormat::Rgb8,
        NormalFormat::Hilo8,
        NormalFormat::Hilo16,
        NormalFormat::Rgba16f,
    ];
    let format = formats[rng.usize(0..4)];
    let stage0 = match technique {
        Technique::Reflect => format.encode(size, &normals),
        Technique::Offset | Technique::OffsetScale => dsdt_map(size, &normals),
        _ => dsdt_one_map(size, &normals),
    };
    let mag = Texture2d {
        width: size,
        height: size,
        format: TexelFormat::R8Unorm,
        bytes: (0..size * size).map(|_| rng.u8(..)).collect(),
    };
    let cube = CubeMap::procedural([4, 8, 16][rng.usize(0..3)]);
    let env = sphere_map(&cube, [8, 16][rng.usize(0..2)]);
    let filter = |rng: &mut fastrand::Rng| [Filter::Nearest, Filter::Linear][rng.usize(0..2)];
    // One level: NEAREST between levels as the spec's GL-emulation note has it, a LINEAR
    // blend (δ = 0) at times.
    let mip = |rng: &mut fastrand::Rng| {
        if rng.u32(0..4) == 0 {
            MipMode::Linear
        } else {
            MipMode::Nearest
        }
    };
    let forms = [
        ReflectForm::Division,
        ReflectForm::Normalize,
        ReflectForm::DivisionFree,
        ReflectForm::Fp16,
    ];
    let mut program = Params::new(technique, format);
    program.reflect_form = forms[rng.usize(0..4)];
    let angle = rng.f64() * 6.3;
    let scale = 0.5 * rng.f64();
    program.offset_matrix = [
        angle.cos(),
        angle.sin(),
        -angle.sin() * 0.7,
        angle.cos() * 1.3,
    ]
    .map(|v| (v * scale) as f32);
    program.mag_scale = (rng.f64() * 2.0) as f32;
    program.mag_bias = (rng.f64() - 0.5) as f32;
    program.projective = Projective {
        stage0: rng.bool(),
        offset: rng.bool(),
    };
    let filters = [filter(rng), filter(rng), filter(rng)];
    let mut mips = [mip(rng), mip(rng), mip(rng)];
    let chains = if mipmaps {
        mips = mips.map(|_| [MipMode::Nearest, MipMode::Linear][rng.usize(0..2)]);
        let rule = if technique == Technique::Reflect && format == NormalFormat::Rgb8 {
            MipRule::UnitNormal
        } else {
            MipRule::Average
        };
        Chains::build(Some((&stage0, rule)), Some(&mag), Some(&env), Some(&cube))
    } else {
        Chains::default()
    };
    let wraps = [WRAPS[rng.usize(0..4)], WRAPS[rng.usize(0..4)]];
    let label = format!(
        "{technique:?} {format:?} {:?} filters {filters:?} mips {mips:?} wraps {wraps:?} size {size} mipmaps {mipmaps}",
        program.reflect_form
    );
    Scene {
        program,
        stage0,
        mag,
        cube,
        env,
        filters,
        mips,
        wraps,
        label,
        chains,
    }
}

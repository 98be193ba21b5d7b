//! The counterexamples the adversary found on the way, each rebuilt as a small input of its
//! own and kept: every seed of both kinds must give its tier (spec-only Pass, CTS-tolerance
//! never Fail). Each names the model fix it holds (and the bound's spec reason). The frames'
//! are in `regressions_frames.rs`.

use glam::DVec3;
use spec_adversary::{Adversary, Limits, Seed, SeedKind};
use texture_shader_model::program::{Projective, ReflectForm, Technique};
use texture_shader_model::sample::{texture2d_range, Wrap};
use texture_shader_model::texture::{CubeMap, NormalFormat, TexelFormat, Texture2d};
use texture_shader_model::{
    fragment, Filter, FragmentInputs, Levels, MipMode, Params, Precision, Textures,
};

pub fn seeds() -> Vec<Seed> {
    let mut s = Seed::family(SeedKind::Spec, 5);
    s.extend(Seed::family(SeedKind::Cts, 5));
    s
}

pub fn device() -> Precision {
    Precision::for_device(8, 8).with_mipmap_bits(6)
}

/// Every seed's fragment at `coordinates` judged: a spec-only seed must Pass, a CTS one must
/// pass the relaxed tier.
fn fragments_hold(program: Params, textures: Textures, coordinates: [[f64; 4]; 4]) {
    for seed in seeds() {
        for stream in 0..2 {
            let adversary = Adversary::new(seed);
            let draw = adversary.draw_of(program, &textures, Limits::PROFILE);
            let (inv, rgba, _) = adversary.fragment(&draw, coordinates, stream);
            let precision = match seed.kind {
                SeedKind::Spec => device(),
                SeedKind::Cts => device().relaxed(),
            };
            let answer = fragment(&FragmentInputs {
                program,
                textures,
                coordinates,
                precision,
            });
            if let Err(e) = super::fragments::judge(&answer, &inv, rgba, program.technique) {
                panic!("seed {} stream {stream}: {e}", seed.name());
            }
        }
    }
}

pub fn textures<'a>(
    stage0: Option<&'a Texture2d>,
    cube: Option<&'a CubeMap>,
    env: Option<&'a Texture2d>,
    filter: Filter,
) -> Textures<'a> {
    Textures {
        stage0,
        mag: None,
        cube,
        env,
        stage0_filter: filter,
        env_filter: filter,
        cube_filter: filter,
        stage0_wrap: Wrap::Repeat,
        env_wrap: Wrap::ClampToEdge,
        levels: Levels {
            stage0_mip: MipMode::Nearest,
            env_mip: MipMode::Nearest,
            cube_mip: MipMode::Nearest,
            ..Levels::default()
        },
    }
}

fn rgba8(width: u32, height: u32, texels: &[[u8; 4]]) -> Texture2d {
    Texture2d {
        width,
        height,
        format: TexelFormat::Rgba8Unorm,
        bytes: texels.concat(),
    }
}

/// A range of indices wider than the texture: CLAMP_TO_EDGE repeats the edge texel and
/// MIRRORED_REPEAT has a period of twice the size, so a cap at one width (right only for
/// REPEAT) dropped texels (`sample::texture2d_range`).
#[test]
fn a_wide_coordinate_range_reaches_every_texel_it_addresses() {
    let rows: Vec<[u8; 4]> = (0..16).map(|i| [16 * i as u8, 0, 0, 255]).collect();
    let tex = rgba8(4, 4, &rows);
    let (lo, hi) = texture2d_range(
        &tex,
        Wrap::ClampToEdge,
        Filter::Nearest,
        [0.9, 1.3],
        [-0.7, 1.1],
    );
    for y in 0..4 {
        let v = tex.texel(3, y)[0];
        assert!(
            lo[0] <= v && v <= hi[0],
            "clamped column 3, row {y}: {v} not in [{}, {}]",
            lo[0],
            hi[0]
        );
    }
    // Indices -2..=3 under MIRRORED_REPEAT read 1, 0, 0, 1, 2, 3: every texel but none twice
    // over one width.
    let (lo, hi) = texture2d_range(
        &tex,
        Wrap::MirroredRepeat,
        Filter::Nearest,
        [-0.4, 0.9],
        [0.1, 0.1],
    );
    for x in 0..4 {
        let v = tex.texel(x, 0)[0];
        assert!(lo[0] <= v && v <= hi[0], "mirrored column {x}: {v}");
    }
}

/// A random unit vector.
fn unit(rng: &mut fastrand::Rng) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.f64() * 2.0 - 1.0,
            rng.f64() * 2.0 - 1.0,
            rng.f64() * 2.0 - 1.0,
        );
        if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    }
}

fn log_uniform(rng: &mut fastrand::Rng, lo: f64, hi: f64) -> f64 {
    (lo.ln() + rng.f64() * (hi.ln() - lo.ln())).exp()
}

/// Texel-matrix rows: a rotation times `scale`.
fn rows(rng: &mut fastrand::Rng, scale: f64) -> [DVec3; 3] {
    let (a, b) = (unit(rng), unit(rng));
    let c = a.cross(b).normalize_or(DVec3::Z);
    [a, c.cross(a), c].map(|r| r * scale)
}

/// Reflect fragments whose rows are `rows_scale` and eye `eye_scale` (log-uniform ranges),
/// each of `n` judged for every seed (`fragments_hold`).
fn reflect_family(
    n: u64,
    format: NormalFormat,
    form: ReflectForm,
    rows_scale: [f64; 2],
    eye_scale: [f64; 2],
    wrap: Wrap,
    st: impl Fn(&mut fastrand::Rng) -> [f64; 2],
) {
    let cube = CubeMap::procedural(8);
    for k in 0..n {
        let mut rng = fastrand::Rng::with_seed(k);
        let normals: Vec<DVec3> = (0..4)
            .map(|_| (unit(&mut rng) + DVec3::Z * 1.2).normalize())
            .collect();
        let map = format.encode(2, &normals);
        let mut program = Params::new(Technique::Reflect, format);
        program.reflect_form = form;
        let filter = if rng.bool() {
            Filter::Linear
        } else {
            Filter::Nearest
        };
        let mut t = textures(Some(&map), Some(&cube), None, filter);
        t.stage0_wrap = wrap;
        let scale = log_uniform(&mut rng, rows_scale[0], rows_scale[1]);
        let m = rows(&mut rng, scale);
        let e = unit(&mut rng) * log_uniform(&mut rng, eye_scale[0], eye_scale[1]);
        let [s0, t0] = st(&mut rng);
        fragments_hold(
            program,
            t,
            [
                [s0, t0, 0.0, 1.0],
                [m[0].x, m[0].y, m[0].z, e.x],
                [m[1].x, m[1].y, m[1].z, e.y],
                [m[2].x, m[2].y, m[2].z, e.z],
            ],
        );
    }
}

/// The fp16 formulation with tiny texel-matrix rows: N'.N' underflows fp16's range, so R
/// carries fp16's error, not the fp32 corners' 2^-18 (`verify::reflect_directions` hands fp16
/// to the interval enclosure).
#[test]
fn fp16_reflect_with_tiny_rows_is_bounded_by_its_own_arithmetic() {
    reflect_family(
        300,
        NormalFormat::Rgba16f,
        ReflectForm::Fp16,
        [1e-5, 1e-3],
        [1e-2, 10.0],
        Wrap::Repeat,
        |r| [r.f64(), r.f64()],
    );
}

/// fp16 products past 65504 in a partial sum, though the whole N'.E may be small: the dot
/// product is unbounded in some order (`interval::dot`), and the guard's -E is the fp32 E.
#[test]
fn fp16_partial_sums_that_overflow_take_the_guard() {
    reflect_family(
        300,
        NormalFormat::Hilo16,
        ReflectForm::Fp16,
        [10.0, 100.0],
        [1e3, 1e4],
        Wrap::Repeat,
        |r| [r.f64(), r.f64()],
    );
}

/// A texel box that reaches the origin (the border colour's zero normal): R takes every
/// direction there, which the box's corners do not bound (`verify::curvature` hands it to the
/// interval enclosure).
#[test]
fn a_normal_box_at_the_origin_takes_every_direction() {
    reflect_family(
        300,
        NormalFormat::Rgba16f,
        ReflectForm::Normalize,
        [0.5, 2.0],
        [0.1, 10.0],
        Wrap::Border([0.0, 0.0, 0.0, 1.0]),
        |r| {
            // Outside the map, or half a texel from its edge.
            [[-0.5, -0.1, 1.1][r.usize(0..3)] + 0.2 * r.f64(), r.f64()]
        },
    );
}

/// A projective stage 0: s and q are each interpolated (4 ULP) before OpFDiv's 2.5, so the
/// quotient may cross a 1/256 weight step that the exact quotient sits on
/// (`verify::stage0_st`).
#[test]
fn a_projective_quotient_on_a_weight_step_may_snap_either_way() {
    let cube = CubeMap::procedural(8);
    let env = texture_shader_model::texture::sphere_map(&cube, 8);
    for k in 0..300u64 {
        let mut rng = fastrand::Rng::with_seed(k);
        let texels: Vec<u8> = (0..16).map(|_| rng.u8(..)).collect();
        let map = Texture2d {
            width: 2,
            height: 2,
            format: TexelFormat::Rgba8Snorm,
            bytes: texels,
        };
        let mut program = Params::new(Technique::DotTexture2d, NormalFormat::Rgb8);
        program.projective = Projective {
            stage0: true,
            offset: false,
        };
        let q = log_uniform(&mut rng, 0.2, 5.0);
        // s/q * 2 - 0.5 and t/q * 2 - 0.5 a few ULP (more than the 4 of one interpolation,
        // fewer than the 10.5 of two and a division) from a 1/256 step of the weight.
        let step = |rng: &mut fastrand::Rng| {
            let exact = (f64::from(rng.u32(0..4)) + 0.5 + f64::from(rng.u32(1..256)) / 256.0) / 2.0;
            let ulps = 5.0 + 5.0 * rng.f64();
            let side = if rng.bool() { 1.0 } else { -1.0 };
            exact + side * ulps * f64::from(f32::EPSILON) * exact.abs().max(1.0)
        };
        let (s0, t0) = (step(&mut rng), step(&mut rng));
        let row = |rng: &mut fastrand::Rng| [rng.f64() - 0.5, rng.f64() - 0.5, rng.f64(), 0.0];
        fragments_hold(
            program,
            textures(Some(&map), None, Some(&env), Filter::Linear),
            [
                [s0 * q, t0 * q, 0.0, q],
                row(&mut rng),
                row(&mut rng),
                [0.0; 4],
            ],
        );
    }
}

/// HILO near the rim of the unit disc, blended (a LINEAR mipmap on one level): z =
/// sqrt(1 - x^2 - y^2) bends hard there, so R over the texel box leaves the corners' hull by
/// a curvature the model bounds (`verify::curvature`).
#[test]
fn hilo_at_the_rim_bends_r_beyond_the_corners() {
    let cube = CubeMap::procedural(16);
    for k in 0..300u64 {
        let mut rng = fastrand::Rng::with_seed(k);
        let normals: Vec<DVec3> = (0..4)
            .map(|_| {
                let a = rng.f64() * std::f64::consts::TAU;
                let z = log_uniform(&mut rng, 1e-3, 0.2);
                DVec3::new(a.cos(), a.sin(), z).normalize()
            })
            .collect();
        let format = [NormalFormat::Hilo8, NormalFormat::Hilo16][rng.usize(0..2)];
        let map = format.encode(2, &normals);
        let mut program = Params::new(Technique::Reflect, format);
        program.reflect_form = [
            ReflectForm::Division,
            ReflectForm::Normalize,
            ReflectForm::DivisionFree,
        ][rng.usize(0..3)];
        let mut t = textures(
            Some(&map),
            Some(&cube),
            None,
            [Filter::Nearest, Filter::Linear][rng.usize(0..2)],
        );
        t.levels.stage0_mip = MipMode::Linear;
        let m = rows(&mut rng, 1.0);
        let e = unit(&mut rng) * log_uniform(&mut rng, 0.1, 50.0);
        fragments_hold(
            program,
            t,
            [
                [rng.f64(), rng.f64(), 0.0, 1.0],
                [m[0].x, m[0].y, m[0].z, e.x],
                [m[1].x, m[1].y, m[1].z, e.y],
                [m[2].x, m[2].y, m[2].z, e.z],
            ],
        );
    }
}

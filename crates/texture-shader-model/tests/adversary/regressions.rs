//! The counterexamples the adversary found on the way, each rebuilt as a small input of its
//! own and kept: every seed of both kinds must give its tier (spec-only Pass, CTS-tolerance
//! never Fail). Each names the model fix it holds (and the bound's spec reason).

use glam::{DMat4, DVec3};
use spec_adversary::{Adversary, Geometry, Limits, Seed, SeedKind};
use texture_shader_model::freedoms::Tier;
use texture_shader_model::program::{Projective, ReflectForm, Technique};
use texture_shader_model::sample::{texture2d_range, Wrap};
use texture_shader_model::texture::{CubeMap, NormalFormat, TexelFormat, Texture2d};
use texture_shader_model::verdict::{judge, Drawn};
use texture_shader_model::{
    fragment, Filter, FragmentInputs, Geometry as ModelGeometry, Levels, MipMode, ModelFrame,
    Params, Precision, Textures, Vertex,
};

fn seeds() -> Vec<Seed> {
    let mut s = Seed::family(SeedKind::Spec, 5);
    s.extend(Seed::family(SeedKind::Cts, 5));
    s
}

fn device() -> Precision {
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

fn textures<'a>(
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
        // s/q * 2 - 0.5 and t/q * 2 - 0.5 exactly on a 1/256 step of the weight.
        let step = |rng: &mut fastrand::Rng| {
            (f64::from(rng.u32(0..4)) + 0.5 + f64::from(rng.u32(1..256)) / 256.0) / 2.0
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

/// A mesh drawn by every seed and judged as a driver's frame: spec-only Pass, CTS never Fail.
fn frames_hold(
    program: Params,
    t: Textures,
    vertices: &[Vertex],
    indices: &[u32],
    size: u32,
    cull_back: bool,
) {
    let clear = [0.25f32, 0.25, 0.25, 1.0];
    for seed in seeds() {
        let adversary = Adversary::new(seed);
        let draw = adversary.draw_of(program, &t, Limits::PROFILE);
        let frame = adversary.draw(
            &draw,
            &Geometry {
                vertices,
                indices,
                size: (size, size),
                cull_back,
                clear,
            },
        );
        let frame_at = |p: Precision| {
            ModelFrame::new(
                ModelGeometry {
                    vertices,
                    indices,
                    width: size,
                    height: size,
                    cull_back,
                },
                program,
                t,
                p,
                clear.map(f64::from),
            )
        };
        let drawn = Drawn {
            rgba: &frame.rgba,
            probes: &frame.probes,
            probe_colours_differ: false,
        };
        let v = judge(frame_at, device(), &drawn, None, t.levels.any()).verdict;
        let allowed = match seed.kind {
            SeedKind::Spec => v.tier == Tier::Pass,
            SeedKind::Cts => v.tier != Tier::Fail,
        };
        assert!(allowed, "seed {}: {v:?}", seed.name());
    }
}

/// Vertices of a quad in perspective: `tc` gives each corner's four coordinate sets.
fn quad(model: DMat4, tc: impl Fn(f64, f64) -> [[f32; 4]; 4]) -> (Vec<Vertex>, Vec<u32>) {
    let projection = DMat4::perspective_rh(1.0, 1.0, 0.1, 20.0);
    let vertices = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
        .map(|(u, v)| {
            let p = model.transform_point3(DVec3::new(2.0 * u - 1.0, 2.0 * v - 1.0, 0.0));
            let clip = projection * p.extend(1.0);
            Vertex {
                clip: clip.to_array().map(|c| c as f32),
                tc: tc(u, v),
            }
        })
        .to_vec();
    (vertices, vec![0, 1, 2, 0, 2, 3])
}

/// Coordinates that do not change over the quad: textureQueryLod's λ is log2(0) = -inf, which
/// the LOD probes judge, not the stage values (`bounds::probe_pixel`).
#[test]
fn a_constant_coordinate_reports_an_infinite_lambda() {
    let map = NormalFormat::Rgb8.encode(4, &[DVec3::Z; 16]);
    let cube = CubeMap::procedural(8);
    let program = Params::new(Technique::Reflect, NormalFormat::Rgb8);
    let t = textures(Some(&map), Some(&cube), None, Filter::Linear);
    let (v, i) = quad(
        DMat4::from_translation(DVec3::new(0.0, 0.0, -3.0)),
        |_, _| {
            [
                [0.3, 0.3, 0.0, 1.0],
                [1.0, 0.0, 0.0, 0.2],
                [0.0, 1.0, 0.0, 0.1],
                [0.0, 0.0, 1.0, 2.0],
            ]
        },
    );
    frames_hold(program, t, &v, &i, 16, false);
}

/// An edge-on triangle in front of another: its area's sign, and so its culling, is another
/// implementation's call (`raster::set_up_triangles`), and where it is only near an edge the
/// triangle behind it may show (`raster::resolve`).
#[test]
fn an_edge_on_triangle_may_be_culled_and_what_is_behind_it_shown() {
    let cube = CubeMap::procedural(8);
    let program = Params::new(Technique::PerVertex, NormalFormat::Rgb8);
    let t = textures(None, Some(&cube), None, Filter::Linear);
    let v = |x: f32, y: f32, z: f32, r: [f32; 3]| Vertex {
        clip: [x, y, z, 1.0],
        tc: [[r[0], r[1], r[2], 1.0], [0.0; 4], [0.0; 4], [0.0; 4]],
    };
    let behind = [
        v(-1.0, -1.0, 0.9, [1.0, 0.1, 0.2]),
        v(1.0, -1.0, 0.9, [0.2, 1.0, 0.1]),
        v(0.0, 1.0, 0.9, [0.1, 0.2, -1.0]),
    ];
    // A sliver: its apex a hair off the line through the other two.
    let sliver = [
        v(-1.0, -0.9, 0.2, [-1.0, 0.0, 0.3]),
        v(1.0, 0.9, 0.2, [0.0, -1.0, 0.3]),
        v(0.0, 0.0015, 0.2, [0.3, 0.3, 1.0]),
    ];
    let vertices: Vec<Vertex> = behind.into_iter().chain(sliver).collect();
    frames_hold(program, t, &vertices, &[0, 1, 2, 3, 4, 5], 32, true);
}

/// Fine derivatives give each pixel of a quad its own stage-0 λ: near a level boundary a
/// NEAREST mipmap reads one level at a pixel and the next at its neighbour
/// (`quad::dependent_derivatives`), and a truncating rasterizer's planes move a quad pixel's
/// NEAREST texel across a boundary (the quad's ten evaluation slots).
#[test]
fn a_quad_may_read_two_levels_and_two_texels() {
    let mut rng = fastrand::Rng::with_seed(5);
    let normals = super::fixtures::normals(&mut rng, 256);
    let dsdt = texture_shader_model::texture::dsdt_map(16, &normals);
    let cube = CubeMap::procedural(8);
    let env = texture_shader_model::texture::sphere_map(&cube, 8);
    let chains = texture_shader_model::texture::mip::Chains::build(
        Some((&dsdt, texture_shader_model::texture::mip::MipRule::Average)),
        None,
        Some(&env),
        None,
    );
    let program = Params::new(Technique::Offset, NormalFormat::Rgb8);
    let mut t = textures(Some(&dsdt), None, Some(&env), Filter::Nearest);
    t.env_filter = Filter::Linear;
    t.levels = Levels {
        stage0: &chains.stage0,
        env: &chains.env,
        stage0_mip: MipMode::Nearest,
        env_mip: MipMode::Linear,
        ..t.levels
    };
    // A flat quad: the offset stage's base is the same everywhere, so (s', t') moves only with
    // the DSDT texels.
    let model = DMat4::from_translation(DVec3::new(0.0, 0.0, -3.0)) * DMat4::from_rotation_x(1.1);
    let (v, i) = quad(model, |u, w| {
        [
            [(u * 3.0) as f32, (w * 3.0) as f32, 0.0, 1.0],
            [0.4, 0.6, 0.0, 1.0],
            [0.0; 4],
            [0.0; 4],
        ]
    });
    frames_hold(program, t, &v, &i, 32, false);
}

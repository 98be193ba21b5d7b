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
        if std::env::var("REGRESSION_DEBUG").is_ok() && v.tier == Tier::Fail {
            let r = texture_shader_model::raster::Raster::new(
                vertices,
                indices,
                size,
                size,
                8,
                cull_back,
                2.0 / 256.0,
            );
            for tr in &r.triangles {
                println!(
                    "model tri {:?} p {:?} area2 {} doubt {} culled {} tilt {}",
                    tr.vertices,
                    tr.p,
                    tr.area2,
                    tr.culling_in_doubt,
                    tr.culled_here,
                    tr.snap_tilt(8)
                );
            }
            let c = r.at(7, 7);
            println!(
                "nominal {:?} alts {:?} bg {}",
                c.nominal.map(|f| (f.triangle, f.edge_distance, f.covered)),
                c.alternatives
                    .iter()
                    .map(|f| (f.triangle, f.edge_distance))
                    .collect::<Vec<_>>(),
                c.background_possible
            );
            let tris = spec_adversary::raster::set_up(
                (seed, u64::MAX),
                adversary.raster,
                vertices,
                indices,
                (size, size),
                (8, cull_back),
            );
            for tr in &tris {
                println!(
                    "adv tri {:?} snapped {:?} covers {}",
                    tr.v,
                    tr.snapped,
                    tr.covers(adversary.raster, 7, 7)
                );
            }
            let at = (7 * size + 7) as usize * 4;
            println!(
                "rgba {:?} probe {:?}",
                &frame.rgba[at..at + 4],
                frame.probes[3][at / 4]
            );
            let m = frame_at(device());
            println!(
                "candidates {:?} reference {:?}",
                m.candidates(7, 7),
                &m.reference[at..at + 4]
            );
        }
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

/// A frame family: `n` frames, each from `make(rng)`, every seed judged (`frames_hold`).
fn frame_family(
    n: u64,
    size: u32,
    make: impl Fn(&mut fastrand::Rng) -> (super::fixtures::Scene, super::meshes::Mesh),
) {
    for k in 0..n {
        let mut rng = fastrand::Rng::with_seed(k);
        let (scene, mesh) = make(&mut rng);
        frames_hold(
            scene.program,
            scene.textures(),
            &mesh.vertices,
            &mesh.indices,
            size,
            mesh.cull_back,
        );
    }
}

/// Triangles of a pixel or two under a LINEAR mipmap: a truncating rasterizer's planes tilt
/// the quad's derivatives by up to 2√2 ε L / |det E| (`quad::snap_tilt`).
#[test]
fn small_triangles_tilt_the_derivatives() {
    frame_family(6, 32, |rng| {
        let mut scene = super::fixtures::mipmapped(rng, Technique::Reflect);
        scene.mips = [MipMode::Linear; 3];
        (scene, super::meshes::mesh(rng, Technique::Reflect, 2))
    });
}

/// Stage 0 NEAREST with a NEAREST mipmap under the offset techniques: (s', t') moves where a
/// quad pixel reads another level (`quad::dependent_derivatives`) or, on another rasterizer's
/// planes, another texel (the quad's ten evaluation slots).
#[test]
fn a_quad_may_read_two_levels_and_two_texels_of_stage0() {
    frame_family(24, 32, |rng| {
        let technique = [Technique::Offset, Technique::OffsetScale][rng.usize(0..2)];
        let mut scene = super::fixtures::mipmapped(rng, technique);
        scene.filters[0] = Filter::Nearest;
        scene.mips[0] = MipMode::Nearest;
        scene.mips[1] = MipMode::Linear;
        let kind = rng.usize(0..2);
        (scene, super::meshes::mesh(rng, technique, kind))
    });
}

/// Window position (x, y) in pixels of a `size` square framebuffer as a clip position at depth
/// `z` (w = 1).
fn at_pixel(x: f64, y: f64, z: f32, size: u32) -> [f32; 4] {
    let n = f64::from(size);
    [
        (2.0 * x / n - 1.0) as f32,
        (2.0 * y / n - 1.0) as f32,
        z,
        1.0,
    ]
}

/// Per-vertex reflection over two triangles: a large one behind, and `front` (three window
/// positions) in front, each vertex's direction its own.
fn two_layers(front: [[f64; 2]; 3], size: u32) -> Vec<Vertex> {
    let v = |p: [f32; 4], r: [f32; 3]| Vertex {
        clip: p,
        tc: [[r[0], r[1], r[2], 1.0], [0.0; 4], [0.0; 4], [0.0; 4]],
    };
    let n = f64::from(size);
    vec![
        v(at_pixel(-n, -n, 0.9, size), [1.0, 0.1, 0.2]),
        v(at_pixel(3.0 * n, -n, 0.9, size), [0.2, 1.0, 0.1]),
        v(at_pixel(-n, 3.0 * n, 0.9, size), [0.1, 0.2, -1.0]),
        v(
            at_pixel(front[0][0], front[0][1], 0.2, size),
            [-1.0, 0.0, 0.3],
        ),
        v(
            at_pixel(front[1][0], front[1][1], 0.2, size),
            [0.0, -1.0, 0.3],
        ),
        v(
            at_pixel(front[2][0], front[2][1], 0.2, size),
            [0.3, 0.3, 1.0],
        ),
    ]
}

/// A front triangle whose edge runs a hair from a row of pixel centres: where it is only near
/// an edge the triangle behind may show, an alternative beside the front one
/// (`raster::resolve`).
#[test]
fn what_is_behind_a_near_edge_fragment_may_show() {
    let cube = CubeMap::procedural(8);
    let program = Params::new(Technique::PerVertex, NormalFormat::Rgb8);
    let t = textures(None, Some(&cube), None, Filter::Linear);
    for k in 0..40u64 {
        let mut rng = fastrand::Rng::with_seed(k);
        let y = 8.5 + (rng.f64() - 0.5) * 0.008;
        let (x0, x1) = (1.0 + rng.f64(), 14.0 + rng.f64());
        let apex = [rng.f64() * 16.0, y + 4.0 + rng.f64() * 3.0];
        let vertices = two_layers([[x0, y], [x1, y + (rng.f64() - 0.5) * 0.004], apex], 16);
        frames_hold(program, t, &vertices, &[0, 1, 2, 3, 4, 5], 16, false);
    }
}

/// A sliver nearly edge-on in front of another triangle: the sign of its area, and so its
/// culling, is another implementation's call (`raster::set_up_triangles`).
#[test]
fn an_edge_on_triangle_may_be_culled_or_drawn() {
    let cube = CubeMap::procedural(8);
    let program = Params::new(Technique::PerVertex, NormalFormat::Rgb8);
    let t = textures(None, Some(&cube), None, Filter::Linear);
    for k in 0..40u64 {
        let mut rng = fastrand::Rng::with_seed(k);
        let (a, b) = (
            [1.0 + rng.f64(), 2.0 + rng.f64()],
            [14.0 + rng.f64(), 13.0 + rng.f64()],
        );
        // The apex a hair off the line through a and b, on either side.
        let m = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        let off = (rng.f64() - 0.5) * 0.004;
        let vertices = two_layers([a, b, [m[0] - off, m[1] + off]], 16);
        frames_hold(program, t, &vertices, &[0, 1, 2, 3, 4, 5], 16, true);
    }
}

/// Bumpy normals under a LINEAR mipmap at 64 x 64: each pixel's blend weight may step by
/// 4 · 2^-mipmapPrecisionBits from its neighbour's, which moves R's differences by that times
/// the levels' distance (`quad::blend_steps`).
#[test]
fn a_blend_weight_steps_between_neighbours() {
    frame_family(4, 64, |rng| {
        let mut scene = super::fixtures::mipmapped(rng, Technique::Reflect);
        scene.mips = [MipMode::Linear; 3];
        scene.filters = [Filter::Linear; 3];
        (scene, super::meshes::mesh(rng, Technique::Reflect, 0))
    });
}

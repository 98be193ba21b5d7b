//! The counterexamples the adversary found in whole frames (`regressions.rs` has the
//! fragments'), each a small mesh of its own: every seed of both kinds must give its tier.

use glam::{DMat4, DVec3};
use spec_adversary::{Adversary, Geometry, Limits, SeedKind};
use texture_shader_model::freedoms::Tier;
use texture_shader_model::program::Technique;
use texture_shader_model::texture::{CubeMap, NormalFormat};
use texture_shader_model::verdict::{judge, Drawn};
use texture_shader_model::{
    Filter, Geometry as ModelGeometry, MipMode, ModelFrame, Params, Precision, Textures, Vertex,
};

use super::regressions::{device, seeds, textures};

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

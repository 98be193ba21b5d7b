//! Geometry for the adversary's frames: a tilted quad, a sphere and a torus (from coarse to
//! sub-pixel triangles) in perspective at 32 x 32, each vertex's texture coordinates set up in
//! f64 as the paper's vertex program would (texel-matrix rows and the eye vector, the per-vertex
//! reflection, the sphere-map coordinates, the 2 x 2 matrix rows), then stored as f32.

use glam::{DMat3, DMat4, DVec3};
use texture_shader_model::program::Technique;
use texture_shader_model::{ObjectVertex, SetupBlock, Vertex};

/// A mesh ready to draw.
pub struct Mesh {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub cull_back: bool,
    pub label: String,
    /// The GPU set-up's inputs (glsl/setup.vert), where the vertex stage draws this mesh.
    pub setup: Option<(SetupBlock, Vec<ObjectVertex>)>,
}

fn columns4(m: DMat4) -> [[f32; 4]; 4] {
    m.to_cols_array_2d().map(|c| c.map(|v| v as f32))
}

fn columns3(m: DMat3) -> [[f32; 4]; 3] {
    m.to_cols_array_2d()
        .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32, 0.0])
}

/// A point of a surface with its frame and texture coordinates.
struct Point {
    p: DVec3,
    t: DVec3,
    b: DVec3,
    n: DVec3,
    uv: [f64; 2],
}

fn surface(kind: usize, u: f64, v: f64) -> Point {
    use std::f64::consts::TAU;
    match kind {
        0 => Point {
            p: DVec3::new(2.0 * u - 1.0, 2.0 * v - 1.0, 0.0),
            t: DVec3::X,
            b: DVec3::Y,
            n: DVec3::Z,
            uv: [u, v],
        },
        1 => {
            let (th, ph) = (TAU * u, std::f64::consts::PI * (0.02 + 0.96 * v));
            let n = DVec3::new(ph.sin() * th.cos(), ph.sin() * th.sin(), ph.cos());
            let t = DVec3::new(-th.sin(), th.cos(), 0.0);
            Point {
                p: n,
                t,
                b: n.cross(t),
                n,
                uv: [u, v],
            }
        }
        _ => {
            let (th, ph) = (TAU * u, TAU * v);
            let (r0, r1) = (0.7, 0.3);
            let c = DVec3::new(th.cos(), th.sin(), 0.0);
            let n = c * ph.cos() + DVec3::Z * ph.sin();
            let t = DVec3::new(-th.sin(), th.cos(), 0.0);
            Point {
                p: c * r0 + n * r1,
                t,
                b: n.cross(t),
                n,
                uv: [u, v],
            }
        }
    }
}

fn f32x4(v: [f64; 4]) -> [f32; 4] {
    v.map(|c| c as f32)
}

/// A mesh of surface `kind` (0 quad, 1 sphere, 2 torus) for `technique`.
pub fn mesh(rng: &mut fastrand::Rng, technique: Technique, kind: usize) -> Mesh {
    let segments: [u32; 2] = match kind {
        0 => [[1, 1], [4, 4]][rng.usize(0..2)],
        1 => [[8, 6], [24, 16]][rng.usize(0..2)],
        _ => [[12, 6], [48, 24]][rng.usize(0..2)],
    };
    let angle = |rng: &mut fastrand::Rng| (rng.f64() * 2.0 - 1.0) * 1.4;
    let model = DMat4::from_translation(DVec3::new(
        0.3 * (rng.f64() - 0.5),
        0.3 * (rng.f64() - 0.5),
        -3.0 - rng.f64(),
    )) * DMat4::from_rotation_x(angle(rng))
        * DMat4::from_rotation_y(angle(rng))
        * DMat4::from_scale(DVec3::splat(0.6 + rng.f64()));
    let projection = DMat4::perspective_rh(1.0, 1.0, 0.1, 20.0);
    let normal_matrix = DMat3::from_mat4(model).inverse().transpose();
    let repeat = [0.5, 1.0, 3.0, 17.0][rng.usize(0..4)];
    let q = if rng.bool() { 1.0 } else { 0.5 + rng.f64() };
    let half = 0.5;
    let gpu = rng.u32(0..4) == 0;
    // The GPU set-up writes stage 0's (s, t, 0, 1) and no projective offset: q = 1 there.
    let q = if gpu { 1.0 } else { q };
    let mut vertices = Vec::new();
    let mut object = Vec::new();
    for j in 0..=segments[1] {
        for i in 0..=segments[0] {
            let (u, v) = (
                f64::from(i) / f64::from(segments[0]),
                f64::from(j) / f64::from(segments[1]),
            );
            let s = surface(kind, u, v);
            let pe = model.transform_point3(s.p);
            let clip = projection * pe.extend(1.0);
            let [te, be, ne] = [s.t, s.b, s.n].map(|c| normal_matrix * c);
            let tc0 = [s.uv[0] * repeat * q, s.uv[1] * repeat * q, 0.0, q];
            let tc = match technique {
                Technique::Reflect => {
                    let e = -pe;
                    [
                        tc0,
                        [te.x, be.x, ne.x, e.x],
                        [te.y, be.y, ne.y, e.y],
                        [te.z, be.z, ne.z, e.z],
                    ]
                }
                Technique::PerVertex => {
                    let (uu, nn) = (pe.normalize(), ne.normalize());
                    let r = uu - 2.0 * nn * nn.dot(uu);
                    [[r.x, r.y, r.z, 1.0], [0.0; 4], [0.0; 4], [0.0; 4]]
                }
                Technique::Offset | Technique::OffsetScale => {
                    let nn = ne.normalize();
                    [
                        tc0,
                        [(0.5 + half * nn.x) * q, (0.5 + half * nn.y) * q, 0.0, q],
                        [0.0; 4],
                        [0.0; 4],
                    ]
                }
                Technique::DotTexture2d => {
                    let k = half / ne.length();
                    let nn = ne.normalize();
                    let (tt, bb) = (te * k, be * k);
                    [
                        tc0,
                        [tt.x, bb.x, 0.5 + half * nn.x, 0.0],
                        [tt.y, bb.y, 0.5 + half * nn.y, 0.0],
                        [0.0; 4],
                    ]
                }
            };
            vertices.push(Vertex {
                clip: f32x4(clip.to_array()),
                tc: tc.map(f32x4),
            });
            let w = |v: DVec3, last: f64| f32x4([v.x, v.y, v.z, last]);
            object.push(ObjectVertex {
                position: w(s.p, 1.0),
                st: f32x4(tc0),
                tangent: w(s.t, 0.0),
                binormal: w(s.b, 0.0),
                normal: w(s.n, 0.0),
            });
        }
    }
    let mut indices = Vec::new();
    let row = segments[0] + 1;
    for j in 0..segments[1] {
        for i in 0..segments[0] {
            let a = j * row + i;
            indices.extend([a, a + 1, a + row + 1, a, a + row + 1, a + row]);
        }
    }
    let setup = gpu.then(|| {
        let block = SetupBlock {
            env: [half as f32, 0.0, 0.0, 0.0],
            modelview: columns4(model),
            projection: columns4(projection),
            normal_matrix: columns3(normal_matrix),
            to_cube: columns3(DMat3::IDENTITY),
            control: [[0.0; 4]; 16],
        };
        (block, object)
    });
    Mesh {
        vertices,
        indices,
        cull_back: kind != 0,
        label: format!(
            "surface {kind} segments {segments:?} repeat {repeat} q {q} gpu set-up {gpu}"
        ),
        setup,
    }
}

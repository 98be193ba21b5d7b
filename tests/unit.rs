//! CPU-only tests of the model's parts (the comparator's are in tests/comparator.rs).

use glam::DVec3;
use model::raster::{interpolate, Raster};
use model::sample::candidate_faces;
use model::texture::{face_coords, select_face};
use model::texture::{face_direction, CubeMap, HeightField, NormalFormat};
use model::Vertex;
use model::{decode_normal, reflect_cube_dir};
use reflectbump::scene::{Scene, SceneKind};

#[test]
fn rgb8_normals_round_trip_within_half_a_step() {
    let normals = HeightField::procedural(64, 3).normals(2.0);
    let tex = NormalFormat::Rgb8.encode(64, &normals);
    for (i, n) in normals.iter().enumerate() {
        let texel = tex.format.decode(&tex.bytes, i * 4);
        let d = decode_normal::<f64>(NormalFormat::Rgb8, texel);
        // (n + 1) * 127.5 rounded: |2c/255 - 1 - n| <= 1/255.
        for (k, v) in [n.x, n.y, n.z].iter().enumerate() {
            assert!((d[k] - v).abs() <= 1.0 / 255.0 + 1e-12, "{n:?} -> {d:?}");
        }
    }
}

#[test]
fn hilo16_normals_round_trip_and_rebuild_z() {
    let normals = HeightField::procedural(64, 4).normals(2.0);
    let tex = NormalFormat::Hilo16.encode(64, &normals);
    for (i, n) in normals.iter().enumerate() {
        let texel = tex.format.decode(&tex.bytes, i * 4);
        let d = decode_normal::<f64>(NormalFormat::Hilo16, texel);
        assert!((d[0] - n.x).abs() <= 0.5 / 32767.0 + 1e-12);
        assert!((d[1] - n.y).abs() <= 0.5 / 32767.0 + 1e-12);
        // z = sqrt(1 - x^2 - y^2): its error is (x dx + y dy) / z, small for z well above 0.
        assert!((d[2] - n.z).abs() <= 2.0 / 32767.0 / n.z, "{n:?} -> {d:?}");
    }
    // The rim: hi^2 + lo^2 > 1 clamps z to 0 instead of giving NaN.
    let d = decode_normal::<f32>(NormalFormat::Hilo16, [0.8, 0.8, 0.0, 1.0]);
    assert_eq!(d[2], 0.0);
}

#[test]
fn cube_face_table_follows_the_spec() {
    // Vulkan "Cube Map Face Selection": +X: sc = -rz, tc = -ry, ma = rx.
    let r = [1.0, 0.2, 0.3];
    assert_eq!(select_face(r), 0);
    let st = face_coords(0, r);
    assert!(
        (st[0] - 0.35).abs() < 1e-12 && (st[1] - 0.4).abs() < 1e-12,
        "{st:?}"
    );
    // -Z: sc = -rx, tc = -ry.
    let r = [0.5, -0.25, -1.0];
    assert_eq!(select_face(r), 5);
    let st = face_coords(5, r);
    assert!(
        (st[0] - 0.25).abs() < 1e-12 && (st[1] - 0.625).abs() < 1e-12,
        "{st:?}"
    );
    // Every face: the centre of each texel maps back to itself.
    for face in 0..6 {
        for (sc, tc) in [(-0.9, -0.9), (0.3, -0.7), (0.8, 0.6), (0.0, 0.0)] {
            let d = face_direction(face, sc, tc).to_array();
            assert_eq!(select_face(d), face);
            let st = face_coords(face, d);
            assert!((st[0] - (sc + 1.0) / 2.0).abs() < 1e-12);
            assert!((st[1] - (tc + 1.0) / 2.0).abs() < 1e-12);
        }
    }
}

#[test]
fn cube_ties_prefer_z_then_y_and_candidates_cover_them() {
    assert_eq!(select_face([1.0, 1.0, 1.0]), 4);
    assert_eq!(select_face([1.0, 1.0, 0.5]), 2);
    assert_eq!(select_face([-1.0, 0.5, -1.0]), 5);
    // -0.0 selects the negative face (sign bit), as lavapipe does.
    assert_eq!(select_face([0.0, 0.0, -0.0]), 5);
    let mut faces = candidate_faces([1.0, 1.0, 1.0], 1e-6);
    faces.sort();
    assert_eq!(faces, vec![0, 2, 4]);
    assert_eq!(candidate_faces([1.0, 0.5, 0.2], 1e-6), vec![0]);
}

#[test]
fn seamless_cube_footprint_crosses_to_the_neighbour_face() {
    use model::sample::{cube_linear, Axis};
    // A cube whose every texel encodes its own face and position.
    let size = 8u32;
    let faces = std::array::from_fn(|f| {
        (0..size * size)
            .flat_map(|i| {
                [
                    f as u8 * 40,
                    (i % size) as u8 * 30,
                    (i / size) as u8 * 30,
                    255,
                ]
            })
            .collect()
    });
    let cube = CubeMap { size, faces };
    // On +X at s just below 0: half the footprint comes from +Z's right column (sc = -rz on +X
    // means s = 0 borders +Z), at the same row.
    let s = Axis::linear(0.1 / size as f64, size);
    let t = Axis::linear(4.5 / size as f64, size);
    assert_eq!(s.i0, -1);
    let (c, corner) = cube_linear(
        &cube,
        0,
        Axis { i0: -1, frac: 0.5 },
        Axis {
            i0: t.i0,
            frac: 0.0,
        },
    );
    assert!(!corner);
    let own = cube.texel(0, 0, 4);
    let neighbour = cube.texel(4, size - 1, 4);
    for k in 0..4 {
        assert!(
            (c[k] - (own[k] + neighbour[k]) / 2.0).abs() < 1e-12,
            "{c:?}"
        );
    }
    // A footprint off both axes needs a corner texel.
    let (_, corner) = cube_linear(
        &cube,
        0,
        Axis { i0: -1, frac: 0.5 },
        Axis { i0: -1, frac: 0.5 },
    );
    assert!(corner);
}

#[test]
fn reflect_formula_matches_hand_computed_cases() {
    let r = reflect_cube_dir([0.0f64, 0.0, 1.0], [1.0, 0.0, 1.0]);
    assert_eq!(r, [-1.0, 0.0, 1.0]);
    // Degree 0 in n: scaling or negating n changes nothing.
    assert_eq!(
        reflect_cube_dir([0.0f64, 0.0, -3.0], [1.0, 0.0, 1.0]),
        [-1.0, 0.0, 1.0]
    );
    // Degree 1 in e.
    assert_eq!(
        reflect_cube_dir([0.0f64, 0.0, 1.0], [2.0, 0.0, 2.0]),
        [-2.0, 0.0, 2.0]
    );
    // An unnormalized n at 45 degrees: n.e = 1, n.n = 2, k = 1.
    assert_eq!(
        reflect_cube_dir([0.0f64, 1.0, 1.0], [0.0, 0.0, 1.0]),
        [0.0, 1.0, 0.0]
    );
}

fn vertex(x: f32, y: f32, w: f32, attr: [f32; 4]) -> Vertex {
    Vertex {
        clip: [x * w, y * w, 0.5 * w, w],
        tc: [attr; 4],
    }
}

#[test]
fn top_left_rule_covers_a_shared_edge_exactly_once() {
    // A square whose diagonal passes exactly through pixel centres.
    let (w, h) = (16u32, 16u32);
    let v = |px: f32, py: f32| {
        vertex(
            px / w as f32 * 2.0 - 1.0,
            py / h as f32 * 2.0 - 1.0,
            1.0,
            [0.0; 4],
        )
    };
    let vertices = [v(0.5, 0.5), v(12.5, 0.5), v(12.5, 12.5), v(0.5, 12.5)];
    // Both windings, so culling keeps both triangles whichever way is front.
    for indices in [[0u32, 1, 2, 0, 2, 3], [0, 2, 1, 0, 3, 2]] {
        let raster = Raster::new(&vertices, &indices, w, h, 8, false, 0.0);
        for y in 0..h {
            for x in 0..w {
                let cov = raster.at(x, y);
                let count = usize::from(cov.nominal.is_some()) + cov.alternatives.len();
                // Centres on the left (x = 0.5) and top (y = 0.5) edges belong to the square,
                // those on the right and bottom edges (12.5) do not.
                let inside = x < 12 && y < 12;
                assert_eq!(
                    count,
                    usize::from(inside),
                    "pixel ({x},{y}) covered {count} times"
                );
            }
        }
        // Pixel centres on the shared diagonal are covered by exactly one triangle.
        for i in 1..12 {
            assert!(
                raster.at(i, i).nominal.is_some(),
                "diagonal pixel {i} uncovered"
            );
        }
    }
}

#[test]
fn perspective_interpolation_reproduces_the_eye_vector() {
    // The quad scene's q coordinates are e = -(eye-space position), which is affine in the
    // position, so perspective-correct interpolation must give exactly -p at each fragment:
    // projecting -e must land on the pixel centre.
    let scene = Scene::preset(SceneKind::Quad, NormalFormat::Rgb8, 64, 64);
    let mesh = scene.mesh();
    let vertices = scene.vertices(&mesh);
    let raster = Raster::new(&vertices, &mesh.indices, 64, 64, 8, true, 0.0);
    let projection = scene.camera.projection(1.0);
    let mut checked = 0;
    for y in 0..64 {
        for x in 0..64 {
            if let Some(f) = raster.at(x, y).nominal {
                let tc = interpolate(&vertices, &raster.triangles[f.triangle], f.bary);
                let eye = -DVec3::new(tc[1][3], tc[2][3], tc[3][3]);
                let clip = projection * eye.extend(1.0);
                let px = (clip.x / clip.w * 0.5 + 0.5) * 64.0;
                let py = (clip.y / clip.w * 0.5 + 0.5) * 64.0;
                // f32 vertex data and 1/256-pixel snapping bound the difference.
                assert!((px - (x as f64 + 0.5)).abs() < 0.02, "x {px} vs {x}");
                assert!((py - (y as f64 + 0.5)).abs() < 0.02, "y {py} vs {y}");
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "only {checked} pixels covered");
}

#[test]
fn bindings_match_glsl() {
    use reflectbump::render::*;
    let glsl = include_str!("../glsl/include/bindings.glsl");
    let define = |name: &str| -> i64 {
        glsl.lines()
            .find_map(|l| {
                l.strip_prefix("#define ")?
                    .strip_prefix(name)?
                    .trim()
                    .parse()
                    .ok()
            })
            .unwrap_or_else(|| panic!("{name} not defined in bindings.glsl"))
    };
    assert_eq!(
        define("BINDING_STAGE0_TEXTURE"),
        i64::from(BINDING_STAGE0_TEXTURE)
    );
    assert_eq!(define("BINDING_ENV_CUBE"), i64::from(BINDING_ENV_CUBE));
    assert_eq!(define("LOCATION_POSITION"), i64::from(LOCATION_POSITION));
    assert_eq!(define("LOCATION_TEXCOORD0"), i64::from(LOCATION_TEXCOORD0));
    assert_eq!(define("SPEC_NORMAL_FORMAT"), i64::from(SPEC_NORMAL_FORMAT));
    assert_eq!(
        define("NORMAL_FORMAT_RGB8_EXPAND"),
        i64::from(NORMAL_FORMAT_RGB8_EXPAND)
    );
    assert_eq!(
        define("NORMAL_FORMAT_SIGNED_HILO16"),
        i64::from(NORMAL_FORMAT_SIGNED_HILO16)
    );
    for (name, value) in [
        ("NORMAL_FORMAT_FLOAT", NORMAL_FORMAT_FLOAT),
        ("SPEC_OFFSET_SCALE", SPEC_OFFSET_SCALE as i32),
        ("SPEC_REFLECT_FORM", SPEC_REFLECT_FORM as i32),
        ("SPEC_GUARD", SPEC_GUARD as i32),
        ("REFLECT_FORM_DIVISION", REFLECT_FORM_DIVISION),
        ("REFLECT_FORM_NORMALIZE", REFLECT_FORM_NORMALIZE),
        ("REFLECT_FORM_DIVISION_FREE", REFLECT_FORM_DIVISION_FREE),
        ("BINDING_ENV_2D", BINDING_ENV_2D as i32),
        ("BINDING_MAG", BINDING_MAG as i32),
        ("BINDING_SETUP", BINDING_SETUP as i32),
        ("BINDING_VERTEX_PROBE", BINDING_VERTEX_PROBE as i32),
        ("SPEC_SETUP_TECHNIQUE", SPEC_SETUP_TECHNIQUE as i32),
        ("SPEC_SETUP_PATCH", SPEC_SETUP_PATCH as i32),
        ("SETUP_REFLECT", SETUP_REFLECT),
        ("SETUP_PER_VERTEX", SETUP_PER_VERTEX),
        ("SETUP_OFFSET", SETUP_OFFSET),
        ("SETUP_DOT_TEXTURE_2D", SETUP_DOT_TEXTURE_2D),
        ("VERTEX_PROBE_VECS", model::VERTEX_PROBE_VECS as i32),
    ] {
        assert_eq!(define(name), i64::from(value), "{name}");
    }
}

#[test]
fn unknown_scene_lists_the_scenes() {
    let e = SceneKind::parse("teapot").unwrap_err().to_string();
    assert!(e.contains("quad") && e.contains("torus"), "{e}");
}

#[test]
fn offset_matrix_is_column_major() {
    use model::stages::offset_coords;
    // A = [a1 a3; a2 a4] from (a1, a2, a3, a4) = (1, 2, 3, 4) (NV_texture_shader 3.8.13.1.8).
    let a = [1.0, 2.0, 3.0, 4.0];
    assert_eq!(
        offset_coords::<f64>([0.5, 0.25], a, [1.0, 0.0]),
        [1.5, 2.25]
    );
    assert_eq!(
        offset_coords::<f64>([0.5, 0.25], a, [0.0, 1.0]),
        [3.5, 4.25]
    );
    // The paper's O = [cos -sin; sin cos] at 90 degrees sends ds to +t.
    let scene = Scene::new(
        SceneKind::Quad,
        model::program::Technique::Offset,
        NormalFormat::Rgb8,
        8,
        8,
    )
    .unwrap();
    let m = reflectbump::scene::OffsetMatrix::rotation(90.0, 1.0).column_major();
    let st = offset_coords::<f64>([0.0, 0.0], m, [1.0, 0.0]);
    assert!(st[0].abs() < 1e-7 && (st[1] - 1.0).abs() < 1e-7, "{st:?}");
    assert_eq!(scene.offset_matrix.column_major(), [0.5, 0.0, -0.0, 0.5]);
}

#[test]
fn offset_scale_clamps_to_unit_range() {
    use model::stages::offset_scale;
    assert_eq!(offset_scale::<f64>(0.5, 1.0, 0.25), 0.75);
    assert_eq!(offset_scale::<f64>(1.0, 2.0, 0.5), 1.0);
    assert_eq!(offset_scale::<f64>(0.0, 1.0, -0.5), 0.0);
}

#[test]
fn dsdt_maps_hold_the_slopes() {
    use model::texture::{dsdt_map, dsdt_one_map};
    let normals = vec![
        DVec3::new(0.3, -0.4, 0.866).normalize(),
        DVec3::new(0.9, 0.0, 0.1).normalize(),
    ];
    let dsdt = dsdt_map(2, &normals);
    let one = dsdt_one_map(2, &normals);
    let d0 = dsdt.format.decode(&dsdt.bytes, 0);
    assert!((d0[0] - normals[0].x / normals[0].z).abs() <= 0.5 / 127.0 + 1e-9);
    assert!((d0[1] - normals[0].y / normals[0].z).abs() <= 0.5 / 127.0 + 1e-9);
    // A slope beyond the DSDT range clamps to 1.
    assert_eq!(dsdt.format.decode(&dsdt.bytes, 2)[0], 1.0);
    // The third component of (ds, dt, 1) decodes to exactly 1 (SNORM 127 / 127).
    assert_eq!(one.format.decode(&one.bytes, 0)[2], 1.0);
}

#[test]
fn sphere_map_centre_sees_straight_back() {
    use model::texture::sphere_map;
    // At the centre the normal faces the eye, so the mirror reflects +z: the +Z face's centre.
    let cube = CubeMap::procedural(16);
    let env = sphere_map(&cube, 64);
    let centre = env.texel(32, 32);
    let expected = cube.nearest(DVec3::new(0.01, 0.01, 1.0));
    for k in 0..3 {
        assert!(
            (centre[k] * 255.0 - f64::from(expected[k])).abs() <= 1.0,
            "{centre:?} vs {expected:?}"
        );
    }
}

#[test]
fn a_technique_that_does_not_apply_names_the_valid_ones() {
    use model::program::Technique;
    let e = Scene::new(
        SceneKind::Patch,
        Technique::Offset,
        NormalFormat::Rgb8,
        8,
        8,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("per-vertex") && e.contains("reflect"), "{e}");
    let e = Technique::parse("bump").unwrap_err().to_string();
    assert!(e.contains("dot-texture-2d"), "{e}");
}

#[test]
fn bezier_patch_is_evaluated_with_an_orthonormal_frame() {
    use reflectbump::scene::Mesh;
    let mesh = Mesh::bezier_patch(0.6, 8);
    for v in &mesh.vertices {
        assert!((v.tangent.length() - 1.0).abs() < 1e-12);
        assert!(v.tangent.dot(v.normal).abs() < 1e-12 && v.binormal.dot(v.normal).abs() < 1e-12);
        assert!((v.tangent.cross(v.binormal) - v.normal).length() < 1e-12);
    }
    // At time 0 the patch is the flat grid of its control points: p(0, 0) = (-1.5, -1.5, 0).
    let flat = Mesh::bezier_patch(0.0, 4);
    assert!((flat.vertices[0].position - DVec3::new(-1.5, -1.5, 0.0)).length() < 1e-12);
    assert!((flat.vertices[0].normal - DVec3::Z).length() < 1e-12);
}

/// Each enumerated option has one name table: `name`, `parse`, `Named` (what the CLI's parser
/// lists) and the serde string (scene files, JSON) all read it, and a wrong name lists the
/// right ones.
#[test]
fn every_option_has_one_name_table() {
    use model::Named;
    fn check<T>(values: &[T], what: &str)
    where
        T: Named + serde::Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug,
        T: std::fmt::Display,
    {
        assert_eq!(T::NAMED, values, "{what}: Named and the table differ");
        for &v in values {
            let name = v.to_string();
            assert_eq!(Named::name(v), name, "{what}: Named and Display differ");
            assert_eq!(<T as Named>::parse(&name).unwrap(), v, "{what}");
            let json = serde_json::to_string(&v).unwrap();
            assert_eq!(
                json,
                format!("\"{name}\""),
                "{what}: serde and the table differ"
            );
            assert_eq!(serde_json::from_str::<T>(&json).unwrap(), v);
        }
        let e = serde_json::from_str::<T>("\"no-such-name\"")
            .unwrap_err()
            .to_string();
        let first = values[0].to_string();
        assert!(e.contains(what) && e.contains(&first), "{e}");
    }
    use model::program::{ReflectForm, Technique};
    use model::texture::NormalFormat;
    use model::Filter;
    use reflectbump::conform::Status;
    use reflectbump::scene::{BumpScale, NormalTransform, SceneKind};
    use reflectbump::vk::swapchain::PresentMode;
    check(Technique::NAMED, "technique");
    check(ReflectForm::NAMED, "formulation");
    check(NormalFormat::NAMED, "normal format");
    check(Filter::NAMED, "filter");
    check(SceneKind::NAMED, "scene");
    check(BumpScale::NAMED, "bump scale");
    check(NormalTransform::NAMED, "normal transform");
    check(PresentMode::NAMED, "present mode");
    check(Status::NAMED, "status");
    assert_eq!(Technique::parse("reflect").unwrap(), Technique::Reflect);
    assert!(Technique::parse("glow")
        .unwrap_err()
        .to_string()
        .contains("the techniques are: per-vertex, offset, offset-scale, dot-texture-2d, reflect"));
}

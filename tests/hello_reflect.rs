//! crates/hello-reflect, the one-file raw-ash example, against the library:
//! - given the library's `quad` scene as raw inputs, it draws the library's picture, pixel for
//!   pixel, and its validation layer says nothing;
//! - its own scene's texture coordinates are the library's set-up of the same geometry: the
//!   library's quad at the identity modelview (translated 2 units away), with C = I.

use crate::common;

use glam::{DMat3, DVec3};
use model::program::Technique;
use model::texture::{NormalFormat, TexelFormat};
use reflectbump::scene::{reflect_coordinates, Mesh, Scene, SceneKind};

#[test]
fn the_one_file_example_draws_the_librarys_picture() {
    let scene = Scene::new(
        SceneKind::Quad,
        Technique::Reflect,
        NormalFormat::Rgb8,
        256,
        256,
    )
    .unwrap();
    let p = reflectbump::Prepared::new(&scene).unwrap();
    let normal = p.stage0.as_ref().unwrap();
    assert_eq!(normal.format, TexelFormat::Rgba8Unorm);
    let cube = p.cube.as_ref().unwrap();
    // The same inputs the example's `read_scene` takes from files.
    let inputs = hello_reflect::Scene {
        width: scene.width,
        height: scene.height,
        vertices: bytemuck::pod_collect_to_vec(bytemuck::cast_slice::<_, u8>(&p.vertices)),
        indices: p.mesh.indices.clone(),
        normal_size: (normal.width, normal.height),
        normal: normal.bytes.clone(),
        cube_size: cube.size,
        cube: cube.faces.concat(),
    };
    // The example turns on the validation layer with synchronization validation itself.
    let theirs = hello_reflect::run(&inputs, &[]).unwrap();
    assert_eq!(
        theirs.messages,
        Vec::<String>::new(),
        "the example's validation"
    );

    let ctx = common::context();
    let ours = reflectbump::render(&ctx, &p).unwrap().rgba;
    assert_eq!(theirs.rgba.len(), ours.len());
    let differing = theirs
        .rgba
        .chunks_exact(4)
        .zip(ours.chunks_exact(4))
        .filter(|(a, b)| a != b)
        .count();
    let worst = theirs
        .rgba
        .iter()
        .zip(&ours)
        .map(|(a, b)| a.abs_diff(*b))
        .max()
        .unwrap();
    println!("{differing} pixels differ, by at most {worst}");
    assert_eq!(
        differing, 0,
        "the example and the library draw the same program ({worst} steps at most)"
    );
    assert_eq!(ctx.message_count(), 0);
}

#[test]
fn the_examples_rows_and_eye_vector_are_the_librarys_set_up() {
    let own = hello_reflect::scene::own_scene(&[]);
    let quad = Mesh::quad(2.0);
    for v in &own.vertices {
        // The example's clip (x, y) is eye-space (x, -y): Vulkan's clip y points down.
        let p_eye = DVec3::new(f64::from(v.position[0]), -f64::from(v.position[1]), -2.0);
        let (s, t) = (f64::from(v.normal_st[0]), f64::from(v.normal_st[1]));
        let mesh_vertex = quad
            .vertices
            .iter()
            .find(|m| m.uv.x == s && m.uv.y == t)
            .unwrap_or_else(|| panic!("the library's quad has a corner at (s, t) = ({s}, {t})"));
        assert_eq!(
            mesh_vertex.position.truncate(),
            p_eye.truncate(),
            "same corner"
        );
        let library = reflect_coordinates(DMat3::IDENTITY, DMat3::IDENTITY, p_eye, mesh_vertex);
        assert_eq!(v.rows, library, "rows and E at (s, t) = ({s}, {t})");
    }
    // And the check can fail: the sign slip the example once had in row 2.
    let mut slipped = own.vertices[0];
    slipped.rows[1][1] = -slipped.rows[1][1];
    let m = &quad.vertices[0];
    let p_eye = DVec3::new(-1.0, -1.0, -2.0);
    assert_ne!(
        slipped.rows,
        reflect_coordinates(DMat3::IDENTITY, DMat3::IDENTITY, p_eye, m)
    );
}

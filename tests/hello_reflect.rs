//! examples/hello_reflect.rs, the one-file raw-ash version, draws the library's picture: the
//! test writes the library's `quad` scene as raw inputs, runs the example on them under its own
//! validation layer (any message fails it), and compares its PNG with the library's render of
//! the same scene.

use crate::common;

use std::path::PathBuf;

use model::program::Technique;
use model::texture::{NormalFormat, TexelFormat};
use reflectbump::scene::{Scene, SceneKind};

fn example() -> PathBuf {
    // Tests run from target/<profile>/deps; cargo test builds the examples beside them.
    let deps = std::env::current_exe().unwrap();
    let exe = deps
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("examples/hello_reflect");
    assert!(exe.is_file(), "{} is built by cargo test", exe.display());
    exe
}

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
    let dir = common::tempdir("hello-reflect");
    let normal = p.stage0.as_ref().unwrap();
    assert_eq!(normal.format, TexelFormat::Rgba8Unorm);
    let cube = p.cube.as_ref().unwrap();
    let meta = format!(
        "{} {} {} {} {}\n",
        scene.width, scene.height, normal.width, normal.height, cube.size
    );
    std::fs::write(dir.join("meta.txt"), meta).unwrap();
    std::fs::write(
        dir.join("vertices.bin"),
        bytemuck::cast_slice::<_, u8>(&p.vertices),
    )
    .unwrap();
    std::fs::write(
        dir.join("indices.bin"),
        bytemuck::cast_slice::<_, u8>(&p.mesh.indices),
    )
    .unwrap();
    std::fs::write(dir.join("normal.rgba"), &normal.bytes).unwrap();
    std::fs::write(dir.join("cube.rgba"), cube.faces.concat()).unwrap();

    let png = dir.join("hello.png");
    // The example turns on the validation layer with synchronization validation itself and
    // exits 1 on any message; its last line says how many it heard.
    let run = std::process::Command::new(example())
        .arg(&*dir)
        .arg(&png)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.lines().any(|l| l == "0 validation messages"),
        "the example reports its validation: {stdout}"
    );
    let theirs = image::open(&png).unwrap().to_rgba8().into_raw();

    let ctx = common::context();
    let ours = reflectbump::render(&ctx, &p).unwrap().rgba;
    assert_eq!(theirs.len(), ours.len());
    let differing = theirs
        .chunks_exact(4)
        .zip(ours.chunks_exact(4))
        .filter(|(a, b)| a != b)
        .count();
    let worst = theirs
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

//! Every key of the scene-file table (docs/scene-files.md), with every technique it applies to, rendered
//! through the conformance pipeline (colours and probes against the model, validation on).
//! A key nobody tried is a key that panics on the first user who does (`env_map` did).

use crate::common;

use std::path::Path;

use reflectbump::conform::{self, Case, CaseKind};
use reflectbump::scene::Scene;

const ALL: &[&str] = &[
    "per-vertex",
    "offset",
    "offset-scale",
    "dot-texture-2d",
    "reflect",
];
/// The techniques that read stage 0's bump map (the normal, DSDT or (ds, dt, 1) map).
const BUMPY: &[&str] = &["offset", "offset-scale", "dot-texture-2d", "reflect"];
const CUBE: &[&str] = &["per-vertex", "reflect"];
const ENV_2D: &[&str] = &["offset", "offset-scale", "dot-texture-2d"];
const OFFSET: &[&str] = &["offset", "offset-scale"];

/// (documented key, the TOML that sets it, the mesh, the techniques it applies to).
fn keys(textures: &Path) -> Vec<(&'static str, String, &'static str, &'static [&'static str])> {
    let t = |name: &str| textures.join(name).display().to_string();
    vec![
        ("normal_format rgb8", "normal_format = \"rgb8\"".into(), "torus", &["reflect"]),
        ("normal_format hilo16", "normal_format = \"hilo16\"".into(), "torus", &["reflect"]),
        ("width, height", "width = 40\nheight = 24".into(), "sphere", ALL),
        ("filter", "filter = \"nearest\"".into(), "torus", ALL),
        ("mipmaps", "mipmaps = true".into(), "torus", ALL),
        ("mipmaps, filter linear-mipmap-nearest", "mipmaps = true\nfilter = \"linear-mipmap-nearest\"".into(), "sphere", ALL),
        ("mipmaps, filter nearest-mipmap-linear", "mipmaps = true\nfilter = \"nearest-mipmap-linear\"".into(), "torus", ALL),
        ("mipmaps, filter nearest-mipmap-nearest", "mipmaps = true\nfilter = \"nearest-mipmap-nearest\"".into(), "sphere", ALL),
        ("filter linear-mipmap-linear, one level", "filter = \"linear-mipmap-linear\"".into(), "quad", ALL),
        ("mipmaps, [sampling] stage0 mip filter", "mipmaps = true\n[sampling]\nstage0 = { filter = \"linear-mipmap-nearest\" }".into(), "torus", BUMPY),
        ("mipmaps, setup gpu", "mipmaps = true\nsetup = \"gpu\"".into(), "sphere", ALL),
        ("lod gradients", "mipmaps = true\nlod = \"gradients\"".into(), "torus", ALL),
        ("lod gradients, projective_offset", "mipmaps = true\nlod = \"gradients\"\nprojective_offset = true".into(), "sphere", OFFSET),
        ("lod gradients, reflect_form division-free", "mipmaps = true\nlod = \"gradients\"\nreflect_form = \"division-free\"".into(), "torus", &["reflect"]),
        ("lod implicit", "mipmaps = true\nlod = \"implicit\"".into(), "sphere", ALL),
        ("bump flat", "bump = \"flat\"".into(), "sphere", ALL),
        ("bump large", "bump = \"large\"".into(), "quad", BUMPY),
        ("normal_map_size", "normal_map_size = 64".into(), "torus", BUMPY),
        ("cube_size", "cube_size = 16".into(), "sphere", ALL),
        ("env_map_size", "env_map_size = 32".into(), "sphere", ENV_2D),
        ("env_scale", "env_scale = 0.7".into(), "sphere", ENV_2D),
        ("mag_scale, mag_bias", "mag_scale = 0.5\nmag_bias = 0.1".into(), "quad", &["offset-scale"]),
        ("seed", "seed = 3".into(), "quad", BUMPY),
        ("normal_transform", "normal_transform = \"modelview\"".into(), "torus", ALL),
        ("[mesh] quad", "side = 1.5".into(), "quad", ALL),
        ("[mesh] sphere", "stacks = 9\nslices = 13".into(), "sphere", ALL),
        ("[mesh] torus", "core_radius = 0.5\ntube_radius = 0.2\nsegments = [20, 12]".into(), "torus", ALL),
        ("[mesh] patch", "time = 1.5\ngrid = 12".into(), "patch", CUBE),
        ("setup gpu", "setup = \"gpu\"".into(), "torus", ALL),
        ("setup gpu, patch", "setup = \"gpu\"\n[mesh]\nkind = \"patch\"\ntime = 1.5\ngrid = 12".into(), "patch", CUBE),
        ("setup gpu, modelview normals", "setup = \"gpu\"\nnormal_transform = \"modelview\"".into(), "sphere", ALL),
        ("setup gpu, [placement] and [camera]", "setup = \"gpu\"\n[camera]\nyaw_degrees = 25.0\n[placement]\ntranslate = [0.1, 0.0, -2.8]\nrotate_z_degrees = 5.0\nscale = [1.0, 0.8, 1.2]".into(), "torus", ALL),
        ("[camera]", "[camera]\nfov_y_degrees = 50.0\nnear = 0.2\nfar = 20.0\nyaw_degrees = 25.0".into(), "torus", ALL),
        ("[placement]", "[placement]\ntranslate = [0.1, 0.0, -2.8]\nrotate_x_degrees = -50.0\nrotate_y_degrees = 15.0\nrotate_z_degrees = 5.0\nscale = [1.0, 0.8, 1.2]".into(), "torus", ALL),
        ("[offset_matrix]", "[offset_matrix]\nrotate_degrees = 40.0\nscale = 0.7".into(), "quad", OFFSET),
        ("[textures.normal]", "[textures.normal]\nsize = [2, 2]\ntexels = [[0.0, 0.0], [0.3, 0.1], [-0.2, 0.4, 0.894427191], [0.0, 0.6]]".into(), "torus", &["reflect"]),
        ("[textures.dsdt]", "[textures.dsdt]\nsize = [2, 1]\ntexels = [[0.1, -0.2], [0.3, 0.0, 0.5]]".into(), "quad", &["offset", "offset-scale", "dot-texture-2d"]),
        ("[textures.env]", "[textures.env]\nsize = [2, 2]\ntexels = [[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255, 255, 255, 255]]".into(), "sphere", ENV_2D),
        ("[textures.cube]", format!("[textures.cube]\nsize = 2\nfaces = [{}]", (0..6).map(|f| format!("[{}]", (0..4).map(|t| format!("[{}, {}, 40, 255]", 40 * f, 60 * t)).collect::<Vec<_>>().join(", "))).collect::<Vec<_>>().join(", ")), "sphere", CUBE),
        ("mipmaps, [textures.cube]", format!("mipmaps = true\n[textures.cube]\nsize = 2\nfaces = [{}]", (0..6).map(|f| format!("[{}]", (0..4).map(|t| format!("[{}, {}, 40, 255]", 40 * f, 60 * t)).collect::<Vec<_>>().join(", "))).collect::<Vec<_>>().join(", ")), "sphere", CUBE),
        ("[sampling] stage0", "[sampling]\nstage0 = \"mirrored-repeat\"".into(), "torus", BUMPY),
        ("[sampling] border", "[sampling]\nstage0 = \"clamp-to-border\"\nborder = \"opaque-white\"".into(), "torus", BUMPY),
        ("[sampling] env", "env_scale = 2.5\n[sampling]\nenv = \"mirrored-repeat\"".into(), "sphere", ENV_2D),
        ("[sampling] env border", "env_scale = 2.5\n[sampling]\nenv = \"clamp-to-border\"\nborder = \"opaque-black\"".into(), "sphere", ENV_2D),
        ("[sampling] env repeat", "env_scale = 2.5\n[sampling]\nenv = \"repeat\"".into(), "sphere", ENV_2D),
        ("[sampling] stage0 filter", "[sampling]\nstage0 = { filter = \"nearest\" }".into(), "torus", BUMPY),
        ("[sampling] stage0 address and filter", "[sampling.stage0]\naddress = \"mirrored-repeat\"\nfilter = \"nearest\"".into(), "torus", BUMPY),
        ("[sampling] env filter", "env_scale = 2.5\n[sampling]\nenv = { address = \"repeat\", filter = \"nearest\" }".into(), "sphere", ENV_2D),
        ("[sampling] cube filter", "filter = \"nearest\"\n[sampling.cube]\nfilter = \"linear\"".into(), "sphere", CUBE),
        ("[mesh] kind = \"vertices\"", "positions = [[-0.9, -0.8, 0.5, 1.0], [0.9, -0.9, 0.4, 1.5], [0.0, 0.9, 0.6, 0.8]]\ntexcoord0 = [[0.0, 0.0, 0.3, 1.0], [2.0, 0.0, 0.3, 1.0], [0.0, 2.0, 0.9, 1.0]]\ntexcoord1 = [[1.0, 0.0, 0.1, 0.2], [0.9, 0.1, 0.0, -0.2], [1.0, 0.0, 0.0, 0.3]]\ntexcoord2 = [[0.0, 1.0, 0.0, 0.1], [0.1, 0.9, 0.0, 0.1], [0.0, 1.0, 0.1, -0.3]]\ntexcoord3 = [[0.0, 0.0, 1.0, 1.0], [0.1, 0.0, 1.0, 1.2], [0.0, 0.1, 1.0, 0.9]]".into(), "vertices", ALL),
        ("[mesh] vertices projective", "positions = [[-0.9, -0.8, 0.5, 1.0], [0.9, -0.9, 0.4, 1.5], [0.0, 0.9, 0.6, 0.8]]\ntexcoord0 = [[0.0, 0.0, 0.3, 0.5], [3.0, 0.0, 0.3, 1.5], [0.0, 1.0, 0.9, 2.0]]\ntexcoord1 = [[1.0, 0.0, 0.1, 0.2], [0.9, 0.1, 0.0, -0.2], [1.0, 0.0, 0.0, 0.3]]\ntexcoord2 = [[0.0, 1.0, 0.0, 0.1], [0.1, 0.9, 0.0, 0.1], [0.0, 1.0, 0.1, -0.3]]\ntexcoord3 = [[0.0, 0.0, 1.0, 1.0], [0.1, 0.0, 1.0, 1.2], [0.0, 0.1, 1.0, 0.9]]".into(), "vertices", BUMPY),
        ("projective_offset", "projective_offset = true\n[mesh]\nkind = \"vertices\"\npositions = [[-0.9, -0.8, 0.5, 1.0], [0.9, -0.9, 0.4, 1.5], [0.0, 0.9, 0.6, 0.8]]\ntexcoord0 = [[0.0, 0.0, 0.0, 1.0], [2.0, 0.0, 0.0, 1.0], [0.0, 2.0, 0.0, 1.0]]\ntexcoord1 = [[0.2, 0.3, 0.0, 0.5], [1.5, 0.2, 0.0, 2.0], [0.4, 1.2, 0.0, 1.5]]".into(), "vertices", OFFSET),
        ("[[expect]]", "[[expect]]\nat = [0, 0, 2, 2]\nrgba = [64, 64, 64, 255]".into(), "sphere", ALL),
        ("[offset_matrix] matrix", "[offset_matrix]\nmatrix = [0.4, 0.1, -0.3, 0.5]".into(), "quad", OFFSET),
        ("[textures] height_map", format!("[textures]\nheight_map = {:?}", t("height.png")), "quad", BUMPY),
        ("[textures] normal_map", format!("[textures]\nnormal_map = {:?}", t("normals.png")), "quad", BUMPY),
        ("[textures] cube_faces", format!("[textures]\ncube_faces = {:?}", t("face_{face}.png")), "sphere", ALL),
        ("[textures] env_map", format!("[textures]\nenv_map = {:?}", t("env.png")), "sphere", ENV_2D),
        ("[textures] dsdt_map", format!("[textures]\ndsdt_map = {:?}", t("dsdt.png")), "quad", BUMPY),
    ]
}

/// Small PNGs of every kind a scene file can name.
fn write_textures(dir: &Path) {
    let png = |name: &str, size: u32, f: &dyn Fn(u32, u32) -> [u8; 4]| {
        let rgba: Vec<u8> = (0..size * size)
            .flat_map(|i| f(i % size, i / size))
            .collect();
        reflectbump::report::write_png(&dir.join(name), size, size, &rgba).unwrap();
    };
    let wave =
        |x: u32, y: u32| (((x * 37 + y * 11) % 64) as f64 / 64.0 * std::f64::consts::TAU).sin();
    png("height.png", 32, &|x, y| {
        let v = (127.5 + 100.0 * wave(x, y)) as u8;
        [v, v, v, 255]
    });
    png("normals.png", 32, &|x, y| {
        let (nx, ny) = (0.3 * wave(x, y), 0.3 * wave(y, x));
        let nz = (1.0 - nx * nx - ny * ny).sqrt();
        let c = |v: f64| ((v + 1.0) * 127.5).round() as u8;
        [c(nx), c(ny), c(nz), 255]
    });
    png("dsdt.png", 32, &|x, y| {
        let c = |v: f64| (128.0 + 100.0 * v).round() as u8;
        [c(wave(x, y)), c(wave(y, x)), (x * 8) as u8, 255]
    });
    png("env.png", 64, &|x, y| {
        [(x * 4) as u8, (y * 4) as u8, ((x ^ y) * 4) as u8, 255]
    });
    for (i, face) in ["px", "nx", "py", "ny", "pz", "nz"].iter().enumerate() {
        png(&format!("face_{face}.png"), 16, &|x, y| {
            [(40 * i) as u8, (x * 16) as u8, (y * 16) as u8, 255]
        });
    }
}

/// The snippet as a scene file: top-level keys before any table, `[mesh]` keys into the mesh.
fn scene_text(snippet: &str, mesh: &str, technique: &str) -> String {
    let sized = if snippet.contains("width") {
        ""
    } else {
        "width = 48\nheight = 48\n"
    };
    if snippet.contains("[mesh]") {
        // The snippet gives its own mesh table, after its top-level keys.
        format!("technique = \"{technique}\"\n{sized}{snippet}\n")
    } else if snippet.starts_with('[') || !snippet.contains('=') {
        format!("technique = \"{technique}\"\n{sized}[mesh]\nkind = \"{mesh}\"\n\n{snippet}\n")
    } else if snippet.contains("side")
        || snippet.contains("positions")
        || snippet.contains("stacks")
        || snippet.contains("core_radius")
        || snippet.contains("grid")
    {
        format!("technique = \"{technique}\"\n{sized}[mesh]\nkind = \"{mesh}\"\n{snippet}\n")
    } else {
        format!("technique = \"{technique}\"\n{sized}{snippet}\n[mesh]\nkind = \"{mesh}\"\n")
    }
}

/// The scene file `text` prepared and drawn; bad input panics with the file.
fn draw(
    ctx: &reflectbump::vk::Context,
    text: &str,
) -> (reflectbump::Prepared, reflectbump::render::Frame) {
    let scene =
        Scene::from_toml(text, &std::env::temp_dir()).unwrap_or_else(|e| panic!("{e:#}\n{text}"));
    let p = reflectbump::Prepared::new(&scene).unwrap();
    let frame = reflectbump::render(ctx, &p).unwrap();
    (p, frame)
}

/// Whether the model, with the device's precision, accepts `frame` as a drawing of `p`.
fn model_accepts(
    ctx: &reflectbump::vk::Context,
    p: &reflectbump::Prepared,
    frame: &reflectbump::render::Frame,
) -> bool {
    reflectbump::check(&reflectbump::model_frame(p, &ctx.info), frame).passed()
}

#[test]
fn every_documented_key_renders_with_every_technique_it_applies_to() {
    let dir = common::tempdir("keys");
    write_textures(&dir);
    let renders: Vec<_> = keys(&dir)
        .into_iter()
        .flat_map(|(key, snippet, mesh, techniques)| {
            techniques
                .iter()
                .map(move |&technique| (key, scene_text(&snippet, mesh, technique), technique))
        })
        .collect();
    let statuses = std::sync::Mutex::new(Vec::new());
    common::for_each_on_contexts(&renders, |ctx, (key, text, technique)| {
        let scene = Scene::from_toml(text, &dir)
            .unwrap_or_else(|e| panic!("{key} with {technique}: {e:#}\n{text}"));
        let case = Case {
            name: format!("{key} / {technique}"),
            kind: CaseKind::Scene(Box::new(scene)),
        };
        let r = conform::run_case(ctx, &case, Some(&dir.join("out")), "reflectbump");
        statuses
            .lock()
            .unwrap()
            .push((*key, *technique, r.status, r.detail));
    });
    let statuses = statuses.into_inner().unwrap();
    assert_eq!(statuses.len(), renders.len(), "every render reports");
    // Pass at the device's precision, not QualityWarning at the spec's minimum 4 bits: every
    // render does on lavapipe (measured), and a key whose model widened to the minimum would
    // hide its mistakes inside that slack.
    for (key, technique, status, detail) in &statuses {
        assert_eq!(
            *status,
            conform::Status::Pass,
            "{key} with {technique}: {detail}"
        );
    }
}

/// Every key in docs/scene-files.md's table is set by some render of `keys`.
#[test]
fn every_key_of_the_documented_table_is_tried() {
    let doc = std::fs::read_to_string(common::repo_dir("docs/scene-files.md")).unwrap();
    let table = doc
        .lines()
        .skip_while(|l| !l.starts_with("| key |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'));
    let tried: Vec<(String, String)> = keys(Path::new("."))
        .into_iter()
        .map(|(label, snippet, ..)| (label.to_string(), snippet))
        .collect();
    let mut documented = 0;
    for row in table {
        let cell = row.split('|').nth(1).unwrap();
        for key in cell.split('`').skip(1).step_by(2) {
            documented += 1;
            // `technique` is every render's first line; a table's key is its name in brackets.
            let found = key == "technique"
                || tried
                    .iter()
                    .any(|(label, snippet)| label.contains(key) || snippet.contains(key));
            assert!(found, "documented key {key:?} is set by no render");
        }
    }
    assert!(documented >= 30, "{documented} documented keys read");
}

/// The bug the issue found: a user's 2D map with the offset techniques no longer needs (or
/// makes) a cube, and the picture is the user's map.
#[test]
fn a_users_env_map_is_what_the_offset_techniques_show() {
    let dir = common::tempdir("envmap");
    write_textures(&dir);
    for technique in OFFSET {
        let text = scene_text(
            &format!(
                "[textures]\nenv_map = {:?}",
                dir.join("env.png").display().to_string()
            ),
            "quad",
            technique,
        );
        let scene = Scene::from_toml(&text, &dir).unwrap();
        let prepared = reflectbump::Prepared::new(&scene).unwrap();
        assert!(
            prepared.cube.is_none(),
            "{technique}: no stage reads a cube"
        );
        let env = prepared.env.as_ref().unwrap();
        assert_eq!(
            (env.width, env.height),
            (64, 64),
            "{technique}: the user's map"
        );
    }
}

/// A free offset matrix is the matrix both the GPU and the model use: the same A written as
/// four entries draws the same picture as its rotation-and-scale form, and an asymmetric A
/// draws another picture than its transpose (so the entries are not read transposed).
#[test]
fn a_free_offset_matrix_is_the_matrix_drawn() {
    let ctx = common::context();
    let frame = |snippet: &str| draw(&ctx, &scene_text(snippet, "quad", "offset")).1.rgba;
    let a = reflectbump::scene::OffsetMatrix::rotation(30.0, 0.5).column_major();
    let entries = |m: [f32; 4]| format!("[offset_matrix]\nmatrix = {:?}", m.map(f64::from));
    assert!(
        frame(&entries(a)) == frame("[offset_matrix]\nrotate_degrees = 30.0\nscale = 0.5"),
        "four entries and rotate/scale disagree"
    );
    assert!(
        frame(&entries(a)) != frame(&entries([a[0], a[2], a[1], a[3]])),
        "A and its transpose draw the same picture"
    );
    assert_eq!(ctx.message_count(), 0);
}

/// A scene's own expected colours are checked against the GPU's frame and reported: the
/// colour the frame shows passes, another colour fails the case at stage `expect` (the model
/// itself being satisfied), and the detail gives what was measured where.
#[test]
fn expected_colours_are_checked_and_reported() {
    let ctx = common::context();
    let dir = std::env::temp_dir();
    let base = scene_text("", "torus", "reflect");
    let scene = Scene::from_toml(&base, &dir).unwrap();
    let frame = reflectbump::render(&ctx, &reflectbump::Prepared::new(&scene).unwrap()).unwrap();
    let (x, y) = (24u32, 24u32);
    let at = ((y * frame.width + x) * 4) as usize;
    let shown: Vec<u8> = frame.rgba[at..at + 4].to_vec();
    let run = |rgba: &[u8], tolerance: u8| {
        let text = format!(
            "{base}\n[[expect]]\nat = [{x}, {y}]\nrgba = {rgba:?}\ntolerance = {tolerance}\n"
        );
        let scene = Scene::from_toml(&text, &dir).unwrap_or_else(|e| panic!("{e:#}\n{text}"));
        let case = Case {
            name: "expect".into(),
            kind: CaseKind::Scene(Box::new(scene)),
        };
        conform::run_case(&ctx, &case, None, "reflectbump")
    };
    let ok = run(&shown, 0);
    assert_eq!(ok.status, conform::Status::Pass, "{}", ok.detail);
    assert!(ok.expectations[0].passed && ok.expectations[0].measured[..] == shown[..]);
    let other: Vec<u8> = shown.iter().map(|c| c.wrapping_add(40)).collect();
    let bad = run(&other, 3);
    assert_eq!(bad.status, conform::Status::Fail, "{}", bad.detail);
    assert_eq!(bad.failing_stage, "expect");
    assert!(
        bad.detail.contains(&format!("measured {shown:?}")),
        "{}",
        bad.detail
    );
    // A region outside the image is refused with the key named.
    let outside = format!("{base}\n[[expect]]\nat = [47, 47, 4, 4]\nrgba = [0, 0, 0, 255]\n");
    let e = Scene::from_toml(&outside, &dir).unwrap_err();
    assert!(format!("{e:#}").contains("expect[0].at"), "{e:#}");
    assert_eq!(ctx.message_count(), 0);
}

/// An inline texture is the texture drawn, value for value: a 1 x 1 environment map is the
/// colour of every pixel the offset technique covers, exactly (an `[[expect]]` with tolerance
/// 0 at the centre), and bad inline data is refused naming the key.
#[test]
fn inline_textures_are_drawn_exactly() {
    let ctx = common::context();
    let dir = std::env::temp_dir();
    let text = scene_text(
        "[textures.env]\nsize = [1, 1]\ntexels = [[200, 10, 30, 255]]\n\n[[expect]]\nat = [20, 20, 8, 8]\nrgba = [200, 10, 30, 255]",
        "quad",
        "offset",
    );
    let scene = Scene::from_toml(&text, &dir).unwrap_or_else(|e| panic!("{e:#}\n{text}"));
    let case = Case {
        name: "inline env".into(),
        kind: CaseKind::Scene(Box::new(scene)),
    };
    let r = conform::run_case(&ctx, &case, None, "reflectbump");
    assert_eq!(r.status, conform::Status::Pass, "{}", r.detail);
    assert!(r.expectations[0].passed, "{}", r.detail);
    for (bad, key) in [
        (
            "[textures.env]\nsize = [2, 2]\ntexels = [[1, 2, 3, 4]]",
            "textures.env",
        ),
        (
            "[textures.cube]\nsize = 1\nfaces = [[[1, 2, 3, 4]]]",
            "textures.cube",
        ),
        (
            "[textures.normal]\nsize = [1, 1]\ntexels = [[0.0, 0.0, 0.0]]",
            "textures.normal.texels[0]",
        ),
        (
            "[textures.dsdt]\nsize = [1, 1]\ntexels = [[2.0, 0.0]]",
            "textures.dsdt.texels[0]",
        ),
        (
            "[textures]\nenv_map = \"env.png\"\n[textures.env]\nsize = [1, 1]\ntexels = [[1, 2, 3, 4]]",
            "both give the same texture",
        ),
    ] {
        let text = scene_text(bad, "quad", "reflect");
        let e = Scene::from_toml(&text, &dir).unwrap_err();
        assert!(format!("{e:#}").contains(key), "{key}: {e:#}");
    }
    assert_eq!(ctx.message_count(), 0);
}

/// The per-stage address modes reach the GPU's samplers and the model alike: on the torus,
/// whose stage-0 coordinates run to 4, each mode draws its own picture, and each passes.
#[test]
fn address_modes_change_the_picture_and_the_model_follows() {
    let ctx = common::context();
    let dir = std::env::temp_dir();
    let mut pictures = Vec::new();
    for mode in [
        "repeat",
        "mirrored-repeat",
        "clamp-to-edge",
        "clamp-to-border",
    ] {
        let text = scene_text(
            &format!("[sampling]\nstage0 = \"{mode}\""),
            "torus",
            "reflect",
        );
        let (p, frame) = draw(&ctx, &text);
        assert!(model_accepts(&ctx, &p, &frame), "{mode}");
        pictures.push((mode, frame.rgba));
    }
    for i in 0..pictures.len() {
        for j in i + 1..pictures.len() {
            assert!(
                pictures[i].1 != pictures[j].1,
                "{} and {} draw the same picture",
                pictures[i].0,
                pictures[j].0
            );
        }
    }
    let e = Scene::from_toml(
        &scene_text("[sampling]\nstage0 = \"wrap\"", "quad", "reflect"),
        &dir,
    )
    .unwrap_err();
    assert!(format!("{e:#}").contains("the address modes are"), "{e:#}");
    assert_eq!(ctx.message_count(), 0);
}

/// A per-stage filter reaches that stage's sampler and the model alike: each stage drawn
/// NEAREST passes against a model that knows it, and fails against one that was told the
/// scene-wide LINEAR (so the key is not ignored on either side).
#[test]
fn per_stage_filters_reach_the_sampler_and_the_model() {
    let ctx = common::context();
    let dir = std::env::temp_dir();
    // A flat torus in a 2 x 2 black-and-white cube: LINEAR blends the checker, NEAREST not.
    let face = "[[0, 0, 0, 255], [255, 255, 255, 255], [255, 255, 255, 255], [0, 0, 0, 255]]";
    let checker_cube = format!(
        "bump = \"flat\"\n[textures.cube]\nsize = 2\nfaces = [{}]\n",
        [face; 6].join(", ")
    );
    for (stage, mesh, technique, sizes) in [
        ("stage0", "torus", "reflect", "normal_map_size = 8\n"),
        ("cube", "torus", "reflect", &checker_cube),
        ("env", "sphere", "offset", "env_map_size = 4\n"),
    ] {
        let snippet = format!("{sizes}[sampling.{stage}]\nfilter = \"nearest\"");
        let text = scene_text(&snippet, mesh, technique);
        let (mut p, frame) = draw(&ctx, &text);
        assert!(model_accepts(&ctx, &p, &frame), "{stage} nearest");
        p.scene.sampling = Default::default();
        assert!(
            !model_accepts(&ctx, &p, &frame),
            "{stage}: a model told LINEAR passes the NEAREST frame"
        );
    }
    let e = Scene::from_toml(
        &scene_text("[sampling.cube]\naddress = \"repeat\"", "torus", "reflect"),
        &dir,
    )
    .unwrap_err();
    assert!(format!("{e:#}").contains("address"), "{e:#}");
    assert_eq!(ctx.message_count(), 0);
}

/// Stage 0's TEXTURE_2D divides by q: (2s, 2t, r, 2) draws the frame (s, t, r, 1) draws, and
/// another q draws another frame, which the model follows; a q of mixed sign is refused.
#[test]
fn projective_stage0_divides_by_q() {
    let ctx = common::context();
    let dir = std::env::temp_dir();
    // Stage 0's (s, t) at the corners, each vertex's (s, t) multiplied by k[i] and q = k[i].
    let frame = |k: [f64; 3], perspective: bool| {
        let st = [[0.0, 0.0], [3.0, 0.0], [0.0, 3.0]];
        let tc0: Vec<String> = (0..3)
            .map(|i| {
                let m = if perspective { 1.0 } else { k[i] };
                format!("[{}, {}, 0.0, {}]", st[i][0] * m, st[i][1] * m, k[i])
            })
            .collect();
        let text = scene_text(
            &format!(
                "positions = [[-0.9, -0.9, 0.5, 1.0], [0.9, -0.9, 0.5, 1.0], [-0.9, 0.9, 0.5, 1.0]]\ntexcoord0 = [{}]\n{}",
                tc0.join(", "),
                // The identity texel matrix and E = (0.3, 0.2, 1): R follows the normal map.
                "texcoord1 = [[1.0, 0.0, 0.0, 0.3], [1.0, 0.0, 0.0, 0.3], [1.0, 0.0, 0.0, 0.3]]\ntexcoord2 = [[0.0, 1.0, 0.0, 0.2], [0.0, 1.0, 0.0, 0.2], [0.0, 1.0, 0.0, 0.2]]\ntexcoord3 = [[0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0]]"
            ),
            "vertices",
            "reflect",
        );
        let (p, f) = draw(&ctx, &text);
        assert!(model_accepts(&ctx, &p, &f), "q {k:?}");
        (p.projective().stage0, f.rgba)
    };
    let (divides, plain) = frame([1.0; 3], false);
    assert!(!divides, "q = 1 everywhere specialises the divide away");
    let (divides, doubled) = frame([2.0; 3], false);
    assert!(
        divides && doubled == plain,
        "(2s, 2t, 2) draws another frame than (s, t, 1)"
    );
    let (_, projected) = frame([1.0, 0.25, 2.0], true);
    assert!(
        projected != plain,
        "(s, t, q) with q != 1 draws the frame of (s, t, 1)"
    );
    let e = Scene::from_toml(
        &scene_text(
            "positions = [[-0.9, -0.9, 0.5, 1.0], [0.9, -0.9, 0.5, 1.0], [-0.9, 0.9, 0.5, 1.0]]\ntexcoord0 = [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, -1.0], [0.0, 1.0, 0.0, 1.0]]",
            "vertices",
            "offset",
        ),
        &dir,
    )
    .unwrap_err();
    assert!(
        format!("{e:#}").contains("mesh.texcoord0: triangle 0"),
        "{e:#}"
    );
    assert_eq!(ctx.message_count(), 0);
}

/// Explicit vertices are the stages' raw inputs: a screen-filling quad with a flat inline
/// normal, the identity texel matrix and E = +Z reflects straight back along +Z, so every pixel
/// is the +Z face's colour, exactly; and bad vertex data is refused naming the key.
#[test]
fn explicit_vertices_are_the_stage_inputs() {
    let ctx = common::context();
    let dir = std::env::temp_dir();
    let faces: Vec<String> = (0..6)
        .map(|f| format!("[[{}, {}, 90, 255]]", 30 * f, 200 - 20 * f))
        .collect();
    let text = format!(
        "technique = \"reflect\"\nnormal_format = \"hilo16\"\nwidth = 16\nheight = 16\n\
         [mesh]\nkind = \"vertices\"\n\
         positions = [[-1.0, -1.0, 0.5, 1.0], [1.0, -1.0, 0.5, 1.0], [1.0, 1.0, 0.5, 1.0], [-1.0, 1.0, 0.5, 1.0]]\n\
         indices = [0, 3, 2, 0, 2, 1]\n\
         texcoord1 = [[1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]\n\
         texcoord2 = [[0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]\n\
         texcoord3 = [[0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0]]\n\
         [textures.normal]\nsize = [1, 1]\ntexels = [[0.0, 0.0]]\n\
         [textures.cube]\nsize = 1\nfaces = [{}]\n\
         [[expect]]\nat = [0, 0, 16, 16]\nrgba = [120, 120, 90, 255]\n",
        faces.join(", ")
    );
    let scene = Scene::from_toml(&text, &dir).unwrap_or_else(|e| panic!("{e:#}\n{text}"));
    let case = Case {
        name: "explicit".into(),
        kind: CaseKind::Scene(Box::new(scene)),
    };
    let r = conform::run_case(&ctx, &case, None, "reflectbump");
    assert_eq!(r.status, conform::Status::Pass, "{}", r.detail);
    assert!(r.expectations[0].passed, "{}", r.detail);
    let mesh =
        |body: &str| format!("width = 16\nheight = 16\n[mesh]\nkind = \"vertices\"\n{body}\n");
    for (body, key) in [
        ("positions = [[0.0, 0.0, 0.5, 1.0], [1.0, 0.0, 0.5, 0.0], [0.0, 1.0, 0.5, 1.0]]", "w <= 0"),
        ("positions = [[0.0, 0.0, 0.5, 1.0], [1.0, 0.0, 0.5, 1.0], [0.0, 1.0, 0.5, 1.0]]\ntexcoord0 = [[0.0, 0.0, 0.0, 2.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]", "divides by q"),
        ("positions = [[0.0, 0.0, 0.5, 1.0], [1.0, 0.0, 0.5, 1.0], [0.0, 1.0, 0.5, 1.0]]\nindices = [0, 1, 3]", "vertex 3"),
        ("positions = [[0.0, 0.0, 0.5, 1.0], [1.0, 0.0, 0.5, 1.0], [0.0, 1.0, 0.5, 1.0]]\ntexcoord1 = [[0.0, 0.0, 0.0, 1.0]]", "texcoord1"),
    ] {
        let e = Scene::from_toml(&mesh(body), &dir).unwrap_err();
        assert!(format!("{e:#}").contains(key), "{key}: {e:#}");
    }
    assert_eq!(ctx.message_count(), 0);
}

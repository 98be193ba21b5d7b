//! Every key of the scene-file table (docs/scene-files.md), with every technique it applies to, rendered
//! through the conformance pipeline (colours and probes against the model, validation on).
//! A key nobody tried is a key that panics on the first user who does (`env_map` did).

use crate::common;

use std::path::Path;

use reflectbump::conform::{self, Case, CaseKind};
use reflectbump::scene::Scene;

mod table;
use table::{keys, scene_text, write_textures, OFFSET};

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
    let table = common::table_rows(&doc, "| key |");
    let tried: Vec<(String, String)> = keys(Path::new("."))
        .into_iter()
        .map(|(label, snippet, ..)| (label.to_string(), snippet))
        .collect();
    let mut documented = 0;
    for row in table {
        for key in common::first_cell(row).split('`').skip(1).step_by(2) {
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

/// Every key a scene file can hold is in docs/scene-files.md's table: the complete scene of
/// every built-in kind and technique, as `to_toml` writes it (every key, defaults included),
/// names only documented keys, a table's own keys anywhere in the table's text.
#[test]
fn every_key_a_scene_file_takes_is_documented() {
    use model::program::Technique;
    use reflectbump::scene::SceneKind;
    let doc = std::fs::read_to_string(common::repo_dir("docs/scene-files.md")).unwrap();
    let rows = common::table_rows(&doc, "| key |");
    let first_cells: String = rows.iter().map(|r| common::first_cell(r)).collect();
    let table_text = rows.concat();
    let mut checked = 0;
    for kind in SceneKind::NAMED {
        for technique in Technique::NAMED {
            let Ok(scene) = Scene::new(
                *kind,
                *technique,
                model::texture::NormalFormat::Rgb8,
                64,
                64,
            ) else {
                continue;
            };
            let written: toml::Table = toml::from_str(&scene.to_toml().unwrap()).unwrap();
            for (key, value) in &written {
                checked += 1;
                match value.as_table() {
                    None => assert!(
                        first_cells.contains(&format!("`{key}`")),
                        "scene key {key:?} is not in docs/scene-files.md's table"
                    ),
                    Some(inner) => {
                        assert!(
                            first_cells.contains(&format!("`[{key}")),
                            "scene table [{key}] is not in docs/scene-files.md's table"
                        );
                        for inner_key in inner.keys() {
                            assert!(
                                table_text.contains(&format!("`{inner_key}")),
                                "scene key {key}.{inner_key} is not in docs/scene-files.md's table"
                            );
                        }
                    }
                }
            }
        }
    }
    assert!(checked > 100, "{checked} keys checked");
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

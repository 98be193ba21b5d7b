//! The conformance harness: scene files, bad input, process isolation with injected faults,
//! determinism and leaks (names, selection and baselines: tests/deqp.rs).

use crate::common;
use common::{binary, context, results as read_results, tempdir};

use std::path::{Path, PathBuf};

use reflectbump::conform::{self, CaseResult, Status};
use reflectbump::scene::Scene;

fn examples() -> PathBuf {
    common::repo_dir("examples")
}

#[test]
fn every_built_in_case_round_trips_through_a_scene_file() {
    for case in conform::scene_cases(128, 96) {
        let text = case.scene().unwrap().to_toml().unwrap();
        let back = Scene::from_toml(&text, Path::new(".")).unwrap();
        assert_eq!(back.to_toml().unwrap(), text, "{}", case.name);
        assert_eq!(conform::case_name(&back), case.name);
    }
}

#[test]
fn shipped_examples_load_and_the_built_in_ones_match_their_presets() {
    use model::program::Technique;
    use model::texture::NormalFormat;
    use reflectbump::scene::SceneKind;
    let load = |name: &str| Scene::load(&examples().join(name)).unwrap();
    let preset = |k, t, f| Scene::new(k, t, f, 256, 256).unwrap().to_toml().unwrap();
    assert_eq!(
        load("quad-reflect.toml").to_toml().unwrap(),
        preset(SceneKind::Quad, Technique::Reflect, NormalFormat::Rgb8)
    );
    assert_eq!(
        load("torus-reflect.toml").to_toml().unwrap(),
        preset(SceneKind::Torus, Technique::Reflect, NormalFormat::Hilo16)
    );
    assert_eq!(
        load("sphere-offset.toml").offset_matrix.rotate_degrees,
        30.0
    );
    let user = load("user-textures.toml");
    assert!(user.textures.height_map.as_ref().unwrap().exists());
    for path in common::toml_files("examples") {
        let scene = Scene::load(&path).unwrap();
        reflectbump::Prepared::new(&scene).unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
    }
}

fn parse_err(text: &str) -> String {
    format!("{:#}", Scene::from_toml(text, Path::new(".")).unwrap_err())
}

#[test]
fn bad_scene_files_name_the_problem() {
    let torus = "[mesh]\nkind = \"torus\"\n";
    assert!(parse_err("").contains("[mesh]"));
    assert!(parse_err("[mesh]\nkind = \"teapot\"").contains("the scenes are"));
    assert!(parse_err(&format!("colour = 3\n{torus}")).contains("unknown field `colour`"));
    assert!(parse_err(&format!("{torus}[camera]\nzoom = 2.0")).contains("unknown field `zoom`"));
    assert!(parse_err(&format!("width = \"big\"\n{torus}")).contains("width"));
    assert!(parse_err(&format!("env_scale = nan\n{torus}")).contains("env_scale"));
    assert!(parse_err(&format!("{torus}[camera]\nfov_y_degrees = inf")).contains("fov_y_degrees"));
    assert!(parse_err(&format!("width = 0\n{torus}")).contains("at least 1"));
    assert!(parse_err(&format!("width = 100000\nheight = 100000\n{torus}")).contains("cap"));
    assert!(
        parse_err(&format!("{torus}[placement]\nscale = [1.0, 0.0, 1.0]")).contains("invertible")
    );
    assert!(
        parse_err("technique = \"offset\"\n[mesh]\nkind = \"patch\"")
            .contains("its techniques are")
    );
    assert!(parse_err("this is not toml").contains("TOML"));
    assert!(parse_err(&format!("projective_offset = true\n{torus}")).contains("no offset stage"));
    assert!(parse_err(&format!(
        "{torus}[sampling]\nenv = {{ filter = \"cubic\" }}"
    ))
    .contains("cubic"));
    // Behind the eye: caught when the vertices are made.
    let behind = Scene::from_toml(
        &format!("{torus}[placement]\ntranslate = [0.0, 0.0, 3.0]"),
        Path::new("."),
    )
    .unwrap();
    let e = format!("{:#}", reflectbump::Prepared::new(&behind).err().unwrap());
    assert!(e.contains("behind the eye"), "{e}");
}

#[test]
fn bad_texture_files_name_the_problem() {
    let dir = tempdir("textures");
    let good = std::fs::read(examples().join("textures/room_px.png")).unwrap();
    std::fs::write(dir.join("truncated.png"), &good[..good.len() / 2]).unwrap();
    std::fs::write(dir.join("text.png"), b"not an image at all").unwrap();
    let scene = |textures: &str| {
        Scene::from_toml(
            &format!("[mesh]\nkind = \"torus\"\n[textures]\n{textures}"),
            &dir,
        )
        .unwrap()
    };
    let err = |textures: &str| {
        format!(
            "{:#}",
            reflectbump::Prepared::new(&scene(textures)).err().unwrap()
        )
    };
    assert!(err("height_map = \"missing.png\"").contains("cannot read"));
    assert!(err("height_map = \"text.png\"").contains("not a PNG"));
    assert!(err("height_map = \"truncated.png\"").contains("not a valid PNG"));
    // Cube faces: one face of another size.
    for face in ["px", "nx", "py", "ny", "pz", "nz"] {
        std::fs::copy(
            examples().join(format!("textures/room_{face}.png")),
            dir.join(format!("c_{face}.png")),
        )
        .unwrap();
    }
    std::fs::copy(
        examples().join("textures/bricks_height.png"),
        dir.join("c_nz.png"),
    )
    .unwrap();
    let e = err("cube_faces = \"c_{face}.png\"");
    assert!(e.contains("all six must match"), "{e}");
    assert!(err("cube_faces = \"c.png\"").contains("{face}"));
}

#[test]
fn non_square_cube_faces_are_refused() {
    let dir = tempdir("cube");
    let img = image::RgbaImage::new(8, 4);
    for face in ["px", "nx", "py", "ny", "pz", "nz"] {
        img.save(dir.join(format!("f_{face}.png"))).unwrap();
    }
    let e = reflectbump::scene::pngs::cube_map(&format!("{}/f_{{face}}.png", dir.display()))
        .unwrap_err();
    assert!(e.to_string().contains("not square"), "{e}");
}

#[test]
fn two_runs_give_bit_identical_images() {
    let ctx = context();
    let scene = Scene::preset(
        reflectbump::scene::SceneKind::Torus,
        model::texture::NormalFormat::Rgb8,
        192,
        192,
    );
    let p = reflectbump::Prepared::new(&scene).unwrap();
    let a = reflectbump::render(&ctx, &p).unwrap();
    let b = reflectbump::render(&ctx, &p).unwrap();
    assert!(a.rgba == b.rgba, "two renders of the same scene differ");
    assert_eq!(ctx.message_count(), 0);
}

#[test]
fn every_case_runs_without_messages_or_leaks() {
    // Synchronization validation is on (ContextOptions::validation), as in `conform --validation`;
    // each thread's context must end with no message and no live allocation.
    common::for_each_on_contexts(&conform::scene_cases(64, 64), |ctx, case| {
        let r = conform::run_case(ctx, case, None, "reflectbump conform");
        assert_eq!(r.status, Status::Pass, "{}: {}", case.name, r.detail);
    });
}

#[test]
fn an_injected_crash_and_hang_cost_only_their_cases() {
    let dir = tempdir("isolation");
    let crash = "reflect.quad.hilo16.linear.64";
    let hang = "reflect.quad.hilo16.nearest.64";
    for (fault, expected) in [
        (format!("crash:{crash}"), (crash, "Crash")),
        (format!("hang:{hang}"), (hang, "Timeout")),
    ] {
        let out = dir.join(expected.1);
        let status = binary()
            .args([
                "--validation",
                "conform",
                "--size",
                "64x64",
                "--filter",
                "^reflect\\.quad\\.hilo16\\.(linear|nearest)\\.",
                // The hang costs the whole timeout, which is per case and includes a worker's
                // start with validation. These three cases took 0.26-0.43 s each here with a
                // second conform run beside it (measured); the suite runs the planted-bug
                // tests beside this one, a worker per core, which can slow a case several
                // times over, so 10 s (25x the measured) keeps a passing case from a Timeout.
                "--timeout",
                "10",
            ])
            .arg(format!("--out={}", out.display()))
            .env(conform::FAULT_VAR, &fault)
            .status()
            .unwrap();
        assert_eq!(status.code(), Some(1), "a Crash or Timeout is a regression");
        let results = read_results(&out);
        assert_eq!(results.len(), 3, "{results:?}");
        for (name, status) in &results {
            let want = if name == expected.0 {
                expected.1
            } else {
                "Pass"
            };
            assert_eq!(status, want, "{name}: {results:?}");
        }
    }
}

#[test]
fn failing_cases_leave_artefacts_that_reproduce_them() {
    let dir = tempdir("artefacts");
    let case = "reflect.quad.rgb8.linear.64";
    let out = dir.join("out");
    let status = binary()
        .args([
            "conform",
            "--size",
            "64x64",
            "--filter",
            "^reflect\\.quad\\.rgb8\\.linear\\.64$",
        ])
        .arg(format!("--out={}", out.display()))
        .arg(format!("--json={}", dir.join("r.json").display()))
        .arg(format!("--junit={}", dir.join("r.xml").display()))
        .env(conform::FAULT_VAR, format!("corrupt:{case}"))
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(1));
    let artefacts = out.join(case);
    for file in [
        "result.png",
        "reference.png",
        "error-mask.png",
        "scene.toml",
        "command.txt",
    ] {
        assert!(artefacts.join(file).exists(), "{file} missing");
    }
    let json = std::fs::read_to_string(dir.join("r.json")).unwrap();
    assert!(json.contains("\"status\": \"Fail\""), "{json}");
    let junit = std::fs::read_to_string(dir.join("r.xml")).unwrap();
    assert!(junit.contains("<failure"), "{junit}");
    // The scene file reproduces the case, and the command re-runs it (now without the fault).
    let scene = Scene::load(&artefacts.join("scene.toml")).unwrap();
    assert_eq!(conform::case_name(&scene), case);
    let command = std::fs::read_to_string(artefacts.join("command.txt")).unwrap();
    // Read as the shell reads it: the command quotes what the shell would split.
    let words = shlex::split(&command).expect("command.txt is one shell command");
    let args = &words[1..];
    let rerun = binary()
        .args(args)
        .arg(format!("--out={}", dir.join("rerun").display()))
        .status()
        .unwrap();
    assert_eq!(rerun.code(), Some(0), "{command}");

    // A scene whose texture is missing is a ResourceError, in JSON and JUnit alike.
    std::fs::write(
        dir.join("bad.toml"),
        "[mesh]\nkind = \"quad\"\n[textures]\ncube_faces = \"none_{face}.png\"\n",
    )
    .unwrap();
    let status = binary()
        .args(["conform", "--no-isolation"])
        .arg(format!("--scene={}", dir.join("bad.toml").display()))
        .arg(format!("--out={}", dir.join("out3").display()))
        .arg(format!("--json={}", dir.join("bad.json").display()))
        .arg(format!("--junit={}", dir.join("bad.xml").display()))
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(1));
    let json = std::fs::read_to_string(dir.join("bad.json")).unwrap();
    assert!(
        json.contains("ResourceError") && json.contains("none_px.png"),
        "{json}"
    );
    assert!(std::fs::read_to_string(dir.join("bad.xml"))
        .unwrap()
        .contains("<error"));

    // A baseline that expects a failure which does not happen: an unexpected improvement.
    std::fs::write(dir.join("baseline.csv"), format!("{case},Fail\n")).unwrap();
    let status = binary()
        .args([
            "conform",
            "--size",
            "64x64",
            "--filter",
            "^reflect\\.quad\\.rgb8\\.linear\\.64$",
        ])
        .arg(format!("--out={}", dir.join("out2").display()))
        .arg(format!("--baseline={}", dir.join("baseline.csv").display()))
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(2));
}

/// Parallel workers (`--jobs`) report every case in the same verdicts as one worker, a crash
/// inside one batch costing only its own case.
#[test]
fn parallel_workers_give_the_verdicts_of_one() {
    let dir = tempdir("jobs");
    let crash = "reflect.quad.rgb8.nearest.64";
    let run = |jobs: &str| {
        let out = dir.join(jobs);
        let status = binary()
            .args([
                "conform",
                "--size",
                "64x64",
                "--filter",
                "^reflect\\.(quad|torus)\\.",
            ])
            .args(["--jobs", jobs])
            .arg(format!("--out={}", out.display()))
            .env(conform::FAULT_VAR, format!("crash:{crash}"))
            .status()
            .unwrap();
        assert_eq!(status.code(), Some(1), "the crash fails the run");
        read_results(&out)
    };
    let one = run("1");
    let three = run("3");
    assert!(one.len() > 8, "{one:?}");
    assert_eq!(one, three);
    for (name, status) in &three {
        let want = if name == crash { "Crash" } else { "Pass" };
        assert_eq!(status, want, "{name}");
    }
}

/// A result line carries the worst probed stage's ratio and each LOD probe's figures: what a
/// reader of stdout or a CI log goes by when no JSON is kept.
#[test]
fn a_result_line_reports_the_worst_stage_and_the_lod_figures() {
    use model::bounds::StageStat;
    use model::lod_probe::LodStat;
    let mut r =
        CaseResult::without_figures("reflect.quad.hilo16.linear.32", Status::Pass, String::new());
    assert!(r.line().contains("stage_ratio 0.000"), "{}", r.line());
    r.stages = [0.25, 0.75, 0.5]
        .map(|max_ratio| StageStat {
            max_ratio,
            ..Default::default()
        })
        .to_vec();
    r.lod = vec![LodStat {
        lookup: "cube".into(),
        outside: 3,
        max_error: 0.125,
        p99_error: 0.05,
        ..Default::default()
    }];
    assert_eq!(r.worst_stage_ratio(), 0.75);
    let line = r.line();
    assert!(line.contains("stage_ratio 0.750"), "{line}");
    assert!(
        line.contains(" lod cube err 0.125/0.050 outside 3"),
        "{line}"
    );
}

#[test]
fn rerun_words_reach_the_program_as_they_were() {
    // What `--env` and the global options may carry: a list of driver settings, a layer path
    // with a space and a quote; a plain setting stays as a user would type it.
    let words = [
        "reflectbump",
        "--validation-layer=/opt/it's a layer",
        "conform",
        "--env",
        "LP_PERF=no_linear",
        "--env",
        "GALLIVM_PERF=nopt,no_aos_sampling and more",
        "--scene",
        "out/a b/scene.toml",
    ];
    let line: Vec<String> = words.iter().map(|w| conform::shell_word(w)).collect();
    let line = line.join(" ");
    assert!(line.contains(" --env LP_PERF=no_linear "), "{line}");
    assert_eq!(shlex::split(&line).unwrap(), words, "{line}");
}

//! Planted bugs through the path users run: each wrong variant of the GLSL makes `conform`
//! (isolated workers, validation on) Fail and name the stage the bug is in; each legitimate
//! rewrite of the same mathematics passes. examples/planted_bugs.rs runs the whole case tree
//! per variant for the catch matrix in docs/conformance.md.

use crate::common;
use crate::plant;

use common::tempdir;
use std::path::Path;

use rayon::prelude::*;

fn exe() -> &'static Path {
    Path::new(env!("CARGO_BIN_EXE_reflectbump"))
}

/// The test's compiler is build.rs's: an edit that changes nothing gives the embedded bytes,
/// so a variant's difference is its edit alone.
#[test]
fn the_test_compiler_reproduces_the_embedded_spirv() {
    let identity = plant::Variant {
        name: "identity",
        what: "no change",
        file: "include/texture_shader.glsl",
        from: "return 2.0 * c - 1.0;",
        to: "return 2.0 * c - 1.0;",
        stage: None,
        quick_filter: "",
    };
    let compiled = plant::compile_all(&identity);
    let names: Vec<&str> = compiled.iter().map(|(m, _)| m.as_str()).collect();
    assert!(names.contains(&"reflect.frag.probes"), "{names:?}");
    assert!(names.contains(&"offset.frag"), "{names:?}");
    for (module, bytes) in &compiled {
        let Some(embedded) = plant::embedded(module) else {
            continue;
        };
        assert!(
            bytes.as_slice() == embedded,
            "{module}: the test's shaderc build differs from build.rs's"
        );
    }
    // So a variant that compiles to the embedded bytes is refused, not run as a "rewrite".
    let refused = std::panic::catch_unwind(|| plant::compile(&identity, &tempdir("identity")));
    assert!(
        refused.is_err(),
        "an edit that changes no module was accepted"
    );
}

/// The cases a quick filter names: its `$|^` alternatives, each a name with groups `(a|b)`
/// and optional groups `(...)?` (the forms tests/plant uses), expanded.
fn expected_cases(filter: &str) -> Vec<(String, usize)> {
    filter
        .split("$|^")
        .map(|alt| {
            let mut count = 1;
            let mut rest = alt;
            while let Some(open) = rest.find('(') {
                let close = open + rest[open..].find(')').expect("a closed group");
                let options = rest[open..close].matches('|').count() + 1;
                let optional = rest[close + 1..].starts_with('?');
                count *= options + usize::from(optional);
                rest = &rest[close + 1..];
            }
            let alt = alt.trim_start_matches('^').trim_end_matches('$');
            (format!("^{alt}$"), count)
        })
        .collect()
}

fn run_variant(v: &plant::Variant) {
    let dir = tempdir(v.name);
    let spirv = dir.join("spirv");
    let written = plant::compile(v, &spirv);
    let (code, cases) = plant::conform(
        exe(),
        &spirv,
        &dir.join("out"),
        &["--size=64x64", &format!("--filter={}", v.quick_filter)],
    );
    // Every alternative of the filter ran as many cases as it names: a renamed case is lost
    // loudly, not silently.
    let mut named = 0;
    for (alt, count) in expected_cases(v.quick_filter) {
        let re = regex::Regex::new(&alt).unwrap();
        let ran = cases.keys().filter(|n| re.is_match(n)).count();
        assert_eq!(ran, count, "{}: {alt} ran {ran} cases: {cases:?}", v.name);
        named += count;
    }
    assert_eq!(cases.len(), named, "{}: {cases:?}", v.name);
    match v.stage {
        Some(stage) => {
            assert_eq!(
                code,
                Some(1),
                "{}: a planted bug must fail the run: {cases:?}",
                v.name
            );
            for (name, o) in &cases {
                assert_eq!(o.status, "Fail", "{} not caught by {name}: {o:?}", v.name);
                assert_eq!(o.stage, stage, "{} in {name}: wrong stage named", v.name);
            }
        }
        None => {
            assert_eq!(
                code,
                Some(0),
                "{}: a legitimate rewrite must pass: {cases:?}",
                v.name
            );
            assert!(
                cases.values().all(|o| o.status == "Pass"),
                "{}: {cases:?}",
                v.name
            );
        }
    }
    eprintln!("{}: {written:?} -> {cases:?}", v.name);
}

#[test]
fn every_planted_bug_fails_at_its_stage_and_every_rewrite_passes() {
    let names: Vec<&str> = plant::VARIANTS.iter().map(|v| v.name).collect();
    let bugs = plant::VARIANTS.iter().filter(|v| v.stage.is_some()).count();
    assert!(bugs >= 10 && names.len() - bugs >= 2, "{names:?}");
    // On rayon's threads, one per core: each conform run is mostly one worker on one core, and
    // a slow variant (a failing mip-mapped case) does not hold up a fast one beside it.
    plant::VARIANTS.par_iter().for_each(run_variant);
}

/// `conform --reduce` on a planted bug's failing case writes a minimal.toml of at most two
/// triangles and 16 x 16 pixels that still fails at the same stage with the wrong program, and
/// passes with the right one: the reduction keeps the bug, not a weakness of the model.
#[test]
fn a_planted_bugs_failure_reduces_to_a_minimal_scene() {
    for (name, case) in [
        ("eye-negated", "reflect.torus.rgb8.linear.256"),
        (
            "offset-matrix-transposed",
            r"offset.quad.dsdt8.linear.256.matrix-rot30",
        ),
        ("cube-z-mirrored", "reflect.sphere.rgb8.linear.256"),
    ] {
        let v = plant::variant(name);
        let dir = tempdir(&format!("reduce-{name}"));
        let spirv = dir.join("spirv");
        plant::compile(v, &spirv);
        let filter = format!("--filter=^{}$", regex::escape(case));
        let (code, cases) = plant::conform(exe(), &spirv, &dir.join("out"), &[&filter, "--reduce"]);
        assert_eq!(code, Some(1), "{name}: {cases:?}");
        let stage = v.stage.unwrap();
        assert_eq!(cases[case].stage, stage, "{name}");
        let minimal = dir.join("out").join(case).join("minimal.toml");
        let scene =
            reflectbump::scene::Scene::load(&minimal).unwrap_or_else(|e| panic!("{name}: {e:#}"));
        let reflectbump::scene::MeshSpec::Vertices(v) = &scene.mesh else {
            panic!("{name}: the reduced scene has no explicit vertices");
        };
        let triangles = v.indices().len() / 3;
        eprintln!(
            "{name}: {case} -> {triangles} triangle(s), {}x{} pixels",
            scene.width, scene.height
        );
        assert!(triangles <= 2, "{name}: {triangles} triangles");
        assert!(scene.width <= 16 && scene.height <= 16, "{name}");
        let scene_arg = format!("--scene={}", minimal.display());
        let (code, again) = plant::conform(exe(), &spirv, &dir.join("again"), &[&scene_arg]);
        assert_eq!(code, Some(1), "{name}: the minimal scene passes the bug");
        assert_eq!(again.len(), 1, "{name}: one scene, one case: {again:?}");
        assert!(
            again.values().all(|o| o.stage == stage),
            "{name}: {again:?}"
        );
        let right = dir.join("right");
        let status = std::process::Command::new(exe())
            .args(["--validation", "conform", &scene_arg])
            .arg(format!("--out={}", right.display()))
            .stdout(std::process::Stdio::null())
            .status()
            .unwrap();
        assert_eq!(status.code(), Some(0), "{name}: the right program fails it");
    }
}

/// A wrong vertex program reduces to its scene on the coarsest mesh of its kind and 16 x 16
/// pixels, still with the GPU set-up: it fails at `vertex` with the bug and passes without.
#[test]
fn a_vertex_programs_failure_reduces_to_the_coarsest_mesh() {
    let v = plant::variant("setup-eye-negated");
    let case = "reflect.torus.rgb8.linear.256.gpu-setup";
    let dir = tempdir("reduce-setup-eye-negated");
    let spirv = dir.join("spirv");
    plant::compile(v, &spirv);
    let filter = format!("--filter=^{}$", regex::escape(case));
    let (code, cases) = plant::conform(exe(), &spirv, &dir.join("out"), &[&filter, "--reduce"]);
    assert_eq!(code, Some(1), "{cases:?}");
    assert_eq!(cases[case].stage, "vertex");
    let minimal = dir.join("out").join(case).join("minimal.toml");
    let scene = reflectbump::scene::Scene::load(&minimal).unwrap();
    assert_eq!(scene.setup, reflectbump::scene::Setup::Gpu);
    assert!(
        matches!(
            scene.mesh,
            reflectbump::scene::MeshSpec::Torus {
                segments: [3, 3],
                ..
            }
        ),
        "{:?}",
        scene.mesh
    );
    assert!(scene.width <= 16 && scene.height <= 16);
    let scene_arg = format!("--scene={}", minimal.display());
    let (code, again) = plant::conform(exe(), &spirv, &dir.join("again"), &[&scene_arg]);
    assert_eq!(code, Some(1), "the minimal scene passes the bug: {again:?}");
    assert_eq!(again.len(), 1, "one scene, one case: {again:?}");
    assert!(again.values().all(|o| o.stage == "vertex"), "{again:?}");
    let status = std::process::Command::new(exe())
        .args(["--validation", "conform", &scene_arg])
        .arg(format!("--out={}", dir.join("right").display()))
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0), "the right program fails it");
}

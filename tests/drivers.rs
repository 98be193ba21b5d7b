//! The harness on the day the driver is wrong: a driver that filters wrongly, figures that are
//! infinite, a worker line nobody can read, a case that changes from run to run, a probe
//! variant that draws other colours, a device without a feature, driver configurations from
//! the command line and from a matrix file. Every run goes through the binary users run.

use crate::common;
use common::{binary, results, tempdir};

use std::path::Path;
use std::process::{Command, Output};

use reflectbump::conform::FAULT_VAR;

fn run(cmd: &mut Command) -> Output {
    let out = cmd.output().expect("run reflectbump");
    eprintln!("{}", String::from_utf8_lossy(&out.stdout));
    eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    out
}

fn listed(args: &[&str]) -> Vec<String> {
    let out = run(binary().arg("conform").args(args).arg("--list"));
    assert!(out.status.success());
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The stage a case must fail at when LINEAR samples like NEAREST (no-linear.csv's comment):
/// the decoded stage-0 texel (`operand`), except where stage 0 reads no varying texture. The
/// per-vertex cases and example.vertices-projective have none, and fail at the filtered
/// `colour`; mip-mapped ones with none (per-vertex, flat bumps: every texel alike, so LINEAR
/// and NEAREST read the same operand) fail at the cube's level of detail, `lookup`.
fn no_linear_stage(name: &str) -> &'static str {
    let no_stage0 = name.starts_with("per-vertex.") || name.ends_with(".flat-bumps");
    let mipmapped = name.contains("mipmap");
    match name {
        // Mip-mapped by construction: a per-vertex sphere and a flat-bump sphere.
        "hard.lod.face-edge" | "hard.lod.grazing" => "lookup",
        _ if no_stage0 && mipmapped => "lookup",
        "example.vertices-projective" => "colour",
        _ if no_stage0 => "colour",
        _ => "operand",
    }
}

#[test]
fn a_driver_that_filters_wrongly_fails_exactly_its_baseline_each_at_its_stage() {
    let dir = tempdir("no-linear");
    let baseline = common::repo_dir("tests/driver-configs/no-linear.csv");
    let expected = reflectbump::conform::read_baseline(&baseline).unwrap();
    // The baseline's own size (the default): at 32 x 32 some per-vertex cases come out
    // QualityWarning instead (measured), so a smaller run could not be held to it. Everything
    // but the sweeps, which read texel centres with NEAREST (the baseline lists none of them)
    // and take most of a run's time.
    let everything_but_sweeps =
        "--filter=^(reflect|per-vertex|offset|offset-scale|dot-texture-2d|hard|example|peer)\\.";
    let out = run(binary()
        .args(["--validation", "conform", everything_but_sweeps])
        .arg(format!("--baseline={}", baseline.display()))
        .arg(format!("--out={}", dir.display()))
        .arg(format!("--json={}", dir.join("r.json").display()))
        .env("LP_PERF", "no_linear"));
    assert_eq!(
        out.status.code(),
        Some(0),
        "the run differs from its baseline"
    );
    let want = listed(&[everything_but_sweeps]);
    let got = results(&dir);
    assert_eq!(got.len(), want.len(), "every listed case is reported");
    let failed: std::collections::BTreeSet<&str> = got
        .iter()
        .filter(|(_, s)| s != "Pass")
        .map(|(n, _)| n.as_str())
        .collect();
    let baselined: std::collections::BTreeSet<&str> = expected.keys().map(String::as_str).collect();
    assert_eq!(failed, baselined, "the cases that fail are the baseline's");
    assert!(expected
        .values()
        .all(|s| *s == reflectbump::conform::RunnerStatus::Fail));
    // Against the baseline, results.csv says so in deqp-runner's word.
    assert!(got.iter().all(|(n, s)| s
        == if baselined.contains(n.as_str()) {
            "ExpectedFail"
        } else {
            "Pass"
        }));
    for case in json(&dir.join("r.json"))["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        if case["status"] == "Fail" {
            assert_eq!(case["failing_stage"], no_linear_stage(name), "{case}");
        }
    }
}

#[test]
fn infinite_figures_and_unreadable_lines_cost_only_their_case() {
    let dir = tempdir("nonfinite");
    let filter = "--filter=^reflect\\.quad\\.hilo16\\.(linear|nearest)\\.";
    let inf_case = "reflect.quad.hilo16.linear.32";
    for (fault, victim, status) in [
        (format!("nonfinite:{inf_case}"), inf_case, "Fail"),
        (
            "garble:reflect.quad.hilo16.nearest.32".to_string(),
            "reflect.quad.hilo16.nearest.32",
            "Crash",
        ),
    ] {
        let out_dir = dir.join(status);
        let out = run(binary()
            .args(["--validation", "conform", "--size=32x32", filter])
            .arg(format!("--out={}", out_dir.display()))
            .arg(format!("--json={}", out_dir.join("r.json").display()))
            .env(FAULT_VAR, &fault));
        assert_eq!(out.status.code(), Some(1), "{fault}");
        let got = results(&out_dir);
        assert_eq!(got.len(), 3, "{got:?}");
        for (name, s) in &got {
            assert_eq!(
                s,
                if name == victim { status } else { "Pass" },
                "{fault}: {got:?}"
            );
        }
        let doc = json(&out_dir.join("r.json"));
        let case = doc["cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == victim)
            .unwrap()
            .clone();
        if status == "Fail" {
            // JSON has no infinity: it travels as a string, and the reader gets it back.
            assert_eq!(case["gpu_ms"], "inf", "{case}");
            assert_eq!(case["mean_error"], "nan", "{case}");
            assert_eq!(case["stages"][0]["max_ratio"], "inf", "{case}");
            assert_ne!(case["failing_stage"], "");
        } else {
            let detail = case["detail"].as_str().unwrap();
            assert!(detail.contains("unreadable worker result line"), "{detail}");
            assert!(detail.contains("garbled by the injected fault"), "{detail}");
        }
    }
}

#[test]
fn repeat_names_a_case_that_changes_a_flake_and_keeps_its_images() {
    let dir = tempdir("flake");
    let victim = "reflect.torus.rgb8.linear.32";
    let out = run(binary()
        .args(["--validation", "conform", "--size=32x32", "--repeat=3"])
        .arg("--filter=^reflect\\.torus\\.rgb8")
        .arg(format!("--out={}", dir.display()))
        .env(FAULT_VAR, format!("flaky:{victim}")));
    // deqp-runner's rule: a flake is reported, and does not fail the run.
    assert_eq!(out.status.code(), Some(0));
    let got = results(&dir);
    for (name, s) in &got {
        assert_eq!(s, if name == victim { "Flake" } else { "Pass" }, "{got:?}");
    }
    let failures = std::fs::read_to_string(dir.join("failures.csv")).unwrap();
    assert_eq!(failures.trim(), format!("{victim},Flake"));
    let flake = dir.join(victim).join("flake");
    for f in [
        "plain-run-1.png",
        "plain-run-2.png",
        "plain-diff-mask.png",
        "probe-variant-run-1.png",
    ] {
        assert!(
            flake.join(f).is_file(),
            "{f} missing in {}",
            flake.display()
        );
    }
}

#[test]
fn the_probe_variant_drawing_other_colours_fails_and_saves_both_images() {
    let dir = tempdir("probe-differs");
    let victim = "reflect.sphere.hilo16.linear.32";
    let out = run(binary()
        .args(["--validation", "conform", "--size=32x32"])
        .arg(format!("--filter=^{victim}$"))
        .arg(format!("--out={}", dir.display()))
        .env(FAULT_VAR, format!("probe-differs:{victim}")));
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("the probe variant draws other colours"));
    for f in [
        "result.png",
        "probe-variant.png",
        "probe-variant-diff-mask.png",
    ] {
        assert!(dir.join(victim).join(f).is_file(), "{f}");
    }
}

#[test]
fn a_device_without_shader_float16_reports_not_supported() {
    let dir = tempdir("no-fp16");
    let out = run(binary()
        .args(["--validation", "--disable-feature=shaderFloat16", "conform"])
        .arg("--filter=fp16")
        .arg(format!("--out={}", dir.display())));
    assert_eq!(out.status.code(), Some(0), "a skip does not fail the run");
    let got = results(&dir);
    assert!(got.len() >= 8, "{got:?}");
    // deqp-runner's word for the CTS's NotSupported.
    assert!(got.iter().all(|(_, s)| s == "Skip"), "{got:?}");
    let bad = run(binary()
        .args([
            "--disable-feature=wideLines",
            "render",
            "quad",
            "--size=8x8",
        ])
        .arg(format!("--out={}", dir.join("x.png").display())));
    assert_eq!(bad.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("shaderFloat16"));
}

#[test]
fn driver_settings_reach_the_driver_from_env_and_from_a_matrix_file() {
    let dir = tempdir("env");
    let out = run(binary()
        .args([
            "conform",
            "--size=32x32",
            "--filter=^reflect\\.quad\\.rgb8\\.linear",
        ])
        .arg("--env=LP_NATIVE_VECTOR_WIDTH=128")
        // As the matrix's vector-width-128 row: with AVX on, the 128-bit path corrupts memory
        // at random on AVX-512 and AVX2 hosts alike (docs/driver-issues.md).
        .arg("--env=GALLIUM_OVERRIDE_CPU_CAPS=sse4.1")
        .arg(format!("--out={}", dir.display())));
    assert_eq!(out.status.code(), Some(0));
    // llvmpipe names its vector width in the device name.
    assert!(String::from_utf8_lossy(&out.stdout).contains("128 bits"));

    let matrix = dir.join("matrix.toml");
    std::fs::write(&matrix, "[[config]]\nname = \"default\"\n\n[[config]]\nname = \"broken\"\nabout = \"wrong on purpose\"\nenv = { LP_PERF = \"no_linear\" }\nbaseline = \"broken.csv\"\n").unwrap();
    let case = "offset.quad.dsdt8.linear.32";
    std::fs::write(
        dir.join("broken.csv"),
        format!("# LP_PERF=no_linear samples LINEAR as NEAREST\n{case},Fail\n"),
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = run(binary()
        .args(["--validation", "conform", "--size=32x32"])
        .arg(format!("--filter=^{case}$"))
        .arg(format!("--matrix={}", matrix.display()))
        .arg(format!("--out={}", out_dir.display())));
    assert_eq!(
        out.status.code(),
        Some(0),
        "the broken configuration's failure is expected"
    );
    assert_eq!(
        results(&out_dir.join("default")),
        vec![(case.into(), "Pass".into())]
    );
    assert_eq!(
        results(&out_dir.join("broken")),
        vec![(case.into(), "ExpectedFail".into())]
    );
    let table = std::fs::read_to_string(out_dir.join("matrix.md")).unwrap();
    assert!(
        table.contains("| `broken` | `LP_PERF=no_linear` | 0 | 0 | 1 |"),
        "{table}"
    );

    let bad = run(binary().args(["conform", "--env=NOEQUALS"]));
    assert_eq!(bad.status.code(), Some(3), "a malformed --env is bad input");
    std::fs::write(&matrix, "[[config]]\nnam = \"x\"\n").unwrap();
    let bad = run(binary()
        .arg("conform")
        .arg(format!("--matrix={}", matrix.display())));
    assert_eq!(bad.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("matrix file"));
}

/// The CI matrix stays true to the tree: every configuration has its baseline, and every
/// baseline entry names a case that exists, with a known status and a reason above it.
#[test]
fn the_driver_matrix_and_its_baselines_name_real_cases() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/driver-configs");
    let matrix: toml::Table = std::fs::read_to_string(dir.join("matrix.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let names: std::collections::BTreeSet<String> = reflectbump::conform::case_tree(256, 256)
        .into_iter()
        .map(|c| c.name)
        .collect();
    let configs = matrix["config"].as_array().unwrap();
    assert!(configs.len() >= 5);
    for config in configs {
        let file = dir.join(
            config["baseline"]
                .as_str()
                .expect("every config has a baseline"),
        );
        let text = std::fs::read_to_string(&file).unwrap();
        assert!(
            text.starts_with('#'),
            "{}: the reason comes first",
            file.display()
        );
        let baseline = reflectbump::conform::read_baseline(&file).unwrap();
        for name in baseline.keys() {
            assert!(names.contains(name), "{}: no case {name}", file.display());
        }
    }
}

/// `conform`'s parent names the device from a bare instance (`describe_device`) while its
/// workers draw with a whole context: both must take the same device and report the same
/// facts, `--disable-feature` included, or the reports would name a device no case ran on.
#[test]
fn the_parents_device_is_the_one_a_context_takes() {
    use reflectbump::vk::{device::describe_device, Context, ContextOptions};
    let options = ContextOptions {
        validation: true,
        disabled_features: vec!["shaderFloat16".into()],
        ..ContextOptions::default()
    };
    let described = describe_device(&options).unwrap();
    let ctx = Context::new(&options).unwrap();
    assert_eq!(format!("{described:?}"), format!("{:?}", ctx.info));
    assert!(!described.shader_float16, "the disabled feature is off");
    let bad = ContextOptions {
        device: Some("no such device".into()),
        ..options
    };
    let err = describe_device(&bad).unwrap_err();
    assert!(
        format!("{err:#}").contains("no usable Vulkan device"),
        "{err:#}"
    );
    assert_eq!(ctx.message_count(), 0);
}

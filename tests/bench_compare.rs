//! Comparisons a profiler can trust: the ratio intervals on samples of known distributions,
//! the verdict words, two devices in one interleaved run, and `bench --compare` finding a
//! planted slowdown.

use crate::common::{binary, tempdir};
use crate::plant;

use reflectbump::bench::{paired_ratio, unpaired_ratio, Ratio, Verdict};

/// A normal deviate (Box-Muller) from a seeded generator.
fn normal(rng: &mut fastrand::Rng) -> f64 {
    let (u, v) = (rng.f64().max(1e-12), rng.f64());
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Log-normal frame times around `median` with spread `sigma`, each round scaled by `drift`.
fn frames(rng: &mut fastrand::Rng, median: f64, sigma: f64, drift: &[f64]) -> Vec<f64> {
    drift
        .iter()
        .map(|d| median * d * (sigma * normal(rng)).exp())
        .collect()
}

#[test]
fn intervals_cover_the_true_ratio_of_known_distributions() {
    let mut rng = fastrand::Rng::with_seed(7);
    let trials = 200;
    let (mut paired_hits, mut unpaired_hits) = (0, 0);
    let (mut paired_width, mut unpaired_width) = (0.0, 0.0);
    for _ in 0..trials {
        // 15 rounds whose speed drifts by up to +-30 % (a shared machine), B 1.2x A.
        let drift: Vec<f64> = (0..15)
            .map(|_| 1.0 + 0.3 * (rng.f64() * 2.0 - 1.0))
            .collect();
        let a = frames(&mut rng, 10.0, 0.03, &drift);
        let b = frames(&mut rng, 12.0, 0.03, &drift);
        let p = paired_ratio(&a, &b);
        paired_hits += usize::from(p.lo <= 1.2 && 1.2 <= p.hi);
        paired_width += p.hi - p.lo;
        // Two runs: each with its own drift.
        let other: Vec<f64> = (0..15)
            .map(|_| 1.0 + 0.3 * (rng.f64() * 2.0 - 1.0))
            .collect();
        let u = unpaired_ratio(&a, &frames(&mut rng, 12.0, 0.03, &other));
        unpaired_hits += usize::from(u.lo <= 1.2 && 1.2 <= u.hi);
        unpaired_width += u.hi - u.lo;
    }
    // Nominal 95 %; 200 trials estimate it to +-1.5 % (one sd), so at least 90 % (3 sd below)
    // or the interval is wrong. Measured: paired 0.99, unpaired 0.98 (the median's intervals
    // from 15 rounds are conservative here).
    let (pc, uc) = (
        paired_hits as f64 / trials as f64,
        unpaired_hits as f64 / trials as f64,
    );
    assert!((0.905..=1.0).contains(&pc), "paired coverage {pc}");
    assert!((0.905..=1.0).contains(&uc), "unpaired coverage {uc}");
    // Pairing cancels the drift both sides share: its interval is several times narrower
    // (measured: 3.9 times).
    assert!(
        paired_width * 3.0 < unpaired_width,
        "paired {paired_width} unpaired {unpaired_width}"
    );
}

#[test]
fn verdicts_read_the_interval_against_the_threshold() {
    let r = |lo, hi| Ratio {
        ratio: (lo + hi) / 2.0,
        lo,
        hi,
    };
    assert_eq!(Verdict::of(r(1.06, 1.2), 0.05), Verdict::Slower);
    assert_eq!(Verdict::of(r(1.04, 1.2), 0.05), Verdict::Same);
    assert_eq!(Verdict::of(r(0.8, 0.95), 0.05), Verdict::Faster);
    assert_eq!(Verdict::of(r(0.8, 0.96), 0.05), Verdict::Same);
    assert_eq!(Verdict::of(r(0.9, 1.1), 0.0), Verdict::Same);
    // Identical samples: the ratio is 1 exactly and the interval holds it.
    let a = [3.0, 3.1, 2.9, 3.05, 3.2, 2.95, 3.0];
    let same = paired_ratio(&a, &a);
    assert_eq!((same.ratio, same.lo, same.hi), (1.0, 1.0, 1.0));
}

/// The bench's reflect program with 32 more cube fetches per fragment: the same picture (the
/// extra fetches scaled to nothing), several times the work.
const SLOWDOWN: plant::Variant = plant::Variant {
    name: "reflect-32-extra-fetches",
    what: "32 more cube fetches per fragment, their sum scaled by 1e-9",
    file: "include/reflect_program.glsl",
    from: "        out_color = texture(env_cube, r);",
    to: "        vec4 slow = vec4(0.0);\n        for (int i = 0; i < 32; i++) {\n            slow += texture(env_cube, r + vec3(float(i) * 1e-3));\n        }\n        out_color = texture(env_cube, r) + slow * 1e-9;",
    stage: None,
    quick_filter: "",
};

fn bench(out: &std::path::Path, extra: &[&str], spirv: Option<&std::path::Path>) -> (i32, String) {
    let mut cmd = binary();
    cmd.args([
        "--validation",
        "bench",
        "--quick",
        "--no-sweep",
        "--no-vertex-sweep",
    ])
    .args(["--only=reflect.cube", "--frames=9"])
    .args(extra)
    .arg(format!("--out={}", out.display()));
    if let Some(dir) = spirv {
        cmd.env("REFLECTBUMP_SPIRV_DIR", dir);
    }
    let o = cmd.output().unwrap();
    (
        o.status.code().unwrap(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
    )
}

fn verdict_of(table: &str, variant: &str) -> String {
    // The comparison's rows, after the bench's own table.
    table
        .lines()
        .skip_while(|l| !l.contains("B/A [95 % interval]"))
        .find(|l| l.split_whitespace().next() == Some(variant))
        // variant, A_ms, B_ms, B/A, [lo, hi], verdict, ...
        .and_then(|l| l.split_whitespace().nth(6))
        .unwrap_or_else(|| panic!("no row {variant}: {table}"))
        .to_string()
}

#[test]
fn compare_finds_a_planted_slowdown_and_exits_1() {
    let dir = tempdir("bench-compare");
    let old = dir.join("old");
    let (code, _) = bench(&old, &[], None);
    assert_eq!(code, 0);
    let saved = format!("--compare={}", old.join("bench.json").display());
    // No assertion on the same binary's verdicts here: the suite's other tests load the CPU
    // while this one times, and timing belongs to the bench. examples/bench_noise.rs measures
    // it on a quiet machine (docs/bench.md, "Comparing: two devices, two runs").
    let spirv = dir.join("spirv");
    plant::compile(&SLOWDOWN, &spirv);
    let (code, text) = bench(&dir.join("slow"), &[&saved], Some(&spirv));
    assert_eq!(code, 1, "{text}");
    // Every variant that reads the cube map is several times slower (measured 3.2x to 4.1x,
    // the intervals' lower ends 2.99 and above, under the suite's load): far beyond any noise.
    for v in ["reflect", "reflect.cube64", "reflect.cube256"] {
        assert_eq!(verdict_of(&text, v), "slower", "{v}: {text}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("slow/compare.json")).unwrap())
            .unwrap();
    assert_eq!(json["interleaved"], false);
    assert_eq!(json["same_device"], true);
    assert!(text.contains("across runs on the same device"), "{text}");
    let missing = binary()
        .args(["bench", "--quick", "--compare=/no/such/bench.json"])
        .arg(format!("--out={}", dir.join("x").display()))
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(3));
}

#[test]
fn two_devices_run_interleaved_with_intervals() {
    crate::swiftshader::require_swiftshader();
    let dir = tempdir("bench-devices");
    let (code, text) = bench(&dir, &["--device=llvmpipe", "--device=SwiftShader"], None);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("timed in the same rounds"), "{text}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("devices.json")).unwrap()).unwrap();
    assert!(json["a"].as_str().unwrap().contains("llvmpipe"));
    assert!(json["b"].as_str().unwrap().contains("SwiftShader"));
    for row in json["rows"].as_array().unwrap() {
        let r = &row["ratio"];
        let (lo, mid, hi) = (
            r["lo"].as_f64().unwrap(),
            r["ratio"].as_f64().unwrap(),
            r["hi"].as_f64().unwrap(),
        );
        // A percentile interval need not hold its estimate; it must be an interval of ratios.
        assert!(lo <= hi && lo > 0.0 && mid > 0.0 && hi.is_finite(), "{row}");
        assert_eq!(row["a_frames_ms"].as_array().unwrap().len(), 9);
        assert!(["faster", "slower", "same"].contains(&row["verdict"].as_str().unwrap()));
    }
    let three = binary()
        .args(["--device=a", "--device=b", "--device=c", "bench", "--quick"])
        .output()
        .unwrap();
    assert_eq!(three.status.code(), Some(3));
    let conform = binary()
        .args(["--device=a", "--device=b", "conform", "--list"])
        .output()
        .unwrap();
    assert_eq!(conform.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&conform.stderr).contains("only `bench`"));
}

#[test]
fn a_profile_splits_a_technique_into_its_passes_and_the_rest() {
    // Frames of known medians: the parts are exact, and they sum to the total.
    let mut rng = fastrand::Rng::with_seed(3);
    let passes = [
        ("floor.fill", 10.0),
        ("floor.fetch", 20.0),
        ("cost.inputs", 21.0),
        ("cost.no-decode", 23.0),
        ("cost.no-guard", 22.0),
        ("reflect", 24.0),
        ("per-vertex", 12.0),
    ];
    let drift: Vec<f64> = (0..15).map(|_| 1.0 + 0.2 * rng.f64()).collect();
    let frames: Vec<(String, Vec<f64>)> = passes
        .iter()
        .map(|(n, ms)| (n.to_string(), drift.iter().map(|d| ms * d).collect()))
        .collect();
    let names: Vec<String> = frames.iter().map(|f| f.0.clone()).collect();
    let profiles = reflectbump::bench::profiles(&names, |n| {
        frames.iter().find(|f| f.0 == n).map(|f| f.1.as_slice())
    });
    // per-vertex fetches once: the two-fetch floors explain none of it.
    assert_eq!(profiles.len(), 1);
    let p = &profiles[0];
    assert_eq!(p.variant, "reflect");
    let shares: Vec<f64> = p.parts.iter().map(|x| x.share.ratio).collect();
    let want = [0.5, 0.5, 0.05, 0.05, 0.1, 0.0];
    for (got, want) in shares.iter().zip(want) {
        assert!((got - want).abs() < 1e-12, "{shares:?}");
    }
    assert!((shares.iter().sum::<f64>() - p.total.ratio).abs() < 1e-12);
    assert!((p.total.ratio - 1.2).abs() < 1e-12);
    // The drift is common to every pass: every interval collapses onto its value.
    for x in &p.parts {
        assert!(x.share.hi - x.share.lo < 1e-9, "{x:?}");
    }
}

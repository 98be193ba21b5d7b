//! Mip-mapped lookups: the LOD interval the model allows holds every scale factor the spec
//! permits and no more, the level-blend comparator rejects what no blend explains, and through
//! the binary users run the mip-mapped cases pass on lavapipe while a real llvmpipe shortcut
//! that bends LINEAR_MIPMAP_LINEAR (gallivm's brilinear) fails at the lookup stage.

use crate::common;
use common::{binary, results, tempdir};

use model::interval::Iv;
use model::lod::{lambda, levels};
use model::{Expect, MipMode};

/// A small deterministic generator (xorshift), so the property runs the same every time.
fn numbers(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn the_lod_interval_holds_every_scale_factor_the_spec_allows_and_only_those() {
    let mut next = numbers(0x9e37_79b9_7f4a_7c15);
    for _ in 0..10_000 {
        let m: [f64; 4] = std::array::from_fn(|_| (next() - 0.5) * 2f64.powf(next() * 20.0 - 6.0));
        let l = lambda(
            [Iv::point(m[0]), Iv::point(m[1])],
            [Iv::point(m[2]), Iv::point(m[3])],
            6,
        );
        let a = m.map(f64::abs);
        // The exact lengths, llvmpipe's rho_approx (the largest component) and the spec's upper
        // bound, sqrt(2) (|mu| + |mv|): each an allowed f, each inside.
        let exact = a[0].hypot(a[1]).max(a[2].hypot(a[3])).log2();
        let largest = a.iter().copied().fold(0.0, f64::max).log2();
        let upper = (std::f64::consts::SQRT_2 * (a[0] + a[1]).max(a[2] + a[3])).log2();
        for v in [exact, largest, upper] {
            assert!(l.lo <= v && v <= l.hi, "{v} outside {l:?} for {m:?}");
        }
        // Nothing below the largest component or above the upper bound, but the LOD slack.
        assert!(l.lo >= largest - 2f64.powi(-6) - 1e-12, "{l:?} {m:?}");
        assert!(l.hi <= upper + 2f64.powi(-6) + 1e-12, "{l:?} {m:?}");
    }
}

#[test]
fn levels_follow_image_level_selection() {
    let iv = |lo, hi| Iv { lo, hi };
    // Magnified: the base level alone, whatever LINEAR would blend above a whole d'.
    assert_eq!(levels(iv(-3.0, -0.5), 8, MipMode::Linear), 0..=0);
    assert_eq!(levels(iv(1.0, 2.0), 8, MipMode::Linear), 1..=2);
    assert_eq!(levels(iv(1.2, 2.1), 8, MipMode::Linear), 1..=3);
    // NEAREST: ceil(d' + 0.5) - 1 or floor(d' + 0.5), either rounding of a half.
    assert_eq!(levels(iv(1.5, 1.5), 8, MipMode::Nearest), 1..=2);
    assert_eq!(levels(iv(1.2, 1.4), 8, MipMode::Nearest), 1..=1);
    // Clamped to q; an unbounded λ reads the whole chain.
    assert_eq!(levels(iv(9.0, 40.0), 8, MipMode::Linear), 7..=7);
    assert_eq!(levels(Iv::EVERYTHING, 8, MipMode::Linear), 0..=7);
    assert_eq!(levels(iv(f64::NAN, f64::NAN), 8, MipMode::Linear), 0..=7);
}

#[test]
fn a_level_blend_needs_one_weight_for_every_channel() {
    // Level a is transparent black, level b opaque red: (1 - δ) a + δ b has g = b = 0 and
    // r = a = 255 δ, δ in [0.25, 0.5].
    let blend = Expect::Blend {
        a_lo: [0.0; 4],
        a_hi: [0.0; 4],
        b_lo: [1.0, 0.0, 0.0, 1.0],
        b_hi: [1.0, 0.0, 0.0, 1.0],
        delta: [0.25, 0.5],
    };
    let with_alpha = |r: u8, g: u8, a: u8| [r, g, 0, a];
    // δ = 0.4: r = 102, a = 102.
    assert!(blend.accepts(with_alpha(102, 0, 102), 0));
    // Each channel alone fits a δ in range, but not the same one: r needs 0.25, a needs 0.5.
    assert!(!blend.accepts(with_alpha(64, 0, 128), 0));
    // Outside the δ range, and a channel no blend reaches.
    assert!(!blend.accepts(with_alpha(200, 0, 200), 0));
    assert!(!blend.accepts(with_alpha(102, 40, 102), 0));
    // One step of tolerance takes one step more.
    assert!(blend.accepts(with_alpha(63, 0, 63), 1));
    assert!(!blend.accepts(with_alpha(61, 0, 61), 1));
}

#[test]
fn mip_mapped_cases_pass_and_brilinear_fails_at_the_lookup() {
    let dir = tempdir("mipmaps");
    let filter = "--filter=^per-vertex\\.(sphere|torus)\\.cube\\.linear-mipmap-linear|^reflect\\.torus\\.hilo16\\.linear-mipmap-linear\\.128\\.flat-bumps";
    let out = binary()
        .args(["--validation", "conform", "--size=128x128", filter])
        .arg(format!("--out={}", dir.join("default").display()))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let got = results(&dir.join("default"));
    assert_eq!(got.len(), 3, "{got:?}");
    assert!(got.iter().all(|(_, s)| s == "Pass"), "{got:?}");
    // gallivm's brilinear blends two levels only near each half level and reads one level
    // elsewhere: a speed-up against "Texel Mipmap Filtering", which the LOD check names.
    let wrong = dir.join("brilinear");
    let out = binary()
        .args(["--validation", "conform", "--size=128x128", filter])
        .arg("--env=GALLIVM_PERF=brilinear")
        .arg(format!("--out={}", wrong.display()))
        .arg(format!("--json={}", wrong.join("r.json").display()))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(wrong.join("r.json")).unwrap()).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    let with = |status: &str| -> Vec<&serde_json::Value> {
        cases.iter().filter(|c| c["status"] == status).collect()
    };
    // The per-vertex reflections: each blends the cube's levels, which brilinear gets wrong
    // (measured: 6 and 8 pixels), beyond the CTS's tolerance too.
    let failing = with("Fail");
    assert_eq!(failing.len(), 2, "{doc}");
    for c in failing {
        assert!(
            c["name"].as_str().unwrap().starts_with("per-vertex."),
            "{c}"
        );
        assert_eq!(c["failing_stage"], "lookup", "{c}");
        assert!(c["detail"].as_str().unwrap().contains("(LOD)"), "{c}");
    }
    // The flat-bump reflection's few wrong pixels lie within a CTS retry's tolerance (the
    // first row that alone holds them is named), so a QualityWarning.
    let warned = with("QualityWarning");
    assert_eq!(warned.len(), 1, "{doc}");
    let detail = warned[0]["detail"].as_str().unwrap();
    assert!(
        detail.contains("within the CTS's relaxed tolerance"),
        "{detail}"
    );
}

/// The LOD probe's comparator: lavapipe's own λ (textureQueryLod) lies in the spec's interval
/// on every probed pixel, and the same probes with the cube's λ one level higher do not.
#[test]
fn the_lod_probe_holds_the_gpus_lambda_and_rejects_one_level_more() {
    use reflectbump::scene::{BumpScale, Scene, SceneKind};
    let ctx = common::context();
    let mut scene = Scene::preset(
        SceneKind::Torus,
        model::texture::NormalFormat::Hilo16,
        64,
        64,
    );
    scene.mipmaps = true;
    scene.bump = BumpScale::Flat;
    let p = reflectbump::Prepared::new(&scene).unwrap();
    let frame = reflectbump::render_with_probes(&ctx, &p).unwrap();
    let probes = frame.probes.as_ref().unwrap();
    let model = reflectbump::model_frame(&p, &ctx.info);
    let good = model.check_probes(probes);
    let names: Vec<&str> = good.lod.iter().map(|l| l.lookup.as_str()).collect();
    assert_eq!(names, ["stage0", "cube"]);
    for l in &good.lod {
        assert!(l.checked > 300 && l.outside == 0, "{l:?}");
    }
    let mut raised = probes.clone();
    for texel in raised[3].iter_mut() {
        texel[3] += 1.0;
    }
    let bad = model.check_probes(&raised);
    let cube = bad.lod.iter().find(|l| l.lookup == "cube").unwrap();
    assert!(cube.outside > cube.checked / 2, "{cube:?}");
    assert_eq!(ctx.message_count(), 0, "validation messages");
}

/// `lod = "gradients"` through the binary: the chain rule's cases pass on lavapipe, and they
/// carry no dependent LOD probe (textureQueryLod has no gradient form), only stage 0's.
#[test]
fn gradient_lod_cases_pass_with_stage0_probed_alone() {
    let dir = tempdir("lod-gradients");
    let filter = r"--filter=^(reflect\.torus\.hilo16|offset\.sphere\.dsdt8)\.linear-mipmap-linear\.64\.lod-gradients$";
    let json = dir.join("r.json");
    let out = binary()
        .args(["--validation", "conform", "--size=64x64", filter])
        .arg(format!("--out={}", dir.display()))
        .arg(format!("--json={}", json.display()))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2, "{doc}");
    for c in cases {
        assert_eq!(c["status"], "Pass", "{c}");
        let lookups: Vec<&str> = c["lod"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l["lookup"].as_str().unwrap())
            .collect();
        assert_eq!(lookups, ["stage0"], "{c}");
    }
}

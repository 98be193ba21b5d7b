//! The spec's worst-case driver as a device (`--device adversary:SEED`), through the binary
//! as users run it: the tree's cases where it found the suite failing a conformant
//! implementation, each with the seed that found it, now give their tier (a spec-only seed
//! Pass, a CTS-tolerance seed never Fail), with the same artefacts a driver's run leaves.

use crate::common::{binary, results, tempdir};

/// `conform` on the adversary `seed` over `filter`: the (case, status) pairs and the exit code.
fn adversary_run(seed: &str, filter: &str) -> (Vec<(String, String)>, Option<i32>, String) {
    let dir = tempdir(&format!("adversary-{}", seed.replace(':', "-")));
    let out = binary()
        .args([
            "--validation",
            "--device",
            &format!("adversary:{seed}"),
            "conform",
        ])
        .arg(format!("--filter={filter}"))
        .arg(format!("--out={}", dir.display()))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    (results(&dir), out.status.code(), stdout)
}

#[test]
fn the_cases_the_adversary_failed_on_pass_now() {
    // A LINEAR mipmap's blend weight stepping between a quad's pixels (spec:7 found it at
    // (75, 68)); an example whose expected colour had no step of slack; a ported test's
    // oracle at a NEAREST texel boundary (spec:low, spec:alternating).
    for (seed, filter) in [
        ("spec:7", "^(reflect\\.quad\\.hilo16\\.linear-mipmap-linear\\.256|example\\.vertices-projective)$"),
        ("spec:low", "^peer\\.wine-d3d9-texbem-double-first$"),
    ] {
        let (got, code, stdout) = adversary_run(seed, filter);
        assert!(!got.is_empty(), "{stdout}");
        assert!(got.iter().all(|(_, s)| s == "Pass"), "{seed}: {got:?}\n{stdout}");
        assert_eq!(code, Some(0), "{stdout}");
    }
    // A CTS-tolerance seed's conversions put the ported tests' exact colours a texel away
    // (cts:3): within the CTS's tolerance, so a QualityWarning, never a Fail.
    let (got, code, stdout) = adversary_run("cts:3", "^peer\\.wine-d3d9-texbem(-projected)?$");
    assert_eq!(got.len(), 2, "{stdout}");
    assert!(got.iter().all(|(_, s)| s == "Warn"), "{got:?}\n{stdout}");
    assert_eq!(code, Some(0), "{stdout}");
}

#[test]
fn the_adversary_device_is_named_and_a_bad_seed_is_refused() {
    let (got, _, stdout) = adversary_run("spec:1", "^hard\\.cube-ties\\.per-vertex$");
    assert_eq!(
        got,
        [("hard.cube-ties.per-vertex".to_string(), "Skip".to_string())],
        "{stdout}"
    );
    assert!(stdout.contains("device: spec-adversary spec:1"), "{stdout}");
    let out = binary()
        .args(["--device", "adversary:often", "conform", "--no-isolation"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("adversary:often") && stderr.contains("spec:7"),
        "{stderr}"
    );
}

/// The whole tree at 64 x 64 on a spec-only seed: every scene case passes (a QualityWarning
/// would be the suite's relaxed tier needed by a conformant implementation; a Fail, the worst
/// bug the suite can have).
#[test]
fn every_scene_case_passes_on_a_spec_only_seed() {
    let dir = tempdir("adversary-tree");
    let out = binary()
        .args(["--device", "adversary:spec:11", "conform", "--size=64x64"])
        .arg(format!("--out={}", dir.display()))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    let got = results(&dir);
    assert!(got.len() > 200, "{stdout}");
    let other: Vec<_> = got
        .iter()
        .filter(|(_, s)| s != "Pass" && s != "Skip")
        .collect();
    assert!(other.is_empty(), "{other:?}");
}

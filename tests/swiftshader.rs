//! The second driver: SwiftShader, which `bash .ci/install-deps` unpacks from Debian's
//! chromium-common, is listed beside lavapipe, taken only by name, and gives the verdicts its
//! baseline and docs/driver-issues.md say, through the binary as users run it.

use crate::common::{binary, repo_dir, results, tempdir};

/// Fails the test, naming the fix, where SwiftShader is not installed: the README's test
/// command installs it, so its absence is a broken set-up, not a reason to skip.
pub fn require_swiftshader() {
    assert!(
        reflectbump::vk::drivers::swiftshader_manifest().is_some(),
        "SwiftShader is not installed; {}",
        reflectbump::vk::drivers::INSTALL_HINT
    );
}

/// `(status, failing stage)` of one case of a run's results.json.
fn outcome(json: &std::path::Path, name: &str) -> (String, String) {
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    let case = doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("{name} not in {doc}"));
    (
        case["status"].as_str().unwrap().to_string(),
        case["failing_stage"].as_str().unwrap_or("").to_string(),
    )
}

/// `reflectbump --validation --device DEVICE conform ARGS` into `dir`: its output and the path
/// of its results.json.
fn conform_on(
    device: &str,
    args: &[String],
    dir: &std::path::Path,
) -> (std::process::Output, std::path::PathBuf) {
    let json = dir.join("r.json");
    let out = binary()
        .args(["--validation", "--device", device, "conform"])
        .args(args)
        .arg(format!("--out={}", dir.display()))
        .arg(format!("--json={}", json.display()))
        .output()
        .unwrap();
    (out, json)
}

#[test]
fn swiftshader_is_listed_and_taken_only_by_name() {
    require_swiftshader();
    let out = binary().arg("devices").output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    let line = |name: &str| {
        text.lines()
            .find(|l| l.contains(name) && (l.starts_with("accept") || l.starts_with("reject")))
            .unwrap_or_else(|| panic!("no {name} line in:\n{text}"))
            .to_string()
    };
    // The default device stays lavapipe on a machine without a GPU.
    assert!(line("llvmpipe").starts_with("accept"), "{text}");
    assert!(line("SwiftShader").starts_with("reject"), "{text}");
    assert!(
        text.contains("chromium-common"),
        "the version is named: {text}"
    );

    let dir = tempdir("swiftshader-device");
    let filter = "--filter=^reflect\\.quad\\.rgb8\\.linear\\.256$".to_string();
    let (out, json) = conform_on("SwiftShader", &[filter], &dir);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    let device = stdout.lines().find(|l| l.starts_with("device:")).unwrap();
    assert!(device.contains("SwiftShader"), "{device}");
    assert_eq!(
        outcome(&json, "reflect.quad.rgb8.linear.256"),
        ("Pass".into(), String::new())
    );
}

/// A few cases of each kind against SwiftShader's baseline: a baselined failure at its stage,
/// a QualityWarning that is a success, a Pass; and the run exits 0 against the baseline.
#[test]
fn swiftshader_matches_its_baseline() {
    require_swiftshader();
    let dir = tempdir("swiftshader-baseline");
    let baseline = repo_dir("tests/driver-configs/swiftshader.csv");
    let filter = "^(reflect\\.torus\\.hilo16\\.nearest(-mipmap-linear)?\\.256\
                  |reflect\\.torus\\.hilo8\\.linear\\.256|hard\\.cube-ties\\.per-vertex)$";
    let args = [
        format!("--filter={filter}"),
        format!("--baseline={}", baseline.display()),
    ];
    let (out, json) = conform_on("SwiftShader", &args, &dir);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert_eq!(results(&dir).len(), 4, "{stdout}");
    // NEAREST on one level with mipmapMode NEAREST reads SwiftShader's exact conversion; with
    // a LINEAR mipmap its 16-bit level blend puts texels two steps low, within the CTS's
    // tolerance for R16G16_SNORM only: a QualityWarning that names the filter arithmetic.
    let expected = [
        ("reflect.torus.hilo16.nearest.256", "Pass", ""),
        (
            "reflect.torus.hilo16.nearest-mipmap-linear.256",
            "QualityWarning",
            "",
        ),
        ("hard.cube-ties.per-vertex", "Fail", "face"),
        ("reflect.torus.hilo8.linear.256", "Pass", ""),
    ];
    for (name, status, stage) in expected {
        assert_eq!(
            outcome(&json, name),
            (status.to_string(), stage.to_string()),
            "{name}: {stdout}"
        );
    }
    let warned =
        std::fs::read_to_string(dir.join("reflect.torus.hilo16.nearest-mipmap-linear.256/log.txt"))
            .unwrap();
    assert!(
        warned.contains("LINEAR blend's arithmetic") && warned.contains("2^-7"),
        "{warned}"
    );
}

/// The reproducers of docs/reproducers give SwiftShader its entry's verdict (a Fail at the stage
/// the entry names, or the QualityWarning) and pass on lavapipe: what rules out the suite.
#[test]
fn the_reproducers_fail_on_swiftshader_and_pass_on_lavapipe() {
    require_swiftshader();
    let scenes = [
        (
            "swiftshader-snorm16-level-blend.toml",
            "QualityWarning",
            "",
            0,
        ),
        ("swiftshader-cube-corner.toml", "Fail", "colour", 1),
    ];
    for (device, on_swiftshader) in [("SwiftShader", true), ("llvmpipe", false)] {
        for (file, status_there, stage, code) in scenes {
            let dir = tempdir(&format!("reproducer-{device}"));
            let scene = repo_dir("docs/reproducers").join(file);
            let (out, json) = conform_on(device, &[format!("--scene={}", scene.display())], &dir);
            let stdout = String::from_utf8_lossy(&out.stdout);
            let (name, status) = results(&dir).pop().unwrap();
            let got = outcome(&json, &name);
            if on_swiftshader {
                assert_eq!(
                    out.status.code(),
                    Some(code),
                    "{file} on {device}: {stdout}"
                );
                assert_eq!(got, (status_there.into(), stage.into()), "{file}: {stdout}");
            } else {
                assert_eq!(out.status.code(), Some(0), "{file} on {device}: {stdout}");
                assert_eq!(status, "Pass", "{file} on {device}: {stdout}");
            }
        }
    }
}

#[test]
fn a_missing_swiftshader_names_the_fix() {
    let out = binary()
        .env("REFLECTBUMP_DRIVERS", "/nonexistent/reflectbump-drivers")
        .args(["--device", "SwiftShader", "conform", "--no-isolation"])
        .arg("--filter=^reflect\\.quad\\.rgb8\\.linear\\.256$")
        .arg(format!(
            "--out={}",
            tempdir("swiftshader-missing").display()
        ))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("SwiftShader is not installed") && stderr.contains(".ci/install-deps"),
        "{stderr}"
    );
    let out = binary()
        .env("REFLECTBUMP_DRIVERS", "/nonexistent/reflectbump-drivers")
        .args(["--validation-layer", "current", "devices"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(".ci/install-deps"), "{stderr}");
}

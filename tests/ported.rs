//! The ported cases (examples/peer/*.toml): published test cases of other suites as scene
//! files, each carrying its source's own expected colours as `[[expect]]`. `conform` runs them
//! as `peer.*`; here each runs through `conform --filter`, the path a driver team runs,
//! validation on, and must pass the model and its own oracle.

use crate::common;

use std::process::Command;

/// The run's exit code and output, and its folder: held by the caller, so a failing
/// assertion keeps the run's artefacts.
fn conform(args: &[&str]) -> (Option<i32>, String, common::Scratch) {
    // A folder per call: this file's tests run side by side.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = common::tempdir(&format!("peer-{call}"));
    let out = Command::new(env!("CARGO_BIN_EXE_reflectbump"))
        .args(["--validation", "conform"])
        .args(args)
        .arg("--out")
        .arg(&*dir)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.code(), text, dir)
}

/// Every file under examples/peer/ is built into `conform` (a file left out of
/// `PEER_FILES` would never run) and is the text built in.
#[test]
fn every_peer_file_is_a_conform_case() {
    let dir = common::repo_dir("examples/peer");
    let mut on_disk: Vec<String> = common::toml_files("examples/peer")
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    let mut built_in: Vec<String> = reflectbump::conform::PEER_FILES
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    built_in.sort();
    assert_eq!(on_disk, built_in);
    for (name, text) in reflectbump::conform::PEER_FILES {
        let file = std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap();
        assert_eq!(&file, text, "{name}");
        assert!(
            text.contains("commit"),
            "{name}: its header gives no commit"
        );
    }
}

#[test]
fn every_ported_case_passes_its_own_expectations() {
    let (code, stdout, _run) = conform(&["--filter", "^peer\\."]);
    assert_eq!(code, Some(0), "{stdout}");
    let lines: Vec<&str> = stdout.lines().filter(|l| l.contains(" peer.")).collect();
    assert_eq!(
        lines.len(),
        reflectbump::conform::PEER_FILES.len(),
        "{stdout}"
    );
    for line in lines {
        assert!(
            line.starts_with("Pass") && line.contains("(ok)") && !line.contains("FAILS"),
            "its expectations were not all checked and met: {line}"
        );
    }
}

/// Every example scene file (examples/*.toml) passes `conform --scene`, validation on: the
/// files the docs point users to are files that work.
#[test]
fn every_example_scene_passes_conform() {
    let files = common::toml_files("examples");
    assert!(files.len() >= 6, "{files:?}");
    let mut args: Vec<String> = files
        .iter()
        .map(|f| format!("--scene={}", f.display()))
        .collect();
    args.push("--jobs=2".into());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, stdout, _run) = conform(&args);
    assert_eq!(code, Some(0), "{stdout}");
    assert!(
        stdout.contains(&format!("{} cases: Pass {}", files.len(), files.len())),
        "{stdout}"
    );
}

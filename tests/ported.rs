//! Test cases ported from other suites into scene files (tests/ported/*.toml), each carrying
//! its source's own expected colours as `[[expect]]`: run through `conform --scene`, the path
//! a driver team runs, validation on. Each must pass the model and its own oracle.

use std::process::Command;

#[test]
fn every_ported_case_passes_its_own_expectations() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ported");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no ported cases in {}", dir.display());
    for file in files {
        let out = Command::new(env!("CARGO_BIN_EXE_reflectbump"))
            .args(["--validation", "conform", "--scene"])
            .arg(&file)
            .arg("--out")
            .arg(std::env::temp_dir().join(format!("reflectbump-ported-{}", std::process::id())))
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}: {stdout}{}",
            file.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            stdout.contains("(ok)") && !stdout.contains("FAILS"),
            "{}: its expectations were not all checked and met: {stdout}",
            file.display()
        );
    }
}

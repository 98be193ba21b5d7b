//! What the test files share: a validated context, the binary, scratch folders, results.csv.

#![allow(dead_code)] // each test file uses its own part

use reflectbump::vk::{Context, ContextOptions};

/// A context with the validation layer on. A missing loader, layer or device fails the test:
/// in CI a missing Vulkan device is a failure, never a silent skip.
pub fn context() -> Context {
    Context::new(&ContextOptions {
        validation: true,
        device: None,
        verbose: false,
        window_extensions: Vec::new(),
        disabled_features: Vec::new(),
    })
    .unwrap_or_else(|e| panic!("a Vulkan device with the validation layer is required: {e:#}"))
}

/// The release binary the tests drive, as users run it.
pub fn binary() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_reflectbump"))
}

/// An empty scratch folder of this test process.
pub fn tempdir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("reflectbump-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `(test, status)` of a run's results.csv.
pub fn results(dir: &std::path::Path) -> Vec<(String, String)> {
    std::fs::read_to_string(dir.join("results.csv"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut f = l.split(',');
            (f.next().unwrap().to_string(), f.next().unwrap().to_string())
        })
        .collect()
}

/// The repository's folder `rel` (e.g. "examples").
pub fn repo_dir(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The scene files (`*.toml`) directly in the repository's folder `rel`, in name order.
pub fn toml_files(rel: &str) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(repo_dir(rel))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

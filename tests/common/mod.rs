//! What the test files share: a validated context, the binary, scratch folders, results.csv.

use reflectbump::vk::{Context, ContextOptions};

/// A context with the validation layer on. A missing loader, layer or device fails the test:
/// in CI a missing Vulkan device is a failure, never a silent skip.
pub fn context() -> Context {
    context_without(&[])
}

/// `context()` with device features turned off, as `--disable-feature` does.
pub fn context_without(features: &[&str]) -> Context {
    Context::new(&ContextOptions {
        validation: true,
        device: None,
        verbose: false,
        window_extensions: Vec::new(),
        disabled_features: features.iter().map(|f| f.to_string()).collect(),
    })
    .unwrap_or_else(|e| panic!("a Vulkan device with the validation layer is required: {e:#}"))
}

/// Runs `f` on every item, on as many threads as the machine has cores, each thread with its
/// own validated context (a context's queue and command pool are not shared between threads),
/// and requires that no context saw a validation message or kept an allocation. A loop of
/// whole cases spends most of its time on one core otherwise: the set-up, the pipelines and
/// the read-back of a small frame are serial.
pub fn for_each_on_contexts<T: Sync>(items: &[T], f: impl Fn(&Context, &T) + Sync) {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    std::thread::scope(|s| {
        for _ in 0..threads.min(items.len()) {
            s.spawn(|| {
                let ctx = context();
                while let Some(item) =
                    items.get(next.fetch_add(1, std::sync::atomic::Ordering::Relaxed))
                {
                    f(&ctx, item);
                }
                assert_eq!(
                    ctx.message_count(),
                    0,
                    "validation messages (printed above)"
                );
                assert_eq!(
                    ctx.live_allocations(),
                    0,
                    "gpu-allocator reports live allocations"
                );
            });
        }
    });
}

/// The release binary the tests drive, as users run it.
pub fn binary() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_reflectbump"))
}

/// A test's scratch folder. A passing test's folder is removed when the test ends (a suite run
/// wrote some 50 MB of frames and results there, and CI machines keep /tmp); a failing test's
/// is kept, and named on stderr, so its artefacts can be read.
pub struct Scratch(std::path::PathBuf);

impl std::ops::Deref for Scratch {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.0
    }
}

impl AsRef<std::path::Path> for Scratch {
    fn as_ref(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        // A failed assertion unwinds through here: the folder is the evidence.
        if std::thread::panicking() {
            eprintln!(
                "kept the failing test's scratch folder {}",
                self.0.display()
            );
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// An empty scratch folder of this test process (see `Scratch`).
pub fn tempdir(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("reflectbump-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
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

/// The body rows of the markdown table whose header row starts with `header` (the line after
/// the header is its `|---|` separator): how the doc tests read the docs' tables.
pub fn table_rows<'a>(text: &'a str, header: &str) -> Vec<&'a str> {
    text.lines()
        .skip_while(|l| !l.starts_with(header))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .collect()
}

/// The first cell of a markdown table row, trimmed.
pub fn first_cell(row: &str) -> &str {
    row.split('|').nth(1).unwrap_or("").trim()
}

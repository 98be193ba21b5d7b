//! The catch matrix: every planted bug and legitimate rewrite of tests/plant, each run through
//! `reflectbump --validation conform` over the whole case tree, reported as a Markdown table
//! (variant, the cases that catch it, the stages they name, the exit code).
//!
//!     cargo build --release && cargo run --release --example planted_bugs -- [OUT_DIR] [conform args...]
//!
//! On a driver with expected failures, give its device and baseline, e.g. `--device=SwiftShader
//! --baseline=tests/driver-configs/swiftshader.csv`: a case counts as failing only where its
//! status is no success (Pass, QualityWarning, NotSupported, Flake) and the baseline does not
//! list it with that status, as the run's own exit code counts it.
//!
//! `PLANTED_VARIANTS=name,name` runs only those variants.

#[path = "../tests/plant/mod.rs"]
mod plant;

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

/// The `name,Status` lines of the `--baseline=FILE` among `args` (none without one).
fn baseline(args: &[&str]) -> BTreeSet<(String, String)> {
    let Some(file) = args.iter().find_map(|a| a.strip_prefix("--baseline=")) else {
        return BTreeSet::new();
    };
    let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("read {file}: {e}"));
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .filter_map(|l| l.split_once(','))
        .map(|(n, s)| (n.trim().to_string(), s.trim().to_string()))
        .collect()
}

fn is_success(status: &str) -> bool {
    matches!(status, "Pass" | "QualityWarning" | "NotSupported" | "Flake")
}

fn main() {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().unwrap_or_else(|| "out/planted".into()));
    let extra: Vec<String> = args.collect();
    let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
    let exe = plant::release_exe();
    let expected = baseline(&extra);
    let mut table = String::from(
        "| variant | what it does | cases that Fail | of | first stage named (cases) | exit |\n|---|---|---|---|---|---|\n",
    );
    let only = std::env::var("PLANTED_VARIANTS").ok();
    let wanted = |name: &str| {
        only.as_deref()
            .is_none_or(|o| o.split(',').any(|n| n == name))
    };
    for v in plant::VARIANTS.iter().filter(|v| wanted(v.name)) {
        let dir = out.join(v.name);
        let _ = std::fs::remove_dir_all(&dir);
        let spirv = dir.join("spirv");
        plant::compile(v, &spirv);
        let start = std::time::Instant::now();
        let filter = plant::cases_reading(v).map(|f| format!("--filter={f}"));
        let mut args = extra.clone();
        if !extra.iter().any(|a| a.starts_with("--filter")) {
            args.extend(filter.as_deref());
        }
        let (code, cases) = plant::conform(&exe, &spirv, &dir.join("conform"), &args);
        let failed: Vec<&plant::Outcome> = cases
            .iter()
            .filter(|(name, o)| {
                !is_success(&o.status) && !expected.contains(&((*name).clone(), o.status.clone()))
            })
            .map(|(_, o)| o)
            .collect();
        let mut stages: BTreeMap<String, usize> = BTreeMap::new();
        for o in &failed {
            let key = if o.status == "Fail" {
                o.stage.clone()
            } else {
                o.status.clone()
            };
            *stages.entry(key).or_default() += 1;
        }
        let named: Vec<String> = stages.iter().map(|(s, n)| format!("{s} ({n})")).collect();
        let kind = if v.stage.is_some() { "" } else { " (rewrite)" };
        let row = format!(
            "| `{}`{kind} | {} | {} | {} | {} | {} |\n",
            v.name,
            v.what.replace('|', "\\|"),
            failed.len(),
            cases.len(),
            if named.is_empty() {
                "-".into()
            } else {
                named.join(", ")
            },
            code.map_or("signal".into(), |c| c.to_string()),
        );
        eprint!("{:.0} s {row}", start.elapsed().as_secs_f64());
        table.push_str(&row);
    }
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("catch-matrix.md"), &table).unwrap();
    print!("{table}");
}

//! The run-to-run noise floor of `reflectbump bench --compare` on this machine: one saved
//! quick run, then N more of the same binary, each compared with it. For each run, the
//! threshold it would need for every variant to read `same` (the farthest interval end from
//! 1); the noise floor is the 95th percentile of those. With `--threshold T`, instead counts
//! the runs whose every variant reads `same` at T (run it after measuring the floor, as a
//! second, independent sample).
//!
//!     cargo build --release && cargo run --release --example bench_noise -- [N] [--threshold T]

use std::path::PathBuf;
use std::process::Command;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(20);
    let threshold: Option<f64> = args
        .iter()
        .position(|a| a == "--threshold")
        .and_then(|i| args.get(i + 1))
        .and_then(|t| t.parse().ok());
    let exe = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/release/reflectbump");
    let dir = std::env::temp_dir().join(format!("reflectbump-bench-noise-{}", std::process::id()));
    let bench = |out: &PathBuf, extra: &[String]| {
        let status = Command::new(&exe)
            .args(["bench", "--quick", "--no-sweep", "--no-vertex-sweep"])
            .args(extra)
            .arg(format!("--out={}", out.display()))
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .expect("run target/release/reflectbump (cargo build --release first)");
        status.code()
    };
    let base = dir.join("base");
    bench(&base, &[]);
    let saved = format!("--compare={}", base.join("bench.json").display());
    let mut needed = Vec::new();
    let mut all_same = 0;
    for i in 0..n {
        let out = dir.join(format!("run{i}"));
        let mut extra = vec![saved.clone()];
        if let Some(t) = threshold {
            extra.push(format!("--threshold={t}"));
        }
        let code = bench(&out, &extra);
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("compare.json")).expect("compare.json"),
        )
        .expect("compare.json is JSON");
        let rows = json["rows"].as_array().expect("rows");
        let need = rows
            .iter()
            .map(|r| {
                let lo = r["ratio"]["lo"].as_f64().unwrap_or(f64::NAN);
                let hi = r["ratio"]["hi"].as_f64().unwrap_or(f64::NAN);
                (lo - 1.0).max(1.0 / hi - 1.0).max(0.0)
            })
            .fold(0.0, f64::max);
        let same = rows.iter().all(|r| r["verdict"] == "same");
        all_same += usize::from(same);
        println!("run {i}: threshold needed {need:.3}, exit {code:?}, every variant same: {same}");
        needed.push(need);
    }
    needed.sort_by(f64::total_cmp);
    let p95 = needed[((needed.len() - 1) as f64 * 0.95).round() as usize];
    println!(
        "{n} runs: threshold needed median {:.3}, 95th percentile {p95:.3}, max {:.3}; every variant same in {all_same} of {n}{}",
        needed[needed.len() / 2],
        needed[needed.len() - 1],
        threshold.map_or(String::new(), |t| format!(" at --threshold {t}"))
    );
    let _ = std::fs::remove_dir_all(&dir);
}

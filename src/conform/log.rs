//! `OUT/<case>/log.txt`: one case's text log, as the CTS's qpa log is one per case, for a CI
//! job to attach: the command that re-runs it, the device, every figure, the probe and LOD
//! summaries, the scene, and the worst pixel with its inputs and allowed colours.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context as _, Result};

use super::run_info::{CaseRecord, RunInfo};

/// One word of a command line as a shell must be given it: the part after an option's `=`
/// (or the whole word) quoted where it holds a space, a quote or another character the shell
/// reads (shlex); `--env KEY='a b'` is one word to the shell, as `'--env=...'` would be.
pub fn shell_word(word: &str) -> String {
    let quote = |w: &str| shlex::try_quote(w).map_or_else(|_| w.to_string(), |q| q.into_owned());
    match word.split_once('=') {
        Some((name, value)) => format!("{name}={}", quote(value)),
        None => quote(word),
    }
}

/// Writes `dir/<case>/log.txt` for `record`, reading the artefacts already in that folder.
pub fn write_case_log(dir: &Path, record: &CaseRecord, info: &RunInfo, rerun: &str) -> Result<()> {
    let r = &record.result;
    let case_dir = dir.join(&r.name);
    std::fs::create_dir_all(&case_dir).with_context(|| format!("create {}", case_dir.display()))?;
    let text = case_log(&case_dir, record, info, rerun);
    let path = case_dir.join("log.txt");
    std::fs::write(&path, text).with_context(|| format!("write {}", path.display()))
}

fn case_log(case_dir: &Path, record: &CaseRecord, info: &RunInfo, rerun: &str) -> String {
    let r = &record.result;
    let mut s = String::new();
    let _ = writeln!(s, "case: {}", r.name);
    let _ = writeln!(
        s,
        "status: {} (results.csv: {})",
        r.status.name(),
        record.runner_status
    );
    let stage = if r.failing_stage.is_empty() {
        "-"
    } else {
        &r.failing_stage
    };
    let _ = writeln!(s, "failing stage: {stage}");
    let _ = writeln!(s, "detail: {}", r.detail);
    let command = std::fs::read_to_string(case_dir.join("command.txt"))
        .unwrap_or_else(|_| format!("{rerun} --filter '^{}$'\n", regex::escape(&r.name)));
    let _ = write!(s, "re-run: {command}");
    let _ = writeln!(s, "\n== device");
    let d = &info.device;
    let _ = writeln!(
        s,
        "{} ({}), Vulkan {}",
        d.name, d.driver_info, d.api_version
    );
    let _ = writeln!(
        s,
        "vendor {} device {} driverVersion {}; subPixelPrecisionBits {} subTexelPrecisionBits {} mipmapPrecisionBits {}",
        d.vendor_id, d.device_id, d.driver_version, d.sub_pixel_precision_bits,
        d.sub_texel_precision_bits, d.mipmap_precision_bits
    );
    match &info.validation_layer {
        Some(l) => {
            let _ = writeln!(
                s,
                "validation layer: {} {} (implementation {}), {}",
                l.name, l.spec_version, l.implementation_version, l.description
            );
        }
        None => s.push_str("validation layer: off\n"),
    }
    let _ = writeln!(
        s,
        "tool: {} {} ({})",
        info.tool.name, info.tool.version, info.tool.commit
    );
    figures(&mut s, r);
    files(&mut s, case_dir);
    s
}

fn figures(s: &mut String, r: &super::CaseResult) {
    let _ = writeln!(s, "\n== figures");
    let _ = writeln!(
        s,
        "max_err {} mean_err {:.4} failed {} candidate_accepted {} corner {} non_finite {} gpu_ms {:.3} duration_s {:.3}",
        r.max_error, r.mean_error, r.failed_pixels, r.candidate_accepted, r.corner_pixels,
        r.non_finite, r.gpu_ms, r.duration_s
    );
    if let Some((x, y)) = r.first_failure {
        let _ = writeln!(s, "first failing pixel of the failing stage: ({x}, {y})");
    }
    if !r.stages.is_empty() {
        let _ = writeln!(s, "\n== probed stages (observed / allowed; > 1 fails)");
    }
    for st in &r.stages {
        let at = st
            .worst_pixel
            .map_or("-".to_string(), |(x, y)| format!("({x}, {y})"));
        let _ = writeln!(
            s,
            "{:8} checked {} unbounded {} max_observed {:.3e} max_ratio {:.3} worst {} non_finite {}",
            st.stage, st.checked, st.unbounded, st.max_observed, st.max_ratio, at, st.non_finite
        );
    }
    if !r.lod.is_empty() {
        let _ = writeln!(s, "\n== LOD probes (GPU λ against the spec's interval)");
    }
    for l in &r.lod {
        let at = l
            .worst_pixel
            .map_or("-".to_string(), |(x, y)| format!("({x}, {y})"));
        let _ = writeln!(
            s,
            "{:6} checked {} outside {} max_excess {:.4} level error max {:.4} p99 {:.4} worst {}",
            l.lookup, l.checked, l.outside, l.max_excess, l.max_error, l.p99_error, at
        );
    }
    for e in &r.expectations {
        let _ = writeln!(s, "expect: {e}");
    }
}

/// The artefacts beside the log, and the text ones quoted whole.
fn files(s: &mut String, case_dir: &Path) {
    let mut names: Vec<String> = std::fs::read_dir(case_dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n != "log.txt")
        .collect();
    names.sort();
    if names.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "\n== files in {}\n{}",
        case_dir.display(),
        names.join("  ")
    );
    for quoted in ["pixel.json", "worst.json", "scene.toml", "minimal.toml"] {
        if let Ok(text) = std::fs::read_to_string(case_dir.join(quoted)) {
            let _ = writeln!(s, "\n== {quoted}\n{}", one_line_per_key(&text));
        }
    }
}

/// A JSON object as `key: value` lines, each value on one line (a pixel's inputs and allowed
/// ranges read at a glance); any other text as it is.
fn one_line_per_key(text: &str) -> String {
    match serde_json::from_str::<serde_json::Value>(text) {
        Ok(serde_json::Value::Object(map)) => map
            .iter()
            .map(|(k, v)| format!("{k}: {v}"))
            .collect::<Vec<_>>()
            .join("\n"),
        _ => text.trim_end().to_string(),
    }
}

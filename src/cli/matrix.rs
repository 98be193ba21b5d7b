//! `conform --matrix FILE`: the same selection under several driver configurations, each an
//! environment a user could also give by hand (`conform --env KEY=VALUE`), each with its own
//! results folder and baseline, and a table of the outcomes (OUT/matrix.md).
//!
//! ```toml
//! [[config]]
//! name = "vector-width-128"
//! about = "llvmpipe's 128-bit code path"
//! env = { LP_NATIVE_VECTOR_WIDTH = "128" }
//! device = "SwiftShader"                        # --device; optional
//! validation_layer = "current"                  # --validation-layer; optional
//! baseline = "baselines/vector-width-128.csv"   # relative to the matrix file; optional
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{ensure, Context as _, Result};
use serde::Deserialize;

use super::conform::ConformArgs;
use crate::Cli;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MatrixFile {
    config: Vec<Config>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Config {
    name: String,
    #[serde(default)]
    about: String,
    #[serde(default)]
    env: BTreeMap<String, String>,
    /// `--device` for this configuration (e.g. "SwiftShader", the second driver).
    device: Option<String>,
    /// `--validation-layer` for this configuration (e.g. "current").
    validation_layer: Option<String>,
    baseline: Option<PathBuf>,
}

fn load(file: &Path) -> Result<Vec<Config>> {
    let text = std::fs::read_to_string(file)
        .with_context(|| format!("cannot read the matrix file {}", file.display()))?;
    let parsed: MatrixFile = toml::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "matrix file {}: {} (each [[config]] takes name, about, env, device, validation_layer, baseline)",
            file.display(),
            e.to_string().trim_end().replace('\n', " ")
        )
    })?;
    let dir = file.parent().unwrap_or(Path::new("."));
    let mut names = std::collections::BTreeSet::new();
    let mut configs = parsed.config;
    for c in &mut configs {
        ensure!(
            !c.name.is_empty() && c.name.chars().all(|ch| ch.is_ascii_alphanumeric() || "-_.".contains(ch)),
            "matrix file {}: config name {:?} must be letters, digits, - _ or . (it names a folder)",
            file.display(),
            c.name
        );
        ensure!(
            names.insert(c.name.clone()),
            "matrix file {}: config {:?} appears twice",
            file.display(),
            c.name
        );
        if let Some(b) = &mut c.baseline {
            *b = dir.join(&*b);
        }
    }
    ensure!(
        !configs.is_empty(),
        "matrix file {} has no [[config]]",
        file.display()
    );
    Ok(configs)
}

/// The child command for one configuration: the same selection, its own folder and baseline.
fn command(cli: &Cli, args: &ConformArgs, config: &Config, out: &Path) -> Result<Command> {
    ensure!(
        config.device.is_none() || cli.device.is_empty(),
        "configuration {:?} names its own device; leave --device off with --matrix",
        config.name
    );
    ensure!(
        config.validation_layer.is_none() || cli.validation_layer.is_none(),
        "configuration {:?} names its own validation layer; leave --validation-layer off with \
         --matrix",
        config.name
    );
    let exe = std::env::current_exe().context("locate the reflectbump executable")?;
    let mut cmd = Command::new(exe);
    // The same options as a worker gets, then this configuration's own outputs and selection.
    cmd.args(super::conform::child_args(cli, args, out))
        .arg(format!("--json={}", out.join("results.json").display()))
        .arg(format!("--timeout={}", args.timeout));
    cmd.args(args.select.child_args());
    if let Some(b) = &config.baseline {
        cmd.arg(format!("--baseline={}", b.display()));
    }
    for (k, v) in &config.env {
        cmd.arg(format!("--env={k}={v}"));
    }
    if let Some(d) = &config.device {
        cmd.arg(format!("--device={d}"));
    }
    if let Some(l) = &config.validation_layer {
        cmd.arg(format!("--validation-layer={l}"));
    }
    Ok(cmd)
}

/// Status counts of one configuration's results.json.
fn counts(out: &Path) -> Result<BTreeMap<String, usize>> {
    let path = out.join("results.json");
    let doc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&path).with_context(|| format!("read {}", path.display()))?,
    )
    .with_context(|| format!("parse {}", path.display()))?;
    let mut counts = BTreeMap::new();
    for case in doc["cases"].as_array().into_iter().flatten() {
        let status = case["status"].as_str().unwrap_or("?").to_string();
        *counts.entry(status).or_default() += 1;
    }
    Ok(counts)
}

const COLUMNS: [&str; 8] = [
    "Pass",
    "QualityWarning",
    "Fail",
    "Flake",
    "NotSupported",
    "Crash",
    "Timeout",
    "ResourceError",
];

pub fn run(cli: &Cli, args: &ConformArgs, file: &Path) -> Result<u8> {
    let configs = load(file)?;
    let mut table = format!(
        "| configuration | environment | {} | exit |\n|---|---|{}---|\n",
        COLUMNS.join(" | "),
        "---|".repeat(COLUMNS.len())
    );
    let mut codes = Vec::new();
    for config in &configs {
        let out = args.out.join(&config.name);
        let mut env: Vec<String> = config.env.iter().map(|(k, v)| format!("{k}={v}")).collect();
        env.extend(config.device.iter().map(|d| format!("--device {d}")));
        env.extend(
            config
                .validation_layer
                .iter()
                .map(|l| format!("--validation-layer {l}")),
        );
        let env = if env.is_empty() {
            "(none)".to_string()
        } else {
            env.join(" ")
        };
        println!("== configuration {}: {env}; {}", config.name, config.about);
        let status = command(cli, args, config, &out)?
            .status()
            .context("run a configuration's conform")?;
        let code = status.code();
        codes.push(code);
        let cells: Vec<String> = match counts(&out) {
            Ok(c) => COLUMNS
                .iter()
                .map(|k| c.get(*k).copied().unwrap_or(0).to_string())
                .collect(),
            Err(_) => COLUMNS.iter().map(|_| "-".to_string()).collect(),
        };
        let exit = code.map_or("signal".to_string(), |c| c.to_string());
        table.push_str(&format!(
            "| `{}` | `{env}` | {} | {exit} |\n",
            config.name,
            cells.join(" | ")
        ));
    }
    std::fs::create_dir_all(&args.out).with_context(|| format!("create {}", args.out.display()))?;
    std::fs::write(args.out.join("matrix.md"), &table).context("write matrix.md")?;
    print!("{table}");
    // The worst outcome wins: could not run (3), a regression (1), an improvement (2).
    Ok(if codes.contains(&Some(3)) {
        3
    } else if codes.iter().any(|c| !matches!(c, Some(0) | Some(2))) {
        1
    } else if codes.contains(&Some(2)) {
        2
    } else {
        0
    })
}

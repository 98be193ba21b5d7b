//! `OUT/run.json`: what produced a run (the tool and its commit, the device and driver, the
//! validation layer, the command line and the driver settings in the environment), its case
//! count and wall time, so a result handed to someone else says where it came from; and
//! `OUT/cases.json`, every case's figures with its results.csv word, which `reflectbump
//! report` reads back.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context as _, Result};
use serde::{Deserialize, Serialize};

use super::{CaseResult, Expectations};
use crate::vk::device::{version_string, LayerInfo};
use crate::vk::DeviceInfo;

/// The environment variables that change what a driver does or which one loads.
const SETTINGS: [&str; 9] = [
    "VK_ICD_FILENAMES",
    "VK_DRIVER_FILES",
    "VK_LAYER_PATH",
    "VK_ADD_LAYER_PATH",
    "VK_INSTANCE_LAYERS",
    "VK_LOADER_LAYERS_ENABLE",
    "MESA_VK_DEVICE_SELECT",
    "REFLECTBUMP_SPIRV_DIR",
    "REFLECTBUMP_DRIVERS",
];
/// Prefixes of driver settings: llvmpipe's and gallivm's (lavapipe), SwiftShader's.
const SETTING_PREFIXES: [&str; 4] = ["LP_", "GALLIVM_", "SWIFTSHADER_", "MESA_"];

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunInfo {
    pub tool: Tool,
    pub device: DeviceRecord,
    pub validation_layer: Option<LayerInfo>,
    /// The command line, as given.
    pub command_line: Vec<String>,
    /// The settings of SETTINGS and SETTING_PREFIXES that were set.
    pub environment: BTreeMap<String, String>,
    pub cases: usize,
    /// results.csv's words and how many cases carry each.
    pub counts: BTreeMap<String, usize>,
    /// Seconds since the Unix epoch when the run began, and how long it took.
    pub started_unix_s: u64,
    pub wall_s: f64,
    /// The shader modules `REFLECTBUMP_SPIRV_DIR` replaced, where it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shaders: Option<serde_json::Value>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Tool {
    pub name: String,
    pub version: String,
    /// The git commit built from (build.rs), `unknown` outside a checkout.
    pub commit: String,
}

impl Tool {
    pub fn this() -> Tool {
        Tool {
            name: env!("CARGO_PKG_NAME").into(),
            version: env!("CARGO_PKG_VERSION").into(),
            commit: env!("REFLECTBUMP_COMMIT").into(),
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DeviceRecord {
    pub name: String,
    /// The driver's name and version as VkPhysicalDeviceDriverProperties gives them.
    pub driver_info: String,
    pub vendor_id: String,
    pub device_id: String,
    /// VkPhysicalDeviceProperties::driverVersion, raw (its encoding is the vendor's).
    pub driver_version: u32,
    pub api_version: String,
    pub sub_pixel_precision_bits: u32,
    pub sub_texel_precision_bits: u32,
    pub mipmap_precision_bits: u32,
}

impl DeviceRecord {
    pub fn of(d: &DeviceInfo) -> DeviceRecord {
        DeviceRecord {
            name: d.name.clone(),
            driver_info: d.driver_info.clone(),
            vendor_id: format!("0x{:04x}", d.vendor_id),
            device_id: format!("0x{:04x}", d.device_id),
            driver_version: d.driver_version,
            api_version: version_string(d.api_version),
            sub_pixel_precision_bits: d.sub_pixel_precision_bits,
            sub_texel_precision_bits: d.sub_texel_precision_bits,
            mipmap_precision_bits: d.mipmap_precision_bits,
        }
    }
}

/// The driver settings of this process's environment.
pub fn driver_environment() -> BTreeMap<String, String> {
    std::env::vars()
        .filter(|(k, _)| {
            SETTINGS.contains(&k.as_str()) || SETTING_PREFIXES.iter().any(|p| k.starts_with(p))
        })
        .collect()
}

/// One case as cases.json holds it: its figures and its results.csv word.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CaseRecord {
    #[serde(flatten)]
    pub result: CaseResult,
    pub runner_status: String,
}

/// The records of a run's results, each with its word against `expected`.
pub fn records(results: &[CaseResult], expected: &Expectations) -> Vec<CaseRecord> {
    results
        .iter()
        .map(|r| CaseRecord {
            result: r.clone(),
            runner_status: expected.status_of(r).name(),
        })
        .collect()
}

pub fn count_words(records: &[CaseRecord]) -> BTreeMap<String, usize> {
    let mut counts = BTreeMap::new();
    for r in records {
        *counts.entry(r.runner_status.clone()).or_default() += 1;
    }
    counts
}

/// run.json and cases.json in `dir`.
pub fn write_run_files(dir: &Path, info: &RunInfo, records: &[CaseRecord]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
    let run = serde_json::to_string_pretty(info).context("run.json")?;
    std::fs::write(dir.join("run.json"), run + "\n").context("write run.json")?;
    let all = serde_json::to_string_pretty(records).context("cases.json")?;
    std::fs::write(dir.join("cases.json"), all + "\n").context("write cases.json")
}

/// A run folder's run.json and cases.json, read back (`reflectbump report`).
pub fn read_run_files(dir: &Path) -> Result<(RunInfo, Vec<CaseRecord>)> {
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read_to_string(&path).with_context(|| {
            format!(
                "cannot read {}: is {} the --out folder of a `reflectbump conform` run?",
                path.display(),
                dir.display()
            )
        })
    };
    let info = serde_json::from_str(&read("run.json")?)
        .with_context(|| format!("{} is not a run.json", dir.join("run.json").display()))?;
    let records = serde_json::from_str(&read("cases.json")?)
        .with_context(|| format!("{} is not a cases.json", dir.join("cases.json").display()))?;
    Ok((info, records))
}

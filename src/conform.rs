//! The conformance harness: a tree of cases with stable dotted names, the CTS status
//! vocabulary, artefacts for failing cases, and the outputs CI systems read (results.csv,
//! failures.csv, JSON, JUnit, gtest's console format for deqp-runner's gtest-runner).

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use serde::{Deserialize, Serialize};

use crate::compare::{self, OUTPUT_ROUNDING};
use crate::model::{Filter, Precision};
use crate::program::{ReflectForm, Technique};
use crate::scene::{BumpScale, Scene};
use crate::stability::GridStats;
use crate::stability::{Hard, Sweep};
use crate::texture::NormalFormat;
use crate::vk::Context;
use crate::{model_frame_with, render, report, Prepared};

/// What a case runs.
#[derive(Clone, Debug)]
pub enum CaseKind {
    /// A scene, GPU against the model, colours and probes.
    Scene(Box<Scene>),
    /// An exhaustive or random sweep of a normal encoding.
    Sweep(Sweep),
    /// A named hard case in one formulation of the reflect stage.
    Hard(Hard, ReflectForm),
    /// Directions on cube edges and corners: the face the device picks must be allowed.
    CubeTies,
    /// M^-T in f32 against f64 for near-singular modelviews (CPU only).
    NearSingular,
}

/// One case: what it runs and its stable name.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    pub kind: CaseKind,
}

impl Case {
    pub fn scene(&self) -> Option<&Scene> {
        match &self.kind {
            CaseKind::Scene(s) => Some(s),
            _ => None,
        }
    }
}

/// `technique.scene.stage0-format.filter.size[.bumps]`, e.g. `reflect.torus.hilo16.linear.256`.
pub fn case_name(scene: &Scene) -> String {
    let format = match scene.technique {
        Technique::Reflect => scene.normal_format.name(),
        Technique::PerVertex => "cube",
        Technique::Offset => "dsdt8",
        Technique::OffsetScale => "dsdt8-mag8",
        Technique::DotTexture2d => "dsdt8-one",
    };
    let size = if scene.width == scene.height {
        scene.width.to_string()
    } else {
        format!("{}x{}", scene.width, scene.height)
    };
    let mut name = format!(
        "{}.{}.{}.{}.{}",
        scene.technique.name(),
        scene.kind().name(),
        format,
        scene.filter.name(),
        size
    );
    if scene.bump != BumpScale::Normal {
        name = format!("{name}.{}-bumps", scene.bump.name());
    }
    name
}

/// Every built-in case: the scene cases, then the stability suite (sweeps, hard cases in
/// every formulation, cube ties, the near-singular modelview).
pub fn case_tree(width: u32, height: u32) -> Vec<Case> {
    let mut cases = scene_cases(width, height);
    for sweep in Sweep::ALL {
        cases.push(Case {
            name: sweep.name().into(),
            kind: CaseKind::Sweep(sweep),
        });
    }
    for hard in Hard::ALL {
        for form in ReflectForm::ALL {
            let name = format!("hard.{}.{}", hard.name(), form.name());
            cases.push(Case {
                name,
                kind: CaseKind::Hard(hard, form),
            });
        }
    }
    cases.push(Case {
        name: "hard.cube-ties.per-vertex".into(),
        kind: CaseKind::CubeTies,
    });
    cases.push(Case {
        name: "hard.near-singular-modelview.cpu".into(),
        kind: CaseKind::NearSingular,
    });
    cases
}

/// The scene cases: each scene x technique x normal format (where the technique has one) x
/// bump scale (where a bump map is read), LINEAR; and the normal-bump cases again NEAREST.
pub fn scene_cases(width: u32, height: u32) -> Vec<Case> {
    let mut cases = Vec::new();
    for kind in crate::scene::SceneKind::ALL {
        for &technique in kind.techniques() {
            let formats: &[NormalFormat] = if technique.uses_normal_format() {
                &NormalFormat::ALL
            } else {
                &[NormalFormat::Rgb8]
            };
            // Per-vertex reflection reads no bump map: large bumps would repeat the normal case.
            let bumps: &[BumpScale] = if technique == Technique::PerVertex {
                &[BumpScale::Normal]
            } else {
                &[BumpScale::Normal, BumpScale::Large]
            };
            for &format in formats {
                for &bump in bumps {
                    for filter in [Filter::Linear, Filter::Nearest] {
                        if filter == Filter::Nearest && bump != BumpScale::Normal {
                            continue;
                        }
                        let mut scene = Scene::new(kind, technique, format, width, height)
                            .expect("valid by construction");
                        scene.bump = bump;
                        scene.filter = filter;
                        let name = case_name(&scene);
                        cases.push(Case {
                            name,
                            kind: CaseKind::Scene(Box::new(scene)),
                        });
                    }
                }
            }
        }
    }
    cases
}

/// The gtest form of a dotted name: gtest-runner reads any line with a dot as a suite line, so
/// the test part carries no dots: `reflect.torus.hilo16.linear.256` <-> `reflect.torus_hilo16_linear_256`.
pub fn gtest_name(dotted: &str) -> String {
    match dotted.split_once('.') {
        Some((suite, rest)) => format!("{suite}.{}", rest.replace('.', "_")),
        None => dotted.to_string(),
    }
}

pub fn dotted_name(gtest: &str) -> String {
    match gtest.split_once('.') {
        Some((suite, rest)) => format!("{suite}.{}", rest.replace('_', ".")),
        None => gtest.to_string(),
    }
}

/// Cases whose name matches `filter` (a regex), then the `shard` = (k, n) part: every n-th case
/// starting at the k-th (1-based), so n shards cover every case exactly once.
pub fn select(
    cases: Vec<Case>,
    filter: Option<&str>,
    shard: Option<(usize, usize)>,
) -> Result<Vec<Case>> {
    let re = match filter {
        Some(f) => Some(
            regex::Regex::new(f).with_context(|| format!("--filter {f:?} is not a valid regex"))?,
        ),
        None => None,
    };
    let matching = cases
        .into_iter()
        .filter(|c| re.as_ref().is_none_or(|re| re.is_match(&c.name)));
    Ok(match shard {
        Some((k, n)) => matching.skip(k - 1).step_by(n).collect(),
        None => matching.collect(),
    })
}

/// Parses `K/N` with 1 <= K <= N.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--shard {s:?} is not K/N with 1 <= K <= N, e.g. 2/4");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The VK-GL-CTS status vocabulary (framework/qphelper/qpTestLog.h).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Status {
    Pass,
    /// Passes only the relaxed bound: the spec's minimum precision limits, not the device's.
    QualityWarning,
    /// The device lacks what the case needs (named in the detail).
    NotSupported,
    Fail,
    /// The case could not be set up (bad scene, texture file, allocation).
    ResourceError,
    Crash,
    Timeout,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Pass => "Pass",
            Status::QualityWarning => "QualityWarning",
            Status::NotSupported => "NotSupported",
            Status::Fail => "Fail",
            Status::ResourceError => "ResourceError",
            Status::Crash => "Crash",
            Status::Timeout => "Timeout",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        [
            Status::Pass,
            Status::QualityWarning,
            Status::NotSupported,
            Status::Fail,
            Status::ResourceError,
            Status::Crash,
            Status::Timeout,
        ]
        .into_iter()
        .find(|st| st.name() == s)
    }

    /// deqp-runner's success set: a warning or a skip does not fail a run.
    pub fn is_success(self) -> bool {
        matches!(
            self,
            Status::Pass | Status::QualityWarning | Status::NotSupported
        )
    }
}

/// One case's verdict and figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CaseResult {
    pub name: String,
    pub status: Status,
    pub detail: String,
    pub max_error: u8,
    #[serde(with = "crate::json_float")]
    pub mean_error: f64,
    pub failed_pixels: usize,
    pub candidate_accepted: usize,
    pub corner_pixels: usize,
    #[serde(with = "crate::json_float")]
    pub gpu_ms: f64,
    #[serde(with = "crate::json_float")]
    pub duration_s: f64,
    /// The probe check, stage by stage (observed / allowed per stage).
    #[serde(default)]
    pub stages: Vec<crate::model::bounds::StageStat>,
    #[serde(default)]
    pub non_finite: usize,
    /// The first stage, in program order, that a Fail is charged to: a probed stage
    /// (`operand`, `dots`, `eye`, `lookup`, `face`), or `colour` when every probed stage is in
    /// bounds and the final fetch or combination is not; empty when nothing failed.
    #[serde(default)]
    pub failing_stage: String,
}

impl CaseResult {
    pub fn without_figures(name: &str, status: Status, detail: String) -> Self {
        Self {
            name: name.to_string(),
            status,
            detail,
            max_error: 0,
            mean_error: 0.0,
            failed_pixels: 0,
            candidate_accepted: 0,
            corner_pixels: 0,
            gpu_ms: 0.0,
            duration_s: 0.0,
            stages: Vec::new(),
            non_finite: 0,
            failing_stage: String::new(),
        }
    }

    /// The largest observed/allowed ratio over the probed stages.
    pub fn worst_stage_ratio(&self) -> f64 {
        self.stages.iter().map(|s| s.max_ratio).fold(0.0, f64::max)
    }

    pub fn line(&self) -> String {
        format!(
            "{:14} {:44} max_err {:3} mean_err {:.4} failed {:5} candidate_accepted {:5} (corner {:3}) stage_ratio {:.3} gpu_ms {:8.3}{}",
            self.status.name(),
            self.name,
            self.max_error,
            self.mean_error,
            self.failed_pixels,
            self.candidate_accepted,
            self.corner_pixels,
            self.worst_stage_ratio(),
            self.gpu_ms,
            if self.detail.is_empty() { String::new() } else { format!("  ({})", self.detail) }
        )
    }
}

/// The environment variable that injects a fault into a named case, to test the harness:
/// `crash:<case>` aborts, `hang:<case>` never returns, `corrupt:<case>` damages the frame (a
/// block of inverted pixels) so the case fails and writes its artefacts, `nonfinite:<case>`
/// makes the case's figures infinite and NaN, as a driver that returns Inf would.
pub const FAULT_VAR: &str = "REFLECTBUMP_INJECT_FAULT";

/// What an injected fault does to a case that returns.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Fault {
    None,
    Corrupt,
    NonFinite,
}

/// Crashes or hangs here when asked to; otherwise says what to do to the case's outcome.
fn inject_fault(name: &str) -> Fault {
    let Ok(spec) = std::env::var(FAULT_VAR) else {
        return Fault::None;
    };
    match spec.split_once(':') {
        Some(("crash", target)) if target == name => std::process::abort(),
        Some(("hang", target)) if target == name => loop {
            std::thread::sleep(std::time::Duration::from_secs(3600));
        },
        Some(("corrupt", target)) if target == name => Fault::Corrupt,
        Some(("nonfinite", target)) if target == name => Fault::NonFinite,
        _ => Fault::None,
    }
}

/// The injected non-finite figures: the first stage's ratio infinite, the mean NaN.
fn make_non_finite(r: &mut CaseResult) {
    if r.stages.is_empty() {
        r.stages.push(crate::model::bounds::StageStat {
            stage: "lookup".into(),
            ..Default::default()
        });
    }
    r.stages[0].max_ratio = f64::INFINITY;
    r.stages[0].max_observed = f64::NAN;
    r.mean_error = f64::NAN;
    r.gpu_ms = f64::INFINITY;
    r.status = Status::Fail;
    r.failing_stage = r.stages[0].stage.clone();
    r.detail = format!(
        "stage {} out of bounds: observed/allowed inf (injected by {FAULT_VAR})",
        r.stages[0].stage
    );
}

/// The stage a failure is charged to when every probed stage is in bounds: the program's last
/// fetch (the cube or 2D environment texel) and what combines it into the output colour.
pub const COLOUR_STAGE: &str = "colour";

/// The spec's minimum precision limits (subPixelPrecisionBits and subTexelPrecisionBits are at
/// least 4, Vulkan "Limit Requirements"): the relaxed bound that QualityWarning stands for.
pub const SPEC_MINIMUM_PRECISION_BITS: u32 = 4;

/// Runs one case on the device; failing cases write their artefacts under `out/<name>/`.
pub fn run_case(ctx: &Context, case: &Case, out: Option<&Path>, rerun: &str) -> CaseResult {
    let start = Instant::now();
    let fault = inject_fault(&case.name);
    let corrupt = fault == Fault::Corrupt;
    let mut result = run_case_inner(ctx, case, out, rerun, corrupt).unwrap_or_else(|e| {
        CaseResult::without_figures(&case.name, Status::ResourceError, format!("{e:#}"))
    });
    if fault == Fault::NonFinite {
        make_non_finite(&mut result);
    }
    result.duration_s = start.elapsed().as_secs_f64();
    result
}

fn run_case_inner(
    ctx: &Context,
    case: &Case,
    out: Option<&Path>,
    rerun: &str,
    corrupt: bool,
) -> Result<CaseResult> {
    let scene = match &case.kind {
        CaseKind::Scene(s) => s,
        CaseKind::Hard(hard, form) => match hard.scene(*form) {
            Some(s) => &s.clone(),
            None => return run_grid_case(ctx, case, *hard, *form),
        },
        CaseKind::Sweep(sweep) => return run_sweep_case(ctx, case, *sweep),
        CaseKind::CubeTies => return run_ties_case(ctx, case),
        CaseKind::NearSingular => return Ok(run_near_singular_case(case)),
    };
    let max = ctx.info.max_image_dimension_2d;
    if scene.width > max || scene.height > max {
        return Ok(CaseResult::without_figures(
            &case.name,
            Status::NotSupported,
            format!(
                "{}x{} exceeds maxImageDimension2D = {max}",
                scene.width, scene.height
            ),
        ));
    }
    let prepared = Prepared::new(scene)?;
    let mut frame = render(ctx, &prepared)?;
    if corrupt {
        let w = frame.width as usize;
        for y in 0..(frame.height as usize).min(16) {
            for x in 0..w.min(16) {
                for c in 0..3 {
                    frame.rgba[(y * w + x) * 4 + c] ^= 0xff;
                }
            }
        }
    }
    let gpu_ms = frame.gpu_ms;
    // The probe variant must draw the same colours, and its stages must stay in bounds.
    let probed = crate::render_with_probes(ctx, &prepared)?;
    let probes = probed
        .probes
        .as_ref()
        .context("the probe draw returned no probes")?;
    let device = Precision::for_device(
        ctx.info.sub_pixel_precision_bits,
        ctx.info.sub_texel_precision_bits,
    );
    let model = model_frame_with(&prepared, device);
    let strict = crate::check(&model, &frame);
    let report = model.check_probes(probes);
    let probe_colour_differs = probed.rgba != frame.rgba && !corrupt;
    let (status, failing_stage, detail) = if probe_colour_differs {
        (
            Status::Fail,
            COLOUR_STAGE.to_string(),
            "the probe variant draws other colours than the plain program".to_string(),
        )
    } else if report.non_finite > 0 {
        let stage = report
            .first_non_finite_stage()
            .unwrap_or(COLOUR_STAGE)
            .to_string();
        let detail = format!(
            "{} pixels with NaN or Inf in a probe, first in stage {stage}",
            report.non_finite
        );
        (Status::Fail, stage, detail)
    } else if let Some(stage) = report.first_failing_stage() {
        (
            Status::Fail,
            stage.stage.clone(),
            format!(
                "stage {} out of bounds: observed/allowed {:.3} at {:?}",
                stage.stage,
                stage.max_ratio,
                stage.worst_pixel.unwrap_or_default()
            ),
        )
    } else if strict.passed() {
        (Status::Pass, String::new(), String::new())
    } else {
        let min = SPEC_MINIMUM_PRECISION_BITS;
        let relaxed_model = model_frame_with(&prepared, Precision::for_device(min, min));
        let relaxed = compare::compare(
            &frame.rgba,
            &relaxed_model.reference,
            model.width,
            model.height,
            OUTPUT_ROUNDING,
            |x, y| relaxed_model.candidates(x, y),
        );
        if relaxed.passed() {
            (
                Status::QualityWarning,
                String::new(),
                format!("passes only with {min} sub-pixel and sub-texel bits"),
            )
        } else {
            let at = strict.first_failure.unwrap_or_default();
            (
                Status::Fail,
                COLOUR_STAGE.to_string(),
                format!(
                    "stage {COLOUR_STAGE}: {} pixels fail, first at {at:?}; every probed stage in bounds",
                    strict.failed
                ),
            )
        }
    };
    if status != Status::Pass && matches!(case.kind, CaseKind::Scene(_)) {
        if let Some(out) = out {
            let dir = out.join(&case.name);
            let outcome = crate::CaseOutcome {
                name: case.name.clone(),
                comparison: strict.clone(),
                gpu_ms: frame.gpu_ms,
                reference_vs_truth: 0,
                reference: model.reference.clone(),
                frame,
            };
            report::write_failure_artefacts(&dir, &outcome)?;
            report::write_probes(&dir, &probed)?;
            std::fs::write(dir.join("scene.toml"), scene.to_toml()?)
                .with_context(|| format!("write {}", dir.join("scene.toml").display()))?;
            let command = format!("{rerun} --scene {}\n", dir.join("scene.toml").display());
            std::fs::write(dir.join("command.txt"), command)
                .with_context(|| format!("write {}", dir.join("command.txt").display()))?;
        }
    }
    Ok(CaseResult {
        name: case.name.clone(),
        status,
        detail,
        max_error: strict.max_error,
        mean_error: strict.mean_error,
        failed_pixels: strict.failed,
        candidate_accepted: strict.candidate_accepted,
        corner_pixels: strict.any_accepted,
        gpu_ms,
        duration_s: 0.0,
        stages: report.stages,
        non_finite: report.non_finite,
        failing_stage,
    })
}

fn stability_result(case: &Case, stats: &GridStats, detail_extra: &str) -> CaseResult {
    let passed = stats.non_finite == 0 && stats.max_ratio <= 1.0;
    let mut r = CaseResult::without_figures(
        &case.name,
        if passed { Status::Pass } else { Status::Fail },
        format!(
            "{} px, max angle {:.3e} rad, observed/allowed {:.3} (fp32 bound {:.3}), unbounded {}, NaN/Inf {}{detail_extra}",
            stats.pixels, stats.max_angle, stats.max_ratio, stats.max_ratio_fp32, stats.unbounded, stats.non_finite
        ),
    );
    r.non_finite = stats.non_finite;
    if !passed {
        r.failing_stage = "lookup".into();
    }
    r.stages = vec![crate::model::bounds::StageStat {
        stage: "lookup".into(),
        checked: stats.pixels,
        unbounded: stats.unbounded,
        max_observed: stats.max_angle,
        max_ratio: stats.max_ratio,
        worst_pixel: None,
        non_finite: stats.non_finite,
    }];
    r
}

fn not_supported(ctx: &Context, case: &Case, form: ReflectForm) -> Option<CaseResult> {
    (form == ReflectForm::Fp16 && !ctx.info.shader_float16).then(|| {
        CaseResult::without_figures(
            &case.name,
            Status::NotSupported,
            "the device lacks shaderFloat16".into(),
        )
    })
}

fn run_grid_case(ctx: &Context, case: &Case, hard: Hard, form: ReflectForm) -> Result<CaseResult> {
    if let Some(r) = not_supported(ctx, case, form) {
        return Ok(r);
    }
    let mut total = GridStats::default();
    for (texels, format, inputs) in hard.grids() {
        let s = crate::stability::run_grid(ctx, texels, format, form, inputs)?;
        total = GridStats {
            pixels: total.pixels + s.pixels,
            non_finite: total.non_finite + s.non_finite,
            max_angle: total.max_angle.max(s.max_angle),
            max_ratio: total.max_ratio.max(s.max_ratio),
            max_ratio_fp32: total.max_ratio_fp32.max(s.max_ratio_fp32),
            unbounded: total.unbounded + s.unbounded,
        };
    }
    Ok(stability_result(case, &total, ""))
}

fn run_sweep_case(ctx: &Context, case: &Case, sweep: Sweep) -> Result<CaseResult> {
    let start = Instant::now();
    let stats = sweep.run(ctx)?;
    Ok(stability_result(
        case,
        &stats,
        &format!(", {:.1} s", start.elapsed().as_secs_f64()),
    ))
}

fn run_ties_case(ctx: &Context, case: &Case) -> Result<CaseResult> {
    let ties = crate::stability::cube_ties(ctx)?;
    let passed = ties.iter().all(|t| t.accepted);
    let detail = ties
        .iter()
        .map(|t| {
            format!(
                "{:?} -> face {:?} of {:?}",
                t.direction, t.chosen, t.allowed
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    Ok(CaseResult::without_figures(
        &case.name,
        if passed { Status::Pass } else { Status::Fail },
        detail,
    ))
}

fn run_near_singular_case(case: &Case) -> CaseResult {
    let rows = crate::stability::near_singular_modelview();
    let passed = rows.iter().all(|&(_, angle, bound)| angle <= bound);
    let detail = rows
        .iter()
        .map(|(c, a, b)| format!("cond {c:.0e}: R moves {a:.2e} rad (bound {b:.2e})"))
        .collect::<Vec<_>>()
        .join("; ");
    CaseResult::without_figures(
        &case.name,
        if passed { Status::Pass } else { Status::Fail },
        detail,
    )
}

/// A baseline in deqp-runner's failures.csv format: `test,status` per line.
pub fn read_baseline(path: &Path) -> Result<BTreeMap<String, Status>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read baseline {}", path.display()))?;
    let mut out = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let Some((name, status)) = line.split_once(',') else {
            bail!(
                "{}:{}: expected `test,status`, got {line:?}",
                path.display(),
                i + 1
            );
        };
        let status = Status::parse(status.trim()).with_context(|| {
            format!("{}:{}: unknown status {status:?} (Pass, Fail, QualityWarning, NotSupported, ResourceError, Crash, Timeout)", path.display(), i + 1)
        })?;
        out.insert(name.trim().to_string(), status);
    }
    Ok(out)
}

/// How a run compares with its baseline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunVerdict {
    /// Every case is a success or an expected failure.
    Good,
    /// Some case fails that the baseline does not expect (exit 1).
    Regression,
    /// Nothing regressed, but some expected failure now passes (exit 2).
    UnexpectedImprovement,
}

pub fn verdict(results: &[CaseResult], baseline: &BTreeMap<String, Status>) -> RunVerdict {
    let mut improved = false;
    for r in results {
        match (baseline.get(&r.name), r.status.is_success()) {
            (None, true) => {}
            (None, false) => return RunVerdict::Regression,
            (Some(&expected), false) if expected == r.status => {}
            (Some(_), false) => return RunVerdict::Regression,
            (Some(_), true) => improved = true,
        }
    }
    if improved {
        RunVerdict::UnexpectedImprovement
    } else {
        RunVerdict::Good
    }
}

/// results.csv (every case: `test,status,duration_s`) and failures.csv (non-successes:
/// `test,status`, usable as a baseline), sorted by name, as deqp-runner writes them.
pub fn write_csvs(dir: &Path, results: &[CaseResult]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
    let mut sorted: Vec<&CaseResult> = results.iter().collect();
    sorted.sort_by(|a, b| a.name.cmp(&b.name));
    let all: String = sorted
        .iter()
        .map(|r| format!("{},{},{:.3}\n", r.name, r.status.name(), r.duration_s))
        .collect();
    let failures: String = sorted
        .iter()
        .filter(|r| !r.status.is_success())
        .map(|r| format!("{},{}\n", r.name, r.status.name()))
        .collect();
    std::fs::write(dir.join("results.csv"), all).context("write results.csv")?;
    std::fs::write(dir.join("failures.csv"), failures).context("write failures.csv")
}

/// The JSON report: the device and every case's figures.
pub fn write_json(
    path: &Path,
    device: &crate::vk::DeviceInfo,
    results: &[CaseResult],
) -> Result<()> {
    let doc = serde_json::json!({
        "device": {
            "name": device.name,
            "driver_info": device.driver_info,
            "api_version": format!(
                "{}.{}.{}",
                ash::vk::api_version_major(device.api_version),
                ash::vk::api_version_minor(device.api_version),
                ash::vk::api_version_patch(device.api_version)
            ),
            "sub_pixel_precision_bits": device.sub_pixel_precision_bits,
            "sub_texel_precision_bits": device.sub_texel_precision_bits,
        },
        "cases": results,
    });
    write_file(path, serde_json::to_string_pretty(&doc)?.as_bytes())
}

/// JUnit XML, one test case per case, failures carrying the detail.
pub fn write_junit(path: &Path, results: &[CaseResult]) -> Result<()> {
    use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};
    let mut suite = TestSuite::new("reflectbump");
    for r in results {
        let mut status = match r.status {
            Status::Pass | Status::QualityWarning => TestCaseStatus::success(),
            Status::NotSupported => TestCaseStatus::skipped(),
            Status::Fail => TestCaseStatus::non_success(NonSuccessKind::Failure),
            Status::ResourceError | Status::Crash | Status::Timeout => {
                TestCaseStatus::non_success(NonSuccessKind::Error)
            }
        };
        if !r.detail.is_empty() || r.status != Status::Pass {
            status.set_message(format!("{}: {}", r.status.name(), r.detail));
        }
        let mut case = TestCase::new(r.name.clone(), status);
        case.set_time(std::time::Duration::from_secs_f64(r.duration_s));
        suite.add_test_case(case);
    }
    let mut report = Report::new("reflectbump conform");
    report.add_test_suite(suite);
    write_file(
        path,
        report.to_string().context("serialise JUnit")?.as_bytes(),
    )
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
    }
    std::fs::write(path, bytes).with_context(|| format!("write {}", path.display()))
}

/// The line a worker process prints per finished case, read by the parent.
pub const RESULT_PREFIX: &str = "@@reflectbump-result ";

/// Runs `cases` in child processes of `exe` (one at a time, each running the remaining cases),
/// so a crash or a hang costs only the case it happens in: a child that dies marks its current
/// case Crash, one silent for `timeout` is killed and its case marked Timeout; then a new child
/// takes the rest. `child_args` are the arguments that select the cases' source (size, scene).
pub fn run_isolated(
    exe: &Path,
    child_args: &[String],
    cases: &[Case],
    timeout: std::time::Duration,
    mut on_result: impl FnMut(&CaseResult),
) -> Result<Vec<CaseResult>> {
    use std::io::BufRead;
    use std::process::{Command, Stdio};
    use std::sync::mpsc;

    let mut results: Vec<CaseResult> = Vec::new();
    let mut remaining: Vec<&Case> = cases.iter().collect();
    while !remaining.is_empty() {
        let names: Vec<String> = remaining.iter().map(|c| c.name.clone()).collect();
        let mut child = Command::new(exe)
            .args(child_args)
            .arg("--worker")
            .args(names.iter().map(|n| format!("--case={n}")))
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .with_context(|| format!("spawn worker {}", exe.display()))?;
        let stdout = child.stdout.take().context("worker stdout")?;
        let (tx, rx) = mpsc::channel::<String>();
        let reader = std::thread::spawn(move || {
            for line in std::io::BufReader::new(stdout)
                .lines()
                .map_while(Result::ok)
            {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let mut done = 0;
        let mut ended: Option<Status> = None;
        while done < names.len() {
            match rx.recv_timeout(timeout) {
                Ok(line) => {
                    if let Some(json) = line.strip_prefix(RESULT_PREFIX) {
                        let r = read_result_line(json, &names[done]);
                        on_result(&r);
                        results.push(r);
                        done += 1;
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    let _ = child.kill();
                    ended = Some(Status::Timeout);
                    break;
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    ended = Some(Status::Crash);
                    break;
                }
            }
        }
        let exit = child.wait().context("wait for worker")?;
        let _ = reader.join();
        if done < names.len() {
            let status = ended.unwrap_or(Status::Crash);
            let detail = match status {
                Status::Timeout => format!(
                    "no result within {:.0} s; worker killed",
                    timeout.as_secs_f64()
                ),
                _ => format!("worker exited: {exit}"),
            };
            let r = CaseResult::without_figures(&names[done], status, detail);
            on_result(&r);
            results.push(r);
            done += 1;
        }
        remaining = remaining.split_off(done.min(remaining.len()));
    }
    Ok(results)
}

/// A worker's result line, or, where the parent cannot read it, a `Crash` of the case it
/// stands for (`expected`) with the line quoted: one bad line must not end the run.
fn read_result_line(json: &str, expected: &str) -> CaseResult {
    match serde_json::from_str::<CaseResult>(json) {
        Ok(r) if r.name == expected => r,
        Ok(r) => CaseResult::without_figures(
            expected,
            Status::Crash,
            format!("the worker reported case {:?} in place of this one", r.name),
        ),
        Err(e) => {
            let quoted: String = json.chars().take(400).collect();
            CaseResult::without_figures(
                expected,
                Status::Crash,
                format!("unreadable worker result line ({e}): {quoted}"),
            )
        }
    }
}

/// A scene file as a case, named like the built-in case it would be.
pub fn case_from_file(path: &Path) -> Result<Case> {
    let scene = Scene::load(path)?;
    Ok(Case {
        name: case_name(&scene),
        kind: CaseKind::Scene(Box::new(scene)),
    })
}

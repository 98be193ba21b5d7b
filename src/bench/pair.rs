//! A against B: two devices timed in one run, frames interleaved (`bench --device A --device
//! B`), or this run against a saved one (`bench --compare OLD/bench.json`); per variant each
//! side's median, B / A with its 95 % interval, and the verdict against a threshold.

use std::path::Path;

use anyhow::{Context as _, Result};
use serde::Serialize;

use super::compare::{paired_ratio, unpaired_ratio, Ratio, Verdict};
use super::run::{renderers, selected_variants};
use super::{profiles, stats, BenchOptions, Profile, Report};
use crate::vk::Context;
use crate::Prepared;

/// One variant, A against B.
#[derive(Clone, Debug, Serialize)]
pub struct PairRow {
    pub variant: String,
    pub a_median_ms: f64,
    pub b_median_ms: f64,
    /// B / A.
    pub ratio: Ratio,
    pub verdict: Verdict,
    /// Each side's time over its own floor.fetch in the same rounds (the cost decomposition
    /// side by side: where one side's extra time goes).
    pub a_over_fetch: Ratio,
    pub b_over_fetch: Ratio,
    pub a_frames_ms: Vec<f64>,
    pub b_frames_ms: Vec<f64>,
}

/// A against B, every variant.
#[derive(Clone, Debug, Serialize)]
pub struct PairReport {
    pub a: String,
    pub b: String,
    /// Whether A and B were timed in the same rounds (two devices) or in two runs (a saved
    /// report): an across-run ratio also carries the drift between the runs.
    pub interleaved: bool,
    pub same_device: bool,
    pub threshold: f64,
    pub rows: Vec<PairRow>,
    /// Where each technique's time goes on each side (profile.rs).
    pub a_profiles: Vec<Profile>,
    pub b_profiles: Vec<Profile>,
}

fn row(variant: String, a: Vec<f64>, b: Vec<f64>, paired: bool, threshold: f64) -> PairRow {
    let ratio = match paired {
        true => paired_ratio(&a, &b),
        false => unpaired_ratio(&a, &b),
    };
    PairRow {
        variant,
        a_median_ms: stats(&a).median,
        b_median_ms: stats(&b).median,
        ratio,
        verdict: Verdict::of(ratio, threshold),
        a_over_fetch: Ratio::default(),
        b_over_fetch: Ratio::default(),
        a_frames_ms: a,
        b_frames_ms: b,
    }
}

/// Times every variant on both devices, round by round and within a round A then B for each
/// variant, so that drift over the run hits both sides alike; the warm-up rounds are dropped.
pub fn run_pair(
    a: &Context,
    b: &Context,
    o: &BenchOptions,
    threshold: f64,
    mut progress: impl FnMut(&str, u64, u64),
) -> Result<PairReport> {
    let fp16 = a.info.shader_float16 && b.info.shader_float16;
    let vs = selected_variants(o, fp16);
    let prepared: Vec<Prepared> = vs
        .iter()
        .map(|v| Prepared::new(&v.scene))
        .collect::<Result<_>>()?;
    let draws: Vec<(&Prepared, Option<crate::render::Pass>)> =
        vs.iter().zip(&prepared).map(|(v, p)| (p, v.pass)).collect();
    let ra = renderers(a, &draws)?;
    let rb = match renderers(b, &draws) {
        Ok(rb) => rb,
        Err(e) => {
            ra.into_iter().for_each(|r| r.destroy(a));
            return Err(e);
        }
    };
    let mut frames = vec![(Vec::new(), Vec::new()); vs.len()];
    let total = ((o.warmup + o.frames) * vs.len()) as u64;
    let timed = (|| {
        for round in 0..o.warmup + o.frames {
            for (i, ((x, y), f)) in ra.iter().zip(&rb).zip(frames.iter_mut()).enumerate() {
                let (ta, tb) = (x.frame(a)?.gpu_ms, y.frame(b)?.gpu_ms);
                if round >= o.warmup {
                    f.0.push(ta);
                    f.1.push(tb);
                }
                let done = (round * vs.len() + i + 1) as u64;
                progress(&vs[i].key.name(), done, total);
            }
        }
        Ok::<(), anyhow::Error>(())
    })();
    ra.into_iter().for_each(|r| r.destroy(a));
    rb.into_iter().for_each(|r| r.destroy(b));
    timed?;
    let rows = vs
        .iter()
        .zip(frames)
        .map(|(v, (fa, fb))| row(v.key.name(), fa, fb, true, threshold))
        .collect();
    let rows = with_floor_ratios(rows);
    Ok(PairReport {
        a: a.info.name.clone(),
        b: b.info.name.clone(),
        interleaved: true,
        same_device: a.info.name == b.info.name,
        threshold,
        a_profiles: side_profiles(&rows, |r| &r.a_frames_ms),
        b_profiles: side_profiles(&rows, |r| &r.b_frames_ms),
        rows,
    })
}

/// This run (B) against a saved bench.json (A): each variant both have, the frames of two runs.
pub fn compare_with_saved(new: &Report, old_path: &Path, threshold: f64) -> Result<PairReport> {
    let text = std::fs::read_to_string(old_path)
        .with_context(|| format!("cannot read {}", old_path.display()))?;
    let old: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a bench.json", old_path.display()))?;
    let old_device = old["device"]["name"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    let variants = old["variants"].as_array().with_context(|| {
        format!(
            "{} has no variants: is it a `reflectbump bench` bench.json?",
            old_path.display()
        )
    })?;
    let mut rows = Vec::new();
    for v in &new.variants {
        let saved = variants.iter().find(|o| o["name"] == v.name.as_str());
        let frames: Vec<f64> = saved
            .and_then(|o| o["gpu_frames_ms"].as_array())
            .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
            .unwrap_or_default();
        if frames.is_empty() {
            continue;
        }
        rows.push(row(
            v.name.clone(),
            frames,
            v.gpu_frames_ms.clone(),
            false,
            threshold,
        ));
    }
    anyhow::ensure!(
        !rows.is_empty(),
        "{} holds no frames of this run's variants (a bench.json of an older reflectbump has \
         none: re-run it with this one)",
        old_path.display()
    );
    let rows = with_floor_ratios(rows);
    let new_device = new.device["name"].as_str().unwrap_or_default().to_string();
    Ok(PairReport {
        a: format!("{} ({old_device})", old_path.display()),
        same_device: old_device == new_device,
        b: format!("this run ({new_device})"),
        interleaved: false,
        threshold,
        a_profiles: side_profiles(&rows, |r| &r.a_frames_ms),
        b_profiles: side_profiles(&rows, |r| &r.b_frames_ms),
        rows,
    })
}

/// One side's profiles, from its frames of each row.
fn side_profiles(rows: &[PairRow], side: impl Fn(&PairRow) -> &Vec<f64>) -> Vec<Profile> {
    let names: Vec<String> = rows.iter().map(|r| r.variant.clone()).collect();
    profiles(&names, |n| {
        rows.iter()
            .find(|r| r.variant == n)
            .map(|r| side(r).as_slice())
    })
}

/// Fills each row's ratio to its side's floor.fetch, paired round by round.
fn with_floor_ratios(mut rows: Vec<PairRow>) -> Vec<PairRow> {
    let Some(floor) = rows.iter().find(|r| r.variant == "floor.fetch").cloned() else {
        return rows;
    };
    for r in &mut rows {
        r.a_over_fetch = paired_ratio(&floor.a_frames_ms, &r.a_frames_ms);
        r.b_over_fetch = paired_ratio(&floor.b_frames_ms, &r.b_frames_ms);
    }
    rows
}

impl PairReport {
    /// Whether any variant is slower on B beyond the threshold.
    pub fn any_slower(&self) -> bool {
        self.rows.iter().any(|r| r.verdict == Verdict::Slower)
    }

    pub fn table(&self) -> String {
        let mut s = format!("A = {}\nB = {}\n", self.a, self.b);
        s += &match (self.interleaved, self.same_device) {
            (true, _) => "timed in the same rounds, frames interleaved A B A B\n".to_string(),
            (false, true) => "across runs on the same device: the interval also carries the drift between the runs\n".to_string(),
            (false, false) => "ACROSS MACHINES: another device recorded A; the ratio compares two machines, not two builds\n".to_string(),
        };
        s += &format!(
            "{:26} {:>10} {:>10} {:>24} {:>8} {:>23} {:>23}\n",
            "variant",
            "A_ms",
            "B_ms",
            "B/A [95 % interval]",
            "verdict",
            "A/floor.fetch",
            "B/floor.fetch"
        );
        for r in &self.rows {
            s += &format!(
                "{:26} {:10.3} {:10.3} {:>24} {:>8} {:>23} {:>23}\n",
                r.variant,
                r.a_median_ms,
                r.b_median_ms,
                r.ratio.to_string(),
                r.verdict.word(),
                r.a_over_fetch.to_string(),
                r.b_over_fetch.to_string()
            );
        }
        s += &format!(
            "verdict: slower or faster where the whole interval lies beyond {:.0} % of 1\n",
            self.threshold * 100.0
        );
        for (a, b) in self.a_profiles.iter().zip(&self.b_profiles) {
            s += &format!(
                "\nwhere {} goes, in units of each side's floor.fetch: A {} | B {}\n",
                a.variant, a.total, b.total
            );
            for (pa, pb) in a.parts.iter().zip(&b.parts) {
                s += &format!(
                    "  {:52} A {:>24} | B {:>24}\n",
                    pa.part,
                    pa.share.to_string(),
                    pb.share.to_string()
                );
            }
        }
        s
    }

    /// `name.txt` and `name.json` in `dir`.
    pub fn write(&self, dir: &Path, name: &str) -> Result<()> {
        std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
        std::fs::write(dir.join(format!("{name}.txt")), self.table())
            .with_context(|| format!("write {name}.txt"))?;
        std::fs::write(
            dir.join(format!("{name}.json")),
            serde_json::to_string_pretty(self)?,
        )
        .with_context(|| format!("write {name}.json"))
    }
}

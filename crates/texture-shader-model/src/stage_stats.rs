//! What a stage check reports: each probed stage's figures over a frame (the fragment stages of
//! `bounds`, the GPU set-up's `vertex` stage of `vertex`), and a frame's report in program
//! order.

use serde::{Deserialize, Serialize};

/// One stage's figures over a frame.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct StageStat {
    /// The stage's name (`operand`, `dots`, `eye`, `lookup`, `vertex`).
    pub stage: String,
    /// Pixels checked (coverage certain, the stage bounded).
    pub checked: usize,
    /// Pixels where the bound is infinite (a divisor interval reaches 0): only finiteness is
    /// checked there.
    pub unbounded: usize,
    /// Largest |GPU - truth| (radians for `lookup` of a cube direction).
    #[serde(with = "crate::json_float")]
    pub max_observed: f64,
    /// Largest observed / allowed; > 1 is a failure.
    #[serde(with = "crate::json_float")]
    pub max_ratio: f64,
    /// The pixel of the largest ratio.
    pub worst_pixel: Option<(u32, u32)>,
    /// The `vertex` stage's worst vertex (its index in the vertex buffer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worst_vertex: Option<u32>,
    /// Pixels where this stage's probe holds NaN or Inf.
    #[serde(default)]
    pub non_finite: usize,
}

impl StageStat {
    /// Adds the figures of `later`, the next part of the frame in row order: on a tie of
    /// ratios the worst pixel stays this part's, the first in the frame as in one pass.
    fn merge(&mut self, later: StageStat) {
        self.checked += later.checked;
        self.unbounded += later.unbounded;
        self.non_finite += later.non_finite;
        self.max_observed = self.max_observed.max(later.max_observed);
        if later.max_ratio > self.max_ratio {
            self.max_ratio = later.max_ratio;
            self.worst_pixel = later.worst_pixel;
            self.worst_vertex = later.worst_vertex;
        }
    }
}

/// A frame's probes checked stage by stage.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ProbeReport {
    /// Each probed stage's figures, in program order.
    pub stages: Vec<StageStat>,
    /// Probe values that are NaN or infinite.
    pub non_finite: usize,
    /// The LOD probes' figures, one per mip-mapped implicit-LOD lookup.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lod: Vec<super::lod_probe::LodStat>,
}

impl ProbeReport {
    /// No figures yet, one per stage of `stages`: what a part of a frame is counted into.
    pub fn empty(stages: &[&str]) -> Self {
        Self {
            stages: stages
                .iter()
                .map(|s| StageStat {
                    stage: s.to_string(),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        }
    }

    /// The figures of this part of a frame and of `later`, the next part in row order, made
    /// from the same `empty` stages.
    pub fn merge(mut self, later: Self) -> Self {
        for (stage, later) in self.stages.iter_mut().zip(later.stages) {
            stage.merge(later);
        }
        self.non_finite += later.non_finite;
        self.lod.extend(later.lod);
        self
    }

    /// Whether every stage is within its bounds and every value finite.
    pub fn passed(&self) -> bool {
        self.non_finite == 0 && self.stages.iter().all(|s| s.max_ratio <= 1.0)
    }

    /// The first stage in program order whose bound is broken.
    pub fn first_failing_stage(&self) -> Option<&StageStat> {
        self.stages.iter().find(|s| s.max_ratio > 1.0)
    }

    /// The first stage in program order whose probe holds a NaN or an Inf.
    pub fn first_non_finite_stage(&self) -> Option<&str> {
        self.stages
            .iter()
            .find(|s| s.non_finite > 0)
            .map(|s| s.stage.as_str())
    }

    /// The figures of the stage called `name`.
    pub fn stage(&self, name: &str) -> Option<&StageStat> {
        self.stages.iter().find(|s| s.stage == name)
    }
}

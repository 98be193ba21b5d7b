//! Ratios a profiler can trust: the ratio of two medians with a 95 % bootstrap interval, and
//! the verdict word it earns against a threshold.
//!
//! The interval is the bootstrap percentile interval of median(B) / median(A) (Efron and
//! Tibshirani, "An Introduction to the Bootstrap", ch. 13): the rounds are resampled with
//! replacement and the ratio recomputed. Where A and B were timed in the same rounds (two
//! devices, or a variant and its floor, interleaved frame by frame) a round's two frames are
//! resampled together, so drift that slows both alike cancels out of the ratio; where they
//! come from two runs (`--compare`), each side is resampled on its own. The median, not the
//! mean, because a shared machine's frames have a heavy right tail (a descheduled worker).

use serde::{Deserialize, Serialize};

use super::stats;

/// Bootstrap resamples per interval: the percentiles' own error is then well under the
/// interval's width (2000 is the book's figure for percentile intervals).
const RESAMPLES: usize = 2000;
/// Fixed, so a report recomputed from the same frames gives the same interval.
const SEED: u64 = 0x5eed_f00d;

/// B / A with its interval.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Ratio {
    pub ratio: f64,
    pub lo: f64,
    pub hi: f64,
}

/// What a ratio says about B against A, given a threshold t: `slower` when the whole interval
/// lies above 1 + t, `faster` when it lies below 1 / (1 + t), `same` otherwise (the interval
/// reaches within t of 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Faster,
    Slower,
    Same,
}

impl Verdict {
    pub fn of(r: Ratio, threshold: f64) -> Verdict {
        if r.lo > 1.0 + threshold {
            Verdict::Slower
        } else if r.hi < 1.0 / (1.0 + threshold) {
            Verdict::Faster
        } else {
            Verdict::Same
        }
    }

    pub fn word(self) -> &'static str {
        match self {
            Verdict::Faster => "faster",
            Verdict::Slower => "slower",
            Verdict::Same => "same",
        }
    }
}

fn median(v: &[f64]) -> f64 {
    stats(v).median
}

/// median(b) / median(a) over rounds timed together (`a[i]` and `b[i]` from round i).
pub fn paired_ratio(a: &[f64], b: &[f64]) -> Ratio {
    paired_interval(&[a, b], |m| m[1] / m[0])
}

/// `f` of the series' medians, with its interval, for series timed in the same rounds: each
/// resample draws rounds and takes every series' frame of those rounds.
pub fn paired_interval(series: &[&[f64]], f: impl Fn(&[f64]) -> f64) -> Ratio {
    let n = series.iter().map(|s| s.len()).min().unwrap_or(0);
    let medians = |pick: &dyn Fn(&[f64]) -> Vec<f64>| -> Vec<f64> {
        series.iter().map(|s| median(&pick(s))).collect()
    };
    let value = f(&medians(&|s| s[..n].to_vec()));
    let mut rng = fastrand::Rng::with_seed(SEED);
    let resampled: Vec<f64> = (0..if n == 0 { 0 } else { RESAMPLES })
        .map(|_| {
            let rounds: Vec<usize> = (0..n).map(|_| rng.usize(..n)).collect();
            f(&medians(&|s| rounds.iter().map(|&i| s[i]).collect()))
        })
        .collect();
    with_percentiles(value, resampled)
}

/// median(b) / median(a) for samples from two runs, each resampled on its own.
pub fn unpaired_ratio(a: &[f64], b: &[f64]) -> Ratio {
    let ratio = median(b) / median(a);
    let mut rng = fastrand::Rng::with_seed(SEED);
    let mut draw =
        |s: &[f64]| -> Vec<f64> { (0..s.len()).map(|_| s[rng.usize(..s.len())]).collect() };
    let resampled: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            let (ra, rb) = (draw(a), draw(b));
            median(&rb) / median(&ra)
        })
        .collect();
    with_percentiles(ratio, resampled)
}

fn with_percentiles(ratio: f64, mut resampled: Vec<f64>) -> Ratio {
    if resampled.is_empty() || !ratio.is_finite() {
        return Ratio {
            ratio,
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    resampled.sort_by(f64::total_cmp);
    let at = |q: f64| resampled[((resampled.len() - 1) as f64 * q).round() as usize];
    Ratio {
        ratio,
        lo: at(0.025),
        hi: at(0.975),
    }
}

impl std::fmt::Display for Ratio {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{:.3} [{:.3}, {:.3}]", self.ratio, self.lo, self.hi)
    }
}

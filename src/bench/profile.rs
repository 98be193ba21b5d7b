//! Where a technique's time goes: its median time in units of the two-fetch floor, split into
//! the parts the floor and cost passes isolate, and what they leave unexplained, each with a
//! 95 % interval.
//!
//! Every pass of one run was timed in the same rounds, so a part's interval resamples the rounds
//! once for all the passes it is made of (compare.rs gives the method): drift that slows the
//! whole round cancels out of each share.

use serde::Serialize;

use super::compare::{paired_interval, Ratio};

/// One part of a technique's time, in units of floor.fetch's median.
#[derive(Clone, Debug, Serialize)]
pub struct Part {
    pub part: String,
    pub share: Ratio,
}

/// A technique's parts, summing to its time over floor.fetch.
#[derive(Clone, Debug, Serialize)]
pub struct Profile {
    pub variant: String,
    pub total: Ratio,
    pub parts: Vec<Part>,
}

/// The passes a part is a difference of: `(name, [(pass, sign)])`, in floor.fetch units.
type Recipe = (&'static str, &'static [(&'static str, f64)]);

/// The parts every technique has: the fixed frame and one colour write (floor.fill), the two
/// fetches (floor.fetch over floor.fill).
const FLOORS: [Recipe; 2] = [
    ("fill and frame (floor.fill)", &[("floor.fill", 1.0)]),
    (
        "two fetches (floor.fetch - floor.fill)",
        &[("floor.fetch", 1.0), ("floor.fill", -1.0)],
    ),
];

/// The parts the cost passes isolate in `reflect` (HILO16, division form: the program they
/// are cut from).
const REFLECT: [Recipe; 3] = [
    (
        "nine more inputs (cost.inputs - floor.fetch)",
        &[("cost.inputs", 1.0), ("floor.fetch", -1.0)],
    ),
    (
        "HILO16 decode (reflect - cost.no-decode)",
        &[("reflect", 1.0), ("cost.no-decode", -1.0)],
    ),
    (
        "defined-behaviour guard (reflect - cost.no-guard)",
        &[("reflect", 1.0), ("cost.no-guard", -1.0)],
    ),
];

/// The profile of every technique whose passes all ran; `frames` gives a pass's frames in
/// round order.
pub fn profiles<'a>(
    variants: &[String],
    frames: impl Fn(&str) -> Option<&'a [f64]>,
) -> Vec<Profile> {
    // The floors are two fetches and a write: they explain a part of the programs that fetch
    // twice (stage 0's texture, then the dependent one), not of per-vertex reflection's one.
    let techniques = variants.iter().filter(|v| {
        !v.starts_with("floor.") && !v.starts_with("cost.") && !v.starts_with("per-vertex")
    });
    techniques
        .filter_map(|v| {
            let mut recipes: Vec<Recipe> = FLOORS.to_vec();
            if v == "reflect" {
                recipes.extend(REFLECT);
            }
            profile(v, &recipes, &frames)
        })
        .collect()
}

fn profile<'a>(
    variant: &str,
    recipes: &[Recipe],
    frames: &impl Fn(&str) -> Option<&'a [f64]>,
) -> Option<Profile> {
    // The passes in a fixed order: the variant, floor.fetch, then every pass a recipe names.
    let mut names: Vec<&str> = vec![variant, "floor.fetch"];
    for &(name, _) in recipes.iter().flat_map(|(_, terms)| terms.iter()) {
        if !names.contains(&name) {
            names.push(name);
        }
    }
    let series: Vec<&[f64]> = names.iter().map(|n| frames(n)).collect::<Option<_>>()?;
    let index = |n: &str| names.iter().position(|m| *m == n).expect("named above");
    let share = |terms: &[(&str, f64)], m: &[f64]| -> f64 {
        terms
            .iter()
            .map(|(n, sign)| sign * m[index(n)])
            .sum::<f64>()
            / m[1]
    };
    let total = paired_interval(&series, |m| m[0] / m[1]);
    let mut parts: Vec<Part> = recipes
        .iter()
        .map(|(part, terms)| Part {
            part: (*part).into(),
            share: paired_interval(&series, |m| share(terms, m)),
        })
        .collect();
    parts.push(Part {
        part: "unexplained (the rest of the program)".into(),
        share: paired_interval(&series, |m| {
            m[0] / m[1] - recipes.iter().map(|(_, t)| share(t, m)).sum::<f64>()
        }),
    });
    Some(Profile {
        variant: variant.into(),
        total,
        parts,
    })
}

impl Profile {
    /// `reflect = 1.213 [..] x floor.fetch: part 0.40 [..], ...` as lines.
    pub fn lines(&self) -> String {
        let mut s = format!("{} = {} x floor.fetch\n", self.variant, self.total);
        for p in &self.parts {
            s += &format!("  {:52} {}\n", p.part, p.share);
        }
        s
    }
}

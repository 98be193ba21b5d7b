//! What a variant's speed buys: its reflection direction against the exact bumpy reflection
//! and its colour against its own f64 model.

use anyhow::{Context as _, Result};

use rayon::prelude::*;

use super::{Errors, Variant};
use crate::render::Probe;
use crate::scene::Scene;
use crate::vk::Context;
use crate::{model_frame, render_with_probes, Prepared};
use model::program::{ReflectForm, Technique};
use model::texture::NormalFormat;

/// The direction a 2D lookup of the sphere map shows: n = (2s - 1, 2t - 1, z), r = 2 n n.z - z.
fn sphere_map_direction(st: [f64; 2]) -> [f64; 3] {
    let (nx, ny) = (2.0 * st[0] - 1.0, 2.0 * st[1] - 1.0);
    let len = (nx * nx + ny * ny).sqrt().max(1.0);
    let (nx, ny) = (nx / len, ny / len);
    let nz = (1.0 - nx * nx - ny * ny).max(0.0).sqrt();
    [2.0 * nx * nz, 2.0 * ny * nz, 2.0 * nz * nz - 1.0]
}

fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let n = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    ((a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (n(a) * n(b)))
        .clamp(-1.0, 1.0)
        .acos()
}

/// The exact directions of one truth scene, kept while consecutive variants share it (the
/// formulations, formats and cube sizes all share the HILO16 division truth of their scene).
#[derive(Default)]
pub(super) struct Truths {
    key: String,
    directions: Vec<Option<[f64; 3]>>,
}

impl Truths {
    /// R of the exact program (f64, HILO16, division) at every pixel of `scene`'s frame.
    fn directions(&mut self, ctx: &Context, scene: &Scene) -> Result<&[Option<[f64; 3]>]> {
        let key = serde_json::to_string(scene)?;
        if key != self.key {
            let p = Prepared::new(scene)?;
            let truth = model_frame(&p, &ctx.info);
            self.directions = (0..scene.width * scene.height)
                .into_par_iter()
                .map(|i| {
                    truth
                        .truth_at(i % scene.width, i / scene.width)
                        .map(|t| t.r)
                })
                .collect();
            self.key = key;
        }
        Ok(&self.directions)
    }
}

/// A variant's errors on its timed frame (`size`): its reflection direction against the
/// exact bumpy reflection (the true reflective program's f64 truth, HILO16), and its colour
/// against its own f64 model. `None` for the floors and cost passes.
pub(super) fn errors(
    ctx: &Context,
    v: &Variant,
    (width, height): (u32, u32),
    truths: &mut Truths,
) -> Result<Option<Errors>> {
    if v.pass.is_some() {
        return Ok(None);
    }
    let sized = |s: &Scene| Scene {
        width,
        height,
        ..s.clone()
    };
    let p = Prepared::new(&sized(&v.scene))?;
    let frame = render_with_probes(ctx, &p)?;
    let lookup = frame.probe(Probe::Lookup).context("probes")?;
    let model = model_frame(&p, &ctx.info);
    let truth_scene = Scene {
        technique: Technique::Reflect,
        normal_format: NormalFormat::Hilo16,
        reflect_form: ReflectForm::Division,
        ..sized(&v.scene)
    };
    let truth = truths.directions(ctx, &truth_scene)?;
    let truth_colours = model.truth_image();
    let (mut angles, colour): (Vec<f64>, Vec<u8>) = (0..width * height)
        .into_par_iter()
        .filter_map(|i| {
            let at = i as usize;
            let t = truth[at]?;
            model.covered(i % width, i / width).then_some(())?;
            let l = lookup[at].map(f64::from);
            let dir = match v.scene.technique {
                Technique::Reflect | Technique::PerVertex => [l[0], l[1], l[2]],
                _ => sphere_map_direction([l[0], l[1]]),
            };
            let e = (0..3)
                .map(|c| frame.rgba[at * 4 + c].abs_diff(truth_colours[at * 4 + c]))
                .max()
                .unwrap_or(0);
            Some((angle(dir, t), e))
        })
        .unzip();
    angles.par_sort_by(f64::total_cmp);
    let Some(&angle_max) = angles.last() else {
        return Ok(Some(Errors::default()));
    };
    Ok(Some(Errors {
        angle_max,
        angle_p99: angles[(angles.len() - 1) * 99 / 100],
        angle_mean: angles.iter().sum::<f64>() / angles.len() as f64,
        colour_max: colour.iter().copied().max().unwrap_or(0),
        colour_mean: colour.iter().map(|&c| f64::from(c)).sum::<f64>() / colour.len().max(1) as f64,
        colour_over_1: colour.iter().filter(|&&c| c > 1).count(),
    }))
}

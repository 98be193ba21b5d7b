//! What a variant's speed buys: its reflection direction against the exact bumpy reflection
//! and its colour against its own f64 model.

use anyhow::{Context as _, Result};

use super::{Variant, VariantResult};
use crate::program::{ReflectForm, Technique};
use crate::render::Probe;
use crate::scene::Scene;
use crate::texture::NormalFormat;
use crate::vk::Context;
use crate::{model_frame, render_with_probes, Prepared};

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

/// Errors of a variant at the error size: its reflection direction against the exact bumpy
/// reflection (the true reflective program's f64 truth, HILO16), and its colour against its
/// own f64 model.
pub(super) fn errors(ctx: &Context, v: &Variant, size: u32, out: &mut VariantResult) -> Result<()> {
    if v.floor.is_some() {
        return Ok(());
    }
    let sized = |s: &Scene| Scene {
        width: size,
        height: size,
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
    let truth_p = Prepared::new(&truth_scene)?;
    let truth = model_frame(&truth_p, &ctx.info);
    let mut angles = Vec::new();
    let mut colour = Vec::new();
    for y in 0..size {
        for x in 0..size {
            let at = (y * size + x) as usize;
            let (Some(_), Some(t)) = (model.truth_at(x, y), truth.truth_at(x, y)) else {
                continue;
            };
            let l = lookup[at].map(f64::from);
            let dir = match v.scene.technique {
                Technique::Reflect | Technique::PerVertex => [l[0], l[1], l[2]],
                _ => sphere_map_direction([l[0], l[1]]),
            };
            angles.push(angle(dir, t.r));
            let e = (0..3)
                .map(|c| frame.rgba[at * 4 + c].abs_diff(model.truth[at * 4 + c]))
                .max()
                .unwrap_or(0);
            colour.push(e);
        }
    }
    angles.sort_by(f64::total_cmp);
    if let Some(&max) = angles.last() {
        out.angle_max = max;
        out.angle_p99 = angles[(angles.len() - 1) * 99 / 100];
        out.angle_mean = angles.iter().sum::<f64>() / angles.len() as f64;
    }
    out.colour_max = colour.iter().copied().max().unwrap_or(0);
    out.colour_mean =
        colour.iter().map(|&c| f64::from(c)).sum::<f64>() / colour.len().max(1) as f64;
    out.colour_over_1 = colour.iter().filter(|&&c| c > 1).count();
    Ok(())
}

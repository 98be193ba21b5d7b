//! Running the bench: every variant's frames interleaved, the ratios to the floors, each
//! variant's errors, the resolution sweep, and the CPU model's rate on the same frame.

use anyhow::Result;

use super::errors::{errors, Truths};
use super::{
    fit_slope, stats, variants, vertices, BenchOptions, Key, Report, ScalePoint, Variant,
    VariantResult,
};
use crate::render::Renderer;
use crate::scene::Scene;
use crate::vk::Context;
use crate::{model_frame, renderer, Prepared};
use model::program::ReflectForm;

/// The variants the resolution sweep times at every size.
const SWEPT: [Key; 3] = [Key::FloorFetch, Key::EmbmConstant, Key::Reflect];

/// Runs the benchmark; `progress` is told each step (for the progress bar).
pub fn run(
    ctx: &Context,
    o: &BenchOptions,
    mut progress: impl FnMut(&str, u64, u64),
) -> Result<Report> {
    let vs = selected_variants(o, ctx.info.shader_float16);
    let prepared: Vec<Prepared> = vs
        .iter()
        .map(|v| Prepared::new(&v.scene))
        .collect::<Result<_>>()?;
    let sweep_points = 2 * (o.torus_segments.len() + o.patch_grids.len());
    let total = ((o.warmup + o.frames) * vs.len() + vs.len() + sweep_points) as u64;
    let mut step = 0;
    let mut tick = |name: &str| {
        step += 1;
        progress(name, step, total);
    };
    let mut results = time_variants(ctx, o, &vs, &prepared, &mut tick)?;
    let floor = |key: Key| {
        vs.iter()
            .position(|v| v.key == key)
            .map_or(f64::NAN, |i| results[i].gpu_ms.median)
    };
    let (fill, fetch) = (floor(Key::FloorFill), floor(Key::FloorFetch));
    // The floor's frames of the same rounds: its ratio's interval pairs them (compare.rs).
    let fetch_frames: Vec<f64> = vs
        .iter()
        .position(|v| v.key == Key::FloorFetch)
        .map(|i| results[i].gpu_frames_ms.clone())
        .unwrap_or_default();
    let mut truths = Truths::default();
    for ((r, v), p) in results.iter_mut().zip(&vs).zip(&prepared) {
        r.ratio_to_fill = r.gpu_ms.median / fill;
        r.ratio_to_fetch = r.gpu_ms.median / fetch;
        r.ratio_to_fetch_interval = super::compare::paired_ratio(&fetch_frames, &r.gpu_frames_ms);
        let size = crate::fragment_instructions(ctx, p, v.pass)?;
        (r.spirv_instructions, r.spirv_specialised) = (size.spirv, size.specialised);
        r.errors = errors(ctx, v, (o.width, o.height), &mut truths)?;
        tick(&format!("errors {}", r.name));
    }
    let scale = sweep(ctx, o, &vs)?;
    let reflect = vs
        .iter()
        .position(|v| v.key == Key::Reflect)
        .expect("the variants include reflect");
    let cpu_model = cpu_model(o, &vs[reflect], &prepared[reflect], ctx)?;
    let vertex_sweep = vertices::vertex_sweep(ctx, o, &mut tick)?;
    Ok(Report {
        device: device_json(ctx),
        settings: serde_json::json!({
            "width": o.width, "height": o.height, "frames": o.frames, "warmup": o.warmup,
            "error_frame": format!("{}x{}", o.width, o.height), "sweep_sizes": o.sweep_sizes,
            "sweep_frames": o.sweep_frames, "scene": "torus", "interleaved": true,
            "setup": o.setup.name(),
            "vertex_frame": format!("{}x{}", o.vertex_frame.0, o.vertex_frame.1),
        }),
        scale_exponents: scale_exponents(&scale),
        scale,
        cpu_model,
        vertex_bound: vertices::vertex_bounds(&vertex_sweep),
        vertex_sweep,
        profiles: profiles_of(&results),
        variants: results,
    })
}

fn profiles_of(results: &[VariantResult]) -> Vec<super::Profile> {
    let names: Vec<String> = results.iter().map(|r| r.name.clone()).collect();
    super::profiles(&names, |n| {
        results
            .iter()
            .find(|r| r.name == n)
            .map(|r| r.gpu_frames_ms.as_slice())
    })
}

/// The variants `o` asks for, with its set-up; the fp16 ones only where `fp16` (the device
/// has shaderFloat16).
pub(super) fn selected_variants(o: &BenchOptions, fp16: bool) -> Vec<Variant> {
    variants(o)
        .into_iter()
        .map(|mut v| {
            v.scene.setup = o.setup;
            v
        })
        .filter(|v| v.scene.reflect_form != ReflectForm::Fp16 || fp16)
        .filter(|v| {
            let always = matches!(v.key, Key::FloorFill | Key::FloorFetch | Key::Reflect);
            let name = v.key.name();
            always || o.only.is_empty() || o.only.iter().any(|p| name.contains(p.as_str()))
        })
        .collect()
}

/// Times every variant's frames, interleaved A B C ... A B C ... so that drift hits every
/// variant alike; the warm-up rounds are discarded (llvmpipe compiles shaders on the first
/// draw).
fn time_variants(
    ctx: &Context,
    o: &BenchOptions,
    vs: &[Variant],
    prepared: &[Prepared],
    tick: &mut impl FnMut(&str),
) -> Result<Vec<VariantResult>> {
    let draws: Vec<(&Prepared, Option<crate::render::Pass>)> =
        vs.iter().zip(prepared).map(|(v, p)| (p, v.pass)).collect();
    let renderers = renderers(ctx, &draws)?;
    let mut results: Vec<VariantResult> = vs
        .iter()
        .map(|v| VariantResult {
            name: v.key.name(),
            group: v.group.into(),
            ..Default::default()
        })
        .collect();
    let timed = (|| {
        for round in 0..o.warmup + o.frames {
            for (r, out) in renderers.iter().zip(results.iter_mut()) {
                let t = r.frame(ctx)?;
                if round >= o.warmup {
                    out.frames.push((t.gpu_ms, t.cpu_ms));
                    out.fragment_invocations = t.fragment_invocations;
                }
                tick(&out.name);
            }
        }
        Ok::<(), anyhow::Error>(())
    })();
    for r in renderers {
        r.destroy(ctx);
    }
    timed?;
    let pixels = f64::from(o.width) * f64::from(o.height);
    for r in &mut results {
        let gpu: Vec<f64> = r.frames.iter().map(|f| f.0).collect();
        let cpu: Vec<f64> = r.frames.iter().map(|f| f.1).collect();
        r.gpu_ms = stats(&gpu);
        r.cpu_ms = stats(&cpu);
        r.gpu_frames_ms = gpu;
        r.mpix_per_s = pixels / (r.gpu_ms.median * 1e3);
    }
    Ok(results)
}

/// The median GPU time of the swept variants at each size.
fn sweep(ctx: &Context, o: &BenchOptions, vs: &[Variant]) -> Result<Vec<ScalePoint>> {
    let mut scale = Vec::new();
    for key in SWEPT {
        let Some(v) = vs.iter().find(|v| v.key == key) else {
            continue;
        };
        for &side in &o.sweep_sizes {
            let p = Prepared::new(&Scene {
                width: side,
                height: side,
                ..v.scene.clone()
            })?;
            let times = sweep_times(ctx, o, &[(&p, v.pass)])?.remove(0);
            scale.push(ScalePoint {
                variant: key.name(),
                side,
                pixels: u64::from(side) * u64::from(side),
                gpu_ms: stats(&times).median,
            });
        }
    }
    Ok(scale)
}

/// The GPU times of each draw's frames, the draws in turn (A B A B ...), `o.warmup` rounds
/// discarded and `o.sweep_frames` kept: the resolution and vertex sweeps' timing.
pub(super) fn sweep_times(
    ctx: &Context,
    o: &BenchOptions,
    draws: &[(&Prepared, Option<crate::render::Pass>)],
) -> Result<Vec<Vec<f64>>> {
    let renderers = renderers(ctx, draws)?;
    let mut times = vec![Vec::new(); draws.len()];
    let run = (|| {
        for round in 0..o.warmup + o.sweep_frames {
            for (r, t) in renderers.iter().zip(times.iter_mut()) {
                let frame = r.frame(ctx)?;
                if round >= o.warmup {
                    t.push(frame.gpu_ms);
                }
            }
        }
        Ok::<(), anyhow::Error>(())
    })();
    for r in renderers {
        r.destroy(ctx);
    }
    run.map(|()| times)
}

/// A renderer per draw, or none: a renderer has no Drop, so where one cannot be made the ones
/// made before it go back before the error does. The caller destroys them after its frames.
pub(super) fn renderers(
    ctx: &Context,
    draws: &[(&Prepared, Option<crate::render::Pass>)],
) -> Result<Vec<Renderer>> {
    let mut made = Vec::new();
    for &(p, pass) in draws {
        match renderer(ctx, p, pass) {
            Ok(r) => made.push(r),
            Err(e) => {
                made.into_iter().for_each(|r| r.destroy(ctx));
                return Err(e);
            }
        }
    }
    Ok(made)
}

/// The fitted k of time ~ pixels^k per swept variant, over all sizes and over the sizes of
/// 1024^2 pixels and more (where a frame's fixed cost no longer dominates).
fn scale_exponents(scale: &[ScalePoint]) -> Vec<(String, f64, f64)> {
    SWEPT
        .iter()
        .filter(|key| scale.iter().filter(|p| p.variant == key.name()).count() >= 2)
        .map(|key| {
            let name = key.name();
            let pts = |min: u64| -> Vec<(f64, f64)> {
                scale
                    .iter()
                    .filter(|p| p.variant == name && p.pixels >= min)
                    .map(|p| ((p.pixels as f64).ln(), p.gpu_ms.ln()))
                    .collect()
            };
            let all = fit_slope(&pts(0));
            let large = pts(1024 * 1024);
            let large_fit = if large.len() >= 2 {
                fit_slope(&large)
            } else {
                all
            };
            (name, all, large_fit)
        })
        .collect()
}

/// Rounds the CPU model's rate is the median of.
const CPU_MODEL_RUNS: usize = 5;

/// The CPU model against the device on the reflect variant's bench frame. Each round draws one
/// device frame, then shades the model's frame on every thread and on one: this VM's second
/// vCPU gave 1.2x to 2.0x from minute to minute (docs/bench.md), so rates taken minutes apart
/// compared the model on one machine with the device on another. The medians of the rounds
/// are reported; the variant's own frames (its row of the table) are not reused.
fn cpu_model(
    o: &BenchOptions,
    v: &Variant,
    p: &Prepared,
    ctx: &Context,
) -> Result<serde_json::Value> {
    let model = model_frame(p, &ctx.info);
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let covered = model.covered_pixels();
    let device = renderer(ctx, p, v.pass)?;
    // Per round, Mpix/s: the device, the model on every thread, the model on one.
    let rounds = (|| {
        // llvmpipe compiles the pipeline on its first draw.
        device.frame(ctx)?;
        (0..CPU_MODEL_RUNS)
            .map(|_| {
                let gpu_ms = device.frame(ctx)?.gpu_ms;
                let all = model.shading_rate(threads);
                let one = model.shading_rate(1);
                Ok([covered as f64 / (gpu_ms * 1e3), all, one])
            })
            .collect::<Result<Vec<[f64; 3]>>>()
    })();
    device.destroy(ctx);
    let rounds = rounds?;
    let median = |k: usize| stats(&rounds.iter().map(|r| r[k]).collect::<Vec<_>>()).median;
    let (device_rate, all, one) = (median(0), median(1), median(2));
    let column = |k: usize| rounds.iter().map(|r| r[k]).collect::<Vec<f64>>();
    // The rounds pair a device frame with the model's: the interval resamples them together.
    let interval = super::compare::paired_ratio(&column(0), &column(1));
    Ok(serde_json::json!({
        "frame": format!("{}x{}", o.width, o.height),
        "covered_pixels": covered,
        "threads": threads,
        "runs": CPU_MODEL_RUNS,
        "interleaved": true,
        "one_thread_mpix_per_s": one,
        "all_threads_mpix_per_s": all,
        "device_mpix_per_s": device_rate,
        "all_threads_over_device": all / device_rate,
        "all_threads_over_device_interval": [interval.lo, interval.hi],
        "all_threads_over_device_per_round": rounds.iter().map(|r| r[1] / r[0]).collect::<Vec<_>>(),
    }))
}

fn device_json(ctx: &Context) -> serde_json::Value {
    let i = &ctx.info;
    serde_json::json!({
        "name": i.name,
        "driver_info": i.driver_info,
        "device_type": format!("{:?}", i.device_type),
        "api_version": crate::vk::device::version_string(i.api_version),
        "timestamp_period_ns": i.timestamp_period_ns,
        "timestamp_valid_bits": i.timestamp_valid_bits,
    })
}

//! `reflectbump bench`: GPU time of every technique and variant against two floor passes, the
//! error each buys against the exact reflection, time against resolution, and the CPU model's
//! own rate. Speed lives here, never in a timed test.

use std::path::Path;

use anyhow::{Context as _, Result};
use serde::Serialize;

use crate::model::Filter;
use crate::program::{ReflectForm, Technique};
use crate::render::Floor;
use crate::scene::{Scene, SceneKind};
use crate::texture::NormalFormat;
use crate::vk::Context;
use crate::{model_frame, render_with_probes, renderer, Prepared};

#[derive(Clone, Debug)]
pub struct BenchOptions {
    pub width: u32,
    pub height: u32,
    /// Timed frames per variant (after the warm-up).
    pub frames: usize,
    pub warmup: usize,
    /// The size errors are measured at (the CPU model's f64 truth is expensive).
    pub error_size: u32,
    /// Image sides of the resolution sweep.
    pub sweep_sizes: Vec<u32>,
    pub sweep_frames: usize,
    /// Fewer variants and sizes: a smoke run of a few seconds.
    pub quick: bool,
}

impl BenchOptions {
    pub fn full() -> Self {
        Self {
            width: 3840,
            height: 2160,
            frames: 15,
            warmup: 3,
            error_size: 384,
            sweep_sizes: vec![256, 512, 1024, 2048, 4096],
            sweep_frames: 5,
            quick: false,
        }
    }

    pub fn quick() -> Self {
        Self {
            width: 256,
            height: 256,
            frames: 3,
            warmup: 1,
            error_size: 96,
            sweep_sizes: vec![128, 256],
            sweep_frames: 2,
            quick: true,
        }
    }
}

/// One benchmarked configuration.
#[derive(Clone, Debug)]
pub struct Variant {
    pub name: String,
    pub group: &'static str,
    pub scene: Scene,
    pub floor: Option<Floor>,
}

fn torus(technique: Technique, format: NormalFormat, w: u32, h: u32) -> Scene {
    Scene::new(SceneKind::Torus, technique, format, w, h)
        .expect("every technique applies to the torus")
}

/// The variants on the torus: the floors, the paper's techniques, the reflect formulations,
/// the normal formats, cube sizes 64..2048, NEAREST against LINEAR.
pub fn variants(o: &BenchOptions) -> Vec<Variant> {
    let (w, h) = (o.width, o.height);
    let reflect = || torus(Technique::Reflect, NormalFormat::Hilo16, w, h);
    let mut v = vec![
        Variant {
            name: "floor.fill".into(),
            group: "floor",
            scene: reflect(),
            floor: Some(Floor::Fill),
        },
        Variant {
            name: "floor.fetch".into(),
            group: "floor",
            scene: reflect(),
            floor: Some(Floor::Fetch),
        },
        Variant {
            name: "per-vertex".into(),
            group: "technique",
            scene: torus(Technique::PerVertex, NormalFormat::Hilo16, w, h),
            floor: None,
        },
        Variant {
            name: "embm.constant".into(),
            group: "technique",
            scene: torus(Technique::Offset, NormalFormat::Hilo16, w, h),
            floor: None,
        },
        Variant {
            name: "embm.per-vertex-2x2".into(),
            group: "technique",
            scene: torus(Technique::DotTexture2d, NormalFormat::Hilo16, w, h),
            floor: None,
        },
        Variant {
            name: "reflect".into(),
            group: "technique",
            scene: reflect(),
            floor: None,
        },
    ];
    for form in [
        ReflectForm::Normalize,
        ReflectForm::DivisionFree,
        ReflectForm::Fp16,
    ] {
        let mut s = reflect();
        s.reflect_form = form;
        v.push(Variant {
            name: format!("reflect.{}", form.name()),
            group: "formulation",
            scene: s,
            floor: None,
        });
    }
    for format in [
        NormalFormat::Rgb8,
        NormalFormat::Hilo8,
        NormalFormat::Rgba16f,
    ] {
        v.push(Variant {
            name: format!("reflect.{}", format.name()),
            group: "normal format",
            scene: torus(Technique::Reflect, format, w, h),
            floor: None,
        });
    }
    let cubes: &[u32] = if o.quick {
        &[64, 256]
    } else {
        &[64, 256, 512, 1024, 2048]
    };
    for &size in cubes {
        let mut s = reflect();
        s.cube_size = size;
        v.push(Variant {
            name: format!("reflect.cube{size}"),
            group: "cube size",
            scene: s,
            floor: None,
        });
    }
    let mut s = reflect();
    s.filter = Filter::Nearest;
    v.push(Variant {
        name: "reflect.nearest".into(),
        group: "filter",
        scene: s,
        floor: None,
    });
    v
}

/// Order statistics of a sample.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Stats {
    pub median: f64,
    pub p5: f64,
    pub p95: f64,
    pub min: f64,
    pub mean: f64,
    pub stddev: f64,
}

pub fn stats(samples: &[f64]) -> Stats {
    let mut s = samples.to_vec();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        return Stats::default();
    }
    let at = |q: f64| s[((s.len() - 1) as f64 * q).round() as usize];
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    let var = s.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / s.len() as f64;
    Stats {
        median: at(0.5),
        p5: at(0.05),
        p95: at(0.95),
        min: s[0],
        mean,
        stddev: var.sqrt(),
    }
}

/// What a variant's result costs and buys.
#[derive(Clone, Debug, Default, Serialize)]
pub struct VariantResult {
    pub name: String,
    pub group: String,
    pub gpu_ms: Stats,
    pub cpu_ms: Stats,
    pub mpix_per_s: f64,
    pub fragment_invocations: Option<u64>,
    /// SPIR-V instructions of the fragment program (where the time goes, with the fetches).
    pub spirv_instructions: usize,
    /// Median GPU time over the median of the floor passes.
    pub ratio_to_fill: f64,
    pub ratio_to_fetch: f64,
    /// Angle between the variant's reflection direction and the exact bumpy reflection:
    /// max, p99, mean (radians), over covered pixels at the error size. EMBM's (s', t') is
    /// turned back into the direction its sphere map shows.
    pub angle_max: f64,
    pub angle_p99: f64,
    pub angle_mean: f64,
    /// Colour against the variant's own f64 model (8-bit steps).
    pub colour_max: u8,
    pub colour_mean: f64,
    pub colour_over_1: usize,
    #[serde(skip)]
    pub frames: Vec<(f64, f64)>,
}

/// The resolution sweep of one variant.
#[derive(Clone, Debug, Serialize)]
pub struct ScalePoint {
    pub variant: String,
    pub side: u32,
    pub pixels: u64,
    pub gpu_ms: f64,
}

/// The table's columns, header and width, in the order `table_row` fills them: one list, so a
/// header cannot sit over another column's value.
pub const TABLE_COLUMNS: [(&str, usize); 14] = [
    ("variant", 22),
    ("median_ms", 9),
    ("p5", 8),
    ("p95", 8),
    ("stddev", 8),
    ("Mpix/s", 7),
    ("fs_inv", 8),
    ("spirv", 6),
    ("/fill", 7),
    ("/fetch", 7),
    ("angle_max", 10),
    ("angle_p99", 10),
    ("c_max", 6),
    ("c_mean", 7),
];

/// One variant's cells, in `TABLE_COLUMNS` order.
pub fn table_row(r: &VariantResult) -> Vec<String> {
    vec![
        r.name.clone(),
        format!("{:.3}", r.gpu_ms.median),
        format!("{:.3}", r.gpu_ms.p5),
        format!("{:.3}", r.gpu_ms.p95),
        format!("{:.3}", r.gpu_ms.stddev),
        format!("{:.1}", r.mpix_per_s),
        r.fragment_invocations
            .map(|v| v.to_string())
            .unwrap_or_else(|| "-".into()),
        r.spirv_instructions.to_string(),
        format!("{:.3}", r.ratio_to_fill),
        format!("{:.3}", r.ratio_to_fetch),
        format!("{:.3e}", r.angle_max),
        format!("{:.3e}", r.angle_p99),
        r.colour_max.to_string(),
        format!("{:.3}", r.colour_mean),
    ]
}

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub device: serde_json::Value,
    pub settings: serde_json::Value,
    pub variants: Vec<VariantResult>,
    pub scale: Vec<ScalePoint>,
    /// Fitted exponent k of time ~ pixels^k per swept variant, over all sizes and over the
    /// sizes of 1024^2 pixels and more (where the fixed cost of a frame no longer dominates).
    pub scale_exponents: Vec<(String, f64, f64)>,
    /// The CPU model's shading rate at the bench frame (Mpix/s): one thread, all threads, and
    /// lavapipe's (or the GPU's) rate on the same frame, and the ratio of all threads to it.
    pub cpu_model: serde_json::Value,
}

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
fn errors(ctx: &Context, v: &Variant, size: u32, out: &mut VariantResult) -> Result<()> {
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
    let probes = frame.probes.as_ref().context("probes")?;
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
            let l = probes[3][at].map(f64::from);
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

/// Runs the benchmark; `progress` is told each step (for the progress bar).
pub fn run(
    ctx: &Context,
    o: &BenchOptions,
    mut progress: impl FnMut(&str, u64, u64),
) -> Result<Report> {
    let vs: Vec<Variant> = variants(o)
        .into_iter()
        .filter(|v| v.scene.reflect_form != ReflectForm::Fp16 || ctx.info.shader_float16)
        .collect();
    let prepared: Vec<Prepared> = vs
        .iter()
        .map(|v| Prepared::new(&v.scene))
        .collect::<Result<_>>()?;
    let renderers: Vec<crate::render::Renderer> = vs
        .iter()
        .zip(&prepared)
        .map(|(v, p)| renderer(ctx, p, v.floor))
        .collect::<Result<_>>()?;
    let rounds = o.warmup + o.frames;
    let total = (rounds * vs.len() + vs.len()) as u64;
    let mut step = 0;
    let mut results: Vec<VariantResult> = vs
        .iter()
        .map(|v| VariantResult {
            name: v.name.clone(),
            group: v.group.into(),
            ..Default::default()
        })
        .collect();
    let mut invocations: Vec<Option<u64>> = vec![None; vs.len()];
    // Interleaved, A B C ... A B C ..., so drift hits every variant alike; the first rounds
    // are discarded (llvmpipe compiles shaders on the first draw).
    let timed = (|| {
        for round in 0..rounds {
            for (i, r) in renderers.iter().enumerate() {
                let t = r.frame(ctx)?;
                if round >= o.warmup {
                    results[i].frames.push((t.gpu_ms, t.cpu_ms));
                    invocations[i] = t.fragment_invocations;
                }
                step += 1;
                progress(&vs[i].name, step, total);
            }
        }
        Ok::<(), anyhow::Error>(())
    })();
    for r in renderers {
        r.destroy(ctx);
    }
    timed?;
    let pixels = f64::from(o.width) * f64::from(o.height);
    for (i, r) in results.iter_mut().enumerate() {
        let gpu: Vec<f64> = r.frames.iter().map(|f| f.0).collect();
        let cpu: Vec<f64> = r.frames.iter().map(|f| f.1).collect();
        r.gpu_ms = stats(&gpu);
        r.cpu_ms = stats(&cpu);
        r.mpix_per_s = pixels / (r.gpu_ms.median * 1e3);
        r.fragment_invocations = invocations[i];
        r.spirv_instructions = crate::fragment_instructions(ctx, &prepared[i], vs[i].floor)?;
    }
    let fill = results
        .iter()
        .find(|r| r.name == "floor.fill")
        .map(|r| r.gpu_ms.median)
        .unwrap_or(f64::NAN);
    let fetch = results
        .iter()
        .find(|r| r.name == "floor.fetch")
        .map(|r| r.gpu_ms.median)
        .unwrap_or(f64::NAN);
    for (i, r) in results.iter_mut().enumerate() {
        r.ratio_to_fill = r.gpu_ms.median / fill;
        r.ratio_to_fetch = r.gpu_ms.median / fetch;
        errors(ctx, &vs[i], o.error_size, r)?;
        step += 1;
        progress(&format!("errors {}", vs[i].name), step, total);
    }

    // Resolution sweep of the main variants.
    let mut scale = Vec::new();
    let main = ["floor.fetch", "embm.constant", "reflect"];
    for name in main {
        let v = vs.iter().find(|v| v.name == name).expect("main variant");
        for &side in &o.sweep_sizes {
            let p = Prepared::new(&Scene {
                width: side,
                height: side,
                ..v.scene.clone()
            })?;
            let r = renderer(ctx, &p, v.floor)?;
            let mut times = Vec::new();
            let run = (|| {
                for k in 0..o.warmup + o.sweep_frames {
                    let t = r.frame(ctx)?;
                    if k >= o.warmup {
                        times.push(t.gpu_ms);
                    }
                }
                Ok::<(), anyhow::Error>(())
            })();
            r.destroy(ctx);
            run?;
            scale.push(ScalePoint {
                variant: name.into(),
                side,
                pixels: u64::from(side) * u64::from(side),
                gpu_ms: stats(&times).median,
            });
        }
    }
    let scale_exponents = main
        .iter()
        .map(|&name| {
            let pts = |min: u64| -> Vec<(f64, f64)> {
                scale
                    .iter()
                    .filter(|p| p.variant == name && p.pixels >= min)
                    .map(|p| ((p.pixels as f64).ln(), p.gpu_ms.ln()))
                    .collect()
            };
            let large = pts(1024 * 1024);
            let large_fit = if large.len() >= 2 {
                fit_slope(&large)
            } else {
                fit_slope(&pts(0))
            };
            (name.to_string(), fit_slope(&pts(0)), large_fit)
        })
        .collect();

    // The CPU model against the device, on the bench frame of the reflect variant.
    let reflect_i = vs
        .iter()
        .position(|v| v.name == "reflect")
        .expect("reflect variant");
    let model = model_frame(&prepared[reflect_i], &ctx.info);
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let (one, covered) = model.shading_rate(1);
    let (all, _) = model.shading_rate(threads);
    let device_rate = covered as f64 / (results[reflect_i].gpu_ms.median * 1e3);
    let cpu_model = serde_json::json!({
        "frame": format!("{}x{}", o.width, o.height),
        "covered_pixels": covered,
        "threads": threads,
        "one_thread_mpix_per_s": one,
        "all_threads_mpix_per_s": all,
        "device_mpix_per_s": device_rate,
        "all_threads_over_device": all / device_rate,
    });
    let i = &ctx.info;
    let device = serde_json::json!({
        "name": i.name,
        "driver_info": i.driver_info,
        "device_type": format!("{:?}", i.device_type),
        "api_version": format!("{}.{}.{}", ash::vk::api_version_major(i.api_version), ash::vk::api_version_minor(i.api_version), ash::vk::api_version_patch(i.api_version)),
        "timestamp_period_ns": i.timestamp_period_ns,
        "timestamp_valid_bits": i.timestamp_valid_bits,
    });
    let settings = serde_json::json!({
        "width": o.width, "height": o.height, "frames": o.frames, "warmup": o.warmup,
        "error_size": o.error_size, "sweep_sizes": o.sweep_sizes, "sweep_frames": o.sweep_frames,
        "scene": "torus", "interleaved": true,
    });
    Ok(Report {
        device,
        settings,
        variants: results,
        scale,
        scale_exponents,
        cpu_model,
    })
}

/// Least-squares slope of y on x.
pub fn fit_slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let num: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let den: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    num / den
}

impl Report {
    pub fn table(&self) -> String {
        let line = |cells: Vec<String>| -> String {
            let mut out = String::new();
            for (i, ((_, width), cell)) in TABLE_COLUMNS.iter().zip(cells).enumerate() {
                if i == 0 {
                    out += &format!("{cell:width$}");
                } else {
                    out += &format!(" {cell:>width$}");
                }
            }
            out + "\n"
        };
        let mut s = line(TABLE_COLUMNS.iter().map(|(h, _)| h.to_string()).collect());
        for r in &self.variants {
            s += &line(table_row(r));
        }
        for (name, all, large) in &self.scale_exponents {
            s += &format!(
                "time ~ pixels^{all:.3} for {name} (sizes >= 1024^2: pixels^{large:.3})\n"
            );
        }
        s += &format!("CPU model: {}\n", self.cpu_model);
        s
    }

    /// The table, JSON, per-frame CSV, and the speed-against-error plot (PNG and SVG), into
    /// `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
        std::fs::write(dir.join("bench.json"), serde_json::to_string_pretty(self)?)
            .context("write bench.json")?;
        std::fs::write(dir.join("table.txt"), self.table()).context("write table.txt")?;
        let mut csv = String::from("variant,frame,gpu_ms,cpu_ms\n");
        for r in &self.variants {
            for (i, (g, c)) in r.frames.iter().enumerate() {
                csv += &format!("{},{i},{g:.6},{c:.6}\n", r.name);
            }
        }
        std::fs::write(dir.join("frames.csv"), csv).context("write frames.csv")?;
        crate::plot::speed_vs_error(
            self,
            &dir.join("speed-vs-error.png"),
            &dir.join("speed-vs-error.svg"),
        )
    }
}

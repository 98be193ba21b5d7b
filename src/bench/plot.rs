//! The plots of `reflectbump bench` (plotters, PNG and SVG): speed against error, and the
//! set-up's cost against vertex count.

use std::path::Path;
use std::sync::OnceLock;

use anyhow::{anyhow, Context as _, Result};
use plotters::prelude::*;

use super::{Report, VariantResult};

/// plotters draws text with ab_glyph from a font it is given: DejaVu Sans, Debian's
/// fonts-dejavu-core (.ci/install-deps installs it).
const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

fn register_font() -> Result<()> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        let bytes = std::fs::read(FONT).map_err(|e| {
            format!("cannot read {FONT} ({e}): `apt-get install fonts-dejavu-core`")
        })?;
        plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            Box::leak(bytes.into_boxed_slice()),
        )
        .map_err(|_| format!("{FONT} is not a usable font"))
    })
    .clone()
    .map_err(|e| anyhow!(e))
}

/// The variants no other variant beats on both axes (lower time ratio and lower error).
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| {
            !points.iter().enumerate().any(|(j, q)| {
                j != i
                    && q.0 <= points[i].0
                    && q.1 <= points[i].1
                    && (q.0 < points[i].0 || q.1 < points[i].1)
            })
        })
        .collect();
    front.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    front
}

/// Both plots' frame: the caption, margins and label areas.
fn framed<'a, 'b, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, plotters::coord::Shift>,
    caption: String,
    size: u32,
) -> ChartBuilder<'a, 'b, DB> {
    let mut builder = ChartBuilder::on(root);
    builder
        .caption(caption, ("sans-serif", size))
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(70);
    builder
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    report: &Report,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("plot: {e:?}");
    root.fill(&WHITE).map_err(err)?;
    let shown: Vec<&VariantResult> = report
        .variants
        .iter()
        .filter(|r| r.errors.is_some())
        .collect();
    // An exact result would sit at 0 on a log axis: show it at the axis floor.
    let points: Vec<(f64, f64)> = shown
        .iter()
        .filter_map(|r| Some((r.ratio_to_fetch, r.errors?.angle_max.max(1e-9))))
        .collect();
    // Each ratio's 95 % interval, as a horizontal error bar (finite ends only).
    let bars: Vec<(f64, f64)> = shown
        .iter()
        .zip(&points)
        .map(|(r, p)| {
            let i = r.ratio_to_fetch_interval;
            match i.lo.is_finite() && i.hi.is_finite() {
                true => (i.lo, i.hi),
                false => (p.0, p.0),
            }
        })
        .collect();
    let x_max = bars.iter().map(|b| b.1).fold(1.0, f64::max) * 1.1;
    let x_min = bars
        .iter()
        .map(|b| b.0)
        .fold(f64::INFINITY, f64::min)
        .min(1.0)
        * 0.9;
    let y_min = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min) / 3.0;
    let y_max = points.iter().map(|p| p.1).fold(0.0, f64::max) * 3.0;
    let device = report.device["name"].as_str().unwrap_or("device");
    let mut chart = framed(&root, format!("speed against error on {device}"), 22)
        .build_cartesian_2d(x_min..x_max, (y_min..y_max).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("GPU time / two-fetch floor (median, 95 % interval)")
        .y_desc("max angle to the exact reflection (rad)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let front = pareto_front(&points);
    chart
        .draw_series(LineSeries::new(
            front.iter().map(|&i| points[i]),
            ShapeStyle::from(&RED).stroke_width(2),
        ))
        .map_err(err)?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    for (i, (r, p)) in shown.iter().zip(&points).enumerate() {
        let colour = if front.contains(&i) { RED } else { BLUE };
        let (lo, hi) = bars[i];
        let tick = |x: f64| PathElement::new(vec![(x, p.1 / 1.08), (x, p.1 * 1.08)], colour);
        chart
            .draw_series([
                PathElement::new(vec![(lo, p.1), (hi, p.1)], colour),
                tick(lo),
                tick(hi),
            ])
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Circle::new(*p, 5, colour.filled())))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                r.name.clone(),
                (p.0, p.1 * 1.15),
                ("sans-serif", 13),
            )))
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// Draws one plot function with both backends: a 1000 x 700 PNG and the same as SVG.
macro_rules! png_and_svg {
    ($draw:ident, $report:expr, $png:expr, $svg:expr) => {{
        register_font()?;
        let (w, h) = (1000u32, 700u32);
        let mut rgb = vec![0u8; (w * h * 3) as usize];
        $draw(
            BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(),
            $report,
        )?;
        image::save_buffer($png, &rgb, w, h, image::ExtendedColorType::Rgb8)
            .with_context(|| format!("write {}", $png.display()))?;
        $draw(SVGBackend::new($svg, (w, h)).into_drawing_area(), $report)?;
        Ok(())
    }};
}

/// Writes the speed-against-error plot as PNG and SVG.
pub fn speed_vs_error(report: &Report, png: &Path, svg: &Path) -> Result<()> {
    png_and_svg!(draw, report, png, svg)
}

/// Writes the set-up's GPU and host time against vertex count as PNG and SVG.
pub fn setup_vs_vertices(report: &Report, png: &Path, svg: &Path) -> Result<()> {
    png_and_svg!(draw_vertices, report, png, svg)
}

/// GPU ms per frame against vertices (log-log), one solid line per mesh and set-up, the CPU
/// set-up's host time dashed, and a marker where each series turns vertex-bound.
fn draw_vertices<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    report: &Report,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("plot: {e:?}");
    root.fill(&WHITE).map_err(err)?;
    let pts = &report.vertex_sweep;
    let x = |v: u64| v.max(1) as f64;
    let (x_min, x_max) = pts.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(x(p.vertices)), b.max(x(p.vertices)))
    });
    let times = pts.iter().flat_map(|p| [p.gpu_ms, p.cpu_setup_ms]);
    let y_min = times
        .clone()
        .filter(|t| *t > 0.0)
        .fold(f64::INFINITY, f64::min)
        / 2.0;
    let y_max = times.fold(0.0f64, f64::max) * 2.0;
    let device = report.device["name"].as_str().unwrap_or("device");
    let frame = report.settings["vertex_frame"].as_str().unwrap_or("");
    let caption = format!("set-up cost against vertex count, {frame}, on {device}");
    let mut chart = framed(&root, caption, 20)
        .build_cartesian_2d(
            (x_min / 1.2..x_max * 1.2).log_scale(),
            (y_min..y_max).log_scale(),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("vertices")
        .y_desc("ms per frame (GPU: solid; host set-up: dashed)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let colours = [BLUE, RED, GREEN, MAGENTA];
    for (i, b) in report.vertex_bound.iter().enumerate() {
        let colour = colours[i % colours.len()];
        let series: Vec<_> = pts
            .iter()
            .filter(|p| p.mesh == b.mesh && p.setup == b.setup)
            .collect();
        chart
            .draw_series(LineSeries::new(
                series.iter().map(|p| (x(p.vertices), p.gpu_ms)),
                ShapeStyle::from(&colour).stroke_width(2),
            ))
            .map_err(err)?
            .label(format!("{} {} set-up, GPU", b.mesh, b.setup))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        if b.setup == "cpu" {
            chart
                .draw_series(DashedLineSeries::new(
                    series
                        .iter()
                        .map(|p| (x(p.vertices), p.cpu_setup_ms.max(y_min))),
                    6,
                    4,
                    ShapeStyle::from(&colour).stroke_width(1),
                ))
                .map_err(err)?;
        }
        if let Some(from) = b.from_vertices {
            let at = series
                .iter()
                .find(|p| p.vertices == from)
                .map_or(0.0, |p| p.gpu_ms);
            chart
                .draw_series(std::iter::once(TriangleMarker::new(
                    (x(from), at),
                    8,
                    colour.filled(),
                )))
                .map_err(err)?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

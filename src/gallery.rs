//! The side-by-side views of the paper's techniques: a labelled contact sheet (rows = scene x
//! bump scale, columns = technique), and the measurements behind the paper's two claims about
//! the constant 2x2 offset matrix: "mountains poke in" on curved objects, and object rotation
//! "changes dimple to vortical distortion".

use std::path::Path;

use anyhow::Result;
use font8x8::UnicodeFonts;
use glam::DVec3;

use crate::scene::{BumpScale, Scene, SceneKind};
use crate::vk::Context;
use crate::{model_frame, render, report, Prepared};
use model::program::{LodMode, Technique};
use model::texture::NormalFormat;

/// An RGBA8 canvas that tiles and labels are drawn into.
pub struct Canvas {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Canvas {
    pub fn new(width: u32, height: u32, fill: [u8; 4]) -> Self {
        Self {
            width,
            height,
            rgba: fill.repeat((width * height) as usize),
        }
    }

    fn put(&mut self, x: u32, y: u32, c: [u8; 4]) {
        if x < self.width && y < self.height {
            let at = ((y * self.width + x) * 4) as usize;
            self.rgba[at..at + 4].copy_from_slice(&c);
        }
    }

    pub fn blit(&mut self, x0: u32, y0: u32, w: u32, h: u32, rgba: &[u8]) {
        for y in 0..h {
            for x in 0..w {
                let at = ((y * w + x) * 4) as usize;
                self.put(
                    x0 + x,
                    y0 + y,
                    rgba[at..at + 4].try_into().expect("4 bytes"),
                );
            }
        }
    }

    /// Text in the 8x8 public-domain font, each font pixel `scale` x `scale`.
    pub fn text(&mut self, x0: u32, y0: u32, text: &str, scale: u32, c: [u8; 4]) {
        for (i, ch) in text.chars().enumerate() {
            let glyph = font8x8::BASIC_FONTS.get(ch).unwrap_or([0; 8]);
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits & (1 << col) != 0 {
                        for dy in 0..scale {
                            for dx in 0..scale {
                                let x = x0 + (i as u32 * 8 + col) * scale + dx;
                                self.put(x, y0 + row as u32 * scale + dy, c);
                            }
                        }
                    }
                }
            }
        }
    }

    pub fn save(&self, path: &Path) -> Result<()> {
        report::write_png(path, self.width, self.height, &self.rgba)
    }
}

const LABEL_HEIGHT: u32 = 24;
const WHITE: [u8; 4] = [255, 255, 255, 255];
const BACKGROUND: [u8; 4] = [24, 24, 24, 255];

/// The contact sheet: rows = scene x bump scale, columns = technique (reflect with HILO16).
pub fn contact_sheet(ctx: &Context, tile: u32) -> Result<Canvas> {
    let columns = Technique::NAMED;
    let rows: Vec<(SceneKind, BumpScale)> = SceneKind::BUILT_IN
        .iter()
        .flat_map(|&k| [(k, BumpScale::Normal), (k, BumpScale::Large)])
        .collect();
    let cell = tile + LABEL_HEIGHT;
    let mut canvas = Canvas::new(
        tile * columns.len() as u32,
        cell * rows.len() as u32,
        BACKGROUND,
    );
    for (r, &(kind, bump)) in rows.iter().enumerate() {
        for (c, &technique) in columns.iter().enumerate() {
            let (x, y) = (c as u32 * tile, r as u32 * cell);
            canvas.text(x + 4, y + 3, technique.name(), 1, WHITE);
            canvas.text(
                x + 4,
                y + 13,
                &format!("{}, {} bumps", kind.name(), bump.name()),
                1,
                WHITE,
            );
            match Scene::new(kind, technique, NormalFormat::Hilo16, tile, tile) {
                Ok(mut scene) => {
                    scene.bump = bump;
                    // Mip-mapped, as the demos sampled: no sparkle on the bumpy reflections.
                    scene.mipmaps = true;
                    let frame = render(ctx, &Prepared::new(&scene)?)?;
                    canvas.blit(x, y + LABEL_HEIGHT, tile, tile, &frame.rgba);
                }
                Err(_) => canvas.text(
                    x + tile / 2 - 24,
                    y + LABEL_HEIGHT + tile / 2,
                    "n/a",
                    2,
                    WHITE,
                ),
            }
        }
    }
    Ok(canvas)
}

/// How far the constant-matrix offset result is from the per-vertex-matrix one, over the
/// pixels the object covers: the colour in 8-bit steps (largest channel, GPU images), and the
/// dependent lookup (s', t') in environment-map texels (CPU model), which is what the matrix
/// moves; the colour saturates as soon as the lookups land on unrelated texels.
#[derive(Clone, Copy, Debug)]
pub struct MatrixError {
    pub mean: f64,
    pub p95: u8,
    pub max: u8,
    pub coord_mean_texels: f64,
    pub coord_max_texels: f64,
    pub pixels: usize,
}

/// Renders `scene` with the constant matrix (offset) and with the per-vertex 2x2 matrix
/// (dot-texture-2d) and measures the difference; also returns both images and the difference.
pub fn constant_vs_per_vertex(ctx: &Context, scene: &Scene) -> Result<(MatrixError, [Vec<u8>; 3])> {
    let with = |technique| Scene {
        technique,
        ..scene.clone()
    };
    let constant = Prepared::new(&with(Technique::Offset))?;
    let per_vertex = Prepared::new(&with(Technique::DotTexture2d))?;
    let a = render(ctx, &constant)?;
    let b = render(ctx, &per_vertex)?;
    let model = model_frame(&per_vertex, &ctx.info);
    let constant_model = model_frame(&constant, &ctx.info);
    let env_size = f64::from(scene.env_map_size);
    let mut coord_errors = Vec::new();
    let mut errors = Vec::new();
    let mut diff = vec![0u8; a.rgba.len()];
    for y in 0..scene.height {
        for x in 0..scene.width {
            let at = ((y * scene.width + x) * 4) as usize;
            let e = (0..3)
                .map(|c| a.rgba[at + c].abs_diff(b.rgba[at + c]))
                .max()
                .unwrap_or(0);
            let shown = e.saturating_mul(2);
            diff[at..at + 4].copy_from_slice(&[shown, shown, shown, 255]);
            if let (Some(p), Some(c)) = (model.stages_at(x, y), constant_model.stages_at(x, y)) {
                errors.push(e);
                let d = [0, 1].map(|k| (p.st_prime[k] - c.st_prime[k]) * env_size);
                coord_errors.push(d[0].hypot(d[1]));
            }
        }
    }
    errors.sort_unstable();
    let n = errors.len().max(1);
    let error = MatrixError {
        mean: errors.iter().map(|&e| f64::from(e)).sum::<f64>() / n as f64,
        p95: errors.get(n * 95 / 100).copied().unwrap_or(0),
        max: errors.last().copied().unwrap_or(0),
        coord_mean_texels: coord_errors.iter().sum::<f64>() / n as f64,
        coord_max_texels: coord_errors.iter().copied().fold(0.0, f64::max),
        pixels: errors.len(),
    };
    Ok((error, [a.rgba, b.rgba, diff]))
}

/// A face-on, uniformly scaled quad turned by `degrees` about the view axis: at 0 its tangent
/// frame is the screen's, so the constant matrix equals the per-vertex one.
pub fn rotated_quad(degrees: f64, size: u32) -> Scene {
    let mut scene = Scene::new(
        SceneKind::Quad,
        Technique::Offset,
        NormalFormat::Rgb8,
        size,
        size,
    )
    .expect("offset applies to the quad");
    scene.placement.rotate_x_degrees = 0.0;
    scene.placement.rotate_y_degrees = 0.0;
    scene.placement.scale = DVec3::ONE;
    scene.placement.rotate_z_degrees = degrees;
    scene
}

/// Aliasing: the mean absolute difference, in 8-bit steps, between each interior pixel and the
/// mean of its 3 x 3 neighbourhood, over the pixels the object covers (not the clear colour).
/// Sparkle is high-frequency energy, so a mip-mapped frame should have much less of it.
pub fn sparkle(rgba: &[u8], width: u32, height: u32, clear: [u8; 4]) -> f64 {
    let at = |x: u32, y: u32| &rgba[((y * width + x) * 4) as usize..][..4];
    let (mut sum, mut n) = (0.0, 0u64);
    for y in 1..height.saturating_sub(1) {
        for x in 1..width.saturating_sub(1) {
            if at(x, y) == clear {
                continue;
            }
            for c in 0..3 {
                let mut mean = 0.0;
                for (dx, dy) in (0..3).flat_map(|a| (0..3).map(move |b| (a, b))) {
                    mean += f64::from(at(x + dx - 1, y + dy - 1)[c]) / 9.0;
                }
                sum += (f64::from(at(x, y)[c]) - mean).abs();
            }
            n += 3;
        }
    }
    sum / n.max(1) as f64
}

/// Before and after: the bumpy reflective scenes with one level, mip-mapped with implicit LOD
/// and mip-mapped with the chain rule's gradients (`lod = "gradients"`), side by side, with
/// each frame's `sparkle`.
pub fn before_after(ctx: &Context, tile: u32) -> Result<(Canvas, Vec<String>)> {
    let rows = [SceneKind::Torus, SceneKind::Patch];
    let columns = [
        (false, LodMode::Implicit, "one level"),
        (true, LodMode::Implicit, "mip-mapped"),
        (true, LodMode::Gradients, "gradients"),
    ];
    let mut canvas = Canvas::new(
        columns.len() as u32 * tile,
        rows.len() as u32 * (tile + LABEL_HEIGHT),
        BACKGROUND,
    );
    let mut lines = Vec::new();
    let clear = crate::CLEAR.map(|c| (c * 255.0).round() as u8);
    for (row, kind) in rows.into_iter().enumerate() {
        let y = row as u32 * (tile + LABEL_HEIGHT);
        for (col, (mipmaps, lod, label)) in columns.into_iter().enumerate() {
            let mut scene = Scene::preset(kind, NormalFormat::Hilo16, tile, tile);
            scene.mipmaps = mipmaps;
            scene.lod = lod;
            let frame = render(ctx, &Prepared::new(&scene)?)?;
            let e = sparkle(&frame.rgba, tile, tile, clear);
            canvas.text(
                col as u32 * tile + 4,
                y + 3,
                &format!("{} {label}", kind.name()),
                1,
                WHITE,
            );
            canvas.text(
                col as u32 * tile + 4,
                y + 13,
                &format!("sparkle {e:.1}"),
                1,
                WHITE,
            );
            canvas.blit(col as u32 * tile, y + LABEL_HEIGHT, tile, tile, &frame.rgba);
            lines.push(format!(
                "{:6} {label:10}: sparkle {e:.2} (8-bit steps from the 3x3 mean)",
                kind.name()
            ));
        }
    }
    Ok((canvas, lines))
}

/// Everything `reflectbump gallery` writes and prints.
pub fn write_gallery(ctx: &Context, dir: &Path, tile: u32) -> Result<Vec<String>> {
    let mut lines = Vec::new();
    contact_sheet(ctx, tile)?.save(&dir.join("gallery.png"))?;
    lines.push(format!(
        "contact sheet -> {}",
        dir.join("gallery.png").display()
    ));

    let (canvas, sparkles) = before_after(ctx, 2 * tile)?;
    canvas.save(&dir.join("mipmaps.png"))?;
    lines.extend(sparkles);
    lines.push(format!(
        "before and after -> {}",
        dir.join("mipmaps.png").display()
    ));

    // "Mountains poke in": constant vs per-vertex matrix on the curved scenes.
    let kinds = [SceneKind::Sphere, SceneKind::Torus];
    let mut side = Canvas::new(
        3 * tile,
        kinds.len() as u32 * (tile + LABEL_HEIGHT),
        BACKGROUND,
    );
    for (row, kind) in kinds.into_iter().enumerate() {
        let scene = Scene::new(kind, Technique::Offset, NormalFormat::Rgb8, tile, tile)?;
        let (e, images) = constant_vs_per_vertex(ctx, &scene)?;
        lines.push(format!(
            "{:6} constant vs per-vertex 2x2 matrix: lookup off by {:.2} texels mean, {:.2} max; \
             colour mean {:.2} p95 {} max {} (8-bit steps, {} px)",
            kind.name(),
            e.coord_mean_texels,
            e.coord_max_texels,
            e.mean,
            e.p95,
            e.max,
            e.pixels
        ));
        let y = row as u32 * (tile + LABEL_HEIGHT);
        let labels = ["constant matrix", "per-vertex matrix", "|difference| x2"];
        let notes = ["incorrect", "correct", ""];
        for (col, (label, image)) in labels.iter().zip(&images).enumerate() {
            side.text(
                col as u32 * tile + 4,
                y + 3,
                &format!("{} {label}", kind.name()),
                1,
                WHITE,
            );
            side.text(col as u32 * tile + 4, y + 13, notes[col], 1, WHITE);
            side.blit(col as u32 * tile, y + LABEL_HEIGHT, tile, tile, image);
        }
    }
    side.save(&dir.join("mountains.png"))?;
    lines.push(format!(
        "side by side -> {}",
        dir.join("mountains.png").display()
    ));

    // Rotation turns the dimple into a vortex: the constant matrix stays while the frame turns.
    for degrees in [0.0, 30.0, 60.0, 90.0, 180.0] {
        let (e, _) = constant_vs_per_vertex(ctx, &rotated_quad(degrees, tile))?;
        lines.push(format!(
            "quad rotated {degrees:5.1} deg: lookup off by {:.2} texels mean, {:.2} max; \
             colour mean {:.2} p95 {} max {}",
            e.coord_mean_texels, e.coord_max_texels, e.mean, e.p95, e.max
        ));
    }
    Ok(lines)
}

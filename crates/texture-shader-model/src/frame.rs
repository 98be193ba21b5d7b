//! The model's frame: the reference image (the f32 program, by `fast`), the truth (f64) on
//! demand, and per pixel what the verifier needs; the precision the device's limits allow.

use rayon::prelude::*;

use super::raster::{interpolate, Fragment, Raster, NONE};
use super::shade::{shade, Params, SampleChoice, StageValues, Textures};
use super::stages::Real;
use super::ModelFrame;
use crate::inputs::Vertex;

/// What the verifier may vary, all from device limits or the spec's arithmetic.
#[derive(Clone, Copy, Debug)]
pub struct Precision {
    /// subPixelPrecisionBits as the tolerance reads it: how far an edge may move (two units)
    /// and where attributes may be evaluated (one unit around the centre).
    pub sub_pixel_bits: u32,
    /// subPixelPrecisionBits as the device advertises it: the grid this model snaps its own
    /// vertices to. The relaxed tier widens the tolerance, never the grid (a coarser grid is
    /// another rasterization, not a superset of the device's).
    pub snap_bits: u32,
    /// How near an edge, in pixels, a pixel centre may belong to either triangle (or none):
    /// two sub-pixel units (`freedoms::SNAP_UNITS`), or at the relaxed tier the CTS's 1/16
    /// (`computeTextureLookupDiff`'s posEps, MIN_SUBPIXEL_BITS 4), whichever is wider.
    pub coverage_epsilon: f64,
    /// subTexelPrecisionBits: filter weights may snap to this many fractional bits either way.
    pub sub_texel_bits: u32,
    /// Relative error of a dependent coordinate from fp32 arithmetic (see `coordinate_error`).
    pub coordinate_relative_error: f64,
    /// mipmapPrecisionBits: λ is "computed with mipmapPrecisionBits of accuracy" (Vulkan
    /// "Scale Factor Operation, LOD Operation and Image Level(s) Selection").
    pub mipmap_bits: u32,
    /// Accept every level a lookup's chain has, whatever its quad: the diagnosis that tells a
    /// wrong LOD from a wrong colour.
    pub any_lod: bool,
    /// A cube lookup's implicit λ may be the one the derivative transformation gives at any of
    /// its quad's directions, not only the pixel's own: the VK-GL-CTS's tolerance (it takes a
    /// cube lookup's λ over the pixel's neighbours', "implementations do this in practice",
    /// gluTextureTestUtil.cpp computeTextureLookupDiff), which an implementation that
    /// differences the projected face coordinates needs (SwiftShader, docs/driver-issues.md).
    /// The spec's own transformation is at the pixel; the relaxed retry of the LOD probes
    /// allows this.
    pub neighbour_cube_lod: bool,
    /// The texels' conversion at the CTS's relaxed tolerance (`freedoms`' TexelConversion).
    pub relaxed_conversion: bool,
    /// The filter arithmetic at the CTS's relaxed tolerance (`freedoms`' FilterArithmetic).
    pub relaxed_filter: bool,
    /// Stage 0's fetch at the Pass bound whatever the relaxations: where the operand probe
    /// showed stage 0 in bounds, a retry of the later checks has no reason to widen it.
    pub stage0_strict: bool,
    /// subTexelPrecisionBits as the device advertises it (what `stage0_strict` keeps).
    pub device_sub_texel_bits: u32,
}

/// The rows with a relaxed tolerance that `Precision` can apply, in the order a verdict tries
/// them one at a time to name the one a QualityWarning needed.
pub const RELAXABLE: [crate::freedoms::FreedomId; 6] = {
    use crate::freedoms::FreedomId as Row;
    [
        Row::TexelConversion,
        Row::FilterArithmetic,
        Row::FilterWeights,
        Row::Lod,
        Row::CubeLod,
        Row::Snapping,
    ]
};

/// The least mipmapPrecisionBits a device may have (Vulkan "Required Limits").
pub const SPEC_MINIMUM_MIPMAP_BITS: u32 = crate::freedoms::MINIMUM_PRECISION_BITS;

impl Precision {
    /// The limits given, with mipmapPrecisionBits at the spec's minimum until `with_mipmap_bits`.
    pub fn for_device(sub_pixel_bits: u32, sub_texel_bits: u32) -> Self {
        Self {
            sub_pixel_bits,
            snap_bits: sub_pixel_bits,
            coverage_epsilon: crate::freedoms::SNAP_UNITS * 2f64.powi(-(sub_pixel_bits as i32)),
            sub_texel_bits,
            coordinate_relative_error: coordinate_error(),
            mipmap_bits: SPEC_MINIMUM_MIPMAP_BITS,
            any_lod: false,
            neighbour_cube_lod: false,
            relaxed_conversion: false,
            relaxed_filter: false,
            stage0_strict: false,
            device_sub_texel_bits: sub_texel_bits,
        }
    }

    /// With stage 0's fetch at the Pass bound (`stage0_strict`).
    pub fn with_stage0_strict(self) -> Self {
        Self {
            stage0_strict: true,
            ..self
        }
    }

    /// The sub-texel bits and the slack of stage 0's fetch of `format`: the device's where
    /// `stage0_strict`, else as every other fetch.
    pub fn stage0_fetch(
        &self,
        format: crate::texture::TexelFormat,
        filter: crate::Filter,
        mip: crate::MipMode,
    ) -> (u32, (f64, f64)) {
        if self.stage0_strict {
            let strict = Self {
                relaxed_conversion: false,
                relaxed_filter: false,
                ..*self
            };
            (
                self.device_sub_texel_bits,
                strict.fetch_slack(format, filter, mip),
            )
        } else {
            (self.sub_texel_bits, self.fetch_slack(format, filter, mip))
        }
    }

    /// Every row at the CTS's relaxed tolerance (`freedoms::FREEDOMS`' `relaxed`): the bound a
    /// QualityWarning stands for.
    pub fn relaxed(self) -> Self {
        RELAXABLE.iter().fold(self, |p, &row| p.relaxed_row(row))
    }

    /// One row at the CTS's relaxed tolerance, the others as they are: the sub-pixel,
    /// sub-texel or mipmap bits at the spec's minimum 4 (the CTS's retry), a cube λ from any
    /// direction of its quad, or the texels' conversion or filter arithmetic at the CTS's
    /// looser thresholds (`fetch_slack`). A row without a relaxed tolerance changes nothing.
    pub fn relaxed_row(self, row: crate::freedoms::FreedomId) -> Self {
        use crate::freedoms::FreedomId as Row;
        let min = crate::freedoms::MINIMUM_PRECISION_BITS;
        match row {
            // Which triangle a near-edge pixel belongs to; where attributes are evaluated stays
            // the device's (the CTS's interpolation verifier keeps its bits).
            Row::Snapping => Self {
                coverage_epsilon: self.coverage_epsilon.max(2f64.powi(-(min as i32))),
                ..self
            },
            Row::FilterWeights => Self {
                sub_texel_bits: self.sub_texel_bits.min(min),
                ..self
            },
            Row::Lod => Self {
                mipmap_bits: self.mipmap_bits.min(min),
                ..self
            },
            Row::CubeLod => Self {
                neighbour_cube_lod: true,
                ..self
            },
            Row::TexelConversion => Self {
                relaxed_conversion: true,
                ..self
            },
            Row::FilterArithmetic => Self {
                relaxed_filter: true,
                ..self
            },
            _ => self,
        }
    }

    /// How far a fetched texel of `format` may lie from its exact value, (relative,
    /// absolute), before the fp32 rounding every result may have. A read that blends nothing
    /// (NEAREST, one level) is a conversion: exact, or within the spec's 1 part in 2^16 and
    /// the CTS's one step at the relaxed tier. A blend (LINEAR within a level, or a LINEAR
    /// mipmap, whose weighted sum the spec writes even where δ = 0) has no bound in the spec:
    /// the CTS's one step of the format, its retry's `freedoms::relaxed_filter` at the relaxed
    /// tier (`freedoms`' TexelConversion and FilterArithmetic rows).
    pub fn fetch_slack(
        &self,
        format: crate::texture::TexelFormat,
        filter: crate::Filter,
        mip: crate::MipMode,
    ) -> (f64, f64) {
        use crate::freedoms::{
            relaxed_filter, CONVERSION_RELAXED_STEPS, FILTER_STEPS, SAMPLING_RELATIVE,
        };
        let blends = filter == crate::Filter::Linear || mip == crate::MipMode::Linear;
        let relaxed = if blends {
            self.relaxed_filter
        } else {
            self.relaxed_conversion
        };
        match (blends, relaxed) {
            (false, false) => (0.0, 0.0),
            (false, true) => (SAMPLING_RELATIVE, CONVERSION_RELAXED_STEPS * format.step()),
            (true, false) => (0.0, FILTER_STEPS * format.step()),
            (true, true) => relaxed_filter(format),
        }
    }

    /// With a cube lookup's implicit λ taken from any direction of its quad (`neighbour_cube_lod`).
    pub fn with_neighbour_cube_lod(self) -> Self {
        Self {
            neighbour_cube_lod: true,
            ..self
        }
    }

    /// With every level of a chain accepted at every pixel (`any_lod`).
    pub fn with_any_lod(self) -> Self {
        Self {
            any_lod: true,
            ..self
        }
    }

    /// With the device's mipmapPrecisionBits.
    pub fn with_mipmap_bits(self, mipmap_bits: u32) -> Self {
        Self {
            mipmap_bits,
            ..self
        }
    }
}

/// A per-channel range widened by a fetch's slack (`Precision::fetch_slack`) and the fp32
/// rounding of the result.
pub fn widen_fetch(
    (lo, hi): ([f64; 4], [f64; 4]),
    (relative, absolute): (f64, f64),
) -> ([f64; 4], [f64; 4]) {
    let ulp = |v: f64| f64::from(f32::EPSILON) * v.abs() + f64::from(f32::MIN_POSITIVE);
    (
        lo.map(|v| v - relative * v.abs() - absolute - ulp(v)),
        hi.map(|v| v + relative * v.abs() + absolute + ulp(v)),
    )
}

/// Relative error budget of a dependent coordinate in fp32. The longest chain, R: the decode
/// (2 ops), three dot products (5 ops each, any order), the reflect formula (two dots, a
/// multiply, a 2.5 ULP division, a multiply and a subtract) - about 20 rounding steps of
/// 2^-24, 2^-19.7, rounded up to 2^-18 to cover the cancellation between k n and e at moderate
/// conditioning. Within that band the face and the face coordinates are in doubt (Vulkan
/// "Cube Map Face Selection": ties are implementation-defined).
pub fn coordinate_error() -> f64 {
    crate::freedoms::COORDINATE_RELATIVE
}

/// A colour in [0, 1] as UNORM8, rounded to nearest.
pub fn to_unorm8(c: [f64; 4]) -> [u8; 4] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
}

/// The geometry a frame is drawn from.
pub struct Geometry<'a> {
    /// The vertices the fragment stages read.
    pub vertices: &'a [Vertex],
    /// Three vertex indices per triangle.
    pub indices: &'a [u32],
    /// The framebuffer width in pixels.
    pub width: u32,
    /// The framebuffer height in pixels.
    pub height: u32,
    /// Whether back-facing triangles are culled.
    pub cull_back: bool,
}

impl<'a> ModelFrame<'a> {
    /// The frame of `geometry` drawn with the program `params` and `textures`, verified at `precision`; pixels no fragment covers are `clear`.
    pub fn new(
        geometry: Geometry<'a>,
        params: Params,
        textures: Textures<'a>,
        precision: Precision,
        clear: [f64; 4],
    ) -> Self {
        let Geometry {
            vertices,
            indices,
            width,
            height,
            cull_back,
        } = geometry;
        // An edge within two sub-pixel units of a pixel centre may fall either way: the spec
        // leaves the snapping rule open (round or truncate: up to one unit per vertex), and an
        // implementation's f32 viewport transform may land on the other side of a rounding
        // boundary than this model's, which moves a vertex by one more unit.
        let edge_epsilon = precision.coverage_epsilon;
        let raster = Raster::new(
            vertices,
            indices,
            width,
            height,
            precision.snap_bits,
            cull_back,
            edge_epsilon,
        );
        let mut frame = Self {
            width,
            height,
            reference: Vec::new(),
            clear,
            raster,
            vertices,
            params,
            textures,
            precision,
            quads: Default::default(),
        };
        // The fast path reads one level; a mip-mapped scene's reference takes each quad's LOD.
        frame.reference = if frame.textures.levels.any() {
            frame.mirror_image()
        } else {
            frame.fast_image()
        };
        frame
    }

    /// An RGBA8 image of `colour(x, y, fragment)` at every kept fragment, the
    /// clear colour elsewhere; rows in parallel (rayon), as every pixel is independent.
    fn image(&self, colour: impl Fn(u32, u32, &Fragment) -> [f64; 4] + Sync) -> Vec<u8> {
        (0..self.height)
            .into_par_iter()
            .flat_map_iter(|y| {
                let colour = &colour;
                (0..self.width).flat_map(move |x| {
                    let c = self
                        .raster
                        .at(x, y)
                        .nominal
                        .map_or(self.clear, |f| colour(x, y, &f));
                    to_unorm8(c)
                })
            })
            .collect()
    }

    /// The program's image in `T` arithmetic: with mip chains each lookup at its quad's level
    /// (`nominal_lod`), else every lookup on its one level.
    fn program_image<T: Real>(&self, params: &Params) -> Vec<u8> {
        let none = SampleChoice::default();
        if self.textures.levels.any() {
            self.image(|x, y, f| self.shade_with_lod::<T>(params, f.triangle, x, y).color)
        } else {
            self.image(|_, _, f| {
                let tc = interpolate(self.vertices, &self.raster.triangles[f.triangle], f.bary);
                shade::<T>(params, &self.textures, &tc, &none).color
            })
        }
    }

    /// The interpolated texture coordinates (s, t, r, q of stages 0-3) of the fragment kept
    /// at (x, y), if any: the stage program's inputs there.
    pub fn nominal_coordinates(&self, x: u32, y: u32) -> Option<[[f64; 4]; 4]> {
        let f = self.raster.at(x, y).nominal?;
        Some(interpolate(
            self.vertices,
            &self.raster.triangles[f.triangle],
            f.bary,
        ))
    }

    /// The precision limits the frame verifies with.
    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// Whether a fragment is kept at (x, y).
    pub fn covered(&self, x: u32, y: u32) -> bool {
        self.raster.at(x, y).nominal.is_some()
    }

    /// The reference image as `shade::<f32>` makes it, with f64 sampling and every stage value
    /// kept: what the fast path (`reference`) must agree with, and the reference itself where
    /// the scene has mip chains.
    pub fn mirror_image(&self) -> Vec<u8> {
        self.program_image::<f32>(&self.params)
    }

    /// The f64 truth's colours, RGBA8 like `reference`: what a variant's colour error is
    /// measured against (the bench). Made on demand: the verifier never needs it, and it costs
    /// as much as the reference.
    pub fn truth_image(&self) -> Vec<u8> {
        self.program_image::<f64>(&self.params.truth())
    }

    /// The exact (f64) stage values at (x, y), if a fragment is kept there; with mip chains,
    /// each lookup at its quad's level.
    pub fn truth_at(&self, x: u32, y: u32) -> Option<StageValues> {
        let f = self.raster.at(x, y).nominal?;
        let truth = self.params.truth();
        if self.textures.levels.any() {
            return Some(self.shade_with_lod::<f64>(&truth, f.triangle, x, y));
        }
        let tc = self.nominal_coordinates(x, y)?;
        Some(shade::<f64>(
            &truth,
            &self.textures,
            &tc,
            &SampleChoice::default(),
        ))
    }

    /// The CPU model's own throughput on `threads` threads: one frame of the reference image's
    /// work (`covered_pixels` shaded), in Mpix/s. The bench interleaves such frames with the
    /// device's and takes the median of the rounds.
    pub fn shading_rate(&self, threads: usize) -> f64 {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        // The image is written once before the clock starts, as the device's framebuffer
        // exists before its frame: first-touch page faults are not shading.
        let mut image = self.reference.clone();
        let start = std::time::Instant::now();
        pool.install(|| self.fast_image_into(&mut image));
        let seconds = start.elapsed().as_secs_f64().max(1e-9);
        std::hint::black_box(image);
        self.covered_pixels() as f64 / seconds / 1e6
    }

    /// The pixels the reference image shades (a fragment kept).
    pub fn covered_pixels(&self) -> usize {
        self.raster.kept.iter().filter(|&&t| t != NONE).count()
    }

    /// The stage values of the fragment this model keeps at (x, y), if any.
    pub fn stages_at(&self, x: u32, y: u32) -> Option<StageValues> {
        let tc = self.nominal_coordinates(x, y)?;
        Some(shade::<f32>(
            &self.params,
            &self.textures,
            &tc,
            &SampleChoice::default(),
        ))
    }
}

//! The candidates: every colour range an implementation may produce at a pixel that misses the
//! reference, from the vertex positions, filter weights, coordinate rounding and cube faces
//! the spec leaves open.

use super::raster::{interpolate, Fragment, ScreenTriangle};
use super::sample;
use super::shade::{present, signed_operand};
use super::stages::{self, decode_normal};
use super::{interval, Filter, ModelFrame};
use crate::program::Technique;
use crate::texture::{NormalFormat, Texture2d};

/// A colour range a conformant implementation may produce at a pixel, or anything.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expect {
    Range { lo: [f64; 4], hi: [f64; 4] },
    Any,
}

impl<'a> ModelFrame<'a> {
    /// Every outcome a conformant implementation may produce at (x, y): one per candidate
    /// fragment (either triangle near an edge), plus the clear colour where coverage is in
    /// doubt.
    pub fn candidates(&self, x: u32, y: u32) -> Vec<Expect> {
        let cov = self.raster.at(x, y);
        let mut out = Vec::new();
        if cov.background_possible {
            out.push(Expect::Range {
                lo: self.clear,
                hi: self.clear,
            });
        }
        for f in cov.nominal.iter().chain(&cov.alternatives) {
            out.push(self.fragment_outcome(f, x, y));
        }
        out
    }

    /// The texture coordinates where an implementation may evaluate the attributes: at the
    /// pixel centre and the four corners of a square of one sub-pixel unit around it, each with
    /// the attribute planes set up from the snapped vertices and from the exact ones.
    pub(super) fn jittered_coordinates(
        &self,
        tri: &ScreenTriangle,
        f: &Fragment,
        x: u32,
        y: u32,
    ) -> Vec<[[f64; 4]; 4]> {
        let (px, py) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
        let u = 2f64.powi(-(self.precision.sub_pixel_bits as i32));
        let mut out = vec![interpolate(self.vertices, tri, f.bary)];
        for (dx, dy) in [(0.0, 0.0), (-u, -u), (u, -u), (-u, u), (u, u)] {
            if let Some(g) = tri.fragment_at(f.triangle, px + dx, py + dy) {
                out.push(interpolate(self.vertices, tri, g.bary));
            }
            if let Some(bary) = tri.exact_bary(px + dx, py + dy) {
                out.push(interpolate(self.vertices, tri, bary));
            }
        }
        out
    }

    /// The per-channel range of stage 0's filtered texel (and of MAG) over every place the
    /// attributes may be evaluated (the bounding box of `tcs`, plus 4 ULP of fp32
    /// interpolation), widened by one step of the texture format: a filtered texel may be
    /// rounded to the format's precision (lavapipe's 8-bit filter path is; CTS
    /// LookupPrecision::colorThreshold).
    ///
    /// Inside one bilinear quad the filtered value is bilinear in the weights, so its extremes
    /// over the box are at the box's corners, with weights snapped down at the low corner and up
    /// at the high one (subTexelPrecisionBits). A box that spans several quads (a minified,
    /// aliasing map) gets the range of every texel it touches, as CTS computes candidate texels
    /// from coordinate bounds.
    pub(super) fn stage0_box(
        &self,
        tex: &Texture2d,
        tcs: &[[[f64; 4]; 4]],
    ) -> ([f64; 4], [f64; 4]) {
        let (lo, hi, _) = self.stage0_box_quads(tex, tcs);
        (lo, hi)
    }

    /// `stage0_box`, and whether the box stays within one bilinear quad.
    fn stage0_box_quads(
        &self,
        tex: &Texture2d,
        tcs: &[[[f64; 4]; 4]],
    ) -> ([f64; 4], [f64; 4], bool) {
        let bits = self.precision.sub_texel_bits;
        let ulp = |c: f64| 4.0 * f64::from(f32::EPSILON) * c.abs().max(1.0);
        // The f32 quotient s/q is within 2.5 ulp (Vulkan's OpFDiv precision) of the exact one,
        // inside the 4 ulp taken here.
        let projective = self.params.projective.stage0;
        let st: Vec<[f64; 2]> = tcs
            .iter()
            .map(|tc| stages::projected::<f64>(tc[0], projective))
            .collect();
        let range = |k: usize| {
            let lo = st
                .iter()
                .map(|c| c[k] - ulp(c[k]))
                .fold(f64::INFINITY, f64::min);
            let hi = st
                .iter()
                .map(|c| c[k] + ulp(c[k]))
                .fold(f64::NEG_INFINITY, f64::max);
            [lo, hi]
        };
        let (s, t) = (range(0), range(1));
        let wrap = self.textures.stage0_wrap;
        // Whether the box stays in one bilinear cell, whatever the filter (a NEAREST box there
        // touches at most four texels, whose corners still bound R).
        let cell =
            sample::cell_axes(s, tex.width, bits).zip(sample::cell_axes(t, tex.height, bits));
        let one_quad = cell.is_some();
        let (lo, hi) = match cell {
            Some((sa, ta)) if self.textures.stage0_filter == Filter::Linear => {
                sample::corner_range(sa, ta, |a, b| sample::texture2d_linear(tex, wrap, a, b))
            }
            _ => sample::texture2d_range(tex, wrap, self.textures.stage0_filter, s, t),
        };
        let (lo, hi) = widened((lo, hi), tex.format.step());
        (lo, hi, one_quad)
    }

    fn fragment_outcome(&self, f: &Fragment, x: u32, y: u32) -> Expect {
        let tri = &self.raster.triangles[f.triangle];
        let tcs = self.jittered_coordinates(tri, f, x, y);
        match self.params.technique {
            Technique::Reflect => self.reflect_outcome(&tcs),
            Technique::PerVertex => {
                let directions: Vec<[f64; 3]> = tcs
                    .iter()
                    .map(|tc| [tc[0][0], tc[0][1], tc[0][2]])
                    .collect();
                self.cube_outcome(&directions)
            }
            Technique::Offset | Technique::OffsetScale => self.offset_outcome(&tcs),
            Technique::DotTexture2d => self.dot_texture_2d_outcome(&tcs),
        }
    }

    /// The corners of stage 0's texel box in the channels the program reads: the dependent
    /// coordinates are smooth in the texel, and over a box this small their linearisation
    /// error is second order in the box size.
    fn stage0_corners(&self, tcs: &[[[f64; 4]; 4]], channels: usize) -> Vec<[f64; 4]> {
        let tex = present(self.textures.stage0, "stage-0");
        let (lo, hi) = self.stage0_box(tex, tcs);
        (0..(1u32 << channels))
            .map(|corner| {
                let mut texel = lo;
                for k in 0..channels {
                    if corner & (1 << k) != 0 {
                        texel[k] = hi[k];
                    }
                }
                texel
            })
            .collect()
    }

    /// DOT_PRODUCT_REFLECT_CUBE_MAP: R at every corner of the normal's texel box and every
    /// jittered coordinate set.
    fn reflect_outcome(&self, tcs: &[[[f64; 4]; 4]]) -> Expect {
        let p = &self.params;
        let tex = present(self.textures.stage0, "stage-0");
        let (lo, hi, one_quad) = self.stage0_box_quads(tex, tcs);
        if !one_quad {
            // A box over several quads is too large for its corners to bound R (the map
            // from texel to R is far from linear there): enclose R by interval
            // arithmetic instead.
            return self.cube_outcome_box(self.reflect_lookup_box(tcs, lo, hi));
        }
        let channels = match p.normal_format {
            NormalFormat::Rgb8 | NormalFormat::Rgba16f => 3,
            NormalFormat::Hilo8 | NormalFormat::Hilo16 => 2,
        };
        let mut directions = Vec::new();
        for texel in self.stage0_corners(tcs, channels) {
            let n = decode_normal::<f32>(p.normal_format, texel);
            for tc in tcs {
                let n_prime = [
                    stages::dot_product(tc[1], n),
                    stages::dot_product(tc[2], n),
                    stages::dot_product(tc[3], n),
                ];
                let e = [tc[1][3] as f32, tc[2][3] as f32, tc[3][3] as f32];
                directions.push(stages::reflect_by_form(p.reflect_form, n_prime, e).map(f64::from));
            }
        }
        self.cube_outcome(&directions)
    }

    /// OFFSET_TEXTURE_2D (and _SCALE): the offset coordinates at every DSDT corner, and the
    /// scale's range from the mag texel's.
    fn offset_outcome(&self, tcs: &[[[f64; 4]; 4]]) -> Expect {
        let p = &self.params;
        let mut coords = Vec::new();
        for texel in self.stage0_corners(tcs, 2) {
            for tc in tcs {
                let d = [texel[0] as f32, texel[1] as f32];
                let base = stages::projected::<f32>(tc[1], p.projective.offset);
                coords.push(stages::offset_coords(base, p.offset_matrix, d).map(f64::from));
            }
        }
        let (mut lo, mut hi) = self.env_range(&coords);
        if p.technique == Technique::OffsetScale {
            // The scale is monotone in mag, and every factor is >= 0.
            let (mlo, mhi) = self.stage0_box(present(self.textures.mag, "mag"), tcs);
            let slo = stages::offset_scale(mlo[0], p.mag_scale, p.mag_bias);
            let shi = stages::offset_scale(mhi[0], p.mag_scale, p.mag_bias);
            for c in 0..3 {
                lo[c] *= slo;
                hi[c] *= shi;
            }
        }
        Expect::Range { lo, hi }
    }

    /// DOT_PRODUCT_TEXTURE_2D: the two dot products at every corner of the operand's box.
    fn dot_texture_2d_outcome(&self, tcs: &[[[f64; 4]; 4]]) -> Expect {
        let mut coords = Vec::new();
        for texel in self.stage0_corners(tcs, 3) {
            let op = signed_operand::<f32>(texel);
            for tc in tcs {
                coords.push(
                    [
                        stages::dot_product(tc[1], op),
                        stages::dot_product(tc[2], op),
                    ]
                    .map(f64::from),
                );
            }
        }
        let (lo, hi) = self.env_range(&coords);
        Expect::Range { lo, hi }
    }

    /// The colour range of 2D environment fetches at any of `coords`, widened by their fp32
    /// error.
    fn env_range(&self, coords: &[[f64; 2]]) -> ([f64; 4], [f64; 4]) {
        let err = self.precision.coordinate_relative_error;
        let mut s = [f64::INFINITY, f64::NEG_INFINITY];
        let mut t = [f64::INFINITY, f64::NEG_INFINITY];
        for c in coords {
            let e = err * c[0].abs().max(c[1].abs()).max(1.0);
            s = [s[0].min(c[0] - e), s[1].max(c[0] + e)];
            t = [t[0].min(c[1] - e), t[1].max(c[1] + e)];
        }
        let tex = present(self.textures.env, "environment");
        let wrap = self.textures.env_wrap;
        if self.textures.env_filter == Filter::Linear {
            let bits = self.precision.sub_texel_bits;
            if let Some(r) = sample::texture2d_linear_cell_range(tex, wrap, s, t, bits) {
                return widened(r, tex.format.step());
            }
        }
        sample::texture2d_range(tex, wrap, self.textures.env_filter, s, t)
    }

    /// One face's colour range over a box of face coordinates: the bilinear bound when the box
    /// stays in one cell (LINEAR must then blend, so a NEAREST texel outside the blend fails),
    /// else every texel the box touches; and whether it reached a cube corner.
    fn cube_face_range(
        &self,
        cube: &crate::texture::CubeMap,
        face: usize,
        s_range: [f64; 2],
        t_range: [f64; 2],
    ) -> ([f64; 4], [f64; 4], bool) {
        if self.textures.cube_filter == Filter::Linear {
            let bits = self.precision.sub_texel_bits;
            if let Some(r) = sample::cube_linear_cell_range(cube, face, s_range, t_range, bits) {
                // The cube is RGBA8: one step is 1/255.
                let (lo, hi) = widened(r, 1.0 / 255.0);
                return (lo, hi, false);
            }
        }
        sample::cube_range(cube, face, s_range, t_range, self.textures.cube_filter)
    }

    /// The colour range of cube fetches at any direction of the box `b`: every face whose
    /// region the box reaches, and on each the range of face coordinates over the box (sc/|ma|
    /// is linear-fractional, so its extremes over a box on the face's side are at corners).
    fn cube_outcome_box(&self, b: interval::Iv3) -> Expect {
        if b.iter().all(|c| c.contains_zero())
            || b.iter().any(|c| !c.lo.is_finite() || !c.hi.is_finite())
        {
            return Expect::Any;
        }
        let cube = present(self.textures.cube, "cube");
        let corners = interval::corners(b);
        let mut lo = [f64::INFINITY; 4];
        let mut hi = [f64::NEG_INFINITY; 4];
        let mut any = false;
        for face in 0..6 {
            let (axis, positive) = (face / 2, face % 2 == 0);
            let reach = if positive { b[axis].hi } else { -b[axis].lo };
            let least = |k: usize| {
                if b[k].contains_zero() {
                    0.0
                } else {
                    b[k].lo.abs().min(b[k].hi.abs())
                }
            };
            if reach <= 0.0 || (0..3).filter(|&k| k != axis).any(|k| least(k) > reach) {
                continue;
            }
            let on_side = if positive {
                b[axis].lo > 0.0
            } else {
                b[axis].hi < 0.0
            };
            let (s_range, t_range) = if on_side {
                let st: Vec<[f64; 2]> = corners
                    .iter()
                    .map(|v| sample::face_coords(face, *v))
                    .collect();
                let r = |k: usize| {
                    let l = st.iter().map(|c| c[k]).fold(f64::INFINITY, f64::min);
                    let h = st.iter().map(|c| c[k]).fold(f64::NEG_INFINITY, f64::max);
                    [l.max(0.0), h.min(1.0)]
                };
                (r(0), r(1))
            } else {
                ([0.0, 1.0], [0.0, 1.0])
            };
            let (c_lo, c_hi, corner) = self.cube_face_range(cube, face, s_range, t_range);
            any |= corner;
            sample::include(&mut lo, &mut hi, c_lo, Some(c_hi));
        }
        if any || lo[0] == f64::INFINITY {
            Expect::Any
        } else {
            Expect::Range { lo, hi }
        }
    }

    /// The colour range of cube fetches at any of `directions`: every face one of them may
    /// select, and on each face the range of face coordinates they cover.
    fn cube_outcome(&self, directions: &[[f64; 3]]) -> Expect {
        let err = self.precision.coordinate_relative_error;
        let cube = present(self.textures.cube, "cube");
        let mut faces: Vec<usize> = Vec::new();
        for r in directions {
            for f in sample::candidate_faces(*r, err) {
                if !faces.contains(&f) {
                    faces.push(f);
                }
            }
        }
        let mut lo = [f64::INFINITY; 4];
        let mut hi = [f64::NEG_INFINITY; 4];
        let mut any = false;
        for face in faces {
            let mut s_range = [f64::INFINITY, f64::NEG_INFINITY];
            let mut t_range = [f64::INFINITY, f64::NEG_INFINITY];
            for r in directions {
                let (sc, tc, ma) = sample::face_components(face, *r);
                let on_side = sample::major_sign_matches(face, *r) && ma > 0.0;
                for (range, c) in [(&mut s_range, sc), (&mut t_range, tc)] {
                    if on_side {
                        let v = 0.5 * c / ma + 0.5;
                        range[0] = range[0].min((v - err).max(0.0));
                        range[1] = range[1].max((v + err).min(1.0));
                    } else {
                        // Behind this face's plane: the set reaches the whole face.
                        *range = [0.0, 1.0];
                    }
                }
            }
            let (c_lo, c_hi, corner) = self.cube_face_range(cube, face, s_range, t_range);
            any |= corner;
            sample::include(&mut lo, &mut hi, c_lo, Some(c_hi));
        }
        if any {
            Expect::Any
        } else {
            Expect::Range { lo, hi }
        }
    }
}

/// A filtered range widened by one step of the texel format on each side: the filtered value's
/// own rounding (the CTS colorThreshold of one format step per fetched texel).
fn widened((lo, hi): ([f64; 4], [f64; 4]), step: f64) -> ([f64; 4], [f64; 4]) {
    (lo.map(|v| v - step), hi.map(|v| v + step))
}

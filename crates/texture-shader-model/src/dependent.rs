//! The dependent lookups' outcomes: the cube fetch at R (reflect, per-vertex) and the 2D
//! environment fetch at (s', t') (offset, dot-texture-2d), each level's colour range over every
//! coordinate the earlier stages allow, then the levels mixed as the LOD allows
//! (`expect::mip_outcomes`).

use super::expect::{mip_outcomes, Expect, LevelRange};
use super::quad::LevelSpans;
use super::{interval, sample, Filter, ModelFrame};
use crate::frame::widen_fetch;
use crate::texture::{CubeMap, Texture2d};

/// A face, and the ranges of its face coordinates a lookup may reach.
type FaceBox = (usize, [f64; 2], [f64; 2]);

impl ModelFrame<'_> {
    /// The outcomes of 2D environment fetches at any of `coords`, widened by their fp32 error,
    /// each level's range scaled channel by channel into [`scale`.0, `scale`.1] (the offset
    /// stage's _SCALE; (1, 1) otherwise).
    pub(super) fn env_outcomes(
        &self,
        coords: &[[f64; 2]],
        spans: &LevelSpans,
        scale: ([f64; 4], [f64; 4]),
    ) -> Vec<Expect> {
        let err = self.precision.coordinate_relative_error;
        let mut s = [f64::INFINITY, f64::NEG_INFINITY];
        let mut t = [f64::INFINITY, f64::NEG_INFINITY];
        for c in coords {
            let e = err * c[0].abs().max(c[1].abs()).max(1.0);
            s = [s[0].min(c[0] - e), s[1].max(c[0] + e)];
            t = [t[0].min(c[1] - e), t[1].max(c[1] + e)];
        }
        let chain = self.env_chain();
        // Every factor is >= 0, so each end scales with its own end.
        let ranges: Vec<LevelRange> = chain[spans.env.clone()]
            .iter()
            .map(|tex| {
                let (lo, hi) = self.env_level_range(tex, s, t);
                LevelRange {
                    lo: std::array::from_fn(|c| lo[c] * scale.0[c]),
                    hi: std::array::from_fn(|c| hi[c] * scale.1[c]),
                    corner: false,
                }
            })
            .collect();
        let levels = &self.textures.levels;
        mip_outcomes(
            &ranges,
            *spans.env.start(),
            chain.len(),
            spans.env_lambda,
            levels.env_mip,
            self.precision.mipmap_bits,
        )
    }

    /// One level's colour range over the (s, t) box.
    fn env_level_range(&self, tex: &Texture2d, s: [f64; 2], t: [f64; 2]) -> ([f64; 4], [f64; 4]) {
        let wrap = self.textures.env_wrap;
        let filter = self.textures.env_filter;
        let slack = self
            .precision
            .fetch_slack(tex.format, filter, self.textures.levels.env_mip);
        if filter == Filter::Linear {
            let bits = self.precision.sub_texel_bits;
            if let Some(r) = sample::texture2d_linear_cell_range(tex, wrap, s, t, bits) {
                return widen_fetch(r, slack);
            }
        }
        widen_fetch(sample::texture2d_range(tex, wrap, filter, s, t), slack)
    }

    /// One face's colour range over a box of face coordinates: the bilinear bound when the box
    /// stays in one cell (LINEAR must then blend, so a NEAREST texel outside the blend fails),
    /// else every texel the box touches; and whether it reached a cube corner.
    fn cube_face_range(&self, cube: &CubeMap, (face, s, t): FaceBox) -> ([f64; 4], [f64; 4], bool) {
        let filter = self.textures.cube_filter;
        let slack = self.precision.fetch_slack(
            crate::texture::TexelFormat::Rgba8Unorm,
            filter,
            self.textures.levels.cube_mip,
        );
        if filter == Filter::Linear {
            let bits = self.precision.sub_texel_bits;
            if let Some(r) = sample::cube_linear_cell_range(cube, face, s, t, bits) {
                let (lo, hi) = widen_fetch(r, slack);
                return (lo, hi, false);
            }
        }
        let (lo, hi, corner) = sample::cube_range(cube, face, s, t, filter);
        let (lo, hi) = widen_fetch((lo, hi), slack);
        (lo, hi, corner)
    }

    /// The outcomes of cube fetches reaching `faces`: per level the hull over the faces.
    fn cube_outcomes(&self, faces: &[FaceBox], spans: &LevelSpans) -> Vec<Expect> {
        if faces.is_empty() {
            return vec![Expect::Any];
        }
        let chain = self.cube_chain();
        let ranges: Vec<LevelRange> = chain[spans.cube.clone()]
            .iter()
            .map(|cube| {
                let mut r = LevelRange {
                    lo: [f64::INFINITY; 4],
                    hi: [f64::NEG_INFINITY; 4],
                    corner: false,
                };
                for &face in faces {
                    let (lo, hi, corner) = self.cube_face_range(cube, face);
                    sample::include(&mut r.lo, &mut r.hi, lo, Some(hi));
                    r.corner |= corner;
                }
                r
            })
            .collect();
        mip_outcomes(
            &ranges,
            *spans.cube.start(),
            chain.len(),
            spans.cube_lambda,
            self.textures.levels.cube_mip,
            self.precision.mipmap_bits,
        )
    }

    /// The outcomes of cube fetches at any direction of the box `b`: every face whose region
    /// the box reaches, and on each the range of face coordinates over the box (sc/|ma| is
    /// linear-fractional, so its extremes over a box on the face's side are at corners).
    pub(super) fn cube_outcome_box(&self, b: interval::Iv3, spans: &LevelSpans) -> Vec<Expect> {
        if b.iter().all(|c| c.contains_zero())
            || b.iter().any(|c| !c.lo.is_finite() || !c.hi.is_finite())
        {
            return vec![Expect::Any];
        }
        let corners = interval::corners(b);
        let mut faces = Vec::new();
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
                    .map(|v| crate::texture::face_coords(face, *v))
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
            faces.push((face, s_range, t_range));
        }
        self.cube_outcomes(&faces, spans)
    }

    /// The outcomes of cube fetches at any of `directions`, or within `curvature` of |R| of
    /// their hull (`reflect_directions`): every face one of them may select, and on each face
    /// the range of face coordinates they cover (a relative change ε of R moves them by at
    /// most √3 ε < 2 ε).
    pub(super) fn cube_outcome(
        &self,
        directions: &[[f64; 3]],
        spans: &LevelSpans,
        curvature: f64,
    ) -> Vec<Expect> {
        let err = self.precision.coordinate_relative_error + 2.0 * curvature;
        let points = directions.iter().map(|r| r.map(interval::Iv::point));
        let candidates = super::lod::faces_of(points, err);
        let mut faces = Vec::new();
        for face in candidates {
            let mut s_range = [f64::INFINITY, f64::NEG_INFINITY];
            let mut t_range = [f64::INFINITY, f64::NEG_INFINITY];
            for r in directions {
                let (sc, tc, ma) = crate::texture::face_components(face, *r);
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
            faces.push((face, s_range, t_range));
        }
        self.cube_outcomes(&faces, spans)
    }
}

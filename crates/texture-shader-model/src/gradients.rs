//! `lod = "gradients"`: the derivatives a dependent lookup hands textureGrad, by the chain rule
//! through the program (the GLSL in glsl/include/reflect_program.glsl, glsl/offset.frag,
//! glsl/dot_texture_2d.frag): the interpolated inputs change by the quad's differences, which
//! lie on the triangle's planes at every pixel of the quad, helpers included; the fetched
//! stage-0 operand by its forward difference, the stage-0 texture one step of (s, t) further
//! on less the operand. No lookup's LOD depends on a neighbour's texture result.
//!
//! Everything is in intervals, so the verifier encloses the GPU's derivatives (below), and the
//! reference takes the midpoint of point inputs (`nominal_lod`).

use std::ops::RangeInclusive;

use super::bounds::attribute;
use super::interval::{dot, dot_self, hull3, sub3, Iv, Iv3, FP32};
use super::lod::{self, Quad};
use super::quad::{Each, LevelSpans};
use super::{stages, ModelFrame};
use crate::program::{ReflectForm, Technique};

/// d/dx (or d/dy) of the four interpolated sets (s, t, r, q) of stages 0..3.
pub type InputDerivatives = [[Iv; 4]; 4];

/// What the chain rule needs from the pixel itself: the stage-0 operand, the rows (s, t, r)
/// of stages 1..3 and, for the reflect stage, its N and E.
#[derive(Clone, Copy, Debug)]
pub struct PixelValues {
    pub operand: Iv3,
    pub rows: [Iv3; 3],
    pub dots: Iv3,
    pub eye: Iv3,
}

/// The program's state the chain rule reads: the technique, the reflect formulation and
/// OFFSET_TEXTURE_MATRIX_NV (a1, a2, a3, a4).
#[derive(Clone, Copy, Debug)]
pub struct Program {
    pub technique: Technique,
    pub form: ReflectForm,
    pub offset_matrix: [f32; 4],
}

/// The division form's dR for changes dn of N and de of E, in the GLSL's order
/// (texture_shader.glsl, `reflect_gradient`): dR = dk N + k dN - dE with
/// dk = 2 (dN.E + N.dE - k N.dN) / (N.N). Unbounded where N.N may be 0.
pub fn reflect_gradient(n: Iv3, e: Iv3, dn: Iv3, de: Iv3) -> Iv3 {
    let two = Iv::point(2.0);
    let nn = dot_self(n, FP32);
    let k = two.mul(dot(n, e, FP32), FP32).div(nn, FP32);
    let sum = dot(dn, e, FP32)
        .add(dot(n, de, FP32), FP32)
        .sub(k.mul(dot(n, dn, FP32), FP32), FP32);
    let dk = two.mul(sum, FP32).div(nn, FP32);
    std::array::from_fn(|i| {
        dk.mul(n[i], FP32)
            .add(k.mul(dn[i], FP32), FP32)
            .sub(de[i], FP32)
    })
}

fn xyz(d: [Iv; 4]) -> Iv3 {
    [d[0], d[1], d[2]]
}

/// The dependent lookup's derivative along one axis at a pixel: its coordinates' change for
/// the inputs' change `d` and the operand's change `d_operand`. `base` is d(s1, t1) or, for
/// the projective offset stage, d(s1/q1, t1/q1).
pub fn lookup_derivative(
    program: Program,
    d: &InputDerivatives,
    base: [Iv; 2],
    d_operand: Iv3,
    at: &PixelValues,
) -> Iv3 {
    let zero = Iv::point(0.0);
    // The rows' change times the operand plus the rows times the operand's change.
    let dot_change =
        |i: usize| dot(xyz(d[i]), at.operand, FP32).add(dot(at.rows[i - 1], d_operand, FP32), FP32);
    match program.technique {
        Technique::Reflect => {
            let dn = [1, 2, 3].map(dot_change);
            let de = [d[1][3], d[2][3], d[3][3]];
            // The guard's -E fallback (E = 0, or R not finite) is where N.N or E may vanish;
            // there any derivative is possible.
            if at.eye.iter().all(|c| c.contains_zero()) {
                return [Iv::EVERYTHING; 3];
            }
            let dr = reflect_gradient(at.dots, at.eye, dn, de);
            if program.form == ReflectForm::DivisionFree {
                let nn = dot_self(at.dots, FP32);
                return dr.map(|c| c.mul(nn, FP32));
            }
            dr
        }
        Technique::PerVertex => xyz(d[0]),
        Technique::Offset | Technique::OffsetScale => {
            // s' = s + a1 ds + a3 dt, t' = t + a2 ds + a4 dt (bounds::boxes_at's order).
            let a = program.offset_matrix.map(|v| Iv::point(f64::from(v)));
            let [ds, dt, _] = d_operand;
            let s = base[0].add(a[0].mul(ds, FP32).add(a[2].mul(dt, FP32), FP32), FP32);
            let t = base[1].add(a[1].mul(ds, FP32).add(a[3].mul(dt, FP32), FP32), FP32);
            [s, t, zero]
        }
        Technique::DotTexture2d => [dot_change(1), dot_change(2), zero],
    }
}

/// Widens a derivative by `relative` of its magnitude: the compiler may contract or reorder
/// the chain rule's sums (SPIR-V allows it without NoContraction).
pub fn widen(d: Iv3, relative: f64) -> Iv3 {
    d.map(|c| {
        let m = c.lo.abs().max(c.hi.abs());
        Iv {
            lo: c.lo - relative * m,
            hi: c.hi + relative * m,
        }
    })
}

/// One level of stage 0 and nothing else mip-mapped.
fn at_level(k: usize) -> LevelSpans {
    LevelSpans {
        stage0: k..=k,
        ..LevelSpans::base()
    }
}

impl ModelFrame<'_> {
    /// Each pixel's derivatives of the dependent lookup by the chain rule, from the quad's
    /// differences of the interpolated sets (per attribute choice, hulled) and the pixel's own
    /// boxes at each level stage 0 may read.
    pub(super) fn chain_rule_derivatives(
        &self,
        choices: &[Quad<[[f64; 4]; 4]>],
        stage0: RangeInclusive<usize>,
    ) -> (Quad<Iv3>, Quad<Iv3>) {
        let flat: Vec<Quad<[Iv; 16]>> = choices
            .iter()
            // Each interpolated value within 4 ULP, as `bounds::attribute` takes it.
            .map(|q| {
                q.each(|tc| std::array::from_fn(|k| Iv::point(tc[k / 4][k % 4]).round(4.0, FP32)))
            })
            .collect();
        let (dx, dy) = lod::quad_derivatives(&flat);
        let sets = |d: [Iv; 16]| -> InputDerivatives {
            std::array::from_fn(|i| std::array::from_fn(|c| d[4 * i + c]))
        };
        let base: Vec<Quad<[Iv; 2]>> = choices
            .iter()
            .map(|q| q.each(|tc| self.offset_base(tc)))
            .collect();
        let (base_dx, base_dy) = lod::quad_derivatives(&base);
        let axes = [(true, sets(dx), base_dx), (false, sets(dy), base_dy)];
        let [gx, gy] = axes.map(|(along_x, d, base)| {
            std::array::from_fn(|row| {
                std::array::from_fn(|col| {
                    let axis = Axis { along_x, d, base };
                    self.pixel_gradient(choices, (row, col), &axis, stage0.clone())
                })
            })
        });
        (gx, gy)
    }

    /// The chain rule at the quad pixel `at` along one axis, hulled over stage 0's levels.
    fn pixel_gradient(
        &self,
        choices: &[Quad<[[f64; 4]; 4]>],
        (row, col): (usize, usize),
        axis: &Axis,
        stage0: RangeInclusive<usize>,
    ) -> Iv3 {
        let p = &self.params;
        let program = Program {
            technique: p.technique,
            form: p.reflect_form,
            offset_matrix: p.offset_matrix,
        };
        let tcs: Vec<[[f64; 4]; 4]> = choices.iter().map(|q| q[row][col]).collect();
        let stepped = self.stepped(choices, (row, col), axis.along_x);
        let rows = [1, 2, 3].map(|i| attribute(&tcs, i, [0, 1, 2]));
        let point = [Iv::point(0.0); 3];
        let err = self.precision.coordinate_relative_error;
        stage0
            .map(|k| {
                let b = self.boxes_at(&tcs, &at_level(k));
                let operand = b.operand.unwrap_or(point);
                let d_operand = match (p.technique, self.boxes_at(&stepped, &at_level(k)).operand) {
                    (Technique::PerVertex, _) | (_, None) => point,
                    (_, Some(further)) => sub3(further, operand, FP32),
                };
                let values = PixelValues {
                    operand,
                    rows,
                    dots: b.dots.unwrap_or(point),
                    eye: b.eye.unwrap_or(point),
                };
                widen(
                    lookup_derivative(program, &axis.d, axis.base, d_operand, &values),
                    err,
                )
            })
            .reduce(hull3)
            .expect("stage 0 reads a level")
    }

    /// The evaluation points one step of stage 0's (s, t) further on, as the GLSL's
    /// st + dFdx(st) (or dFdy): each choice's own point moved by either row's difference
    /// (either column's for y), since dFdx may be fine or coarse.
    fn stepped(
        &self,
        choices: &[Quad<[[f64; 4]; 4]>],
        (row, col): (usize, usize),
        along_x: bool,
    ) -> Vec<[[f64; 4]; 4]> {
        let projective = self.params.projective.stage0;
        let st = |tc: &[[f64; 4]; 4]| stages::projected::<f64>(tc[0], projective);
        let diff = |a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]| {
            let (a, b) = (st(a), st(b));
            [a[0] - b[0], a[1] - b[1]]
        };
        let mut out = Vec::new();
        for q in choices {
            let own = q[row][col];
            let steps = if along_x {
                [diff(&q[0][1], &q[0][0]), diff(&q[1][1], &q[1][0])]
            } else {
                [diff(&q[1][0], &q[0][0]), diff(&q[1][1], &q[0][1])]
            };
            for step in steps {
                let s = st(&own);
                // A point whose (s/q, t/q) is the target, q kept.
                let w = if projective { own[0][3] } else { 1.0 };
                let mut tc = own;
                tc[0][0] = (s[0] + step[0]) * w;
                tc[0][1] = (s[1] + step[1]) * w;
                out.push(tc);
            }
        }
        out
    }

    /// The offset stage's base coordinates at one evaluation point: (s1, t1), or (s1/q1,
    /// t1/q1) for OFFSET_PROJECTIVE_TEXTURE_2D (OpFDiv's 2.5 ULP).
    fn offset_base(&self, tc: &[[f64; 4]; 4]) -> [Iv; 2] {
        let [s, t, _, q] = tc[1].map(|c| Iv::point(c).round(4.0, FP32));
        if self.params.projective.offset {
            [s.div(q, FP32), t.div(q, FP32)]
        } else {
            [s, t]
        }
    }
}

/// One axis of the chain rule: x or y, the inputs' change along it and the offset base's.
struct Axis {
    along_x: bool,
    d: InputDerivatives,
    base: [Iv; 2],
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point3(v: [f64; 3]) -> Iv3 {
        v.map(Iv::point)
    }

    fn reflect(n: [f64; 3], e: [f64; 3]) -> [f64; 3] {
        let nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
        let k = 2.0 * (n[0] * e[0] + n[1] * e[1] + n[2] * e[2]) / nn;
        std::array::from_fn(|i| k * n[i] - e[i])
    }

    /// The chain rule agrees with a central difference of R itself.
    #[test]
    fn reflect_gradient_is_the_derivative_of_r() {
        let (n, e) = ([0.3, -0.2, 0.9], [0.1, 0.4, 1.7]);
        let (dn, de) = ([0.01, 0.02, -0.03], [-0.02, 0.005, 0.01]);
        let h = 1e-5;
        let at = |t: f64| {
            reflect(
                std::array::from_fn(|i| n[i] + t * dn[i]),
                std::array::from_fn(|i| e[i] + t * de[i]),
            )
        };
        let (a, b) = (at(h), at(-h));
        let g = reflect_gradient(point3(n), point3(e), point3(dn), point3(de));
        for i in 0..3 {
            let numeric = (a[i] - b[i]) / (2.0 * h);
            let mid = 0.5 * (g[i].lo + g[i].hi);
            // The central difference's truncation h^2/6 |R'''| (about 2e-10 with |R'''| ~ 10
            // here) and its rounding 2^-52 |R| / h (about 2e-11): measured 6e-12 at most.
            assert!(
                (mid - numeric).abs() < 1e-9,
                "component {i}: {mid} vs {numeric}"
            );
            // fp32's bound on the chain rule's twenty-odd operations, each rounding by
            // u = 2^-24 on terms of order 2 (|n| |e| |dn|): an interval about 2 x 20 x 2 u =
            // 4.8e-6 wide; measured 1.1e-6 at most.
            let width = g[i].hi - g[i].lo;
            assert!(
                width < 5e-6,
                "a point's gradient is nearly a point: {width}"
            );
        }
    }

    #[test]
    fn a_vanishing_normal_leaves_the_gradient_unbounded() {
        let g = reflect_gradient(
            [Iv::new(-0.1, 0.1); 3],
            point3([0.0, 0.0, 1.0]),
            point3([0.1, 0.0, 0.0]),
            point3([0.0; 3]),
        );
        assert!(g
            .iter()
            .all(|c| c.lo == f64::NEG_INFINITY && c.hi == f64::INFINITY));
    }
}

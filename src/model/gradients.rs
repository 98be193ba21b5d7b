//! `lod = "gradients"`: the derivatives a dependent lookup hands textureGrad, by the chain rule
//! through the program from the derivatives of the interpolated inputs, with the fetched
//! stage-0 texel held fixed (the GLSL in glsl/include/reflect_program.glsl, glsl/offset.frag,
//! glsl/dot_texture_2d.frag). The inputs' derivatives are the quad's differences of the
//! interpolated sets, which lie on the triangle's planes at every pixel of the quad, helpers
//! included; no lookup's LOD depends on a neighbour's texture result.
//!
//! Everything is in intervals, so the verifier encloses the GPU's derivatives (`quad`), and the
//! reference takes the midpoint of point inputs (`nominal_lod`).

use super::interval::{dot, dot_self, Iv, Iv3, FP32};
use crate::program::{ReflectForm, Technique};

/// d/dx (or d/dy) of the four interpolated sets (s, t, r, q) of stages 0..3.
pub type InputDerivatives = [[Iv; 4]; 4];

/// What the chain rule needs from the pixel itself: the stage-0 operand and, for the reflect
/// stage, its N and E.
#[derive(Clone, Copy, Debug)]
pub struct PixelValues {
    pub operand: Iv3,
    pub dots: Iv3,
    pub eye: Iv3,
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
/// the inputs' change `d` (stage 0's (s, t) and the offset stage's base are the inputs' own).
/// `base` is d(s1, t1) or, for the projective offset stage, d(s1/q1, t1/q1).
pub fn lookup_derivative(
    technique: Technique,
    form: ReflectForm,
    d: &InputDerivatives,
    base: [Iv; 2],
    at: &PixelValues,
) -> Iv3 {
    let zero = Iv::point(0.0);
    match technique {
        Technique::Reflect => {
            let dn = [1, 2, 3].map(|i| dot(xyz(d[i]), at.operand, FP32));
            let de = [d[1][3], d[2][3], d[3][3]];
            // The guard's -E fallback (E = 0, or R not finite) is where N.N or E may vanish;
            // there any derivative is possible.
            if at.eye.iter().all(|c| c.contains_zero()) {
                return [Iv::EVERYTHING; 3];
            }
            let dr = reflect_gradient(at.dots, at.eye, dn, de);
            if form == ReflectForm::DivisionFree {
                let nn = dot_self(at.dots, FP32);
                return dr.map(|c| c.mul(nn, FP32));
            }
            dr
        }
        Technique::PerVertex => xyz(d[0]),
        Technique::Offset | Technique::OffsetScale => [base[0], base[1], zero],
        Technique::DotTexture2d => [
            dot(xyz(d[1]), at.operand, FP32),
            dot(xyz(d[2]), at.operand, FP32),
            zero,
        ],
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
            assert!(
                (mid - numeric).abs() < 1e-6,
                "component {i}: {mid} vs {numeric}"
            );
            assert!(
                g[i].hi - g[i].lo < 1e-6,
                "a point's gradient is nearly a point"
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

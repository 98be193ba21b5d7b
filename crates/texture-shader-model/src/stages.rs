//! The NV_texture_shader operations the scenes use, each as its own function. The arithmetic is
//! generic over the float type: `f32` follows the GLSL's order of operations (the reference
//! image and the probes' mirror), `f64` is the truth.

use num_traits::Float;

use crate::texture::NormalFormat;

/// The float types the stage arithmetic runs in.
pub trait Real: Float + From<f32> + Into<f64> + std::fmt::Debug {
    /// `v` rounded to this type.
    fn of(v: f64) -> Self;
}
impl Real for f32 {
    fn of(v: f64) -> Self {
        v as f32
    }
}
impl Real for f64 {
    fn of(v: f64) -> Self {
        v
    }
}

/// GLSL dot, left to right; the spec allows any summation order, which the tolerance covers.
pub fn dot<T: Real>(a: [T; 3], b: [T; 3]) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The dot-product operand of stage 0 (NV_texture_shader 3.8.13.1.14): EXPAND_NORMAL (2c - 1)
/// for an unsigned RGB8 map, z = sqrt(max(0, 1 - hi^2 - lo^2)) of the filtered (hi, lo) for
/// signed HILO16.
#[inline(always)]
pub fn decode_normal<T: Real>(format: NormalFormat, texel: [f64; 4]) -> [T; 3] {
    let c = [T::of(texel[0]), T::of(texel[1]), T::of(texel[2])];
    let one = T::one();
    let two = one + one;
    match format {
        NormalFormat::Rgb8 => [two * c[0] - one, two * c[1] - one, two * c[2] - one],
        NormalFormat::Hilo8 | NormalFormat::Hilo16 => {
            let (hi, lo) = (c[0], c[1]);
            [hi, lo, (one - hi * hi - lo * lo).max(T::zero()).sqrt()]
        }
        NormalFormat::Rgba16f => [c[0], c[1], c[2]],
    }
}

/// DOT_PRODUCT_NV (3.8.13.1.14): (s, t, r) of the stage . the operand.
pub fn dot_product<T: Real>(tc: [f64; 4], operand: [T; 3]) -> T {
    dot([T::of(tc[0]), T::of(tc[1]), T::of(tc[2])], operand)
}

/// DOT_PRODUCT_REFLECT_CUBE_MAP_NV (3.8.13.1.18): R = 2 (N.E)/(N.N) N - E.
#[inline(always)]
pub fn reflect_cube_dir<T: Real>(n: [T; 3], e: [T; 3]) -> [T; 3] {
    let two = T::one() + T::one();
    let k = two * dot(n, e) / dot(n, n);
    [k * n[0] - e[0], k * n[1] - e[1], k * n[2] - e[2]]
}

/// OFFSET_TEXTURE_2D_NV (3.8.13.1.8): (s', t') = (s, t) + A (ds, dt) with A = [a1 a3; a2 a4]
/// given column-major as (a1, a2, a3, a4); GLSL's mat2 * vec2 order.
pub fn offset_coords<T: Real>(st: [f64; 2], a: [f32; 4], dsdt: [T; 2]) -> [T; 2] {
    let a = a.map(<T as From<f32>>::from);
    let (s, t) = (T::of(st[0]), T::of(st[1]));
    [
        s + (a[0] * dsdt[0] + a[2] * dsdt[1]),
        t + (a[1] * dsdt[0] + a[3] * dsdt[1]),
    ]
}

/// A projective stage's (s/q, t/q) in the program's float type (NV_texture_shader 3.8.13.1.3,
/// the GLSL's `tc.xy / tc.w`); a non-projective stage reads (s, t) as they are.
pub fn projected<T: Real>(tc: [f64; 4], projective: bool) -> [f64; 2] {
    if projective {
        let q = T::of(tc[3]);
        [(T::of(tc[0]) / q).into(), (T::of(tc[1]) / q).into()]
    } else {
        [tc[0], tc[1]]
    }
}

/// OFFSET_TEXTURE_2D_SCALE_NV (3.8.13.1.9): the RGB factor clamp(bias + scale * mag, 0, 1)
/// (the clamp since the spec's 2007 revision, "to match the hardware").
pub fn offset_scale<T: Real>(mag: T, scale: f32, bias: f32) -> T {
    (<T as From<f32>>::from(bias) + <T as From<f32>>::from(scale) * mag)
        .max(T::zero())
        .min(T::one())
}

/// GLSL's reflect(I, N) = I - 2 dot(N, I) N of the incident -E about normalize(N).
fn reflect_normalize<T: Real>(n: [T; 3], e: [T; 3]) -> [T; 3] {
    let inv = T::one() / dot(n, n).sqrt();
    let nh = n.map(|c| c * inv);
    let i = e.map(|c| -c);
    let two = T::one() + T::one();
    let d = dot(nh, i);
    [0, 1, 2].map(|k| i[k] - two * d * nh[k])
}

/// (N.N) R = 2 N (N.E) - E (N.N), as `2.0 * n * dot(n, e) - e * dot(n, n)`.
fn reflect_division_free<T: Real>(n: [T; 3], e: [T; 3]) -> [T; 3] {
    let two = T::one() + T::one();
    let (ne, nn) = (dot(n, e), dot(n, n));
    [0, 1, 2].map(|k| two * n[k] * ne - e[k] * nn)
}

/// The division form with every operation rounded to fp16 (half's ops round each result).
fn reflect_fp16(n: [f32; 3], e: [f32; 3]) -> [f32; 3] {
    use half::f16;
    let n = n.map(f16::from_f32);
    let e = e.map(f16::from_f32);
    let dot16 = |a: [f16; 3], b: [f16; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let k = f16::from_f32(2.0) * dot16(n, e) / dot16(n, n);
    [0, 1, 2].map(|i| (k * n[i] - e[i]).to_f32())
}

/// R in the given formulation, then the defined behaviour of `defined_direction`.
#[inline(always)]
pub fn reflect_by_form<T: Real>(form: crate::program::ReflectForm, n: [T; 3], e: [T; 3]) -> [T; 3] {
    use crate::program::ReflectForm;
    let r = match form {
        ReflectForm::Division => reflect_cube_dir(n, e),
        ReflectForm::Normalize => reflect_normalize(n, e),
        ReflectForm::DivisionFree => reflect_division_free(n, e),
        ReflectForm::Fp16 => {
            let r = reflect_fp16(
                n.map(|c| c.to_f32().unwrap_or(f32::NAN)),
                e.map(|c| c.to_f32().unwrap_or(f32::NAN)),
            );
            r.map(<T as From<f32>>::from)
        }
    };
    defined_direction(r, e)
}

/// NV_texture_shader leaves N = 0 and E = 0 undefined; a direction that is not finite and
/// non-zero becomes -E, and if that is zero too, (0, 0, -1) (glsl/include/texture_shader.glsl).
#[inline(always)]
pub fn defined_direction<T: Real>(r: [T; 3], e: [T; 3]) -> [T; 3] {
    let bad = |v: &[T; 3]| v.iter().any(|c| !c.is_finite()) || v.iter().all(|c| *c == T::zero());
    let mut r = r;
    if bad(&r) {
        r = [-e[0], -e[1], -e[2]];
    }
    if bad(&r) {
        r = [T::zero(), T::zero(), -T::one()];
    }
    r
}

//! One fragment's inputs from the hard distributions, and the judgement of what the adversary
//! computed there against the model's answer (`fragment()`): every stage value inside its box,
//! the colour among the allowed ones; and how far into each box the adversary reached.

use glam::DVec3;
use texture_shader_model::interval::Iv3;
use texture_shader_model::program::Technique;
use texture_shader_model::stages::decode_normal;
use texture_shader_model::FragmentAnswer;

use super::fixtures::Scene;

/// Directions on cube edges and corners, where faces tie.
const TIES: [[f64; 3]; 8] = [
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, -1.0],
    [1.0, 1.0, 0.3],
    [0.3, -1.0, 1.0],
    [-1.0, 0.2, -1.0],
    [1.0, -1.0, -1.0],
    [0.0, 1.0, 1.0],
    [1.0, 0.0, 0.0],
];

fn log_uniform(rng: &mut fastrand::Rng, lo: f64, hi: f64) -> f64 {
    (lo.ln() + rng.f64() * (hi.ln() - lo.ln())).exp()
}

fn unit(rng: &mut fastrand::Rng) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.f64() * 2.0 - 1.0,
            rng.f64() * 2.0 - 1.0,
            rng.f64() * 2.0 - 1.0,
        );
        if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    }
}

/// A direction the lookup should land near: a tie, or at random.
fn target(rng: &mut fastrand::Rng) -> DVec3 {
    if rng.bool() {
        DVec3::from_array(TIES[rng.usize(0..TIES.len())])
    } else {
        unit(rng)
    }
}

/// Stage 0's (s, t): anywhere (wrapping), at a texel centre, or on a texel edge.
fn st(rng: &mut fastrand::Rng, size: u32) -> ([f64; 2], Option<(u32, u32)>) {
    let n = f64::from(size);
    match rng.u32(0..3) {
        0 => ([rng.f64() * 4.0 - 1.5, rng.f64() * 4.0 - 1.5], None),
        1 => {
            let (i, j) = (rng.u32(0..size), rng.u32(0..size));
            (
                [(f64::from(i) + 0.5) / n, (f64::from(j) + 0.5) / n],
                Some((i, j)),
            )
        }
        _ => (
            [
                f64::from(rng.u32(0..=size)) / n,
                (f64::from(rng.u32(0..size)) + 0.5) / n,
            ],
            None,
        ),
    }
}

/// The texel-matrix rows: a rotation times a scale, or nearly singular.
fn rows(rng: &mut fastrand::Rng) -> [DVec3; 3] {
    let scale = if rng.bool() {
        1.0
    } else {
        log_uniform(rng, 1e-4, 1e4)
    };
    let (a, b) = (unit(rng), unit(rng));
    let c = a.cross(b).normalize_or(DVec3::Z);
    let b = c.cross(a);
    let m = [a, b, c].map(|r| r * scale);
    if rng.u32(0..4) == 0 {
        // Nearly singular: the third row nearly the first.
        let eps = log_uniform(rng, 1e-7, 1e-2);
        [m[0], m[1], m[0] + m[2] * eps]
    } else {
        m
    }
}

/// One fragment's interpolated coordinates for the scene's program.
pub fn coordinates(rng: &mut fastrand::Rng, scene: &Scene) -> [[f64; 4]; 4] {
    let size = scene.stage0.width;
    let (st0, texel) = st(rng, size);
    let q0 = if scene.program.projective.stage0 {
        log_uniform(rng, 0.1, 10.0)
    } else {
        1.0
    };
    let tc0 = [st0[0] * q0, st0[1] * q0, 0.0, q0];
    match scene.program.technique {
        Technique::Reflect => {
            let m = rows(rng);
            // The operand where it is known exactly (NEAREST at a texel centre), else a guess:
            // E is made so that R lands near the target direction.
            let n = match texel {
                Some((i, j)) => {
                    let t = scene.stage0.texel(i, j);
                    DVec3::from_array(decode_normal::<f64>(scene.program.normal_format, t))
                }
                None => DVec3::Z,
            };
            let np = DVec3::new(m[0].dot(n), m[1].dot(n), m[2].dot(n));
            let e = match rng.u32(0..4) {
                0 | 1 if np.length_squared() > 0.0 => {
                    let u = target(rng);
                    2.0 * np * np.dot(u) / np.length_squared() - u
                }
                // Grazing: E nearly perpendicular to N'.
                2 if np.length_squared() > 0.0 => {
                    let t = np.any_orthonormal_vector();
                    t + np.normalize() * log_uniform(rng, 1e-6, 1e-1)
                }
                _ => unit(rng),
            } * log_uniform(rng, 1e-3, 1e3);
            [
                tc0,
                [m[0].x, m[0].y, m[0].z, e.x],
                [m[1].x, m[1].y, m[1].z, e.y],
                [m[2].x, m[2].y, m[2].z, e.z],
            ]
        }
        Technique::PerVertex => {
            let r = target(rng) * log_uniform(rng, 1e-3, 1e3);
            [[r.x, r.y, r.z, 1.0], [0.0; 4], [0.0; 4], [0.0; 4]]
        }
        Technique::Offset | Technique::OffsetScale => {
            let q1 = if scene.program.projective.offset {
                log_uniform(rng, 0.2, 5.0)
            } else {
                1.0
            };
            let base = [rng.f64() * 1.6 - 0.3, rng.f64() * 1.6 - 0.3];
            [
                tc0,
                [base[0] * q1, base[1] * q1, 0.0, q1],
                [0.0; 4],
                [0.0; 4],
            ]
        }
        Technique::DotTexture2d => {
            let row = |rng: &mut fastrand::Rng| {
                [rng.f64() - 0.5, rng.f64() - 0.5, rng.f64() * 1.2 - 0.1, 0.0]
            };
            [tc0, row(rng), row(rng), [0.0; 4]]
        }
    }
}

/// How far into a box side a value lies: |v - truth| / (the box's end on v's side - truth);
/// above 1 outside.
pub fn reach(v: f64, truth: f64, b: texture_shader_model::interval::Iv) -> f64 {
    let err = (v - truth).abs();
    if err == 0.0 {
        return 0.0;
    }
    let allowed = if v >= truth {
        b.hi - truth
    } else {
        truth - b.lo
    };
    if allowed <= 0.0 {
        f64::INFINITY
    } else {
        err / allowed
    }
}

/// Stage names in `Reach` order.
pub const STAGES: [&str; 5] = ["operand", "dots", "eye", "lookup", "colour"];

/// The largest reach per stage (colour: 1 where a colour was accepted only outside the
/// exact one's ±1, else 0).
#[derive(Clone, Copy, Debug, Default)]
pub struct Reach(pub [f64; 5]);

impl Reach {
    pub fn max(self, o: Reach) -> Reach {
        Reach(std::array::from_fn(|k| self.0[k].max(o.0[k])))
    }
}

fn box_reach(
    b: Option<Iv3>,
    v: [f32; 3],
    truth: [f64; 3],
    out: &mut f64,
    what: &str,
) -> Result<(), String> {
    let Some(b) = b else { return Ok(()) };
    for k in 0..3 {
        let v = f64::from(v[k]);
        if !(v >= b[k].lo && v <= b[k].hi) {
            return Err(format!(
                "{what}[{k}] = {v:e} outside [{:e}, {:e}] (truth {:e})",
                b[k].lo, b[k].hi, truth[k]
            ));
        }
        if b[k].lo.is_finite() && b[k].hi.is_finite() {
            *out = out.max(reach(v, truth[k], b[k]));
        }
    }
    Ok(())
}

/// The adversary's values against the model's answer: `Err` names the first stage outside.
pub fn judge(
    answer: &FragmentAnswer,
    inv: &spec_adversary::Invocation,
    rgba: [u8; 4],
    technique: Technique,
) -> Result<Reach, String> {
    let s = &answer.stages;
    let x = &answer.exact;
    let mut r = Reach::default();
    box_reach(s.operand, inv.operand, x.n, &mut r.0[0], "operand")?;
    box_reach(s.dots, inv.dots, x.n_prime, &mut r.0[1], "dots")?;
    box_reach(s.eye, inv.eye, x.e, &mut r.0[2], "eye")?;
    let truth = if technique.uses_cube() {
        x.r
    } else {
        [x.st_prime[0], x.st_prime[1], 0.0]
    };
    box_reach(s.lookup, inv.coords, truth, &mut r.0[3], "lookup")?;
    if !answer.accepts(rgba) {
        return Err(format!(
            "colour {rgba:?} not allowed (exact {:?}, allowed {:?})",
            answer.exact_rgba8(),
            answer.allowed
        ));
    }
    Ok(r)
}

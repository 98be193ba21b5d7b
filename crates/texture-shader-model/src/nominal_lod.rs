//! The level each lookup of a mip-mapped scene reads in the reference image: the LOD as
//! llvmpipe takes it. The derivatives are the quad's coarse ones (the top-left pixel's row and
//! column differences), ρ² the larger squared length in texels, and λ = ½ log2 ρ² with gallivm's
//! piecewise-linear log2 (`lp_build_fast_log2`: exponent + mantissa - 1, exact at powers of
//! two, up to 0.086 low between them). Taken so, the reference matches lavapipe's smooth
//! lookups to a step or two (per-vertex on the sphere: 2 pixels off by more than one step,
//! against 637 with the exact log2). The verifier does not trust this choice: it accepts every
//! λ the spec allows (`quad`, `lod`).

use super::interval::Iv;
use super::raster::interpolate;
use super::shade::{levels_of, present, shade, Params, SampleChoice, StageValues};
use super::stages::{self, Real};
use super::{gradients, lod, ModelFrame};
use crate::program::{LodMode, Technique};

/// Fine derivatives at the pixel (row, col) of the quad: the shader's dFdx and dFdy on
/// llvmpipe (the `lod = "gradients"` inputs' derivatives match its images best so: 4 to 14 %
/// fewer candidate-accepted pixels than coarse ones on the gradients cases).
fn fine<const N: usize>(q: &lod::Quad<[f64; N]>, row: usize, col: usize) -> ([f64; N], [f64; N]) {
    (
        std::array::from_fn(|k| q[row][1][k] - q[row][0][k]),
        std::array::from_fn(|k| q[1][col][k] - q[0][col][k]),
    )
}

/// The quad's values' coarse derivatives: (d/dx, d/dy) from the top-left pixel.
fn coarse<const N: usize>(q: &lod::Quad<[f64; N]>) -> ([f64; N], [f64; N]) {
    (
        std::array::from_fn(|k| q[0][1][k] - q[0][0][k]),
        std::array::from_fn(|k| q[1][0][k] - q[0][0][k]),
    )
}

/// λ from texel-space derivatives (mux, mvx) and (muy, mvy): ½ fast_log2 of the larger squared
/// length.
fn lambda(mx: [f64; 2], my: [f64; 2]) -> f64 {
    let rho2 = (mx[0] * mx[0] + mx[1] * mx[1]).max(my[0] * my[0] + my[1] * my[1]);
    if rho2.is_nan() || rho2 <= 0.0 {
        // No footprint: the base level.
        return 0.0;
    }
    if rho2.is_infinite() {
        // An unbounded one: the last level (d' is clamped).
        return f64::INFINITY;
    }
    let exponent = rho2.log2().floor();
    0.5 * (exponent + rho2 / exponent.exp2() - 1.0)
}

/// The spec's λ without its approximations: log2 of the larger exact length ρ ("Scale Factor
/// Operation", ρx = √(mux² + mvx²)), the ideal the LOD probes' error is measured from.
fn ideal_lambda(mx: [f64; 2], my: [f64; 2]) -> f64 {
    mx[0].hypot(mx[1]).max(my[0].hypot(my[1])).log2()
}

fn lambda_2d(st: &lod::Quad<[f64; 2]>, width: u32, height: u32) -> f64 {
    let (dx, dy) = coarse(st);
    let (w, h) = (f64::from(width), f64::from(height));
    lambda([dx[0] * w, dx[1] * h], [dy[0] * w, dy[1] * h])
}

/// The cube's λ at the pixel whose direction is `r`: its face's derivative transformation
/// ("Cube Map Derivative Transformation") of dR.
fn lambda_cube(d: ([f64; 3], [f64; 3]), r: [f64; 3], size: u32) -> f64 {
    lambda_cube_by(d, r, size, lambda)
}

/// `lambda_cube` with λ from the face's texel-space derivatives by `lambda`.
fn lambda_cube_by(
    (dx, dy): ([f64; 3], [f64; 3]),
    r: [f64; 3],
    size: u32,
    lambda: fn([f64; 2], [f64; 2]) -> f64,
) -> f64 {
    let face = crate::texture::select_face(r);
    let (sc, tc, rc) = crate::texture::face_components(face, r);
    let signed = |d: [f64; 3]| {
        let (ds, dt, _) = crate::texture::face_components(face, d);
        // face_components gives |ma|; the derivative of rc keeps the sign of the face's axis.
        let drc = if face % 2 == 0 {
            d[face / 2]
        } else {
            -d[face / 2]
        };
        (ds, dt, drc)
    };
    let n = f64::from(size);
    let m = |d: [f64; 3]| {
        let (ds, dt, drc) = signed(d);
        let k = 0.5 * n / (rc * rc);
        [k * (rc * ds - sc * drc), k * (rc * dt - tc * drc)]
    };
    lambda(m(dx), m(dy))
}

impl ModelFrame<'_> {
    /// The program at (x, y) for the fragment on `triangle`, each lookup at the level its
    /// quad gives it: every stage value.
    pub(super) fn shade_with_lod<T: Real>(
        &self,
        params: &Params,
        triangle: usize,
        x: u32,
        y: u32,
    ) -> StageValues {
        let tri = &self.raster.triangles[triangle];
        let quad = lod::quad_of(x, y).map(|row| {
            row.map(|(qx, qy)| {
                tri.fragment_at(triangle, f64::from(qx) + 0.5, f64::from(qy) + 0.5)
                    .map(|g| interpolate(self.vertices, tri, g.bary))
            })
        });
        let own = quad[(y & 1) as usize][(x & 1) as usize].expect("the pixel's own fragment");
        let full = match quad {
            [[Some(a), Some(b)], [Some(c), Some(d)]] => Some([[a, b], [c, d]]),
            _ => None,
        };
        let mut choice =
            full.map_or_else(SampleChoice::default, |q| self.quad_levels::<T>(params, &q));
        if params.lod == LodMode::Gradients {
            if let Some(q) = full {
                self.chain_rule_level::<T>(
                    params,
                    &q,
                    &own,
                    ((y & 1) as usize, (x & 1) as usize),
                    &mut choice,
                );
            }
            return shade::<T>(params, &self.textures, &own, &choice);
        }
        if !(params.technique.uses_cube() && self.textures.levels.cube.len() > 1) {
            return shade::<T>(params, &self.textures, &own, &choice);
        }
        // The cube's transformation is taken on the pixel's own face; a helper without a value
        // (w = 0 there) repeats the pixel's own R.
        let r = quad.map(|row| {
            row.map(|tc| tc.map(|tc| shade::<T>(params, &self.textures, &tc, &choice).r))
        });
        let own_r = r[(y & 1) as usize][(x & 1) as usize].expect("the pixel's own fragment");
        let q = r.map(|row| row.map(|v| v.unwrap_or(own_r)));
        choice.dependent_level = lambda_cube(coarse(&q), own_r, self.textures.levels.cube[0].size);
        shade::<T>(params, &self.textures, &own, &choice)
    }

    /// `lod = "gradients"`: the dependent lookup's level from the chain rule (`gradients`) at
    /// the pixel's own values, the inputs' derivatives the quad's fine ones.
    fn chain_rule_level<T: Real>(
        &self,
        params: &Params,
        quad: &lod::Quad<[[f64; 4]; 4]>,
        own: &[[f64; 4]; 4],
        (row, col): (usize, usize),
        choice: &mut SampleChoice,
    ) {
        let levels = &self.textures.levels;
        let (cube, env) = (levels.cube.len() > 1, levels.env.len() > 1);
        if !(cube && params.technique.uses_cube() || env && !params.technique.uses_cube()) {
            return;
        }
        let v = shade::<T>(params, &self.textures, own, choice);
        let points = |a: [f64; 3]| a.map(Iv::point);
        let values = gradients::PixelValues {
            operand: points(v.n),
            rows: [1, 2, 3].map(|i| points([own[i][0], own[i][1], own[i][2]])),
            dots: points(v.n_prime),
            eye: points(v.e),
        };
        let program = gradients::Program {
            technique: params.technique,
            form: params.reflect_form,
            offset_matrix: params.offset_matrix,
        };
        // The operand one fine step of stage 0's (s, t) further on, less the operand.
        let projective = params.projective.stage0;
        let st = quad.map(|row| row.map(|tc| stages::projected::<f64>(tc[0], projective)));
        let (st_dx, st_dy) = fine(&st, row, col);
        let operand_change = |step: [f64; 2]| {
            let mut tc = *own;
            let w = if projective { own[0][3] } else { 1.0 };
            let s = st[row][col];
            tc[0][0] = (s[0] + step[0]) * w;
            tc[0][1] = (s[1] + step[1]) * w;
            let further = shade::<T>(params, &self.textures, &tc, choice).n;
            std::array::from_fn(|k| Iv::point(further[k] - v.n[k]))
        };
        let flat =
            quad.map(|row| row.map(|tc| std::array::from_fn::<f64, 16, _>(|k| tc[k / 4][k % 4])));
        let base =
            quad.map(|row| row.map(|tc| stages::projected::<f64>(tc[1], params.projective.offset)));
        let (dbase_x, dbase_y) = fine(&base, row, col);
        let along = |d: [f64; 16], db: [f64; 2], step: [f64; 2]| {
            let sets: gradients::InputDerivatives =
                std::array::from_fn(|i| std::array::from_fn(|c| Iv::point(d[4 * i + c])));
            let g = gradients::lookup_derivative(
                program,
                &sets,
                db.map(Iv::point),
                operand_change(step),
                &values,
            );
            g.map(|c| 0.5 * (c.lo + c.hi))
        };
        let (dx, dy) = fine(&flat, row, col);
        let (gx, gy) = (along(dx, dbase_x, st_dx), along(dy, dbase_y, st_dy));
        choice.dependent_level = if params.technique.uses_cube() {
            lambda_cube((gx, gy), v.r, levels.cube[0].size)
        } else {
            let (w, h) = (
                f64::from(levels.env[0].width),
                f64::from(levels.env[0].height),
            );
            lambda([gx[0] * w, gx[1] * h], [gy[0] * w, gy[1] * h])
        };
    }

    /// The levels of a quad's lookups: stage 0's from (s, t), the 2D environment's from
    /// (s', t') with stage 0 at its level (the cube's is per pixel, `shade_with_lod`).
    fn quad_levels<T: Real>(
        &self,
        params: &Params,
        quad: &lod::Quad<[[f64; 4]; 4]>,
    ) -> SampleChoice {
        let levels = &self.textures.levels;
        let mut choice = SampleChoice::default();
        if params.technique != Technique::PerVertex {
            let chain = levels_of(present(self.textures.stage0, "stage-0"), levels.stage0);
            let st = quad
                .map(|row| row.map(|tc| stages::projected::<f64>(tc[0], params.projective.stage0)));
            choice.stage0_level = lambda_2d(&st, chain[0].width, chain[0].height);
        }
        if !params.technique.uses_cube() && levels.env.len() > 1 {
            let st = quad
                .map(|row| row.map(|tc| shade::<T>(params, &self.textures, &tc, &choice).st_prime));
            choice.dependent_level = lambda_2d(&st, levels.env[0].width, levels.env[0].height);
        }
        choice
    }
}

impl ModelFrame<'_> {
    /// The ideal λ of stage 0's lookup and of the dependent lookup at (x, y) on `triangle`:
    /// the exact program in f64, fine derivatives at the pixel, exact lengths and log2
    /// (`ideal_lambda`), the quad's four pixels reading stage 0 at the pixel's own ideal
    /// level. `None` where a quad pixel has no value (w = 0 there) or a lookup has one level.
    pub(super) fn ideal_lambdas(&self, triangle: usize, x: u32, y: u32) -> [Option<f64>; 2] {
        let tri = &self.raster.triangles[triangle];
        let quad = lod::quad_of(x, y).map(|row| {
            row.map(|(qx, qy)| {
                tri.fragment_at(triangle, f64::from(qx) + 0.5, f64::from(qy) + 0.5)
                    .map(|g| interpolate(self.vertices, tri, g.bary))
            })
        });
        let [[Some(a), Some(b)], [Some(c), Some(d)]] = quad else {
            return [None, None];
        };
        let quad = [[a, b], [c, d]];
        let (row, col) = ((y & 1) as usize, (x & 1) as usize);
        let params = self.params.truth();
        let levels = &self.textures.levels;
        let mut choice = SampleChoice::default();
        let mut out = [None, None];
        if params.technique != Technique::PerVertex && levels.stage0.len() > 1 {
            let chain = &levels.stage0[0];
            let st = quad
                .map(|row| row.map(|tc| stages::projected::<f64>(tc[0], params.projective.stage0)));
            let (dx, dy) = fine(&st, row, col);
            let (w, h) = (f64::from(chain.width), f64::from(chain.height));
            let l = ideal_lambda([dx[0] * w, dx[1] * h], [dy[0] * w, dy[1] * h]);
            choice.stage0_level = l;
            out[0] = Some(l);
        }
        let shaded =
            quad.map(|row| row.map(|tc| shade::<f64>(&params, &self.textures, &tc, &choice)));
        let own = &shaded[row][col];
        if params.technique.uses_cube() && levels.cube.len() > 1 {
            let r = shaded.each_ref().map(|row| row.each_ref().map(|v| v.r));
            out[1] = Some(lambda_cube_by(
                fine(&r, row, col),
                own.r,
                levels.cube[0].size,
                ideal_lambda,
            ));
        } else if !params.technique.uses_cube() && levels.env.len() > 1 {
            let st = shaded
                .each_ref()
                .map(|row| row.each_ref().map(|v| v.st_prime));
            let (dx, dy) = fine(&st, row, col);
            let (w, h) = (
                f64::from(levels.env[0].width),
                f64::from(levels.env[0].height),
            );
            out[1] = Some(ideal_lambda([dx[0] * w, dx[1] * h], [dy[0] * w, dy[1] * h]));
        }
        out
    }
}

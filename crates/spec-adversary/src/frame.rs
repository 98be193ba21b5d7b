//! A frame drawn as the GPU path draws it: every triangle's 2 x 2 quads with their helper
//! invocations, stage 0's lookup at the λ of its quad, the dependent lookup at the λ of R's
//! (or with the program's explicit gradients), the depth test, and what the probe attachments
//! and the colour attachment receive.

use model::freedoms::FreedomId as Row;
use model::program::{LodMode, ReflectForm, Technique};
use model::{levels_of, Vertex};

use crate::arith::Arith;
use crate::choice::{mix, Chooser, Hits, Seed};
use crate::cube::TieRule;
use crate::lod::{derivatives, lambda_2d, lambda_cube, LodRule, Quad};
use crate::program::{stage0_coords, Draw, Invocation};
use crate::raster::{interpolate, set_up, RasterRule, Triangle};

/// What a frame's draw reads besides the program and its textures.
#[derive(Clone, Copy)]
pub struct Geometry<'a> {
    /// The vertices the fragment stages read.
    pub vertices: &'a [Vertex],
    /// Three indices a triangle.
    pub indices: &'a [u32],
    /// The framebuffer size.
    pub size: (u32, u32),
    /// Whether back faces are culled.
    pub cull_back: bool,
    /// The colour of pixels no fragment covers.
    pub clear: [f32; 4],
}

/// What the draw wrote: the colour attachment and the four probes (operand with stage 0's λ,
/// dots, eye, lookup with the dependent λ), as glsl/include/stage_inputs.glsl lays them out.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The framebuffer width.
    pub width: u32,
    /// The framebuffer height.
    pub height: u32,
    /// RGBA8, row by row.
    pub rgba: Vec<u8>,
    /// RGBA32F per pixel, for each of the four probes.
    pub probes: [Vec<[f32; 4]>; 4],
    /// How often each row's choice moved a value.
    pub hits: Hits,
}

/// The float -> UNORM8 conversion: one of the two nearest codes; an exact code exactly.
pub(crate) fn unorm8(ch: &mut Chooser, v: f32) -> u8 {
    let x = f64::from(v.clamp(0.0, 1.0)) * 255.0;
    let (lo, hi) = (x.floor(), x.ceil());
    if lo == hi {
        return lo as u8;
    }
    let nearest = x.round();
    let other = if nearest == lo { hi } else { lo };
    (if ch.pick(Row::OutputConversion, 2) == 1 {
        other
    } else {
        nearest
    }) as u8
}

/// One step of the program at one invocation of a quad, at (row, column).
type Step<'s> = dyn FnMut(&mut Arith, &mut Invocation, (usize, usize)) + 's;

/// The adversary's draws of one seed.
pub struct Adversary {
    /// The seed.
    pub seed: Seed,
    /// The cube tie rule, fixed for the seed.
    pub tie: TieRule,
    /// Derivatives and the scale factor.
    pub lod: LodRule,
    /// Snapping and edge ownership.
    pub raster: RasterRule,
    /// The rows whose choices it takes, by `FreedomId` bit; the others stay nominal.
    pub rows: u64,
}

impl Adversary {
    /// The implementation a seed describes.
    pub fn new(seed: Seed) -> Self {
        Self::with_rows(seed, u64::MAX)
    }

    /// The same taking only the choices of `rows` (by `FreedomId` bit), the rest nominal: a
    /// test that each row's choice moves a result.
    pub fn with_rows(seed: Seed, rows: u64) -> Self {
        Self {
            seed,
            tie: TieRule::of(seed, rows),
            lod: LodRule::of(seed, rows),
            raster: RasterRule::of(seed, rows),
            rows,
        }
    }

    /// The draw-wide rules that are not the nominal ones, one hit each.
    pub fn draw_hits(&self) -> Hits {
        let mut h = Hits::default();
        let mut hit = |row: Row, taken: bool| h.0[row as usize] += u64::from(taken);
        hit(Row::CubeFace, self.tie != TieRule::RECOMMENDED);
        hit(Row::Derivatives, !self.lod.fine);
        hit(Row::ScaleFactor, self.lod.scale != 0);
        hit(Row::Snapping, !self.raster.round || self.raster.ties != 0);
        hit(Row::Interpolation, !self.raster.snapped_planes);
        h
    }

    /// Draws `geometry` with `draw`'s program.
    pub fn draw(&self, draw: &Draw, geometry: &Geometry) -> Frame {
        let (w, h) = geometry.size;
        let n = (w * h) as usize;
        let mut frame = Frame {
            width: w,
            height: h,
            rgba: geometry
                .clear
                .iter()
                .map(|&c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
                .collect::<Vec<_>>()
                .repeat(n),
            probes: std::array::from_fn(|_| vec![[0.0; 4]; n]),
            hits: self.draw_hits(),
        };
        let mut depth = vec![1.0f32; n];
        let triangles = set_up(
            (self.seed, self.rows),
            self.raster,
            geometry.vertices,
            geometry.indices,
            geometry.size,
            (draw.limits.sub_pixel_bits, geometry.cull_back),
        );
        for (t, tri) in triangles.iter().enumerate() {
            let Some((lo, hi)) = tri.pixel_box(geometry.size) else {
                continue;
            };
            for y0 in (lo[1] & !1..=hi[1]).step_by(2) {
                for x0 in (lo[0] & !1..=hi[0]).step_by(2) {
                    self.quad(draw, geometry, (t, tri), (x0, y0), &mut frame, &mut depth);
                }
            }
        }
        frame
    }

    /// One quad of one triangle: its four invocations if any pixel is covered, and the
    /// covered ones that pass the depth test written.
    fn quad(
        &self,
        draw: &Draw,
        geometry: &Geometry,
        (t, tri): (usize, &Triangle),
        (x0, y0): (u32, u32),
        frame: &mut Frame,
        depth: &mut [f32],
    ) {
        let (w, h) = geometry.size;
        let covered: Quad<bool> = std::array::from_fn(|r| {
            std::array::from_fn(|c| {
                let (x, y) = (x0 + c as u32, y0 + r as u32);
                x < w && y < h && tri.covers(self.raster, x, y)
            })
        });
        if !covered.iter().flatten().any(|&c| c) {
            return;
        }
        let mut choosers: Quad<Chooser> = std::array::from_fn(|r| {
            std::array::from_fn(|c| {
                let (x, y) = (u64::from(x0) + c as u64, u64::from(y0) + r as u64);
                Chooser::new(self.seed, mix(x ^ (y << 20) ^ ((t as u64) << 40)))
                    .with_rows(self.rows)
            })
        });
        let mut depths = [[0.0f32; 2]; 2];
        let mut invs: Quad<Invocation> = Default::default();
        for r in 0..2 {
            for c in 0..2 {
                let a = &mut Arith {
                    ch: &mut choosers[r][c],
                };
                let (weights, z) = tri.weights(a, x0 + c as u32, y0 + r as u32);
                depths[r][c] = z;
                invs[r][c].tc = interpolate(a, geometry.vertices, tri, weights);
            }
        }
        self.shade_quad(draw, &mut choosers, &mut invs);
        for r in 0..2 {
            for c in 0..2 {
                let (x, y) = (x0 + c as u32, y0 + r as u32);
                if !covered[r][c] {
                    continue;
                }
                let at = (y * w + x) as usize;
                // LESS: an equal depth keeps the earlier fragment, and NaN never passes.
                if depths[r][c].is_nan() || depths[r][c] >= depth[at] {
                    continue;
                }
                depth[at] = depths[r][c];
                let inv = &invs[r][c];
                let ch = &mut choosers[r][c];
                let rgba: [u8; 4] = std::array::from_fn(|k| unorm8(ch, inv.colour[k]));
                frame.rgba[at * 4..at * 4 + 4].copy_from_slice(&rgba);
                let [o, d, e, l] = [
                    [inv.operand[0], inv.operand[1], inv.operand[2], inv.lambda0],
                    [inv.dots[0], inv.dots[1], inv.dots[2], 0.0],
                    [inv.eye[0], inv.eye[1], inv.eye[2], 0.0],
                    [inv.coords[0], inv.coords[1], inv.coords[2], inv.lambda_dep],
                ];
                frame.probes[0][at] = o;
                frame.probes[1][at] = d;
                frame.probes[2][at] = e;
                frame.probes[3][at] = l;
            }
        }
        for ch in choosers.iter().flatten() {
            frame.hits.add(&ch.hits);
        }
    }

    /// The program over a quad whose coordinates are interpolated: stage 0 at its quad's λ,
    /// the dependent stages, and the dependent lookup at its λ or explicit gradients.
    pub fn shade_quad(
        &self,
        draw: &Draw,
        choosers: &mut Quad<Chooser>,
        invs: &mut Quad<Invocation>,
    ) {
        let p = draw.program;
        let each = |choosers: &mut Quad<Chooser>, invs: &mut Quad<Invocation>, f: &mut Step| {
            for r in 0..2 {
                for c in 0..2 {
                    f(
                        &mut Arith {
                            ch: &mut choosers[r][c],
                        },
                        &mut invs[r][c],
                        (r, c),
                    );
                }
            }
        };
        let reads_stage0 = p.technique != Technique::PerVertex;
        each(choosers, invs, &mut |a, inv, _| {
            inv.st0 = stage0_coords(a, inv.tc[0], p.projective.stage0);
        });
        let st0: Quad<[f32; 2]> = invs.map(|row| row.map(|i| i.st0));
        if reads_stage0 {
            let tex = draw.textures.stage0.expect("a stage-0 texture");
            each(choosers, invs, &mut |a, inv, at| {
                let (dx, dy) = derivatives(a, self.lod, &st0, at);
                let l = lambda_2d(
                    a,
                    self.lod,
                    dx,
                    dy,
                    (tex.width, tex.height),
                    draw.limits.mipmap_bits,
                );
                inv.lambda0 = l as f32;
                inv.texel = draw.stage0_fetch(a, inv.st0, l);
                inv.operand = draw.operand(a, inv.texel);
            });
        }
        each(choosers, invs, &mut |a, inv, _| draw.dependent(a, inv));
        let coords: Quad<[f32; 3]> = invs.map(|row| row.map(|i| i.coords));
        let tcs: Quad<[[f32; 4]; 4]> = invs.map(|row| row.map(|i| i.tc));
        let snapshot = *invs;
        each(choosers, invs, &mut |a, inv, at| {
            let mag_d = f64::from(inv.lambda0);
            let d = if p.lod == LodMode::Gradients && p.technique != Technique::PerVertex {
                inv.lambda_dep = 0.0;
                self.gradient_lambda(a, draw, &snapshot, &tcs, &st0, at)
            } else {
                let l = self.implicit_lambda(a, draw, &coords, at);
                inv.lambda_dep = l as f32;
                l
            };
            draw.lookup(a, inv, d, mag_d);
        });
    }

    /// The dependent lookup's implicit λ at `at` from the quad's coordinates.
    fn implicit_lambda(
        &self,
        a: &mut Arith,
        draw: &Draw,
        coords: &Quad<[f32; 3]>,
        at: (usize, usize),
    ) -> f64 {
        let t = draw.textures;
        let bits = draw.limits.mipmap_bits;
        if draw.program.technique.uses_cube() {
            let (dx, dy) = derivatives(a, self.lod, coords, at);
            // The transformation at the pixel's own R; a CTS-tolerance seed may take a
            // neighbour's (the CTS's union over the neighbours).
            let own = coords[at.0][at.1];
            let where_ = if a.ch.relaxed(Row::CubeLod) {
                let k = a.ch.pick(Row::CubeLod, 4);
                coords[k / 2][k % 2]
            } else {
                own
            };
            let size = levels_of(t.cube.expect("a cube"), t.levels.cube)[0].size;
            lambda_cube(a, self.lod, self.tie, dx, dy, where_, size, bits)
        } else {
            let st: Quad<[f32; 2]> = coords.map(|row| row.map(|c| [c[0], c[1]]));
            let (dx, dy) = derivatives(a, self.lod, &st, at);
            let env = t.env.expect("an environment map");
            lambda_2d(a, self.lod, dx, dy, (env.width, env.height), bits)
        }
    }

    /// `lod = "gradients"`: the program's own chain-rule derivatives of the dependent
    /// coordinates at `at`, and the λ textureGrad takes from them.
    fn gradient_lambda(
        &self,
        a: &mut Arith,
        draw: &Draw,
        quad: &Quad<Invocation>,
        tcs: &Quad<[[f32; 4]; 4]>,
        st0: &Quad<[f32; 2]>,
        at: (usize, usize),
    ) -> f64 {
        let inv = &quad[at.0][at.1];
        let p = draw.program;
        let bits = draw.limits.mipmap_bits;
        let t = draw.textures;
        let (st_dx, st_dy) = derivatives(a, self.lod, st0, at);
        let stage0 = t.stage0.expect("a stage-0 texture");
        // The stage-0 texture one step further on, at the λ of the explicit (st_dx, st_dy).
        let further = |a: &mut Arith, step: [f32; 2]| {
            let l = lambda_2d(
                a,
                self.lod,
                st_dx,
                st_dy,
                (stage0.width, stage0.height),
                bits,
            );
            let st = [a.add(inv.st0[0], step[0]), a.add(inv.st0[1], step[1])];
            draw.stage0_fetch(a, st, l)
        };
        let flat: Quad<[f32; 16]> =
            tcs.map(|row| row.map(|tc| std::array::from_fn(|k| tc[k / 4][k % 4])));
        let (dtx, dty) = derivatives(a, self.lod, &flat, at);
        let set = |d: &[f32; 16], i: usize| [d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]];
        match p.technique {
            Technique::Reflect => {
                let tx = further(a, st_dx);
                let ty = further(a, st_dy);
                let nx = draw.operand(a, tx);
                let ny = draw.operand(a, ty);
                let dn_x: [f32; 3] = std::array::from_fn(|k| a.sub(nx[k], inv.operand[k]));
                let dn_y: [f32; 3] = std::array::from_fn(|k| a.sub(ny[k], inv.operand[k]));
                let gx = r_gradient(
                    a,
                    inv,
                    dn_x,
                    [set(&dtx, 1), set(&dtx, 2), set(&dtx, 3)],
                    p.reflect_form,
                );
                let gy = r_gradient(
                    a,
                    inv,
                    dn_y,
                    [set(&dty, 1), set(&dty, 2), set(&dty, 3)],
                    p.reflect_form,
                );
                let size = levels_of(t.cube.expect("a cube"), t.levels.cube)[0].size;
                lambda_cube(a, self.lod, self.tie, gx, gy, inv.coords, size, bits)
            }
            Technique::Offset | Technique::OffsetScale => {
                let base: Quad<[f32; 2]> = quad.map(|row| row.map(|i| i.base));
                let (bx, by) = derivatives(a, self.lod, &base, at);
                let m = p.offset_matrix;
                let change = |a: &mut Arith, step: [f32; 2], db: [f32; 2]| {
                    let f = further(a, step);
                    let dd = [a.sub(f[0], inv.texel[0]), a.sub(f[1], inv.texel[1])];
                    let s = a.dot2([m[0], m[2]], dd);
                    let t = a.dot2([m[1], m[3]], dd);
                    [a.add(db[0], s), a.add(db[1], t)]
                };
                let gx = change(a, st_dx, bx);
                let gy = change(a, st_dy, by);
                let env = t.env.expect("an environment map");
                lambda_2d(a, self.lod, gx, gy, (env.width, env.height), bits)
            }
            Technique::DotTexture2d => {
                let op = inv.operand;
                let change = |a: &mut Arith, step: [f32; 2], d: &[f32; 16]| {
                    let f = further(a, step);
                    let dop: [f32; 3] = std::array::from_fn(|k| a.sub(f[k], op[k]));
                    let xyz = |v: [f32; 4]| [v[0], v[1], v[2]];
                    let uv: [f32; 2] = std::array::from_fn(|i| {
                        let rows = a.dot3(xyz(set(d, i + 1)), op);
                        let own = a.dot3(xyz(inv.tc[i + 1]), dop);
                        a.add(rows, own)
                    });
                    uv
                };
                let gx = change(a, st_dx, &dtx);
                let gy = change(a, st_dy, &dty);
                let env = t.env.expect("an environment map");
                lambda_2d(a, self.lod, gx, gy, (env.width, env.height), bits)
            }
            Technique::PerVertex => unreachable!("per-vertex reflection has no explicit gradients"),
        }
    }
}

/// glsl `r_gradient`: dR along one axis by the chain rule of the division form, scaled by
/// N'.N' for the division-free form, -dE where the guard replaced R.
fn r_gradient(
    a: &mut Arith,
    inv: &Invocation,
    dn: [f32; 3],
    d: [[f32; 4]; 3],
    form: ReflectForm,
) -> [f32; 3] {
    let xyz = |v: [f32; 4]| [v[0], v[1], v[2]];
    let n = inv.operand;
    let rows_change: [f32; 3] = std::array::from_fn(|i| a.dot3(xyz(d[i]), n));
    let normal_change: [f32; 3] = std::array::from_fn(|i| a.dot3(xyz(inv.tc[i + 1]), dn));
    let dn_prime: [f32; 3] = std::array::from_fn(|k| a.add(rows_change[k], normal_change[k]));
    let de = [d[0][3], d[1][3], d[2][3]];
    if inv.replaced {
        return de.map(|c| -c);
    }
    let (np, e) = (inv.dots, inv.eye);
    // reflect_gradient(n', e, dn', de).
    let nn = a.dot_self(np);
    let ne = a.dot3(np, e);
    let twice = a.mul(2.0, ne);
    let k = a.div(twice, nn);
    let dne = a.dot3(dn_prime, e);
    let nde = a.dot3(np, de);
    let ndn = a.dot3(np, dn_prime);
    let sum = a.add(dne, nde);
    let inner = a.sub_mul(sum, k, ndn);
    let twice_inner = a.mul(2.0, inner);
    let dk = a.div(twice_inner, nn);
    let dr: [f32; 3] = std::array::from_fn(|i| {
        let kdn = a.mul_add(dk, np[i], 0.0);
        let both = a.mul_add(k, dn_prime[i], kdn);
        a.sub(both, de[i])
    });
    let scale = if form == ReflectForm::DivisionFree {
        nn
    } else {
        1.0
    };
    dr.map(|c| a.mul(scale, c))
}

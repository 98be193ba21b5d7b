//! The Vulkan spec's worst-case conformant implementation of reflectbump's texture-shader
//! programs, in software: at every operation a verdict depends on (a row of
//! `texture_shader_model::freedoms`), it takes one of the results the spec allows, chosen by
//! a [`Seed`]. A verdict that fails it fails a conformant driver, which is the worst bug the
//! suite can have; so the model crate's tests run it over a million fragments and a thousand
//! frames, and `reflectbump conform --device adversary:SEED` runs it over the case tree.
//!
//! It is written from the spec and the GLSL, with its own texel conversion (`texel`), 2D
//! sampling (`sample`), cube face selection and edge walk (`cube`), LOD (`lod`), rasterizer
//! (`raster`) and fp32/fp16 arithmetic (`arith`, `half16`). From the model it takes only
//! data: the textures' bytes, the vertices, the program's constants and the table of
//! freedoms; none of the model's bounds, intervals, sampling or candidates.
//!
//! ```
//! use spec_adversary::{Adversary, Seed};
//! let seed = Seed::parse("spec:low").unwrap();
//! assert_eq!(Adversary::new(seed).seed.name(), "spec:low");
//! ```

pub mod arith;
pub mod choice;
pub mod cube;
pub mod frame;
pub mod half16;
pub mod lod;
pub mod program;
pub mod raster;
pub mod sample;
pub mod texel;
pub mod vertex;

pub use choice::{Chooser, Hits, Pattern, Seed, SeedKind};
pub use frame::{Adversary, Frame, Geometry};
pub use program::{Draw, Invocation, Limits};

use model::freedoms::{FreedomId as Row, INTERPOLATION_ULPS};

impl Adversary {
    /// The program's state for a draw with this implementation's rules.
    pub fn draw_of<'a>(
        &self,
        program: model::Params,
        textures: &'a model::Textures<'a>,
        limits: Limits,
    ) -> Draw<'a> {
        Draw {
            program,
            textures,
            limits,
            tie: self.tie,
            lod: self.lod,
        }
    }

    /// One fragment at interpolated coordinates `coordinates`, every lookup on its base level
    /// (the model's `fragment()` question): what the invocation computed, and its UNORM8
    /// colour. `stream` makes the choices of one fragment.
    pub fn fragment(
        &self,
        draw: &Draw,
        coordinates: [[f64; 4]; 4],
        stream: u64,
    ) -> (Invocation, [u8; 4], Hits) {
        let mut ch = Chooser::new(self.seed, stream).with_rows(self.rows);
        let mut inv = Invocation {
            // The interpolation's result: within the table's INTERPOLATION_ULPS of the exact
            // coordinates.
            tc: coordinates.map(|set| {
                set.map(|c| {
                    let lean = ch.lean(Row::Interpolation);
                    let reach =
                        0.999 * lean * INTERPOLATION_ULPS * f64::from(f32::EPSILON) * c.abs();
                    arith::directed(c + reach, -lean)
                })
            }),
            ..Invocation::default()
        };
        let a = &mut arith::Arith { ch: &mut ch };
        let p = draw.program;
        inv.st0 = program::stage0_coords(a, inv.tc[0], p.projective.stage0);
        if p.technique != model::program::Technique::PerVertex {
            inv.texel = draw.stage0_fetch(a, inv.st0, 0.0);
            inv.operand = draw.operand(a, inv.texel);
        }
        draw.dependent(a, &mut inv);
        draw.lookup(a, &mut inv, 0.0, 0.0);
        let rgba = std::array::from_fn(|k| frame::unorm8(a.ch, inv.colour[k]));
        (inv, rgba, ch.hits)
    }
}

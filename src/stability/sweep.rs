//! The sweeps over every value of the normal encodings (or 2^24 random ones).

use anyhow::Result;
use serde::{Deserialize, Serialize};

use super::{run_grids, skewed_rows, texture, GridStats, Inputs, IDENTITY, TILE};
use crate::vk::Context;
use model::bounds::Conversion;
use model::texture::{NormalFormat, TexelFormat};

/// The sweeps: every RGB8 value (2^24, in 16 tiles, for two texel matrices and eyes), every
/// HILO8 value (2^16), and 2^24 random HILO16 values including the rim hi^2 + lo^2 > 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Sweep {
    Rgb8Exhaustive,
    Hilo8Exhaustive,
    Hilo16Random,
}

impl Sweep {
    pub const ALL: [Sweep; 3] = [
        Sweep::Rgb8Exhaustive,
        Sweep::Hilo8Exhaustive,
        Sweep::Hilo16Random,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Sweep::Rgb8Exhaustive => "sweep.rgb8.exhaustive",
            Sweep::Hilo8Exhaustive => "sweep.hilo8.exhaustive",
            Sweep::Hilo16Random => "sweep.hilo16.random",
        }
    }

    fn configs() -> [Inputs; 2] {
        [
            Inputs {
                rows: IDENTITY,
                eye: [0.2, 0.3, 1.0],
            },
            Inputs {
                rows: skewed_rows(),
                eye: [-0.5, 0.1, 2.0],
            },
        ]
    }

    pub fn run(self, ctx: &Context, conversion: Conversion) -> Result<GridStats> {
        match self {
            Sweep::Rgb8Exhaustive => run_grids(
                ctx,
                Self::configs().into_iter().flat_map(|inputs| {
                    (0..16u32).map(move |tile| {
                        let bytes = (0..TILE * TILE)
                            .flat_map(|i| {
                                let v = (tile << 20) | i;
                                [
                                    (v & 255) as u8,
                                    ((v >> 8) & 255) as u8,
                                    (v >> 16) as u8,
                                    255,
                                ]
                            })
                            .collect();
                        let tex = texture(TILE, TILE, TexelFormat::Rgba8Unorm, bytes);
                        (tex, NormalFormat::Rgb8, inputs)
                    })
                }),
                conversion,
            ),
            Sweep::Hilo8Exhaustive => run_grids(
                ctx,
                Self::configs().into_iter().map(|inputs| {
                    let bytes = (0..256u32 * 256)
                        .flat_map(|i| [(i & 255) as u8, (i >> 8) as u8])
                        .collect();
                    let tex = texture(256, 256, TexelFormat::Rg8Snorm, bytes);
                    (tex, NormalFormat::Hilo8, inputs)
                }),
                conversion,
            ),
            Sweep::Hilo16Random => {
                let mut rng = fastrand::Rng::with_seed(16);
                run_grids(
                    ctx,
                    (0..16).map(move |tile| {
                        let bytes = (0..TILE * TILE)
                            .flat_map(|_| rng.u32(..).to_le_bytes())
                            .collect();
                        let tex = texture(TILE, TILE, TexelFormat::Rg16Snorm, bytes);
                        (tex, NormalFormat::Hilo16, Self::configs()[tile % 2])
                    }),
                    conversion,
                )
            }
        }
    }
}

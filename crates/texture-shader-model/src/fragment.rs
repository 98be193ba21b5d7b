//! The question another implementation asks of the model, for one fragment: given the stage
//! program, its textures and sampler state, the interpolated texture coordinates and the
//! device's precision limits, which colours may a conformant implementation return, and what is
//! the exact answer? [`fragment`] answers it with every stage value along the way.

use crate::bounds::StageBoxes;
use crate::quad::LevelSpans;
use crate::shade::{shade, Params, SampleChoice, StageValues, Textures};
use crate::{to_unorm8, Expect, Geometry, ModelFrame, Precision};

/// Float -> UNORM8 may give either of the two nearest codes: the spec says the conversion
/// "should" round to nearest, not "must" (Vulkan "Conversion from Floating-Point to Normalized
/// Fixed-Point"), so an allowed range is widened by one step each way (`freedoms`'
/// OutputConversion row).
pub const OUTPUT_ROUNDING_STEPS: u8 = crate::freedoms::OUTPUT_STEPS;

/// One fragment's inputs.
#[derive(Clone, Copy)]
pub struct FragmentInputs<'a> {
    /// The stage program and its constant state (offset matrix, MAG scale and bias, ...).
    pub program: Params,
    /// The textures the program's stages fetch, with their filters and addressing.
    pub textures: Textures<'a>,
    /// The interpolated (s, t, r, q) of texture units 0 to 3 at the fragment, as the
    /// implementation's interpolation gave them: the model takes them as exact.
    pub coordinates: [[f64; 4]; 4],
    /// The device's precision limits (`Precision::for_device` from VkPhysicalDeviceLimits).
    pub precision: Precision,
}

/// What a conformant implementation may return at the fragment, and the exact answer.
#[derive(Clone, Debug)]
pub struct FragmentAnswer {
    /// The program in exact (f64) arithmetic: every stage value (n, N', E, R, the dependent
    /// coordinates) and the colour.
    pub exact: StageValues,
    /// The interval of each probed stage value that a conformant implementation's f32
    /// arithmetic stays within: `operand` (n), `dots` (N'), `eye` (E), `lookup` (R or the
    /// dependent (s', t')).
    pub stages: StageBoxes,
    /// Every colour range a conformant implementation may return (before the output's UNORM8
    /// rounding: see [`FragmentAnswer::accepts`]).
    pub allowed: Vec<Expect>,
}

impl FragmentAnswer {
    /// The exact colour as UNORM8.
    pub fn exact_rgba8(&self) -> [u8; 4] {
        to_unorm8(self.exact.color)
    }

    /// Whether an implementation's UNORM8 colour is one a conformant implementation may return:
    /// inside an allowed range, give or take [`OUTPUT_ROUNDING_STEPS`].
    pub fn accepts(&self, rgba8: [u8; 4]) -> bool {
        self.allowed
            .iter()
            .any(|e| e.accepts(rgba8, OUTPUT_ROUNDING_STEPS))
    }
}

/// Answers the question for one fragment. Every lookup reads its texture's base level: LOD
/// selection depends on the fragment's quad, which [`ModelFrame`] models for whole frames.
pub fn fragment(inputs: &FragmentInputs) -> FragmentAnswer {
    // The verifier's arithmetic lives on a frame; a frame of no triangles has nothing else
    // (its one pixel is the clear colour) and costs nothing to make.
    let frame = ModelFrame::new(
        Geometry {
            vertices: &[],
            indices: &[],
            width: 1,
            height: 1,
            cull_back: false,
        },
        inputs.program,
        inputs.textures,
        inputs.precision,
        [0.0; 4],
    );
    let tcs = [inputs.coordinates];
    let spans = LevelSpans::base();
    FragmentAnswer {
        exact: shade::<f64>(
            &inputs.program.truth(),
            &inputs.textures,
            &inputs.coordinates,
            &SampleChoice::default(),
        ),
        stages: frame.boxes_at(&tcs, &spans),
        allowed: frame.outcomes_at(&tcs, &spans),
    }
}

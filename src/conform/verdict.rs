//! A scene case's verdict is the model's (`model::verdict::judge`): the tier rule of
//! `model::freedoms` over the probed stages, the λ probes and the colours. This file maps its
//! tier to the run's status words and lists the stages a Fail can name.

use model::freedoms::Tier;
use model::verdict::Verdict;

use super::Status;

pub use model::verdict::{COLOUR_STAGE, LOD_STAGE, LOOKUP_STAGE};

/// The stage the scene's own expectations are charged to when the model is satisfied and an
/// expectation is not: the test's oracle and this model disagree about the picture.
pub const EXPECT_STAGE: &str = "expect";

/// Every stage a `Fail` can name, in program order: the GPU set-up's vertex program, the
/// probed fragment stages, the LOD diagnosis (reported as `lookup`, "(LOD)" in the detail),
/// the colour, and a scene file's own expected colours (docs/conformance.md's stage table).
pub const FAILING_STAGES: [&str; 9] = [
    model::vertex::VERTEX_STAGE,
    model::bounds::STAGES[0],
    model::bounds::STAGES[1],
    model::bounds::STAGES[2],
    LOOKUP_STAGE,
    LOD_STAGE,
    model::bounds::STAGES[4],
    COLOUR_STAGE,
    EXPECT_STAGE,
];

/// The spec's minimum precision limits (subPixelPrecisionBits, subTexelPrecisionBits and
/// mipmapPrecisionBits are at least 4, Vulkan "Limit Requirements"), the CTS's relaxed retry.
pub const SPEC_MINIMUM_PRECISION_BITS: u32 = model::freedoms::MINIMUM_PRECISION_BITS;

/// The run's status of a tier.
pub fn status(tier: Tier) -> Status {
    match tier {
        Tier::Pass => Status::Pass,
        Tier::QualityWarning => Status::QualityWarning,
        Tier::Fail => Status::Fail,
    }
}

/// A model verdict as the (status, stage, detail) a result line carries.
pub fn parts(v: Verdict) -> (Status, String, String) {
    (status(v.tier), v.stage, v.detail)
}

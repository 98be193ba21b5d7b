//! The spec's freedoms: every operation a verdict depends on, with the sentence that bounds it,
//! the device limit it reads, the VK-GL-CTS's threshold for the same operation, and the tier a
//! result outside it gets. The model's bounds read their numbers from here (the constants
//! below), the worst-case driver of the tests (crates/spec-adversary) takes its choices within
//! them, and docs/conformance.md's tolerance table is [`markdown_table`] (a test keeps them
//! equal).
//!
//! The tiers follow one rule:
//! - **Pass**: within every spec "must" at the device's advertised limits. Where the spec gives
//!   a formula and no tolerance the operation is exact (then rounded to fp32); where it states
//!   no number (filter blend arithmetic, varying interpolation) the row's CTS threshold is the
//!   Pass bound, and the row says so.
//! - **QualityWarning**: outside Pass, within the CTS's relaxed tolerance for the same
//!   operation (`relaxed`); the detail names that tolerance and the sentence missed.
//! - **Fail**: beyond both, or a broken "must" that is not about precision (a face the
//!   direction cannot select, a wrong texel).

/// A verdict's tier (VK-GL-CTS's status words for a precision result).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub enum Tier {
    /// Within every bound at the device's limits.
    Pass,
    /// Within the CTS's relaxed tolerance only: "within specification, but not of high quality".
    QualityWarning,
    /// Beyond the spec and the CTS.
    Fail,
}

impl Tier {
    /// The status word, as the CTS and deqp-runner spell it.
    pub fn word(self) -> &'static str {
        match self {
            Tier::Pass => "Pass",
            Tier::QualityWarning => "QualityWarning",
            Tier::Fail => "Fail",
        }
    }
}

/// The operations a verdict depends on, one row of [`FREEDOMS`] each.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub enum FreedomId {
    /// Vertex positions snapped to the sub-pixel grid, and the shared-edge rule.
    Snapping,
    /// Varying interpolation at the fragment.
    Interpolation,
    /// OpFAdd, OpFSub, OpFMul: correctly rounded, RTE or RTZ.
    Rounding,
    /// a·b + c contracted into one fma.
    Contraction,
    /// OpDot and the other "inherited" operations summed in any order.
    Reassociation,
    /// Denormals flushed to zero.
    Denormals,
    /// OpFDiv.
    Division,
    /// inversesqrt, and sqrt inherited from it.
    InverseSqrt,
    /// The fp16 formulation's arithmetic (the spec's half-precision column).
    HalfPrecision,
    /// A normalized texel converted to floating point.
    TexelConversion,
    /// The filter weights at subTexelPrecisionBits.
    FilterWeights,
    /// The LINEAR blend's own arithmetic, within a level and between two.
    FilterArithmetic,
    /// λ, and textureQueryLod's λ, at mipmapPrecisionBits.
    Lod,
    /// The scale factor ρ between its bounds.
    ScaleFactor,
    /// Coarse or fine derivatives.
    Derivatives,
    /// A NEAREST mipmap level rounded either way.
    MipRounding,
    /// The cube face at a tie.
    CubeFace,
    /// The cube lookup's λ through the derivative transformation.
    CubeLod,
    /// A seamless cube footprint's corner texel.
    CubeCorner,
    /// The GPU set-up's vertex arithmetic.
    VertexArithmetic,
    /// The output's conversion to UNORM8.
    OutputConversion,
}

/// The most specific VK-GL-CTS test of the same operation, format and filter.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Cts {
    /// The test group or case.
    pub test: &'static str,
    /// The source file, relative to VK-GL-CTS.
    pub file: &'static str,
    /// The function that sets or applies the threshold.
    pub function: &'static str,
    /// The threshold it applies.
    pub threshold: &'static str,
}

/// One row: an operation, what bounds it, and the tier beyond the bound.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Freedom {
    /// Which operation.
    pub id: FreedomId,
    /// The operation, as a verdict meets it.
    pub operation: &'static str,
    /// The spec's sentence, with its section.
    pub spec: &'static str,
    /// The device limit the bound reads ("-" where none).
    pub limit: &'static str,
    /// The CTS's threshold for the same operation.
    pub cts: Cts,
    /// The Pass bound the model applies.
    pub pass: &'static str,
    /// The CTS's relaxed tolerance, which a QualityWarning stands for; `None` where a result
    /// beyond the Pass bound is a Fail.
    pub relaxed: Option<&'static str>,
}

impl Freedom {
    /// The tier of a result outside the Pass bound but inside `relaxed`.
    pub fn violation_tier(&self) -> Tier {
        if self.relaxed.is_some() {
            Tier::QualityWarning
        } else {
            Tier::Fail
        }
    }
}

/// The sub-pixel units an edge may move by: the spec leaves the snapping rule open (round or
/// truncate, one unit per vertex), and an f32 viewport transform may land on the other side
/// of a rounding boundary than an exact one (one unit more).
pub const SNAP_UNITS: f64 = 2.0;

/// ULPs of fp32 an interpolated attribute may be off by, at the attribute's magnitude.
pub const INTERPOLATION_ULPS: f64 = 4.0;

/// OpFAdd, OpFSub, OpFMul, conversions: correctly rounded, so within 1 ULP in either mode.
pub const ROUNDING_ULPS: f64 = 1.0;

/// OpFDiv's bound, for |y| in [2^-126, 2^126].
pub const DIVISION_ULPS: f64 = 2.5;

/// inversesqrt's bound.
pub const INVERSE_SQRT_ULPS: f64 = 2.0;

/// sqrt, inherited from 1/inversesqrt: 2 ULP and OpFDiv's 2.5, rounded up.
pub const SQRT_ULPS: f64 = 5.0;

/// The spec's minimum subPixelPrecisionBits, subTexelPrecisionBits and mipmapPrecisionBits
/// ("Limit Requirements"), and the CTS's relaxed retry (lodBits 4, uvwBits 4).
pub const MINIMUM_PRECISION_BITS: u32 = 4;

/// The spec's "accurate to about 1 part in 10^5" for texture sampling ("Floating-Point
/// Computation"): 10^-5 lies between 2^-17 and 2^-16; "about" does not say which, so the
/// looser one.
pub const SAMPLING_RELATIVE: f64 = 1.0 / 65536.0;

/// Steps of the texel format a LINEAR result may be rounded by (the CTS's per-value budget).
pub const FILTER_STEPS: f64 = 1.0;

/// How far a blended texel of `format` may be off at the CTS's relaxed tolerance, (relative,
/// absolute). vktTextureFilteringExplicitLodTests.cpp `verify` retries SNORM8 and half-float
/// LINEAR lookups at `getPrecision(format, -2)` (`-3` for half floats): NormalizedFormat(7 - 2)
/// is four steps of SNORM8, a 10 - 3 bit mantissa 2^-7 relative. UNORM8 gets no retry, so its
/// Pass bound (one step) is all there is. R16G16_SNORM is not among that test's formats; the
/// CTS test that samples it, pipeline.image_view, allows computeFixedPointThreshold(min(16, 8)
/// - 1) = 2^-7.
pub fn relaxed_filter(format: crate::texture::TexelFormat) -> (f64, f64) {
    use crate::texture::TexelFormat as F;
    match format {
        F::Rgba8Unorm | F::R8Unorm => (0.0, FILTER_STEPS * format.step()),
        F::Rg8Snorm | F::Rgba8Snorm => (0.0, 4.0 * format.step()),
        F::Rg16Snorm => (0.0, 1.0 / 128.0),
        F::Rgba16Sfloat => (1.0 / 128.0, 0.0),
    }
}

/// Steps of the texel format a conversion may be off by in the CTS's relaxed tolerance.
pub const CONVERSION_RELAXED_STEPS: f64 = 1.0;

/// UNORM8 codes the output may be off by (either rounding).
pub const OUTPUT_STEPS: u8 = 1;

/// The relative error of a dependent coordinate inside which its cube face is in doubt: the
/// longest fp32 chain (R: decode, three dots, the reflect formula) is about 20 rounding steps
/// of 2^-24, rounded up to 2^-18 for the cancellation between k n and e.
pub const COORDINATE_RELATIVE: f64 = 1.0 / 262144.0;

const SPIRV: &str = "appendices/spirvenv.adoc \"Precision and Operation of SPIR-V Instructions\"";
const BUILTIN: Cts = Cts {
    test: "dEQP-VK.glsl.builtin.precision.*",
    file: "external/vulkancts/modules/vulkan/shaderexecutor/vktShaderBuiltinPrecisionTests.cpp",
    function: "",
    threshold: "",
};

/// Every row, in the order a fragment meets them.
pub const FREEDOMS: &[Freedom] = &[
    Freedom {
        id: FreedomId::Snapping,
        operation: "rasterization: vertex snapping and the shared-edge rule",
        spec: "\"Rasterization\": positions are snapped to subPixelPrecisionBits of x_f, y_f; a sample on an edge shared by two triangles is covered by exactly one",
        limit: "subPixelPrecisionBits",
        cts: Cts {
            test: "dEQP-VK.texture.* (texture lookup diff)",
            file: "framework/opengl/gluTextureTestUtil.cpp",
            function: "computeTextureLookupDiff",
            threshold: "a pixel within 1/2^4 px of the diagonal may belong to either triangle",
        },
        pass: "an edge may move 2 sub-pixel units at the device's bits: a pixel that close may show either triangle, what is behind, or the clear colour; a triangle whose area's sign that can flip may be drawn or culled; a sliver (snap tilt over 1/4) any mix of its vertices",
        relaxed: Some("a pixel within 1/16 px of an edge may show either triangle (the CTS's posEps, MIN_SUBPIXEL_BITS 4); attributes still at the device's bits"),
    },
    Freedom {
        id: FreedomId::Interpolation,
        operation: "perspective-correct varying interpolation",
        spec: "\"Basic Polygon Rasterization\": f = (a f_a/w_a + b f_b/w_b + c f_c/w_c) / (a/w_a + b/w_b + c/w_c), at the fragment's centre with one sample; no numeric bound (the CTS threshold is the Pass bound)",
        limit: "subPixelPrecisionBits",
        cts: Cts {
            test: "dEQP-VK.rasterization.interpolation.*",
            file: "framework/common/tcuRasterizationVerifier.cpp",
            function: "calcTriangleInterpolationWeights",
            threshold: "the sample anywhere in a square of 2/2^subPixelBits; weights with a few ULP of fp32 each",
        },
        pass: "the attributes at the centre and the corners of a one-unit square, on the snapped and exact planes, plus 4 ULP (s/q: 2 x 4 + 2.5); a quad's differences tilted by 2√2 ε L / |det E|",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::Rounding,
        operation: "OpFAdd, OpFSub, OpFMul, conversions",
        spec: "\"Precision and Operation of SPIR-V Instructions\": correctly rounded; the rounding mode is RTE or RTZ unless an execution mode says",
        limit: "-",
        cts: Cts {
            function: "FloatFormat::roundOut (either neighbour)",
            threshold: "0 ULP, either rounding",
            ..BUILTIN
        },
        pass: "1 ULP either way",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::Contraction,
        operation: "a*b + c contracted into fma",
        spec: "\"Precision and Operation of SPIR-V Instructions\": without NoContraction an implementation may fuse a multiply and an add",
        limit: "-",
        cts: Cts {
            function: "Mul/Add interval ops (the fused result lies in their hull)",
            threshold: "the unfused bounds",
            ..BUILTIN
        },
        pass: "the unfused operations' bounds, which hold the fused result",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::Reassociation,
        operation: "OpDot and inherited formulas in any order",
        spec: "\"Precision and Operation of SPIR-V Instructions\": OpDot is inherited from the sum of x_i y_i; reassociation and commutation are allowed",
        limit: "-",
        cts: Cts {
            function: "Dot (every summation order an alternative)",
            threshold: "any order",
            ..BUILTIN
        },
        pass: "3 ULP of the sum of the products' magnitudes",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::Denormals,
        operation: "denormal operands and results",
        spec: "\"Precision and Operation of SPIR-V Instructions\": denormalized values may be flushed to zero unless DenormPreserve",
        limit: "-",
        cts: Cts {
            function: "FloatFormat(hasSubnormal = MAYBE)",
            threshold: "a denormal may be 0",
            ..BUILTIN
        },
        pass: "the least normal as absolute slack of every operation",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::Division,
        operation: "OpFDiv",
        spec: "\"Precision and Operation of SPIR-V Instructions\": 2.5 ULP for |y| in [2^-126, 2^126]",
        limit: "-",
        cts: Cts {
            function: "Div::getULPs / precision (2.5 ULP in range)",
            threshold: "2.5 ULP",
            ..BUILTIN
        },
        pass: "2.5 ULP; a divisor interval reaching 0 is unbounded",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::InverseSqrt,
        operation: "inversesqrt, sqrt, normalize",
        spec: "\"Precision and Operation of SPIR-V Instructions\": inversesqrt 2 ULP; sqrt inherited from 1.0 / inversesqrt(); normalize from x * inversesqrt(dot(x, x))",
        limit: "-",
        cts: Cts {
            function: "InverseSqrt (2 ULP), Sqrt derived",
            threshold: "2 ULP; sqrt derived",
            ..BUILTIN
        },
        pass: "inversesqrt 2 ULP, sqrt 5 ULP",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::HalfPrecision,
        operation: "the fp16 formulation's arithmetic",
        spec: "\"Precision and Operation of SPIR-V Instructions\", the half-precision column: add, mul correctly rounded in fp16, OpFDiv 2.5 ULP for |y| in [2^-14, 2^14]",
        limit: "shaderFloat16",
        cts: Cts {
            test: "dEQP-VK.glsl.builtin.precision_fp16_storage16b.*",
            function: "FloatFormat(-14, 15, 10)",
            threshold: "fp16 ULPs",
            ..BUILTIN
        },
        pass: "the fp32 rows' ULPs in fp16",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::TexelConversion,
        operation: "UNORM/SNORM texel to float",
        spec: "\"Conversion from Normalized Fixed-Point to Floating-Point\": f = c / (2^b - 1), SNORM max(c / (2^(b-1) - 1), -1); no tolerance (the formula is exact)",
        limit: "-",
        cts: Cts {
            test: "dEQP-VK.texture.explicit_lod.*",
            file: "external/vulkancts/modules/vulkan/texture/vktTextureFilteringExplicitLodTests.cpp",
            function: "getPrecision (tcu::NormalizedFormat of the channel's bits, one fewer for SNORM)",
            threshold: "one step of the format",
        },
        pass: "exact, then rounded to fp32",
        relaxed: Some("1 part in 2^16 (\"Floating-Point Computation\": \"accurate to about 1 part in 10^5\") and one step of the format (the CTS's)"),
    },
    Freedom {
        id: FreedomId::FilterWeights,
        operation: "LINEAR filter weights",
        spec: "\"Texel Filtering\": the weights' sub-texel values snap to subTexelPrecisionBits locations",
        limit: "subTexelPrecisionBits",
        cts: Cts {
            test: "dEQP-VK.texture.filtering.*",
            file: "external/vulkancts/modules/vulkan/texture/vktTextureFilteringTests.cpp",
            function: "TextureFilteringTestInstance::verifyTextureResult (uvwBits 7, 6 for cubes; retry 4)",
            threshold: "uvwBits 7 (2D), 6 (cube); the retry's 4",
        },
        pass: "each weight snapped down or up at the device's bits",
        relaxed: Some("snapped at 4 bits (the CTS's retry, uvwBits 4)"),
    },
    Freedom {
        id: FreedomId::FilterArithmetic,
        operation: "the LINEAR blend's arithmetic, within a level and between two",
        spec: "\"Texel Filtering\", \"Texel Mipmap Filtering\": the weighted sums; no numeric bound (the CTS threshold is the Pass bound)",
        limit: "-",
        cts: Cts {
            test: "dEQP-VK.texture.explicit_lod.*",
            file: "external/vulkancts/modules/vulkan/texture/vktSampleVerifierUtil.cpp",
            function: "convertNormalizedInt / SampleVerifier::verifySample",
            threshold: "one step of the format per filtered value",
        },
        pass: "one step of the format",
        relaxed: Some("by format, as the CTS retries: SNORM8 four steps and half floats 2^-7 relative (getPrecision(format, -2 or -3), LINEAR only); R16G16_SNORM, absent from that test, 2^-7 (pipeline.image_view's computeFixedPointThreshold(min(bits, 8) - 1)); UNORM8 none (no retry: one step is the bound)"),
    },
    Freedom {
        id: FreedomId::Lod,
        operation: "λ, and textureQueryLod's λ",
        spec: "\"LOD Operation\": λ \"must be computed with mipmapPrecisionBits of accuracy\"; OpImageQueryLod returns the λ a lookup there computes",
        limit: "mipmapPrecisionBits",
        cts: Cts {
            test: "dEQP-VK.texture.filtering.*, dEQP-VK.texture.mipmap.*",
            file: "external/vulkancts/modules/vulkan/texture/vktTextureFilteringTests.cpp",
            function: "verifyTextureResult (lodBits 5, retry 4); vktTextureMipmapTests.cpp lodBits 8 (2D), 6 (cube), no retry",
            threshold: "lodBits 5; the retry's 4",
        },
        pass: "2^-mipmapPrecisionBits either way; a LINEAR mipmap's δ may step 4 x 2^-bits between a quad's pixels",
        relaxed: Some("2^-4 (the spec's minimum mipmapPrecisionBits and the CTS's retry)"),
    },
    Freedom {
        id: FreedomId::ScaleFactor,
        operation: "the scale factor ρ",
        spec: "\"Scale Factor Operation\": ρx may be any f with max(|mux|, |mvx|) <= f <= √2 (|mux| + |mvx|)",
        limit: "-",
        cts: Cts {
            test: "dEQP-VK.texture.mipmap.*",
            file: "framework/common/tcuTexLookupVerifier.cpp",
            function: "computeLodBoundsFromDerivates",
            threshold: "the same bounds",
        },
        pass: "λ over every ρ between the bounds",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::Derivatives,
        operation: "implicit derivatives",
        spec: "\"Derivative Operations\": OpDPdx and OpDPdy may be fine or coarse",
        limit: "-",
        cts: Cts {
            test: "dEQP-VK.glsl.derivate.*",
            file: "external/vulkancts/modules/vulkan/shaderrender/vktShaderRenderDerivateTests.cpp",
            function: "verifyConstantDerivate / reference checks (either row or column)",
            threshold: "fine or coarse",
        },
        pass: "either row's difference for x, either column's for y",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::MipRounding,
        operation: "NEAREST mipmap level",
        spec: "\"Image Level(s) Selection\": d = ceil(d' + 1/2) - 1 is preferred; floor(d' + 1/2) is allowed",
        limit: "-",
        cts: Cts {
            test: "dEQP-VK.texture.mipmap.*",
            file: "framework/common/tcuTexLookupVerifier.cpp",
            function: "isLookupResultValid (both roundings accepted)",
            threshold: "either rounding",
        },
        pass: "either rounding",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::CubeFace,
        operation: "the cube face at a tie",
        spec: "\"Cube Map Face Selection\": ties \"should\" go z > y > x; any other rule must be deterministic and depend only on (rx, ry, rz); the face must be one of the largest magnitude",
        limit: "-",
        cts: Cts {
            test: "dEQP-VK.texture.filtering.cube.*",
            file: "framework/common/tcuTexVerifierUtil.cpp",
            function: "getPossibleCubeFaces",
            threshold: "every face whose |component| is within the coordinate error of the largest",
        },
        pass: "every face within 2^-18 of the largest component (a face the direction cannot select is a Fail)",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::CubeLod,
        operation: "the cube lookup's λ",
        spec: "\"Cube Map Derivative Transformation\": ∂s_face/∂x = (|rc| ∂sc/∂x - sc ∂rc/∂x) / (2 rc^2) at the fragment's own R",
        limit: "mipmapPrecisionBits",
        cts: Cts {
            test: "dEQP-VK.texture.filtering.cube.*",
            file: "framework/opengl/gluTextureTestUtil.cpp",
            function: "computeTextureLookupDiff (λ bounds over the pixel and its 8 neighbours)",
            threshold: "the union over the neighbours, its only pass",
        },
        pass: "the transformation at the pixel's own R, on every face its quad may select",
        relaxed: Some("the transformation at any of the quad's directions (the CTS's neighbour union)"),
    },
    Freedom {
        id: FreedomId::CubeCorner,
        operation: "a seamless footprint's corner texel",
        spec: "\"Cube Map Edge Handling\": the corner texel \"should\" be the average of the three incident texels; other methods may be used",
        limit: "-",
        cts: Cts {
            test: "dEQP-VK.texture.filtering.cube.*",
            file: "framework/common/tcuTexLookupVerifier.cpp",
            function: "isSeamlessLinearSampleResultValid (any value at a corner)",
            threshold: "any value",
        },
        pass: "any colour",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::VertexArithmetic,
        operation: "the GPU set-up's vertex arithmetic",
        spec: SPIRV,
        limit: "-",
        cts: Cts {
            function: "the same interval operations (matrix * vector, normalize, cross)",
            threshold: "the rows above",
            ..BUILTIN
        },
        pass: "the rows above, operation by operation",
        relaxed: None,
    },
    Freedom {
        id: FreedomId::OutputConversion,
        operation: "the output's float to UNORM8 conversion",
        spec: "\"Conversion from Floating-Point to Normalized Fixed-Point\": one of the two nearest codes; it \"should\" round to nearest",
        limit: "-",
        cts: Cts {
            test: "dEQP-VK.texture.*",
            file: "framework/opengl/gluTextureTestUtil.cpp",
            function: "computeTextureLookupDiff (colour threshold from the framebuffer's bits)",
            threshold: "at least one code",
        },
        pass: "one code either way",
        relaxed: None,
    },
];

/// The row of `id`.
pub fn freedom(id: FreedomId) -> &'static Freedom {
    FREEDOMS
        .iter()
        .find(|f| f.id == id)
        .expect("every FreedomId has a row")
}

/// The table as docs/conformance.md shows it: operation, spec sentence, device limit, the CTS's
/// threshold (test, file, function), the Pass bound and the tier beyond it.
pub fn markdown_table() -> String {
    let mut out = String::from(
        "| operation | spec | device limit | CTS threshold (test; file, function) | Pass bound | beyond it |\n\
         |---|---|---|---|---|---|\n",
    );
    for f in FREEDOMS {
        let cts = format!(
            "{} ({}; {}, `{}`)",
            f.cts.threshold, f.cts.test, f.cts.file, f.cts.function
        );
        let beyond = match f.relaxed {
            Some(r) => format!("QualityWarning within {r}; Fail beyond"),
            None => "Fail".to_string(),
        };
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            f.operation, f.spec, f.limit, cts, f.pass, beyond
        ));
    }
    out
}

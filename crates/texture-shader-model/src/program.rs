//! The texture-shader programs the scenes declare: one per technique of the paper. Only the
//! NV_texture_shader operations these use exist here; the GLSL and the CPU model implement
//! exactly these programs.

use anyhow::Result;

/// NV_texture_shader shader operations (section 3.8.13.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// TEXTURE_2D: fetch the 2D texture at (s/q, t/q).
    Texture2d,
    /// TEXTURE_CUBE_MAP_ARB: cube fetch at (s, t, r); q ignored.
    TextureCubeMap,
    /// DOT_PRODUCT_NV: (s, t, r) . map(stage 0 result).
    DotProduct,
    /// DOT_PRODUCT_REFLECT_CUBE_MAP_NV: R = 2 (N.E)/(N.N) N - E; cube fetch at R.
    DotProductReflectCubeMap,
    /// OFFSET_TEXTURE_2D_NV: fetch at (s, t) + A (ds, dt), A = [a1 a3; a2 a4].
    OffsetTexture2d,
    /// OFFSET_TEXTURE_2D_SCALE_NV: the same, RGB scaled by clamp(bias + scale * mag, 0, 1).
    OffsetTexture2dScale,
    /// DOT_PRODUCT_TEXTURE_2D_NV: fetch at (dot(i-1), dot(i)).
    DotProductTexture2d,
}

impl Stage {
    /// The operation's name in NV_texture_shader.
    pub fn gl_name(self) -> &'static str {
        match self {
            Stage::Texture2d => "TEXTURE_2D",
            Stage::TextureCubeMap => "TEXTURE_CUBE_MAP_ARB",
            Stage::DotProduct => "DOT_PRODUCT_NV",
            Stage::DotProductReflectCubeMap => "DOT_PRODUCT_REFLECT_CUBE_MAP_NV",
            Stage::OffsetTexture2d => "OFFSET_TEXTURE_2D_NV",
            Stage::OffsetTexture2dScale => "OFFSET_TEXTURE_2D_SCALE_NV",
            Stage::DotProductTexture2d => "DOT_PRODUCT_TEXTURE_2D_NV",
        }
    }
}

/// The paper's four ways to make a bumpy surface reflective (the offset one in two variants).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Technique {
    /// Per-vertex reflection mapping: r = u - 2n(n.u) per vertex, interpolated, cube fetch.
    PerVertex,
    /// Offset ("EMBM") bump mapping with a constant 2x2 matrix on a 2D environment map.
    Offset,
    /// Offset bump mapping with the DSDT_MAG luminance scale.
    OffsetScale,
    /// The per-vertex 2x2 texel matrix through DOT_PRODUCT + DOT_PRODUCT_TEXTURE_2D.
    DotTexture2d,
    /// True reflective bump mapping: normal map, 3x3 texel matrix, per-fragment reflection.
    Reflect,
}

crate::named!(Technique, "technique", "techniques", {
    PerVertex => "per-vertex",
    Offset => "offset",
    OffsetScale => "offset-scale",
    DotTexture2d => "dot-texture-2d",
    Reflect => "reflect",
});

impl Technique {
    /// The texture-shader program, stage 0 first.
    pub fn stages(self) -> &'static [Stage] {
        match self {
            Technique::PerVertex => &[Stage::TextureCubeMap],
            Technique::Offset => &[Stage::Texture2d, Stage::OffsetTexture2d],
            Technique::OffsetScale => &[Stage::Texture2d, Stage::OffsetTexture2dScale],
            Technique::DotTexture2d => &[
                Stage::Texture2d,
                Stage::DotProduct,
                Stage::DotProductTexture2d,
            ],
            Technique::Reflect => &[
                Stage::Texture2d,
                Stage::DotProduct,
                Stage::DotProduct,
                Stage::DotProductReflectCubeMap,
            ],
        }
    }

    /// Whether stage 0 fetches a normal map whose encoding (RGB8 / HILO16) is a choice.
    pub fn uses_normal_format(self) -> bool {
        self == Technique::Reflect
    }

    /// Whether a stage fetches the environment cube.
    pub fn uses_cube(self) -> bool {
        matches!(self, Technique::PerVertex | Technique::Reflect)
    }

    /// Whether a stage applies OFFSET_TEXTURE_MATRIX_NV (the offset stages).
    pub fn uses_offset_matrix(self) -> bool {
        matches!(self, Technique::Offset | Technique::OffsetScale)
    }

    /// Whether a stage fetches the 2D environment map (the offset stages and DOT_PRODUCT_TEXTURE_2D).
    pub fn uses_env_2d(self) -> bool {
        matches!(
            self,
            Technique::Offset | Technique::OffsetScale | Technique::DotTexture2d
        )
    }

    /// The program as NV_texture_shader names its stages, e.g. "TEXTURE_2D; DOT_PRODUCT_NV; ..."
    pub fn describe(self) -> String {
        self.stages()
            .iter()
            .map(|s| s.gl_name())
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// Which stages divide their coordinates by q. TEXTURE_2D always does (NV_texture_shader
/// 3.8.13.1.3); `stage0` false is the same program specialised to q = 1 everywhere, where
/// s/q = s exactly, so a scene without projective coordinates pays no division. `offset` makes
/// the offset stage OFFSET_PROJECTIVE_TEXTURE_2D(_SCALE)_NV (NV_texture_shader3 3.8.13.1.24):
/// s' = s/q + a1 ds + a3 dt, the offset itself never divided (D3DTTFF_PROJECTED on texbem).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Projective {
    /// Stage 0 fetches at (s/q, t/q) (TEXTURE_2D with q != 1).
    pub stage0: bool,
    /// The offset stage is OFFSET_PROJECTIVE_TEXTURE_2D_NV.
    pub offset: bool,
}

/// Formulations of DOT_PRODUCT_REFLECT_CUBE_MAP's R (all followed by the defined-behaviour
/// guard of glsl/include/texture_shader.glsl, `defined_direction`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ReflectForm {
    /// The paper's R = 2 N (N.E) / (N.N) - E.
    #[default]
    Division,
    /// GLSL's reflect(-E, normalize(N)).
    Normalize,
    /// (N.N) R = 2 N (N.E) - E (N.N): no division.
    DivisionFree,
    /// The division form in explicit fp16 arithmetic.
    Fp16,
}

crate::named!(ReflectForm, "formulation", "formulations", {
    Division => "division",
    Normalize => "normalize",
    DivisionFree => "division-free",
    Fp16 => "fp16",
});

impl ReflectForm {}

/// How the dependent lookups get their level of detail (scene key `lod`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LodMode {
    /// texture(): the derivatives are the 2 x 2 quad's differences of the lookup's own
    /// coordinates, helper invocations included (Vulkan "Derivative Operations").
    #[default]
    Implicit,
    /// textureGrad() with the chain rule: each lookup's derivatives from the quad's
    /// differences of the interpolated inputs and the fetched stage-0 operand's forward
    /// difference (the stage-0 texture one pixel's step of (s, t) further on). No lookup's LOD
    /// depends on a neighbour's texture result.
    Gradients,
}

crate::named!(LodMode, "LOD mode", "LOD modes", {
    Implicit => "implicit",
    Gradients => "gradients",
});

impl LodMode {
    /// Whether the lookups take the implicit LOD of texture().
    pub fn is_implicit(&self) -> bool {
        *self == LodMode::Implicit
    }
}

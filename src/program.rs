//! The texture-shader program a scene declares. Only the NV_texture_shader operations the
//! scenes use are here; the GLSL and the CPU model implement exactly these.

/// NV_texture_shader shader operations (section 3.8.13.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// TEXTURE_2D: fetch the 2D texture at (s/q, t/q).
    Texture2d,
    /// DOT_PRODUCT_NV: (s, t, r) . map(stage 0 result).
    DotProduct,
    /// DOT_PRODUCT_REFLECT_CUBE_MAP_NV: R = 2 (N.E)/(N.N) N - E; cube fetch at R.
    DotProductReflectCubeMap,
}

impl Stage {
    pub fn gl_name(self) -> &'static str {
        match self {
            Stage::Texture2d => "TEXTURE_2D",
            Stage::DotProduct => "DOT_PRODUCT_NV",
            Stage::DotProductReflectCubeMap => "DOT_PRODUCT_REFLECT_CUBE_MAP_NV",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Program {
    pub stages: [Stage; 4],
}

impl Program {
    /// The paper's "basic shader configuration" for true reflective bump mapping.
    pub const TRUE_REFLECTIVE: Program = Program {
        stages: [
            Stage::Texture2d,
            Stage::DotProduct,
            Stage::DotProduct,
            Stage::DotProductReflectCubeMap,
        ],
    };

    pub fn describe(&self) -> String {
        self.stages
            .iter()
            .map(|s| s.gl_name())
            .collect::<Vec<_>>()
            .join("; ")
    }
}

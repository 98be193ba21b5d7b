//! Which fragment program a draw runs: the technique's SPIR-V (plain or probe variant) and its
//! specialization constants.

use super::interface::*;
use super::{DrawInput, Pass};
use crate::vk::shaders;
use model::program::{LodMode, ReflectForm, Technique};
use model::texture::NormalFormat;

/// The size of the fragment program a draw would use, in SPIR-V instructions: as compiled
/// (every branch of a formulation switch counts) and specialised to the draw's constants.
pub fn fragment_instructions(input: &DrawInput) -> ProgramSize {
    let (_, module, constants) = fragment_program(input);
    ProgramSize {
        spirv: shaders::instruction_count(module),
        specialised: shaders::specialised_instruction_count(module, &constants, BOOL_CONSTANTS),
    }
}

/// The specialization constants declared `bool` in the GLSL: spirv-opt takes them as
/// true/false, not as integers.
const BOOL_CONSTANTS: &[u32] = &[
    SPEC_GUARD,
    SPEC_STAGE0_PROJECTIVE,
    SPEC_OFFSET_SCALE,
    SPEC_OFFSET_PROJECTIVE,
    SPEC_LOD_GRADIENTS,
    SPEC_SETUP_PATCH,
];

/// A program's size in SPIR-V instructions.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct ProgramSize {
    pub spirv: usize,
    /// After spirv-opt froze the specialization constants; `None` without spirv-opt.
    pub specialised: Option<usize>,
}

/// The fragment program of a technique: its SPIR-V (plain or probe variant) and its
/// specialization constants.
pub(super) fn fragment_program(
    input: &DrawInput,
) -> (&'static str, &'static [u8], Vec<(u32, i32)>) {
    let pick = |plain, probes| if input.probes { probes } else { plain };
    match input.pass {
        Some(Pass::FloorFill) => return ("floor_fill.frag", shaders::FLOOR_FILL_FRAG, vec![]),
        Some(Pass::FloorFetch) => return ("floor_fetch.frag", shaders::FLOOR_FETCH_FRAG, vec![]),
        Some(Pass::Inputs) => return ("floor_inputs.frag", shaders::FLOOR_INPUTS_FRAG, vec![]),
        Some(Pass::NoGuard | Pass::NoDecode) | None => {}
    }
    let stage0 = (SPEC_STAGE0_PROJECTIVE, i32::from(input.projective.stage0));
    let lod = (
        SPEC_LOD_GRADIENTS,
        i32::from(input.lod == LodMode::Gradients),
    );
    match input.technique {
        Technique::Reflect => {
            let format = match input.normal_format {
                NormalFormat::Rgb8 => NORMAL_FORMAT_RGB8_EXPAND,
                NormalFormat::Hilo8 | NormalFormat::Hilo16 => NORMAL_FORMAT_SIGNED_HILO16,
                NormalFormat::Rgba16f => NORMAL_FORMAT_FLOAT,
            };
            let form = match input.reflect_form {
                ReflectForm::Division | ReflectForm::Fp16 => REFLECT_FORM_DIVISION,
                ReflectForm::Normalize => REFLECT_FORM_NORMALIZE,
                ReflectForm::DivisionFree => REFLECT_FORM_DIVISION_FREE,
            };
            let format = if input.pass == Some(Pass::NoDecode) {
                NORMAL_FORMAT_FLOAT
            } else {
                format
            };
            let guard = i32::from(input.pass != Some(Pass::NoGuard));
            let constants = vec![
                (SPEC_NORMAL_FORMAT, format),
                (SPEC_REFLECT_FORM, form),
                (SPEC_GUARD, guard),
                stage0,
                lod,
            ];
            if input.reflect_form == ReflectForm::Fp16 {
                (
                    "reflect_fp16.frag",
                    pick(
                        shaders::REFLECT_FP16_FRAG,
                        shaders::REFLECT_FP16_PROBES_FRAG,
                    ),
                    constants,
                )
            } else {
                (
                    "reflect.frag",
                    pick(shaders::REFLECT_FRAG, shaders::REFLECT_PROBES_FRAG),
                    constants,
                )
            }
        }
        Technique::PerVertex => (
            "per_vertex.frag",
            pick(shaders::PER_VERTEX_FRAG, shaders::PER_VERTEX_PROBES_FRAG),
            vec![],
        ),
        Technique::Offset | Technique::OffsetScale => {
            let scale = i32::from(input.technique == Technique::OffsetScale);
            (
                "offset.frag",
                pick(shaders::OFFSET_FRAG, shaders::OFFSET_PROBES_FRAG),
                vec![
                    (SPEC_OFFSET_SCALE, scale),
                    stage0,
                    (SPEC_OFFSET_PROJECTIVE, i32::from(input.projective.offset)),
                    lod,
                ],
            )
        }
        Technique::DotTexture2d => (
            "dot_texture_2d.frag",
            pick(
                shaders::DOT_TEXTURE_2D_FRAG,
                shaders::DOT_TEXTURE_2D_PROBES_FRAG,
            ),
            vec![stage0, lod],
        ),
    }
}

pub(super) fn uses_push_constants(t: Technique) -> bool {
    // A floor program declares no push constants, but the offset techniques' layout does: the
    // push is harmless there, so only the technique decides.
    matches!(t, Technique::Offset | Technique::OffsetScale)
}

/// The vertex program: the pass-through, or the GPU set-up (plain or probe variant) specialised
/// to the technique and to whether it evaluates the patch.
pub(super) fn vertex_program(input: &DrawInput) -> (&'static str, &'static [u8], Vec<(u32, i32)>) {
    let Some(setup) = &input.setup else {
        return ("texture_shader.vert", shaders::TEXTURE_SHADER_VERT, vec![]);
    };
    let technique = match input.technique {
        Technique::Reflect => SETUP_REFLECT,
        Technique::PerVertex => SETUP_PER_VERTEX,
        Technique::Offset | Technique::OffsetScale => SETUP_OFFSET,
        Technique::DotTexture2d => SETUP_DOT_TEXTURE_2D,
    };
    let constants = vec![
        (SPEC_SETUP_TECHNIQUE, technique),
        (SPEC_SETUP_PATCH, i32::from(setup.patch)),
    ];
    if setup.probe {
        ("setup.vert.probes", shaders::SETUP_PROBES_VERT, constants)
    } else {
        ("setup.vert", shaders::SETUP_VERT, constants)
    }
}

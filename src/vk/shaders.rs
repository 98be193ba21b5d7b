//! SPIR-V compiled by build.rs from glsl/, embedded in the binary.

use anyhow::{Context as _, Result};
use ash::vk;

use super::context::Context;

macro_rules! spirv {
    ($file:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $file, ".spv"))
    };
}

pub const TEXTURE_SHADER_VERT: &[u8] = spirv!("texture_shader.vert");
pub const REFLECT_FRAG: &[u8] = spirv!("reflect.frag");
pub const REFLECT_FP16_FRAG: &[u8] = spirv!("reflect_fp16.frag");
pub const PER_VERTEX_FRAG: &[u8] = spirv!("per_vertex.frag");
pub const OFFSET_FRAG: &[u8] = spirv!("offset.frag");
pub const DOT_TEXTURE_2D_FRAG: &[u8] = spirv!("dot_texture_2d.frag");
pub const FLOOR_FILL_FRAG: &[u8] = spirv!("floor_fill.frag");
pub const FLOOR_FETCH_FRAG: &[u8] = spirv!("floor_fetch.frag");

// The probe variants (compiled with PROBES defined).
pub const REFLECT_PROBES_FRAG: &[u8] = spirv!("reflect.frag.probes");
pub const REFLECT_FP16_PROBES_FRAG: &[u8] = spirv!("reflect_fp16.frag.probes");
pub const PER_VERTEX_PROBES_FRAG: &[u8] = spirv!("per_vertex.frag.probes");
pub const OFFSET_PROBES_FRAG: &[u8] = spirv!("offset.frag.probes");
pub const DOT_TEXTURE_2D_PROBES_FRAG: &[u8] = spirv!("dot_texture_2d.frag.probes");

/// Instructions in the function bodies of a SPIR-V module (from the first OpFunction on): a
/// size measure of a program for the benchmark.
pub fn instruction_count(bytes: &[u8]) -> usize {
    const OP_FUNCTION: u32 = 54;
    let Ok(words) = ash::util::read_spv(&mut std::io::Cursor::new(bytes)) else {
        return 0;
    };
    let mut at = 5; // the header
    let (mut count, mut in_body) = (0, false);
    while at < words.len() {
        let (length, opcode) = ((words[at] >> 16) as usize, words[at] & 0xffff);
        in_body |= opcode == OP_FUNCTION;
        count += usize::from(in_body);
        at += length.max(1);
    }
    count
}

/// A shader module from embedded SPIR-V. `read_spv` also fixes the 4-byte alignment that a
/// `&[u8]` from `include_bytes!` does not guarantee.
pub fn create_module(ctx: &Context, name: &str, bytes: &[u8]) -> Result<vk::ShaderModule> {
    let words = ash::util::read_spv(&mut std::io::Cursor::new(bytes))
        .with_context(|| format!("{name}: embedded SPIR-V is malformed"))?;
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    unsafe { ctx.device.create_shader_module(&info, None) }
        .with_context(|| format!("vkCreateShaderModule {name}"))
}

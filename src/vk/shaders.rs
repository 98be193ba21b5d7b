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
pub const SETUP_VERT: &[u8] = spirv!("setup.vert");
pub const SETUP_PROBES_VERT: &[u8] = spirv!("setup.vert.probes");
pub const REFLECT_FRAG: &[u8] = spirv!("reflect.frag");
pub const REFLECT_FP16_FRAG: &[u8] = spirv!("reflect_fp16.frag");
pub const PER_VERTEX_FRAG: &[u8] = spirv!("per_vertex.frag");
pub const OFFSET_FRAG: &[u8] = spirv!("offset.frag");
pub const DOT_TEXTURE_2D_FRAG: &[u8] = spirv!("dot_texture_2d.frag");
pub const FLOOR_FILL_FRAG: &[u8] = spirv!("floor_fill.frag");
pub const FLOOR_FETCH_FRAG: &[u8] = spirv!("floor_fetch.frag");
pub const FLOOR_INPUTS_FRAG: &[u8] = spirv!("floor_inputs.frag");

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

/// Instructions left once the specialization constants are frozen to `constants` and the
/// module optimised (spirv-opt `--set-spec-const-default-value --freeze-spec-const
/// --fold-spec-const-op-composite -O`): close to what a driver compiles, with the dead
/// branches of the other formulations gone. `None` without spirv-opt (package spirv-tools).
/// `bools` names the constants declared bool, which spirv-opt wants as true/false.
pub fn specialised_instruction_count(
    bytes: &[u8],
    constants: &[(u32, i32)],
    bools: &[u32],
) -> Option<usize> {
    let values: Vec<String> = constants
        .iter()
        .map(|&(id, v)| match bools.contains(&id) {
            true => format!("{id}:{}", v != 0),
            false => format!("{id}:{v}"),
        })
        .collect();
    let dir = std::env::temp_dir();
    let unique = format!("reflectbump-{}-{:p}", std::process::id(), bytes.as_ptr());
    let (input, output) = (
        dir.join(format!("{unique}.spv")),
        dir.join(format!("{unique}.opt.spv")),
    );
    std::fs::write(&input, bytes).ok()?;
    let mut command = std::process::Command::new("spirv-opt");
    if !values.is_empty() {
        command.args(["--set-spec-const-default-value", &values.join(" ")]);
    }
    let status = command
        .args([
            "--freeze-spec-const",
            "--fold-spec-const-op-composite",
            "-O",
        ])
        .arg(&input)
        .arg("-o")
        .arg(&output)
        .stderr(std::process::Stdio::null())
        .status();
    let optimised = std::fs::read(&output);
    let _ = std::fs::remove_file(&input);
    let _ = std::fs::remove_file(&output);
    match (status, optimised) {
        (Ok(s), Ok(b)) if s.success() => Some(instruction_count(&b)),
        _ => None,
    }
}

/// The environment variable naming a folder of SPIR-V that replaces the embedded modules: a
/// file `<name>.spv` there (the names build.rs writes: `reflect.frag.spv`,
/// `reflect.frag.probes.spv`, ...) is used in place of the embedded module of that name. This is
/// how the planted-bug tests run wrong programs through the very binary users run, and how a
/// driver team checks its own rewrite of a program against the model.
pub const SPIRV_DIR_VAR: &str = "REFLECTBUMP_SPIRV_DIR";

/// Every embedded module by the name build.rs gives it (and `REFLECTBUMP_SPIRV_DIR` uses).
pub const MODULES: &[(&str, &[u8])] = &[
    ("texture_shader.vert", TEXTURE_SHADER_VERT),
    ("setup.vert", SETUP_VERT),
    ("setup.vert.probes", SETUP_PROBES_VERT),
    ("reflect.frag", REFLECT_FRAG),
    ("reflect_fp16.frag", REFLECT_FP16_FRAG),
    ("per_vertex.frag", PER_VERTEX_FRAG),
    ("offset.frag", OFFSET_FRAG),
    ("dot_texture_2d.frag", DOT_TEXTURE_2D_FRAG),
    ("floor_fill.frag", FLOOR_FILL_FRAG),
    ("floor_fetch.frag", FLOOR_FETCH_FRAG),
    ("floor_inputs.frag", FLOOR_INPUTS_FRAG),
    ("reflect.frag.probes", REFLECT_PROBES_FRAG),
    ("reflect_fp16.frag.probes", REFLECT_FP16_PROBES_FRAG),
    ("per_vertex.frag.probes", PER_VERTEX_PROBES_FRAG),
    ("offset.frag.probes", OFFSET_PROBES_FRAG),
    ("dot_texture_2d.frag.probes", DOT_TEXTURE_2D_PROBES_FRAG),
];

/// What a `REFLECTBUMP_SPIRV_DIR` folder replaces.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Overrides {
    pub dir: std::path::PathBuf,
    /// The modules whose bytes differ from the embedded ones: the programs a run changes.
    pub replaced: Vec<String>,
    /// Files that are byte for byte the embedded module: they change nothing.
    pub identical: Vec<String>,
}

/// The modules `REFLECTBUMP_SPIRV_DIR` replaces, so a run can say which programs it changed.
/// A `.spv` file that names no module is an error: a misnamed file would otherwise be ignored
/// and the run would test the embedded program while claiming to test the replacement.
pub fn overridden_modules() -> Result<Option<Overrides>> {
    let Some(dir) = std::env::var_os(SPIRV_DIR_VAR).map(std::path::PathBuf::from) else {
        return Ok(None);
    };
    let entries = std::fs::read_dir(&dir)
        .with_context(|| format!("{SPIRV_DIR_VAR}: cannot read the folder {}", dir.display()))?;
    let mut out = Overrides {
        dir: dir.clone(),
        replaced: Vec::new(),
        identical: Vec::new(),
    };
    for entry in entries {
        let path = entry?.path();
        let file = path.file_name().unwrap_or_default().to_string_lossy();
        let Some(name) = file.strip_suffix(".spv") else {
            continue;
        };
        let Some((_, embedded)) = MODULES.iter().find(|(m, _)| *m == name) else {
            let known: Vec<&str> = MODULES.iter().map(|(m, _)| *m).collect();
            anyhow::bail!(
                "{SPIRV_DIR_VAR}: {} names no shader module; rename it to one of {}.spv",
                path.display(),
                known.join(".spv, ")
            );
        };
        let bytes = std::fs::read(&path)
            .with_context(|| format!("{SPIRV_DIR_VAR}: cannot read {}", path.display()))?;
        match bytes == *embedded {
            true => out.identical.push(name.to_string()),
            false => out.replaced.push(name.to_string()),
        }
    }
    out.replaced.sort();
    out.identical.sort();
    Ok(Some(out))
}

/// The replacement for module `name`, if `REFLECTBUMP_SPIRV_DIR` holds one.
fn override_for(name: &str) -> Result<Option<Vec<u8>>> {
    let Some(dir) = std::env::var_os(SPIRV_DIR_VAR) else {
        return Ok(None);
    };
    let path = std::path::Path::new(&dir).join(format!("{name}.spv"));
    match std::fs::read(&path) {
        Ok(bytes) => Ok(Some(bytes)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => {
            Err(e).with_context(|| format!("{SPIRV_DIR_VAR}: cannot read {}", path.display()))
        }
    }
}

/// A shader module from embedded SPIR-V, or its replacement from `REFLECTBUMP_SPIRV_DIR`.
/// `read_spv` also fixes the 4-byte alignment that a `&[u8]` from `include_bytes!` does not
/// guarantee.
pub fn create_module(ctx: &Context, name: &str, embedded: &[u8]) -> Result<vk::ShaderModule> {
    let replacement = override_for(name)?;
    let (bytes, origin) = match &replacement {
        Some(b) => (b.as_slice(), format!("{name} from {SPIRV_DIR_VAR}")),
        None => (embedded, format!("{name} (embedded)")),
    };
    let words = ash::util::read_spv(&mut std::io::Cursor::new(bytes))
        .with_context(|| format!("{origin}: the SPIR-V is malformed"))?;
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    // SAFETY: the create info and what it points to outlive the call; the parent is alive.
    unsafe { ctx.device.create_shader_module(&info, None) }
        .with_context(|| format!("vkCreateShaderModule {origin}"))
}

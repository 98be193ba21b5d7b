//! Compiles every `glsl/*.vert` and `glsl/*.frag` to SPIR-V in OUT_DIR with shaderc, so the
//! binary embeds its shaders and needs nothing at run time but the Vulkan loader.

use std::path::{Path, PathBuf};

fn main() {
    record_commit();
    let glsl = Path::new("glsl");
    let include_dir = glsl.join("include");
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed={}", glsl.display());
    for entry in std::fs::read_dir(&include_dir).expect("glsl/include exists") {
        let path = entry.expect("readable glsl/include entry").path();
        println!("cargo:rerun-if-changed={}", path.display());
    }

    let compiler = shaderc::Compiler::new().expect("shaderc compiler");
    let mut sources: Vec<PathBuf> = std::fs::read_dir(glsl)
        .expect("glsl/ exists")
        .map(|e| e.expect("readable glsl/ entry").path())
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("vert" | "frag")
            )
        })
        .collect();
    sources.sort();

    let mut failures = Vec::new();
    for path in &sources {
        println!("cargo:rerun-if-changed={}", path.display());
        let kind = match path.extension().and_then(|e| e.to_str()) {
            Some("vert") => shaderc::ShaderKind::Vertex,
            _ => shaderc::ShaderKind::Fragment,
        };
        let text = std::fs::read_to_string(path).expect("readable shader source");
        // Fragment programs are also built with PROBES defined: the probe variant writes the
        // stages' intermediate values to extra float attachments, and the plain one stays lean.
        // The benchmark floors have no stages to probe.
        let is_floor = path
            .file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with("floor_"));
        // The GPU set-up's probe variant writes its outputs to a storage buffer.
        let is_setup = path.file_name().is_some_and(|n| n == "setup.vert");
        let probed = (kind == shaderc::ShaderKind::Fragment && !is_floor) || is_setup;
        let variants: &[Option<&str>] = if probed {
            &[None, Some("PROBES")]
        } else {
            &[None]
        };
        for &define in variants {
            let mut options = shaderc::CompileOptions::new().expect("shaderc options");
            if let Some(d) = define {
                options.add_macro_definition(d, None);
            }
            options.set_target_env(
                shaderc::TargetEnv::Vulkan,
                shaderc::EnvVersion::Vulkan1_3 as u32,
            );
            options.set_optimization_level(shaderc::OptimizationLevel::Performance);
            let include_root = include_dir.clone();
            options.set_include_callback(move |name, _kind, _from, _depth| {
                let file = include_root.join(name);
                std::fs::read_to_string(&file)
                    .map(|content| shaderc::ResolvedInclude {
                        resolved_name: file.display().to_string(),
                        content,
                    })
                    .map_err(|e| format!("{}: {e}", file.display()))
            });
            let name = path.display().to_string();
            match compiler.compile_into_spirv(&text, kind, &name, "main", Some(&options)) {
                Ok(artifact) => {
                    let file_name = path.file_name().expect("file name").to_string_lossy();
                    let suffix = if define.is_some() { ".probes" } else { "" };
                    let out = out_dir.join(format!("{file_name}{suffix}.spv"));
                    std::fs::write(&out, artifact.as_binary_u8()).expect("write SPIR-V");
                }
                // shaderc's message already carries file:line: pass it on unchanged.
                Err(e) => failures.push(e.to_string()),
            }
        }
    }
    if !failures.is_empty() {
        panic!("GLSL compilation failed:\n{}", failures.join("\n"));
    }
}

/// The git commit the binary is built from, as `REFLECTBUMP_COMMIT` (run.json records it):
/// `unknown` outside a git checkout. Re-run when HEAD moves (a checkout or a commit).
fn record_commit() {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=REFLECTBUMP_COMMIT={commit}");
    if let Some(dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        let dir = Path::new(&dir);
        println!("cargo:rerun-if-changed={}", dir.join("HEAD").display());
        // A missing file would re-run this script (and the GLSL compiles) on every build: the
        // branch's ref file where it exists, else the packed refs.
        let branch = git(&["symbolic-ref", "-q", "HEAD"]).map(|r| dir.join(r));
        let refs = branch
            .filter(|p| p.exists())
            .or_else(|| Some(dir.join("packed-refs")).filter(|p| p.exists()));
        if let Some(path) = refs {
            println!("cargo:rerun-if-changed={}", path.display());
        }
    }
}

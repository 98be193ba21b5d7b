//! Planted bugs: deliberately wrong variants of the GLSL, and legitimate rewrites of the same
//! mathematics, compiled with shaderc at run time and handed to the release binary through
//! `REFLECTBUMP_SPIRV_DIR`, so they go through exactly the path users run (`conform`, isolated
//! workers, validation on). The normal binary carries none of them.
//!
//! Used by tests/planted_bugs.rs (a few cases per variant) and examples/planted_bugs.rs (the
//! whole case tree per variant: the catch matrix in docs/conformance.md).

#![allow(dead_code)] // each user takes a different part

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

/// One edit of one GLSL file.
pub struct Variant {
    pub name: &'static str,
    /// What the edit does, in words.
    pub what: &'static str,
    /// The file under glsl/ and the exact text replaced (it must occur exactly once).
    pub file: &'static str,
    pub from: &'static str,
    pub to: &'static str,
    /// For a planted bug, the stage a Fail must name; `None` for a legitimate rewrite, which
    /// must pass.
    pub stage: Option<&'static str>,
    /// The cases tests/planted_bugs.rs runs it on (a regex for `conform --filter`).
    pub quick_filter: &'static str,
}

const TS: &str = "include/texture_shader.glsl";
const RP: &str = "include/reflect_program.glsl";
const SV: &str = "setup.vert";

/// At least one wrong program per technique and per stage, then the rewrites that must pass.
pub const VARIANTS: &[Variant] = &[
    Variant {
        name: "reflect-no-factor-2",
        what: "R = (N.E)/(N.N) N - E: the reflect stage's factor 2 dropped",
        file: TS,
        from: "float k = 2.0 * dot(n, e) / dot(n, n);",
        to: "float k = dot(n, e) / dot(n, n);",
        stage: Some("lookup"),
        quick_filter: r"^reflect\.torus\.hilo16\.linear\.64$",
    },
    Variant {
        name: "reflect-sign-flipped",
        what: "R = E - 2 (N.E)/(N.N) N: the reflected vector negated",
        file: TS,
        from: "return k * n - e;",
        to: "return e - k * n;",
        stage: Some("lookup"),
        quick_filter: r"^reflect\.quad\.rgb8\.linear\.64$",
    },
    Variant {
        name: "texel-rows-swapped",
        what: "n' = (row 2 . n, row 1 . n, row 3 . n): the texel matrix's first two rows swapped",
        file: RP,
        from: "vec3 n_prime = vec3(dot(tc1.xyz, n), dot(tc2.xyz, n), dot(tc3.xyz, n));",
        to: "vec3 n_prime = vec3(dot(tc2.xyz, n), dot(tc1.xyz, n), dot(tc3.xyz, n));",
        stage: Some("dots"),
        quick_filter: r"^reflect\.torus\.rgb8\.linear\.64$",
    },
    Variant {
        name: "eye-negated",
        what: "e = -(q1, q2, q3): the eye vector with the wrong sign",
        file: RP,
        from: "vec3 e = vec3(tc1.w, tc2.w, tc3.w);",
        to: "vec3 e = -vec3(tc1.w, tc2.w, tc3.w);",
        stage: Some("eye"),
        quick_filter: r"^reflect\.sphere\.hilo16\.linear\.64$",
    },
    Variant {
        name: "expand-128-bias",
        what: "EXPAND_NORMAL as c 255/128 - 1 (the 128-centred convention) in place of 2c - 1",
        file: TS,
        from: "return 2.0 * c - 1.0;",
        to: "return c * (255.0 / 128.0) - 1.0;",
        stage: Some("operand"),
        quick_filter: r"^reflect\.quad\.rgb8\.linear\.64$",
    },
    Variant {
        name: "hilo-z-without-lo",
        what: "signed HILO z = sqrt(1 - hi^2): lo left out of the rebuilt third component",
        file: TS,
        from: "1.0 - hilo.x * hilo.x - hilo.y * hilo.y",
        to: "1.0 - hilo.x * hilo.x",
        stage: Some("operand"),
        quick_filter: r"^reflect\.torus\.hilo16\.linear\.64$",
    },
    Variant {
        name: "normal-map-quarter-texel",
        what: "stage 0 fetched a quarter texel off (s + 0.25/w, t + 0.25/h)",
        file: RP,
        from: "vec4 texel = texture(normal_map, stage0_coords());",
        to: "vec4 texel = texture(normal_map, stage0_coords() + 0.25 / vec2(textureSize(normal_map, 0)));",
        stage: Some("operand"),
        quick_filter: r"^reflect\.quad\.hilo16\.linear\.64$",
    },
    Variant {
        name: "cube-z-mirrored",
        what: "the cube fetched at (Rx, Ry, -Rz): a mirrored face, R itself right",
        file: RP,
        from: "out_color = texture(env_cube, r);",
        to: "out_color = texture(env_cube, r * vec3(1.0, 1.0, -1.0));",
        stage: Some("colour"),
        quick_filter: r"^reflect\.sphere\.rgb8\.linear\.64$",
    },
    Variant {
        name: "per-vertex-x-mirrored",
        what: "per-vertex reflection mapping fetched at (-s, t, r)",
        file: "per_vertex.frag",
        from: "out_color = texture(env_cube, tc0.xyz);",
        to: "out_color = texture(env_cube, tc0.xyz * vec3(-1.0, 1.0, 1.0));",
        stage: Some("colour"),
        quick_filter: r"^per-vertex\.torus\.cube\.linear\.64$",
    },
    Variant {
        name: "offset-matrix-transposed",
        what: "A (ds, dt) with A transposed (mat2(a.xz, a.yw)): the column-major mistake",
        file: TS,
        from: "return st + mat2(a.xy, a.zw) * dsdt;",
        to: "return st + mat2(a.xz, a.yw) * dsdt;",
        stage: Some("lookup"),
        quick_filter: r"^offset\.quad\.dsdt8\.linear\.64\.matrix-rot30$",
    },
    Variant {
        name: "dsdt-quarter-texel",
        what: "the DSDT map fetched a quarter texel off",
        file: "offset.frag",
        from: "vec2 dsdt = texture(dsdt_map, st0).xy;",
        to: "vec2 dsdt = texture(dsdt_map, st0 + 0.25 / vec2(textureSize(dsdt_map, 0))).xy;",
        stage: Some("operand"),
        quick_filter: r"^offset\.sphere\.dsdt8\.linear\.64$",
    },
    Variant {
        name: "offset-scale-without-bias",
        what: "OFFSET_TEXTURE_2D_SCALE's factor clamp(scale mag) without the bias",
        file: TS,
        from: "return clamp(bias + scale * mag, 0.0, 1.0);",
        to: "return clamp(scale * mag, 0.0, 1.0);",
        stage: Some("colour"),
        quick_filter: r"^offset-scale\.quad\.dsdt8-mag8\.linear\.64$",
    },
    Variant {
        name: "dot-texture-2d-rows-swapped",
        what: "DOT_PRODUCT_TEXTURE_2D with its two rows swapped: (v, u) in place of (u, v)",
        file: "dot_texture_2d.frag",
        from: "vec2 uv = vec2(dot(tc1.xyz, operand), dot(tc2.xyz, operand));",
        to: "vec2 uv = vec2(dot(tc2.xyz, operand), dot(tc1.xyz, operand));",
        stage: Some("dots"),
        quick_filter: r"^dot-texture-2d\.torus\.dsdt8-one\.linear\.64$",
    },
    Variant {
        name: "stage0-divide-skipped",
        what: "stage 0's TEXTURE_2D fetched at (s, t) where q != 1 asks for (s/q, t/q)",
        file: "include/stage_inputs.glsl",
        from: "return stage0_projective ? tc0.xy / tc0.w : tc0.xy;",
        to: "return tc0.xy;",
        stage: Some("operand"),
        quick_filter: r"^example\.vertices-projective$",
    },
    Variant {
        name: "offset-divide-skipped",
        what: "OFFSET_PROJECTIVE_TEXTURE_2D's base (s, t) left undivided by q",
        file: "offset.frag",
        from: "vec2 base = offset_projective ? tc1.xy / tc1.w : tc1.xy;",
        to: "vec2 base = tc1.xy;",
        stage: Some("lookup"),
        quick_filter: r"^peer\.wine-d3d9-texbem-projected$",
    },
    Variant {
        name: "setup-modelview-for-normals",
        what: "the GPU set-up carries normals with M in place of M^-T (per-vertex r, sphere map)",
        file: SV,
        from: "vec3 n_eye = u.normal_matrix * s.n;",
        to: "vec3 n_eye = mat3(u.modelview) * s.n;",
        stage: Some("vertex"),
        quick_filter: r"^per-vertex\.torus\.cube\.linear\.64\.gpu-setup$|^offset\.sphere\.dsdt8\.linear\.64\.gpu-setup$",
    },
    Variant {
        name: "setup-texel-matrix-modelview",
        what: "the GPU set-up's texel matrix C M S in place of C M^-T S",
        file: SV,
        from: "mat3 cn = u.to_cube * u.normal_matrix;",
        to: "mat3 cn = u.to_cube * mat3(u.modelview);",
        stage: Some("vertex"),
        quick_filter: r"^reflect\.torus\.rgb8\.linear\.64\.gpu-setup$|^reflect\.quad\.rgb8\.linear\.64\.gpu-setup$",
    },
    Variant {
        name: "setup-eye-negated",
        what: "the GPU set-up's eye vector e = +C p_eye",
        file: SV,
        from: "vec3 e = -(u.to_cube * eye.xyz);",
        to: "vec3 e = u.to_cube * eye.xyz;",
        stage: Some("vertex"),
        quick_filter: r"^reflect\.sphere\.rgb8\.linear\.64\.gpu-setup$",
    },
    Variant {
        name: "setup-patch-derivative-without-3",
        what: "the patch's basis derivative without the factor 3 of its middle terms (d/dx of x s^2 for 3 x s^2)",
        file: SV,
        from: "return vec4(-3.0 * s * s, 3.0 * s * s - 6.0 * x * s, 6.0 * x * s - 3.0 * x * x, 3.0 * x * x);",
        to: "return vec4(-3.0 * s * s, s * s - 2.0 * x * s, 2.0 * x * s - x * x, 3.0 * x * x);",
        stage: Some("vertex"),
        quick_filter: r"^reflect\.patch\.rgb8\.linear\.64\.gpu-setup$|^per-vertex\.patch\.cube\.linear\.64\.gpu-setup$",
    },
    Variant {
        name: "guard-fallback-sign",
        what: "the defined-behaviour guard falls back to +E instead of -E",
        file: TS,
        from: "vec3 fallback = mix(vec3(0.0, 0.0, -1.0), -e, bvec3(usable_direction(-e)));",
        to: "vec3 fallback = mix(vec3(0.0, 0.0, -1.0), e, bvec3(usable_direction(e)));",
        stage: Some("lookup"),
        quick_filter: r"^hard\.zero-normal\.division$",
    },
    Variant {
        name: "cube-lod-bias",
        what: "the cube lookup with a LOD bias of +1: every level one too coarse",
        file: RP,
        from: "    out_color = texture(env_cube, r);",
        to: "    out_color = texture(env_cube, r, 1.0);",
        stage: Some("lookup"),
        quick_filter: r"^reflect\.sphere\.hilo16\.linear-mipmap-linear\.64\.flat-bumps$|^reflect\.torus\.hilo16\.linear-mipmap-nearest\.64\.flat-bumps$",
    },
    Variant {
        name: "cube-lod-from-eye",
        what: "the cube's LOD from the interpolated eye vector's derivatives instead of R's",
        file: RP,
        from: "    out_color = texture(env_cube, r);",
        to: "    out_color = textureGrad(env_cube, r, dFdx(e), dFdy(e));",
        stage: Some("lookup"),
        quick_filter: r"^reflect\.torus\.hilo16\.linear-mipmap-linear\.64$|^reflect\.patch\.hilo16\.linear-mipmap-linear\.64\.flat-bumps$",
    },
    Variant {
        name: "per-vertex-lod-bias",
        what: "per-vertex reflection's cube lookup with a LOD bias of +1",
        file: "per_vertex.frag",
        from: "    out_color = texture(env_cube, tc0.xyz);",
        to: "    out_color = texture(env_cube, tc0.xyz, 1.0);",
        stage: Some("lookup"),
        quick_filter: r"^per-vertex\.(sphere|torus)\.cube\.linear-mipmap-linear\.64$",
    },
    Variant {
        name: "gradients-implicit",
        what: "lod = gradients drawn with implicit LOD: the cube lookup's texture(r) in the textureGrad branch",
        file: RP,
        from: "        out_color = textureGrad(env_cube, r, r_gradient(n, dn_x, n_prime, e, replaced, true),\n                                r_gradient(n, dn_y, n_prime, e, replaced, false));",
        to: "        out_color = texture(env_cube, r);",
        stage: Some("lookup"),
        quick_filter: r"^hard\.lod\.gradients-bumps$",
    },
    Variant {
        name: "gradients-rows-held-fixed",
        what: "lod = gradients with the texel-matrix rows' change left out of dN (dR from the eye's change alone)",
        file: RP,
        from: "vec3 rows_change = vec3(dot(d1.xyz, n), dot(d2.xyz, n), dot(d3.xyz, n));",
        to: "vec3 rows_change = vec3(0.0);",
        stage: Some("lookup"),
        quick_filter: r"^hard\.lod\.gradients-bumps$|^reflect\.(sphere|patch)\.hilo16\.linear-mipmap-linear\.64\.lod-gradients$",
    },
    Variant {
        name: "gradients-normal-held-fixed",
        what: "lod = gradients with the fetched normal's change left out of dR (the normal map's bumps no longer raise the cube's LOD)",
        file: RP,
        from: "vec3 normal_change = vec3(dot(tc1.xyz, dn), dot(tc2.xyz, dn), dot(tc3.xyz, dn));",
        to: "vec3 normal_change = vec3(0.0);",
        stage: Some("lookup"),
        // At 64 x 64 the sphere's quads are coarse enough that the λ the spec allows there
        // (vertex snapping tilts each quad's derivatives) holds the missing term; the bumps
        // case at its own size, and every lod-gradients scene at 256 (the catch matrix),
        // fail.
        quick_filter: r"^hard\.lod\.gradients-bumps$",
    },
    Variant {
        name: "offset-gradients-of-stage0",
        what: "lod = gradients on the offset stage with the derivatives of stage 0's coordinates instead of the offset stage's own",
        file: "offset.frag",
        from: "env = textureGrad(env_map, st, dFdx(base) + a * ddsdt_x, dFdy(base) + a * ddsdt_y);",
        to: "env = textureGrad(env_map, st, dFdx(st0) + a * ddsdt_x, dFdy(st0) + a * ddsdt_y);",
        stage: Some("lookup"),
        quick_filter: r"^hard\.lod\.gradients-offset-sphere$",
    },
    // Legitimate rewrites: the same mathematics, other roundings. They must pass.
    Variant {
        name: "rewrite-explicit-gradients",
        what: "the cube lookup with R's own screen derivatives as explicit gradients, textureGrad(r, dFdx(r), dFdy(r))",
        file: RP,
        from: "    out_color = texture(env_cube, r);",
        to: "    out_color = textureGrad(env_cube, r, dFdx(r), dFdy(r));",
        stage: None,
        quick_filter: r"^reflect\.(torus|sphere)\.hilo16\.linear-mipmap-linear\.64(\.flat-bumps)?$",
    },
    Variant {
        name: "rewrite-gradient-quotient-rule",
        what: "lod = gradients with dk by the quotient rule over (N.N)^2 instead of through k",
        file: TS,
        from: "float dk = 2.0 * (dot(dn, e) + dot(n, de) - k * dot(n, dn)) / nn;",
        to: "float dk = (2.0 * (dot(dn, e) + dot(n, de)) * nn - 4.0 * dot(n, e) * dot(n, dn)) / (nn * nn);",
        stage: None,
        quick_filter: r"^hard\.lod\.gradients-bumps$|^reflect\.(torus|sphere)\.hilo16\.linear-mipmap-linear\.64\.lod-gradients$",
    },
    Variant {
        name: "rewrite-fma",
        what: "k n - e as one fused multiply-add, fma(k, n, -e)",
        file: TS,
        from: "return k * n - e;",
        to: "return fma(vec3(k), n, -e);",
        stage: None,
        quick_filter: r"^reflect\.torus\.hilo16\.linear\.64$|^hard\.grazing\.division$",
    },
    Variant {
        name: "rewrite-division-last",
        what: "R = (2 (N.E) N - (N.N) E) / (N.N): the division moved to the end",
        file: TS,
        from: "float k = 2.0 * dot(n, e) / dot(n, n);\n    return k * n - e;",
        to: "return (2.0 * dot(n, e) * n - dot(n, n) * e) / dot(n, n);",
        stage: None,
        quick_filter: r"^reflect\.sphere\.rgb8\.linear\.64$|^hard\.grazing\.division$",
    },
    Variant {
        name: "rewrite-branchy-guard",
        what: "the guard as two if statements (the form before it was made branch-free)",
        file: TS,
        from: "    vec3 fallback = mix(vec3(0.0, 0.0, -1.0), -e, bvec3(usable_direction(-e)));\n    return mix(fallback, r, bvec3(usable_direction(r)));",
        to: "    if (!usable_direction(r)) {\n        r = -e;\n    }\n    if (!usable_direction(r)) {\n        r = vec3(0.0, 0.0, -1.0);\n    }\n    return r;",
        stage: None,
        quick_filter: r"^hard\.zero-normal\.division$|^hard\.zero-eye\.division$|^reflect\.torus\.hilo16\.linear\.64$",
    },
    Variant {
        name: "rewrite-patch-derivative-scaled",
        what: "the patch's derivatives without their common factor 3: the frame is normalised, so the scale cancels",
        file: SV,
        from: "return vec4(-3.0 * s * s, 3.0 * s * s - 6.0 * x * s, 6.0 * x * s - 3.0 * x * x, 3.0 * x * x);",
        to: "return vec4(-s * s, s * s - 2.0 * x * s, 2.0 * x * s - x * x, x * x);",
        stage: None,
        quick_filter: r"^reflect\.patch\.rgb8\.linear\.64\.gpu-setup$",
    },
    Variant {
        name: "rewrite-texel-rows-transposed",
        what: "the GPU set-up's texel-matrix rows as the columns of transpose(C M^-T [T B N])",
        file: SV,
        from: "vec3 tt = cn * s.t;\n        vec3 bb = cn * s.b;\n        vec3 nn = cn * s.n;\n        tc1 = vec4(tt.x, bb.x, nn.x, e.x);\n        tc2 = vec4(tt.y, bb.y, nn.y, e.y);\n        tc3 = vec4(tt.z, bb.z, nn.z, e.z);",
        to: "mat3 rows = transpose(cn * mat3(s.t, s.b, s.n));\n        tc1 = vec4(rows[0], e.x);\n        tc2 = vec4(rows[1], e.y);\n        tc3 = vec4(rows[2], e.z);",
        stage: None,
        quick_filter: r"^reflect\.torus\.rgb8\.linear\.64\.gpu-setup$",
    },
    Variant {
        name: "rewrite-normalized-lookup",
        what: "the cube fetched at normalize(R): a cube lookup does not depend on the length of R",
        file: RP,
        from: "out_color = texture(env_cube, r);",
        to: "out_color = texture(env_cube, normalize(r));",
        stage: None,
        quick_filter: r"^reflect\.quad\.hilo16\.linear\.64$",
    },
];

/// The cases that draw with the variant's file, as a `conform --filter`; `None` for every
/// case. Only the `.gpu-setup` cases run glsl/setup.vert: every other case draws exactly what it
/// draws without the variant.
pub fn cases_reading(v: &Variant) -> Option<&'static str> {
    (v.file == SV).then_some("gpu-setup")
}

pub fn variant(name: &str) -> &'static Variant {
    VARIANTS
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no planted variant {name:?}"))
}

/// The release binary the catch-matrix examples run, built beforehand with `cargo build
/// --release` (an example cannot name the binary target as the tests' CARGO_BIN_EXE does).
pub fn release_exe() -> PathBuf {
    let exe = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/release/reflectbump");
    assert!(
        exe.exists(),
        "build the release binary first: cargo build --release"
    );
    exe
}

fn glsl_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl")
}

/// The files under glsl/ that `source` includes, transitively (as `include/<name>`).
fn includes(text: &str, out: &mut BTreeSet<String>) {
    for line in text.lines() {
        let Some(rest) = line.trim().strip_prefix("#include \"") else {
            continue;
        };
        let name = format!("include/{}", rest.trim_end_matches('"'));
        if out.insert(name.clone()) {
            let included = std::fs::read_to_string(glsl_dir().join(&name)).unwrap();
            includes(&included, out);
        }
    }
}

/// Compiles, as build.rs does, every program that reads the variant's file (plain and probe
/// variants), with the edit applied: (module name, SPIR-V) for each.
pub fn compile_all(v: &Variant) -> Vec<(String, Vec<u8>)> {
    let original = std::fs::read_to_string(glsl_dir().join(v.file)).unwrap();
    assert_eq!(
        original.matches(v.from).count(),
        1,
        "{}: {:?} must occur exactly once in glsl/{}",
        v.name,
        v.from,
        v.file
    );
    let edited = original.replace(v.from, v.to);
    let read = |name: &str| -> String {
        if name == v.file {
            edited.clone()
        } else {
            std::fs::read_to_string(glsl_dir().join(name)).unwrap()
        }
    };
    let compiler = shaderc::Compiler::new().expect("shaderc");
    let mut written = Vec::new();
    let mut programs: Vec<String> = std::fs::read_dir(glsl_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".frag") || n == "setup.vert")
        .collect();
    programs.sort();
    for program in programs {
        let text = read(&program);
        let mut deps = BTreeSet::new();
        includes(&text, &mut deps);
        if program != v.file && !deps.contains(v.file) {
            continue;
        }
        let kind = if program.ends_with(".vert") {
            shaderc::ShaderKind::Vertex
        } else {
            shaderc::ShaderKind::Fragment
        };
        for probes in [false, true] {
            let mut options = shaderc::CompileOptions::new().unwrap();
            if probes {
                options.add_macro_definition("PROBES", None);
            }
            options.set_target_env(
                shaderc::TargetEnv::Vulkan,
                shaderc::EnvVersion::Vulkan1_3 as u32,
            );
            options.set_optimization_level(shaderc::OptimizationLevel::Performance);
            let edited = edited.clone();
            let file = v.file;
            options.set_include_callback(move |name, _, _, _| {
                let rel = format!("include/{name}");
                let content = if rel == file {
                    edited.clone()
                } else {
                    std::fs::read_to_string(glsl_dir().join(&rel)).map_err(|e| e.to_string())?
                };
                Ok(shaderc::ResolvedInclude {
                    resolved_name: rel,
                    content,
                })
            });
            let spv = compiler
                .compile_into_spirv(&text, kind, &program, "main", Some(&options))
                .unwrap_or_else(|e| panic!("{}: {program}: {e}", v.name));
            let module = format!("{program}{}", if probes { ".probes" } else { "" });
            written.push((module, spv.as_binary_u8().to_vec()));
        }
    }
    assert!(
        !written.is_empty(),
        "{}: no program reads {}",
        v.name,
        v.file
    );
    written
}

/// The embedded module of that name; `None` for a probe build build.rs does not embed (the
/// floor passes have no probes), which no run loads.
pub fn embedded(module: &str) -> Option<&'static [u8]> {
    reflectbump::vk::shaders::MODULES
        .iter()
        .find(|(m, _)| *m == module)
        .map(|(_, bytes)| *bytes)
}

/// Writes into `dir` the variant's modules whose SPIR-V differs from the embedded module (a
/// program that includes the edited file without using the edited line compiles to the same
/// bytes, and replacing it would change nothing); returns their names. At least one must
/// differ: an edit the compiler erases would make "the rewrite passes" prove nothing.
pub fn compile(v: &Variant, dir: &Path) -> Vec<String> {
    std::fs::create_dir_all(dir).unwrap();
    let mut written = Vec::new();
    for (module, spv) in compile_all(v) {
        if embedded(&module).is_some_and(|e| e != spv.as_slice()) {
            std::fs::write(dir.join(format!("{module}.spv")), &spv).unwrap();
            written.push(module);
        }
    }
    assert!(
        !written.is_empty(),
        "{}: every module compiles to the embedded bytes",
        v.name
    );
    written
}

/// One case's outcome as `conform --json` reports it.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub status: String,
    pub stage: String,
}

/// Runs `reflectbump --validation conform` (isolated workers, the default) with the
/// variant's SPIR-V; returns the exit code and every case's outcome, and checks that the run
/// says it replaced exactly the modules in `spirv`.
pub fn conform(
    exe: &Path,
    spirv: &Path,
    out: &Path,
    extra: &[&str],
) -> (Option<i32>, BTreeMap<String, Outcome>) {
    let json = out.join("results.json");
    let status = Command::new(exe)
        .args(["--validation", "conform"])
        .args(extra)
        .arg(format!("--out={}", out.display()))
        .arg(format!("--json={}", json.display()))
        .env("REFLECTBUMP_SPIRV_DIR", spirv)
        .stdout(std::process::Stdio::null())
        .status()
        .expect("run reflectbump");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("results.json")).unwrap();
    let mut files: Vec<String> = std::fs::read_dir(spirv)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            name.strip_suffix(".spv").map(str::to_string)
        })
        .collect();
    files.sort();
    let replaced: Vec<String> = doc["shaders"]["replaced"]
        .as_array()
        .unwrap_or_else(|| panic!("the run names no replaced module: {}", doc["shaders"]))
        .iter()
        .map(|m| m.as_str().unwrap().to_string())
        .collect();
    assert_eq!(replaced, files, "the modules the run replaced");
    let cases = doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["name"].as_str().unwrap().to_string(),
                Outcome {
                    status: c["status"].as_str().unwrap().to_string(),
                    stage: c["failing_stage"].as_str().unwrap_or("").to_string(),
                },
            )
        })
        .collect();
    (status.code(), cases)
}

//! The case tree: what each case runs and its stable dotted name, selection by regex and
//! shard, and scene files as cases.

use std::path::Path;

use anyhow::Result;

use crate::scene::{BumpScale, Scene, Setup};
use crate::stability::{Hard, Sweep};
use model::program::{LodMode, ReflectForm, Technique};
use model::texture::NormalFormat;
use model::{Filter, MipMode, TextureFilter};

/// What a case runs.
#[derive(Clone, Debug)]
pub enum CaseKind {
    /// A scene, GPU against the model, colours and probes.
    Scene(Box<Scene>),
    /// A scene file built into the binary (`peer.*`, `example.*`), parsed only when the case
    /// needs its scene: a worker builds the whole case tree, and the large ported files cost
    /// about 0.1 s to parse each time.
    SceneFile(&'static str),
    /// An exhaustive or random sweep of a normal encoding.
    Sweep(Sweep),
    /// A named hard case in one formulation of the reflect stage.
    Hard(Hard, ReflectForm),
    /// Directions on cube edges and corners: the face the device picks must be allowed.
    CubeTies,
    /// M^-T in f32 against f64 for near-singular modelviews (CPU only).
    NearSingular,
}

/// One case: what it runs and its stable name.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    pub kind: CaseKind,
}

impl Case {
    pub fn scene(&self) -> Option<std::borrow::Cow<'_, Scene>> {
        match &self.kind {
            CaseKind::Scene(s) => Some(std::borrow::Cow::Borrowed(s)),
            CaseKind::SceneFile(text) => Some(std::borrow::Cow::Owned(built_in_scene(text))),
            _ => None,
        }
    }
}

/// A built-in scene file's scene. The files are part of the build, and `tests/ported.rs` runs
/// every one, so one that does not parse is a bug of this project.
fn built_in_scene(text: &str) -> Scene {
    Scene::from_toml(text, Path::new("."))
        .unwrap_or_else(|e| panic!("a built-in scene file does not parse: {e:#}"))
}

/// `technique.scene.stage0-format.filter.size[.bumps]`, e.g. `reflect.torus.hilo16.linear.256`;
/// a mip-mapped scene names the filter between levels too (`linear-mipmap-linear`).
pub fn case_name(scene: &Scene) -> String {
    let format = match scene.technique {
        Technique::Reflect => scene.normal_format.name(),
        Technique::PerVertex => "cube",
        Technique::Offset => "dsdt8",
        Technique::OffsetScale => "dsdt8-mag8",
        Technique::DotTexture2d => "dsdt8-one",
    };
    let size = if scene.width == scene.height {
        scene.width.to_string()
    } else {
        format!("{}x{}", scene.width, scene.height)
    };
    let mut name = format!(
        "{}.{}.{}.{}.{}",
        scene.technique.name(),
        scene.kind().name(),
        format,
        filter_name(scene),
        size
    );
    if scene.bump != BumpScale::Normal {
        name = format!("{name}.{}-bumps", scene.bump.name());
    }
    if scene.setup == Setup::Gpu {
        name = format!("{name}.gpu-setup");
    }
    if scene.lod == LodMode::Gradients {
        name = format!("{name}.lod-gradients");
    }
    let rotation = scene.offset_matrix.rotate_degrees;
    if scene.technique.uses_offset_matrix() {
        if let Some([a1, a2, a3, a4]) = scene.offset_matrix.matrix {
            name = format!("{name}.matrix-{a1}_{a2}_{a3}_{a4}");
        } else if rotation != 0.0 {
            name = format!("{name}.matrix-rot{rotation}");
        }
    }
    name
}

/// The LOD's hard cases, mip-mapped scenes at their own sizes: where a quad's derivatives
/// cross a cube edge, explode at grazing angles, come from huge bumps, come from helpers
/// outside tiny triangles, or minify a normal map 64 times; and the chain rule's LOD on bumps
/// and on an offset sphere.
pub fn lod_hard_cases() -> Vec<Case> {
    let scene = |kind, technique, format, size| {
        let mut s = Scene::new(kind, technique, format, size, size).expect("valid by construction");
        s.mipmaps = true;
        s
    };
    use crate::scene::{MeshSpec, SceneKind};
    let mut out = Vec::new();
    // A mirrored sphere reflects the whole cube: the -Z face at its centre, the side faces
    // where R turns past 45 degrees, quads with pixels on two faces along those rings.
    let mut edge = scene(
        SceneKind::Sphere,
        Technique::PerVertex,
        NormalFormat::Rgb8,
        128,
    );
    edge.cube_size = 32;
    out.push(("face-edge", edge));
    // The sphere's silhouette: R turns fastest where the surface turns away.
    let mut grazing = scene(
        SceneKind::Sphere,
        Technique::Reflect,
        NormalFormat::Hilo16,
        128,
    );
    grazing.bump = BumpScale::Flat;
    grazing.placement.scale = glam::DVec3::splat(1.3);
    out.push(("grazing", grazing));
    let mut bumps = scene(
        SceneKind::Torus,
        Technique::Reflect,
        NormalFormat::Hilo16,
        128,
    );
    bumps.bump = BumpScale::Large;
    out.push(("huge-bumps", bumps));
    // Triangles of a pixel or two: most quads have pixels outside their triangle.
    let mut helpers = scene(
        SceneKind::Torus,
        Technique::Reflect,
        NormalFormat::Hilo16,
        64,
    );
    helpers.mesh = MeshSpec::Torus {
        core_radius: 0.5,
        tube_radius: 0.25,
        segments: [128, 96],
    };
    out.push(("helpers", helpers));
    // 2048 texels over some 32 pixels of quad.
    let mut minified = scene(
        SceneKind::Quad,
        Technique::Reflect,
        NormalFormat::Hilo16,
        32,
    );
    minified.normal_map_size = 2048;
    out.push(("minified-64x", minified));
    // The chain rule's LOD (`lod = "gradients"`) where its terms count most: the normal's
    // change on the torus's bumps, and the DSDT map's change over a sphere's silhouette.
    let mut chain = scene(
        SceneKind::Torus,
        Technique::Reflect,
        NormalFormat::Hilo16,
        128,
    );
    chain.lod = LodMode::Gradients;
    out.push(("gradients-bumps", chain));
    let mut offset = scene(
        SceneKind::Sphere,
        Technique::Offset,
        NormalFormat::Rgb8,
        128,
    );
    offset.lod = LodMode::Gradients;
    out.push(("gradients-offset-sphere", offset));
    out.into_iter()
        .map(|(name, s)| Case {
            name: format!("hard.lod.{name}"),
            kind: CaseKind::Scene(Box::new(s)),
        })
        .collect()
}

/// The scene's filter as its lookups use it: with mip chains, within and between levels.
fn filter_name(scene: &Scene) -> String {
    if !scene.mipmaps {
        return scene.filter.name().to_string();
    }
    let mip = match scene.filter.mip() {
        MipMode::Linear => "linear",
        MipMode::Nearest => "nearest",
    };
    format!("{}-mipmap-{mip}", scene.filter.texel().name())
}

/// The rotation of the asymmetric offset-matrix cases: A = 0.5 R(30 degrees) differs from its
/// transpose, so a stage that reads A column-major where the spec says row-major (or the
/// reverse) fails, which no symmetric A can show.
pub const ASYMMETRIC_MATRIX_DEGREES: f64 = 30.0;

/// Every built-in case: the scene cases, the ported cases (`peer.*`, at their own sizes), then
/// the stability suite (sweeps, hard cases in every formulation, cube ties, the near-singular
/// modelview).
pub fn case_tree(width: u32, height: u32) -> Vec<Case> {
    let mut cases = scene_cases(width, height);
    cases.extend(super::peer::peer_cases());
    for sweep in Sweep::ALL {
        cases.push(Case {
            name: sweep.name().into(),
            kind: CaseKind::Sweep(sweep),
        });
    }
    for hard in Hard::ALL {
        for &form in ReflectForm::NAMED {
            let name = format!("hard.{}.{}", hard.name(), form.name());
            cases.push(Case {
                name,
                kind: CaseKind::Hard(hard, form),
            });
        }
    }
    cases.extend(lod_hard_cases());
    cases.push(Case {
        name: "hard.cube-ties.per-vertex".into(),
        kind: CaseKind::CubeTies,
    });
    cases.push(Case {
        name: "hard.near-singular-modelview.cpu".into(),
        kind: CaseKind::NearSingular,
    });
    cases
}

/// The scene cases: each scene x technique x normal format (where the technique has one) x
/// bump scale (where a bump map is read), LINEAR; and the normal-bump cases again NEAREST.
pub fn scene_cases(width: u32, height: u32) -> Vec<Case> {
    let mut cases = Vec::new();
    for kind in crate::scene::SceneKind::BUILT_IN {
        for &technique in kind.techniques() {
            let formats: &[NormalFormat] = if technique.uses_normal_format() {
                &NormalFormat::ALL
            } else {
                &[NormalFormat::Rgb8]
            };
            // Per-vertex reflection reads no bump map: large bumps would repeat the normal case.
            let bumps: &[BumpScale] = if technique == Technique::PerVertex {
                &[BumpScale::Normal]
            } else {
                &[BumpScale::Normal, BumpScale::Large]
            };
            for &format in formats {
                for &bump in bumps {
                    for filter in [Filter::Linear, Filter::Nearest] {
                        if filter == Filter::Nearest && bump != BumpScale::Normal {
                            continue;
                        }
                        let mut scene = Scene::new(kind, technique, format, width, height)
                            .expect("valid by construction");
                        scene.bump = bump;
                        scene.filter = filter.into();
                        if technique.uses_offset_matrix()
                            && bump == BumpScale::Normal
                            && filter == Filter::Linear
                        {
                            let mut rotated = scene.clone();
                            rotated.offset_matrix.rotate_degrees = ASYMMETRIC_MATRIX_DEGREES;
                            cases.push(Case {
                                name: case_name(&rotated),
                                kind: CaseKind::Scene(Box::new(rotated)),
                            });
                        }
                        let name = case_name(&scene);
                        cases.push(Case {
                            name,
                            kind: CaseKind::Scene(Box::new(scene)),
                        });
                    }
                }
            }
        }
    }
    cases.extend(gpu_setup_cases(width, height));
    cases.extend(mipmap_cases(width, height));
    cases.extend(single_level_blend_cases(width, height));
    cases
}

/// The reflect scenes NEAREST on one level with VK_SAMPLER_MIPMAP_MODE_LINEAR
/// (`nearest-mipmap-linear` without chains): the level blend's weighted sum where δ = 0, which
/// the other one-level cases leave out by the spec's GL-emulation note (mipmapMode NEAREST).
/// It keeps in view an implementation whose blend loses precision even then (SwiftShader's
/// 16-bit fixed-point blend, docs/driver-issues.md).
fn single_level_blend_cases(width: u32, height: u32) -> Vec<Case> {
    let mut cases = Vec::new();
    for kind in crate::scene::SceneKind::BUILT_IN {
        if !kind.techniques().contains(&Technique::Reflect) {
            continue;
        }
        for format in NormalFormat::ALL {
            let mut scene = Scene::new(kind, Technique::Reflect, format, width, height)
                .expect("valid by construction");
            scene.filter = TextureFilter::NearestMipmapLinear;
            cases.push(Case {
                name: case_name(&scene),
                kind: CaseKind::Scene(Box::new(scene)),
            });
        }
    }
    cases
}

/// Every scene x technique x normal format mip-mapped, LINEAR_MIPMAP_LINEAR as the demos
/// sampled, and the smooth reflections (flat bumps, where the spec leaves the cube's LOD
/// least room) once more LINEAR_MIPMAP_NEAREST.
fn mipmap_cases(width: u32, height: u32) -> Vec<Case> {
    let mut cases = Vec::new();
    for kind in crate::scene::SceneKind::BUILT_IN {
        for &technique in kind.techniques() {
            let formats: &[NormalFormat] = if technique.uses_normal_format() {
                &NormalFormat::ALL
            } else {
                &[NormalFormat::Rgb8]
            };
            for &format in formats {
                let mut scene = Scene::new(kind, technique, format, width, height)
                    .expect("valid by construction");
                scene.mipmaps = true;
                cases.push(Case {
                    name: case_name(&scene),
                    kind: CaseKind::Scene(Box::new(scene)),
                });
            }
            if technique != Technique::PerVertex {
                cases.push(gradients_case(kind, technique, width, height));
            }
            if technique == Technique::Reflect {
                let mut scene = Scene::new(kind, technique, NormalFormat::Hilo16, width, height)
                    .expect("valid by construction");
                scene.mipmaps = true;
                scene.bump = BumpScale::Flat;
                for filter in [TextureFilter::Linear, TextureFilter::LinearMipmapNearest] {
                    scene.filter = filter;
                    cases.push(Case {
                        name: case_name(&scene),
                        kind: CaseKind::Scene(Box::new(scene.clone())),
                    });
                }
            }
        }
    }
    cases
}

/// The scene mip-mapped with `lod = "gradients"`: its dependent lookup through textureGrad
/// with the chain rule's derivatives (per-vertex reflection has none: its cube lookup's
/// coordinates are interpolated inputs, so its implicit LOD is already the inputs').
fn gradients_case(kind: crate::scene::SceneKind, technique: Technique, w: u32, h: u32) -> Case {
    let format = if technique == Technique::Reflect {
        NormalFormat::Hilo16
    } else {
        NormalFormat::Rgb8
    };
    let mut scene = Scene::new(kind, technique, format, w, h).expect("valid by construction");
    scene.mipmaps = true;
    scene.lod = LodMode::Gradients;
    Case {
        name: case_name(&scene),
        kind: CaseKind::Scene(Box::new(scene)),
    }
}

/// Every scene x technique once more with the set-up in the vertex shader (`.gpu-setup`):
/// the `vertex` stage, then the fragment stages on the shader's outputs.
fn gpu_setup_cases(width: u32, height: u32) -> Vec<Case> {
    let mut cases = Vec::new();
    for kind in crate::scene::SceneKind::BUILT_IN {
        for &technique in kind.techniques() {
            let mut scene = Scene::new(kind, technique, NormalFormat::Rgb8, width, height)
                .expect("valid by construction");
            scene.setup = Setup::Gpu;
            cases.push(Case {
                name: case_name(&scene),
                kind: CaseKind::Scene(Box::new(scene)),
            });
        }
    }
    cases
}

/// A scene file as a case, named like the built-in case it would be.
pub fn case_from_file(path: &Path) -> Result<Case> {
    let scene = Scene::load(path)?;
    Ok(Case {
        name: case_name(&scene),
        kind: CaseKind::Scene(Box::new(scene)),
    })
}

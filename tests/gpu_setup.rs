//! The GPU set-up (`setup = "gpu"`, glsl/setup.vert): the vertex stage's bound holds the
//! shader's outputs on the device and refuses wrong ones, the CPU set-up computes the same
//! mathematics, and a device without vertex-stage stores reports NotSupported.

use crate::common;

use model::program::Technique;
use model::texture::NormalFormat;
use reflectbump::conform::{self, Status};
use reflectbump::scene::{NormalTransform, Scene, SceneKind, Setup};
use reflectbump::Prepared;

fn gpu_scene(kind: SceneKind, technique: Technique) -> Scene {
    let mut s = Scene::new(kind, technique, NormalFormat::Rgb8, 64, 64).unwrap();
    s.setup = Setup::Gpu;
    s
}

/// The stand-in's rows (the exact set-up of the f32 inputs, rounded once) as if the shader
/// had written them.
fn as_probe(p: &Prepared) -> Vec<[[f32; 4]; 5]> {
    p.vertices
        .iter()
        .map(|v| [v.clip, v.tc[0], v.tc[1], v.tc[2], v.tc[3]])
        .collect()
}

#[test]
fn the_vertex_bound_holds_the_rounded_setup_and_refuses_a_wrong_normal_matrix() {
    for kind in SceneKind::BUILT_IN {
        for &technique in kind.techniques() {
            let right = Prepared::new(&gpu_scene(kind, technique)).unwrap();
            let stage = right.check_vertices(&as_probe(&right)).unwrap();
            assert_eq!(stage.checked, right.object_vertices.len());
            assert!(stage.max_ratio <= 1.0, "{kind} {technique}: {stage:?}");
            // M in place of M^-T: the wrong set-up's outputs against the right block.
            let mut wrong_scene = gpu_scene(kind, technique);
            wrong_scene.normal_transform = NormalTransform::Modelview;
            let wrong = Prepared::new(&wrong_scene).unwrap();
            let stage = right.check_vertices(&as_probe(&wrong)).unwrap();
            // The patch is only turned (M^-T = M), so there the two agree. The other
            // placements scale non-uniformly, so M and M^-T differ; but the quad's normal is
            // its unscaled z axis, where M n and M^-T n point the same way, and the
            // techniques that read only the normalised normal cannot tell them apart there.
            let normal_only = matches!(
                technique,
                Technique::PerVertex | Technique::Offset | Technique::OffsetScale
            );
            if kind == SceneKind::Patch || (kind == SceneKind::Quad && normal_only) {
                assert!(stage.max_ratio <= 1.0, "{kind} {technique}: {stage:?}");
            } else {
                assert!(stage.max_ratio > 1.0, "{kind} {technique}: {stage:?}");
            }
        }
    }
}

/// The CPU set-up (glam, f64 from unrounded inputs) and the vertex program's exact form (from
/// the f32 inputs) are the same mathematics: they differ by the inputs' f32 rounding alone.
#[test]
fn the_cpu_setup_and_the_vertex_program_agree() {
    for kind in SceneKind::BUILT_IN {
        for &technique in kind.techniques() {
            let gpu = Prepared::new(&gpu_scene(kind, technique)).unwrap();
            let cpu = Prepared::new(&Scene {
                setup: Setup::Cpu,
                ..gpu.scene.clone()
            })
            .unwrap();
            let stage = gpu.check_vertices(&as_probe(&cpu)).unwrap();
            // Measured: at most 6.6e-7 (the patch), inside even the fp32 bound (ratio <= 0.23),
            // since the two differ only by the inputs' f32 rounding. 1e-5 leaves 15x for other
            // platforms' sin and cos in the meshes; a formula that differs is off by far more
            // (M for M^-T moves outputs by 1e-1).
            assert!(
                stage.max_observed < 1e-5,
                "{kind} {technique}: {}",
                stage.max_observed
            );
        }
    }
}

#[test]
fn every_gpu_setup_case_passes_with_its_vertex_stage() {
    let ctx = common::context();
    let selection = conform::Selection {
        filter: Some(r"\.gpu-setup$".into()),
        ..Default::default()
    };
    let cases = selection.listed(conform::case_tree(64, 64)).unwrap();
    assert_eq!(cases.len(), 17);
    for case in &cases {
        let r = conform::run_case(&ctx, case, None, "reflectbump");
        assert_eq!(r.status, Status::Pass, "{}: {}", case.name, r.detail);
        let vertex = r
            .stages
            .iter()
            .find(|s| s.stage == "vertex")
            .expect("vertex stage");
        assert!(vertex.checked > 0 && vertex.max_ratio <= 1.0, "{vertex:?}");
        assert_eq!(r.stages[0].stage, "vertex", "the vertex stage comes first");
    }
    assert_eq!(ctx.message_count(), 0, "validation messages");
}

#[test]
fn without_vertex_stores_the_vertex_stage_is_not_supported() {
    let dir = common::tempdir("no-vertex-stores");
    let out = common::binary()
        .args([
            "--validation",
            "--disable-feature=vertexPipelineStoresAndAtomics",
            "conform",
            "--size=32x32",
            "--no-isolation",
            r"--filter=^reflect\.quad\.rgb8\.linear\.32(\.gpu-setup)?$",
        ])
        .arg(format!("--out={}", dir.display()))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    // NotSupported is no failure: the run exits 0.
    assert_eq!(out.status.code(), Some(0), "{text}");
    let got = common::results(&dir);
    let want = [
        ("reflect.quad.rgb8.linear.32", "Pass"),
        ("reflect.quad.rgb8.linear.32.gpu-setup", "Skip"),
    ];
    let got: Vec<(&str, &str)> = got.iter().map(|(n, s)| (n.as_str(), s.as_str())).collect();
    assert_eq!(got, want, "{text}");
    // The case's own line names the missing feature.
    let line = text
        .lines()
        .find(|l| l.split_whitespace().nth(1) == Some(want[1].0))
        .unwrap_or_else(|| panic!("no line for the GPU set-up case: {text}"));
    assert!(line.contains("vertexPipelineStoresAndAtomics"), "{line}");
}

#[test]
fn render_runs_the_gpu_setup_and_reports_the_vertex_stage() {
    let dir = common::tempdir("render-gpu-setup");
    let out = common::binary()
        .args([
            "--validation",
            "render",
            "patch",
            "--setup=gpu",
            "--size=64x64",
        ])
        .arg(format!("--out={}", dir.join("patch.png").display()))
        .arg(format!("--probes={}", dir.join("probes").display()))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("stage vertex"), "{text}");
    assert!(text.contains(".gpu-setup"), "{text}");
    // One line per vertex of the 24 x 24 patch grid, each within its bound.
    let csv = std::fs::read_to_string(dir.join("probes").join("vertex.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 25 * 25);
    for row in rows {
        let ratio: f64 = row.split(',').nth(4).unwrap().parse().unwrap();
        assert!(ratio <= 1.0, "{row}");
    }
}

#[test]
fn a_bad_setup_key_is_refused_with_the_fix() {
    let dir = std::env::temp_dir();
    let e = Scene::from_toml("setup = \"fpga\"\n[mesh]\nkind = \"torus\"\n", &dir)
        .unwrap_err()
        .to_string();
    assert!(e.contains("cpu") && e.contains("gpu"), "{e}");
    let vertices = "setup = \"gpu\"\n[mesh]\nkind = \"vertices\"\npositions = [[-1.0, -1.0, 0.5, 1.0], [1.0, -1.0, 0.5, 1.0], [0.0, 1.0, 0.5, 1.0]]\n";
    let e = format!("{:#}", Scene::from_toml(vertices, &dir).unwrap_err());
    assert!(e.contains("setup = \"cpu\""), "{e}");
}

/// Hard placements for the vertex program: the eye 1000 units away (|e| ~ 1e3, the
/// projection's near plane at 100) and a modelview that flattens z by 1000, which makes M^-T
/// scale normals by 1000 (texel-matrix rows of ~1e3). The vertex bound scales with the
/// magnitudes and still holds; so do the fragment stages on the shader's outputs.
#[test]
fn the_vertex_bound_holds_on_hard_placements() {
    let far = "setup = \"gpu\"\nwidth = 64\nheight = 64\n[camera]\nfov_y_degrees = 1.0\nnear = 100.0\nfar = 2000.0\n[placement]\ntranslate = [0.0, 0.0, -1000.0]\nrotate_x_degrees = -55.0\nrotate_y_degrees = 20.0\nscale = [10.0, 10.0, 16.0]\n[mesh]\nkind = \"torus\"\n";
    let flat = "setup = \"gpu\"\nwidth = 64\nheight = 64\n[placement]\ntranslate = [0.0, 0.0, -2.2]\nrotate_x_degrees = -55.0\nrotate_y_degrees = 20.0\nscale = [1.0, 1.0, 0.001]\n[mesh]\nkind = \"torus\"\n";
    let ctx = common::context();
    for (name, text, technique) in [
        ("far eye", far, "reflect"),
        ("flattened z", flat, "reflect"),
        ("flattened z", flat, "per-vertex"),
    ] {
        let text = format!("technique = \"{technique}\"\n{text}");
        let scene = Scene::from_toml(&text, &std::env::temp_dir()).unwrap();
        let case = conform::Case {
            name: format!("{name} {technique}"),
            kind: conform::CaseKind::Scene(Box::new(scene)),
        };
        let r = conform::run_case(&ctx, &case, None, "reflectbump");
        assert_eq!(r.status, Status::Pass, "{}: {}", case.name, r.detail);
        let vertex = &r.stages[0];
        assert_eq!(vertex.stage, "vertex");
        assert!(
            vertex.checked == 41 * 41 && vertex.max_ratio <= 1.0,
            "{}: {vertex:?}",
            case.name
        );
    }
    assert_eq!(ctx.message_count(), 0, "validation messages");
}

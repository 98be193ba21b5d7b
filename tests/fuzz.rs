//! Bad input never panics: mutations of every shipped scene file (and of an inline seed that
//! reaches the keys no example uses) and of a valid PNG, through the parsers users' files go
//! through; and a corpus of inputs that must be refused.

use crate::common;

use std::path::Path;
use std::sync::LazyLock;

use proptest::prelude::*;
use reflectbump::scene::pngs::decode_png_rgba8;
use reflectbump::scene::Scene;

/// Mutations of the shipped scene files and of a valid PNG: nothing may panic. The case count
/// comes from REFLECTBUMP_FUZZ_CASES (default 20000; the note records a 1,000,000 run).
fn fuzz_cases() -> u32 {
    std::env::var("REFLECTBUMP_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20_000)
}

/// The seeds, read once for every mutation: each example file, then the inline seed with the
/// keys no example file uses, so the mutations reach their validation too.
static EXAMPLE_TEXTS: LazyLock<Vec<String>> = LazyLock::new(|| {
    let mut texts: Vec<String> = common::toml_files("examples")
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    texts.push(INLINE_REFLECT_SEED.to_string());
    texts
});

const INLINE_REFLECT_SEED: &str = r#"technique = "reflect"
normal_format = "hilo16"
width = 8
height = 8
[mesh]
kind = "vertices"
positions = [[-1.0, -1.0, 0.5, 1.0], [1.0, -1.0, 0.5, 2.0], [0.0, 1.0, 0.5, 1.0]]
texcoord0 = [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.5], [0.5, 1.0, 0.0, 1.0]]
texcoord1 = [[1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]
texcoord2 = [[0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]
texcoord3 = [[0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0]]
[sampling]
stage0 = "clamp-to-border"
border = "opaque-white"
[sampling.cube]
filter = "nearest"
[textures.normal]
size = [2, 1]
texels = [[0.1, 0.2], [0.0, 0.6, 0.8]]
[textures.cube]
size = 1
faces = [[[1, 2, 3, 4]], [[5, 6, 7, 8]], [[9, 10, 11, 12]], [[13, 14, 15, 16]], [[17, 18, 19, 20]], [[21, 22, 23, 24]]]
[[expect]]
at = [1, 1]
rgba = [1, 2, 3, 4]
tolerance = 3
"#;

fn mutate(base: &[u8], edits: &[(usize, u8, u8)]) -> Vec<u8> {
    let mut v = base.to_vec();
    for &(at, byte, op) in edits {
        let i = if v.is_empty() { 0 } else { at % (v.len() + 1) };
        match op % 4 {
            0 => v.insert(i, byte),
            1 if i < v.len() => {
                v.remove(i);
            }
            2 if i < v.len() => v[i] = byte,
            _ => v.truncate(i),
        }
    }
    v
}

/// Seed `pick` (modulo the seeds) with `edits` applied, as text.
fn mutated_seed(pick: usize, edits: &[(usize, u8, u8)]) -> String {
    let texts = &*EXAMPLE_TEXTS;
    let base = texts[pick % texts.len()].as_bytes();
    String::from_utf8_lossy(&mutate(base, edits)).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: fuzz_cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn fuzz_scene_files_never_panic(pick in 0usize..64, edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 0..6)) {
        let _ = Scene::from_toml(&mutated_seed(pick, &edits), Path::new("."));
    }

    #[test]
    fn fuzz_png_decoding_never_panics(edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 0..6)) {
        let png = include_bytes!("../examples/textures/room_px.png");
        let _ = decode_png_rgba8(&mutate(png, &edits), "fuzz");
    }
}

/// Mutated scenes the parser accepts, prepared (meshes, set-up, textures): what `render` and
/// `conform` do next with a user's file, which must refuse or succeed, never panic. Fewer
/// cases than the parser's: a preparation builds textures of up to 4096^2 texels
/// (REFLECTBUMP_FUZZ_PREPARE_CASES, default 2000: about 2.5 s here).
fn prepare_cases() -> u32 {
    std::env::var("REFLECTBUMP_FUZZ_PREPARE_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: prepare_cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn fuzz_prepared_scenes_never_panic(pick in 0usize..64, edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 0..4)) {
        if let Ok(scene) = Scene::from_toml(&mutated_seed(pick, &edits), &common::repo_dir("examples")) {
            let _ = reflectbump::Prepared::new(&scene);
        }
    }
}

/// Inputs that once broke the parser or are easy to get wrong: each must give an error.
#[test]
fn fuzz_regression_corpus() {
    for text in [
        "[mesh]\nkind = \"torus\"\nsegments = [0, 0]",
        "[mesh]\nkind = \"torus\"\n[mesh]\nkind = \"quad\"",
        "[mesh]\nkind = 3",
        "[mesh]\nkind = \"sphere\"\nstacks = 4294967295",
        "[mesh]\nkind = \"quad\"\nside = -1.0",
        "[mesh]\nkind = \"quad\"\n[camera]\nnear = 5.0\nfar = 1.0",
        "technique = 7\n[mesh]\nkind = \"quad\"",
        "[mesh]\nkind = \"quad\"\n[placement]\ntranslate = [0.0]",
    ] {
        assert!(
            Scene::from_toml(text, Path::new(".")).is_err(),
            "{text:?} was accepted"
        );
    }
}

/// The fuzzers' extra seed is itself a valid scene, so its mutations start from every key.
#[test]
fn the_inline_fuzz_seed_is_a_valid_scene() {
    let scene = Scene::from_toml(INLINE_REFLECT_SEED, Path::new(".")).unwrap();
    reflectbump::Prepared::new(&scene).unwrap();
}

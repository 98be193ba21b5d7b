//! The table of documented scene keys the tests try (docs/scene-files.md), the PNGs they name,
//! and how a key's snippet becomes a scene file.

use std::path::Path;

pub const ALL: &[&str] = &[
    "per-vertex",
    "offset",
    "offset-scale",
    "dot-texture-2d",
    "reflect",
];
/// The techniques that read stage 0's bump map (the normal, DSDT or (ds, dt, 1) map).
pub const BUMPY: &[&str] = &["offset", "offset-scale", "dot-texture-2d", "reflect"];
pub const CUBE: &[&str] = &["per-vertex", "reflect"];
pub const ENV_2D: &[&str] = &["offset", "offset-scale", "dot-texture-2d"];
pub const OFFSET: &[&str] = &["offset", "offset-scale"];

/// (documented key, the TOML that sets it, the mesh, the techniques it applies to).
pub fn keys(textures: &Path) -> Vec<(&'static str, String, &'static str, &'static [&'static str])> {
    let t = |name: &str| textures.join(name).display().to_string();
    vec![
        ("normal_format rgb8", "normal_format = \"rgb8\"".into(), "torus", &["reflect"]),
        ("normal_format hilo16", "normal_format = \"hilo16\"".into(), "torus", &["reflect"]),
        ("width, height", "width = 40\nheight = 24".into(), "sphere", ALL),
        ("filter", "filter = \"nearest\"".into(), "torus", ALL),
        ("mipmaps", "mipmaps = true".into(), "torus", ALL),
        ("mipmaps, filter linear-mipmap-nearest", "mipmaps = true\nfilter = \"linear-mipmap-nearest\"".into(), "sphere", ALL),
        ("mipmaps, filter nearest-mipmap-linear", "mipmaps = true\nfilter = \"nearest-mipmap-linear\"".into(), "torus", ALL),
        ("mipmaps, filter nearest-mipmap-nearest", "mipmaps = true\nfilter = \"nearest-mipmap-nearest\"".into(), "sphere", ALL),
        ("filter linear-mipmap-linear, one level", "filter = \"linear-mipmap-linear\"".into(), "quad", ALL),
        ("mipmaps, [sampling] stage0 mip filter", "mipmaps = true\n[sampling]\nstage0 = { filter = \"linear-mipmap-nearest\" }".into(), "torus", BUMPY),
        ("mipmaps, setup gpu", "mipmaps = true\nsetup = \"gpu\"".into(), "sphere", ALL),
        ("lod gradients", "mipmaps = true\nlod = \"gradients\"".into(), "torus", ALL),
        ("lod gradients, projective_offset", "mipmaps = true\nlod = \"gradients\"\nprojective_offset = true".into(), "sphere", OFFSET),
        ("lod gradients, reflect_form division-free", "mipmaps = true\nlod = \"gradients\"\nreflect_form = \"division-free\"".into(), "torus", &["reflect"]),
        ("lod implicit", "mipmaps = true\nlod = \"implicit\"".into(), "sphere", ALL),
        ("bump flat", "bump = \"flat\"".into(), "sphere", ALL),
        ("bump large", "bump = \"large\"".into(), "quad", BUMPY),
        ("normal_map_size", "normal_map_size = 64".into(), "torus", BUMPY),
        ("cube_size", "cube_size = 16".into(), "sphere", ALL),
        ("env_map_size", "env_map_size = 32".into(), "sphere", ENV_2D),
        ("env_scale", "env_scale = 0.7".into(), "sphere", ENV_2D),
        ("mag_scale, mag_bias", "mag_scale = 0.5\nmag_bias = 0.1".into(), "quad", &["offset-scale"]),
        ("seed", "seed = 3".into(), "quad", BUMPY),
        ("normal_transform", "normal_transform = \"modelview\"".into(), "torus", ALL),
        ("[mesh] quad", "side = 1.5".into(), "quad", ALL),
        ("[mesh] sphere", "stacks = 9\nslices = 13".into(), "sphere", ALL),
        ("[mesh] torus", "core_radius = 0.5\ntube_radius = 0.2\nsegments = [20, 12]".into(), "torus", ALL),
        ("[mesh] patch", "time = 1.5\ngrid = 12".into(), "patch", CUBE),
        ("setup gpu", "setup = \"gpu\"".into(), "torus", ALL),
        ("setup gpu, patch", "setup = \"gpu\"\n[mesh]\nkind = \"patch\"\ntime = 1.5\ngrid = 12".into(), "patch", CUBE),
        ("setup gpu, modelview normals", "setup = \"gpu\"\nnormal_transform = \"modelview\"".into(), "sphere", ALL),
        ("setup gpu, [placement] and [camera]", "setup = \"gpu\"\n[camera]\nyaw_degrees = 25.0\n[placement]\ntranslate = [0.1, 0.0, -2.8]\nrotate_z_degrees = 5.0\nscale = [1.0, 0.8, 1.2]".into(), "torus", ALL),
        ("[camera]", "[camera]\nfov_y_degrees = 50.0\nnear = 0.2\nfar = 20.0\nyaw_degrees = 25.0".into(), "torus", ALL),
        ("[placement]", "[placement]\ntranslate = [0.1, 0.0, -2.8]\nrotate_x_degrees = -50.0\nrotate_y_degrees = 15.0\nrotate_z_degrees = 5.0\nscale = [1.0, 0.8, 1.2]".into(), "torus", ALL),
        ("[offset_matrix]", "[offset_matrix]\nrotate_degrees = 40.0\nscale = 0.7".into(), "quad", OFFSET),
        ("[textures.normal]", "[textures.normal]\nsize = [2, 2]\ntexels = [[0.0, 0.0], [0.3, 0.1], [-0.2, 0.4, 0.894427191], [0.0, 0.6]]".into(), "torus", &["reflect"]),
        ("[textures.dsdt]", "[textures.dsdt]\nsize = [2, 1]\ntexels = [[0.1, -0.2], [0.3, 0.0, 0.5]]".into(), "quad", &["offset", "offset-scale", "dot-texture-2d"]),
        ("[textures.env]", "[textures.env]\nsize = [2, 2]\ntexels = [[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255, 255, 255, 255]]".into(), "sphere", ENV_2D),
        ("[textures.cube]", format!("[textures.cube]\nsize = 2\nfaces = [{}]", (0..6).map(|f| format!("[{}]", (0..4).map(|t| format!("[{}, {}, 40, 255]", 40 * f, 60 * t)).collect::<Vec<_>>().join(", "))).collect::<Vec<_>>().join(", ")), "sphere", CUBE),
        ("mipmaps, [textures.cube]", format!("mipmaps = true\n[textures.cube]\nsize = 2\nfaces = [{}]", (0..6).map(|f| format!("[{}]", (0..4).map(|t| format!("[{}, {}, 40, 255]", 40 * f, 60 * t)).collect::<Vec<_>>().join(", "))).collect::<Vec<_>>().join(", ")), "sphere", CUBE),
        ("[sampling] stage0", "[sampling]\nstage0 = \"mirrored-repeat\"".into(), "torus", BUMPY),
        ("[sampling] border", "[sampling]\nstage0 = \"clamp-to-border\"\nborder = \"opaque-white\"".into(), "torus", BUMPY),
        ("[sampling] env", "env_scale = 2.5\n[sampling]\nenv = \"mirrored-repeat\"".into(), "sphere", ENV_2D),
        ("[sampling] env border", "env_scale = 2.5\n[sampling]\nenv = \"clamp-to-border\"\nborder = \"opaque-black\"".into(), "sphere", ENV_2D),
        ("[sampling] env repeat", "env_scale = 2.5\n[sampling]\nenv = \"repeat\"".into(), "sphere", ENV_2D),
        ("[sampling] stage0 filter", "[sampling]\nstage0 = { filter = \"nearest\" }".into(), "torus", BUMPY),
        ("[sampling] stage0 address and filter", "[sampling.stage0]\naddress = \"mirrored-repeat\"\nfilter = \"nearest\"".into(), "torus", BUMPY),
        ("[sampling] env filter", "env_scale = 2.5\n[sampling]\nenv = { address = \"repeat\", filter = \"nearest\" }".into(), "sphere", ENV_2D),
        ("[sampling] cube filter", "filter = \"nearest\"\n[sampling.cube]\nfilter = \"linear\"".into(), "sphere", CUBE),
        ("[mesh] kind = \"vertices\"", "positions = [[-0.9, -0.8, 0.5, 1.0], [0.9, -0.9, 0.4, 1.5], [0.0, 0.9, 0.6, 0.8]]\ntexcoord0 = [[0.0, 0.0, 0.3, 1.0], [2.0, 0.0, 0.3, 1.0], [0.0, 2.0, 0.9, 1.0]]\ntexcoord1 = [[1.0, 0.0, 0.1, 0.2], [0.9, 0.1, 0.0, -0.2], [1.0, 0.0, 0.0, 0.3]]\ntexcoord2 = [[0.0, 1.0, 0.0, 0.1], [0.1, 0.9, 0.0, 0.1], [0.0, 1.0, 0.1, -0.3]]\ntexcoord3 = [[0.0, 0.0, 1.0, 1.0], [0.1, 0.0, 1.0, 1.2], [0.0, 0.1, 1.0, 0.9]]".into(), "vertices", ALL),
        ("[mesh] vertices projective", "positions = [[-0.9, -0.8, 0.5, 1.0], [0.9, -0.9, 0.4, 1.5], [0.0, 0.9, 0.6, 0.8]]\ntexcoord0 = [[0.0, 0.0, 0.3, 0.5], [3.0, 0.0, 0.3, 1.5], [0.0, 1.0, 0.9, 2.0]]\ntexcoord1 = [[1.0, 0.0, 0.1, 0.2], [0.9, 0.1, 0.0, -0.2], [1.0, 0.0, 0.0, 0.3]]\ntexcoord2 = [[0.0, 1.0, 0.0, 0.1], [0.1, 0.9, 0.0, 0.1], [0.0, 1.0, 0.1, -0.3]]\ntexcoord3 = [[0.0, 0.0, 1.0, 1.0], [0.1, 0.0, 1.0, 1.2], [0.0, 0.1, 1.0, 0.9]]".into(), "vertices", BUMPY),
        ("projective_offset", "projective_offset = true\n[mesh]\nkind = \"vertices\"\npositions = [[-0.9, -0.8, 0.5, 1.0], [0.9, -0.9, 0.4, 1.5], [0.0, 0.9, 0.6, 0.8]]\ntexcoord0 = [[0.0, 0.0, 0.0, 1.0], [2.0, 0.0, 0.0, 1.0], [0.0, 2.0, 0.0, 1.0]]\ntexcoord1 = [[0.2, 0.3, 0.0, 0.5], [1.5, 0.2, 0.0, 2.0], [0.4, 1.2, 0.0, 1.5]]".into(), "vertices", OFFSET),
        ("[[expect]]", "[[expect]]\nat = [0, 0, 2, 2]\nrgba = [64, 64, 64, 255]".into(), "sphere", ALL),
        ("[offset_matrix] matrix", "[offset_matrix]\nmatrix = [0.4, 0.1, -0.3, 0.5]".into(), "quad", OFFSET),
        ("[textures] height_map", format!("[textures]\nheight_map = {:?}", t("height.png")), "quad", BUMPY),
        ("[textures] normal_map", format!("[textures]\nnormal_map = {:?}", t("normals.png")), "quad", BUMPY),
        ("[textures] cube_faces", format!("[textures]\ncube_faces = {:?}", t("face_{face}.png")), "sphere", ALL),
        ("[textures] env_map", format!("[textures]\nenv_map = {:?}", t("env.png")), "sphere", ENV_2D),
        ("[textures] dsdt_map", format!("[textures]\ndsdt_map = {:?}", t("dsdt.png")), "quad", BUMPY),
    ]
}

/// Small PNGs of every kind a scene file can name.
pub fn write_textures(dir: &Path) {
    let png = |name: &str, size: u32, f: &dyn Fn(u32, u32) -> [u8; 4]| {
        let rgba: Vec<u8> = (0..size * size)
            .flat_map(|i| f(i % size, i / size))
            .collect();
        reflectbump::report::write_png(&dir.join(name), size, size, &rgba).unwrap();
    };
    let wave =
        |x: u32, y: u32| (((x * 37 + y * 11) % 64) as f64 / 64.0 * std::f64::consts::TAU).sin();
    png("height.png", 32, &|x, y| {
        let v = (127.5 + 100.0 * wave(x, y)) as u8;
        [v, v, v, 255]
    });
    png("normals.png", 32, &|x, y| {
        let (nx, ny) = (0.3 * wave(x, y), 0.3 * wave(y, x));
        let nz = (1.0 - nx * nx - ny * ny).sqrt();
        let c = |v: f64| ((v + 1.0) * 127.5).round() as u8;
        [c(nx), c(ny), c(nz), 255]
    });
    png("dsdt.png", 32, &|x, y| {
        let c = |v: f64| (128.0 + 100.0 * v).round() as u8;
        [c(wave(x, y)), c(wave(y, x)), (x * 8) as u8, 255]
    });
    png("env.png", 64, &|x, y| {
        [(x * 4) as u8, (y * 4) as u8, ((x ^ y) * 4) as u8, 255]
    });
    for (i, face) in ["px", "nx", "py", "ny", "pz", "nz"].iter().enumerate() {
        png(&format!("face_{face}.png"), 16, &|x, y| {
            [(40 * i) as u8, (x * 16) as u8, (y * 16) as u8, 255]
        });
    }
}

/// The snippet as a scene file: top-level keys before any table, `[mesh]` keys into the mesh.
pub fn scene_text(snippet: &str, mesh: &str, technique: &str) -> String {
    let sized = if snippet.contains("width") {
        ""
    } else {
        "width = 48\nheight = 48\n"
    };
    if snippet.contains("[mesh]") {
        // The snippet gives its own mesh table, after its top-level keys.
        format!("technique = \"{technique}\"\n{sized}{snippet}\n")
    } else if snippet.starts_with('[') || !snippet.contains('=') {
        format!("technique = \"{technique}\"\n{sized}[mesh]\nkind = \"{mesh}\"\n\n{snippet}\n")
    } else if snippet.contains("side")
        || snippet.contains("positions")
        || snippet.contains("stacks")
        || snippet.contains("core_radius")
        || snippet.contains("grid")
    {
        format!("technique = \"{technique}\"\n{sized}[mesh]\nkind = \"{mesh}\"\n{snippet}\n")
    } else {
        format!("technique = \"{technique}\"\n{sized}{snippet}\n[mesh]\nkind = \"{mesh}\"\n")
    }
}

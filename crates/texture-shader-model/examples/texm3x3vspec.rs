//! One fragment of a Direct3D 9 `texm3x3vspec` program, checked by hand against the model.
//!
//! ```text
//! ps.1.1
//! tex       t0             ; the normal map, _bx2 (2c - 1) on read
//! texm3x3pad  t1, t0_bx2   ; u  = t1.xyz . n
//! texm3x3pad  t2, t0_bx2   ; v  = t2.xyz . n
//! texm3x3vspec t3, t0_bx2  ; w  = t3.xyz . n; E = (t1.w, t2.w, t3.w);
//!                          ; R = 2 N (N.E) / (N.N) - E; cube fetch at R
//! ```
//!
//! This is NV_texture_shader's DOT_PRODUCT_NV, DOT_PRODUCT_NV,
//! DOT_PRODUCT_REFLECT_CUBE_MAP_NV with the eye vector in q: the model's reflect program with
//! an RGB8 (EXPAND_NORMAL) normal map. A translation layer that compiles `texm3x3vspec` to
//! SPIR-V asks: is the colour my shader returned one a conformant implementation may return?
//!
//! Run: `cargo run --release -p texture-shader-model --example texm3x3vspec`

use texture_shader_model::program::Technique;
use texture_shader_model::texture::{CubeMap, NormalFormat, TexelFormat, Texture2d};
use texture_shader_model::{fragment, FragmentInputs, Params, Precision, Textures};

fn main() {
    // One normal-map texel, RGB8 (160, 128, 240): n = 2c/255 - 1 = (0.255, 0.004, 0.882).
    let normal_map = Texture2d {
        width: 1,
        height: 1,
        format: TexelFormat::Rgba8Unorm,
        bytes: vec![160, 128, 240, 255],
    };
    let cube = CubeMap::procedural(64);
    // t1..t3: the tangent-to-cube-space rows (a turn of 30 degrees about y) and E in w.
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let rows = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]];
    let eye = [0.3, -0.2, 0.93];
    let coordinates = [
        [0.5, 0.5, 0.0, 1.0],
        [rows[0][0], rows[0][1], rows[0][2], eye[0]],
        [rows[1][0], rows[1][1], rows[1][2], eye[1]],
        [rows[2][0], rows[2][1], rows[2][2], eye[2]],
    ];
    let answer = fragment(&FragmentInputs {
        program: Params::new(Technique::Reflect, NormalFormat::Rgb8),
        textures: Textures::reflect(&normal_map, &cube),
        coordinates,
        // A device with 8 sub-pixel and 8 sub-texel bits (the spec's minimum is 4 each).
        precision: Precision::for_device(8, 8),
    });

    // The same fragment by hand, in f64: the shader's three dot products and the reflection.
    let n = [160.0, 128.0, 240.0].map(|v: f64| 2.0 * v / 255.0 - 1.0);
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let n_prime = rows.map(|row| dot(row, n));
    let k = 2.0 * dot(n_prime, eye) / dot(n_prime, n_prime);
    let r = [0, 1, 2].map(|i| k * n_prime[i] - eye[i]);
    println!("n  = {:?}", answer.exact.n);
    println!("N' = {:?} (by hand {n_prime:?})", answer.exact.n_prime);
    println!("E  = {:?}", answer.exact.e);
    println!("R  = {:?} (by hand {r:?})", answer.exact.r);
    for (k, (model, hand)) in answer.exact.r.iter().zip(r).enumerate() {
        assert!(
            (model - hand).abs() < 1e-9,
            "R[{k}]: model {model}, by hand {hand}"
        );
    }
    let lookup = answer
        .stages
        .lookup
        .expect("the reflect program has a direction");
    // The box is mostly the normal texel's tolerance (a conformant filter may return a value
    // one step off, "Texel Filtering"), carried through the dots and the reflection; f32
    // rounding adds far less.
    println!(
        "R's allowed box (the texel one step either way, then f32): {:?}",
        lookup.map(|iv| [iv.lo, iv.hi])
    );

    // The exact colour rounded to the nearest UNORM8 step: a conformant implementation may
    // return any colour of the allowed ranges, this one included.
    let nearest = answer.exact_rgba8();
    println!(
        "the exact colour, nearest UNORM8 {nearest:?}; {} allowed range(s)",
        answer.allowed.len()
    );
    assert!(answer.accepts(nearest), "the nearest encoding is allowed");

    // A shader that forgot the _bx2 reads n = c/255 = (0.63, 0.50, 0.94): its colour is the
    // exact one of the texel that encodes that normal with 2c - 1, (208, 192, 248).
    let forgot_bx2 = Texture2d {
        bytes: vec![208, 192, 248, 255],
        ..normal_map.clone()
    };
    let wrong = fragment(&FragmentInputs {
        program: Params::new(Technique::Reflect, NormalFormat::Rgb8),
        textures: Textures::reflect(&forgot_bx2, &cube),
        coordinates,
        precision: Precision::for_device(8, 8),
    })
    .exact_rgba8();
    println!(
        "without _bx2 the shader returns {wrong:?}: allowed? {}",
        answer.accepts(wrong)
    );
    assert!(!answer.accepts(wrong), "the missing _bx2 is caught");
}

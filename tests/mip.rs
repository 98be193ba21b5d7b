//! Mip chains on the CPU (`model::texture::mip`): level sizes, the box average, and each rule on
//! inputs whose levels are known by hand.

use glam::DVec3;
use model::texture::mip::{cube_chain, level_count, mip_chain, MipRule};
use model::texture::{CubeMap, NormalFormat, TexelFormat, Texture2d};

fn texture(width: u32, height: u32, format: TexelFormat, texels: &[[f64; 4]]) -> Texture2d {
    let mut bytes = Vec::new();
    for &t in texels {
        format.encode(t, &mut bytes);
    }
    Texture2d {
        width,
        height,
        format,
        bytes,
    }
}

#[test]
fn levels_halve_down_to_one_texel() {
    assert_eq!(level_count(256, 256), 9);
    assert_eq!(level_count(4, 1), 3);
    assert_eq!(level_count(1, 1), 1);
    let t = texture(5, 3, TexelFormat::R8Unorm, &[[0.5, 0.0, 0.0, 1.0]; 15]);
    let sizes: Vec<(u32, u32)> = mip_chain(&t, MipRule::Average)
        .iter()
        .map(|l| (l.width, l.height))
        .collect();
    assert_eq!(sizes, [(5, 3), (2, 1), (1, 1)]);
}

#[test]
fn a_constant_texture_is_constant_at_every_level() {
    for (format, v) in [
        (TexelFormat::Rgba8Unorm, [0.2, 0.4, 0.6, 1.0]),
        (TexelFormat::Rg16Snorm, [-0.3, 0.7, 0.0, 1.0]),
        (TexelFormat::Rg8Snorm, [0.5, -0.25, 0.0, 1.0]),
    ] {
        let t = texture(8, 8, format, &[v; 64]);
        let level0 = t.texel(0, 0);
        for level in mip_chain(&t, MipRule::Average) {
            for y in 0..level.height {
                for x in 0..level.width {
                    assert_eq!(level.texel(x, y), level0, "{format:?}");
                }
            }
        }
    }
}

#[test]
fn each_texel_is_the_average_of_its_block() {
    // Two columns of 0 and two of 255 in RGBA8: level 1 is 127.5, rounded to 128.
    let texels: Vec<[f64; 4]> = (0..16)
        .map(|i| if i % 2 == 0 { [0.0; 4] } else { [1.0; 4] })
        .collect();
    let t = texture(4, 4, TexelFormat::Rgba8Unorm, &texels);
    let level1 = &mip_chain(&t, MipRule::Average)[1];
    assert_eq!(level1.bytes, vec![128; 2 * 2 * 4]);
}

#[test]
fn rgb8_normals_are_renormalised_and_hilo_is_averaged_in_hi_lo() {
    // Four normals tilted 36.9 degrees each way: their plain average (0, 0, 0.8) is short.
    let normals = [
        DVec3::new(0.6, 0.0, 0.8),
        DVec3::new(-0.6, 0.0, 0.8),
        DVec3::new(0.0, 0.6, 0.8),
        DVec3::new(0.0, -0.6, 0.8),
    ];
    let rgb8 = NormalFormat::Rgb8.encode_rect(2, 2, &normals);
    let level1 = &mip_chain(&rgb8, MipRule::UnitNormal)[1];
    let c = level1.texel(0, 0);
    let n = [2.0 * c[0] - 1.0, 2.0 * c[1] - 1.0, 2.0 * c[2] - 1.0];
    // Unit length, pointing along z, within RGB8's half step of 1/255 per component.
    assert!(
        (n[2] - 1.0).abs() <= 1.0 / 255.0 && n[0].abs() <= 1.0 / 255.0,
        "{n:?}"
    );
    let averaged = &mip_chain(&rgb8, MipRule::Average)[1];
    let short = 2.0 * averaged.texel(0, 0)[2] - 1.0;
    assert!((short - 0.8).abs() < 0.01, "{short}");
    // HILO16 holds (hi, lo): their average is (0, 0), so the stage rebuilds z = 1.
    let hilo = NormalFormat::Hilo16.encode_rect(2, 2, &normals);
    let level1 = &mip_chain(&hilo, MipRule::Average)[1];
    assert_eq!(&level1.texel(0, 0)[..2], &[0.0, 0.0]);
}

#[test]
fn a_cube_chain_filters_each_face() {
    let faces: [Vec<u8>; 6] = std::array::from_fn(|f| vec![40 * f as u8; 16 * 16 * 4]);
    let cube = CubeMap { size: 16, faces };
    let chain = cube_chain(&cube);
    assert_eq!(chain.len(), 5);
    assert_eq!(chain.last().unwrap().size, 1);
    for (f, face) in chain[4].faces.iter().enumerate() {
        assert_eq!(face, &vec![40 * f as u8; 4], "face {f}");
    }
}

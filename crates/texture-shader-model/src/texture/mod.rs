//! CPU-side texel images: height fields (`height`), normal maps in the two encodings the
//! scenes use, the offset maps, and cube maps (procedural, or six PNG files).

use anyhow::{ensure, Result};
use glam::DVec3;

mod cube;
mod height;
pub mod mip;
pub use cube::{
    face_components, face_coords, face_direction, select_face, sphere_map, CubeMap, FACE_NAMES,
};
pub use height::HeightField;

/// A process-wide cache of made textures, for `kept`.
type Kept<K, V> = std::sync::OnceLock<std::sync::Mutex<std::collections::HashMap<K, V>>>;

/// A made texture from a process-wide cache keyed by what it is made from, or `make()`'s
/// result, kept. Every case of a run draws one of a few procedural textures, and a worker
/// process runs many cases; a 256x256 height field is 1.6 M exp/cos evaluations (half of a
/// 32x32 case's time, perf), a 128^2 cube 98 K normalisations and powers. The bound only keeps
/// a long-lived process (the viewer) from collecting textures it no longer draws. Made outside
/// the lock, so parallel cases of other textures do not wait on this one.
fn kept<K, V>(cache: &'static Kept<K, V>, key: K, make: impl FnOnce() -> V) -> V
where
    K: std::hash::Hash + Eq + Send,
    V: Clone + Send,
{
    use std::sync::PoisonError;
    const KEPT: usize = 8;
    let made = cache.get_or_init(Default::default);
    if let Some(v) = made
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .get(&key)
    {
        return v.clone();
    }
    let v = make();
    let mut made = made.lock().unwrap_or_else(PoisonError::into_inner);
    if made.len() >= KEPT {
        made.clear();
    }
    made.insert(key, v.clone());
    v
}

/// Sampler addressing of a 2D map (Vulkan "Wrapping Operation"). Cube images ignore it: they
/// are seamless unless VK_EXT_non_seamless_cube_map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Address {
    /// VK_SAMPLER_ADDRESS_MODE_REPEAT.
    Repeat,
    /// VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE.
    ClampToEdge,
    /// VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT.
    MirroredRepeat,
    /// VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER.
    ClampToBorder,
}

crate::named!(Address, "address mode", "address modes", {
    Repeat => "repeat",
    ClampToEdge => "clamp-to-edge",
    MirroredRepeat => "mirrored-repeat",
    ClampToBorder => "clamp-to-border",
});

/// The border colours every device has (VkBorderColor's predefined float colours; custom ones
/// need VK_EXT_custom_border_color).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Border {
    /// Vulkan's first predefined colour, and what GL's default border (0, 0, 0, 0) reads.
    #[default]
    TransparentBlack,
    /// VK_BORDER_COLOR_FLOAT_OPAQUE_BLACK.
    OpaqueBlack,
    /// VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE.
    OpaqueWhite,
}

crate::named!(Border, "border colour", "border colours", {
    TransparentBlack => "transparent-black",
    OpaqueBlack => "opaque-black",
    OpaqueWhite => "opaque-white",
});

impl Border {
    /// The colour as RGBA.
    pub fn rgba(self) -> [f64; 4] {
        match self {
            Border::TransparentBlack => [0.0; 4],
            Border::OpaqueBlack => [0.0, 0.0, 0.0, 1.0],
            Border::OpaqueWhite => [1.0; 4],
        }
    }
}

/// c / 255 for every 8-bit UNORM value (Vulkan "Conversion from Normalized Fixed-Point to
/// Floating-Point"): the same quotients as dividing, looked up, as the model reads millions.
static UNORM8: [f64; 256] = {
    let mut table = [0.0; 256];
    let mut c = 0;
    while c < 256 {
        table[c] = c as f64 / 255.0;
        c += 1;
    }
    table
};

/// Texel formats the textures are stored in; the same enum tells the GPU path which
/// `VkFormat` to create and the CPU model how to decode a texel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TexelFormat {
    /// R8G8B8A8_UNORM: c / 255 (Vulkan "Conversion from Normalized Fixed-Point to Floating-Point").
    Rgba8Unorm,
    /// R16G16_SNORM: max(c / 32767, -1).
    Rg16Snorm,
    /// R8G8_SNORM: max(c / 127, -1). The DSDT (ds, dt) offsets.
    Rg8Snorm,
    /// R8_UNORM: c / 255. The MAG channel of DSDT_MAG.
    R8Unorm,
    /// R8G8B8A8_SNORM: max(c / 127, -1). (ds, dt, 1) for DOT_PRODUCT_TEXTURE_2D.
    Rgba8Snorm,
    /// R16G16B16A16_SFLOAT: the normal itself, in half floats.
    Rgba16Sfloat,
}

impl TexelFormat {
    /// The bytes of one texel.
    pub fn bytes_per_texel(self) -> usize {
        match self {
            TexelFormat::Rgba8Unorm | TexelFormat::Rg16Snorm | TexelFormat::Rgba8Snorm => 4,
            TexelFormat::Rg8Snorm => 2,
            TexelFormat::Rgba16Sfloat => 8,
            TexelFormat::R8Unorm => 1,
        }
    }

    /// One step of the stored code, in decoded units: what a filtered result may be rounded
    /// by when the implementation filters at the format's own precision.
    pub fn step(self) -> f64 {
        match self {
            TexelFormat::Rgba8Unorm | TexelFormat::R8Unorm => 1.0 / 255.0,
            TexelFormat::Rg16Snorm => 1.0 / 32767.0,
            TexelFormat::Rg8Snorm | TexelFormat::Rgba8Snorm => 1.0 / 127.0,
            // Half floats near 1: one ULP (filtering in half precision may round).
            TexelFormat::Rgba16Sfloat => 1.0 / 1024.0,
        }
    }

    /// The texel at byte offset `at` as four floats, unused channels (0, 0, 1) as Vulkan's
    /// "Conversion to RGBA" fills them.
    pub fn decode(self, bytes: &[u8], at: usize) -> [f64; 4] {
        match self {
            TexelFormat::Rgba8Unorm => {
                let c = &bytes[at..at + 4];
                let unorm = |i: usize| UNORM8[usize::from(c[i])];
                [unorm(0), unorm(1), unorm(2), unorm(3)]
            }
            TexelFormat::Rg16Snorm => {
                let hi = i16::from_le_bytes([bytes[at], bytes[at + 1]]);
                let lo = i16::from_le_bytes([bytes[at + 2], bytes[at + 3]]);
                let snorm = |c: i16| (f64::from(c) / 32767.0).max(-1.0);
                [snorm(hi), snorm(lo), 0.0, 1.0]
            }
            TexelFormat::Rg8Snorm => {
                let snorm = |c: u8| (f64::from(c as i8) / 127.0).max(-1.0);
                [snorm(bytes[at]), snorm(bytes[at + 1]), 0.0, 1.0]
            }
            TexelFormat::R8Unorm => [f64::from(bytes[at]) / 255.0, 0.0, 0.0, 1.0],
            TexelFormat::Rgba8Snorm => {
                let c = &bytes[at..at + 4];
                [0, 1, 2, 3].map(|i| (f64::from(c[i] as i8) / 127.0).max(-1.0))
            }
            TexelFormat::Rgba16Sfloat => [0, 1, 2, 3].map(|i| {
                half::f16::from_le_bytes([bytes[at + 2 * i], bytes[at + 2 * i + 1]]).to_f64()
            }),
        }
    }
}

impl TexelFormat {
    /// The texel `v` in this format, appended to `out`: `decode`'s inverse, each channel rounded
    /// to nearest and clamped to the format's range (the unused channels are not stored).
    pub fn encode(self, v: [f64; 4], out: &mut Vec<u8>) {
        let unorm8 = |c: f64| (c * 255.0).round().clamp(0.0, 255.0) as u8;
        let snorm8 = |c: f64| ((c * 127.0).round().clamp(-127.0, 127.0) as i8) as u8;
        match self {
            TexelFormat::Rgba8Unorm => out.extend(v.map(unorm8)),
            TexelFormat::R8Unorm => out.push(unorm8(v[0])),
            TexelFormat::Rg8Snorm => out.extend([snorm8(v[0]), snorm8(v[1])]),
            TexelFormat::Rgba8Snorm => out.extend(v.map(snorm8)),
            TexelFormat::Rg16Snorm => {
                for c in [v[0], v[1]] {
                    let q = (c * 32767.0).round().clamp(-32767.0, 32767.0) as i16;
                    out.extend(q.to_le_bytes());
                }
            }
            TexelFormat::Rgba16Sfloat => {
                for c in v {
                    out.extend(half::f16::from_f64(c).to_le_bytes());
                }
            }
        }
    }
}

/// A 2D texel image, tightly packed rows.
#[derive(Clone, Debug)]
pub struct Texture2d {
    /// The width in texels.
    pub width: u32,
    /// The height in texels.
    pub height: u32,
    /// How the bytes hold a texel.
    pub format: TexelFormat,
    /// The texels, row by row.
    pub bytes: Vec<u8>,
}

impl Texture2d {
    /// The texel (x, y) as four floats (Vulkan "Conversion to RGBA").
    pub fn texel(&self, x: u32, y: u32) -> [f64; 4] {
        let at = (y as usize * self.width as usize + x as usize) * self.format.bytes_per_texel();
        self.format.decode(&self.bytes, at)
    }
}

/// The two normal-map encodings of the true-reflective program.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NormalFormat {
    /// RGB8 in R8G8B8A8_UNORM, decoded with EXPAND_NORMAL (2c - 1).
    Rgb8,
    /// Signed HILO8 (NV_texture_shader3) in R8G8_SNORM, decoded like HILO16.
    Hilo8,
    /// Signed HILO16 in R16G16_SNORM, z = sqrt(max(0, 1 - hi^2 - lo^2)) on the filtered (hi, lo).
    Hilo16,
    /// The normal itself in R16G16B16A16_SFLOAT (a modern float map, for comparison).
    Rgba16f,
}

crate::named!(NormalFormat, "normal format", "normal formats", {
    Rgb8 => "rgb8",
    Hilo8 => "hilo8",
    Hilo16 => "hilo16",
    Rgba16f => "rgba16f",
});

impl NormalFormat {
    /// The formats the suite sweeps.
    pub const ALL: [NormalFormat; 3] = [
        NormalFormat::Rgb8,
        NormalFormat::Hilo8,
        NormalFormat::Hilo16,
    ];

    /// The texel format the normal map is stored in.
    pub fn texel_format(self) -> TexelFormat {
        match self {
            NormalFormat::Rgb8 => TexelFormat::Rgba8Unorm,
            NormalFormat::Hilo8 => TexelFormat::Rg8Snorm,
            NormalFormat::Hilo16 => TexelFormat::Rg16Snorm,
            NormalFormat::Rgba16f => TexelFormat::Rgba16Sfloat,
        }
    }

    /// Encodes unit normals; RGB8 rounds (n + 1) * 127.5 to nearest, HILO8 n * 127, HILO16
    /// n * 32767.
    pub fn encode(self, size: u32, normals: &[DVec3]) -> Texture2d {
        self.encode_rect(size, size, normals)
    }

    /// The same for a `width` x `height` map (row by row).
    pub fn encode_rect(self, width: u32, height: u32, normals: &[DVec3]) -> Texture2d {
        let mut bytes = Vec::with_capacity(normals.len() * 4);
        for n in normals {
            match self {
                NormalFormat::Rgb8 => {
                    let c = |v: f64| ((v + 1.0) * 127.5).round().clamp(0.0, 255.0) as u8;
                    bytes.extend_from_slice(&[c(n.x), c(n.y), c(n.z), 255]);
                }
                NormalFormat::Hilo8 => bytes.extend_from_slice(&[snorm8(n.x), snorm8(n.y)]),
                NormalFormat::Rgba16f => {
                    for v in [n.x, n.y, n.z, 1.0] {
                        bytes.extend_from_slice(&half::f16::from_f64(v).to_le_bytes());
                    }
                }
                NormalFormat::Hilo16 => {
                    let c = |v: f64| (v * 32767.0).round().clamp(-32767.0, 32767.0) as i16;
                    bytes.extend_from_slice(&c(n.x).to_le_bytes());
                    bytes.extend_from_slice(&c(n.y).to_le_bytes());
                }
            }
        }
        Texture2d {
            width,
            height,
            format: self.texel_format(),
            bytes,
        }
    }
}

/// The offset maps of the EMBM techniques, made from the same height field as the normal maps:
/// (ds, dt) = (n.x / n.z, n.y / n.z), the slopes, clamped to the DSDT range [-1, 1].
fn slopes(normals: &[DVec3]) -> impl Iterator<Item = (f64, f64)> + '_ {
    normals
        .iter()
        .map(|n| ((n.x / n.z).clamp(-1.0, 1.0), (n.y / n.z).clamp(-1.0, 1.0)))
}

fn snorm8(v: f64) -> u8 {
    ((v * 127.0).round().clamp(-127.0, 127.0) as i8) as u8
}

/// DSDT8 as R8G8_SNORM.
pub fn dsdt_map(size: u32, normals: &[DVec3]) -> Texture2d {
    let bytes = slopes(normals)
        .flat_map(|(ds, dt)| [snorm8(ds), snorm8(dt)])
        .collect();
    Texture2d {
        width: size,
        height: size,
        format: TexelFormat::Rg8Snorm,
        bytes,
    }
}

/// Unit normals from an RGB8 normal map's RGBA8 texels, n = normalize(2c/255 - 1); `name`
/// names the map in the error of a texel that encodes no unit normal.
pub fn normals_from_rgba8(rgba: &[u8], name: &str) -> Result<Vec<DVec3>> {
    let mut normals = Vec::with_capacity(rgba.len() / 4);
    for p in rgba.chunks_exact(4) {
        let n = DVec3::new(p[0].into(), p[1].into(), p[2].into()) * (2.0 / 255.0) - DVec3::ONE;
        ensure!(
            n.length() > 0.5,
            "normal map {name}: texel {:?} is not a unit normal in RGB8 (2c/255 - 1) encoding",
            &p[..3]
        );
        normals.push(n.normalize());
    }
    Ok(normals)
}

/// A DSDT image's RGBA8 texels (`width` x `height`) with the D3D bias (ds = (R - 128)/127,
/// dt = (G - 128)/127, mag = B/255) as the DSDT, (ds, dt, 1) and MAG maps.
pub fn dsdt_from_rgba8(width: u32, height: u32, rgba: &[u8]) -> (Texture2d, Texture2d, Texture2d) {
    let signed = |c: u8| ((i16::from(c) - 128).clamp(-127, 127) as i8) as u8;
    let pixels = || rgba.chunks_exact(4);
    let dsdt = pixels()
        .flat_map(|p| [signed(p[0]), signed(p[1])])
        .collect();
    let one = pixels()
        .flat_map(|p| [signed(p[0]), signed(p[1]), 127, 127])
        .collect();
    let mag = pixels().map(|p| p[2]).collect();
    let tex = |format, bytes| Texture2d {
        width,
        height,
        format,
        bytes,
    };
    (
        tex(TexelFormat::Rg8Snorm, dsdt),
        tex(TexelFormat::Rgba8Snorm, one),
        tex(TexelFormat::R8Unorm, mag),
    )
}

/// (ds, dt, 1) as R8G8B8A8_SNORM, the "normal" of DOT_PRODUCT_TEXTURE_2D (OBM header comment).
pub fn dsdt_one_map(size: u32, normals: &[DVec3]) -> Texture2d {
    let bytes = slopes(normals)
        .flat_map(|(ds, dt)| [snorm8(ds), snorm8(dt), 127, 127])
        .collect();
    Texture2d {
        width: size,
        height: size,
        format: TexelFormat::Rgba8Snorm,
        bytes,
    }
}

/// The MAG channel of DSDT_MAG as R8_UNORM: the height, normalised to [0, 1], so dimples
/// reflect less. Vulkan has no format that mixes signed (ds, dt) with an unsigned mag, so
/// DSDT_MAG travels as two images sampled at the same coordinates; filtering is per channel,
/// so the result is that of one DSDT_MAG fetch.
pub fn mag_map(height: &HeightField) -> Texture2d {
    let (lo, hi) = height
        .h
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let bytes = height
        .h
        .iter()
        .map(|&v| (((v - lo) / (hi - lo).max(1e-9)) * 255.0).round() as u8)
        .collect();
    Texture2d {
        width: height.size,
        height: height.size,
        format: TexelFormat::R8Unorm,
        bytes,
    }
}

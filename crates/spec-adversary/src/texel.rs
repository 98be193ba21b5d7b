//! Texels from the stored bytes to the floats the shader filters ("Conversion from Normalized
//! Fixed-Point to Floating-Point"), written from the spec's formulas and not from the model's
//! decode: f = c / (2^b - 1) for UNORM, max(c / (2^(b-1) - 1), -1) for SNORM, half floats as
//! they are; the unused channels (0, 0, 1) of "Conversion to RGBA".

use model::freedoms::{FreedomId as Row, CONVERSION_RELAXED_STEPS, SAMPLING_RELATIVE};
use model::texture::{TexelFormat, Texture2d};

use crate::arith::directed;
use crate::choice::Chooser;

/// One step of a format's code, in converted units.
pub fn step(format: TexelFormat) -> f64 {
    match format {
        TexelFormat::Rgba8Unorm | TexelFormat::R8Unorm => 1.0 / 255.0,
        TexelFormat::Rg16Snorm => 1.0 / 32767.0,
        TexelFormat::Rg8Snorm | TexelFormat::Rgba8Snorm => 1.0 / 127.0,
        TexelFormat::Rgba16Sfloat => 1.0 / 1024.0,
    }
}

/// The channels a format stores; the rest are the constants of "Conversion to RGBA".
pub fn channels(format: TexelFormat) -> usize {
    match format {
        TexelFormat::Rgba8Unorm | TexelFormat::Rgba8Snorm | TexelFormat::Rgba16Sfloat => 4,
        TexelFormat::Rg16Snorm | TexelFormat::Rg8Snorm => 2,
        TexelFormat::R8Unorm => 1,
    }
}

fn bytes_per_texel(format: TexelFormat) -> usize {
    match format {
        TexelFormat::Rgba8Unorm | TexelFormat::Rg16Snorm | TexelFormat::Rgba8Snorm => 4,
        TexelFormat::Rg8Snorm => 2,
        TexelFormat::R8Unorm => 1,
        TexelFormat::Rgba16Sfloat => 8,
    }
}

/// The exact value of channel `c` of the texel at byte offset `at`.
fn exact_channel(format: TexelFormat, bytes: &[u8], at: usize, c: usize) -> f64 {
    match format {
        TexelFormat::Rgba8Unorm | TexelFormat::R8Unorm => f64::from(bytes[at + c]) / 255.0,
        TexelFormat::Rg8Snorm | TexelFormat::Rgba8Snorm => {
            (f64::from(bytes[at + c] as i8) / 127.0).max(-1.0)
        }
        TexelFormat::Rg16Snorm => {
            let v = i16::from_le_bytes([bytes[at + 2 * c], bytes[at + 2 * c + 1]]);
            (f64::from(v) / 32767.0).max(-1.0)
        }
        TexelFormat::Rgba16Sfloat => {
            half::f16::from_le_bytes([bytes[at + 2 * c], bytes[at + 2 * c + 1]]).to_f64()
        }
    }
}

/// The exact RGBA of texel (x, y) of a texture's bytes, unused channels (0, 0, 1).
pub fn exact(format: TexelFormat, bytes: &[u8], width: u32, x: u32, y: u32) -> [f64; 4] {
    let at = (y as usize * width as usize + x as usize) * bytes_per_texel(format);
    let mut out = [0.0, 0.0, 0.0, 1.0];
    for (c, v) in out.iter_mut().enumerate().take(channels(format)) {
        *v = exact_channel(format, bytes, at, c);
    }
    out
}

/// The exact texel of a 2D texture.
pub fn exact_2d(tex: &Texture2d, x: u32, y: u32) -> [f64; 4] {
    exact(tex.format, &tex.bytes, tex.width, x, y)
}

/// A texel as this implementation converts it: the exact value rounded to fp32 either way
/// (spec seeds), or anywhere within the spec's "about 1 part in 10^5" and the CTS's one step
/// (CTS seeds, the relaxed tolerance).
pub fn converted(ch: &mut Chooser, format: TexelFormat, exact: [f64; 4]) -> [f32; 4] {
    let relaxed = ch.relaxed(Row::TexelConversion);
    let stored = channels(format);
    let mut c = 0;
    exact.map(|v| {
        c += 1;
        // The unused channels are constants, not conversions.
        if c > stored {
            return v as f32;
        }
        let lean = ch.lean(Row::TexelConversion);
        if relaxed {
            let reach = SAMPLING_RELATIVE * v.abs() + CONVERSION_RELAXED_STEPS * step(format);
            // Inside the reach, so the fp32 rounding cannot carry it out.
            directed(v + 0.999 * lean * reach, -lean)
        } else {
            directed(v, lean)
        }
    })
}

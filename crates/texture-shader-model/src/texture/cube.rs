//! The environment: cube maps (procedural, or six PNG files) and the sphere map the 2D
//! techniques bake from them.

use glam::DVec3;

use super::{TexelFormat, Texture2d};

/// The 2D environment map of the offset techniques: a sphere map of `cube` seen along -z, so
/// that (s, t) = 0.5 + 0.5 n.xy of an eye-space normal n looks up what a mirror with that
/// normal reflects (r = 2 n (n.v) - v, v = +z). Outside the unit disc the rim is repeated.
pub fn sphere_map(cube: &CubeMap, size: u32) -> Texture2d {
    let mut bytes = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let nx = 2.0 * (x as f64 + 0.5) / size as f64 - 1.0;
            let ny = 2.0 * (y as f64 + 0.5) / size as f64 - 1.0;
            let len = (nx * nx + ny * ny).sqrt().max(1.0);
            let (nx, ny) = (nx / len, ny / len);
            let n = DVec3::new(nx, ny, (1.0 - nx * nx - ny * ny).max(0.0).sqrt());
            let r = 2.0 * n * n.z - DVec3::Z;
            let c = cube.nearest(r);
            bytes.extend_from_slice(&c);
        }
    }
    Texture2d {
        width: size,
        height: size,
        format: TexelFormat::Rgba8Unorm,
        bytes,
    }
}

/// Cube faces in Vulkan layer order: +X, -X, +Y, -Y, +Z, -Z.
pub const FACE_NAMES: [&str; 6] = ["px", "nx", "py", "ny", "pz", "nz"];

/// A cube map of six square RGBA8 faces in Vulkan layer order.
#[derive(Clone, Debug)]
pub struct CubeMap {
    /// The side of a face in texels.
    pub size: u32,
    /// RGBA8 texels of each face, row by row, in Vulkan order +X -X +Y -Y +Z -Z.
    pub faces: [Vec<u8>; 6],
}

/// Face of direction r: the largest |component|, ties z > y > x as Vulkan recommends and
/// lavapipe does; the sign bit picks the face, so -0.0 selects the negative one (lavapipe).
pub fn select_face(r: [f64; 3]) -> usize {
    let [ax, ay, az] = r.map(f64::abs);
    let (axis, value) = if az >= ax && az >= ay {
        (2, r[2])
    } else if ay >= ax {
        (1, r[1])
    } else {
        (0, r[0])
    };
    2 * axis + usize::from(value.is_sign_negative())
}

/// (sc, tc, |ma|) of r on `face`, from the table in "Cube Map Face Selection".
pub fn face_components(face: usize, r: [f64; 3]) -> (f64, f64, f64) {
    let [x, y, z] = r;
    match face {
        0 => (-z, -y, x.abs()),
        1 => (z, -y, x.abs()),
        2 => (x, z, y.abs()),
        3 => (x, -z, y.abs()),
        4 => (x, -y, z.abs()),
        _ => (-x, -y, z.abs()),
    }
}

/// Face coordinates s = (sc/|ma| + 1)/2, t = (tc/|ma| + 1)/2.
pub fn face_coords(face: usize, r: [f64; 3]) -> [f64; 2] {
    let (sc, tc, ma) = face_components(face, r);
    [0.5 * sc / ma + 0.5, 0.5 * tc / ma + 0.5]
}

/// The direction through face coordinates (sc, tc) in [-1, 1] of `face`: the inverse of the
/// table in Vulkan "Cube Map Face Selection" (+X: sc = -rz, tc = -ry; ...).
pub fn face_direction(face: usize, sc: f64, tc: f64) -> DVec3 {
    match face {
        0 => DVec3::new(1.0, -tc, -sc),
        1 => DVec3::new(-1.0, -tc, sc),
        2 => DVec3::new(sc, 1.0, tc),
        3 => DVec3::new(sc, -1.0, -tc),
        4 => DVec3::new(sc, -tc, 1.0),
        _ => DVec3::new(-sc, -tc, -1.0),
    }
}

impl CubeMap {
    /// Every face tells itself apart: its own base colour, brightness ramps along s (red-ish)
    /// and t (green-ish) so a flipped or rotated face shows, a grid every size/8 texels, and a
    /// bright light lobe around one direction so the reflection has a highlight to follow.
    ///
    /// Made once per size in a process (`super::kept`).
    pub fn procedural(size: u32) -> Self {
        static MADE: super::Kept<u32, CubeMap> = super::Kept::new();
        super::kept(&MADE, size, || Self::generate(size))
    }

    fn generate(size: u32) -> Self {
        const BASE: [[f64; 3]; 6] = [
            [0.80, 0.25, 0.20],
            [0.20, 0.70, 0.75],
            [0.30, 0.75, 0.25],
            [0.70, 0.25, 0.70],
            [0.25, 0.35, 0.85],
            [0.85, 0.75, 0.20],
        ];
        let light = DVec3::new(0.4, 0.8, 0.45).normalize();
        let grid = (size / 8).max(1);
        let faces = std::array::from_fn(|face| {
            let mut bytes = Vec::with_capacity((size * size * 4) as usize);
            for y in 0..size {
                for x in 0..size {
                    let s = (x as f64 + 0.5) / size as f64;
                    let t = (y as f64 + 0.5) / size as f64;
                    let d = face_direction(face, 2.0 * s - 1.0, 2.0 * t - 1.0).normalize();
                    let base = BASE[face];
                    let ramp = [0.55 + 0.45 * s, 0.55 + 0.45 * t, 0.8];
                    let on_grid = x % grid == 0 || y % grid == 0;
                    let lobe = d.dot(light).max(0.0).powi(24);
                    let mut rgb = [0u8; 3];
                    for c in 0..3 {
                        let v = base[c] * ramp[c] * if on_grid { 0.45 } else { 1.0 } + lobe;
                        rgb[c] = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
                    }
                    bytes.extend_from_slice(&[rgb[0], rgb[1], rgb[2], 255]);
                }
            }
            bytes
        });
        Self { size, faces }
    }

    /// The texel (x, y) of `face` as four floats.
    pub fn texel(&self, face: usize, x: u32, y: u32) -> [f64; 4] {
        let at = ((y * self.size + x) * 4) as usize;
        TexelFormat::Rgba8Unorm.decode(&self.faces[face], at)
    }

    /// The bytes of texels `x` (a range) of row `y` of `face`, RGBA8 each.
    pub fn row(&self, face: usize, y: u32, x: std::ops::Range<u32>) -> &[u8] {
        let at = |x: u32| ((y * self.size + x) * 4) as usize;
        &self.faces[face][at(x.start)..at(x.end)]
    }

    /// The stored texel nearest to direction d (used to bake derived maps, not by the model).
    pub fn nearest(&self, d: DVec3) -> [u8; 4] {
        let r = d.to_array();
        let face = select_face(r);
        let [s, t] = face_coords(face, r);
        let texel = |v: f64| {
            ((v * f64::from(self.size)).floor() as i64).clamp(0, i64::from(self.size) - 1) as u32
        };
        let at = ((texel(t) * self.size + texel(s)) * 4) as usize;
        self.faces[face][at..at + 4].try_into().expect("4 bytes")
    }
}

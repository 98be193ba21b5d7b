//! What hello_reflect draws: a screen-filling quad with a rippled normal map, reflecting a cube
//! whose six faces are six colours, each lettered with its name. The texture coordinates are
//! derived here the way docs/technique.md derives them: the texel matrix C·M⁻ᵀ·S and the eye
//! vector E, per vertex. The other way in is `read_scene`: the raw inputs the library's tests
//! write from its own `quad` scene.

use glam::{Mat3, Vec3};

use crate::exercise::Exercise;

/// One vertex as the vertex shader reads it, five vec4 attributes at locations 0 to 4.
/// `#[repr(C)]` and `Pod` because its bytes are the vertex buffer.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Clip-space position.
    pub position: [f32; 4],
    /// Stage 0: the normal map's (s, t), then 0 and 1.
    pub normal_st: [f32; 4],
    /// Stages 1 to 3: row i of the texel matrix in (s, t, r), component i of E in q.
    pub rows: [[f32; 4]; 3],
}

/// The inputs of one picture: vertices, the normal map (RGBA8, n = 2c - 1) and six cube faces.
pub struct Scene {
    pub width: u32,
    pub height: u32,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub normal_size: (u32, u32),
    pub normal: Vec<u8>,
    pub cube_size: u32,
    /// The six faces' RGBA8 texels in Vulkan's layer order +X -X +Y -Y +Z -Z.
    pub cube: Vec<u8>,
}

pub const SIZE: u32 = 256;
const NORMAL_SIDE: u32 = 64;
pub const FACE_SIDE: u32 = 64;

/// Each face's colour, +X -X +Y -Y +Z -Z: red, cyan, green, magenta, blue, yellow.
pub const FACE_COLOURS: [[u8; 3]; 6] = [
    [230, 60, 60],
    [60, 200, 200],
    [60, 200, 60],
    [200, 60, 200],
    [60, 60, 230],
    [220, 220, 60],
];
/// A face's letters are its colour times this: darker, the same hue.
pub const LETTER_SHADE: f32 = 0.4;

/// The quad in eye space (the eye at the origin, looking down -z), two units in front of it:
/// the corners' positions p and their normal-map coordinates (s, t).
const CORNERS: [([f32; 3], [f32; 2]); 4] = [
    ([-1.0, -1.0, -2.0], [0.0, 0.0]),
    ([1.0, -1.0, -2.0], [1.0, 0.0]),
    ([1.0, 1.0, -2.0], [1.0, 1.0]),
    ([-1.0, 1.0, -2.0], [0.0, 1.0]),
];

/// The example's own scene, with the exercises that change its inputs applied.
pub fn own_scene(exercises: &[Exercise]) -> Scene {
    let flat = exercises.contains(&Exercise::FlatNormals);
    Scene {
        width: SIZE,
        height: SIZE,
        vertices: quad_vertices(exercises),
        indices: vec![0, 1, 2, 0, 2, 3],
        normal_size: (NORMAL_SIDE, NORMAL_SIDE),
        normal: normal_map(flat),
        cube_size: FACE_SIDE,
        cube: lettered_cube(),
    }
}

/// The surface frame from the (s, t) mapping: T = dp/ds and B = dp/dt along the quad's edges,
/// N = T x B. s grows to the right and t up the screen, so T = +x, B = +y, N = +z, towards the
/// eye: a right-handed frame, the one the normal map's own convention (below) assumes.
fn tangent_frame() -> Mat3 {
    let p = |i: usize| Vec3::from(CORNERS[i].0);
    let (ds, dt) = (
        CORNERS[1].1[0] - CORNERS[0].1[0],
        CORNERS[3].1[1] - CORNERS[0].1[1],
    );
    let tangent = (p(1) - p(0)) / ds;
    let binormal = (p(3) - p(0)) / dt;
    let normal = tangent.cross(binormal);
    Mat3::from_cols(
        tangent.normalize(),
        binormal.normalize(),
        normal.normalize(),
    )
}

/// Every vertex's texture coordinates. The texel matrix is C·M⁻ᵀ·S with S = [T B N] as
/// columns, M the modelview (the identity: the corners are given in eye space) and C the
/// eye-to-cube rotation (the identity: the cube is fixed to the eye). Its rows go into (s, t, r)
/// of stages 1 to 3; here they equal T, B and N only because S is the identity, so a mesh with
/// any other frame needs the product as written. E = C (eye - p) goes into q.
fn quad_vertices(exercises: &[Exercise]) -> Vec<Vertex> {
    let (modelview, to_cube) = (Mat3::IDENTITY, Mat3::IDENTITY);
    let texel_matrix = to_cube * modelview.inverse().transpose() * tangent_frame();
    let mut rows = [0, 1, 2].map(|i| texel_matrix.row(i));
    if exercises.contains(&Exercise::SwapRows) {
        rows.swap(0, 1);
    }
    CORNERS
        .map(|(p, st)| {
            let p = Vec3::from(p);
            let eye = if exercises.contains(&Exercise::ConstantEye) {
                Vec3::new(0.0, 0.0, 2.0)
            } else {
                to_cube * -p
            };
            Vertex {
                // Vulkan's clip y points down the framebuffer, so clip y = -p.y. Every corner
                // is at the same depth, so w = 1 draws what a 53° perspective camera sees:
                // the divide by a constant w changes no pixel and no interpolation.
                position: [p.x, -p.y, 0.5, 1.0],
                normal_st: [st[0], st[1], 0.0, 1.0],
                rows: [0, 1, 2].map(|i| rows[i].extend(eye[i]).to_array()),
            }
        })
        .to_vec()
}

/// The normal map: the height field h(s, t) = (cos 12s - sin 12t)/30, whose normal in the
/// tangent frame is (-dh/ds, -dh/dt, 1), normalised, with x along s and y along t (OpenGL's
/// convention: green grows with t). Texel row j is t = (j + 0.5)/64 ("Texel Coordinate
/// Systems"). Stored as c = (n + 1)/2 in RGBA8, which EXPAND_NORMAL's 2c - 1 undoes.
fn normal_map(flat: bool) -> Vec<u8> {
    let n = NORMAL_SIDE;
    let mut texels = Vec::with_capacity((n * n * 4) as usize);
    for j in 0..n {
        for i in 0..n {
            let (s, t) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
            let slope = if flat {
                Vec3::Z
            } else {
                Vec3::new(0.4 * (12.0 * s).sin(), 0.4 * (12.0 * t).cos(), 1.0)
            };
            let normal = slope.normalize();
            let encode = |c: f32| ((c + 1.0) * 127.5).round() as u8;
            texels.extend_from_slice(&[encode(normal.x), encode(normal.y), encode(normal.z), 255]);
        }
    }
    texels
}

/// Six faces of `FACE_SIDE` texels, each its colour with its name ("+X" ... "-Z") written
/// upright in the face's texel rows, 3 texels to a font pixel, so that the picture shows how
/// Vulkan orients each face ("Cube Map Face Selection").
fn lettered_cube() -> Vec<u8> {
    use font8x8::UnicodeFonts;
    const NAMES: [&str; 6] = ["+X", "-X", "+Y", "-Y", "+Z", "-Z"];
    const SCALE: u32 = 3;
    let side = FACE_SIDE;
    let (left, top) = ((side - 16 * SCALE) / 2, (side - 8 * SCALE) / 2);
    let mut texels = Vec::with_capacity((6 * side * side * 4) as usize);
    for (name, colour) in NAMES.iter().zip(FACE_COLOURS) {
        let glyphs: Vec<[u8; 8]> = name
            .chars()
            .map(|c| font8x8::BASIC_FONTS.get(c).unwrap_or([0; 8]))
            .collect();
        let lit = |x: u32, y: u32| {
            let (gx, gy) = (x.checked_sub(left)? / SCALE, y.checked_sub(top)? / SCALE);
            let glyph = glyphs.get((gx / 8) as usize)?;
            let row = *glyph.get(gy as usize)?;
            // font8x8 keeps a row's leftmost pixel in its lowest bit.
            Some(row >> (gx % 8) & 1 == 1)
        };
        for y in 0..side {
            for x in 0..side {
                let shade = if lit(x, y) == Some(true) {
                    LETTER_SHADE
                } else {
                    1.0
                };
                let [r, g, b] = colour.map(|c| (f32::from(c) * shade).round() as u8);
                texels.extend_from_slice(&[r, g, b, 255]);
            }
        }
    }
    texels
}

/// The cube face (0 to 5: +X -X +Y -Y +Z -Z) an RGBA8 pixel of the own scene's picture
/// shows: its colour is a blend of one face's colour and that face's letter shade (the same
/// hue, `LETTER_SHADE` as bright). A pixel that blends two faces, on a face edge, is none:
/// 6 steps off the line is two rounded filter weights' worth.
pub fn face_shown(pixel: &[u8]) -> Option<usize> {
    let p = [0, 1, 2].map(|i| f32::from(pixel[i]));
    let off_line = |c: [u8; 3]| {
        let c = c.map(f32::from);
        let along =
            (p[0] * c[0] + p[1] * c[1] + p[2] * c[2]) / (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        let along = along.clamp(LETTER_SHADE, 1.0);
        (0..3)
            .map(|i| (p[i] - along * c[i]).abs())
            .fold(0.0, f32::max)
    };
    let (face, off) = FACE_COLOURS
        .iter()
        .map(|c| off_line(*c))
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    (off <= 6.0).then_some(face)
}

/// The raw inputs the library's tests write from its `quad` scene: meta.txt (width height
/// normal_width normal_height cube_size), vertices.bin, indices.bin, normal.rgba, cube.rgba.
pub fn read_scene(dir: &std::path::Path) -> Result<Scene, String> {
    let read = |name: &str| {
        std::fs::read(dir.join(name)).map_err(|e| format!("{}: {e}", dir.join(name).display()))
    };
    let meta = String::from_utf8_lossy(&read("meta.txt")?).into_owned();
    let m: Vec<u32> = meta
        .split_whitespace()
        .map(|v| {
            v.parse()
                .map_err(|_| format!("meta.txt: {v:?} is not a number"))
        })
        .collect::<Result<_, _>>()?;
    let [width, height, nw, nh, cube_size] = m[..] else {
        return Err(format!(
            "meta.txt holds {} numbers; it needs five: width height normal_width normal_height cube_size",
            m.len()
        ));
    };
    let words = |name: &str| -> Result<Vec<u32>, String> {
        Ok(bytemuck::pod_collect_to_vec::<u8, [u8; 4]>(&read(name)?)
            .into_iter()
            .map(u32::from_le_bytes)
            .collect())
    };
    let scene = Scene {
        width,
        height,
        vertices: bytemuck::pod_collect_to_vec(&read("vertices.bin")?),
        indices: words("indices.bin")?,
        normal_size: (nw, nh),
        normal: read("normal.rgba")?,
        cube_size,
        cube: read("cube.rgba")?,
    };
    let texels = |w: u32, h: u32| u64::from(w) * u64::from(h) * 4;
    if scene.normal.len() as u64 != texels(nw, nh)
        || scene.cube.len() as u64 != 6 * texels(cube_size, cube_size)
        || width == 0
        || height == 0
    {
        return Err(format!(
            "{}: normal.rgba or cube.rgba does not hold the texels meta.txt's sizes say",
            dir.display()
        ));
    }
    Ok(scene)
}

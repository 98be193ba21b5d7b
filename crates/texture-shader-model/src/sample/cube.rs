//! Cube-map sampling: face selection and its ties, the face coordinates, the seamless edge
//! walk, and the ranges a LINEAR or NEAREST cube fetch may return ("Cube Map Face Selection",
//! "Cube Map Edge Handling").

use super::{blend, cell_axes, clamp_to_edge, corner_range, lerp4, Axis, Cell};
use crate::texture::{select_face, CubeMap};

/// Every face whose major component lies within `relative_error` of the largest one: the faces
/// a conformant implementation may pick, given the direction's own error (CTS
/// getPossibleCubeFaces does the same). Always includes `select_face(r)`.
pub fn candidate_faces(r: [f64; 3], relative_error: f64) -> Vec<usize> {
    let mags = r.map(f64::abs);
    let max = mags.iter().copied().fold(0.0, f64::max);
    let mut faces = vec![select_face(r)];
    for axis in 0..3 {
        if mags[axis] < max * (1.0 - 2.0 * relative_error) {
            continue;
        }
        // The sign can only be in doubt when the component itself is within its error of 0.
        let sign_in_doubt = mags[axis] <= max * relative_error;
        for face in [2 * axis, 2 * axis + 1] {
            let sign_matches = (face % 2 == 1) == r[axis].is_sign_negative();
            if (sign_matches || sign_in_doubt) && !faces.contains(&face) {
                faces.push(face);
            }
        }
    }
    faces
}

/// Whether r points to the side of `face` (its major component has the face's sign or is 0).
pub fn major_sign_matches(face: usize, r: [f64; 3]) -> bool {
    let v = r[face / 2];
    if face % 2 == 0 {
        v >= 0.0
    } else {
        v <= 0.0
    }
}

/// The 3D axes of a face: direction = ma * MAJOR + sc * S + tc * T (inverse of the table).
fn face_axes(face: usize) -> ([i64; 3], [i64; 3], [i64; 3]) {
    match face {
        0 => ([1, 0, 0], [0, 0, -1], [0, -1, 0]),
        1 => ([-1, 0, 0], [0, 0, 1], [0, -1, 0]),
        2 => ([0, 1, 0], [1, 0, 0], [0, 0, 1]),
        3 => ([0, -1, 0], [1, 0, 0], [0, 0, -1]),
        4 => ([0, 0, 1], [1, 0, 0], [0, -1, 0]),
        _ => ([0, 0, -1], [-1, 0, 0], [0, -1, 0]),
    }
}

/// Where texel (i, j) of `face`, possibly one texel off the face, lies: the texel of the
/// adjacent face that shares its edge (Vulkan "Cube Map Edge Handling"), or `None` for a texel
/// off both axes (a corner).
pub fn cube_texel(face: usize, i: i64, j: i64, size: u32) -> Option<(usize, u32, u32)> {
    let n = i64::from(size);
    let inside = |v: i64| (0..n).contains(&v);
    match (inside(i), inside(j)) {
        (true, true) => return Some((face, i as u32, j as u32)),
        (false, false) => return None,
        _ => {}
    }
    // Doubled integer coordinates of the texel centre on the cube [-n, n]^3; an off-face texel
    // is pulled back onto the edge, and the major coordinate steps one texel inwards, which
    // lands on the neighbouring face's edge texel.
    let (major, s_axis, t_axis) = face_axes(face);
    let sc = (2 * i + 1 - n).clamp(-n, n);
    let tc = (2 * j + 1 - n).clamp(-n, n);
    let p: [i64; 3] = std::array::from_fn(|k| (n - 1) * major[k] + sc * s_axis[k] + tc * t_axis[k]);
    let axis = (0..3)
        .find(|&k| p[k].abs() == n)
        .expect("an off-face texel reaches the edge");
    let new_face = 2 * axis + usize::from(p[axis] < 0);
    let (_, ns, nt) = face_axes(new_face);
    let dot = |a: [i64; 3]| a[0] * p[0] + a[1] * p[1] + a[2] * p[2];
    let (si, ti) = (dot(ns), dot(nt));
    Some((
        new_face,
        ((si + n - 1) / 2) as u32,
        ((ti + n - 1) / 2) as u32,
    ))
}

/// A bilinear cell wholly on `face`, at texel (x, y).
fn cube_cell(cube: &CubeMap, face: usize, x: u32, y: u32) -> Cell {
    [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(dx, dy)| cube.texel(face, x + dx, y + dy))
}

/// A seamless bilinear cube fetch. The second value is true when the footprint needed a corner
/// texel, which Vulkan only recommends (average of the other three) and the CTS accepts as
/// anything.
pub fn cube_linear(cube: &CubeMap, face: usize, s: Axis, t: Axis) -> ([f64; 4], bool) {
    let n = i64::from(cube.size);
    if s.i0 >= 0 && t.i0 >= 0 && s.i0 + 1 < n && t.i0 + 1 < n {
        // The whole footprint on the face (almost every fetch): the same four texels and the
        // same lerps as below, without the edge walk.
        let cell = cube_cell(cube, face, s.i0 as u32, t.i0 as u32);
        return (blend(&cell, s.frac, t.frac), false);
    }
    let taps = [(0, 0), (1, 0), (0, 1), (1, 1)]
        .map(|(di, dj)| cube_texel(face, s.i0 + di, t.i0 + dj, cube.size));
    let known: Vec<[f64; 4]> = taps
        .iter()
        .flatten()
        .map(|&(f, x, y)| cube.texel(f, x, y))
        .collect();
    let corner = known.len() < 4;
    let average = |v: &[[f64; 4]]| {
        let k = v.len() as f64;
        [0, 1, 2, 3].map(|c| v.iter().map(|t| t[c]).sum::<f64>() / k)
    };
    let texels = taps.map(|tap| match tap {
        Some((f, x, y)) => cube.texel(f, x, y),
        None => average(&known),
    });
    let top = lerp4(texels[0], texels[1], s.frac);
    let bottom = lerp4(texels[2], texels[3], s.frac);
    (lerp4(top, bottom, t.frac), corner)
}

/// NEAREST cube fetch: CLAMP_TO_EDGE on the selected face ("Cube Map Edge Handling").
pub fn cube_nearest(cube: &CubeMap, face: usize, st: [f64; 2]) -> [f64; 4] {
    let n = cube.size;
    let x = clamp_to_edge((st[0] * f64::from(n)).floor() as i64, n);
    let y = clamp_to_edge((st[1] * f64::from(n)).floor() as i64, n);
    cube.texel(face, x, y)
}

/// The range of a LINEAR cube fetch whose face coordinates lie in `s_range` x `t_range`, when
/// they stay inside one bilinear cell of the face (`corner_range`). `None` when the box spans
/// cells or reaches an edge texel's neighbour on another face; the caller then takes every
/// texel's range (`cube_range`).
pub fn cube_linear_cell_range(
    cube: &CubeMap,
    face: usize,
    s_range: [f64; 2],
    t_range: [f64; 2],
    bits: u32,
) -> Option<([f64; 4], [f64; 4])> {
    let n = i64::from(cube.size);
    let on_face = |a: [Axis; 2]| (a[0].i0 >= 0 && a[0].i0 + 1 < n).then_some(a);
    let s = on_face(cell_axes(s_range, cube.size, bits)?)?;
    let t = on_face(cell_axes(t_range, cube.size, bits)?)?;
    // `cube_linear`'s footprint on the face, its four texels read once for the four corners.
    let cell = cube_cell(cube, face, s[0].i0 as u32, t[0].i0 as u32);
    Some(corner_range(s, t, |a, b| blend(&cell, a.frac, b.frac)))
}

/// The per-channel range of every texel a fetch may read when its face coordinates lie in
/// `s_range` x `t_range` on `face`: a filtered value lies between the smallest and largest
/// texel of its footprint (CTS isLinearRangeValid's fast bound). The flag is set when a
/// footprint reaches a cube corner, where the result is unconstrained.
pub fn cube_range(
    cube: &CubeMap,
    face: usize,
    s_range: [f64; 2],
    t_range: [f64; 2],
    filter: crate::Filter,
) -> ([f64; 4], [f64; 4], bool) {
    let n = f64::from(cube.size);
    let (i0, i1, j0, j1) = match filter {
        crate::Filter::Linear => (
            (s_range[0] * n - 0.5).floor() as i64,
            (s_range[1] * n - 0.5).floor() as i64 + 1,
            (t_range[0] * n - 0.5).floor() as i64,
            (t_range[1] * n - 0.5).floor() as i64 + 1,
        ),
        crate::Filter::Nearest => {
            let clamp = |v: f64| clamp_to_edge((v * n).floor() as i64, cube.size) as i64;
            (
                clamp(s_range[0]),
                clamp(s_range[1]),
                clamp(t_range[0]),
                clamp(t_range[1]),
            )
        }
    };
    // On bytes: RGBA8's decoding is monotonic, so the range of the decoded texels is the
    // decoded range of the bytes, and each row of the box on the face is one contiguous slice
    // (an interval box of R can cover a whole face, on every level of the chain).
    let size = i64::from(cube.size);
    let mut range = ByteRange::EMPTY;
    let (on_i0, on_i1) = (i0.max(0), i1.min(size - 1));
    for j in j0..=j1 {
        // The texels off the face (a footprint's neighbours on the adjacent faces, or a
        // corner): a row of the box above or below the face, else the columns left and right.
        let off_face = if (0..size).contains(&j) {
            if on_i0 <= on_i1 {
                range.include_all(cube.row(face, j as u32, on_i0 as u32..on_i1 as u32 + 1));
            }
            (i0..i1.min(-1) + 1).chain(i0.max(size)..i1 + 1)
        } else {
            (i0..i1 + 1).chain(0..0)
        };
        for i in off_face {
            match cube_texel(face, i, j, cube.size) {
                Some((f, x, y)) => range.include_texel(cube.row(f, y, x..x + 1)),
                None => range.corner = true,
            }
        }
    }
    range.decoded()
}

/// The per-channel least and greatest byte of RGBA8 texels, and whether a cube corner was hit.
struct ByteRange {
    lo: [u8; 4],
    hi: [u8; 4],
    any: bool,
    corner: bool,
}

impl ByteRange {
    const EMPTY: Self = ByteRange {
        lo: [u8::MAX; 4],
        hi: [0; 4],
        any: false,
        corner: false,
    };

    /// Four texels a step, lane by lane (pminub/pmaxub on SSE2), then the lanes folded: a
    /// box can cover every texel of a face on every level, and min and max are exact, so the
    /// order they are taken in changes nothing.
    fn include_all(&mut self, texels: &[u8]) {
        let mut lo = [u8::MAX; 16];
        let mut hi = [0u8; 16];
        let mut fours = texels.chunks_exact(16);
        for four in &mut fours {
            for k in 0..16 {
                lo[k] = lo[k].min(four[k]);
                hi[k] = hi[k].max(four[k]);
            }
        }
        for texel in fours.remainder().chunks_exact(4) {
            self.include_texel(texel);
        }
        if texels.len() >= 16 {
            for k in 0..16 {
                self.lo[k % 4] = self.lo[k % 4].min(lo[k]);
                self.hi[k % 4] = self.hi[k % 4].max(hi[k]);
            }
            self.any = true;
        }
    }

    fn include_texel(&mut self, texel: &[u8]) {
        for ((lo, hi), &b) in self.lo.iter_mut().zip(&mut self.hi).zip(texel) {
            *lo = (*lo).min(b);
            *hi = (*hi).max(b);
        }
        self.any = true;
    }

    /// As `include` leaves an empty range: +Inf..-Inf.
    fn decoded(&self) -> ([f64; 4], [f64; 4], bool) {
        let unorm = |b: [u8; 4], empty: f64| {
            b.map(|v| {
                if self.any {
                    f64::from(v) / 255.0
                } else {
                    empty
                }
            })
        };
        (
            unorm(self.lo, f64::INFINITY),
            unorm(self.hi, f64::NEG_INFINITY),
            self.corner,
        )
    }
}

//! `[mesh] kind = "vertices"`: a ported test's own geometry, the raw inputs of the
//! texture-shader stages. Positions are clip-space (x, y, z, w), so screen-aligned and
//! perspective cases both work; `texcoord0` .. `texcoord3` are the (s, t, r, q) of stages
//! 0..3, with the scene's per-vertex set-up bypassed.

use anyhow::{ensure, Result};
use serde::{Deserialize, Serialize};

use model::Vertex;

/// The most vertices a scene file may give (the CPU model rasterises every triangle).
pub const MAX_VERTICES: usize = 65536;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplicitVertices {
    pub positions: Vec<[f64; 4]>,
    /// Triangles as index triples; without them, every three positions are a triangle.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub indices: Vec<u32>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub texcoord0: Vec<[f64; 4]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub texcoord1: Vec<[f64; 4]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub texcoord2: Vec<[f64; 4]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub texcoord3: Vec<[f64; 4]>,
}

impl Default for ExplicitVertices {
    /// One screen-filling quad (two triangles, counter-clockwise), stage 0 at (s, t) in the unit
    /// square, the texel matrix the identity and E = (0, 0, 1): a flat mirror facing the eye.
    fn default() -> Self {
        let corners = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
        let st = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        Self {
            positions: corners.map(|[x, y]| [x, y, 0.5, 1.0]).to_vec(),
            indices: vec![0, 3, 2, 0, 2, 1],
            texcoord0: st.map(|[s, t]| [s, t, 0.0, 1.0]).to_vec(),
            texcoord1: vec![[1.0, 0.0, 0.0, 0.0]; 4],
            texcoord2: vec![[0.0, 1.0, 0.0, 0.0]; 4],
            texcoord3: vec![[0.0, 0.0, 1.0, 1.0]; 4],
        }
    }
}

impl ExplicitVertices {
    pub fn validate(&self) -> Result<()> {
        let n = self.positions.len();
        ensure!(
            (3..=MAX_VERTICES).contains(&n),
            "mesh.positions has {n} vertices: give 3 to {MAX_VERTICES}"
        );
        let finite = |what: &str, v: &[[f64; 4]]| -> Result<()> {
            for (i, p) in v.iter().enumerate() {
                ensure!(
                    p.iter().all(|c| c.is_finite() && c.abs() <= 1e6),
                    "mesh.{what}[{i}] = {p:?}: every component must be finite and within 1e6"
                );
            }
            Ok(())
        };
        finite("positions", &self.positions)?;
        if let Some((i, p)) = self.positions.iter().enumerate().find(|(_, p)| p[3] <= 0.0) {
            anyhow::bail!(
                "mesh.positions[{i}] = {p:?} has w <= 0: every vertex must lie in front of the \
                 eye (clipping against w > 0 is not modelled)"
            );
        }
        for (k, tc) in self.texcoords().iter().enumerate() {
            ensure!(
                tc.is_empty() || tc.len() == n,
                "mesh.texcoord{k} has {} entries for {n} positions",
                tc.len()
            );
            finite(&format!("texcoord{k}"), tc)?;
        }
        let indices = self.indices();
        ensure!(
            !indices.is_empty() && indices.len() % 3 == 0,
            "mesh: {} indices do not make whole triangles (give a multiple of 3)",
            indices.len()
        );
        if let Some(i) = indices.iter().find(|&&i| i as usize >= n) {
            anyhow::bail!("mesh.indices names vertex {i}, but there are {n} positions");
        }
        Ok(())
    }

    /// A stage that divides by q (`texcoord{set}`, for `why`) needs q of one sign across each
    /// triangle, away from 0: perspective-correct interpolation is a convex combination of the
    /// vertices' q, so q then never reaches 0 inside the triangle. The 1e-6 margin keeps s/q
    /// within f32's range: coordinates are at most 1e6 (`validate`), so |s/q| <= 1e12.
    pub fn check_divisor(&self, set: usize, why: &str) -> Result<()> {
        let tc = self.texcoords()[set];
        let q = |i: u32| tc.get(i as usize).map_or(1.0, |c| c[3]);
        for (t, tri) in self.indices().chunks_exact(3).enumerate() {
            let qs = [q(tri[0]), q(tri[1]), q(tri[2])];
            ensure!(
                qs.iter().all(|&v| v >= 1e-6) || qs.iter().all(|&v| v <= -1e-6),
                "mesh.texcoord{set}: triangle {t} (vertices {tri:?}) has q = {qs:?}; {why} \
                 divides by q, so give its three vertices q of one sign, at least 1e-6 from 0"
            );
        }
        Ok(())
    }

    fn texcoords(&self) -> [&Vec<[f64; 4]>; 4] {
        [
            &self.texcoord0,
            &self.texcoord1,
            &self.texcoord2,
            &self.texcoord3,
        ]
    }

    /// The given triangles, or every three positions in order.
    pub fn indices(&self) -> Vec<u32> {
        if self.indices.is_empty() {
            (0..self.positions.len() as u32 / 3 * 3).collect()
        } else {
            self.indices.clone()
        }
    }

    /// The vertices as the vertex shader reads them; a missing set is (0, 0, 0, 1).
    pub fn vertices(&self) -> Vec<Vertex> {
        let tcs = self.texcoords();
        (0..self.positions.len())
            .map(|i| Vertex {
                clip: self.positions[i].map(|c| c as f32),
                tc: std::array::from_fn(|k| {
                    tcs[k]
                        .get(i)
                        .copied()
                        .unwrap_or([0.0, 0.0, 0.0, 1.0])
                        .map(|c| c as f32)
                }),
            })
            .collect()
    }
}

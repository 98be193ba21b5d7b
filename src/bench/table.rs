//! The bench's outputs: the text table (one column list, so a header cannot sit over another
//! column's value), bench.json, frames.csv and the speed-against-error plot.

use std::path::Path;

use anyhow::{Context as _, Result};

use super::{Errors, Report, VariantResult};

/// The table's columns, header and width, in the order `table_row` fills them: one list, so a
/// header cannot sit over another column's value.
pub const TABLE_COLUMNS: [(&str, usize); 16] = [
    ("variant", 25),
    ("median_ms", 9),
    ("p5", 8),
    ("p95", 8),
    ("stddev", 8),
    ("Mpix/s", 7),
    ("fs_inv", 8),
    ("spirv", 6),
    ("spec", 5),
    ("/fill", 7),
    ("/fetch", 7),
    ("/fetch_95%", 13),
    ("angle_max", 10),
    ("angle_p99", 10),
    ("c_max", 6),
    ("c_mean", 7),
];

/// An error cell, or "-" where the variant has no error (a floor or a cost pass).
fn error(r: &VariantResult, cell: impl Fn(&Errors) -> String) -> String {
    r.errors.as_ref().map_or_else(|| "-".into(), cell)
}

/// One variant's cells, in `TABLE_COLUMNS` order.
pub fn table_row(r: &VariantResult) -> Vec<String> {
    vec![
        r.name.clone(),
        format!("{:.3}", r.gpu_ms.median),
        format!("{:.3}", r.gpu_ms.p5),
        format!("{:.3}", r.gpu_ms.p95),
        format!("{:.3}", r.gpu_ms.stddev),
        format!("{:.1}", r.mpix_per_s),
        r.fragment_invocations
            .map(|v| v.to_string())
            .unwrap_or_else(|| "-".into()),
        r.spirv_instructions.to_string(),
        r.spirv_specialised
            .map_or_else(|| "-".into(), |n| n.to_string()),
        format!("{:.3}", r.ratio_to_fill),
        format!("{:.3}", r.ratio_to_fetch),
        format!(
            "{:.3}-{:.3}",
            r.ratio_to_fetch_interval.lo, r.ratio_to_fetch_interval.hi
        ),
        error(r, |e| format!("{:.3e}", e.angle_max)),
        error(r, |e| format!("{:.3e}", e.angle_p99)),
        error(r, |e| e.colour_max.to_string()),
        error(r, |e| format!("{:.3}", e.colour_mean)),
    ]
}

impl Report {
    pub fn table(&self) -> String {
        let line = |cells: Vec<String>| -> String {
            let mut out = String::new();
            for (i, ((_, width), cell)) in TABLE_COLUMNS.iter().zip(cells).enumerate() {
                if i == 0 {
                    out += &format!("{cell:width$}");
                } else {
                    out += &format!(" {cell:>width$}");
                }
            }
            out + "\n"
        };
        let mut s = line(TABLE_COLUMNS.iter().map(|(h, _)| h.to_string()).collect());
        for r in &self.variants {
            s += &line(table_row(r));
        }
        for (name, all, large) in &self.scale_exponents {
            s += &format!(
                "time ~ pixels^{all:.3} for {name} (sizes >= 1024^2: pixels^{large:.3})\n"
            );
        }
        s += &format!("CPU model: {}\n", self.cpu_model);
        if !self.profiles.is_empty() {
            s += "\nwhere the time goes, in units of floor.fetch [95 % interval]\n";
        }
        for p in &self.profiles {
            s += &p.lines();
        }
        if !self.vertex_sweep.is_empty() {
            s += &self.vertex_table();
        }
        s
    }

    /// The vertex sweep: GPU and host time per mesh size and set-up, and where each series
    /// turns vertex-bound.
    fn vertex_table(&self) -> String {
        let mut s = String::from(
            "\nset-up against vertex count\nmesh   setup segments  vertices triangles   gpu_ms  host_setup_ms  gpu/cpu set-up [95 %]\n",
        );
        for p in &self.vertex_sweep {
            let ratio = p.over_cpu_setup.map_or("-".to_string(), |r| r.to_string());
            s += &format!(
                "{:6} {:5} {:8} {:9} {:9} {:8.3} {:14.3}  {}\n",
                p.mesh,
                p.setup,
                p.segments,
                p.vertices,
                p.triangles,
                p.gpu_ms,
                p.cpu_setup_ms,
                ratio
            );
        }
        for b in &self.vertex_bound {
            let from = b
                .from_vertices
                .map_or("not within the sweep".to_string(), |v| {
                    format!("{v} vertices")
                });
            s += &format!(
                "{} {} set-up: fragment-bound plateau {:.3} ms; vertex-bound (>= 2x) from {from}\n",
                b.mesh, b.setup, b.plateau_ms
            );
        }
        s
    }

    /// The table, JSON, per-frame CSV, and the speed-against-error plot (PNG and SVG), into
    /// `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
        std::fs::write(dir.join("bench.json"), serde_json::to_string_pretty(self)?)
            .context("write bench.json")?;
        std::fs::write(dir.join("table.txt"), self.table()).context("write table.txt")?;
        let mut csv = String::from("variant,frame,gpu_ms,cpu_ms\n");
        for r in &self.variants {
            for (i, (g, c)) in r.frames.iter().enumerate() {
                csv += &format!("{},{i},{g:.6},{c:.6}\n", r.name);
            }
        }
        std::fs::write(dir.join("frames.csv"), csv).context("write frames.csv")?;
        super::plot::speed_vs_error(
            self,
            &dir.join("speed-vs-error.png"),
            &dir.join("speed-vs-error.svg"),
        )?;
        if self.vertex_sweep.is_empty() {
            return Ok(());
        }
        super::plot::setup_vs_vertices(
            self,
            &dir.join("setup-vs-vertices.png"),
            &dir.join("setup-vs-vertices.svg"),
        )
    }
}

//! How small `conform --reduce` makes each planted bug's failing case: for every wrong
//! variant of tests/plant, its quick case at the default 256 x 256 runs through
//! `reflectbump --validation conform --reduce` with the variant's SPIR-V, and the reduction's
//! size (triangles, pixels, textures, runs) goes into a Markdown table.
//!
//!     cargo build --release && cargo run --release --example reduce_planted -- [OUT_DIR]

#[path = "../tests/plant/mod.rs"]
mod plant;

use std::path::PathBuf;
use std::process::Command;

fn main() {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "out/reduced".into()),
    );
    let exe = plant::release_exe();
    let mut table = String::from(
        "| variant | case | stage | minimal.toml: triangles, pixels, textures (normal, cube, env) | runs |\n|---|---|---|---|---|\n",
    );
    for v in plant::VARIANTS.iter().filter(|v| v.stage.is_some()) {
        let dir = out.join(v.name);
        let _ = std::fs::remove_dir_all(&dir);
        let spirv = dir.join("spirv");
        plant::compile(v, &spirv);
        let filter = v.quick_filter.replace(r"\.64", r"\.256");
        let output = Command::new(&exe)
            .args(["--validation", "conform", "--reduce"])
            .arg(format!("--filter={filter}"))
            .arg(format!("--out={}", dir.join("conform").display()))
            .env("REFLECTBUMP_SPIRV_DIR", &spirv)
            .output()
            .expect("run reflectbump");
        let stdout = String::from_utf8_lossy(&output.stdout);
        let row = match stdout.lines().find_map(|l| l.strip_prefix("reduced ")) {
            Some(line) => reduced_row(v.name, line),
            None => format!("| `{}` | `{filter}` | - | not reduced | - |\n", v.name),
        };
        eprint!("{row}");
        table.push_str(&row);
    }
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("reductions.md"), &table).unwrap();
    print!("{table}");
}

/// `NAME: stage S, T triangle(s), WxH pixels, textures normal N cube C env E, R runs -> PATH`
/// as a table row.
fn reduced_row(variant: &str, line: &str) -> String {
    let (case, rest) = line.split_once(": ").unwrap_or((line, ""));
    let parts: Vec<&str> = rest.split(", ").collect();
    let field = |i: usize| parts.get(i).copied().unwrap_or("?");
    let runs = field(4).split(" runs").next().unwrap_or("?");
    format!(
        "| `{variant}` | `{case}` | {} | {}, {}, {} | {runs} |\n",
        field(0).trim_start_matches("stage "),
        field(1),
        field(2),
        field(3).trim_start_matches("textures "),
    )
}

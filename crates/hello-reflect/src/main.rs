//! The command: `hello-reflect [--exercise NAME]... [INPUT_DIR] [OUT.png]`. It draws the
//! example's own scene (or, given INPUT_DIR, the raw inputs the library's tests write), saves
//! the PNG (default out/hello_reflect.png) and exits 1 if the validation layer said anything,
//! 2 if it could not run.

use std::path::PathBuf;
use std::process::ExitCode;

use hello_reflect::{scene, Exercise};

const USAGE: &str = "usage: hello-reflect [--exercise NAME]... [INPUT_DIR] [OUT.png]";

fn main() -> ExitCode {
    match draw() {
        Ok(0) => ExitCode::SUCCESS,
        Ok(_) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// Draws, saves and reports; returns how many validation messages there were.
fn draw() -> Result<usize, String> {
    let (exercises, paths) = parse(std::env::args().skip(1))?;
    let (scene, out) = match paths.as_slice() {
        [dir, rest @ ..] if dir.is_dir() => (scene::read_scene(dir)?, rest.first().cloned()),
        [out] => (scene::own_scene(&exercises), Some(out.clone())),
        [] => (scene::own_scene(&exercises), None),
        _ => return Err(format!("too many arguments\n{USAGE}")),
    };
    let out = out.unwrap_or_else(|| "out/hello_reflect.png".into());
    let frame = hello_reflect::run(&scene, &exercises)?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let (w, h) = (scene.width, scene.height);
    image::save_buffer(&out, &frame.rgba, w, h, image::ExtendedColorType::Rgba8)
        .map_err(|e| format!("{}: {e}", out.display()))?;
    for e in &exercises {
        println!("exercise {}: {}", e.name(), e.prediction());
    }
    println!(
        "{}\n{} validation messages",
        out.display(),
        frame.messages.len()
    );
    Ok(frame.messages.len())
}

/// The exercises asked for, and the paths.
fn parse(args: impl Iterator<Item = String>) -> Result<(Vec<Exercise>, Vec<PathBuf>), String> {
    let (mut exercises, mut paths) = (Vec::new(), Vec::new());
    let mut args = args.peekable();
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "-h" | "--help" => {
                let list: Vec<String> = Exercise::ALL
                    .iter()
                    .map(|e| format!("  {:18} {}", e.name(), e.prediction()))
                    .collect();
                println!(
                    "{USAGE}\n\nexercises (docs/walkthrough.md):\n{}",
                    list.join("\n")
                );
                std::process::exit(0);
            }
            "--exercise" => {
                let name = args
                    .next()
                    .ok_or_else(|| format!("--exercise needs a name\n{USAGE}"))?;
                exercises.push(Exercise::parse(&name)?);
            }
            flag if flag.starts_with('-') => return Err(format!("unknown option {flag}\n{USAGE}")),
            path => paths.push(PathBuf::from(path)),
        }
    }
    Ok((exercises, paths))
}

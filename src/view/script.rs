//! The viewer's key map and the scripts that drive it (tests under Xvfb).

use std::path::PathBuf;

use anyhow::{bail, Context as _, Result};

use model::program::{ReflectForm, Technique};
use model::texture::NormalFormat;

pub const KEY_MAP: &str = "\
keys: drag = turn the object | T technique | F normal format | R reflect formulation |
      B bump scale | P probe view (operand, dots, eye, lookup, off) | S screenshot | Esc quit";

/// One scripted step.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    Rotate(f64),
    /// A mouse drag by (dx, dy) pixels, through the same path as the mouse.
    Drag(f64, f64),
    Technique(Technique),
    Format(NormalFormat),
    Form(ReflectForm),
    Probe(Option<usize>),
    Screenshot(PathBuf),
    Resize(u32, u32),
    Quit,
}

/// Parses `rotate 30; technique offset; screenshot a.png; resize 300x200; quit`.
pub fn parse_script(s: &str) -> Result<Vec<Step>> {
    s.split(';')
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .map(|c| {
            let (cmd, arg) = c.split_once(' ').map(|(a, b)| (a, b.trim())).unwrap_or((c, ""));
            Ok(match cmd {
                "rotate" => Step::Rotate(arg.parse().with_context(|| format!("rotate {arg:?}: degrees expected"))?),
                "drag" => {
                    let (x, y) = arg.split_once(' ').with_context(|| format!("drag {arg:?}: DX DY expected"))?;
                    Step::Drag(x.trim().parse()?, y.trim().parse()?)
                }
                "technique" => Step::Technique(Technique::parse(arg)?),
                "format" => Step::Format(
                    NormalFormat::parse(arg)?,
                ),
                "form" => Step::Form(
                    ReflectForm::parse(arg)?,
                ),
                "probe" => Step::Probe(match arg {
                    "off" => None,
                    n => Some(n.parse::<usize>().ok().filter(|i| (1..=4).contains(i)).with_context(|| format!("probe {n:?}: 1..4 or off"))?),
                }),
                "screenshot" if !arg.is_empty() => Step::Screenshot(arg.into()),
                "resize" => {
                    let (w, h) = arg.split_once('x').with_context(|| format!("resize {arg:?}: WxH expected"))?;
                    Step::Resize(w.parse()?, h.parse()?)
                }
                "quit" => Step::Quit,
                other => bail!(
                    "unknown script command {other:?}; the commands are rotate DEG, drag DX DY, technique NAME, format NAME, \
                     form NAME, probe N|off, screenshot FILE, resize WxH, quit"
                ),
            })
        })
        .collect()
}

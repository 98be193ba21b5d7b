//! clap value parsers for the option types: each uses the type's own name table (the one
//! scene files and case names use), so a CLI value, a scene key and a case name always agree.

use reflectbump::model::Filter;
use reflectbump::program::{ReflectForm, Technique};
use reflectbump::scene::SceneKind;
use reflectbump::texture::NormalFormat;

pub fn format(s: &str) -> Result<NormalFormat, String> {
    NormalFormat::ALL
        .into_iter()
        .find(|f| f.name() == s)
        .ok_or_else(|| {
            let names: Vec<&str> = NormalFormat::ALL.iter().map(|f| f.name()).collect();
            format!(
                "unknown normal format {s:?}; the formats are: {}",
                names.join(", ")
            )
        })
}

pub fn form(s: &str) -> Result<ReflectForm, String> {
    ReflectForm::ALL
        .into_iter()
        .find(|f| f.name() == s)
        .ok_or_else(|| {
            format!("unknown formulation {s:?}; they are: division, normalize, division-free, fp16")
        })
}

pub fn filter(s: &str) -> Result<Filter, String> {
    [Filter::Linear, Filter::Nearest]
        .into_iter()
        .find(|f| f.name() == s)
        .ok_or_else(|| format!("unknown filter {s:?}; the filters are: linear, nearest"))
}

pub fn technique(s: &str) -> Result<Technique, String> {
    Technique::parse(s).map_err(|e| e.to_string())
}

pub fn scene_kind(s: &str) -> Result<SceneKind, String> {
    SceneKind::parse(s).map_err(|e| e.to_string())
}

pub fn present_mode(s: &str) -> Result<ash::vk::PresentModeKHR, String> {
    match s {
        "fifo" => Ok(ash::vk::PresentModeKHR::FIFO),
        "mailbox" => Ok(ash::vk::PresentModeKHR::MAILBOX),
        "immediate" => Ok(ash::vk::PresentModeKHR::IMMEDIATE),
        other => Err(format!(
            "unknown present mode {other:?}; the modes are fifo, mailbox, immediate"
        )),
    }
}

pub fn size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("size {s:?} is not WxH with positive integers, e.g. 512x512");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(format!("size {s:?}: width and height must be at least 1"));
    }
    Ok((w, h))
}

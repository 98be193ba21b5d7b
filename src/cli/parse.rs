//! clap value parsers for the values that are not an enum: the enumerated options are clap
//! `ValueEnum`s through their one name table (src/names.rs).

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

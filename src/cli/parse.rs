//! clap value parsers: sizes, and the enumerated options through their one name table
//! (`model::named!`).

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

/// The parser of an enumerated option: its values listed in `--help` and in the error of a
/// wrong one, from the option's one name table (`model::named!`).
pub fn named<T: model::Named>() -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(T::NAMED.iter().map(|v| v.name()))
        .try_map(|name| T::parse(&name))
}

//! JSON has no infinity or NaN (RFC 8259 section 6), and serde_json writes them as `null`,
//! which then cannot be read back as a number. A driver that is wrong produces exactly such
//! figures (an observed/allowed ratio of infinity, a NaN mean), so every float that a case
//! reports goes through this module: finite values stay JSON numbers, the others are the
//! strings `"inf"`, `"-inf"` and `"nan"`, and a reader also takes `null` as NaN.

use serde::{Deserialize, Deserializer, Serializer};

/// Writes `v`: a JSON number when finite, else `"inf"`, `"-inf"` or `"nan"`.
pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else if v.is_nan() {
        s.serialize_str("nan")
    } else if *v > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Repr {
    Number(f64),
    Text(String),
    Null(()),
}

/// Reads what `serialize` writes, and `null` as NaN.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    match Repr::deserialize(d)? {
        Repr::Number(v) => Ok(v),
        Repr::Null(()) => Ok(f64::NAN),
        Repr::Text(t) => match t.as_str() {
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            "nan" => Ok(f64::NAN),
            other => Err(serde::de::Error::custom(format!(
                "expected a number, \"inf\", \"-inf\" or \"nan\", got {other:?}"
            ))),
        },
    }
}

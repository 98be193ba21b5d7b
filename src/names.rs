//! One name table per enumerated option. `named!` gives an enum its names once, and from that
//! table its `name`, `parse` (an error that lists the names), `Display`, clap's `ValueEnum`
//! and serde's string form: a CLI value, a scene-file key and a case name cannot disagree.

/// `named!(Type, "what it is", "plural", { Variant => "name", ... })`.
macro_rules! named {
    ($ty:ident, $what:literal, $plural:literal, { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// Every value, in the table's order.
            pub const NAMED: &'static [$ty] = &[$($ty::$variant),+];

            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }

            /// The value called `name`, or an error naming every value there is.
            pub fn parse(name: &str) -> anyhow::Result<Self> {
                match Self::NAMED.iter().find(|v| v.name() == name) {
                    Some(v) => Ok(*v),
                    None => {
                        let names: Vec<&str> = Self::NAMED.iter().map(|v| v.name()).collect();
                        anyhow::bail!(
                            "unknown {} {name:?}; the {} are: {}",
                            $what,
                            $plural,
                            names.join(", ")
                        )
                    }
                }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl clap::ValueEnum for $ty {
            fn value_variants<'a>() -> &'a [Self] {
                Self::NAMED
            }

            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                Some(clap::builder::PossibleValue::new(self.name()))
            }
        }

        impl serde::Serialize for $ty {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.name())
            }
        }

        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let name = <std::borrow::Cow<'de, str>>::deserialize(d)?;
                Self::parse(&name).map_err(serde::de::Error::custom)
            }
        }
    };
}

pub(crate) use named;

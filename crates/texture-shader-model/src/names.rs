//! One name table per enumerated option. `named!` gives an enum its names once, and from that
//! table its `name`, `parse` (an error that lists the names), `Display`, [`Named`] and serde's
//! string form: a CLI value, a scene-file key and a case name cannot disagree.

/// An enumerated option with one name per value (`named!`): what a command-line parser or a
/// file format needs to list and read the values.
pub trait Named: Copy + Send + Sync + 'static {
    /// Every value, in the table's order.
    const NAMED: &'static [Self];
    /// The value's name.
    fn name(self) -> &'static str;
    /// The value called `name`, or an error naming every value there is.
    fn parse(name: &str) -> anyhow::Result<Self>;
}

/// `named!(Type, "what it is", "plural", { Variant => "name", ... })`: the name table of an
/// enum, from which it gets `name`, `parse`, `Display`, [`Named`] and serde's string form.
#[macro_export]
macro_rules! named {
    ($ty:ident, $what:literal, $plural:literal, { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// Every value, in the table's order.
            pub const NAMED: &'static [$ty] = &[$($ty::$variant),+];

            /// The value's name.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }

            /// The value called `name`, or an error naming every value there is.
            pub fn parse(name: &str) -> $crate::anyhow::Result<Self> {
                match Self::NAMED.iter().find(|v| v.name() == name) {
                    Some(v) => Ok(*v),
                    None => {
                        let names: Vec<&str> = Self::NAMED.iter().map(|v| v.name()).collect();
                        $crate::anyhow::bail!(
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

        impl $crate::names::Named for $ty {
            const NAMED: &'static [$ty] = $ty::NAMED;

            fn name(self) -> &'static str {
                $ty::name(self)
            }

            fn parse(name: &str) -> $crate::anyhow::Result<Self> {
                $ty::parse(name)
            }
        }

        impl $crate::serde::Serialize for $ty {
            fn serialize<S: $crate::serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.name())
            }
        }

        impl<'de> $crate::serde::Deserialize<'de> for $ty {
            fn deserialize<D: $crate::serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let name = <std::borrow::Cow<'de, str> as $crate::serde::Deserialize>::deserialize(d)?;
                Self::parse(&name).map_err(<D::Error as $crate::serde::de::Error>::custom)
            }
        }
    };
}

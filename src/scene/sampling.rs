//! A scene file's `[sampling]`: each stage texture's addressing and filtering (Vulkan "Texel
//! Filtering" and "Wrapping Operation"). A stage is either a bare address mode
//! (`stage0 = "repeat"`) or a table (`stage0 = { address = "repeat", filter = "nearest" }`);
//! whatever a stage leaves out comes from the demos' choices and the scene-wide `filter`.

use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use model::texture::{Address, Border};
use model::TextureFilter;

/// One 2D stage texture's sampler state, as the file gave it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StageSampling {
    pub address: Option<Address>,
    pub filter: Option<TextureFilter>,
}

/// The cube's sampler: seamless (Vulkan "Cube Map Edge Handling"), so only its filter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CubeSampling {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filter: Option<TextureFilter>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sampling {
    /// Stage 0's map (normal, DSDT) and the DSDT_MAG's MAG, read at the same coordinates.
    #[serde(skip_serializing_if = "StageSampling::is_unset")]
    pub stage0: StageSampling,
    /// The 2D environment map of the offset techniques and DOT_PRODUCT_TEXTURE_2D.
    #[serde(skip_serializing_if = "StageSampling::is_unset")]
    pub env: StageSampling,
    #[serde(skip_serializing_if = "CubeSampling::is_unset")]
    pub cube: CubeSampling,
    /// What CLAMP_TO_BORDER reads outside the texture.
    pub border: Border,
}

impl Sampling {
    /// The bump map tiles (the demos repeat it across the surface).
    pub fn stage0_address(&self) -> Address {
        self.stage0.address.unwrap_or(Address::Repeat)
    }

    /// The sphere map clamps (its edge is the silhouette of the mirrored sphere).
    pub fn env_address(&self) -> Address {
        self.env.address.unwrap_or(Address::ClampToEdge)
    }

    pub fn stage0_filter(&self, scene_wide: TextureFilter) -> TextureFilter {
        self.stage0.filter.unwrap_or(scene_wide)
    }

    pub fn env_filter(&self, scene_wide: TextureFilter) -> TextureFilter {
        self.env.filter.unwrap_or(scene_wide)
    }

    pub fn cube_filter(&self, scene_wide: TextureFilter) -> TextureFilter {
        self.cube.filter.unwrap_or(scene_wide)
    }

    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

impl StageSampling {
    fn is_unset(&self) -> bool {
        *self == Self::default()
    }
}

impl CubeSampling {
    fn is_unset(&self) -> bool {
        *self == Self::default()
    }
}

/// The table form's fields, so unknown keys are refused with the valid ones listed.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StageTable {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    address: Option<Address>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    filter: Option<TextureFilter>,
}

impl Serialize for StageSampling {
    /// The short form when only the address is set, so old files round-trip as they were.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match (self.address, self.filter) {
            (Some(address), None) => address.serialize(s),
            (address, filter) => StageTable { address, filter }.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for StageSampling {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Either;
        impl<'de> Visitor<'de> for Either {
            type Value = StageSampling;

            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an address mode or a table { address, filter }")
            }

            fn visit_str<E: de::Error>(self, v: &str) -> Result<StageSampling, E> {
                let address = Address::deserialize(de::value::StrDeserializer::<E>::new(v))?;
                Ok(StageSampling {
                    address: Some(address),
                    filter: None,
                })
            }

            fn visit_map<M: MapAccess<'de>>(self, m: M) -> Result<StageSampling, M::Error> {
                let t = StageTable::deserialize(de::value::MapAccessDeserializer::new(m))?;
                Ok(StageSampling {
                    address: t.address,
                    filter: t.filter,
                })
            }
        }
        d.deserialize_any(Either)
    }
}

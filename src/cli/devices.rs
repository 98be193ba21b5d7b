//! `reflectbump devices`: every Vulkan device with the reason it is taken or left.

use anyhow::{bail, Result};
use reflectbump::vk::context::{list_devices, SetupError};

pub fn run() -> Result<u8> {
    let devices = list_devices()?;
    if devices.is_empty() {
        bail!(SetupError::NoDevice("  (none)".into()));
    }
    for (verdict, info) in devices {
        println!("{verdict}");
        if let Some(i) = info {
            println!(
                "    Vulkan {}, driver {:?}, timestampPeriod {} ns, {} valid bits, \
                 subPixelPrecisionBits {}, subTexelPrecisionBits {}",
                reflectbump::vk::device::version_string(i.api_version),
                i.driver_info,
                i.timestamp_period_ns,
                i.timestamp_valid_bits,
                i.sub_pixel_precision_bits,
                i.sub_texel_precision_bits,
            );
        }
    }
    Ok(0)
}

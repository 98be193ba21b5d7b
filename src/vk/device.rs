//! Choosing the physical device: one reason per device for taking or leaving it, the facts the
//! renderer, the model and the reports need, and the optional features.

use anyhow::{bail, Context as _, Result};
use ash::vk;

use super::context::{require_validation_layer, ContextOptions, SetupError};

/// The optional device features the program uses, by their Vulkan names; everything else it
/// needs is required of the device (`reject_reason`).
pub const OPTIONAL_FEATURES: [&str; 3] = [
    "shaderFloat16",
    "pipelineStatisticsQuery",
    "vertexPipelineStoresAndAtomics",
];

/// One line of the device choice: why a device was taken or left.
#[derive(Clone, Debug)]
pub struct DeviceVerdict {
    pub index: usize,
    pub name: String,
    pub device_type: vk::PhysicalDeviceType,
    pub rejected: Option<String>,
}

impl std::fmt::Display for DeviceVerdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kind = device_type_name(self.device_type);
        match &self.rejected {
            None => write!(f, "accept [{}] {} ({kind})", self.index, self.name),
            Some(why) => write!(f, "reject [{}] {} ({kind}): {why}", self.index, self.name),
        }
    }
}

/// Device facts that the renderer, the model and the reports need.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    pub name: String,
    pub device_type: vk::PhysicalDeviceType,
    pub api_version: u32,
    pub driver_info: String,
    pub timestamp_period_ns: f32,
    pub timestamp_valid_bits: u32,
    pub sub_pixel_precision_bits: u32,
    pub sub_texel_precision_bits: u32,
    pub mipmap_precision_bits: u32,
    pub max_image_dimension_2d: u32,
    pub max_image_dimension_cube: u32,
    /// Where a dynamic uniform-buffer offset may point (the GPU set-up's per-frame blocks).
    pub min_uniform_offset_alignment: u64,
    /// shaderFloat16 is supported and enabled (the fp16 reflect variant needs it).
    pub shader_float16: bool,
    /// pipelineStatisticsQuery is supported and enabled (the benchmark counts fragment-shader
    /// invocations with it).
    pub pipeline_statistics: bool,
    /// vertexPipelineStoresAndAtomics is supported and enabled (the `vertex` probe of the GPU
    /// set-up writes its outputs to a storage buffer from the vertex stage).
    pub vertex_stores: bool,
    /// PCI vendor and device IDs, and the driver's own version number (its encoding is the
    /// vendor's; run.json records it raw), for a result handed to someone else.
    pub vendor_id: u32,
    pub device_id: u32,
    pub driver_version: u32,
    /// The validation layer the instance loaded, where `--validation` asked for it.
    pub validation_layer: Option<LayerInfo>,
}

/// A Vulkan layer as the loader reports it (vkEnumerateInstanceLayerProperties).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct LayerInfo {
    pub name: String,
    /// The Vulkan header version it was built against, as `1.3.240`.
    pub spec_version: String,
    pub implementation_version: u32,
    pub description: String,
}

fn device_type_name(t: vk::PhysicalDeviceType) -> &'static str {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => "discrete GPU",
        vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated GPU",
        vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual GPU",
        vk::PhysicalDeviceType::CPU => "CPU",
        _ => "other",
    }
}

/// Higher is preferred: discrete > integrated > virtual > CPU > other, and SwiftShader below
/// every other device: the project installs it as the second driver to check verdicts on
/// (`vk::drivers`), so it is taken only when `--device` names it, and the default device stays
/// a GPU where there is one, else lavapipe.
fn device_rank(instance: &ash::Instance, pd: vk::PhysicalDevice) -> u32 {
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    // SAFETY: a query of live handles; ash sizes the output.
    unsafe { instance.get_physical_device_properties2(pd, &mut props2) };
    let device_type = props2.properties.device_type;
    if driver.driver_id == vk::DriverId::GOOGLE_SWIFTSHADER {
        return 0;
    }
    device_type_rank(device_type)
}

fn device_type_rank(t: vk::PhysicalDeviceType) -> u32 {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 4,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 3,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 1,
        _ => 0,
    }
}

/// Formats and the features they must support: sampled images with linear filtering for the
/// textures, colour attachment and transfer source for the target, depth attachment.
const REQUIRED_FORMATS: &[(vk::Format, vk::FormatFeatureFlags)] = &[
    (
        vk::Format::R8G8B8A8_UNORM,
        vk::FormatFeatureFlags::from_raw(
            vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR.as_raw()
                | vk::FormatFeatureFlags::COLOR_ATTACHMENT.as_raw()
                | vk::FormatFeatureFlags::TRANSFER_SRC.as_raw()
                | vk::FormatFeatureFlags::TRANSFER_DST.as_raw(),
        ),
    ),
    (
        vk::Format::R16G16_SNORM,
        vk::FormatFeatureFlags::from_raw(
            vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR.as_raw()
                | vk::FormatFeatureFlags::TRANSFER_DST.as_raw(),
        ),
    ),
    (
        vk::Format::D32_SFLOAT,
        vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT,
    ),
];

/// Leaves the optional features named in `--disable-feature` off, as a device without them.
fn disable_features(info: &mut DeviceInfo, names: &[String]) -> Result<()> {
    for name in names {
        match name.as_str() {
            "shaderFloat16" => info.shader_float16 = false,
            "pipelineStatisticsQuery" => info.pipeline_statistics = false,
            "vertexPipelineStoresAndAtomics" => info.vertex_stores = false,
            other => {
                bail!(
                    "--disable-feature {other:?}: not an optional feature of this program \
                     (they are: {})",
                    OPTIONAL_FEATURES.join(", ")
                )
            }
        }
    }
    Ok(())
}

/// Why a physical device cannot run the renderer, or `None` when it can.
fn reject_reason(instance: &ash::Instance, pd: vk::PhysicalDevice) -> Option<String> {
    // SAFETY: a query of live handles; ash sizes the output.
    let props = unsafe { instance.get_physical_device_properties(pd) };
    if props.api_version < vk::API_VERSION_1_3 {
        return Some(format!(
            "Vulkan {}.{} < 1.3 (dynamic rendering and synchronization2 are core in 1.3)",
            vk::api_version_major(props.api_version),
            vk::api_version_minor(props.api_version)
        ));
    }
    let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f13);
    // SAFETY: a query of live handles; ash sizes the output.
    unsafe { instance.get_physical_device_features2(pd, &mut f2) };
    if f13.dynamic_rendering == vk::FALSE {
        return Some("feature dynamicRendering is missing".into());
    }
    if f13.synchronization2 == vk::FALSE {
        return Some("feature synchronization2 is missing".into());
    }
    if f13.maintenance4 == vk::FALSE {
        return Some("feature maintenance4 is missing".into());
    }
    if graphics_queue_family(instance, pd).is_none() {
        return Some("no queue family supports graphics with timestamps".into());
    }
    for (format, needed) in REQUIRED_FORMATS {
        // SAFETY: a query of live handles; ash sizes the output.
        let fp = unsafe { instance.get_physical_device_format_properties(pd, *format) };
        if !fp.optimal_tiling_features.contains(*needed) {
            return Some(format!(
                "format {format:?} lacks {needed:?} with optimal tiling"
            ));
        }
    }
    None
}

fn graphics_queue_family(instance: &ash::Instance, pd: vk::PhysicalDevice) -> Option<u32> {
    // SAFETY: a query of live handles; ash sizes the output.
    let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
    families
        .iter()
        .position(|f| {
            f.queue_flags.contains(vk::QueueFlags::GRAPHICS) && f.timestamp_valid_bits > 0
        })
        .map(|i| i as u32)
}

fn pick_physical_device(
    instance: &ash::Instance,
    wanted: Option<&str>,
) -> Result<(vk::PhysicalDevice, u32, Vec<DeviceVerdict>)> {
    let devices =
        // SAFETY: a query of live handles; ash sizes the output.
        unsafe { instance.enumerate_physical_devices() }.context("vkEnumeratePhysicalDevices")?;
    let mut verdicts = Vec::new();
    let mut best: Option<(u32, usize)> = None;
    for (index, &pd) in devices.iter().enumerate() {
        // SAFETY: a query of live handles; ash sizes the output.
        let props = unsafe { instance.get_physical_device_properties(pd) };
        let name = props
            .device_name_as_c_str()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|_| "<unnamed>".into());
        let mut rejected = reject_reason(instance, pd);
        if rejected.is_none() {
            if let Some(w) = wanted {
                let matches = match w.parse::<usize>() {
                    Ok(i) => i == index,
                    Err(_) => name.to_lowercase().contains(&w.to_lowercase()),
                };
                if !matches {
                    rejected = Some(format!("--device {w} selects another device"));
                }
            }
        }
        if rejected.is_none() {
            let rank = device_rank(instance, pd);
            // Ties keep enumeration order, so the choice is stable from run to run.
            if best.is_none_or(|(r, _)| rank > r) {
                best = Some((rank, index));
            }
        }
        verdicts.push(DeviceVerdict {
            index,
            name,
            device_type: props.device_type,
            rejected,
        });
    }
    match best {
        Some((_, index)) => {
            let pd = devices[index];
            let family = graphics_queue_family(instance, pd).expect("checked in reject_reason");
            for v in verdicts
                .iter_mut()
                .filter(|v| v.rejected.is_none() && v.index != index)
            {
                v.rejected = Some(format!("device [{index}] is preferred"));
            }
            Ok((pd, family, verdicts))
        }
        None => {
            let mut lines: Vec<String> = if verdicts.is_empty() {
                vec!["  (the loader reports no physical device)".into()]
            } else {
                verdicts.iter().map(|v| format!("  {v}")).collect()
            };
            lines.extend(wanted.and_then(super::drivers::missing_swiftshader_hint));
            bail!(SetupError::NoDevice(lines.join("\n")))
        }
    }
}

/// `f` on an instance with no layer and no extension, destroyed after it: for the questions
/// about devices that need no logical device.
fn on_bare_instance<T>(f: impl FnOnce(&ash::Entry, &ash::Instance) -> Result<T>) -> Result<T> {
    // SAFETY: loading the Vulkan loader runs its own initialisation only.
    let entry = unsafe { ash::Entry::load() }.map_err(|e| SetupError::NoLoader(e.to_string()))?;
    let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_3);
    let info = vk::InstanceCreateInfo::default().application_info(&app);
    // SAFETY: the create info and what it points to outlive the call; the parent is alive.
    let instance = unsafe { entry.create_instance(&info, None) }.context("vkCreateInstance")?;
    let result = f(&entry, &instance);
    // SAFETY: made above; `f` made nothing from it that outlives it (no device).
    unsafe { instance.destroy_instance(None) };
    result
}

/// The device a context made with `options` would take, and what it offers, without making
/// the context: no logical device, and the validation layer looked for but not loaded.
/// `conform`'s parent names the device in its reports this way while its workers draw. A whole
/// context there cost the parent 84-141 ms of CPU a run, this 54-88 ms (`perf stat
/// --no-inherit`, a run of one case), most of it the loader opening every installed driver.
pub fn describe_device(options: &ContextOptions) -> Result<DeviceInfo> {
    on_bare_instance(|entry, instance| {
        let layer = match options.validation {
            true => Some(require_validation_layer(entry)?),
            false => None,
        };
        let adversary = super::context::adversary_seed(options.device.as_deref())?;
        let vulkan = ContextOptions {
            device: options.device.clone().filter(|_| adversary.is_none()),
            ..options.clone()
        };
        let mut info = choose_device(instance, &vulkan)?.2;
        info.validation_layer = layer;
        Ok(match adversary {
            Some(seed) => super::context::adversary_info(seed, info),
            None => info,
        })
    })
}

/// The physical device `options` select, its graphics queue family, and its facts with the
/// features `options` disable turned off; the verdicts printed where `options.verbose`.
pub(super) fn choose_device(
    instance: &ash::Instance,
    options: &ContextOptions,
) -> Result<(vk::PhysicalDevice, u32, DeviceInfo)> {
    let (pd, queue_family, verdicts) = pick_physical_device(instance, options.device.as_deref())?;
    if options.verbose {
        for v in &verdicts {
            eprintln!("{v}");
        }
    }
    let mut info = device_info(instance, pd, queue_family);
    disable_features(&mut info, &options.disabled_features)?;
    Ok((pd, queue_family, info))
}

/// The verdict lines for every device, without creating a logical device.
pub fn list_devices() -> Result<Vec<(DeviceVerdict, Option<DeviceInfo>)>> {
    on_bare_instance(|_, instance| {
        // SAFETY: a query of live handles; ash sizes the output.
        let devices = unsafe { instance.enumerate_physical_devices() }
            .context("vkEnumeratePhysicalDevices")?;
        let chosen = pick_physical_device(instance, None)
            .ok()
            .map(|(pd, _, _)| pd);
        let mut out = Vec::new();
        for (index, &pd) in devices.iter().enumerate() {
            // SAFETY: a query of live handles; ash sizes the output.
            let props = unsafe { instance.get_physical_device_properties(pd) };
            let name = props
                .device_name_as_c_str()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut rejected = reject_reason(instance, pd);
            if rejected.is_none() && chosen != Some(pd) {
                rejected = Some("another device is preferred".into());
            }
            let info = graphics_queue_family(instance, pd).map(|q| device_info(instance, pd, q));
            out.push((
                DeviceVerdict {
                    index,
                    name,
                    device_type: props.device_type,
                    rejected,
                },
                info,
            ));
        }
        Ok(out)
    })
}

/// The driver's own version string, or where it gives none (SwiftShader) its name and, for the
/// project's SwiftShader, the chromium-common version it was unpacked from: a report must say
/// which build produced it.
fn driver_description(driver: &vk::PhysicalDeviceDriverProperties) -> String {
    let text = |s: Result<&std::ffi::CStr, _>| {
        s.map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let info = text(driver.driver_info_as_c_str());
    if !info.is_empty() {
        return info;
    }
    let name = text(driver.driver_name_as_c_str());
    match super::drivers::swiftshader_version() {
        Some(v) if driver.driver_id == vk::DriverId::GOOGLE_SWIFTSHADER => {
            format!("{name}, chromium-common {v}")
        }
        _ => name,
    }
}

fn device_info(instance: &ash::Instance, pd: vk::PhysicalDevice, queue_family: u32) -> DeviceInfo {
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    // SAFETY: a query of live handles; ash sizes the output.
    unsafe { instance.get_physical_device_properties2(pd, &mut props2) };
    let props = props2.properties;
    let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
    let limits = props.limits;
    // SAFETY: a query of live handles; ash sizes the output.
    let core = unsafe { instance.get_physical_device_features(pd) };
    DeviceInfo {
        name: props
            .device_name_as_c_str()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        device_type: props.device_type,
        api_version: props.api_version,
        driver_info: driver_description(&driver),
        timestamp_period_ns: limits.timestamp_period,
        timestamp_valid_bits: families[queue_family as usize].timestamp_valid_bits,
        sub_pixel_precision_bits: limits.sub_pixel_precision_bits,
        sub_texel_precision_bits: limits.sub_texel_precision_bits,
        mipmap_precision_bits: limits.mipmap_precision_bits,
        max_image_dimension_2d: limits.max_image_dimension2_d,
        max_image_dimension_cube: limits.max_image_dimension_cube,
        min_uniform_offset_alignment: limits.min_uniform_buffer_offset_alignment,
        pipeline_statistics: core.pipeline_statistics_query == vk::TRUE,
        vertex_stores: core.vertex_pipeline_stores_and_atomics == vk::TRUE,
        shader_float16: {
            let mut f12 = vk::PhysicalDeviceVulkan12Features::default();
            let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f12);
            // SAFETY: a query of live handles; ash sizes the output.
            unsafe { instance.get_physical_device_features2(pd, &mut f2) };
            f12.shader_float16 == vk::TRUE
        },
        vendor_id: props.vendor_id,
        device_id: props.device_id,
        driver_version: props.driver_version,
        validation_layer: None,
    }
}

/// `1.3.240` for a packed Vulkan version number.
pub fn version_string(v: u32) -> String {
    format!(
        "{}.{}.{}",
        vk::api_version_major(v),
        vk::api_version_minor(v),
        vk::api_version_patch(v)
    )
}

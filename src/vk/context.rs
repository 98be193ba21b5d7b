//! The Vulkan context: instance (with the validation layer when asked), debug messenger, the
//! physical-device choice with one reason per device, the logical device, its queue, the
//! allocator and a command pool. Everything else borrows a `Context`.

use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use super::inject;
use anyhow::{bail, Context as _, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// How the context should be made.
#[derive(Clone, Debug, Default)]
pub struct ContextOptions {
    /// Enable VK_LAYER_KHRONOS_validation; an error names the package when it is missing.
    pub validation: bool,
    /// An index into `vkEnumeratePhysicalDevices`, or a substring of the device name.
    pub device: Option<String>,
    /// Print the accept/reject line of every device.
    pub verbose: bool,
    /// The surface extensions a window needs (from `ash_window::enumerate_required_extensions`);
    /// with any, the device also gets VK_KHR_swapchain. Empty for headless work.
    pub window_extensions: Vec<*const std::ffi::c_char>,
    /// Optional features to leave off even where the device has them, by their Vulkan names
    /// (see `OPTIONAL_FEATURES`): how the cases that need one are shown to report
    /// NotSupported on a device without it.
    pub disabled_features: Vec<String>,
}

/// The optional device features the program uses, by their Vulkan names; everything else it
/// needs is required of the device (`reject_reason`).
pub const OPTIONAL_FEATURES: [&str; 2] = ["shaderFloat16", "pipelineStatisticsQuery"];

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
    pub max_image_dimension_2d: u32,
    pub max_image_dimension_cube: u32,
    /// shaderFloat16 is supported and enabled (the fp16 reflect variant needs it).
    pub shader_float16: bool,
    /// pipelineStatisticsQuery is supported and enabled (the benchmark counts fragment-shader
    /// invocations with it).
    pub pipeline_statistics: bool,
}

/// Counts every message of the debug messenger, so a test can fail on any of them.
#[derive(Default)]
pub struct MessageCounter {
    count: AtomicUsize,
}

impl MessageCounter {
    pub fn count(&self) -> usize {
        self.count.load(Ordering::SeqCst)
    }
}

pub struct Context {
    // Destroyed by hand in `Drop`, in reverse creation order.
    pub allocator: std::mem::ManuallyDrop<Mutex<Allocator>>,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub command_pool: vk::CommandPool,
    pub physical_device: vk::PhysicalDevice,
    pub info: DeviceInfo,
    pub instance: ash::Instance,
    pub entry: ash::Entry,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    messages: Arc<MessageCounter>,
}

/// Outcomes a caller branches on; everything else is an `anyhow` error with context.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error(
        "no Vulkan loader could be loaded ({0}). Install one: `apt-get install libvulkan1 \
         mesa-vulkan-drivers` (lavapipe, a CPU Vulkan driver), or a GPU driver"
    )]
    NoLoader(String),
    #[error(
        "the validation layer VK_LAYER_KHRONOS_validation is not installed: \
         `apt-get install vulkan-validationlayers`"
    )]
    NoValidationLayer,
    #[error(
        "no usable Vulkan device:\n{0}\nInstall a driver (`apt-get install mesa-vulkan-drivers` \
         gives lavapipe) or point VK_ICD_FILENAMES at your driver's ICD JSON file"
    )]
    NoDevice(String),
    #[error("NotSupported: the device lacks {0}")]
    NotSupported(String),
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: `user` is the Arc<MessageCounter> pointer the context keeps alive for as long as the
    // messenger exists; `data` is valid for the duration of the call (VkDebugUtilsMessengerCallbackDataEXT).
    let counter = unsafe { &*(user as *const MessageCounter) };
    counter.count.fetch_add(1, Ordering::SeqCst);
    let message = unsafe { (*data).message_as_c_str() }
        .map(|m| m.to_string_lossy().into_owned())
        .unwrap_or_default();
    eprintln!("[vulkan {severity:?} {kind:?}] {message}");
    vk::FALSE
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

/// Higher is preferred: discrete > integrated > virtual > CPU > other.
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

impl Context {
    pub fn new(options: &ContextOptions) -> Result<Self> {
        // Loading at run time lets one binary run on lavapipe and on any installed driver.
        let entry =
            unsafe { ash::Entry::load() }.map_err(|e| SetupError::NoLoader(e.to_string()))?;

        let messages = Arc::new(MessageCounter::default());
        // Declared after `messages`, so dropped before it: the messengers' user data outlives
        // every call into them.
        let mut partial = Partial::default();

        let instance = {
            if options.validation {
                let layers = unsafe { entry.enumerate_instance_layer_properties() }
                    .context("vkEnumerateInstanceLayerProperties")?;
                let found = layers
                    .iter()
                    .any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER));
                if !found {
                    return Err(SetupError::NoValidationLayer.into());
                }
            }
            let app = vk::ApplicationInfo::default()
                .application_name(c"reflectbump")
                .api_version(vk::API_VERSION_1_3);
            let layers = if options.validation {
                vec![VALIDATION_LAYER.as_ptr()]
            } else {
                vec![]
            };
            let mut extensions = if options.validation {
                vec![
                    ash::ext::debug_utils::NAME.as_ptr(),
                    ash::ext::validation_features::NAME.as_ptr(),
                ]
            } else {
                vec![]
            };
            extensions.extend_from_slice(&options.window_extensions);
            // Synchronization validation finds missing barriers, which core validation cannot.
            let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
            let mut features =
                vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
            // Chained into the create info, a messenger also hears vkCreateInstance and
            // vkDestroyInstance: the object tracker's report of objects left at the end.
            let mut instance_messages = messenger_info(&messages);
            let mut info = vk::InstanceCreateInfo::default()
                .application_info(&app)
                .enabled_layer_names(&layers)
                .enabled_extension_names(&extensions);
            if options.validation {
                info = info
                    .push_next(&mut features)
                    .push_next(&mut instance_messages);
            }
            inject::step("context.instance")?;
            let created = unsafe { entry.create_instance(&info, None) };
            partial
                .instance
                .insert(created.context("vkCreateInstance")?)
                .clone()
        };

        // Warnings count as much as errors: a test run fails on any of them. INFO and VERBOSE are
        // the loader's own chatter (layer discovery), not findings about this program.
        if options.validation {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            inject::step("context.debug-messenger")?;
            let messenger =
                unsafe { loader.create_debug_utils_messenger(&messenger_info(&messages), None) }
                    .context("vkCreateDebugUtilsMessengerEXT")?;
            partial.debug = Some((loader, messenger));
        }

        let (physical_device, queue_family, verdicts) =
            pick_physical_device(&instance, options.device.as_deref())?;
        if options.verbose {
            for v in &verdicts {
                eprintln!("{v}");
            }
        }
        let mut info = device_info(&instance, physical_device, queue_family);
        for name in &options.disabled_features {
            match name.as_str() {
                "shaderFloat16" => info.shader_float16 = false,
                "pipelineStatisticsQuery" => info.pipeline_statistics = false,
                other => {
                    bail!(
                        "--disable-feature {other:?}: not an optional feature of this program \
                         (they are: {})",
                        OPTIONAL_FEATURES.join(", ")
                    )
                }
            }
        }

        let device = {
            let priorities = [1.0];
            let queues = [vk::DeviceQueueCreateInfo::default()
                .queue_family_index(queue_family)
                .queue_priorities(&priorities)];
            // Only the Vulkan 1.3 features the renderer uses (checked in `reject_reason`).
            // maintenance4 lets a vertex stage write outputs that a fragment program does not
            // read (VUID-RuntimeSpirv-OpEntryPoint-07754 relaxed), so all programs share one
            // vertex shader.
            let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
                .dynamic_rendering(true)
                .synchronization2(true)
                .maintenance4(true);
            // shaderFloat16 only where the device has it: the fp16 variant is NotSupported
            // elsewhere.
            let mut features12 =
                vk::PhysicalDeviceVulkan12Features::default().shader_float16(info.shader_float16);
            let core = vk::PhysicalDeviceFeatures::default()
                .pipeline_statistics_query(info.pipeline_statistics);
            // A window presents through a swapchain; headless work needs no extension.
            let device_extensions: Vec<*const std::ffi::c_char> =
                if options.window_extensions.is_empty() {
                    vec![]
                } else {
                    vec![ash::khr::swapchain::NAME.as_ptr()]
                };
            let info = vk::DeviceCreateInfo::default()
                .queue_create_infos(&queues)
                .enabled_extension_names(&device_extensions)
                .enabled_features(&core)
                .push_next(&mut features13)
                .push_next(&mut features12);
            inject::step("context.device")?;
            let created = unsafe { instance.create_device(physical_device, &info, None) };
            partial
                .device
                .insert(created.context("vkCreateDevice")?)
                .clone()
        };
        let queue = unsafe { device.get_device_queue(queue_family, 0) };

        // Leaks are logged on shutdown (AllocatorDebugSettings::default does so).
        inject::step("context.allocator")?;
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .context("gpu-allocator Allocator::new")?;
        partial.allocator = Some(allocator);

        // Short-lived one-time command buffers, and the viewer's per-frame ones, which it
        // resets and re-records (RESET_COMMAND_BUFFER).
        let command_pool = {
            let info = vk::CommandPoolCreateInfo::default()
                .queue_family_index(queue_family)
                .flags(
                    vk::CommandPoolCreateFlags::TRANSIENT
                        | vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER,
                );
            inject::step("context.command-pool")?;
            unsafe { device.create_command_pool(&info, None) }.context("vkCreateCommandPool")?
        };
        partial.command_pool = command_pool;

        // Every step succeeded: the context takes it all, and `partial` drops empty.
        let allocator = partial.allocator.take().context("the allocator was made")?;
        let debug = partial.debug.take();
        partial.command_pool = vk::CommandPool::null();
        partial.device = None;
        partial.instance = None;
        Ok(Self {
            allocator: std::mem::ManuallyDrop::new(Mutex::new(allocator)),
            device,
            queue,
            queue_family,
            command_pool,
            physical_device,
            info,
            instance,
            entry,
            debug,
            messages,
        })
    }

    /// Allocations gpu-allocator still holds: 0 once every object of a run is destroyed.
    pub fn live_allocations(&self) -> usize {
        self.allocator
            .lock()
            .expect("allocator lock")
            .generate_report()
            .allocations
            .len()
    }

    /// Validation and debug messages received so far.
    pub fn message_count(&self) -> usize {
        self.messages.count()
    }

    /// Records `record` into a fresh command buffer, submits it and waits for it.
    pub fn one_time_submit(&self, record: impl FnOnce(vk::CommandBuffer)) -> Result<()> {
        let device = &self.device;
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        let cmd = unsafe { device.allocate_command_buffers(&alloc) }
            .context("vkAllocateCommandBuffers")?[0];
        let fence = unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) }
            .context("vkCreateFence")?;
        let result = (|| {
            let begin = vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            unsafe { device.begin_command_buffer(cmd, &begin) }.context("vkBeginCommandBuffer")?;
            record(cmd);
            unsafe { device.end_command_buffer(cmd) }.context("vkEndCommandBuffer")?;
            let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
            let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
            unsafe { device.queue_submit2(self.queue, &submit, fence) }
                .context("vkQueueSubmit2")?;
            unsafe { device.wait_for_fences(&[fence], true, u64::MAX) }.context("vkWaitForFences")
        })();
        unsafe {
            device.destroy_fence(fence, None);
            device.free_command_buffers(self.command_pool, &[cmd]);
        }
        result
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        unsafe {
            // Errors here cannot be acted on; the objects are destroyed either way.
            let _ = self.device.device_wait_idle();
            // gpu-allocator reports leaks through `log`, which this program does not install:
            // say it here, where every run and every test sees it.
            let live = self.live_allocations();
            if live > 0 {
                eprintln!("gpu-allocator: {live} allocations still live at vkDestroyDevice");
            }
            // The allocator frees its memory blocks and reports leaks, so it goes before the device.
            std::mem::ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_command_pool(self.command_pool, None);
            self.device.destroy_device(None);
        }
        destroy_instance(&self.instance, &self.debug);
    }
}

/// The messenger's settings: warnings count as much as errors, since a test run fails on any of
/// them; INFO and VERBOSE are the loader's own chatter (layer discovery), not findings about
/// this program. Its user data is the counter, which must outlive the messenger.
fn messenger_info(messages: &Arc<MessageCounter>) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(debug_callback))
        .user_data(Arc::as_ptr(messages) as *mut c_void)
}

/// What `Context::new` has made so far. Dropped when a step fails, it destroys what exists in
/// reverse creation order, so no `?` in `new` leaks; when every step succeeds `new` takes it
/// all out and it drops empty.
#[derive(Default)]
struct Partial {
    instance: Option<ash::Instance>,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    device: Option<ash::Device>,
    allocator: Option<Allocator>,
    command_pool: vk::CommandPool,
}

impl Drop for Partial {
    fn drop(&mut self) {
        // The allocator frees its memory blocks through the device, so it goes first.
        drop(self.allocator.take());
        if let Some(device) = self.device.take() {
            // SAFETY: the device and its pool were made here and never handed out, so nothing
            // else uses them; a null pool is ignored (vkDestroyCommandPool).
            unsafe {
                device.destroy_command_pool(self.command_pool, None);
                device.destroy_device(None);
            }
        }
        if let Some(instance) = self.instance.take() {
            destroy_instance(&instance, &self.debug.take());
        }
    }
}

fn destroy_instance(
    instance: &ash::Instance,
    debug: &Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
) {
    unsafe {
        if let Some((loader, messenger)) = debug {
            loader.destroy_debug_utils_messenger(*messenger, None);
        }
        instance.destroy_instance(None);
    }
}

/// Why a physical device cannot run the renderer, or `None` when it can.
fn reject_reason(instance: &ash::Instance, pd: vk::PhysicalDevice) -> Option<String> {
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
        unsafe { instance.enumerate_physical_devices() }.context("vkEnumeratePhysicalDevices")?;
    let mut verdicts = Vec::new();
    let mut best: Option<(u32, usize)> = None;
    for (index, &pd) in devices.iter().enumerate() {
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
            let rank = device_type_rank(props.device_type);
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
            let lines: Vec<String> = if verdicts.is_empty() {
                vec!["  (the loader reports no physical device)".into()]
            } else {
                verdicts.iter().map(|v| format!("  {v}")).collect()
            };
            bail!(SetupError::NoDevice(lines.join("\n")))
        }
    }
}

/// The verdict lines for every device, without creating a logical device.
pub fn list_devices() -> Result<Vec<(DeviceVerdict, Option<DeviceInfo>)>> {
    let entry = unsafe { ash::Entry::load() }.map_err(|e| SetupError::NoLoader(e.to_string()))?;
    let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_3);
    let info = vk::InstanceCreateInfo::default().application_info(&app);
    let instance = unsafe { entry.create_instance(&info, None) }.context("vkCreateInstance")?;
    let result = (|| {
        let devices = unsafe { instance.enumerate_physical_devices() }
            .context("vkEnumeratePhysicalDevices")?;
        let chosen = pick_physical_device(&instance, None)
            .ok()
            .map(|(pd, _, _)| pd);
        let mut out = Vec::new();
        for (index, &pd) in devices.iter().enumerate() {
            let props = unsafe { instance.get_physical_device_properties(pd) };
            let name = props
                .device_name_as_c_str()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut rejected = reject_reason(&instance, pd);
            if rejected.is_none() && chosen != Some(pd) {
                rejected = Some("another device is preferred".into());
            }
            let info = graphics_queue_family(&instance, pd).map(|q| device_info(&instance, pd, q));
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
    })();
    unsafe { instance.destroy_instance(None) };
    result
}

fn device_info(instance: &ash::Instance, pd: vk::PhysicalDevice, queue_family: u32) -> DeviceInfo {
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    unsafe { instance.get_physical_device_properties2(pd, &mut props2) };
    let props = props2.properties;
    let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
    let limits = props.limits;
    DeviceInfo {
        name: props
            .device_name_as_c_str()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        device_type: props.device_type,
        api_version: props.api_version,
        driver_info: driver
            .driver_info_as_c_str()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        timestamp_period_ns: limits.timestamp_period,
        timestamp_valid_bits: families[queue_family as usize].timestamp_valid_bits,
        sub_pixel_precision_bits: limits.sub_pixel_precision_bits,
        sub_texel_precision_bits: limits.sub_texel_precision_bits,
        max_image_dimension_2d: limits.max_image_dimension2_d,
        max_image_dimension_cube: limits.max_image_dimension_cube,
        pipeline_statistics: unsafe { instance.get_physical_device_features(pd) }
            .pipeline_statistics_query
            == vk::TRUE,
        shader_float16: {
            let mut f12 = vk::PhysicalDeviceVulkan12Features::default();
            let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f12);
            unsafe { instance.get_physical_device_features2(pd, &mut f2) };
            f12.shader_float16 == vk::TRUE
        },
    }
}

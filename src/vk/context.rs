//! The Vulkan context: instance (with the validation layer when asked), debug messenger, the
//! logical device on the physical device `vk::device` picks, its queue, the allocator and a
//! command pool. Everything else borrows a `Context`.

use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use super::device::choose_device;
pub use super::device::{list_devices, DeviceInfo, DeviceVerdict, OPTIONAL_FEATURES};
use super::inject;
use anyhow::{Context as _, Result};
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

/// The instance, the device and what every object of a run is made from. Its handles are
/// public for recording commands; what carries an invariant is not: the allocator must be
/// dropped before the device (in `Drop`), so only `vk::memory` reaches it.
pub struct Context {
    pub(super) allocator: std::mem::ManuallyDrop<Mutex<Allocator>>,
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
    /// `--device adversary:SEED`: the scene cases' draws come from the spec's worst-case
    /// driver in software (`crate::adversary_draw`), not this device.
    pub adversary: Option<spec_adversary::Seed>,
}

/// The seed of `--device adversary:SEED`, `None` for any other choice; a bad seed is named.
pub(super) fn adversary_seed(device: Option<&str>) -> Result<Option<spec_adversary::Seed>> {
    let Some(seed) = device.and_then(|d| d.strip_prefix("adversary:")) else {
        return Ok(None);
    };
    spec_adversary::Seed::parse(seed)
        .map(Some)
        .map_err(|e| anyhow::anyhow!("--device adversary:{seed}: {e}"))
}

/// What the adversary advertises: the profile's limits and every feature it implements, on
/// the Vulkan device beneath (named in the driver string).
pub(super) fn adversary_info(seed: spec_adversary::Seed, vulkan: DeviceInfo) -> DeviceInfo {
    let limits = spec_adversary::Limits::PROFILE;
    DeviceInfo {
        name: format!("spec-adversary {}", seed.name()),
        device_type: vk::PhysicalDeviceType::CPU,
        driver_info: format!(
            "the spec's worst-case driver in software (crates/spec-adversary), seed {}; Vulkan objects on {}",
            seed.name(),
            vulkan.name
        ),
        sub_pixel_precision_bits: limits.sub_pixel_bits,
        sub_texel_precision_bits: limits.sub_texel_bits,
        mipmap_precision_bits: limits.mipmap_bits,
        shader_float16: true,
        pipeline_statistics: false,
        vertex_stores: true,
        ..vulkan
    }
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
    // SAFETY: as above, `data` is valid during the call.
    let message = unsafe { (*data).message_as_c_str() }
        .map(|m| m.to_string_lossy().into_owned())
        .unwrap_or_default();
    eprintln!("[vulkan {severity:?} {kind:?}] {message}");
    vk::FALSE
}

impl Context {
    pub fn new(options: &ContextOptions) -> Result<Self> {
        // Loading at run time lets one binary run on lavapipe and on any installed driver.
        let entry =
            // SAFETY: loading the Vulkan loader runs its own initialisation only.
            unsafe { ash::Entry::load() }.map_err(|e| SetupError::NoLoader(e.to_string()))?;

        let messages = Arc::new(MessageCounter::default());
        // Declared after `messages`, so dropped before it: the messengers' user data outlives
        // every call into them.
        let mut partial = Partial::default();

        let instance = partial
            .instance
            .insert(create_instance(&entry, options, &messages)?)
            .clone();

        // Warnings count as much as errors: a test run fails on any of them. INFO and VERBOSE are
        // the loader's own chatter (layer discovery), not findings about this program.
        if options.validation {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            inject::step("context.debug-messenger")?;
            let messenger =
                // SAFETY: the create info and what it points to outlive the call; the parent is alive.
                unsafe { loader.create_debug_utils_messenger(&messenger_info(&messages), None) }
                    .context("vkCreateDebugUtilsMessengerEXT")?;
            partial.debug = Some((loader, messenger));
        }

        // `--device adversary:SEED` draws with the spec's worst-case driver in software
        // (crates/spec-adversary); the default Vulkan device stays open for what the run
        // creates besides the draws.
        let adversary = adversary_seed(options.device.as_deref())?;
        let vulkan_options = ContextOptions {
            device: options.device.clone().filter(|_| adversary.is_none()),
            ..options.clone()
        };
        let (physical_device, queue_family, mut info) = choose_device(&instance, &vulkan_options)?;
        if options.validation {
            info.validation_layer = Some(require_validation_layer(&entry)?);
        }
        let vulkan_info = info.clone();

        let device = partial
            .device
            .insert(create_device(
                &instance,
                physical_device,
                queue_family,
                &vulkan_info,
                options,
            )?)
            .clone();
        if let Some(seed) = adversary {
            info = adversary_info(seed, info);
        }
        // SAFETY: a query of live handles; ash sizes the output.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };

        // Leaks are logged on shutdown (AllocatorDebugSettings::default does so).
        inject::step("context.allocator")?;
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: memory_block_sizes(),
        })
        .context("gpu-allocator Allocator::new")?;
        partial.allocator = Some(allocator);

        let command_pool = create_command_pool(&device, queue_family)?;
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
            adversary,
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

    /// One primary command buffer from the context's pool; the caller frees it.
    pub fn allocate_command_buffer(&self) -> Result<vk::CommandBuffer> {
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the create info and what it points to outlive the call; the parent is alive.
        let buffers = unsafe { self.device.allocate_command_buffers(&alloc) }
            .context("vkAllocateCommandBuffers")?;
        buffers
            .first()
            .copied()
            .context("vkAllocateCommandBuffers returned no buffer")
    }

    /// Records `record` into a fresh command buffer, submits it and waits for it.
    pub fn one_time_submit(&self, record: impl FnOnce(vk::CommandBuffer)) -> Result<()> {
        let device = &self.device;
        let cmd = self.allocate_command_buffer()?;
        // SAFETY: the create info outlives the call; the device is alive.
        let fence = match unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) } {
            Ok(f) => f,
            Err(e) => {
                // SAFETY: `cmd` was never submitted.
                unsafe { device.free_command_buffers(self.command_pool, &[cmd]) };
                return Err(e).context("vkCreateFence");
            }
        };
        let result = (|| {
            let begin = vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            // SAFETY: the buffer comes from this device's pool and no submission is using it.
            unsafe { device.begin_command_buffer(cmd, &begin) }.context("vkBeginCommandBuffer")?;
            record(cmd);
            // SAFETY: `cmd` is in the recording state, begun just above.
            unsafe { device.end_command_buffer(cmd) }.context("vkEndCommandBuffer")?;
            let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
            let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
            // SAFETY: `cmd` was recorded and ended just above and is not pending elsewhere; the
            // fence is unsignalled and in no other submission; `&self` is the queue's only user.
            unsafe { device.queue_submit2(self.queue, &submit, fence) }
                .context("vkQueueSubmit2")?;
            // SAFETY: the fence belongs to this device and lives until after the wait.
            unsafe { device.wait_for_fences(&[fence], true, u64::MAX) }.context("vkWaitForFences")
        })();
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        unsafe {
            device.destroy_fence(fence, None);
            device.free_command_buffers(self.command_pool, &[cmd]);
        }
        result
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // SAFETY: the fence or device stays alive while waited on.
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

/// The layer `--validation` loads, as the loader finds it, or the error that names its package.
pub(super) fn require_validation_layer(entry: &ash::Entry) -> Result<super::device::LayerInfo> {
    // SAFETY: a query of live handles; ash sizes the output.
    let layers = unsafe { entry.enumerate_instance_layer_properties() }
        .context("vkEnumerateInstanceLayerProperties")?;
    let text = |s: Result<&std::ffi::CStr, _>| s.map(|c| c.to_string_lossy().into_owned());
    layers
        .iter()
        .find(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER))
        .map(|l| super::device::LayerInfo {
            name: text(l.layer_name_as_c_str()).unwrap_or_default(),
            spec_version: super::device::version_string(l.spec_version),
            implementation_version: l.implementation_version,
            description: text(l.description_as_c_str()).unwrap_or_default(),
        })
        .ok_or_else(|| SetupError::NoValidationLayer.into())
}

/// The instance, with the validation layer, synchronization validation and a messenger for
/// vkCreateInstance / vkDestroyInstance where `options.validation` asks for them.
fn create_instance(
    entry: &ash::Entry,
    options: &ContextOptions,
    messages: &Arc<MessageCounter>,
) -> Result<ash::Instance> {
    if options.validation {
        require_validation_layer(entry)?;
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
    let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
    // Chained into the create info, a messenger also hears vkCreateInstance and
    // vkDestroyInstance: the object tracker's report of objects left at the end.
    let mut instance_messages = messenger_info(messages);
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
    // SAFETY: the create info and what it points to outlive the call; the parent is alive.
    unsafe { entry.create_instance(&info, None) }.context("vkCreateInstance")
}

/// The device with one queue of `queue_family` and only the features the program uses.
fn create_device(
    instance: &ash::Instance,
    physical_device: vk::PhysicalDevice,
    queue_family: u32,
    device_info: &DeviceInfo,
    options: &ContextOptions,
) -> Result<ash::Device> {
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
        vk::PhysicalDeviceVulkan12Features::default().shader_float16(device_info.shader_float16);
    // vertexPipelineStoresAndAtomics only where the device has it: the GPU set-up's `vertex`
    // probe is NotSupported elsewhere.
    let core = vk::PhysicalDeviceFeatures::default()
        .pipeline_statistics_query(device_info.pipeline_statistics)
        .vertex_pipeline_stores_and_atomics(device_info.vertex_stores);
    // A window presents through a swapchain; headless work needs no extension.
    let device_extensions: Vec<*const std::ffi::c_char> = if options.window_extensions.is_empty() {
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
    // SAFETY: the create info and what it points to outlive the call; the parent is alive.
    unsafe { instance.create_device(physical_device, &info, None) }.context("vkCreateDevice")
}

/// Short-lived one-time command buffers, and the viewer's per-frame ones, which it resets and
/// re-records (RESET_COMMAND_BUFFER).
fn create_command_pool(device: &ash::Device, queue_family: u32) -> Result<vk::CommandPool> {
    let info = vk::CommandPoolCreateInfo::default()
        .queue_family_index(queue_family)
        .flags(
            vk::CommandPoolCreateFlags::TRANSIENT
                | vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER,
        );
    inject::step("context.command-pool")?;
    // SAFETY: the create info and what it points to outlive the call; the parent is alive.
    unsafe { device.create_command_pool(&info, None) }.context("vkCreateCommandPool")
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
    // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
    unsafe {
        if let Some((loader, messenger)) = debug {
            loader.destroy_debug_utils_messenger(*messenger, None);
        }
        instance.destroy_instance(None);
    }
}

/// gpu-allocator keeps one empty block per memory type and frees the rest, and gives an
/// allocation larger than a block a block of its own, freed with it. Every memory type of a
/// CPU device (lavapipe) is host-visible, so the 64 MB host default governed a sweep grid's
/// 84 MB read-back buffer and 80 MB of probe targets: each grid's renderer got fresh memory and
/// the kernel faulted it in again (10 % of a sweep's time, perf). 256 MB blocks, the largest
/// gpu-allocator makes, hold a grid's targets, and a block's pages stay in place between
/// renderers; untouched pages of a block cost address space only. On a discrete GPU only the
/// host-visible types change (device memory already had 256 MB blocks): at most one 256 MB
/// block of each per context, made at its first allocation.
fn memory_block_sizes() -> gpu_allocator::AllocationSizes {
    const MB: u64 = 1024 * 1024;
    gpu_allocator::AllocationSizes::new(256 * MB, 256 * MB)
}

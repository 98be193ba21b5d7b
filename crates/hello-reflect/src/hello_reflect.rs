//! True reflective bump mapping in one file of raw ash, read top to bottom: `run`, and `steps`
//! just below it, list the thirteen steps; each step after them is one function, in order.
//!
//! ```text
//! cargo run --release -p hello-reflect -- [--exercise NAME] [INPUT_DIR] [OUT.png]
//! ```
//!
//! It draws src/scene.rs's scene: a screen-filling quad with a rippled normal map, reflecting a
//! cube whose faces are six colours, each lettered with its name (docs/images/hello_reflect.png).
//! docs/technique.md explains the technique; docs/walkthrough.md walks this file, step by step,
//! with the synchronization as a timeline, the OpenGL -> Vulkan map and the exercises.
//!
//! The program is NV_texture_shader's "basic shader configuration": stage 0 TEXTURE_2D fetches
//! the normal map; stages 1 and 2 DOT_PRODUCT and stage 3 DOT_PRODUCT_REFLECT_CUBE_MAP take the
//! three texel-matrix rows (s, t, r) and the eye vector (q1, q2, q3) from the vertices.
//!
//! Step 1 turns on the Khronos validation layer with synchronization validation; `Frame`
//! carries every message it sent, and the command exits 1 if there was one.

pub mod exercise;
pub mod scene;

use std::ffi::{c_void, CStr};
use std::sync::Mutex;

use ash::vk;
// Short names for the three halves of every barrier scope: stage, access, layout.
use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};

pub use exercise::Exercise;
pub use scene::{Scene, Vertex};

/// What one run gives back.
pub struct Frame {
    /// The picture, RGBA8, row by row from the top.
    pub rgba: Vec<u8>,
    /// Every message the validation layer sent: none, unless something is wrong.
    pub messages: Vec<String>,
}

/// Draws `scene` with the exercises that change the program applied, in thirteen steps. An
/// error names what is missing (a loader, the layer, a capable device) and what to install.
pub fn run(scene: &Scene, exercises: &[Exercise]) -> Result<Frame, String> {
    // Step 1 loads the loader at run time: no link-time libvulkan, and an error that says what
    // to install when it is missing, instead of a binary that cannot start.
    // SAFETY: the loaded library is the Vulkan loader, whose entry points ash then calls.
    let entry = unsafe { ash::Entry::load() }
        .map_err(|e| format!("no Vulkan loader ({e}): apt-get install libvulkan1"))?;
    let messages = Mutex::new(Vec::new());
    // SAFETY: `steps` makes every object it uses from the instance and device it creates,
    // passes create infos that outlive each call, waits for its one submission before reading
    // or destroying anything, destroys each object once, children before parents, and
    // destroys the instance (and with it the messenger's use of `messages`) before it returns.
    let rgba = unsafe { steps(&entry, scene, exercises, &messages)? };
    let messages = messages.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(Frame { rgba, messages })
}

/// The thirteen steps in order; returns the frame as RGBA8.
unsafe fn steps(
    entry: &ash::Entry,
    scene: &Scene,
    exercises: &[Exercise],
    messages: &Mutex<Vec<String>>,
) -> Result<Vec<u8>, String> {
    // 1. Instance, with validation.
    let (instance, debug) = create_instance(entry, messages)?;
    // 2. Physical device.
    let (pd, family) = match pick_physical_device(&instance) {
        Ok(found) => found,
        Err(e) => {
            debug.0.destroy_debug_utils_messenger(debug.1, None);
            instance.destroy_instance(None);
            return Err(e);
        }
    };
    // 3. Device and queue.
    let (device, queue) = create_device(&instance, pd, family);
    let gpu = Gpu {
        memory: instance.get_physical_device_memory_properties(pd),
        names: ash::ext::debug_utils::Device::new(&instance, &device),
        device: device.clone(),
    };
    let res = create_resources(&gpu, scene); // 4. Resources.
    let samplers = create_samplers(&gpu); // 5. Samplers.
    let descriptors = create_descriptors(&gpu, &res, &samplers); // 6. Descriptors.
    let pipeline = create_pipeline(&gpu, descriptors.layout, exercises); // 7. Pipeline.
    let (cmd_pool, cmd) = begin_commands(&gpu, family); // 8. Command buffer.
    record_upload(&device, cmd, &res, scene, exercises); // 9. Upload.
    record_draw(&device, cmd, &res, &descriptors, &pipeline, scene); // 10. Draw.
    record_read_back(&device, cmd, &res, scene); // 11. Read-back.
    let rgba = submit_and_wait(&device, queue, cmd, &res); // 12. Submit and wait.

    // 13. Tear down, children before parents.
    device.destroy_command_pool(cmd_pool, None);
    device.destroy_pipeline(pipeline.pipeline, None);
    device.destroy_pipeline_layout(pipeline.layout, None);
    destroy(&device, res, samplers, descriptors);
    device.destroy_device(None);
    debug.0.destroy_debug_utils_messenger(debug.1, None);
    instance.destroy_instance(None);
    Ok(rgba)
}

const COLOUR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
const SAMPLER: vk::DescriptorType = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Step 1. Instance with validation ("Initialization", "Debugging"): the Khronos layer with
/// synchronization validation, which finds missing barriers, and a debug messenger. The same
/// messenger chained into the create info also hears vkCreateInstance and vkDestroyInstance.
/// Vulkan 1.3 for dynamic rendering and synchronization2.
unsafe fn create_instance(
    entry: &ash::Entry,
    messages: &Mutex<Vec<String>>,
) -> Result<
    (
        ash::Instance,
        (ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT),
    ),
    String,
> {
    let layers = entry.enumerate_instance_layer_properties().unwrap();
    if !layers
        .iter()
        .any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER))
    {
        return Err("VK_LAYER_KHRONOS_validation is not installed: \
                    apt-get install vulkan-validationlayers"
            .into());
    }
    let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_3);
    let layer_names = [VALIDATION_LAYER.as_ptr()];
    let extensions = [
        ash::ext::debug_utils::NAME.as_ptr(),
        ash::ext::validation_features::NAME.as_ptr(),
    ];
    let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
    let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
    let mut instance_messages = messenger_info(messages);
    let info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_layer_names(&layer_names)
        .enabled_extension_names(&extensions)
        .push_next(&mut features)
        .push_next(&mut instance_messages);
    let instance = entry.create_instance(&info, None).unwrap();
    let debug_utils = ash::ext::debug_utils::Instance::new(entry, &instance);
    let messenger = debug_utils
        .create_debug_utils_messenger(&messenger_info(messages), None)
        .unwrap();
    Ok((instance, (debug_utils, messenger)))
}

/// The messenger's settings: warnings and errors of every kind go to `on_message`, with
/// `messages` as its user data.
fn messenger_info(messages: &Mutex<Vec<String>>) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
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
        .pfn_user_callback(Some(on_message))
        .user_data(std::ptr::from_ref(messages).cast_mut().cast())
}

/// The debug messenger's callback: prints every message and keeps it in the user data's list.
unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes callback data that is valid for the duration of the call, and
    // `user` is the `Mutex` given to `messenger_info`, which outlives the instance.
    let (id, text, messages) = unsafe {
        let id = (*data).message_id_name_as_c_str().unwrap_or(c"");
        let text = (*data).message_as_c_str().unwrap_or(c"(no message)");
        (
            id.to_string_lossy(),
            text.to_string_lossy(),
            &*user.cast::<Mutex<Vec<String>>>(),
        )
    };
    // The message's name (a VUID, or SYNC-HAZARD-...) first: newer layers leave it out of
    // the text.
    let message = format!("[{id}] {text}");
    eprintln!("validation {severity:?}: {message}");
    if let Ok(mut list) = messages.lock() {
        list.push(message);
    }
    // VK_FALSE: the call that caused the message goes on (the layer's required answer).
    vk::FALSE
}

/// Step 2. Physical device and queue family ("Devices and Queues"): of the devices with what
/// the later steps use, Vulkan 1.3 with dynamicRendering and synchronization2 and a graphics
/// queue (which also does transfers), a GPU before a CPU one. Each device gets one line.
unsafe fn pick_physical_device(
    instance: &ash::Instance,
) -> Result<(vk::PhysicalDevice, u32), String> {
    let mut usable = Vec::new();
    let mut reasons = Vec::new();
    for pd in instance.enumerate_physical_devices().unwrap() {
        let props = instance.get_physical_device_properties(pd);
        let name = props
            .device_name_as_c_str()
            .unwrap_or(c"?")
            .to_string_lossy()
            .into_owned();
        match device_lacks(instance, pd, props.api_version) {
            Ok(family) => usable.push((pd, family, name, props.device_type)),
            Err(lack) => {
                println!("left: {name}: {lack}");
                reasons.push(format!("{name}: {lack}"));
            }
        }
    }
    let gpu_first = |t: vk::PhysicalDeviceType| match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        _ => 3,
    };
    let Some((pd, family, name, _)) = usable.into_iter().min_by_key(|u| gpu_first(u.3)) else {
        return Err(format!(
            "no Vulkan device has what hello-reflect needs ({}); lavapipe has it: \
             apt-get install mesa-vulkan-drivers",
            if reasons.is_empty() {
                "there are no devices".to_string()
            } else {
                reasons.join("; ")
            }
        ));
    };
    println!("device: {name}");
    Ok((pd, family))
}

/// The graphics queue family of `pd`, or what `pd` lacks.
unsafe fn device_lacks(
    instance: &ash::Instance,
    pd: vk::PhysicalDevice,
    api_version: u32,
) -> Result<u32, String> {
    if api_version < vk::API_VERSION_1_3 {
        let (major, minor) = (
            vk::api_version_major(api_version),
            vk::api_version_minor(api_version),
        );
        return Err(format!("Vulkan {major}.{minor}, not 1.3"));
    }
    let mut features13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut features = vk::PhysicalDeviceFeatures2::default().push_next(&mut features13);
    instance.get_physical_device_features2(pd, &mut features);
    if features13.dynamic_rendering == vk::FALSE || features13.synchronization2 == vk::FALSE {
        return Err("no dynamicRendering or no synchronization2".into());
    }
    instance
        .get_physical_device_queue_family_properties(pd)
        .iter()
        .position(|q| q.queue_flags.contains(vk::QueueFlags::GRAPHICS))
        .map(|f| f as u32)
        .ok_or_else(|| "no graphics queue".into())
}

/// Step 3. Logical device ("Devices"): only the 1.3 features used, dynamic rendering (no
/// render pass objects) and synchronization2 (stage and access in one barrier).
unsafe fn create_device(
    instance: &ash::Instance,
    pd: vk::PhysicalDevice,
    family: u32,
) -> (ash::Device, vk::Queue) {
    let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
        .dynamic_rendering(true)
        .synchronization2(true);
    let priorities = [1.0];
    let queues = [vk::DeviceQueueCreateInfo::default()
        .queue_family_index(family)
        .queue_priorities(&priorities)];
    let info = vk::DeviceCreateInfo::default()
        .queue_create_infos(&queues)
        .push_next(&mut features13);
    let device = instance.create_device(pd, &info, None).unwrap();
    let queue = device.get_device_queue(family, 0);
    (device, queue)
}

/// What step 4 makes.
struct Resources {
    normal: DeviceImage,
    cube: DeviceImage,
    target: DeviceImage,
    /// The normal map's texels, then the cube's six faces.
    staging: HostBuffer,
    vertices: HostBuffer,
    indices: HostBuffer,
    readback: HostBuffer,
    /// The read-back buffer's size: the frame as RGBA8.
    frame_bytes: u64,
}

/// Step 4. Resources ("Resource Creation"): the two stage textures, the colour target, a
/// staging buffer holding the texels, the vertex and index buffers and the read-back buffer,
/// each named for the validation layer's messages and for capture tools ("Debugging").
unsafe fn create_resources(gpu: &Gpu, scene: &Scene) -> Resources {
    let sampled = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
    let target_usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
    let cube_size = (scene.cube_size, scene.cube_size);
    let frame = (scene.width, scene.height);
    let texels = [scene.normal.as_slice(), scene.cube.as_slice()].concat();
    let frame_bytes = u64::from(scene.width * scene.height * 4);
    use vk::BufferUsageFlags as B;
    Resources {
        normal: gpu.image(c"normal map", scene.normal_size, 1, sampled),
        cube: gpu.image(c"cube map", cube_size, 6, sampled),
        target: gpu.image(c"colour target", frame, 1, target_usage),
        staging: gpu.buffer_with(c"staging (texels)", &texels, B::TRANSFER_SRC),
        vertices: gpu.buffer_with(
            c"vertices",
            bytemuck::cast_slice(&scene.vertices),
            B::VERTEX_BUFFER,
        ),
        indices: gpu.buffer_with(
            c"indices",
            bytemuck::cast_slice(&scene.indices),
            B::INDEX_BUFFER,
        ),
        readback: gpu.buffer(c"read-back", frame_bytes, B::TRANSFER_DST),
        frame_bytes,
    }
}

/// Step 5. Samplers ("Samplers"): LINEAR, one mip level. The normal map repeats; the cube
/// ignores its address mode (cube lookups are seamless), CLAMP_TO_EDGE as the library.
unsafe fn create_samplers(gpu: &Gpu) -> [vk::Sampler; 2] {
    let sampler = |name, mode| {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::LINEAR)
            .address_mode_u(mode)
            .address_mode_v(mode)
            .address_mode_w(mode)
            .max_lod(0.0);
        gpu.named(name, gpu.device.create_sampler(&info, None).unwrap())
    };
    [
        sampler(c"normal map sampler", vk::SamplerAddressMode::REPEAT),
        sampler(c"cube sampler", vk::SamplerAddressMode::CLAMP_TO_EDGE),
    ]
}

/// What step 6 makes.
struct Descriptors {
    layout: vk::DescriptorSetLayout,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
}

/// Step 6. Descriptors ("Resource Descriptors"): binding 0 the normal map, 1 the cube, both
/// combined image samplers read by the fragment stage; one pool, one set.
unsafe fn create_descriptors(
    gpu: &Gpu,
    res: &Resources,
    samplers: &[vk::Sampler; 2],
) -> Descriptors {
    let device = &gpu.device;
    let bindings = [0, 1].map(|b| {
        vk::DescriptorSetLayoutBinding::default()
            .binding(b)
            .descriptor_type(SAMPLER)
            .descriptor_count(1)
            .stage_flags(vk::ShaderStageFlags::FRAGMENT)
    });
    let layout_info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
    let layout = device
        .create_descriptor_set_layout(&layout_info, None)
        .unwrap();
    let sizes = [vk::DescriptorPoolSize::default()
        .ty(SAMPLER)
        .descriptor_count(2)];
    let pool_info = vk::DescriptorPoolCreateInfo::default()
        .max_sets(1)
        .pool_sizes(&sizes);
    let pool = device.create_descriptor_pool(&pool_info, None).unwrap();
    let layouts = [layout];
    let alloc = vk::DescriptorSetAllocateInfo::default()
        .descriptor_pool(pool)
        .set_layouts(&layouts);
    let set = gpu.named(
        c"textures",
        device.allocate_descriptor_sets(&alloc).unwrap()[0],
    );
    let views = [res.normal.view, res.cube.view];
    let image_infos = [0, 1].map(|b| {
        [vk::DescriptorImageInfo::default()
            .sampler(samplers[b])
            .image_view(views[b])
            .image_layout(L::SHADER_READ_ONLY_OPTIMAL)]
    });
    let writes = [0, 1].map(|b| {
        vk::WriteDescriptorSet::default()
            .dst_set(set)
            .dst_binding(b as u32)
            .descriptor_type(SAMPLER)
            .image_info(&image_infos[b])
    });
    device.update_descriptor_sets(&writes, &[]);
    Descriptors { layout, pool, set }
}

const VERTEX_GLSL: &str = r#"#version 450
layout(location = 0) in vec4 position;
layout(location = 1) in vec4 in_tc0;
layout(location = 2) in vec4 in_tc1;
layout(location = 3) in vec4 in_tc2;
layout(location = 4) in vec4 in_tc3;
layout(location = 0) out vec4 tc0;
layout(location = 1) out vec4 tc1;
layout(location = 2) out vec4 tc2;
layout(location = 3) out vec4 tc3;
void main() { gl_Position = position; tc0 = in_tc0; tc1 = in_tc1; tc2 = in_tc2; tc3 = in_tc3; }
"#;

const FRAGMENT_GLSL: &str = r#"#version 450
layout(location = 0) in vec4 tc0;
layout(location = 1) in vec4 tc1;
layout(location = 2) in vec4 tc2;
layout(location = 3) in vec4 tc3;
layout(location = 0) out vec4 colour;
layout(binding = 0) uniform sampler2D normal_map;
layout(binding = 1) uniform samplerCube env_cube;
void main() {
    // Stage 0, TEXTURE_2D: the normal map's filtered texel c (NV_texture_shader 3.8.13.1.3).
    vec3 c = texture(normal_map, tc0.xy).rgb;
    // Stages 1..3, DOT_PRODUCT, read c through their dot-product mapping EXPAND_NORMAL_NV:
    // n = 2c - 1 (3.8.13.1.14). N' = (row 1 . n, row 2 . n, row 3 . n); E = (q1, q2, q3).
#ifdef EXERCISE_NO_EXPAND
    vec3 n = c;
#else
    vec3 n = 2.0 * c - 1.0;
#endif
    vec3 np = vec3(dot(tc1.xyz, n), dot(tc2.xyz, n), dot(tc3.xyz, n));
    vec3 e = vec3(tc1.w, tc2.w, tc3.w);
    // DOT_PRODUCT_REFLECT_CUBE_MAP_NV (3.8.13.1.18): R = 2 (N'.E)/(N'.N') N' - E, unnormalized.
    float k = 2.0 * dot(np, e) / dot(np, np);
    colour = texture(env_cube, k * np - e);
}
"#;

/// What step 7 makes.
struct Pipeline {
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
}

/// Step 7. Pipeline ("Graphics Pipelines"): the two programs, `Vertex`'s five vec4
/// attributes, triangle lists, dynamic viewport and scissor, no depth (one quad), no culling
/// (the quad faces the eye), and dynamic rendering into one RGBA8 attachment.
unsafe fn create_pipeline(
    gpu: &Gpu,
    set_layout: vk::DescriptorSetLayout,
    exercises: &[Exercise],
) -> Pipeline {
    let device = &gpu.device;
    let no_expand = exercises.contains(&Exercise::NoExpand);
    let module = |source, kind, name| {
        let code = spirv(source, kind, name, no_expand);
        let info = vk::ShaderModuleCreateInfo::default().code(&code);
        device.create_shader_module(&info, None).unwrap()
    };
    let vert = module(VERTEX_GLSL, shaderc::ShaderKind::Vertex, "hello.vert");
    let frag = module(FRAGMENT_GLSL, shaderc::ShaderKind::Fragment, "hello.frag");
    let stages = [
        (vk::ShaderStageFlags::VERTEX, vert),
        (vk::ShaderStageFlags::FRAGMENT, frag),
    ]
    .map(|(stage, module)| {
        vk::PipelineShaderStageCreateInfo::default()
            .stage(stage)
            .module(module)
            .name(c"main")
    });
    let stride = std::mem::size_of::<Vertex>() as u32;
    let vbinding = [vk::VertexInputBindingDescription::default().stride(stride)];
    let attributes = [0, 1, 2, 3, 4].map(|l| {
        vk::VertexInputAttributeDescription::default()
            .location(l)
            .format(vk::Format::R32G32B32A32_SFLOAT)
            .offset(16 * l)
    });
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(&vbinding)
        .vertex_attribute_descriptions(&attributes);
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .line_width(1.0);
    let multisample = vk::PipelineMultisampleStateCreateInfo::default()
        .rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let blend_attachment = [vk::PipelineColorBlendAttachmentState::default()
        .color_write_mask(vk::ColorComponentFlags::RGBA)];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachment);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let formats = [COLOUR_FORMAT];
    let mut rendering =
        vk::PipelineRenderingCreateInfo::default().color_attachment_formats(&formats);
    let set_layouts = [set_layout];
    let layout_info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
    let layout = device.create_pipeline_layout(&layout_info, None).unwrap();
    let info = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout)
        .push_next(&mut rendering);
    let pipeline = device
        .create_graphics_pipelines(vk::PipelineCache::null(), &[info], None)
        .map_err(|(_, e)| e)
        .unwrap()[0];
    // A pipeline keeps what it needs of its modules ("Shader Modules").
    device.destroy_shader_module(vert, None);
    device.destroy_shader_module(frag, None);
    Pipeline {
        layout,
        pipeline: gpu.named(c"reflect pipeline", pipeline),
    }
}

/// GLSL to SPIR-V words with shaderc, for Vulkan 1.3; `no_expand` defines the exercise's macro.
fn spirv(source: &str, kind: shaderc::ShaderKind, name: &str, no_expand: bool) -> Vec<u32> {
    let compiler = shaderc::Compiler::new().expect("shaderc");
    let mut options = shaderc::CompileOptions::new().expect("shaderc options");
    options.set_target_env(
        shaderc::TargetEnv::Vulkan,
        shaderc::EnvVersion::Vulkan1_3 as u32,
    );
    options.set_optimization_level(shaderc::OptimizationLevel::Performance);
    if no_expand {
        options.add_macro_definition("EXERCISE_NO_EXPAND", None);
    }
    let artifact = compiler.compile_into_spirv(source, kind, name, "main", Some(&options));
    // The sources are this file's constants: an error here is a bug in them, not in input.
    artifact
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .as_binary()
        .to_vec()
}

/// Step 8. One command buffer for everything ("Command Buffers"), recording from here on.
unsafe fn begin_commands(gpu: &Gpu, family: u32) -> (vk::CommandPool, vk::CommandBuffer) {
    let device = &gpu.device;
    let pool_info = vk::CommandPoolCreateInfo::default().queue_family_index(family);
    let pool = device.create_command_pool(&pool_info, None).unwrap();
    let alloc = vk::CommandBufferAllocateInfo::default()
        .command_pool(pool)
        .command_buffer_count(1);
    let cmd = gpu.named(
        c"frame",
        device.allocate_command_buffers(&alloc).unwrap()[0],
    );
    device
        .begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default())
        .unwrap();
    (pool, cmd)
}

/// Step 9. Upload ("Copy Commands"): the images to TRANSFER_DST, the copies, then the copies'
/// writes before the fragment shader's reads. The cube's six layers are +X -X +Y -Y +Z -Z.
/// Two exercises change the normal map's second barrier: one leaves it out, one empties its
/// first scope.
unsafe fn record_upload(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    res: &Resources,
    scene: &Scene,
    exercises: &[Exercise],
) {
    let (normal, cube) = (res.normal.image, res.cube.image);
    // The first scope is empty (UNUSED): nothing earlier touched the images. The copies,
    // in the second scope, wait for the layout transition; UNDEFINED lets the driver discard
    // whatever the memory held.
    image_barriers(
        device,
        cmd,
        &[
            barrier(normal, 1, UNUSED, COPY_DST),
            barrier(cube, 6, UNUSED, COPY_DST),
        ],
    );
    let to_normal = [region(0, 0, scene.normal_size)];
    let dst = L::TRANSFER_DST_OPTIMAL;
    device.cmd_copy_buffer_to_image(cmd, res.staging.buffer, normal, dst, &to_normal);
    let normal_bytes = scene.normal.len() as u64;
    let face_bytes = u64::from(scene.cube_size * scene.cube_size * 4);
    let cube_size = (scene.cube_size, scene.cube_size);
    let faces =
        [0, 1, 2, 3, 4, 5].map(|f| region(normal_bytes + u64::from(f) * face_bytes, f, cube_size));
    device.cmd_copy_buffer_to_image(cmd, res.staging.buffer, cube, dst, &faces);
    // Read-after-write: the fragment shader samples what the copies wrote. The target has no
    // earlier use; it only needs the attachment layout before the draw writes it.
    let mut after = vec![
        barrier(cube, 6, COPY_DST, SAMPLED),
        barrier(res.target.image, 1, UNUSED, ATTACHMENT),
    ];
    if exercises.contains(&Exercise::NoUploadWait) {
        // The layout change kept, the wait for the copies left out.
        let no_wait = (S::NONE, A::NONE, L::TRANSFER_DST_OPTIMAL);
        after.push(barrier(normal, 1, no_wait, SAMPLED));
    } else if !exercises.contains(&Exercise::NoUploadBarrier) {
        after.push(barrier(normal, 1, COPY_DST, SAMPLED));
    }
    image_barriers(device, cmd, &after);
}

/// Step 10. The draw ("Drawing Commands"): clear to the library's grey, then the mesh.
unsafe fn record_draw(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    res: &Resources,
    descriptors: &Descriptors,
    pipeline: &Pipeline,
    scene: &Scene,
) {
    let clear = vk::ClearValue {
        color: vk::ClearColorValue {
            float32: [0.25, 0.25, 0.25, 1.0],
        },
    };
    let colour = [vk::RenderingAttachmentInfo::default()
        .image_view(res.target.view)
        .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(clear)];
    let extent = vk::Extent2D {
        width: scene.width,
        height: scene.height,
    };
    let area = vk::Rect2D {
        offset: vk::Offset2D::default(),
        extent,
    };
    let rendering = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&colour);
    device.cmd_begin_rendering(cmd, &rendering);
    let graphics = vk::PipelineBindPoint::GRAPHICS;
    device.cmd_bind_pipeline(cmd, graphics, pipeline.pipeline);
    let viewport = vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: scene.width as f32,
        height: scene.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    device.cmd_set_viewport(cmd, 0, &[viewport]);
    device.cmd_set_scissor(cmd, 0, &[area]);
    device.cmd_bind_descriptor_sets(cmd, graphics, pipeline.layout, 0, &[descriptors.set], &[]);
    device.cmd_bind_vertex_buffers(cmd, 0, &[res.vertices.buffer], &[0]);
    device.cmd_bind_index_buffer(cmd, res.indices.buffer, 0, vk::IndexType::UINT32);
    device.cmd_draw_indexed(cmd, scene.indices.len() as u32, 1, 0, 0, 0);
    device.cmd_end_rendering(cmd);
}

/// Step 11. Read-back: attachment writes before the copy, the copy's writes before host
/// reads; recording ends.
unsafe fn record_read_back(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    res: &Resources,
    scene: &Scene,
) {
    let target = res.target.image;
    // Read-after-write: the copy reads what the draw's colour output wrote.
    image_barriers(device, cmd, &[barrier(target, 1, ATTACHMENT, COPY_SRC)]);
    let whole = [region(0, 0, (scene.width, scene.height))];
    let src = L::TRANSFER_SRC_OPTIMAL;
    device.cmd_copy_image_to_buffer(cmd, target, src, res.readback.buffer, &whole);
    // Read-after-write again, the host the reader: this barrier makes the copy's writes
    // available and visible to host reads (the HOST stage and HOST_READ access, "Host Access
    // to Device Memory Objects"). A fence alone would not: its memory dependency covers only
    // device accesses ("Fences").
    let to_host = [vk::MemoryBarrier2::default()
        .src_stage_mask(S::COPY)
        .src_access_mask(A::TRANSFER_WRITE)
        .dst_stage_mask(S::HOST)
        .dst_access_mask(A::HOST_READ)];
    device.cmd_pipeline_barrier2(
        cmd,
        &vk::DependencyInfo::default().memory_barriers(&to_host),
    );
    device.end_command_buffer(cmd).unwrap();
}

/// Step 12. Submit and wait ("Queue Submission", "Fences"): nothing is read or destroyed
/// before the fence says the GPU is done; then the frame is copied out of the mapping.
unsafe fn submit_and_wait(
    device: &ash::Device,
    queue: vk::Queue,
    cmd: vk::CommandBuffer,
    res: &Resources,
) -> Vec<u8> {
    let fence = device
        .create_fence(&vk::FenceCreateInfo::default(), None)
        .unwrap();
    let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
    let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
    device.queue_submit2(queue, &submit, fence).unwrap();
    device.wait_for_fences(&[fence], true, u64::MAX).unwrap();
    device.destroy_fence(fence, None);
    // The mapping holds the whole frame (the buffer's size). The fence wait orders this read
    // after the submission's end; step 11's barrier made the copy's writes visible to it, and
    // HOST_COHERENT memory needs no vkInvalidateMappedMemoryRanges.
    std::slice::from_raw_parts(res.readback.ptr, res.frame_bytes as usize).to_vec()
}

/// Step 13. Tear down in reverse creation order ("Object Lifetime"): what was made from the
/// device here; `steps` destroys the pipeline, the command pool, the device and the instance.
unsafe fn destroy(
    device: &ash::Device,
    res: Resources,
    samplers: [vk::Sampler; 2],
    d: Descriptors,
) {
    device.destroy_descriptor_pool(d.pool, None);
    device.destroy_descriptor_set_layout(d.layout, None);
    for s in samplers {
        device.destroy_sampler(s, None);
    }
    for b in [res.readback, res.indices, res.vertices, res.staging] {
        device.destroy_buffer(b.buffer, None);
        device.free_memory(b.memory, None);
    }
    for i in [res.target, res.cube, res.normal] {
        device.destroy_image_view(i.view, None);
        device.destroy_image(i.image, None);
        device.free_memory(i.memory, None);
    }
}

// What the steps share, below the steps that use it.

/// Everything the steps after step 3 need from the device.
struct Gpu {
    device: ash::Device,
    memory: vk::PhysicalDeviceMemoryProperties,
    /// VK_EXT_debug_utils on the device: object names.
    names: ash::ext::debug_utils::Device,
}

/// A buffer in host-visible memory, mapped for as long as it lives.
struct HostBuffer {
    buffer: vk::Buffer,
    memory: vk::DeviceMemory,
    ptr: *mut u8,
}

/// An image in device-local memory with a view of all its layers.
struct DeviceImage {
    image: vk::Image,
    memory: vk::DeviceMemory,
    view: vk::ImageView,
}

impl Gpu {
    /// `handle`, named `name` for the validation layer's messages and capture tools
    /// ("Debugging": vkSetDebugUtilsObjectNameEXT).
    unsafe fn named<H: vk::Handle + Copy>(&self, name: &CStr, handle: H) -> H {
        let info = vk::DebugUtilsObjectNameInfoEXT::default()
            .object_handle(handle)
            .object_name(name);
        self.names.set_debug_utils_object_name(&info).unwrap();
        handle
    }

    /// A buffer in host-visible, coherent memory ("Memory Allocation"): the CPU writes or
    /// reads it through a persistent map, and HOST_COHERENT needs no flush or invalidate.
    unsafe fn buffer(&self, name: &CStr, size: u64, usage: vk::BufferUsageFlags) -> HostBuffer {
        let d = &self.device;
        let info = vk::BufferCreateInfo::default().size(size).usage(usage);
        let buffer = self.named(name, d.create_buffer(&info, None).unwrap());
        let req = d.get_buffer_memory_requirements(buffer);
        let host = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
        let info = vk::MemoryAllocateInfo::default()
            .allocation_size(req.size)
            .memory_type_index(memory_type(&self.memory, req.memory_type_bits, host));
        let memory = d.allocate_memory(&info, None).unwrap();
        d.bind_buffer_memory(buffer, memory, 0).unwrap();
        let ptr = d
            .map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
            .unwrap();
        HostBuffer {
            buffer,
            memory,
            ptr: ptr.cast(),
        }
    }

    /// A host-visible buffer holding a copy of `bytes`.
    unsafe fn buffer_with(
        &self,
        name: &CStr,
        bytes: &[u8],
        usage: vk::BufferUsageFlags,
    ) -> HostBuffer {
        let buffer = self.buffer(name, bytes.len() as u64, usage);
        // SAFETY (of the copy): the mapping is at least `bytes.len()` long (the buffer's size)
        // and the GPU has not been given the buffer yet.
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), buffer.ptr, bytes.len());
        buffer
    }

    /// A 2D RGBA8 image with `layers` layers (6: a cube, CUBE_COMPATIBLE) in device-local
    /// memory, and a view of it.
    unsafe fn image(
        &self,
        name: &CStr,
        size: (u32, u32),
        layers: u32,
        usage: vk::ImageUsageFlags,
    ) -> DeviceImage {
        let d = &self.device;
        let cube = layers == 6;
        let info = vk::ImageCreateInfo::default()
            .flags(if cube {
                vk::ImageCreateFlags::CUBE_COMPATIBLE
            } else {
                vk::ImageCreateFlags::empty()
            })
            .image_type(vk::ImageType::TYPE_2D)
            .format(COLOUR_FORMAT)
            .extent(vk::Extent3D {
                width: size.0,
                height: size.1,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(layers)
            .samples(vk::SampleCountFlags::TYPE_1)
            .usage(usage);
        let image = self.named(name, d.create_image(&info, None).unwrap());
        let req = d.get_image_memory_requirements(image);
        let local = vk::MemoryPropertyFlags::DEVICE_LOCAL;
        let alloc = vk::MemoryAllocateInfo::default()
            .allocation_size(req.size)
            .memory_type_index(memory_type(&self.memory, req.memory_type_bits, local));
        let memory = d.allocate_memory(&alloc, None).unwrap();
        d.bind_image_memory(image, memory, 0).unwrap();
        let view_type = if cube {
            vk::ImageViewType::CUBE
        } else {
            vk::ImageViewType::TYPE_2D
        };
        let view_info = vk::ImageViewCreateInfo::default()
            .image(image)
            .view_type(view_type)
            .format(COLOUR_FORMAT)
            .subresource_range(colour_range(layers));
        let view = d.create_image_view(&view_info, None).unwrap();
        DeviceImage {
            image,
            memory,
            view: self.named(name, view),
        }
    }
}

/// A memory type with `flags` among the ones `bits` allows ("Device Memory", memoryTypeBits).
fn memory_type(
    props: &vk::PhysicalDeviceMemoryProperties,
    bits: u32,
    flags: vk::MemoryPropertyFlags,
) -> u32 {
    (0..props.memory_type_count)
        .find(|&i| {
            bits & (1 << i) != 0
                && props.memory_types[i as usize]
                    .property_flags
                    .contains(flags)
        })
        .expect("every device has host-visible coherent and device-local memory types")
}

/// A buffer-image copy of one layer ("Copying Data Between Buffers and Images"), tightly packed.
fn region(offset: u64, layer: u32, size: (u32, u32)) -> vk::BufferImageCopy {
    vk::BufferImageCopy::default()
        .buffer_offset(offset)
        .image_subresource(
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .base_array_layer(layer)
                .layer_count(1),
        )
        .image_extent(vk::Extent3D {
            width: size.0,
            height: size.1,
            depth: 1,
        })
}

fn colour_range(layers: u32) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .level_count(1)
        .layer_count(layers)
}

// The barrier scopes the steps use: (stage, access, layout) before or after a transition.
const UNUSED: (S, A, L) = (S::NONE, A::NONE, L::UNDEFINED);
const COPY_DST: (S, A, L) = (S::COPY, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL);
const COPY_SRC: (S, A, L) = (S::COPY, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL);
const SAMPLED: (S, A, L) = (
    S::FRAGMENT_SHADER,
    A::SHADER_SAMPLED_READ,
    L::SHADER_READ_ONLY_OPTIMAL,
);
const ATTACHMENT: (S, A, L) = (
    S::COLOR_ATTACHMENT_OUTPUT,
    A::COLOR_ATTACHMENT_WRITE,
    L::COLOR_ATTACHMENT_OPTIMAL,
);

/// One image layout transition with the two halves of its dependency ("Image Memory Barriers").
fn barrier(
    image: vk::Image,
    layers: u32,
    src: (S, A, L),
    dst: (S, A, L),
) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .src_stage_mask(src.0)
        .src_access_mask(src.1)
        .old_layout(src.2)
        .dst_stage_mask(dst.0)
        .dst_access_mask(dst.1)
        .new_layout(dst.2)
        .image(image)
        .subresource_range(colour_range(layers))
}

/// Records image barriers ("Pipeline Barriers").
unsafe fn image_barriers(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    images: &[vk::ImageMemoryBarrier2],
) {
    let dependency = vk::DependencyInfo::default().image_memory_barriers(images);
    device.cmd_pipeline_barrier2(cmd, &dependency);
}

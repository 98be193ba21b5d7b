//! True reflective bump mapping in one file of raw ash, top to bottom: instance, device, the
//! normal map and cube upload, the pipeline, one draw, the read-back, a PNG. No reflectbump
//! library code: read this first, then docs/walkthrough.md for how the library grows it.
//!
//!     cargo run --release --example hello_reflect -- [INPUT_DIR] [OUT.png]
//!
//! Without INPUT_DIR it makes its own scene: a screen-filling quad with a rippled normal map
//! reflecting a cube whose faces are six colours. With one, it reads the raw inputs the tests
//! write from the library's `quad` scene (meta.txt, vertices.bin, indices.bin, normal.rgba,
//! cube.rgba) and must draw the library's picture.
//!
//! The program is NV_texture_shader's "basic shader configuration": stage 0 TEXTURE_2D fetches
//! the normal map, stages 1 and 2 DOT_PRODUCT and stage 3 DOT_PRODUCT_REFLECT_CUBE_MAP take the
//! three texel-matrix rows (s, t, r) and the eye vector (q1, q2, q3) from the vertices.

use std::ffi::CStr;

use ash::vk;
// Short names for the three halves of every barrier scope: stage, access, layout.
use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};

const WIDTH_DEFAULT: u32 = 256;
const COLOUR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
const SAMPLER: vk::DescriptorType = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
/// Floats per vertex: clip position, then (s, t, r, q) of the four stages.
const VERTEX_FLOATS: usize = 20;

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
    // Stage 0, TEXTURE_2D with EXPAND_NORMAL_NV: 2c - 1 (NV_texture_shader 3.8.13.1.14).
    vec3 n = 2.0 * texture(normal_map, tc0.xy).rgb - 1.0;
    // Stages 1..3, DOT_PRODUCT: N' = (row 1 . n, row 2 . n, row 3 . n); E = (q1, q2, q3).
    vec3 np = vec3(dot(tc1.xyz, n), dot(tc2.xyz, n), dot(tc3.xyz, n));
    vec3 e = vec3(tc1.w, tc2.w, tc3.w);
    // DOT_PRODUCT_REFLECT_CUBE_MAP_NV (3.8.13.1.18): R = 2 (N'.E)/(N'.N') N' - E, unnormalized.
    float k = 2.0 * dot(np, e) / dot(np, np);
    colour = texture(env_cube, k * np - e);
}
"#;

/// What is drawn: the vertices, the normal map (RGBA8, 2c - 1 encoded) and six cube faces.
struct Scene {
    width: u32,
    height: u32,
    vertices: Vec<f32>,
    indices: Vec<u32>,
    normal_size: (u32, u32),
    normal: Vec<u8>,
    cube_size: u32,
    cube: Vec<u8>,
}

/// A quad over the whole screen in object space = eye space = cube space, the eye at z = +2:
/// rows of the texel matrix are the identity (a tangent frame equal to the axes), E = eye - p.
fn own_scene() -> Scene {
    let (w, h) = (WIDTH_DEFAULT, WIDTH_DEFAULT);
    let corners = [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let mut vertices = Vec::new();
    for (x, y) in corners {
        let (s, t) = ((x + 1.0) / 2.0, (1.0 - y) / 2.0);
        let e = [-x, y, 2.0]; // from the point (x, -y, 0) on the quad to the eye (0, 0, 2)
        vertices.extend_from_slice(&[x, y, 0.5, 1.0, s, t, 0.0, 1.0]);
        vertices.extend_from_slice(&[1.0, 0.0, 0.0, e[0], 0.0, -1.0, 0.0, e[1]]);
        vertices.extend_from_slice(&[0.0, 0.0, 1.0, e[2]]);
    }
    let n = 64u32;
    let mut normal = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let (u, v) = (x as f32 / n as f32, y as f32 / n as f32);
            let (dx, dy) = (0.4 * (u * 12.0).sin(), 0.4 * (v * 12.0).cos());
            let len = (dx * dx + dy * dy + 1.0).sqrt();
            let enc = |c: f32| ((c / len + 1.0) * 127.5).round() as u8;
            normal.extend_from_slice(&[enc(dx), enc(dy), enc(1.0), 255]);
        }
    }
    let size = 16u32;
    let colours = [
        [230, 60, 60],
        [60, 200, 200],
        [60, 200, 60],
        [200, 60, 200],
        [60, 60, 230],
        [220, 220, 60],
    ];
    let cube = colours
        .iter()
        .flat_map(|c| (0..size * size).flat_map(move |_| [c[0], c[1], c[2], 255]))
        .collect();
    Scene {
        width: w,
        height: h,
        vertices,
        indices: vec![0, 1, 2, 0, 2, 3],
        normal_size: (n, n),
        normal,
        cube_size: size,
        cube,
    }
}

/// The raw inputs the tests write from the library's scene (see tests/hello_reflect.rs).
fn read_scene(dir: &std::path::Path) -> std::io::Result<Scene> {
    let meta = std::fs::read_to_string(dir.join("meta.txt"))?;
    let m: Vec<u32> = meta
        .split_whitespace()
        .filter_map(|v| v.parse().ok())
        .collect();
    let words = |name: &str| -> std::io::Result<Vec<[u8; 4]>> {
        Ok(std::fs::read(dir.join(name))?
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect())
    };
    Ok(Scene {
        width: m[0],
        height: m[1],
        vertices: words("vertices.bin")?
            .into_iter()
            .map(f32::from_le_bytes)
            .collect(),
        indices: words("indices.bin")?
            .into_iter()
            .map(u32::from_le_bytes)
            .collect(),
        normal_size: (m[2], m[3]),
        normal: std::fs::read(dir.join("normal.rgba"))?,
        cube_size: m[4],
        cube: std::fs::read(dir.join("cube.rgba"))?,
    })
}

/// GLSL to SPIR-V words with shaderc, as build.rs does for the library.
fn spirv(source: &str, kind: shaderc::ShaderKind, name: &str) -> Vec<u32> {
    let compiler = shaderc::Compiler::new().expect("shaderc");
    let mut options = shaderc::CompileOptions::new().expect("shaderc options");
    options.set_target_env(
        shaderc::TargetEnv::Vulkan,
        shaderc::EnvVersion::Vulkan1_3 as u32,
    );
    options.set_optimization_level(shaderc::OptimizationLevel::Performance);
    let artifact = compiler.compile_into_spirv(source, kind, name, "main", Some(&options));
    artifact
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .as_binary()
        .to_vec()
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
        .expect("a memory type with the needed properties")
}

/// Everything later steps need from the device.
struct Gpu {
    device: ash::Device,
    memory: vk::PhysicalDeviceMemoryProperties,
}

impl Gpu {
    /// A buffer in host-visible, coherent memory ("Memory Allocation"): the CPU writes or
    /// reads it through a persistent map, and HOST_COHERENT needs no flush or invalidate.
    unsafe fn buffer(
        &self,
        size: u64,
        usage: vk::BufferUsageFlags,
    ) -> (vk::Buffer, vk::DeviceMemory, *mut u8) {
        let d = &self.device;
        let buffer = d
            .create_buffer(
                &vk::BufferCreateInfo::default().size(size).usage(usage),
                None,
            )
            .unwrap();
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
        (buffer, memory, ptr.cast())
    }

    /// A host-visible buffer holding a copy of `bytes`.
    unsafe fn buffer_with(
        &self,
        bytes: &[u8],
        usage: vk::BufferUsageFlags,
    ) -> (vk::Buffer, vk::DeviceMemory) {
        let (buffer, memory, ptr) = self.buffer(bytes.len() as u64, usage);
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), ptr, bytes.len());
        (buffer, memory)
    }

    /// A 2D image (or a cube: 6 layers, CUBE_COMPATIBLE) in device-local memory, and a view.
    unsafe fn image(
        &self,
        format: vk::Format,
        size: (u32, u32),
        cube: bool,
        usage: vk::ImageUsageFlags,
    ) -> (vk::Image, vk::DeviceMemory, vk::ImageView) {
        let d = &self.device;
        let layers = if cube { 6 } else { 1 };
        let info = vk::ImageCreateInfo::default()
            .flags(if cube {
                vk::ImageCreateFlags::CUBE_COMPATIBLE
            } else {
                vk::ImageCreateFlags::empty()
            })
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width: size.0,
                height: size.1,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(layers)
            .samples(vk::SampleCountFlags::TYPE_1)
            .usage(usage);
        let image = d.create_image(&info, None).unwrap();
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
        let range = colour_range(layers);
        let view_info = vk::ImageViewCreateInfo::default()
            .image(image)
            .view_type(view_type)
            .format(format)
            .subresource_range(range);
        (
            image,
            memory,
            d.create_image_view(&view_info, None).unwrap(),
        )
    }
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

fn main() {
    let mut args = std::env::args().skip(1);
    let first = args.next();
    let (scene, out) = match first.as_deref() {
        Some(p) if std::path::Path::new(p).is_dir() => (
            read_scene(p.as_ref()).expect("read the scene inputs"),
            args.next(),
        ),
        other => (own_scene(), other.map(str::to_string)),
    };
    let out = out.unwrap_or_else(|| "out/hello_reflect.png".into());
    // SAFETY: every Vulkan call below gets valid create infos that outlive it, objects of the
    // device they were made on, and command buffers recorded before they are submitted; the
    // one submission is waited for before anything is read or destroyed.
    let rgba = unsafe { draw(&scene) };
    if let Some(dir) = std::path::Path::new(&out)
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
    {
        std::fs::create_dir_all(dir).expect("create the output folder");
    }
    image::save_buffer(
        &out,
        &rgba,
        scene.width,
        scene.height,
        image::ExtendedColorType::Rgba8,
    )
    .expect("write the PNG");
    println!("{out}");
}

/// The whole Vulkan part; returns the frame as RGBA8.
unsafe fn draw(scene: &Scene) -> Vec<u8> {
    // 1. Instance ("Initialization"): the loader is found at run time, so the same binary runs
    //    on lavapipe and on any installed driver. Vulkan 1.3 for dynamic rendering and sync2.
    let entry = ash::Entry::load().expect("a Vulkan loader (apt-get install libvulkan1)");
    let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_3);
    let instance = entry
        .create_instance(
            &vk::InstanceCreateInfo::default().application_info(&app),
            None,
        )
        .unwrap();

    // 2. Physical device and queue family ("Devices and Queues"): the first device with a
    //    graphics queue; a graphics queue also does transfers.
    let (pd, family) = instance
        .enumerate_physical_devices()
        .unwrap()
        .into_iter()
        .find_map(|pd| {
            let families = instance.get_physical_device_queue_family_properties(pd);
            let f = families
                .iter()
                .position(|q| q.queue_flags.contains(vk::QueueFlags::GRAPHICS))?;
            Some((pd, f as u32))
        })
        .expect("a device with a graphics queue");
    let name = instance.get_physical_device_properties(pd);
    println!("device: {:?}", CStr::from_ptr(name.device_name.as_ptr()));

    // 3. Logical device ("Devices"): only the 1.3 features used, dynamic rendering (no render
    //    pass objects) and synchronization2 (barriers with stage and access in one place).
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
    let gpu = Gpu {
        memory: instance.get_physical_device_memory_properties(pd),
        device: device.clone(),
    };

    // 4. Resources ("Resource Creation"): the two stage textures, the colour target, a staging
    //    buffer holding the texels, the vertex and index buffers and the read-back buffer.
    let sampled = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
    let (normal_img, normal_mem, normal_view) =
        gpu.image(COLOUR_FORMAT, scene.normal_size, false, sampled);
    let cube_size = (scene.cube_size, scene.cube_size);
    let (cube_img, cube_mem, cube_view) = gpu.image(COLOUR_FORMAT, cube_size, true, sampled);
    let target_usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
    let (target, target_mem, target_view) = gpu.image(
        COLOUR_FORMAT,
        (scene.width, scene.height),
        false,
        target_usage,
    );
    let texels = [scene.normal.as_slice(), scene.cube.as_slice()].concat();
    let (staging, staging_mem) = gpu.buffer_with(&texels, vk::BufferUsageFlags::TRANSFER_SRC);
    let vertex_bytes = bytemuck::cast_slice(&scene.vertices);
    let (vbuf, vmem) = gpu.buffer_with(vertex_bytes, vk::BufferUsageFlags::VERTEX_BUFFER);
    let index_bytes = bytemuck::cast_slice(&scene.indices);
    let (ibuf, imem) = gpu.buffer_with(index_bytes, vk::BufferUsageFlags::INDEX_BUFFER);
    let frame_bytes = u64::from(scene.width * scene.height * 4);
    let (readback, readback_mem, readback_ptr) =
        gpu.buffer(frame_bytes, vk::BufferUsageFlags::TRANSFER_DST);

    // 5. Samplers ("Samplers"): LINEAR, one mip level. The normal map repeats; the cube
    //    ignores its address mode (cube lookups are seamless), CLAMP_TO_EDGE as the library.
    let sampler = |mode| {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::LINEAR)
            .address_mode_u(mode)
            .address_mode_v(mode)
            .address_mode_w(mode)
            .max_lod(0.0);
        device.create_sampler(&info, None).unwrap()
    };
    let samplers = [
        sampler(vk::SamplerAddressMode::REPEAT),
        sampler(vk::SamplerAddressMode::CLAMP_TO_EDGE),
    ];

    // 6. Descriptors ("Resource Descriptors"): binding 0 the normal map, 1 the cube, both
    //    combined image samplers read by the fragment stage; one pool, one set.
    let bindings: Vec<_> = (0..2)
        .map(|b| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(b)
                .descriptor_type(SAMPLER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::FRAGMENT)
        })
        .collect();
    let set_layout = device
        .create_descriptor_set_layout(
            &vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings),
            None,
        )
        .unwrap();
    let sizes = [vk::DescriptorPoolSize::default()
        .ty(SAMPLER)
        .descriptor_count(2)];
    let pool = device
        .create_descriptor_pool(
            &vk::DescriptorPoolCreateInfo::default()
                .max_sets(1)
                .pool_sizes(&sizes),
            None,
        )
        .unwrap();
    let layouts = [set_layout];
    let set = device
        .allocate_descriptor_sets(
            &vk::DescriptorSetAllocateInfo::default()
                .descriptor_pool(pool)
                .set_layouts(&layouts),
        )
        .unwrap()[0];
    let image_infos =
        [(normal_view, samplers[0]), (cube_view, samplers[1])].map(|(view, sampler)| {
            [vk::DescriptorImageInfo::default()
                .sampler(sampler)
                .image_view(view)
                .image_layout(L::SHADER_READ_ONLY_OPTIMAL)]
        });
    let writes: Vec<_> = image_infos
        .iter()
        .enumerate()
        .map(|(b, info)| {
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(b as u32)
                .descriptor_type(SAMPLER)
                .image_info(info)
        })
        .collect();
    device.update_descriptor_sets(&writes, &[]);

    // 7. Pipeline ("Graphics Pipelines"): the two programs, 80-byte vertices with five vec4
    //    attributes, triangle lists, dynamic viewport and scissor, no depth (one quad), and
    //    dynamic rendering into one RGBA8 attachment ("Dynamic Rendering").
    let module = |source, kind, name| {
        let code = spirv(source, kind, name);
        let info = vk::ShaderModuleCreateInfo::default().code(&code);
        device.create_shader_module(&info, None).unwrap()
    };
    let vert = module(VERTEX_GLSL, shaderc::ShaderKind::Vertex, "hello.vert");
    let frag = module(FRAGMENT_GLSL, shaderc::ShaderKind::Fragment, "hello.frag");
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vert)
            .name(c"main"),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(frag)
            .name(c"main"),
    ];
    let vbinding =
        [vk::VertexInputBindingDescription::default().stride((VERTEX_FLOATS * 4) as u32)];
    let attributes: Vec<_> = (0..5)
        .map(|l| {
            vk::VertexInputAttributeDescription::default()
                .location(l)
                .format(vk::Format::R32G32B32A32_SFLOAT)
                .offset(16 * l)
        })
        .collect();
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
    let pipeline_layout = device
        .create_pipeline_layout(
            &vk::PipelineLayoutCreateInfo::default().set_layouts(&layouts),
            None,
        )
        .unwrap();
    let info = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(pipeline_layout)
        .push_next(&mut rendering);
    let pipeline = device
        .create_graphics_pipelines(vk::PipelineCache::null(), &[info], None)
        .map_err(|(_, e)| e)
        .unwrap()[0];
    device.destroy_shader_module(vert, None);
    device.destroy_shader_module(frag, None);

    // 8. One command buffer for everything ("Command Buffers").
    let cmd_pool = device
        .create_command_pool(
            &vk::CommandPoolCreateInfo::default().queue_family_index(family),
            None,
        )
        .unwrap();
    let alloc = vk::CommandBufferAllocateInfo::default()
        .command_pool(cmd_pool)
        .command_buffer_count(1);
    let cmd = device.allocate_command_buffers(&alloc).unwrap()[0];
    device
        .begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default())
        .unwrap();
    let none = (S::NONE, A::NONE, L::UNDEFINED);
    let copy_dst = (S::COPY, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL);
    let sampled_read = (
        S::FRAGMENT_SHADER,
        A::SHADER_SAMPLED_READ,
        L::SHADER_READ_ONLY_OPTIMAL,
    );
    let attachment = (
        S::COLOR_ATTACHMENT_OUTPUT,
        A::COLOR_ATTACHMENT_WRITE,
        L::COLOR_ATTACHMENT_OPTIMAL,
    );
    let copy_src = (S::COPY, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL);
    let pipeline_barrier = |images: &[vk::ImageMemoryBarrier2]| {
        device.cmd_pipeline_barrier2(
            cmd,
            &vk::DependencyInfo::default().image_memory_barriers(images),
        );
    };

    // 9. Upload ("Copy Commands"): old contents discarded (UNDEFINED), copy, then copy writes
    //    before fragment-shader reads. The cube's six layers are +X -X +Y -Y +Z -Z.
    pipeline_barrier(&[
        barrier(normal_img, 1, none, copy_dst),
        barrier(cube_img, 6, none, copy_dst),
    ]);
    let normal_bytes = scene.normal.len() as u64;
    device.cmd_copy_buffer_to_image(
        cmd,
        staging,
        normal_img,
        L::TRANSFER_DST_OPTIMAL,
        &[region(0, 0, scene.normal_size)],
    );
    let face_bytes = u64::from(scene.cube_size * scene.cube_size * 4);
    let faces: Vec<_> = (0..6)
        .map(|f| region(normal_bytes + u64::from(f) * face_bytes, f, cube_size))
        .collect();
    device.cmd_copy_buffer_to_image(cmd, staging, cube_img, L::TRANSFER_DST_OPTIMAL, &faces);
    pipeline_barrier(&[
        barrier(normal_img, 1, copy_dst, sampled_read),
        barrier(cube_img, 6, copy_dst, sampled_read),
        barrier(target, 1, none, attachment),
    ]);

    // 10. The draw ("Drawing Commands"): clear to the library's grey, then the mesh.
    let clear = vk::ClearValue {
        color: vk::ClearColorValue {
            float32: [0.25, 0.25, 0.25, 1.0],
        },
    };
    let colour = [vk::RenderingAttachmentInfo::default()
        .image_view(target_view)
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
    device.cmd_begin_rendering(
        cmd,
        &vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&colour),
    );
    device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
    let vp = vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: scene.width as f32,
        height: scene.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    device.cmd_set_viewport(cmd, 0, &[vp]);
    device.cmd_set_scissor(cmd, 0, &[area]);
    device.cmd_bind_descriptor_sets(
        cmd,
        vk::PipelineBindPoint::GRAPHICS,
        pipeline_layout,
        0,
        &[set],
        &[],
    );
    device.cmd_bind_vertex_buffers(cmd, 0, &[vbuf], &[0]);
    device.cmd_bind_index_buffer(cmd, ibuf, 0, vk::IndexType::UINT32);
    device.cmd_draw_indexed(cmd, scene.indices.len() as u32, 1, 0, 0, 0);
    device.cmd_end_rendering(cmd);

    // 11. Read-back: attachment writes before the copy, the copy before host reads
    //     ("Host Write Ordering Guarantees" and the HOST access scope).
    pipeline_barrier(&[barrier(target, 1, attachment, copy_src)]);
    let whole = region(0, 0, (scene.width, scene.height));
    device.cmd_copy_image_to_buffer(cmd, target, L::TRANSFER_SRC_OPTIMAL, readback, &[whole]);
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

    // 12. Submit and wait ("Queue Submission", "Fences"): nothing is read or destroyed before
    //     the fence says the GPU is done.
    let fence = device
        .create_fence(&vk::FenceCreateInfo::default(), None)
        .unwrap();
    let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
    device
        .queue_submit2(
            queue,
            &[vk::SubmitInfo2::default().command_buffer_infos(&cmds)],
            fence,
        )
        .unwrap();
    device.wait_for_fences(&[fence], true, u64::MAX).unwrap();
    let rgba = std::slice::from_raw_parts(readback_ptr, frame_bytes as usize).to_vec();

    // 13. Tear down in reverse creation order ("Object Lifetime").
    device.destroy_fence(fence, None);
    device.destroy_command_pool(cmd_pool, None);
    device.destroy_pipeline(pipeline, None);
    device.destroy_pipeline_layout(pipeline_layout, None);
    device.destroy_descriptor_pool(pool, None);
    device.destroy_descriptor_set_layout(set_layout, None);
    for s in samplers {
        device.destroy_sampler(s, None);
    }
    for (b, m) in [
        (readback, readback_mem),
        (ibuf, imem),
        (vbuf, vmem),
        (staging, staging_mem),
    ] {
        device.destroy_buffer(b, None);
        device.free_memory(m, None);
    }
    for (i, m, v) in [
        (target, target_mem, target_view),
        (cube_img, cube_mem, cube_view),
        (normal_img, normal_mem, normal_view),
    ] {
        device.destroy_image_view(v, None);
        device.destroy_image(i, None);
        device.free_memory(m, None);
    }
    device.destroy_device(None);
    instance.destroy_instance(None);
    rgba
}

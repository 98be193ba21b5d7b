//! Buffers and images through gpu-allocator, staging uploads, samplers. Each object is a
//! non-Copy struct with a consuming `destroy(self, ctx)`, so its whole life reads in one place.

use anyhow::{ensure, Context as _, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;

use super::context::Context;
use super::sync::{image_barrier, pipeline_barrier};

pub struct Buffer {
    pub buffer: vk::Buffer,
    pub size: u64,
    allocation: Allocation,
}

/// Returns an allocation to gpu-allocator. A failed free only means the allocator already lost
/// track of it; its leak report (`Context::live_allocations`) shows that.
fn free(ctx: &Context, allocation: Allocation) {
    let _ = ctx
        .allocator
        .lock()
        .expect("allocator lock")
        .free(allocation);
}

impl Buffer {
    pub fn new(
        ctx: &Context,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Self> {
        let device = &ctx.device;
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        crate::vk::inject::step("buffer")?;
        // SAFETY: the create info and what it points to outlive the call; the parent is alive.
        let buffer = unsafe { device.create_buffer(&info, None) }
            .with_context(|| format!("vkCreateBuffer {name}"))?;
        // From here each failed step destroys what the steps before it made.
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        let destroy_buffer = || unsafe { device.destroy_buffer(buffer, None) };
        let requirements = unsafe { device.get_buffer_memory_requirements(buffer) };
        let allocated = ctx
            .allocator
            .lock()
            .expect("allocator lock")
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear: true,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .with_context(|| format!("allocate {size} bytes for {name}"));
        let allocation = allocated.inspect_err(|_| destroy_buffer())?;
        let bound =
            // SAFETY: `buffer` was made from this device and is not bound yet; gpu-allocator gave
            // memory of a type its requirements allow, at an offset aligned as they ask.
            unsafe { device.bind_buffer_memory(buffer, allocation.memory(), allocation.offset()) };
        if let Err(e) = bound {
            free(ctx, allocation);
            destroy_buffer();
            return Err(e).with_context(|| format!("vkBindBufferMemory {name}"));
        }
        Ok(Self {
            buffer,
            size,
            allocation,
        })
    }

    /// A host-visible buffer filled with `bytes`.
    pub fn with_data(
        ctx: &Context,
        name: &str,
        bytes: &[u8],
        usage: vk::BufferUsageFlags,
    ) -> Result<Self> {
        let mut buffer = Self::new(
            ctx,
            name,
            bytes.len() as u64,
            usage,
            MemoryLocation::CpuToGpu,
        )?;
        match buffer.mapped_mut() {
            Ok(mapped) => mapped[..bytes.len()].copy_from_slice(bytes),
            Err(e) => {
                buffer.destroy(ctx);
                return Err(e);
            }
        }
        Ok(buffer)
    }

    /// The mapped bytes; gpu-allocator maps host-visible memory persistently and picks
    /// HOST_COHERENT memory for CpuToGpu and GpuToCpu, so no flush or invalidate is needed.
    pub fn mapped(&self) -> Result<&[u8]> {
        self.allocation
            .mapped_slice()
            .context("buffer memory is not host-visible")
    }

    pub fn mapped_mut(&mut self) -> Result<&mut [u8]> {
        self.allocation
            .mapped_slice_mut()
            .context("buffer memory is not host-visible")
    }

    pub fn destroy(self, ctx: &Context) {
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        unsafe { ctx.device.destroy_buffer(self.buffer, None) };
        free(ctx, self.allocation);
    }
}

/// A 2D image or a cube (6 layers) with one mip level and a view over all its layers.
pub struct Image {
    pub image: vk::Image,
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub layers: u32,
    pub aspect: vk::ImageAspectFlags,
    allocation: Allocation,
}

impl Image {
    pub fn new(
        ctx: &Context,
        name: &str,
        format: vk::Format,
        extent: vk::Extent2D,
        cube: bool,
        usage: vk::ImageUsageFlags,
    ) -> Result<Self> {
        Self::with_levels(ctx, name, format, extent, cube, 1, usage)
    }

    /// `new` with `levels` mip levels, each max(1, side >> k) ("Image Mip Level Sizing").
    pub fn with_levels(
        ctx: &Context,
        name: &str,
        format: vk::Format,
        extent: vk::Extent2D,
        cube: bool,
        levels: u32,
        usage: vk::ImageUsageFlags,
    ) -> Result<Self> {
        let device = &ctx.device;
        let layers = if cube { 6 } else { 1 };
        let aspect = if format == vk::Format::D32_SFLOAT {
            vk::ImageAspectFlags::DEPTH
        } else {
            vk::ImageAspectFlags::COLOR
        };
        let info = image_info(format, extent, layers, usage).mip_levels(levels);
        crate::vk::inject::step("image")?;
        // SAFETY: the create info and what it points to outlive the call; the parent is alive.
        let image = unsafe { device.create_image(&info, None) }
            .with_context(|| format!("vkCreateImage {name} {format:?} {extent:?}"))?;
        // From here each failed step destroys what the steps before it made.
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        let destroy_image = || unsafe { device.destroy_image(image, None) };
        // SAFETY: `image` is alive and made from this device.
        let requirements = unsafe { device.get_image_memory_requirements(image) };
        let allocated = ctx
            .allocator
            .lock()
            .expect("allocator lock")
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location: MemoryLocation::GpuOnly,
                linear: false,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .with_context(|| format!("allocate memory for image {name}"));
        let allocation = allocated.inspect_err(|_| destroy_image())?;
        let bound =
            // SAFETY: `image` was made from this device and is not bound yet; gpu-allocator gave
            // memory of a type its requirements allow, at an offset aligned as they ask.
            unsafe { device.bind_image_memory(image, allocation.memory(), allocation.offset()) };
        if let Err(e) = bound {
            free(ctx, allocation);
            destroy_image();
            return Err(e).with_context(|| format!("vkBindImageMemory {name}"));
        }
        let view_info = view_info(image, format, layers, aspect);
        let view = match crate::vk::inject::step("image-view")
            // SAFETY: the create info and what it points to outlive the call; the parent is alive.
            .and_then(|()| Ok(unsafe { device.create_image_view(&view_info, None) }?))
        {
            Ok(view) => view,
            Err(e) => {
                free(ctx, allocation);
                destroy_image();
                return Err(e.context(format!("vkCreateImageView {name}")));
            }
        };
        Ok(Self {
            image,
            view,
            format,
            extent,
            layers,
            aspect,
            allocation,
        })
    }

    /// A sampled image filled from `levels` (level 0 first; per level one tightly packed byte
    /// slice per array layer, in Vulkan layer order), left in SHADER_READ_ONLY_OPTIMAL.
    pub fn sampled_with_data(
        ctx: &Context,
        name: &str,
        format: vk::Format,
        extent: vk::Extent2D,
        levels: &[Vec<&[u8]>],
    ) -> Result<Self> {
        ensure!(
            !levels.is_empty(),
            "{name}: an image has at least one level"
        );
        let layer_count = levels[0].len();
        let cube = layer_count == 6;
        ensure!(
            cube || layer_count == 1,
            "{name}: an image has 1 layer or 6 (a cube)"
        );
        ensure!(
            levels.iter().all(|l| l.len() == layer_count),
            "{name}: levels differ in their number of layers"
        );
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        let image = Self::with_levels(ctx, name, format, extent, cube, levels.len() as u32, usage)?;
        // Level by level, each level's layers in order (`level_regions`' offsets); copied a
        // slice at a time (a byte-wise collect was 4 % of a conformance case, perf).
        let bytes: Vec<u8> = levels.concat().concat();
        let staging = match Buffer::with_data(
            ctx,
            &format!("{name} staging"),
            &bytes,
            vk::BufferUsageFlags::TRANSFER_SRC,
        ) {
            Ok(b) => b,
            Err(e) => {
                image.destroy(ctx);
                return Err(e);
            }
        };
        let regions = level_regions(levels, extent);
        let submitted =
            ctx.one_time_submit(|cmd| image.record_upload(ctx, cmd, &staging, &regions));
        staging.destroy(ctx);
        match submitted {
            Ok(()) => Ok(image),
            Err(e) => {
                image.destroy(ctx);
                Err(e.context(format!("upload {name}")))
            }
        }
    }

    /// Records the copy of `staging` into every layer, between the two layout transitions
    /// (Vulkan "Copying Data Between Buffers and Images").
    fn record_upload(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        staging: &Buffer,
        regions: &[vk::BufferImageCopy],
    ) {
        let device = &ctx.device;
        // Nothing to wait for: the old contents are discarded (UNDEFINED).
        let to_dst = image_barrier(
            self.image,
            self.aspect,
            self.layers,
            (
                vk::PipelineStageFlags2::NONE,
                vk::AccessFlags2::NONE,
                vk::ImageLayout::UNDEFINED,
            ),
            (
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            ),
        );
        pipeline_barrier(device, cmd, &[], &[to_dst]);
        // SAFETY: `cmd` is recording, and every handle it names outlives the submission.
        unsafe {
            device.cmd_copy_buffer_to_image(
                cmd,
                staging.buffer,
                self.image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                regions,
            )
        };
        // Copy writes -> fragment-shader sampled reads (read-after-write).
        let to_read = image_barrier(
            self.image,
            self.aspect,
            self.layers,
            (
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            ),
            (
                vk::PipelineStageFlags2::FRAGMENT_SHADER,
                vk::AccessFlags2::SHADER_SAMPLED_READ,
                vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            ),
        );
        pipeline_barrier(device, cmd, &[], &[to_read]);
    }

    pub fn destroy(self, ctx: &Context) {
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        unsafe {
            ctx.device.destroy_image_view(self.view, None);
            ctx.device.destroy_image(self.image, None);
        }
        free(ctx, self.allocation);
    }
}

pub use model::texture::{Address, Border};

/// A sampler for `levels` mip levels: `filter` within a level and `mip` between levels. One
/// level, or min == mag filter, makes the LOD unable to change what is read except through
/// the level it picks, which is what the model bounds (`model::lod`).
pub fn create_sampler(
    ctx: &Context,
    filter: vk::Filter,
    mip: vk::SamplerMipmapMode,
    levels: u32,
    address: Address,
    border: Border,
) -> Result<vk::Sampler> {
    let mode = match address {
        Address::Repeat => vk::SamplerAddressMode::REPEAT,
        Address::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        Address::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
        Address::ClampToBorder => vk::SamplerAddressMode::CLAMP_TO_BORDER,
    };
    let border = match border {
        Border::TransparentBlack => vk::BorderColor::FLOAT_TRANSPARENT_BLACK,
        Border::OpaqueBlack => vk::BorderColor::FLOAT_OPAQUE_BLACK,
        Border::OpaqueWhite => vk::BorderColor::FLOAT_OPAQUE_WHITE,
    };
    // maxLod = q, the last level: "Image Level(s) Selection" clamps d' to [0, q] anyway. One
    // level read with NEAREST between levels is GL's non-mipmapped filter, which the spec's note
    // in "Samplers" emulates with maxLod 0.25 (minLod 0).
    let max_lod = if levels <= 1 && mip == vk::SamplerMipmapMode::NEAREST {
        0.25
    } else {
        levels.saturating_sub(1) as f32
    };
    let info = vk::SamplerCreateInfo::default()
        .mag_filter(filter)
        .min_filter(filter)
        .mipmap_mode(mip)
        .address_mode_u(mode)
        .address_mode_v(mode)
        .address_mode_w(mode)
        .border_color(border)
        .max_lod(max_lod);
    // SAFETY: the create info and what it points to outlive the call; the parent is alive.
    unsafe { ctx.device.create_sampler(&info, None) }.context("vkCreateSampler")
}

/// One copy region per level and layer, packed one after another in that order, each level
/// max(1, side >> k) a side.
fn level_regions(levels: &[Vec<&[u8]>], extent: vk::Extent2D) -> Vec<vk::BufferImageCopy> {
    let mut offset = 0;
    let mut regions = Vec::new();
    for (level, layers) in levels.iter().enumerate() {
        let size = |side: u32| (side >> level).max(1);
        let level_extent = vk::Extent2D {
            width: size(extent.width),
            height: size(extent.height),
        };
        for (layer, bytes) in layers.iter().enumerate() {
            regions.push(
                layer_copy(offset, layer as u32, level_extent)
                    .image_subresource(subresource(layer as u32, level as u32)),
            );
            offset += bytes.len() as u64;
        }
    }
    regions
}

fn subresource(layer: u32, level: u32) -> vk::ImageSubresourceLayers {
    vk::ImageSubresourceLayers::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .mip_level(level)
        .base_array_layer(layer)
        .layer_count(1)
}

/// A tightly packed copy between `offset` in a buffer and colour layer `layer` of an image,
/// the whole `extent` ("Copying Data Between Buffers and Images").
pub fn layer_copy(offset: u64, layer: u32, extent: vk::Extent2D) -> vk::BufferImageCopy {
    vk::BufferImageCopy::default()
        .buffer_offset(offset)
        .image_subresource(
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .base_array_layer(layer)
                .layer_count(1),
        )
        .image_extent(vk::Extent3D {
            width: extent.width,
            height: extent.height,
            depth: 1,
        })
}

/// A 2D image of one mip level (`mip_levels` sets more), or a cube (six layers, CUBE_COMPATIBLE), in optimal tiling,
/// starting UNDEFINED.
fn image_info(
    format: vk::Format,
    extent: vk::Extent2D,
    layers: u32,
    usage: vk::ImageUsageFlags,
) -> vk::ImageCreateInfo<'static> {
    let flags = if layers == 6 {
        vk::ImageCreateFlags::CUBE_COMPATIBLE
    } else {
        vk::ImageCreateFlags::empty()
    };
    vk::ImageCreateInfo::default()
        .flags(flags)
        .image_type(vk::ImageType::TYPE_2D)
        .format(format)
        .extent(vk::Extent3D {
            width: extent.width,
            height: extent.height,
            depth: 1,
        })
        .mip_levels(1)
        .array_layers(layers)
        .samples(vk::SampleCountFlags::TYPE_1)
        .tiling(vk::ImageTiling::OPTIMAL)
        .usage(usage)
        .sharing_mode(vk::SharingMode::EXCLUSIVE)
        .initial_layout(vk::ImageLayout::UNDEFINED)
}

/// The view over every layer and level: CUBE for six layers, TYPE_2D for one.
fn view_info(
    image: vk::Image,
    format: vk::Format,
    layers: u32,
    aspect: vk::ImageAspectFlags,
) -> vk::ImageViewCreateInfo<'static> {
    let view_type = if layers == 6 {
        vk::ImageViewType::CUBE
    } else {
        vk::ImageViewType::TYPE_2D
    };
    vk::ImageViewCreateInfo::default()
        .image(image)
        .view_type(view_type)
        .format(format)
        .subresource_range(
            vk::ImageSubresourceRange::default()
                .aspect_mask(aspect)
                .level_count(vk::REMAINING_MIP_LEVELS)
                .layer_count(layers),
        )
}

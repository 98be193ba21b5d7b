//! The window's surface and swapchain (Vulkan "WSI Swapchain"): created for the window's size,
//! recreated on resize or OUT_OF_DATE, destroyed with the viewer.

use anyhow::{bail, Context as _, Result};
use ash::vk;

use super::context::Context;

/// The present modes the viewer offers: FIFO (every surface has it), MAILBOX, IMMEDIATE
/// (Vulkan "WSI Swapchain", VkPresentModeKHR).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PresentMode {
    Fifo,
    Mailbox,
    Immediate,
}

model::named!(PresentMode, "present mode", "present modes", {
    Fifo => "fifo",
    Mailbox => "mailbox",
    Immediate => "immediate",
});

impl PresentMode {
    pub fn vk(self) -> vk::PresentModeKHR {
        match self {
            PresentMode::Fifo => vk::PresentModeKHR::FIFO,
            PresentMode::Mailbox => vk::PresentModeKHR::MAILBOX,
            PresentMode::Immediate => vk::PresentModeKHR::IMMEDIATE,
        }
    }
}

pub struct Swapchain {
    pub loader: ash::khr::swapchain::Device,
    pub swapchain: vk::SwapchainKHR,
    pub images: Vec<vk::Image>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
}

impl Swapchain {
    /// A swapchain for `surface` at `size` (the surface's current extent wins where it has
    /// one), with `present_mode` if the surface offers it; `old` is retired into the new one.
    pub fn new(
        ctx: &Context,
        surface_loader: &ash::khr::surface::Instance,
        surface: vk::SurfaceKHR,
        size: (u32, u32),
        present_mode: vk::PresentModeKHR,
        old: vk::SwapchainKHR,
    ) -> Result<Self> {
        let pd = ctx.physical_device;
        // SAFETY: a query of live handles; ash sizes the output.
        let supported = unsafe {
            surface_loader.get_physical_device_surface_support(pd, ctx.queue_family, surface)
        }
        .context("vkGetPhysicalDeviceSurfaceSupportKHR")?;
        if !supported {
            bail!("the device's graphics queue cannot present to this window's surface");
        }
        // SAFETY: a query of live handles; ash sizes the output.
        let caps = unsafe { surface_loader.get_physical_device_surface_capabilities(pd, surface) }
            .context("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        let formats = unsafe { surface_loader.get_physical_device_surface_formats(pd, surface) }
            .context("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        // A UNORM format: the offscreen target is UNORM, so a blit copies the same values
        // (an SRGB swapchain would encode them a second time).
        let format = formats
            .iter()
            .find(|f| {
                matches!(
                    f.format,
                    vk::Format::B8G8R8A8_UNORM | vk::Format::R8G8B8A8_UNORM
                )
            })
            .copied()
            .context("the surface offers no B8G8R8A8_UNORM or R8G8B8A8_UNORM format")?;
        let modes =
            // SAFETY: a query of live handles; ash sizes the output.
            unsafe { surface_loader.get_physical_device_surface_present_modes(pd, surface) }
                .context("vkGetPhysicalDeviceSurfacePresentModesKHR")?;
        // FIFO is the one mode every surface must offer ("Surface Queries").
        let mode = if modes.contains(&present_mode) {
            present_mode
        } else {
            vk::PresentModeKHR::FIFO
        };
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: size
                    .0
                    .clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: size
                    .1
                    .clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        let loader = ash::khr::swapchain::Device::new(&ctx.instance, &ctx.device);
        // Blit destination (the frame), copy source (screenshots).
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface)
            .min_image_count(count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
            .present_mode(mode)
            .clipped(true)
            .old_swapchain(old);
        let swapchain =
            // SAFETY: the create info and what it points to outlive the call; the parent is alive.
            unsafe { loader.create_swapchain(&info, None) }.context("vkCreateSwapchainKHR")?;
        let images =
            unsafe { loader.get_swapchain_images(swapchain) }.context("vkGetSwapchainImagesKHR")?;
        Ok(Self {
            loader,
            swapchain,
            images,
            format: format.format,
            extent,
        })
    }

    pub fn destroy(self) {
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        unsafe { self.loader.destroy_swapchain(self.swapchain, None) };
    }
}

//! The viewer's Vulkan objects: the window's surface and swapchain, the per-frame command
//! buffers and synchronisation, and the same `Renderer` as the headless path.

use anyhow::{Context as _, Result};
use ash::vk;
use winit::event_loop::ActiveEventLoop;
use winit::raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::Window;

use super::{ViewOptions, FRAMES_IN_FLIGHT};
use crate::scene::Scene;
use crate::vk::swapchain::Swapchain;
use crate::vk::{Context, ContextOptions};
use crate::{renderer, Prepared};

/// Per-frame synchronisation: the command buffer, the semaphore the acquire signals and the
/// fence the submission signals.
pub(super) struct FrameSync {
    pub(super) cmd: vk::CommandBuffer,
    pub(super) acquired: vk::Semaphore,
    pub(super) done: vk::Fence,
}

pub(super) struct Gpu {
    pub(super) ctx: Context,
    pub(super) window: Window,
    pub(super) surface_loader: ash::khr::surface::Instance,
    pub(super) surface: vk::SurfaceKHR,
    pub(super) swapchain: Option<Swapchain>,
    /// One per swapchain image: presentation waits on the image's own semaphore.
    pub(super) rendered: Vec<vk::Semaphore>,
    pub(super) frames: Vec<FrameSync>,
    pub(super) frame: usize,
    pub(super) prepared: Prepared,
    pub(super) renderer: Option<crate::render::Renderer>,
    pub(super) screenshot: Option<crate::vk::memory::Buffer>,
}

impl Gpu {
    pub(super) fn new(event_loop: &ActiveEventLoop, o: &ViewOptions) -> Result<Self> {
        let attributes = Window::default_attributes()
            .with_title("reflectbump")
            .with_inner_size(winit::dpi::PhysicalSize::new(o.scene.width, o.scene.height));
        let window = event_loop
            .create_window(attributes)
            .context("create the window")?;
        let display = window.display_handle().context("display handle")?.as_raw();
        let handle = window.window_handle().context("window handle")?.as_raw();
        let extensions = ash_window::enumerate_required_extensions(display)
            .context("the surface extensions this display needs")?;
        // The same device set-up as the headless path, plus the window's surface extensions.
        let ctx = Context::new(&ContextOptions {
            validation: o.validation,
            device: o.device.clone(),
            verbose: true,
            window_extensions: extensions.to_vec(),
            disabled_features: Vec::new(),
        })?;
        let surface =
            // SAFETY: the handles come from a live winit window, which outlives the surface.
            unsafe { ash_window::create_surface(&ctx.entry, &ctx.instance, display, handle, None) }
                .context("vkCreate*SurfaceKHR")?;
        let surface_loader = ash::khr::surface::Instance::new(&ctx.entry, &ctx.instance);
        let device = &ctx.device;
        let frames = (0..FRAMES_IN_FLIGHT)
            .map(|_| {
                let alloc = vk::CommandBufferAllocateInfo::default()
                    .command_pool(ctx.command_pool)
                    .level(vk::CommandBufferLevel::PRIMARY)
                    .command_buffer_count(1);
                // SAFETY: the create info and what it points to outlive the call; the parent is alive.
                let cmd = unsafe { device.allocate_command_buffers(&alloc) }
                    .context("vkAllocateCommandBuffers")?[0];
                let acquired =
                    // SAFETY: the create info and what it points to outlive the call; the parent is alive.
                    unsafe { device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                        .context("vkCreateSemaphore")?;
                // Signalled, so the first wait on it returns at once.
                let fence_info =
                    vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
                let done =
                    // SAFETY: the create info and what it points to outlive the call; the parent is alive.
                    unsafe { device.create_fence(&fence_info, None) }.context("vkCreateFence")?;
                Ok(FrameSync {
                    cmd,
                    acquired,
                    done,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let prepared = Prepared::new(&o.scene)?;
        let mut gpu = Gpu {
            ctx,
            window,
            surface_loader,
            surface,
            swapchain: None,
            rendered: Vec::new(),
            frames,
            frame: 0,
            prepared,
            renderer: None,
            screenshot: None,
        };
        gpu.recreate(o.present_mode, None)?;
        Ok(gpu)
    }

    /// (Re)creates the swapchain at the window's size, and the renderer at the swapchain's.
    pub(super) fn recreate(
        &mut self,
        present_mode: vk::PresentModeKHR,
        probe: Option<usize>,
    ) -> Result<()> {
        // SAFETY: the fence or device stays alive while waited on.
        unsafe { self.ctx.device.device_wait_idle() }.context("vkDeviceWaitIdle")?;
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(());
        }
        let old = self.swapchain.take();
        let sc = Swapchain::new(
            &self.ctx,
            &self.surface_loader,
            self.surface,
            (size.width, size.height),
            present_mode,
            old.as_ref()
                .map_or(vk::SwapchainKHR::null(), |s| s.swapchain),
        )?;
        if let Some(old) = old {
            old.destroy();
        }
        for s in self.rendered.drain(..) {
            // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
            unsafe { self.ctx.device.destroy_semaphore(s, None) };
        }
        for _ in &sc.images {
            // SAFETY: the create info and what it points to outlive the call; the parent is alive.
            let s = unsafe {
                self.ctx
                    .device
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
            }
            .context("vkCreateSemaphore")?;
            self.rendered.push(s);
        }
        let mut scene = self.prepared.scene.clone();
        (scene.width, scene.height) = (sc.extent.width, sc.extent.height);
        self.swapchain = Some(sc);
        self.rebuild(scene, probe)
    }

    /// Prepares `scene` and a renderer for it (with probes when a probe is shown).
    pub(super) fn rebuild(&mut self, scene: Scene, probe: Option<usize>) -> Result<()> {
        // SAFETY: the fence or device stays alive while waited on.
        unsafe { self.ctx.device.device_wait_idle() }.context("vkDeviceWaitIdle")?;
        if let Some(r) = self.renderer.take() {
            r.destroy(&self.ctx);
        }
        self.prepared = Prepared::new(&scene)?;
        let textures_prepared = &self.prepared;
        let r = if probe.is_some() {
            crate::probe_renderer(&self.ctx, textures_prepared)?
        } else {
            renderer(&self.ctx, textures_prepared, None)?
        };
        self.renderer = Some(r);
        Ok(())
    }

    pub(super) fn destroy(mut self) {
        let device = &self.ctx.device;
        // SAFETY: the fence or device stays alive while waited on.
        unsafe {
            let _ = device.device_wait_idle();
        }
        if let Some(r) = self.renderer.take() {
            r.destroy(&self.ctx);
        }
        if let Some(b) = self.screenshot.take() {
            b.destroy(&self.ctx);
        }
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        unsafe {
            for f in &self.frames {
                device.destroy_semaphore(f.acquired, None);
                device.destroy_fence(f.done, None);
                device.free_command_buffers(self.ctx.command_pool, &[f.cmd]);
            }
            for s in &self.rendered {
                device.destroy_semaphore(*s, None);
            }
        }
        if let Some(sc) = self.swapchain.take() {
            sc.destroy();
        }
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        unsafe { self.surface_loader.destroy_surface(self.surface, None) };
        // The context (device, instance) drops last.
    }
}

//! The explicit Vulkan layer. It knows nothing about scenes: it makes a device, moves bytes in
//! and out of buffers and images, and records barriers and timestamps.

pub mod context;
pub mod device;
pub mod drivers;
pub mod inject;
pub mod memory;
pub mod shaders;
pub mod swapchain;
pub mod sync;
pub mod timing;

pub use context::{Context, ContextOptions, DeviceInfo};

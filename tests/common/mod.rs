//! What the GPU test files share.

use reflectbump::vk::{Context, ContextOptions};

/// A context with the validation layer on. A missing loader, layer or device fails the test:
/// in CI a missing Vulkan device is a failure, never a silent skip.
pub fn context() -> Context {
    Context::new(&ContextOptions {
        validation: true,
        device: None,
        verbose: false,
        window_extensions: Vec::new(),
        disabled_features: Vec::new(),
    })
    .unwrap_or_else(|e| panic!("a Vulkan device with the validation layer is required: {e:#}"))
}

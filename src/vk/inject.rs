//! Failures injected at named creation steps, to show that every failed step of the set-up
//! destroys what the steps before it made (no object left for the validation layer's object
//! tracker to report at vkDestroyDevice / vkDestroyInstance, no allocation for gpu-allocator's
//! leak report).
//!
//! `REFLECTBUMP_FAIL_AT=STEP` fails the first time the thread reaches `STEP`, and `STEP#K` the
//! K-th time; tests on threads of their own use `fail_at` instead of the process-wide variable.

use std::cell::RefCell;

use anyhow::{bail, Result};

pub const FAIL_VAR: &str = "REFLECTBUMP_FAIL_AT";

/// The steps of `Context::new`, in order.
pub const CONTEXT_STEPS: [&str; 5] = [
    "context.instance",
    "context.debug-messenger",
    "context.device",
    "context.allocator",
    "context.command-pool",
];

/// The steps of `Renderer::new`, in order; `image`, `image-view` and `buffer` are reached once
/// per image or buffer (`image#3` is the third).
pub const RENDERER_STEPS: [&str; 9] = [
    "renderer.sampler",
    "renderer.set-layout",
    "renderer.descriptor-pool",
    "renderer.descriptor-set",
    "renderer.pipeline-layout",
    "renderer.vertex-module",
    "renderer.fragment-module",
    "renderer.pipeline",
    "renderer.queries",
];

/// The steps reached once per object made by `vk::memory`.
pub const MEMORY_STEPS: [&str; 3] = ["image", "image-view", "buffer"];

struct Plan {
    step: String,
    nth: usize,
    reached: usize,
}

thread_local! {
    static PLAN: RefCell<Option<Plan>> = RefCell::new(std::env::var(FAIL_VAR).ok().map(|s| parse(&s)));
}

fn parse(spec: &str) -> Plan {
    let (step, nth) = match spec.split_once('#') {
        Some((step, k)) => (step, k.parse().unwrap_or(1)),
        None => (spec, 1),
    };
    Plan {
        step: step.to_string(),
        nth,
        reached: 0,
    }
}

/// Makes this thread fail at `spec` (`STEP` or `STEP#K`) from now on, or at nothing.
pub fn fail_at(spec: Option<&str>) {
    PLAN.with(|p| *p.borrow_mut() = spec.map(parse));
}

/// An error if this is the step (and the occurrence) to fail at.
pub fn step(name: &str) -> Result<()> {
    let fail = PLAN.with(|p| match p.borrow_mut().as_mut() {
        Some(plan) if plan.step == name => {
            plan.reached += 1;
            plan.reached == plan.nth
        }
        _ => false,
    });
    if fail {
        bail!("injected failure at {name} ({FAIL_VAR})");
    }
    Ok(())
}

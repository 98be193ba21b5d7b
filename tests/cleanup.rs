//! Set-up that cleans up after itself: a failure injected at each creation step of
//! `Context::new` and `Renderer::new` (and at each image, image view and buffer they make)
//! leaves nothing behind. The run has the validation layer on, whose object tracker reports
//! every object still alive at vkDestroyDevice and vkDestroyInstance, and the context reports
//! gpu-allocator's live allocations; the test fails on either.

use std::process::Command;

use rayon::prelude::*;

use reflectbump::vk::inject::{CONTEXT_STEPS, FAIL_VAR, MEMORY_STEPS, RENDERER_STEPS};

/// Renders a probed offset-scale quad (three stage textures, five targets, every kind of
/// object) failing at `step`; returns the exit code and stderr.
fn render_failing_at(step: &str) -> (Option<i32>, String) {
    // A folder per step: the steps run in parallel.
    let tag: String = step.chars().filter(char::is_ascii_alphanumeric).collect();
    let dir = crate::common::tempdir(&format!("cleanup-{tag}"));
    let out = Command::new(env!("CARGO_BIN_EXE_reflectbump"))
        .args([
            "--validation",
            "render",
            "quad",
            "--technique=offset-scale",
            "--size=16x16",
        ])
        .arg(format!("--out={}", dir.join("x.png").display()))
        .arg(format!("--probes={}", dir.join("probes").display()))
        .env(FAIL_VAR, step)
        .output()
        .expect("run reflectbump");
    // Only the exit code and stderr are checked; the images are not kept (some 40 folders a run).
    let _ = std::fs::remove_dir_all(&dir);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn assert_clean_failure(step: &str, code: Option<i32>, stderr: &str) {
    assert_eq!(code, Some(3), "{step}: the run cannot go on\n{stderr}");
    assert!(
        stderr.contains(&format!(
            "injected failure at {}",
            step.split('#').next().unwrap()
        )),
        "{step}\n{stderr}"
    );
    assert!(
        !stderr.contains("[vulkan"),
        "{step}: a validation message (an object left alive?)\n{stderr}"
    );
    assert!(
        !stderr.contains("allocations still live"),
        "{step}: gpu-allocator leak\n{stderr}"
    );
}

#[test]
fn a_failure_at_any_step_of_the_set_up_leaves_nothing_alive() {
    // Each step is its own process, mostly one core's work: two at a time (rayon).
    CONTEXT_STEPS
        .par_iter()
        .chain(&RENDERER_STEPS)
        .for_each(|step| {
            let (code, stderr) = render_failing_at(step);
            assert_clean_failure(step, code, &stderr);
        });
    // Each image, view and buffer in turn, until the K-th is never reached.
    let reached: usize = MEMORY_STEPS
        .par_iter()
        .map(|step| {
            // A render makes 3 textures, 5 targets, a depth image and their views, and the
            // buffers with their staging: a few dozen of each kind at most. A step still
            // failing at its 64th occurrence is an injection that never lets go.
            const MOST: usize = 64;
            for k in 1..=MOST {
                let spec = format!("{step}#{k}");
                let (code, stderr) = render_failing_at(&spec);
                if code == Some(0) {
                    assert!(k > 1, "{step}: never reached");
                    // Occurrences 1 .. k-1 failed cleanly.
                    return k - 1;
                }
                assert_clean_failure(&spec, code, &stderr);
            }
            panic!("{step}: still failing at its occurrence {MOST}")
        })
        .sum();
    // 3 textures + 5 targets + depth images and views, buffers with staging.
    assert!(reached >= 20, "{reached} memory steps");
}

#[test]
fn a_run_that_succeeds_has_no_injected_failure() {
    let (code, stderr) = render_failing_at("no-such-step");
    assert_eq!(code, Some(0), "{stderr}");
    assert!(!stderr.contains("[vulkan"), "{stderr}");
}

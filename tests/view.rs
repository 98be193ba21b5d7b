//! The viewer on a real window under Xvfb: scripted input, screenshots against the headless
//! render, a resize without validation messages, and a clear error without a display.

use std::path::{Path, PathBuf};
use std::process::{Child, Command};

use model::texture::NormalFormat;
use reflectbump::scene::{Scene, SceneKind};

use crate::common;

/// An Xvfb server on its own display number, stopped when dropped. Xvfb must be installed
/// (.ci/install-deps does it): without it the test fails.
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    fn start() -> Self {
        // The tests of this file run side by side: one at a time picks a number and waits
        // for its server's socket, so two never pick the same free number.
        static PICKING: std::sync::Mutex<()> = std::sync::Mutex::new(());
        let _picking = PICKING.lock().unwrap_or_else(|e| e.into_inner());
        // A display number no live server holds. A lock file names its server's pid; one
        // whose server is gone (a killed run) is stale, and is removed with its socket.
        let held = |n: u32| {
            std::fs::read_to_string(format!("/tmp/.X{n}-lock"))
                .ok()
                .and_then(|pid| pid.trim().parse::<u32>().ok())
                .is_some_and(|pid| Path::new(&format!("/proc/{pid}")).exists())
        };
        let n = (90..200)
            .find(|&n| !held(n))
            .expect("a free X display number");
        // A stale socket would pass the wait below before the new server listens on it.
        let _ = std::fs::remove_file(format!("/tmp/.X{n}-lock"));
        let _ = std::fs::remove_file(format!("/tmp/.X11-unix/X{n}"));
        let display = format!(":{n}");
        let child = Command::new("Xvfb")
            .args([
                display.as_str(),
                "-screen",
                "0",
                "1024x768x24",
                "-nolisten",
                "tcp",
            ])
            .spawn()
            .expect("Xvfb is required for the viewer tests: apt-get install xvfb");
        // Wait for the server's socket: Xvfb makes it in well under a second here; 20 s covers
        // a machine loaded by the rest of the suite, and a server that never comes up is said
        // so here, not left to a viewer's "cannot open display" later.
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{}", &display[1..]));
        let mut server = Self { child, display };
        let start = std::time::Instant::now();
        while !socket.exists() {
            if let Ok(Some(status)) = server.child.try_wait() {
                panic!(
                    "Xvfb {} exited ({status}) before it opened its socket",
                    server.display
                );
            }
            if start.elapsed() > std::time::Duration::from_secs(20) {
                panic!(
                    "Xvfb {}: no socket {} after 20 s",
                    server.display,
                    socket.display()
                );
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        server
    }
}

impl Xvfb {
    /// `reflectbump --validation view ARGS --script SCRIPT` on this display.
    fn view(&self, args: &[&str], script: &str) -> std::process::Output {
        Command::new(env!("CARGO_BIN_EXE_reflectbump"))
            .args(["--validation", "view"])
            .args(args)
            .args(["--script", script])
            .env("DISPLAY", &self.display)
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap()
    }
}

impl Drop for Xvfb {
    /// SIGTERM, so the server removes its lock file and socket (a SIGKILLed one leaves both,
    /// and enough of those used up the display numbers); SIGKILL if it lingers.
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status();
        for _ in 0..40 {
            if matches!(self.child.try_wait(), Ok(Some(_))) {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn png_rgba(path: &Path) -> (u32, u32, Vec<u8>) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8();
    (img.width(), img.height(), img.into_raw())
}

#[test]
fn scripted_viewer_matches_the_headless_renders() {
    let x = Xvfb::start();
    let dir = common::tempdir("view");
    let shot = |n: &str| dir.join(n);
    let script = format!(
        "screenshot {}; drag 25 0; rotate 10; drag 25 0; screenshot {}; technique offset; screenshot {}; resize 300x200; screenshot {}; probe 4; screenshot {}; quit",
        shot("a.png").display(),
        shot("turned.png").display(),
        shot("b.png").display(),
        shot("c.png").display(),
        shot("d.png").display()
    );
    let out = x.view(&["torus", "--size", "256x256"], &script);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    // Exit 0: no validation message through the frames, the drags, the technique switch and
    // the resize.
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stdout.contains("keys:"), "the key map prints at start");
    let before = stats_at(&stdout, "a.png");
    let after = stats_at(&stdout, "turned.png");
    // A drag rewrites vertices and nothing else: no renderer (pipeline, textures) is built,
    // and both frame slots took the new vertices (one upload each at least).
    assert_eq!(after["rebuilds"], before["rebuilds"], "{stdout}");
    assert!(after["uploads"] >= before["uploads"] + 2.0, "{stdout}");
    // Every frame is counted: at least one per screenshot and per turn (measured 12). On
    // lavapipe an X11 present copies the finished image before it returns, so no frame is
    // still in flight when the next begins and the overlap counter must read 0 (measured 0
    // of 12); a counter that counted every frame, or the wrong fence, reads more.
    let last = stats_line(stdout.lines().last().unwrap_or(""));
    assert!(last["frames"] >= 8.0, "{stdout}");

    let ctx = common::context();
    if ctx.info.name.contains("llvmpipe") {
        assert_eq!(last["overlapped"], 0.0, "{stdout}");
    }
    let headless = |scene: &Scene| {
        let p = reflectbump::Prepared::new(scene).unwrap();
        (reflectbump::render(&ctx, &p).unwrap(), p)
    };
    // a: the window's frame is the headless frame, bit for bit, and passes the comparator.
    // The viewer draws built-in scenes mip-mapped.
    let mut scene = Scene::new(
        SceneKind::Torus,
        model::program::Technique::Reflect,
        NormalFormat::Hilo16,
        256,
        256,
    )
    .unwrap();
    scene.mipmaps = true;
    let (frame, p) = headless(&scene);
    let (w, h, a) = png_rgba(&shot("a.png"));
    assert_eq!((w, h), (256, 256));
    assert!(
        a == frame.rgba,
        "the window frame differs from the headless render"
    );
    let model = reflectbump::model_frame(&p, &ctx.info);
    let window_frame = reflectbump::render::Frame {
        width: w,
        height: h,
        rgba: a,
        probes: None,
        vertex_probe: None,
        gpu_ms: 0.0,
    };
    assert!(reflectbump::check(&model, &window_frame).passed());
    // turned: two drags of 25 pixels (0.4 degrees each) and a rotate, added in the same order.
    let mut turned = scene.clone();
    for degrees in [25.0 * 0.4, 10.0, 25.0 * 0.4] {
        turned.placement.rotate_y_degrees += degrees;
    }
    let (frame, _) = headless(&turned);
    assert!(
        png_rgba(&shot("turned.png")).2 == frame.rgba,
        "the dragged frame differs from the headless render of the turned scene"
    );
    // b: the same turn, switched to the offset technique.
    turned.technique = model::program::Technique::Offset;
    let (frame, _) = headless(&turned);
    assert!(
        png_rgba(&shot("b.png")).2 == frame.rgba,
        "b differs from the headless render"
    );
    // c: after the resize the swapchain and the renderer follow the window.
    let (cw, ch, c) = png_rgba(&shot("c.png"));
    assert_eq!((cw, ch), (300, 200));
    let (frame, _) = headless(&Scene {
        width: 300,
        height: 200,
        ..turned.clone()
    });
    assert!(c == frame.rgba, "c differs from the headless render");
    // d: the lookup probe (s', t') blitted to the window: each channel clamped to [0, 1] and
    // converted to UNORM8 (Vulkan "Conversion from Floating-Point to Normalized Fixed-Point",
    // round to nearest; one step for the blit's own rounding).
    let p = reflectbump::Prepared::new(&Scene {
        width: 300,
        height: 200,
        ..turned.clone()
    })
    .unwrap();
    let probed = reflectbump::render_with_probes(&ctx, &p).unwrap();
    let lookup = probed.probe(reflectbump::render::Probe::Lookup).unwrap();
    let d = png_rgba(&shot("d.png")).2;
    assert!(d != c, "the probe view shows the colours");
    let mut worst = 0;
    for (px, v) in d.chunks_exact(4).zip(lookup) {
        for k in 0..3 {
            let want = (v[k].clamp(0.0, 1.0) * 255.0).round() as i32;
            worst = worst.max((i32::from(px[k]) - want).abs());
        }
    }
    assert!(
        worst <= 1,
        "the probe view is {worst} steps from the lookup probe"
    );
    assert_eq!(ctx.message_count(), 0);
}

/// With the set-up in the vertex shader a drag rewrites the slots' uniform block regions, and
/// the window shows what the headless GPU set-up draws for the turned scene; its probe view
/// runs without the vertex probe.
#[test]
fn the_viewer_drags_a_gpu_setup_scene() {
    let x = Xvfb::start();
    let dir = common::tempdir("view-gpu-setup");
    let shot = |n: &str| dir.join(n);
    // Then the probe view with the GPU set-up, dragged while frames are in flight: validation
    // stays silent (exit 0).
    let script = format!(
        "screenshot {}; drag 25 0; screenshot {}; probe 1; drag 5 0; drag 5 0; screenshot {}; quit",
        shot("a.png").display(),
        shot("turned.png").display(),
        shot("probe.png").display()
    );
    let out = x.view(&["patch", "--setup", "gpu", "--size", "128x128"], &script);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ctx = common::context();
    let mut scene = Scene::new(
        SceneKind::Patch,
        model::program::Technique::Reflect,
        NormalFormat::Hilo16,
        128,
        128,
    )
    .unwrap();
    scene.setup = reflectbump::scene::Setup::Gpu;
    scene.mipmaps = true;
    let headless = |s: &Scene| {
        let p = reflectbump::Prepared::new(s).unwrap();
        reflectbump::render(&ctx, &p).unwrap().rgba
    };
    assert!(png_rgba(&shot("a.png")).2 == headless(&scene), "a differs");
    scene.placement.rotate_y_degrees += 25.0 * 0.4;
    let turned = png_rgba(&shot("turned.png")).2;
    assert!(turned == headless(&scene), "the dragged frame differs");
    assert!(
        turned != png_rgba(&shot("a.png")).2,
        "the drag changed nothing"
    );
    assert_eq!(ctx.message_count(), 0);
}

/// The counters printed after "screenshot -> ...NAME (" (see src/view/gpu.rs `ViewStats`).
fn stats_at(stdout: &str, name: &str) -> std::collections::HashMap<String, f64> {
    let line = stdout
        .lines()
        .find(|l| l.starts_with("screenshot -> ") && l.contains(name))
        .unwrap_or_else(|| panic!("no screenshot line for {name}: {stdout}"));
    stats_line(line)
}

/// `frames 10, overlapped 0, rebuilds 1, uploads 10, gpu_ms 5.0` as a map.
fn stats_line(line: &str) -> std::collections::HashMap<String, f64> {
    let inner = line
        .rsplit_once('(')
        .map_or(line, |(_, s)| s.trim_end_matches(')'));
    let inner = inner.strip_prefix("viewer: ").unwrap_or(inner);
    inner
        .split(", ")
        .filter_map(|kv| {
            let (k, v) = kv.split_once(' ')?;
            Some((k.to_string(), v.parse().ok()?))
        })
        .collect()
}

#[test]
fn view_without_a_display_names_the_problem() {
    let out = Command::new(env!("CARGO_BIN_EXE_reflectbump"))
        .args(["view", "torus"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("DISPLAY") && stderr.contains("Xvfb"),
        "{stderr}"
    );
}

#[test]
fn bad_scripts_are_refused() {
    use reflectbump::view::{parse_script, Step};
    assert_eq!(
        parse_script("rotate 30; drag 4 -2; quit").unwrap(),
        vec![Step::Rotate(30.0), Step::Drag(4.0, -2.0), Step::Quit]
    );
    assert!(parse_script("drag 4").is_err());
    assert!(parse_script("spin 3")
        .unwrap_err()
        .to_string()
        .contains("the commands are"));
    assert!(parse_script("technique glow").is_err());
    assert!(parse_script("resize 300").is_err());
}

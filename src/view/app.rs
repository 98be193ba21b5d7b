//! The viewer's event handling: scripted steps, keys, drags, resizes, redraws.

use std::path::PathBuf;

use anyhow::Result;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::{Key, NamedKey};
use winit::window::WindowId;

use super::gpu::Gpu;
use super::{Step, ViewOptions};
use crate::scene::{BumpScale, Scene};
use model::program::ReflectForm;
use model::texture::NormalFormat;

pub(super) struct App {
    pub(super) options: ViewOptions,
    pub(super) gpu: Option<Gpu>,
    pub(super) error: Option<anyhow::Error>,
    pub(super) step: usize,
    pub(super) probe: Option<usize>,
    pub(super) drag: Option<(f64, f64)>,
    pub(super) cursor: (f64, f64),
    pub(super) pending_screenshot: Option<PathBuf>,
    pub(super) dirty: bool,
    pub(super) validation_messages: usize,
}

/// A trackball of two angles: a horizontal drag turns about y, a vertical one about x, this
/// many degrees per pixel.
const DRAG_DEGREES: f64 = 0.4;

/// The value after `current` in `all`, wrapping round.
fn cycle<T: Copy + PartialEq>(all: &[T], current: T) -> T {
    let i = all.iter().position(|x| *x == current).unwrap_or(0);
    all[(i + 1) % all.len()]
}

impl App {
    fn apply(&mut self, event_loop: &ActiveEventLoop, step: Step) -> Result<()> {
        let Some(gpu) = self.gpu.as_mut() else {
            return Ok(());
        };
        let mut scene = gpu.prepared.scene.clone();
        match step {
            Step::Rotate(d) => return gpu.turn(d, 0.0),
            Step::Drag(dx, dy) => return gpu.turn(dx * DRAG_DEGREES, dy * DRAG_DEGREES),
            Step::Technique(t) => {
                // Scene::new names the valid techniques when this one does not apply; the
                // current camera and placement stay.
                Scene::new(scene.kind(), t, scene.normal_format, 1, 1)?;
                scene.technique = t;
            }
            Step::Format(f) => scene.normal_format = f,
            Step::Form(f) => scene.reflect_form = f,
            Step::Probe(p) => self.probe = p,
            Step::Screenshot(path) => {
                self.pending_screenshot = Some(path);
                return Ok(());
            }
            Step::Resize(w, h) => {
                let _ = gpu
                    .window
                    .request_inner_size(winit::dpi::PhysicalSize::new(w, h));
                return Ok(());
            }
            Step::Quit => {
                event_loop.exit();
                return Ok(());
            }
        }
        gpu.rebuild(scene, self.probe)
    }

    fn next_key(&mut self, key: &str) -> Option<Step> {
        let scene = &self.gpu.as_ref()?.prepared.scene;
        Some(match key {
            "t" => Step::Technique(cycle(scene.kind().techniques(), scene.technique)),
            "f" => Step::Format(cycle(&NormalFormat::ALL, scene.normal_format)),
            "r" => Step::Form(cycle(ReflectForm::NAMED, scene.reflect_form)),
            "p" => Step::Probe(match self.probe {
                None => Some(1),
                Some(4) => None,
                Some(n) => Some(n + 1),
            }),
            "s" => Step::Screenshot(PathBuf::from("out/screenshot.png")),
            _ => return None,
        })
    }

    /// A key press: Esc quits, B cycles the bump scale, the rest go through the key map.
    fn key(&mut self, event_loop: &ActiveEventLoop, key: &Key) -> Result<()> {
        match key {
            Key::Named(NamedKey::Escape) => {
                event_loop.exit();
                Ok(())
            }
            Key::Character(c) if c.as_str() == "b" => {
                let Some(g) = self.gpu.as_mut() else {
                    return Ok(());
                };
                let mut scene = g.prepared.scene.clone();
                scene.bump = match scene.bump {
                    BumpScale::Normal => BumpScale::Large,
                    BumpScale::Large => BumpScale::Flat,
                    _ => BumpScale::Normal,
                };
                g.rebuild(scene, self.probe)
            }
            Key::Character(c) => match self.next_key(&c.to_lowercase()) {
                Some(step) => self.apply(event_loop, step),
                None => Ok(()),
            },
            _ => Ok(()),
        }
    }

    /// Draws a frame, and writes the screenshot a step asked for once a frame carries it.
    fn redraw(&mut self) -> Result<()> {
        let shot = self.pending_screenshot.take();
        let (mode, probe) = (self.options.present_mode, self.probe);
        match self
            .gpu
            .as_mut()
            .map(|g| g.draw(probe, mode, shot.is_some()))
        {
            Some(Ok(Some((w, h, rgba)))) => {
                let path = shot.expect("asked for");
                let stats = self.gpu.as_ref().map(|g| g.stats.to_string());
                crate::report::write_png(&path, w, h, &rgba).map(|()| {
                    println!(
                        "screenshot -> {} ({})",
                        path.display(),
                        stats.unwrap_or_default()
                    )
                })
            }
            Some(Ok(None)) => {
                // No frame this time (swapchain recreated): ask again.
                self.pending_screenshot = shot;
                Ok(())
            }
            Some(Err(e)) => Err(e),
            None => Ok(()),
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.error = Some(e);
        event_loop.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_none() {
            match Gpu::new(event_loop, &self.options) {
                Ok(g) => {
                    self.gpu = Some(g);
                    self.dirty = true;
                }
                Err(e) => self.fail(event_loop, e),
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let result = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::Resized(_) => {
                let (mode, probe) = (self.options.present_mode, self.probe);
                self.gpu
                    .as_mut()
                    .map_or(Ok(()), |g| g.recreate(mode, probe))
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = (position.x, position.y);
                if let Some((x, y)) = self.drag {
                    self.drag = Some((position.x, position.y));
                    self.apply(event_loop, Step::Drag(position.x - x, position.y - y))
                } else {
                    Ok(())
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                self.drag = (state == ElementState::Pressed).then_some(self.cursor);
                Ok(())
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                self.key(event_loop, &event.logical_key)
            }
            WindowEvent::RedrawRequested => self.redraw(),
            _ => Ok(()),
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        // One scripted step per frame, each after the previous frame was drawn.
        if self.pending_screenshot.is_none() && self.step < self.options.script.len() {
            let step = self.options.script[self.step].clone();
            self.step += 1;
            if let Err(e) = self.apply(event_loop, step) {
                self.fail(event_loop, e);
                return;
            }
        }
        if let Some(g) = &self.gpu {
            g.window.request_redraw();
        }
    }
}

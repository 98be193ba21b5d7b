//! The benchmarked configurations, all on the torus: the two floor passes every time is
//! divided by, the paper's techniques, the reflect formulations, the normal formats, cube sizes
//! and NEAREST against LINEAR.

use super::BenchOptions;
use crate::render::Pass;
use crate::scene::{Scene, SceneKind};
use model::program::{LodMode, ReflectForm, Technique};
use model::texture::NormalFormat;
use model::{Filter, MipMode, TextureFilter};

/// A variant's name, as a type: the run finds its floors and main variants by key, and the
/// reports print `name()`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    FloorFill,
    FloorFetch,
    PerVertex,
    EmbmConstant,
    EmbmPerVertex2x2,
    Reflect,
    Form(ReflectForm),
    Format(NormalFormat),
    Cube(u32),
    Nearest,
    /// The mip-mapped torus, levels blended (LINEAR) or picked (NEAREST).
    Mip(MipMode),
    /// The mip-mapped torus, LINEAR between levels, the cube's LOD from the chain rule
    /// (`lod = "gradients"`).
    MipGradients,
    NoGuard,
    NoDecode,
    Inputs,
}

impl Key {
    pub fn name(self) -> String {
        match self {
            Key::FloorFill => "floor.fill".into(),
            Key::FloorFetch => "floor.fetch".into(),
            Key::PerVertex => "per-vertex".into(),
            Key::EmbmConstant => "embm.constant".into(),
            Key::EmbmPerVertex2x2 => "embm.per-vertex-2x2".into(),
            Key::Reflect => "reflect".into(),
            Key::Form(f) => format!("reflect.{}", f.name()),
            Key::Format(f) => format!("reflect.{}", f.name()),
            Key::Cube(size) => format!("reflect.cube{size}"),
            Key::Nearest => "reflect.nearest".into(),
            Key::Mip(MipMode::Linear) => "reflect.mipmap-linear".into(),
            Key::Mip(MipMode::Nearest) => "reflect.mipmap-nearest".into(),
            Key::MipGradients => "reflect.mipmap-gradients".into(),
            Key::NoGuard => "cost.no-guard".into(),
            Key::NoDecode => "cost.no-decode".into(),
            Key::Inputs => "cost.inputs".into(),
        }
    }
}

/// One benchmarked configuration.
#[derive(Clone, Debug)]
pub struct Variant {
    pub key: Key,
    pub group: &'static str,
    pub scene: Scene,
    pub pass: Option<Pass>,
}

fn torus(technique: Technique, format: NormalFormat, w: u32, h: u32) -> Scene {
    Scene::new(SceneKind::Torus, technique, format, w, h)
        .expect("every technique applies to the torus")
}

/// The variants on the torus: the floors, the paper's techniques, the reflect formulations,
/// the normal formats, cube sizes 64..2048, NEAREST against LINEAR.
pub fn variants(o: &BenchOptions) -> Vec<Variant> {
    let (w, h) = (o.width, o.height);
    let reflect = || torus(Technique::Reflect, NormalFormat::Hilo16, w, h);
    let mut v = vec![
        Variant {
            key: Key::FloorFill,
            group: "floor",
            scene: reflect(),
            pass: Some(Pass::FloorFill),
        },
        Variant {
            key: Key::FloorFetch,
            group: "floor",
            scene: reflect(),
            pass: Some(Pass::FloorFetch),
        },
        Variant {
            key: Key::PerVertex,
            group: "technique",
            scene: torus(Technique::PerVertex, NormalFormat::Hilo16, w, h),
            pass: None,
        },
        Variant {
            key: Key::EmbmConstant,
            group: "technique",
            scene: torus(Technique::Offset, NormalFormat::Hilo16, w, h),
            pass: None,
        },
        Variant {
            key: Key::EmbmPerVertex2x2,
            group: "technique",
            scene: torus(Technique::DotTexture2d, NormalFormat::Hilo16, w, h),
            pass: None,
        },
        Variant {
            key: Key::Reflect,
            group: "technique",
            scene: reflect(),
            pass: None,
        },
    ];
    for form in [
        ReflectForm::Normalize,
        ReflectForm::DivisionFree,
        ReflectForm::Fp16,
    ] {
        let mut s = reflect();
        s.reflect_form = form;
        v.push(Variant {
            key: Key::Form(form),
            group: "formulation",
            scene: s,
            pass: None,
        });
    }
    for format in [
        NormalFormat::Rgb8,
        NormalFormat::Hilo8,
        NormalFormat::Rgba16f,
    ] {
        v.push(Variant {
            key: Key::Format(format),
            group: "normal format",
            scene: torus(Technique::Reflect, format, w, h),
            pass: None,
        });
    }
    let cubes: &[u32] = if o.quick {
        &[64, 256]
    } else {
        &[64, 256, 512, 1024, 2048]
    };
    for &size in cubes {
        let mut s = reflect();
        s.cube_size = size;
        v.push(Variant {
            key: Key::Cube(size),
            group: "cube size",
            scene: s,
            pass: None,
        });
    }
    let mut s = reflect();
    s.filter = Filter::Nearest.into();
    v.push(Variant {
        key: Key::Nearest,
        group: "filter",
        scene: s,
        pass: None,
    });
    // Mip chains on every texture, sampled with implicit LOD: against `reflect`, the same
    // scene with one level each.
    for (mode, filter) in [
        (MipMode::Linear, TextureFilter::Linear),
        (MipMode::Nearest, TextureFilter::LinearMipmapNearest),
    ] {
        let mut s = reflect();
        s.mipmaps = true;
        s.filter = filter;
        v.push(Variant {
            key: Key::Mip(mode),
            group: "mipmaps",
            scene: s,
            pass: None,
        });
    }
    let mut s = reflect();
    s.mipmaps = true;
    s.lod = LodMode::Gradients;
    v.push(Variant {
        key: Key::MipGradients,
        group: "mipmaps",
        scene: s,
        pass: None,
    });
    // Where reflect's time goes: the same program with one part cut (not correct programs,
    // so no errors are measured for them).
    for (key, pass) in [
        (Key::NoGuard, Pass::NoGuard),
        (Key::NoDecode, Pass::NoDecode),
        (Key::Inputs, Pass::Inputs),
    ] {
        v.push(Variant {
            key,
            group: "cost",
            scene: reflect(),
            pass: Some(pass),
        });
    }
    v
}

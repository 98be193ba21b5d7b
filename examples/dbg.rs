use reflectbump::*;
fn main() {
    let ctx = vk::Context::new(&vk::ContextOptions::default()).unwrap();
    let mut scene = scene::Scene::preset(
        scene::SceneKind::Sphere,
        texture::NormalFormat::Rgb8,
        64,
        64,
    );
    scene.bump = scene::BumpScale::Large;
    let p = Prepared::new(&scene).unwrap();
    let frame = render(&ctx, &p).unwrap();
    let m = model_frame(&p, &ctx.info);
    let (x, y) = (22u32, 10u32);
    let at = ((y * 64 + x) * 4) as usize;
    println!(
        "gpu {:?} ref {:?}",
        &frame.rgba[at..at + 4],
        &m.reference[at..at + 4]
    );
    println!("stages {:#?}", m.stages_at(x, y));
    for e in m.candidates(x, y) {
        println!("cand {:?}", e.map_range(|v| v * 255.0));
    }
    for i in -8..=8 {
        let d = i as f64 / 256.0;
        let v = m.stages_at_point(x, y, 22.5 + d, 10.5).unwrap();
        let w = m.stages_at_point(x, y, 22.5, 10.5 + d).unwrap();
        println!(
            "d {:+.4}: x-shift red {:.1} st0 {:?} | y-shift red {:.1}",
            d,
            v.color[0] * 255.0,
            v.texel,
            w.color[0] * 255.0
        );
    }
    for (px, tx) in [(8, 8), (7, 8), (6, 8), (8, 7), (8, 6), (8, 4)] {
        let m2 = model_frame_with(&p, model::Precision::for_device(px, tx));
        let c = check(&m2, &frame);
        println!("subpixel {px} subtexel {tx}: failed {}", c.failed);
    }
}
#[allow(dead_code)]
fn unused() {}

//! The picture docs/walkthrough.md and the README show, docs/images/hello_reflect.png, is the
//! one the example draws.

const REGENERATE: &str = "regenerate it with \
    `cargo run --release -p hello-reflect -- docs/images/hello_reflect.png` and write the \
    device line it prints into docs/images/hello_reflect.txt";

const DOCS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/images/");

/// The example's picture with `args`, and its `device: ` line.
fn draw(args: &[&str]) -> (Vec<u8>, Option<String>) {
    let png = std::env::temp_dir().join(format!(
        "hello-reflect-picture-{}-{}.png",
        std::process::id(),
        args.len()
    ));
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_hello-reflect"))
        .args(args)
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let rgba = image::open(&png).unwrap().to_rgba8().into_raw();
    std::fs::remove_file(&png).unwrap();
    (rgba, device_line(&String::from_utf8_lossy(&run.stdout)))
}

fn device_line(text: &str) -> Option<String> {
    text.lines()
        .find(|l| l.starts_with("device: "))
        .map(str::to_owned)
}

/// The pixels of `drawn` that are not the committed picture's.
fn differing(drawn: &[u8], expected: &[u8], same_device: bool) -> usize {
    assert_eq!(drawn.len(), expected.len());
    let pairs = drawn.chunks_exact(4).zip(expected.chunks_exact(4));
    if same_device {
        // The device that drew the picture: other builds of its driver may still round a
        // filter weight differently. 4 sub-texel bits, the spec's least ("Texel Filtering"),
        // put 1/16 of the largest step between neighbouring texels, a face colour against its
        // letter (0.6 x 230 = 138), at 9 steps.
        pairs
            .filter(|(a, b)| (0..4).any(|i| a[i].abs_diff(b[i]) > 9))
            .count()
    } else {
        // Another device: the ripples magnify the normal map's filtering error into R, so
        // letter edges move by a texel; which face each pixel shows must still agree, but
        // for the pixels that blend two faces.
        let face = hello_reflect::scene::face_shown;
        pairs
            .filter(|(a, b)| matches!((face(a), face(b)), (Some(x), Some(y)) if x != y))
            .count()
    }
}

#[test]
fn the_committed_picture_is_what_the_example_draws() {
    let expected = image::open(format!("{DOCS}hello_reflect.png"))
        .unwrap_or_else(|e| panic!("docs/images/hello_reflect.png: {e}; {REGENERATE}"))
        .to_rgba8()
        .into_raw();
    let drew_it = std::fs::read_to_string(format!("{DOCS}hello_reflect.txt")).unwrap_or_default();
    let (drawn, device) = draw(&[]);
    let same_device = device_line(&drew_it) == device;
    let total = drawn.len() / 4;
    // A pixel whose R lies on a face edge may take either face: at most 1 in 200.
    let allowed = total / 200;
    let differ = differing(&drawn, &expected, same_device);
    println!(
        "{differ} of {total} pixels differ from the committed picture (same device: {same_device})"
    );
    assert!(differ <= allowed, "{differ} pixels differ; {REGENERATE}");
    // The comparison fails on a picture that is not the committed one.
    let (swapped, _) = draw(&["--exercise", "swap-rows"]);
    for same in [true, false] {
        let wrong = differing(&swapped, &expected, same);
        assert!(
            wrong > allowed,
            "swap-rows passes as the picture ({wrong} differ)"
        );
    }
}

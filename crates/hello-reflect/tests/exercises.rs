//! Every exercise of docs/walkthrough.md, run through the command a learner types, with its
//! prediction asserted. Each prediction is also shown false on the unchanged picture, so an
//! exercise that changed nothing would fail its test.

use std::path::PathBuf;
use std::process::Output;

use hello_reflect::scene::face_shown;

/// A run of `hello-reflect` with `args`, and the picture it wrote.
struct Run {
    output: Output,
    rgba: Vec<u8>,
}

fn hello(exercises: &[&str]) -> Run {
    // Tests run in parallel and several draw the same exercises: a folder per run.
    static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("hello-reflect-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png: PathBuf = dir.join("out.png");
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_hello-reflect"));
    for e in exercises {
        cmd.args(["--exercise", e]);
    }
    let output = cmd.arg(&png).output().unwrap();
    let rgba = image::open(&png).unwrap().to_rgba8().into_raw();
    std::fs::remove_dir_all(&dir).unwrap();
    Run { output, rgba }
}

fn stdout(run: &Run) -> String {
    String::from_utf8_lossy(&run.output.stdout).into_owned()
}

fn stderr(run: &Run) -> String {
    String::from_utf8_lossy(&run.output.stderr).into_owned()
}

/// A run the layer had nothing to say about.
fn clean(exercises: &[&str]) -> Vec<u8> {
    let run = hello(exercises);
    assert!(
        run.output.status.success() && stdout(&run).contains("\n0 validation messages"),
        "{exercises:?}: {}\n{}",
        stdout(&run),
        stderr(&run)
    );
    run.rgba
}

fn faces(rgba: &[u8]) -> Vec<Option<usize>> {
    rgba.chunks_exact(4).map(face_shown).collect()
}

fn count(faces: &[Option<usize>], face: usize) -> usize {
    faces.iter().filter(|f| **f == Some(face)).count()
}

const SIDE: usize = hello_reflect::scene::SIZE as usize;

/// How a face's region is striped: (changes of "shows face `face`" between horizontal
/// neighbours, the same between vertical neighbours). Vertical stripes change along rows.
fn stripes(faces: &[Option<usize>], face: usize) -> (usize, usize) {
    let on = |x: usize, y: usize| faces[y * SIDE + x] == Some(face);
    let mut across = 0;
    let mut down = 0;
    for y in 0..SIDE {
        for x in 0..SIDE {
            across += usize::from(x + 1 < SIDE && on(x, y) != on(x + 1, y));
            down += usize::from(y + 1 < SIDE && on(x, y) != on(x, y + 1));
        }
    }
    (across, down)
}

/// How much more the X faces' stripes run down the screen than across it, and the Y faces'
/// across than down: (changes along rows / changes along columns for X, the inverse for Y).
fn stripe_turns(faces: &[Option<usize>]) -> (f64, f64) {
    let sum = |fs: [usize; 2]| {
        let [a, b] = fs.map(|f| stripes(faces, f));
        ((a.0 + b.0) as f64, (a.1 + b.1) as f64)
    };
    let ((x_across, x_down), (y_across, y_down)) = (sum([0, 1]), sum([2, 3]));
    println!("X faces: {x_across} changes across, {x_down} down; Y faces: {y_across} across, {y_down} down");
    (x_across / x_down, y_down / y_across)
}

#[test]
fn flat_normals_show_the_plus_z_face_everywhere() {
    let unchanged = faces(&clean(&[]));
    let flat = faces(&clean(&["flat-normals"]));
    // A flat normal (0, 0, 1) reflects E = (-x, -y, 2) to R = (x, y, 2): |z| is the largest
    // component at every pixel, so the lookup is on +Z (face 4).
    assert_eq!(count(&flat, 4), flat.len(), "every pixel on +Z");
    assert!(
        count(&unchanged, 4) < unchanged.len() * 9 / 10,
        "the bumps show other faces"
    );
}

#[test]
fn swapped_rows_turn_the_stripes_by_a_quarter_turn() {
    // The normal map tilts x with s (columns) and y with t (rows): the X faces are striped
    // down the screen, the Y faces across it. Swapping rows 1 and 2 makes N'x follow t and
    // N'y follow s, so each turns by 90°. Measured 2.2 each way on lavapipe; 1.5 leaves room
    // for the face edges a driver's filtering moves by a pixel.
    let (x, y) = stripe_turns(&faces(&clean(&[])));
    assert!(
        x > 1.5 && y > 1.5,
        "unchanged: X down {x:.2}x, Y across {y:.2}x"
    );
    let (x, y) = stripe_turns(&faces(&clean(&["swap-rows"])));
    assert!(
        x < 1.0 / 1.5 && y < 1.0 / 1.5,
        "swapped: X down {x:.2}x, Y across {y:.2}x"
    );
}

#[test]
fn no_expansion_leans_every_normal_to_plus_x_plus_y() {
    let unchanged = faces(&clean(&[]));
    let raw = faces(&clean(&["no-expand"]));
    // n = c is in [0, 1]^3, about (0.5, 0.5, 1): N'.E > 0 and N' leans to +x and +y, so R is
    // pulled off -X, -Y and -Z everywhere.
    for (face, name) in [(1, "-X"), (3, "-Y"), (5, "-Z")] {
        assert_eq!(count(&raw, face), 0, "no pixel on {name}");
    }
    assert!(count(&unchanged, 1) > 0 && count(&unchanged, 3) > 0);
    assert!(
        count(&raw, 0) + count(&raw, 2) > raw.len() / 2,
        "mostly +X and +Y"
    );
}

#[test]
fn a_constant_eye_vector_makes_a_flat_mirror_one_colour() {
    let flat = clean(&["flat-normals"]);
    let both = clean(&["flat-normals", "constant-eye"]);
    // R = 2 (N.E) N / (N.N) - E is the same at every pixel when N and E are: one texel blend.
    // One step: the interpolated E is the same constant only up to the rounding of the
    // barycentric weights, which may move a filter weight across a rounding boundary.
    let within = |rgba: &[u8], step: u8| {
        rgba.chunks_exact(4)
            .all(|p| (0..4).all(|i| p[i].abs_diff(rgba[i]) <= step))
    };
    assert!(within(&both, 1), "one colour");
    assert!(!within(&flat, 1), "E makes the flat mirror's picture");
}

/// The run's exit status and the validation messages it printed, one a line.
fn messages(exercises: &[&str]) -> (Option<i32>, Vec<String>) {
    let run = hello(exercises);
    assert!(!stdout(&run).contains("\n0 validation messages"));
    let lines = stderr(&run)
        .lines()
        .filter(|l| l.starts_with("validation "))
        .map(str::to_owned)
        .collect();
    (run.output.status.code(), lines)
}

#[test]
fn a_removed_barrier_leaves_the_normal_map_in_the_wrong_layout() {
    let (status, lines) = messages(&["no-upload-barrier"]);
    assert_eq!(status, Some(1), "{lines:#?}");
    // Without the barrier the image never leaves TRANSFER_DST_OPTIMAL, and the draw samples
    // it as SHADER_READ_ONLY_OPTIMAL. The layer of Debian 12 names it in the descriptor's
    // VUID, the current one in the draw's; the former adds synchronization validation's
    // SYNC-HAZARD-READ-AFTER-WRITE, the latter stops at the first error of a command.
    assert!(
        lines
            .iter()
            .any(|l| l.contains("imageLayout-00344]") && l.contains("[normal map]")),
        "{lines:#?}"
    );
}

#[test]
fn a_barrier_that_waits_for_nothing_is_a_hazard_only_synchronization_validation_sees() {
    let (status, lines) = messages(&["no-upload-wait"]);
    assert_eq!(status, Some(1), "{lines:#?}");
    // The layouts are all right, so core validation is silent: the layout change, a write,
    // is not ordered after the copy's write.
    assert!(
        lines
            .iter()
            .all(|l| l.contains("[SYNC-HAZARD-WRITE-AFTER-WRITE]")),
        "only the hazard: {lines:#?}"
    );
    assert!(
        lines.iter().any(|l| l.contains("[normal map]")),
        "{lines:#?}"
    );
}

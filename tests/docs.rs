//! The docs define each status, stage and flag once, and these tests hold them to the code: a
//! status, a stage a Fail can name, or a `conform` / `bench` flag the code has and the docs
//! lack (or the docs have and the code lacks) fails here, as does a flag without help text.

use crate::common;

use reflectbump::conform::{Status, FAILING_STAGES};

fn doc(path: &str) -> String {
    std::fs::read_to_string(common::repo_dir(path)).unwrap()
}

/// The first cells of the markdown table that follows the line `header`, unquoted.
fn first_cells(text: &str, header: &str) -> Vec<String> {
    common::table_rows(text, header)
        .into_iter()
        .map(|row| common::first_cell(row).trim_matches('`').to_string())
        .collect()
}

#[test]
fn every_status_and_its_success_rule_is_the_codes() {
    let text = doc("docs/conformance.md");
    let rows = common::table_rows(&text, "| status |");
    let documented = first_cells(&text, "| status |");
    let names: Vec<&str> = Status::NAMED.iter().map(|s| s.name()).collect();
    assert_eq!(
        documented, names,
        "the status table lists the code's statuses in order"
    );
    for (row, status) in rows.iter().zip(Status::NAMED) {
        let success = row.trim_end().trim_end_matches('|').trim().ends_with("yes");
        assert_eq!(
            success,
            status.is_success(),
            "{status}: the table's success column and Status::is_success differ"
        );
    }
}

#[test]
fn every_stage_a_fail_can_name_is_documented() {
    let text = doc("docs/conformance.md");
    let documented = first_cells(&text, "| stage |");
    assert_eq!(
        documented, FAILING_STAGES,
        "the stage table is the code's list, in order"
    );
    let readme = doc("README.md");
    for stage in FAILING_STAGES {
        assert!(
            readme.contains(&format!("`{stage}`")),
            "README lacks stage {stage:?}"
        );
    }
}

/// The `--flag`s of `reflectbump SUBCOMMAND --help`, each with whether help text follows it.
fn flags(subcommand: &str) -> Vec<(String, bool)> {
    let out = common::binary()
        .args([subcommand, "--help"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = help.lines().collect();
    let mut found = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let Some(flag) = trimmed
            .split([' ', ','])
            .find(|w| w.starts_with("--") && w.len() > 2)
        else {
            continue;
        };
        // An option line is indented at most 6 columns; its help text is indented 10.
        if !trimmed.starts_with('-') || line.len() - trimmed.len() > 6 {
            continue;
        }
        // clap's long help puts the text on the next, more indented line.
        let described = lines
            .get(i + 1)
            .is_some_and(|next| next.starts_with("          ") && !next.trim().is_empty());
        found.push((flag.to_string(), described));
    }
    found
}

#[test]
fn every_conform_and_bench_flag_has_help_and_is_documented() {
    let conform_docs = doc("docs/conformance.md") + &doc("docs/ci.md") + &doc("README.md");
    let bench_docs = doc("docs/bench.md");
    for (subcommand, docs) in [("conform", &conform_docs), ("bench", &bench_docs)] {
        let flags = flags(subcommand);
        assert!(flags.len() > 8, "{subcommand}: {} flags read", flags.len());
        for (flag, described) in flags {
            if flag == "--help" {
                continue;
            }
            assert!(described, "{subcommand} {flag} has no help text");
            assert!(
                docs.contains(&format!("`{flag}")),
                "{subcommand} {flag} is in --help but not in its docs"
            );
        }
    }
}

#[test]
fn the_optional_features_are_the_same_everywhere() {
    let out = common::binary()
        .args(["conform", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8(out.stdout).unwrap();
    let conformance = doc("docs/conformance.md");
    for feature in reflectbump::vk::device::OPTIONAL_FEATURES {
        assert!(
            help.contains(feature),
            "--disable-feature's help lacks {feature}"
        );
        assert!(
            conformance.contains(feature),
            "docs/conformance.md lacks {feature}"
        );
    }
}

/// docs/walkthrough.md's two step tables name functions that exist: the example's in
/// crates/hello-reflect/src/hello_reflect.rs, each library one in the file named before it.
#[test]
fn the_walkthrough_names_functions_that_exist() {
    let text = doc("docs/walkthrough.md");
    let example = doc("crates/hello-reflect/src/hello_reflect.rs");
    let defines = |source: &str, name: &str| {
        let name = name.rsplit("::").next().unwrap();
        source.contains(&format!("fn {name}("))
            || source.contains(&format!("fn {name}<"))
            || source.contains(&format!("struct {name}"))
    };
    let mut checked = 0;
    let steps = common::table_rows(&text, "| step | function |");
    assert_eq!(steps.len(), 13, "one row per step");
    for row in steps {
        let cells: Vec<&str> = row.split('|').collect();
        for name in cells[2].split('`').skip(1).step_by(2) {
            assert!(defines(&example, name), "hello_reflect.rs has no {name}");
            checked += 1;
        }
    }
    let library = common::table_rows(&text, "| step | library |");
    assert_eq!(library.len(), 13, "one row per step");
    for row in library {
        let cells: Vec<&str> = row.split('|').collect();
        // "src/a.rs `f`, `g`; src/b.rs `h`": each name in the file before it.
        for part in cells[2].split(';') {
            let part = part.trim();
            let Some(path) = part.split_whitespace().find(|w| w.ends_with(".rs")) else {
                continue;
            };
            let source = doc(path);
            for name in part.split('`').skip(1).step_by(2) {
                if name == "Drop" || name.starts_with("Drop for ") {
                    continue;
                }
                assert!(defines(&source, name), "{path} has no {name}");
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "{checked} names checked");
}

/// docs/technique.md's worked example, recomputed by the model: the block must be what the
/// model's exact stage values and the cube table give, digit for digit.
#[test]
fn technique_worked_example() {
    use model::program::Technique;
    use model::texture::{face_coords, select_face, CubeMap, NormalFormat, TexelFormat, Texture2d};
    use model::{fragment, FragmentInputs, Params, Precision, Textures};

    let texel = [128u8, 218, 218];
    let normal_map = Texture2d {
        width: 1,
        height: 1,
        format: TexelFormat::Rgba8Unorm,
        bytes: vec![texel[0], texel[1], texel[2], 255],
    };
    let cube = CubeMap::procedural(8);
    let answer = fragment(&FragmentInputs {
        program: Params::new(Technique::Reflect, NormalFormat::Rgb8),
        textures: Textures::reflect(&normal_map, &cube),
        coordinates: [
            [0.5, 0.5, 0.0, 1.0],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 2.0],
        ],
        precision: Precision::for_device(8, 8),
    });
    let x = &answer.exact;
    let v = |a: [f64; 3]| format!("({:.5}, {:.5}, {:.5})", a[0], a[1], a[2]);
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let length = |a: [f64; 3]| dot(a, a).sqrt();
    let face = select_face(x.r);
    assert_eq!(face, 2, "+Y");
    let [s, t] = face_coords(face, x.r);
    let block = format!(
        "c  = ({}, {}, {})                       the texel, RGB8
n  = 2c/255 - 1                            = {}
A  = I                                     the quad: C = I, M = I, S = [T B N] = I
N' = A n                                   = {}
E  = -p = (0, 0, 2)                        p = (0, 0, -2), the screen centre
N'.E = {:.5}, N'.N' = {:.5}
R  = 2 (N'.E)/(N'.N') N' - E               = {}, |R| = {:.5} = |E|
face +Y: (s, t) = ((Rx/|Ry| + 1)/2, (Rz/|Ry| + 1)/2) = ({s:.5}, {t:.5})",
        texel[0],
        texel[1],
        texel[2],
        v(x.n),
        v(x.n_prime),
        dot(x.n_prime, x.e),
        dot(x.n_prime, x.n_prime),
        v(x.r),
        length(x.r),
    );
    assert_eq!(x.e, [0.0, 0.0, 2.0]);
    assert!(
        (length(x.r) - 2.0).abs() < 1e-12,
        "a reflection keeps E's length"
    );
    let page = doc("docs/technique.md");
    assert!(
        page.contains(&block),
        "docs/technique.md's worked example should read:\n{block}"
    );
}

/// docs/conformance.md's tolerance table is the model's table of the spec's freedoms, and its
/// retry order is the verdict's.
#[test]
fn the_tolerance_table_is_the_freedoms_table() {
    let text = doc("docs/conformance.md");
    let begin =
        "<!-- freedoms table: generated by texture_shader_model::freedoms::markdown_table() -->\n";
    let end = "<!-- end of freedoms table -->";
    let from = text.find(begin).expect("the table's opening marker") + begin.len();
    let to = text[from..].find(end).expect("the table's closing marker") + from;
    assert_eq!(
        &text[from..to],
        model::freedoms::markdown_table(),
        "docs/conformance.md's table differs from freedoms::markdown_table(): paste its output"
    );
    let order = model::RELAXABLE.map(|r| format!("{r:?}")).join(", ");
    assert!(
        text.contains(&format!("in the order\n{order}"))
            || text.contains(&format!("in the order {order}")),
        "the retry order is {order}"
    );
}

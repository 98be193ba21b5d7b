//! deqp-runner's conventions: case names that reach gtest-runner whole, the selection options
//! against gtest-runner's own on the same files, baselines either runner reads, and the rules
//! that turn an outcome and a baseline into results.csv's word.

use crate::common;
use common::{binary, results, tempdir};

use std::path::{Path, PathBuf};
use std::process::Command;

use reflectbump::conform::{self, CaseResult, Expectations, RunVerdict, RunnerStatus, Status};

/// deqp-runner 0.24's gtest-runner, which `bash .ci/install-deps` installs.
pub fn gtest_runner() -> Command {
    let installed = std::env::var_os("HOME")
        .map(|h| PathBuf::from(h).join(".cargo/bin/gtest-runner"))
        .filter(|p| p.exists());
    let exe = installed.unwrap_or_else(|| PathBuf::from("gtest-runner"));
    let probe = Command::new(&exe).arg("--version").output();
    assert!(
        probe.is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("0.24.0")),
        "gtest-runner 0.24.0 is missing: `bash .ci/install-deps` installs it \
         (cargo install deqp-runner --version 0.24.0 --locked)"
    );
    Command::new(exe)
}

/// gtest-runner's reading of a `--gtest_list_tests` listing (src/gtest_command.rs
/// `parse_test_list`, its two regexes).
fn as_gtest_runner_reads(listing: &str) -> Vec<String> {
    let group = regex::Regex::new(r"(\S*\.)").unwrap();
    let test = regex::Regex::new(r"\s+(\S+)").unwrap();
    let mut suite = String::new();
    let mut names = Vec::new();
    for line in listing.lines() {
        if let Some(c) = group.captures(line) {
            suite = c[1].to_string();
        } else {
            names.push(format!("{suite}{}", &test.captures(line).unwrap()[1]));
        }
    }
    names
}

#[test]
fn every_case_name_reaches_gtest_runner_whole() {
    let cases = conform::case_tree(256, 256);
    let mut names: Vec<String> = cases.iter().map(|c| c.name.clone()).collect();
    // A scene file's free matrix puts `_` and `.` in one segment; the old mapping turned
    // `matrix-0.25_0_0_0.25` into `matrix-0.25.0.0.0.25`.
    names.push("offset.vertices.dsdt8.linear.32.matrix-0.25_0_0_0.25".into());
    names.push("reflect.torus.hilo16.linear.256".into());
    let listing = conform::gtest_list(names.iter().map(String::as_str));
    assert_eq!(as_gtest_runner_reads(&listing), names);
    let mut unique = names.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), names.len() - 1, "names are unique");
}

fn names(cases: Vec<conform::Case>) -> Vec<String> {
    cases.into_iter().map(|c| c.name).collect()
}

#[test]
fn shards_and_fractions_cover_every_case_exactly_once() {
    let all = names(conform::case_tree(64, 64));
    let mut sorted_all = all.clone();
    sorted_all.sort();
    for n in [1, 2, 3, 7] {
        for by_fraction in [false, true] {
            let mut seen = Vec::new();
            for k in 1..=n {
                let s = match by_fraction {
                    true => conform::Selection {
                        fraction: n,
                        fraction_start: k,
                        ..Default::default()
                    },
                    false => conform::Selection {
                        shard: Some((k, n)),
                        ..Default::default()
                    },
                };
                let part = names(s.select(conform::case_tree(64, 64)).unwrap());
                // The run keeps the tree's order whatever the shuffle picked.
                let in_order: Vec<&String> = all.iter().filter(|c| part.contains(c)).collect();
                assert_eq!(part.iter().collect::<Vec<_>>(), in_order);
                seen.extend(part);
            }
            seen.sort();
            assert_eq!(seen, sorted_all, "{n} parts, fraction {by_fraction}");
        }
    }
    assert!(conform::parse_shard("0/3").is_err() && conform::parse_shard("4/3").is_err());
    assert_eq!(conform::parse_shard("2/3"), Ok((2, 3)));
    let listed = |s: conform::Selection| s.listed(conform::case_tree(64, 64));
    let quad = listed(conform::Selection {
        filter: Some("^reflect\\.quad".into()),
        exclude: vec!["nearest".into()],
        ..Default::default()
    })
    .unwrap();
    assert!(!quad.is_empty());
    assert!(quad
        .iter()
        .all(|c| c.name.starts_with("reflect.quad") && !c.name.contains("nearest")));
    let bad = listed(conform::Selection {
        filter: Some("(".into()),
        ..Default::default()
    });
    assert!(bad.is_err());
}

fn result(name: &str, status: Status) -> CaseResult {
    CaseResult::without_figures(name, status, String::new())
}

#[test]
fn baselines_follow_deqp_runners_rules() {
    use RunnerStatus as R;
    let dir = tempdir("baseline");
    let path = dir.join("failures.csv");
    // Both runners' words, a results.csv line with its duration, and a comment.
    std::fs::write(
        &path,
        "# known\na.b,Fail\nc.d,Crash,0.5\ne.f,QualityWarning\ng.h,Timeout\n",
    )
    .unwrap();
    let expected = Expectations {
        baseline: conform::read_baseline(&path).unwrap(),
        flakes: None,
    };
    assert_eq!(expected.baseline["e.f"], R::Warn);
    // deqp-runner's `with_baseline`, row by row (src/runner_results.rs).
    let word = |name: &str, s: Status| expected.status_of(&result(name, s));
    assert_eq!(word("a.b", Status::Fail), R::ExpectedFail);
    assert_eq!(word("a.b", Status::ResourceError), R::ExpectedFail);
    assert_eq!(
        word("a.b", Status::Pass),
        R::UnexpectedImprovement(conform::Outcome::Pass)
    );
    assert_eq!(word("a.b", Status::Crash), R::Crash);
    assert_eq!(
        word("c.d", Status::Fail),
        R::UnexpectedImprovement(conform::Outcome::Fail)
    );
    assert_eq!(word("c.d", Status::Crash), R::ExpectedFail);
    assert_eq!(word("e.f", Status::QualityWarning), R::ExpectedFail);
    assert_eq!(word("e.f", Status::Pass), R::Pass);
    assert_eq!(word("g.h", Status::Timeout), R::ExpectedFail);
    assert_eq!(word("x.y", Status::NotSupported), R::Skip);
    assert_eq!(word("x.y", Status::Flake), R::Flake);
    let run = |a, c| {
        vec![
            result("a.b", a),
            result("c.d", c),
            result("x.y", Status::Pass),
        ]
    };
    let verdict = |a, c| conform::verdict(&run(a, c), &expected);
    assert_eq!(verdict(Status::Fail, Status::Crash), RunVerdict::Good);
    assert_eq!(
        verdict(Status::Timeout, Status::Crash),
        RunVerdict::Regression
    );
    assert_eq!(
        verdict(Status::Pass, Status::Crash),
        RunVerdict::UnexpectedImprovement
    );
    let flaky = Expectations {
        flakes: Some(regex::RegexSet::new(["^a\\.b$"]).unwrap()),
        ..Default::default()
    };
    assert_eq!(flaky.status_of(&result("a.b", Status::Fail)), R::KnownFlake);

    for (text, says) in [
        ("a.b,Broken\n", "not a status"),
        ("a.b,Fail\na.b,Pass\n", "listed twice"),
        ("a.b\n", "expected `test,status`"),
    ] {
        std::fs::write(&path, text).unwrap();
        let e = format!("{:#}", conform::read_baseline(&path).unwrap_err());
        assert!(
            e.contains(says) && (e.contains(":1:") || e.contains(":2:")),
            "{e}"
        );
    }
}

#[test]
fn skips_and_flakes_files_read_as_deqp_runner_reads_them() {
    let dir = tempdir("patterns");
    let file = dir.join("skips.txt");
    // A literal name's dots are escaped; a regex is taken as it is; `#` lines are comments.
    std::fs::write(&file, "# slow\nreflect.quad\n^offset\\.torus\n\n").unwrap();
    let set = conform::read_patterns(std::slice::from_ref(&file), "--skips")
        .unwrap()
        .unwrap();
    assert!(set.is_match("reflect.quad.rgb8.linear.32"));
    assert!(
        !set.is_match("reflectXquad.rgb8"),
        "the literal's dot is no wildcard"
    );
    assert!(set.is_match("offset.torus.dsdt8.linear.32"));
    assert!(
        !set.is_match("per-vertex.offset.torus"),
        "anchored where the line says so"
    );
    std::fs::write(&file, "reflect.quad.rgb8.linear.32,Fail\n").unwrap();
    let e = format!(
        "{:#}",
        conform::read_patterns(&[file], "--skips").unwrap_err()
    );
    assert!(e.contains("is this a baseline"), "{e}");
}

/// A caselist of quick cases, and skips and flakes files over it, in `dir`.
pub fn selection_files(dir: &Path) -> [PathBuf; 3] {
    let cases: Vec<String> = names(conform::case_tree(32, 32))
        .into_iter()
        .filter(|n| {
            regex::Regex::new(r"^(reflect|offset|per-vertex)\.quad\.")
                .unwrap()
                .is_match(n)
        })
        .take(16)
        .collect();
    assert_eq!(cases.len(), 16);
    let files = [
        dir.join("caselist.txt"),
        dir.join("skips.txt"),
        dir.join("flakes.txt"),
    ];
    std::fs::write(&files[0], cases.join("\n") + "\n").unwrap();
    std::fs::write(
        &files[1],
        "# skipped\nrgb8.nearest\ndsdt8.nearest\nhilo8.nearest\n",
    )
    .unwrap();
    std::fs::write(&files[2], "offset\\.quad\\..*large-bumps\n").unwrap();
    files
}

fn run(cmd: &mut Command) -> std::process::Output {
    let out = cmd.output().unwrap();
    eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    out
}

/// (name, word) of results.csv, sorted.
fn words(dir: &Path) -> Vec<(String, String)> {
    let mut r = results(dir);
    r.sort();
    r
}

/// The same files give the same cases and the same words through both runners; LP_PERF=
/// no_linear makes some of them fail, so the flakes file has failures to turn KnownFlake.
#[test]
fn a_selection_runs_the_cases_gtest_runner_runs() {
    let dir = tempdir("deqp-select");
    let [caselist, skips, flakes] = selection_files(&dir);
    let file_opts = [
        format!("--skips={}", skips.display()),
        format!("--flakes={}", flakes.display()),
    ];
    let binary_opts = [
        "--validation".to_string(),
        "conform".into(),
        "--size=32x32".into(),
        format!("--caselist={}", caselist.display()),
    ];
    let mut seen = std::collections::BTreeSet::new();
    for fraction in [
        ["--fraction=2", "--fraction-start=1"],
        ["--fraction=3", "--fraction-start=2"],
    ] {
        let (ours, theirs) = (dir.join("ours"), dir.join("theirs"));
        let native = run(binary()
            .args(&binary_opts)
            .args(&file_opts)
            .args(fraction)
            .arg(format!("--out={}", ours.display()))
            .env("LP_PERF", "no_linear"));
        let gtest = run(gtest_runner()
            .args(["run", "--jobs=2"])
            .arg(format!("--gtest={}", env!("CARGO_BIN_EXE_reflectbump")))
            .arg(format!("--output={}", theirs.display()))
            .args(&file_opts)
            .args(fraction)
            .arg("--")
            .args(&binary_opts)
            .arg(format!("--out={}", theirs.join("artefacts").display()))
            .env("LP_PERF", "no_linear"));
        let got = words(&ours);
        assert_eq!(got, words(&theirs), "{fraction:?}");
        assert_eq!(native.status.code(), gtest.status.code(), "{fraction:?}");
        assert!(got.len() >= 5, "{got:?}");
        seen.extend(got.into_iter().map(|(_, w)| w));
    }
    // Between them the two fractions hold a skip, a known flake, a failure and a pass.
    for w in ["Skip", "KnownFlake", "Fail", "Pass"] {
        assert!(seen.contains(w), "{w}: {seen:?}");
    }
}

/// A baseline the native runner wrote passes unchanged through gtest-runner; the run leaves
/// run.json, index.html, and a log.txt for each case that does not pass.
#[test]
fn a_native_baseline_passes_unchanged_through_gtest_runner() {
    let dir = tempdir("deqp-baseline");
    let [caselist, ..] = selection_files(&dir);
    let opts = [
        "--validation".to_string(),
        "conform".into(),
        "--size=32x32".into(),
        format!("--caselist={}", caselist.display()),
    ];
    let first = dir.join("first");
    let out = run(binary()
        .args(&opts)
        .arg(format!("--out={}", first.display()))
        .env("LP_PERF", "no_linear"));
    assert_eq!(out.status.code(), Some(1));
    let baseline = first.join("failures.csv");
    let failing: Vec<String> = std::fs::read_to_string(&baseline)
        .unwrap()
        .lines()
        .map(|l| l.split(',').next().unwrap().to_string())
        .collect();
    assert!(failing.len() >= 5, "{failing:?}");
    for name in &failing {
        let log = std::fs::read_to_string(first.join(name).join("log.txt")).unwrap();
        assert!(
            log.contains("re-run: reflectbump") && log.contains("== pixel.json"),
            "{log}"
        );
    }
    let run_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(first.join("run.json")).unwrap()).unwrap();
    assert_eq!(run_json["cases"], 16);
    assert_eq!(run_json["environment"]["LP_PERF"], "no_linear");
    assert_eq!(
        run_json["tool"]["commit"].as_str().unwrap().len(),
        40,
        "{run_json}"
    );
    assert!(
        run_json["validation_layer"]["spec_version"].is_string(),
        "{run_json}"
    );
    assert!(first.join("index.html").is_file());

    let theirs = dir.join("theirs");
    let gtest = run(gtest_runner()
        .args(["run", "--jobs=2"])
        .arg(format!("--gtest={}", env!("CARGO_BIN_EXE_reflectbump")))
        .arg(format!("--output={}", theirs.display()))
        .arg(format!("--baseline={}", baseline.display()))
        .arg("--")
        .args(&opts)
        .arg(format!("--out={}", theirs.join("artefacts").display()))
        .env("LP_PERF", "no_linear"));
    assert_eq!(
        gtest.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&gtest.stdout)
    );
    let again = dir.join("again");
    let native = run(binary()
        .args(&opts)
        .arg(format!("--baseline={}", baseline.display()))
        .arg(format!("--out={}", again.display()))
        .env("LP_PERF", "no_linear"));
    assert_eq!(native.status.code(), Some(0));
    assert_eq!(words(&again), words(&theirs));
    let expected_fails = words(&again)
        .into_iter()
        .filter(|(_, w)| w == "ExpectedFail")
        .count();
    assert_eq!(expected_fails, failing.len());
}

#[test]
fn bad_selection_files_name_the_problem() {
    let dir = tempdir("deqp-bad");
    let list = dir.join("list.txt");
    std::fs::write(&list, "reflect.quad.rgb8.linear.32\nno.such.case\n").unwrap();
    let bad_regex = dir.join("skips.txt");
    std::fs::write(&bad_regex, "(\n").unwrap();
    let missing = dir.join("missing.txt");
    for (args, says) in [
        (
            vec![format!("--caselist={}", list.display())],
            "list.txt:2: no case named \"no.such.case\"",
        ),
        (
            vec![format!("--caselist={}", missing.display())],
            "cannot read",
        ),
        (vec![format!("--skips={}", bad_regex.display())], "--skips"),
        (vec!["--include-tests=(".into()], "--include-tests"),
        (vec!["--fraction=0".into()], "--fraction"),
        (
            vec![format!("--baseline={}", list.display())],
            "expected `test,status`",
        ),
    ] {
        let out = binary()
            .args([
                "conform",
                "--size=32x32",
                "--filter=^reflect\\.quad\\.rgb8\\.linear\\.32$",
            ])
            .args(&args)
            .arg(format!("--out={}", dir.join("out").display()))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

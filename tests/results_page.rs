//! The results page in a real browser, and `reflectbump report`: the page of a run with
//! failures as headless Chromium renders it, and the comparison of a run with a planted bug
//! against a clean one.

use crate::common;
use crate::deqp::selection_files;
use crate::plant;
use common::{binary, results, tempdir};

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

/// Debian's `chromium`, which `bash .ci/install-deps` installs.
fn chromium() -> Command {
    let found = Command::new("chromium").arg("--version").output();
    assert!(
        found.is_ok_and(|o| o.status.success()),
        "chromium is missing: `bash .ci/install-deps` installs Debian's chromium package"
    );
    let mut cmd = Command::new("chromium");
    // Root in a container has no sandbox to drop into; the page is our own file.
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--hide-scrollbars",
    ]);
    cmd
}

fn text_of(dom: &str, id: &str) -> String {
    let re = regex::Regex::new(&format!(r#"id="{id}">([^<]*)<"#)).unwrap();
    re.captures(dom)
        .unwrap_or_else(|| panic!("no #{id} in the rendered page"))[1]
        .to_string()
}

#[test]
fn the_page_of_a_failing_run_renders_in_chromium() {
    let dir = tempdir("page");
    let [caselist, ..] = selection_files(&dir);
    let out = dir.join("run");
    let status = binary()
        .args(["--validation", "conform", "--size=32x32"])
        .arg(format!("--caselist={}", caselist.display()))
        .arg(format!("--out={}", out.display()))
        .env("LP_PERF", "no_linear")
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(1));
    let page = out.join("index.html");
    let url = format!("file://{}", page.display());
    let dom = chromium()
        .args(["--virtual-time-budget=5000", "--dump-dom", &url])
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&dom.stdout).into_owned();
    // Every image loaded, and there are images: the page's script counts them at `load`.
    let (loaded, total) = (
        text_of(&dom, "images-loaded"),
        text_of(&dom, "images-total"),
    );
    assert_eq!(loaded, total, "images that did not load");
    let words = results(&out);
    let failing: Vec<&str> = words
        .iter()
        .filter(|(_, w)| w == "Fail")
        .map(|(n, _)| n.as_str())
        .collect();
    assert!(!failing.is_empty());
    for case in &failing {
        for image in ["result.png", "reference.png", "error-mask.png"] {
            assert!(
                dom.contains(&format!("src=\"{case}/{image}\"")),
                "{case}/{image}"
            );
        }
        assert!(
            dom.contains(&format!("href=\"{case}/log.txt\"")),
            "{case} log link"
        );
    }
    assert!(total.parse::<usize>().unwrap() >= 3 * failing.len());
    // The counts on the page are results.csv's.
    let mut counts = std::collections::BTreeMap::new();
    for (_, w) in &words {
        *counts.entry(w.as_str()).or_insert(0) += 1;
    }
    let said: Vec<String> = counts.iter().map(|(w, n)| format!("{w} {n}")).collect();
    assert!(
        dom.contains(&format!("{} cases: {}", words.len(), said.join(", "))),
        "counts"
    );
    assert_eq!(text_of(&dom, "rows-shown"), words.len().to_string());
    // The failing rows come first.
    let first_row = dom.find("<tr class=\"case").unwrap();
    assert!(dom[first_row..].starts_with("<tr class=\"case bad\""));

    let shot = dir.join("shot.png");
    let status = chromium()
        .args(["--window-size=1000,1400"])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(&url)
        .status()
        .unwrap();
    assert!(status.success());
    let img = image::open(&shot).unwrap().to_rgb8();
    let colours: BTreeSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    // A blank page is one colour; text and the frames give hundreds (measured: 3633).
    assert!(
        colours.len() > 100,
        "{} colours in the screenshot",
        colours.len()
    );

    // `report OUT` writes the same page again from run.json and cases.json.
    let before = std::fs::read(&page).unwrap();
    std::fs::remove_file(&page).unwrap();
    let status = binary().arg("report").arg(&out).status().unwrap();
    assert_eq!(status.code(), Some(0));
    assert_eq!(std::fs::read(&page).unwrap(), before);
    let bad = binary()
        .arg("report")
        .arg(dir.join("nothing"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--out folder"));
}

fn conform(out: &Path, spirv: Option<&Path>) {
    let mut cmd = binary();
    cmd.args(["--validation", "conform", "--size=32x32"])
        .arg(r"--filter=^(reflect|offset|per-vertex)\.quad\.[a-z0-9]+\.linear\.32$")
        .arg(format!("--out={}", out.display()));
    if let Some(dir) = spirv {
        cmd.env("REFLECTBUMP_SPIRV_DIR", dir);
    }
    cmd.status().unwrap();
}

#[test]
fn report_names_exactly_the_cases_a_planted_bug_breaks() {
    let dir = tempdir("report");
    let spirv = dir.join("spirv");
    plant::compile(plant::variant("reflect-sign-flipped"), &spirv);
    let (old, new) = (dir.join("clean"), dir.join("planted"));
    conform(&old, None);
    conform(&new, Some(&spirv));
    let broken: BTreeSet<String> = results(&new)
        .into_iter()
        .filter(|(_, w)| w != "Pass")
        .map(|(n, _)| n)
        .collect();
    assert!(
        broken.iter().all(|n| n.starts_with("reflect.")),
        "{broken:?}"
    );
    assert!(broken.len() >= 3, "{broken:?}");
    assert!(
        results(&new).len() > broken.len(),
        "some cases do not read the bug"
    );

    let out = binary().arg("report").args([&old, &new]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    let named: BTreeSet<String> = text
        .lines()
        .filter_map(|l| l.strip_prefix("NewFailure"))
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .collect();
    assert_eq!(named, broken, "{text}");
    let page = std::fs::read_to_string(new.join("compare/index.html")).unwrap();
    for case in &broken {
        assert!(
            page.contains(&format!("src=\"../{case}/result.png\"")),
            "{case}"
        );
    }
    // The fix, read the other way round, is no regression.
    let back = binary().arg("report").args([&new, &old]).output().unwrap();
    let back_text = String::from_utf8_lossy(&back.stdout);
    assert_eq!(back.status.code(), Some(0), "{back_text}");
    assert_eq!(
        back_text.lines().filter(|l| l.starts_with("Fixed")).count(),
        broken.len()
    );
    let same = binary().arg("report").args([&old, &old]).output().unwrap();
    assert_eq!(same.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&same.stdout).contains("0 changes"));
}

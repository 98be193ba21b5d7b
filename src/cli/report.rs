//! `reflectbump report`: the results page of an existing run folder, or what changed between
//! two runs (new failures, fixes, flakes, figures that moved beyond their noise) as a page of
//! its own, exiting 1 when the newer run regressed.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

use reflectbump::conform::{self, CaseRecord, Page, Row};

#[derive(clap::Args)]
pub struct ReportArgs {
    /// A `conform --out` folder; with a second, the older run first.
    #[arg(value_name = "OUT", num_args = 1..=2, required = true)]
    runs: Vec<PathBuf>,
    /// Where the comparison's page goes (default: NEW/compare/).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

pub fn report_command(args: &ReportArgs) -> Result<u8> {
    match args.runs.as_slice() {
        [one] => rewrite_page(one),
        [old, new] => compare(old, new, args.out.as_deref()),
        _ => bail!("report takes one run folder, or two (OLD NEW)"),
    }
}

/// Writes OUT/index.html again from OUT's run.json and cases.json.
fn rewrite_page(dir: &Path) -> Result<u8> {
    let (info, records) = conform::read_run_files(dir)?;
    let page = Page {
        title: format!("reflectbump conform: {}", dir.display()),
        about: conform::about_run(&info),
        rows: conform::run_rows(&records),
    };
    conform::write_page(dir, &page)?;
    println!("{}", dir.join("index.html").display());
    Ok(0)
}

fn compare(old: &Path, new: &Path, out: Option<&Path>) -> Result<u8> {
    let (old_info, old_records) = conform::read_run_files(old)?;
    let (new_info, new_records) = conform::read_run_files(new)?;
    let changes = conform::compare_runs(&old_records, &new_records);
    let out = out.map_or_else(|| new.join("compare"), Path::to_path_buf);
    std::fs::create_dir_all(&out)?;
    for c in &changes {
        println!("{:14} {}  ({})", c.kind.name(), c.name, c.what);
    }
    let regressions = changes.iter().filter(|c| c.kind.is_regression()).count();
    println!(
        "{} changes between {} and {}: {regressions} regressions",
        changes.len(),
        old.display(),
        new.display()
    );
    let page = comparison_page(
        &changes,
        &new_records,
        (old, new),
        (&old_info, &new_info),
        &out,
    );
    conform::write_page(&out, &page)?;
    println!("page: {}", out.join("index.html").display());
    Ok(u8::from(regressions > 0))
}

fn comparison_page<'a>(
    changes: &[conform::Change],
    new_records: &'a [CaseRecord],
    (old, new): (&Path, &Path),
    (old_info, new_info): (&conform::RunInfo, &conform::RunInfo),
    out: &Path,
) -> Page<'a> {
    // The case folders are the newer run's, linked from wherever the page is written.
    let base = relative(out, new);
    let rows = changes
        .iter()
        .filter_map(|c| {
            let record = new_records.iter().find(|r| r.result.name == c.name)?;
            Some(Row {
                record,
                folder: format!("{base}{}", c.name),
                change: Some(format!("{}: {}", c.kind.name(), c.what)),
            })
        })
        .collect();
    let mut about = vec![format!(
        "{} changes from {} to {}",
        changes.len(),
        old.display(),
        new.display()
    )];
    about.push(format!(
        "older: {}",
        conform::about_run(old_info)[1..3].join("; ")
    ));
    about.push(format!(
        "newer: {}",
        conform::about_run(new_info)[1..3].join("; ")
    ));
    Page {
        title: format!("reflectbump report: {} -> {}", old.display(), new.display()),
        about,
        rows,
    }
}

/// `new` as seen from `page_dir`: `../` where the page is NEW/compare, else the path itself.
fn relative(page_dir: &Path, new: &Path) -> String {
    if page_dir.parent() == Some(new) {
        return "../".into();
    }
    match std::path::absolute(new) {
        Ok(p) => format!("{}/", p.display()),
        Err(_) => format!("{}/", new.display()),
    }
}

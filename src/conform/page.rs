//! `OUT/index.html`: a run (or the difference of two) as one page a person reads in a browser:
//! a row per case, the failing ones first, each with its images side by side and links to its
//! files; filters by status and technique. Self-contained: the images are the run's own files,
//! linked relatively, and the little script is inline (nothing is fetched from anywhere).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context as _, Result};

use super::run_info::{CaseRecord, RunInfo};
use super::RunnerStatus;

/// The images of a failing case, in the order they are shown.
const IMAGES: [&str; 3] = ["result.png", "reference.png", "error-mask.png"];
/// The files a case row links to, where they exist.
const LINKS: [&str; 7] = [
    "log.txt",
    "scene.toml",
    "minimal.toml",
    "command.txt",
    "pixel.json",
    "worst.json",
    "vertex.csv",
];

/// One row of the page.
pub struct Row<'a> {
    pub record: &'a CaseRecord,
    /// The folder holding the case's files, relative to the page (`<case>` or `new/<case>`).
    pub folder: String,
    /// The change against an older run, on a comparison page.
    pub change: Option<String>,
}

/// A page: its title, the lines that say what produced it, the rows.
pub struct Page<'a> {
    pub title: String,
    pub about: Vec<String>,
    pub rows: Vec<Row<'a>>,
}

/// What the run's run.json says of it, as the page's header lines.
pub fn about_run(info: &RunInfo) -> Vec<String> {
    let d = &info.device;
    let layer = info
        .validation_layer
        .as_ref()
        .map_or("off".to_string(), |l| {
            format!(
                "{} {} ({})",
                l.name, l.spec_version, l.implementation_version
            )
        });
    let counts: Vec<String> = info
        .counts
        .iter()
        .map(|(w, n)| format!("{w} {n}"))
        .collect();
    vec![
        format!("{} cases: {}", info.cases, counts.join(", ")),
        format!(
            "device: {} ({}), Vulkan {}",
            d.name, d.driver_info, d.api_version
        ),
        format!("validation layer: {layer}"),
        format!(
            "tool: {} {} ({}); wall time {:.1} s",
            info.tool.name, info.tool.version, info.tool.commit, info.wall_s
        ),
        format!("command: {}", info.command_line.join(" ")),
    ]
}

/// A run's rows: every case, the ones that fail the run first, then the other non-passes,
/// then the passes, each group by name.
pub fn run_rows(records: &[CaseRecord]) -> Vec<Row<'_>> {
    let mut rows: Vec<Row> = records
        .iter()
        .map(|r| Row {
            record: r,
            folder: r.result.name.clone(),
            change: None,
        })
        .collect();
    rows.sort_by_cached_key(|r| (rank(r.record), r.record.result.name.clone()));
    rows
}

fn rank(r: &CaseRecord) -> u8 {
    match RunnerStatus::parse(&r.runner_status) {
        Ok(s) if s.is_regression() => 0,
        Ok(s) if !s.is_success() => 1,
        Ok(RunnerStatus::Pass) => 3,
        _ => 2,
    }
}

/// Writes `dir/index.html`; the images and links point into `dir`.
pub fn write_page(dir: &Path, page: &Page) -> Result<()> {
    let html = render(dir, page);
    let path = dir.join("index.html");
    std::fs::write(&path, html).with_context(|| format!("write {}", path.display()))
}

fn render(dir: &Path, page: &Page) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{}</title>\n<style>{STYLE}</style></head>\n<body>\n<h1>{}</h1>\n",
        esc(&page.title),
        esc(&page.title)
    );
    for line in &page.about {
        let _ = writeln!(s, "<p class=\"about\">{}</p>", esc(line));
    }
    filters(&mut s, page);
    s.push_str(
        "<table id=\"cases\"><thead><tr><th>case</th><th>status</th><th>CTS status</th>\
         <th>stage</th><th>max_err</th><th>failed</th><th>detail</th></tr></thead>\n<tbody>\n",
    );
    for row in &page.rows {
        case_row(&mut s, dir, row);
    }
    let _ = write!(
        s,
        "</tbody></table>\n<p>images loaded: <span id=\"images-loaded\">0</span> of \
         <span id=\"images-total\">0</span>; rows shown: <span id=\"rows-shown\">{}</span></p>\n\
         <script>{SCRIPT}</script>\n</body></html>\n",
        page.rows.len()
    );
    s
}

/// The status and technique selectors, from the words and techniques on the page.
fn filters(s: &mut String, page: &Page) {
    let mut words: Vec<&str> = page
        .rows
        .iter()
        .map(|r| r.record.runner_status.as_str())
        .collect();
    words.sort();
    words.dedup();
    let mut techniques: Vec<&str> = page.rows.iter().map(|r| technique(r.record)).collect();
    techniques.sort();
    techniques.dedup();
    s.push_str("<p class=\"filters\">status <select id=\"status\"><option value=\"\">all</option>");
    for w in words {
        let _ = write!(s, "<option>{}</option>", esc(w));
    }
    s.push_str("</select> technique <select id=\"technique\"><option value=\"\">all</option>");
    for t in techniques {
        let _ = write!(s, "<option>{}</option>", esc(t));
    }
    s.push_str("</select></p>\n");
}

/// The first part of the dotted name: the technique (or `hard`, `sweep`, ...).
fn technique(r: &CaseRecord) -> &str {
    r.result.name.split('.').next().unwrap_or_default()
}

fn case_row(s: &mut String, dir: &Path, row: &Row) {
    let r = &row.record.result;
    let word = &row.record.runner_status;
    let class = match rank(row.record) {
        0 => "bad",
        1 | 2 => "odd",
        _ => "good",
    };
    let detail = match &row.change {
        Some(c) => format!("{c}; {}", r.detail),
        None => r.detail.clone(),
    };
    let _ = writeln!(
        s,
        "<tr class=\"case {class}\" data-status=\"{}\" data-technique=\"{}\"><td>{}</td>\
         <td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
        esc(word),
        esc(technique(row.record)),
        esc(&r.name),
        esc(word),
        esc(r.status.name()),
        esc(&r.failing_stage),
        r.max_error,
        r.failed_pixels,
        esc(&detail)
    );
    let case_dir = dir.join(&row.folder);
    let exists = |f: &str| case_dir.join(f).is_file();
    let mut files = String::new();
    for image in IMAGES.iter().filter(|f| exists(f)) {
        let _ = write!(files, "{}", figure(&row.folder, image));
    }
    // The probes of the stages the case's program has (the others hold nothing).
    for stage in r.stages.iter().map(|s| s.stage.as_str()) {
        let image = format!("{stage}-false-colour.png");
        if exists(&image) {
            let _ = write!(files, "{}", figure(&row.folder, &image));
        }
    }
    let links: Vec<String> = LINKS
        .iter()
        .filter(|f| exists(f))
        .map(|f| format!("<a href=\"{}/{f}\">{f}</a>", esc(&row.folder)))
        .collect();
    if files.is_empty() && links.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "<tr class=\"files\" data-for=\"{}\"><td colspan=\"7\"><div class=\"images\">{files}</div>\
         <p>{}</p></td></tr>",
        esc(&r.name),
        links.join(" ")
    );
}

fn figure(folder: &str, image: &str) -> String {
    format!(
        "<figure><img src=\"{}/{image}\" alt=\"{image}\"><figcaption>{image}</figcaption></figure>",
        esc(folder)
    )
}

/// HTML text and attribute escaping.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const STYLE: &str = "body{font:14px sans-serif;margin:1em}table{border-collapse:collapse}\
td,th{border:1px solid #ccc;padding:2px 6px;text-align:left;vertical-align:top}\
tr.bad td:nth-child(2){background:#f4a0a0}tr.odd td:nth-child(2){background:#f4e0a0}\
tr.good td:nth-child(2){background:#b8e6b8}.images{display:flex;flex-wrap:wrap;gap:8px}\
figure{margin:0}img{image-rendering:pixelated;width:200px;border:1px solid #888}\
.about{margin:2px 0;color:#333}";

/// The filters, and the count of images that loaded (the browser test reads it).
const SCRIPT: &str = r#"
function apply() {
  var st = document.getElementById('status').value;
  var te = document.getElementById('technique').value;
  var shown = 0;
  document.querySelectorAll('tr.case').forEach(function (tr) {
    var on = (!st || tr.dataset.status === st) && (!te || tr.dataset.technique === te);
    tr.style.display = on ? '' : 'none';
    var files = tr.nextElementSibling;
    if (files && files.classList.contains('files')) files.style.display = on ? '' : 'none';
    if (on) shown++;
  });
  document.getElementById('rows-shown').textContent = shown;
}
document.getElementById('status').addEventListener('change', apply);
document.getElementById('technique').addEventListener('change', apply);
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  document.getElementById('images-total').textContent = imgs.length;
  document.getElementById('images-loaded').textContent =
    imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
});
"#;

//! Which cases a run takes, with deqp-runner's options: a caselist, include and skip
//! patterns, flakes, and a fraction of the list after deqp-runner's own shuffle, so that a
//! selection here names the same cases as gtest-runner's with the same files.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _, Result};

use super::Case;

/// The options that choose a run's cases.
#[derive(Clone, Debug, Default)]
pub struct Selection {
    /// deqp's caselists: one case name a line; the run takes these, in this order.
    pub caselists: Vec<PathBuf>,
    /// A regex the names must match (ours; deqp-runner has `--include-tests`).
    pub filter: Option<String>,
    /// Regexes of cases left out of the list altogether (ours; a `--skips` case is still
    /// reported, as Skip).
    pub exclude: Vec<String>,
    /// deqp-runner's `--include-tests`: a case is run when it matches any of them.
    pub include: Vec<String>,
    /// deqp-runner's `--fraction N`: every N-th case of the shuffled list.
    pub fraction: usize,
    /// deqp-runner's `--fraction-start K`: from its K-th case (1-based).
    pub fraction_start: usize,
    /// The K-th of N interleaved parts of the selection, in list order (ours).
    pub shard: Option<(usize, usize)>,
}

impl Selection {
    /// The list a caselist, `--filter` and `--exclude` make, in caselist (else tree) order:
    /// what `--gtest_list_tests` shows gtest-runner, before its fraction and includes.
    pub fn listed(&self, all: Vec<Case>) -> Result<Vec<Case>> {
        let filter = match &self.filter {
            Some(f) => Some(
                regex::Regex::new(f)
                    .with_context(|| format!("--filter {f:?} is not a valid regex"))?,
            ),
            None => None,
        };
        let exclude = regex::RegexSet::new(&self.exclude)
            .context("an --exclude pattern is not a valid regex")?;
        let cases = match self.caselists.is_empty() {
            true => all,
            false => from_caselists(all, &self.caselists)?,
        };
        Ok(cases
            .into_iter()
            .filter(|c| filter.as_ref().is_none_or(|re| re.is_match(&c.name)))
            .filter(|c| !exclude.is_match(&c.name))
            .collect())
    }

    /// The listed cases deqp-runner would run: shuffled as its `split_tests_to_groups` does,
    /// every `fraction`-th from the `fraction_start`-th, those matching an `--include-tests`
    /// pattern; then the shard. The run keeps list order.
    pub fn select(&self, listed: Vec<Case>) -> Result<Vec<Case>> {
        let include = if self.include.is_empty() {
            None
        } else {
            Some(patterns(&self.include).context("compiling --include-tests")?)
        };
        let mut order: Vec<usize> = (0..listed.len()).collect();
        deqp_runner_shuffle(&mut order);
        let mut chosen: Vec<usize> = order
            .into_iter()
            .skip(self.fraction_start.max(1) - 1)
            .step_by(self.fraction.max(1))
            .filter(|&i| include.as_ref().is_none_or(|s| s.is_match(&listed[i].name)))
            .collect();
        chosen.sort_unstable();
        let mut keep = vec![false; listed.len()];
        let kept = match self.shard {
            Some((k, n)) => chosen.into_iter().skip(k - 1).step_by(n).collect(),
            None => chosen,
        };
        for i in kept {
            keep[i] = true;
        }
        Ok(listed
            .into_iter()
            .zip(keep)
            .filter_map(|(c, k)| k.then_some(c))
            .collect())
    }
}

/// deqp-runner 0.24's shuffle of the test list: rand 0.7's StdRng seeded with 32 bytes of
/// 0x3b, `SliceRandom::shuffle` (src/lib.rs `split_tests_to_groups`).
fn deqp_runner_shuffle(order: &mut [usize]) {
    use rand::seq::SliceRandom as _;
    use rand::SeedableRng as _;
    order.shuffle(&mut rand::rngs::StdRng::from_seed([0x3b; 32]));
}

/// The cases the caselists name, in their order; a name the tree lacks is an error.
fn from_caselists(all: Vec<Case>, files: &[PathBuf]) -> Result<Vec<Case>> {
    let mut by_name: std::collections::HashMap<String, Case> =
        all.into_iter().map(|c| (c.name.clone(), c)).collect();
    let mut out = Vec::new();
    for file in files {
        for (i, line) in read_lines(file)?.into_iter().enumerate() {
            let name = line.trim();
            if name.is_empty() || name.starts_with('#') {
                continue;
            }
            match by_name.remove(name) {
                Some(c) => out.push(c),
                None if out.iter().any(|c: &Case| c.name == name) => {}
                None => bail!(
                    "{}:{}: no case named {name:?} (see `reflectbump conform --list`)",
                    file.display(),
                    i + 1
                ),
            }
        }
    }
    Ok(out)
}

fn read_lines(path: &Path) -> Result<Vec<String>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(text.lines().map(str::to_string).collect())
}

/// A skips or flakes file's patterns as deqp-runner reads them.
pub fn read_patterns(files: &[PathBuf], option: &str) -> Result<Option<regex::RegexSet>> {
    if files.is_empty() {
        return Ok(None);
    }
    let mut lines = Vec::new();
    for f in files {
        lines.extend(read_lines(f)?);
    }
    let set = patterns(&lines).with_context(|| {
        let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
        format!("{option} {}", names.join(", "))
    })?;
    Ok(Some(set))
}

/// deqp-runner's `parse_regex_set`: blank and `#` lines skipped; a line without regex
/// characters taken literally (its dots escaped); a line ending in `,Status` refused (a
/// baseline given where patterns belong); matched anywhere in the name.
fn patterns(lines: &[String]) -> Result<regex::RegexSet> {
    let lines: Vec<String> = lines
        .iter()
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| escape_dots_if_no_regex(l))
        .collect();
    for line in &lines {
        let last = line.rsplit(',').next().unwrap_or_default();
        if line.contains(',') && super::RunnerStatus::parse(last).is_ok() {
            bail!(
                "pattern {line:?} ends in a status: is this a baseline? (--baseline takes those)"
            );
        }
    }
    regex::RegexSet::new(&lines).context("a pattern is not a valid regex")
}

fn escape_dots_if_no_regex(line: &str) -> String {
    let line = line.trim();
    if line.chars().any(|c| "*+?()[]{}|^$\\".contains(c)) {
        line.to_string()
    } else {
        line.replace('.', "\\.")
    }
}

/// Parses `K/N` with 1 <= K <= N.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--shard {s:?} is not K/N with 1 <= K <= N, e.g. 2/4");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

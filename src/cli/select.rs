//! The options that choose a `conform` run's cases: ours (`--filter`, `--exclude`, `--shard`)
//! and deqp-runner's, spelt as deqp-runner spells them.

use std::path::PathBuf;

use reflectbump::conform::{self, Selection};

#[derive(clap::Args, Clone)]
pub struct SelectArgs {
    /// Only the cases whose name matches this regex.
    #[arg(long, value_name = "REGEX")]
    pub(super) filter: Option<String>,
    /// Leave out the cases matching this regex altogether (repeatable; `--skips` reports
    /// them as Skip instead).
    #[arg(long, value_name = "REGEX")]
    pub(super) exclude: Vec<String>,
    /// deqp's caselist: run the cases this file names, one a line, in its order (repeatable).
    #[arg(long, value_name = "FILE")]
    pub(super) caselist: Vec<PathBuf>,
    /// deqp-runner's skips: a file of regexes (`#` comments); matching cases are not run and
    /// report Skip (repeatable).
    #[arg(long, value_name = "FILE")]
    pub(super) skips: Vec<PathBuf>,
    /// deqp-runner's flakes: a file of regexes; a matching case that does not succeed reports
    /// KnownFlake, which does not fail the run (repeatable).
    #[arg(long, value_name = "FILE")]
    pub(super) flakes: Vec<PathBuf>,
    /// deqp-runner's --include-tests: run only the cases matching one of these regexes
    /// (repeatable; a pattern without regex characters is taken literally).
    #[arg(short = 't', long = "include-tests", value_name = "REGEX")]
    pub(super) include: Vec<String>,
    /// deqp-runner's --fraction: run every N-th case of its shuffled case list.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub(super) fraction: u64,
    /// deqp-runner's --fraction-start: begin the fraction at the K-th case (1-based).
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub(super) fraction_start: u64,
    /// Run the K-th of N interleaved parts of the selection (1-based).
    #[arg(long, value_name = "K/N", value_parser = conform::parse_shard)]
    pub(super) shard: Option<(usize, usize)>,
}

impl SelectArgs {
    pub(super) fn selection(&self) -> Selection {
        Selection {
            caselists: self.caselist.clone(),
            filter: self.filter.clone(),
            exclude: self.exclude.clone(),
            include: self.include.clone(),
            fraction: self.fraction as usize,
            fraction_start: self.fraction_start as usize,
            shard: self.shard,
        }
    }

    /// The options a child process needs to list the same cases (a `--matrix` row).
    pub(super) fn child_args(&self) -> Vec<String> {
        let mut out = Vec::new();
        let mut push = |flag: &str, v: String| out.push(format!("--{flag}={v}"));
        if let Some(f) = &self.filter {
            push("filter", f.clone());
        }
        for e in &self.exclude {
            push("exclude", e.clone());
        }
        for p in &self.caselist {
            push("caselist", p.display().to_string());
        }
        for p in &self.skips {
            push("skips", p.display().to_string());
        }
        for p in &self.flakes {
            push("flakes", p.display().to_string());
        }
        for i in &self.include {
            push("include-tests", i.clone());
        }
        push("fraction", self.fraction.to_string());
        push("fraction-start", self.fraction_start.to_string());
        if let Some((k, n)) = self.shard {
            push("shard", format!("{k}/{n}"));
        }
        out
    }
}

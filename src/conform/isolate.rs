//! Process isolation: cases run in worker processes of the same binary, one result line each,
//! so a crash, a hang or an unreadable line costs only the case it happens in.

use std::io::{BufRead as _, BufReader, Write as _};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use anyhow::{Context as _, Result};

use super::{Case, CaseResult, Status};

/// The line a worker process prints per finished case, read by the parent.
pub const RESULT_PREFIX: &str = "@@reflectbump-result ";

/// The cases of a run, handed out one at a time to however many workers take them.
pub struct CaseQueue<'a> {
    cases: &'a [Case],
    next: std::sync::atomic::AtomicUsize,
}

impl<'a> CaseQueue<'a> {
    pub fn new(cases: &'a [Case]) -> Self {
        Self {
            cases,
            next: Default::default(),
        }
    }

    /// The next case with its place in the run.
    fn take(&self) -> Option<(usize, &'a Case)> {
        let i = self.next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.cases.get(i).map(|c| (i, c))
    }
}

/// A worker process of the same binary: it reads case names on stdin, one a line, and prints
/// one result line per case on stdout.
struct Worker {
    child: Child,
    stdin: ChildStdin,
    lines: mpsc::Receiver<String>,
    reader: std::thread::JoinHandle<()>,
}

impl Worker {
    fn spawn(exe: &Path, child_args: &[String]) -> Result<Self> {
        let mut child = Command::new(exe)
            .args(child_args)
            .arg("--worker")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .with_context(|| format!("spawn worker {}", exe.display()))?;
        let stdin = child.stdin.take().context("worker stdin")?;
        let stdout = child.stdout.take().context("worker stdout")?;
        let (tx, lines) = mpsc::channel::<String>();
        let reader = std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Ok(Self {
            child,
            stdin,
            lines,
            reader,
        })
    }

    /// Runs one case: its result, or how the worker ended without one (it is then gone).
    fn run(&mut self, name: &str, timeout: Duration) -> std::result::Result<CaseResult, Status> {
        // A worker that has died takes no more names; its exit is read by `end`.
        if writeln!(self.stdin, "{name}")
            .and_then(|()| self.stdin.flush())
            .is_err()
        {
            return Err(Status::Crash);
        }
        loop {
            match self.lines.recv_timeout(timeout) {
                Ok(line) => {
                    if let Some(json) = line.strip_prefix(RESULT_PREFIX) {
                        return Ok(read_result_line(json, name));
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    let _ = self.child.kill();
                    return Err(Status::Timeout);
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => return Err(Status::Crash),
            }
        }
    }

    /// Closes the worker's input (it then checks for leaks and exits) and waits for it.
    fn end(self) -> Result<std::process::ExitStatus> {
        drop(self.stdin);
        let mut child = self.child;
        let exit = child.wait().context("wait for worker")?;
        let _ = self.reader.join();
        Ok(exit)
    }
}

/// Runs the cases of `queue` in a worker process of `exe`, one case at a time, so a crash or
/// a hang costs only the case it happens in: a worker that dies marks its current case Crash,
/// one silent for `timeout` is killed and its case marked Timeout; the next case starts a new
/// worker. One worker serves every case it takes otherwise, so a run pays one Vulkan instance
/// and device per worker, not per case. `child_args` select the cases' source (size, scene);
/// `on_result` gets each result with its place in the run.
pub fn run_isolated(
    exe: &Path,
    child_args: &[String],
    queue: &CaseQueue,
    timeout: Duration,
    mut on_result: impl FnMut(usize, CaseResult),
) -> Result<()> {
    let mut worker: Option<Worker> = None;
    while let Some((i, case)) = queue.take() {
        let w = match worker.as_mut() {
            Some(w) => w,
            None => worker.insert(Worker::spawn(exe, child_args)?),
        };
        match w.run(&case.name, timeout) {
            Ok(r) => on_result(i, r),
            Err(status) => {
                let exit = worker.take().expect("the worker just ran").end()?;
                let detail = match status {
                    Status::Timeout => format!(
                        "no result within {:.0} s; worker killed",
                        timeout.as_secs_f64()
                    ),
                    _ => format!("worker exited: {exit}"),
                };
                on_result(i, CaseResult::without_figures(&case.name, status, detail));
            }
        }
    }
    if let Some(w) = worker {
        w.end()?;
    }
    Ok(())
}

/// A worker's result line, or, where the parent cannot read it, a `Crash` of the case it
/// stands for (`expected`) with the line quoted: one bad line must not end the run.
fn read_result_line(json: &str, expected: &str) -> CaseResult {
    match serde_json::from_str::<CaseResult>(json) {
        Ok(r) if r.name == expected => r,
        Ok(r) => CaseResult::without_figures(
            expected,
            Status::Crash,
            format!("the worker reported case {:?} in place of this one", r.name),
        ),
        Err(e) => {
            let quoted: String = json.chars().take(400).collect();
            CaseResult::without_figures(
                expected,
                Status::Crash,
                format!("unreadable worker result line ({e}): {quoted}"),
            )
        }
    }
}

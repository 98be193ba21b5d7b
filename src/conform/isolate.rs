//! Process isolation: cases run in worker processes of the same binary, one result line each,
//! so a crash, a hang or an unreadable line costs only the case it happens in.

use std::path::Path;

use anyhow::{Context as _, Result};

use super::{Case, CaseResult, Status};

/// The line a worker process prints per finished case, read by the parent.
pub const RESULT_PREFIX: &str = "@@reflectbump-result ";

/// Runs `cases` in child processes of `exe` (one at a time, each running the remaining cases),
/// so a crash or a hang costs only the case it happens in: a child that dies marks its current
/// case Crash, one silent for `timeout` is killed and its case marked Timeout; then a new child
/// takes the rest. `child_args` are the arguments that select the cases' source (size, scene).
pub fn run_isolated(
    exe: &Path,
    child_args: &[String],
    cases: &[Case],
    timeout: std::time::Duration,
    mut on_result: impl FnMut(&CaseResult),
) -> Result<Vec<CaseResult>> {
    use std::io::BufRead;
    use std::process::{Command, Stdio};
    use std::sync::mpsc;

    let mut results: Vec<CaseResult> = Vec::new();
    let mut remaining: Vec<&Case> = cases.iter().collect();
    while !remaining.is_empty() {
        let names: Vec<String> = remaining.iter().map(|c| c.name.clone()).collect();
        let mut child = Command::new(exe)
            .args(child_args)
            .arg("--worker")
            .args(names.iter().map(|n| format!("--case={n}")))
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .with_context(|| format!("spawn worker {}", exe.display()))?;
        let stdout = child.stdout.take().context("worker stdout")?;
        let (tx, rx) = mpsc::channel::<String>();
        let reader = std::thread::spawn(move || {
            for line in std::io::BufReader::new(stdout)
                .lines()
                .map_while(Result::ok)
            {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let mut done = 0;
        let mut ended: Option<Status> = None;
        while done < names.len() {
            match rx.recv_timeout(timeout) {
                Ok(line) => {
                    if let Some(json) = line.strip_prefix(RESULT_PREFIX) {
                        let r = read_result_line(json, &names[done]);
                        on_result(&r);
                        results.push(r);
                        done += 1;
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    let _ = child.kill();
                    ended = Some(Status::Timeout);
                    break;
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    ended = Some(Status::Crash);
                    break;
                }
            }
        }
        let exit = child.wait().context("wait for worker")?;
        let _ = reader.join();
        if done < names.len() {
            let status = ended.unwrap_or(Status::Crash);
            let detail = match status {
                Status::Timeout => format!(
                    "no result within {:.0} s; worker killed",
                    timeout.as_secs_f64()
                ),
                _ => format!("worker exited: {exit}"),
            };
            let r = CaseResult::without_figures(&names[done], status, detail);
            on_result(&r);
            results.push(r);
            done += 1;
        }
        remaining = remaining.split_off(done.min(remaining.len()));
    }
    Ok(results)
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

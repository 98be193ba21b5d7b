//! The conformance harness: a tree of cases with stable dotted names, the CTS status
//! vocabulary, artefacts for failing cases, and the outputs CI systems read (results.csv,
//! failures.csv, JSON, JUnit, gtest's console format for deqp-runner's gtest-runner).
//!
//! The data flow, one file each: `cases` (the tree and its names) -> `run` (one case on the
//! device against the model; `fault` injects failures into it) -> `isolate` (worker
//! processes) -> `baseline` (the run's verdict; `repeat` finds flakes) -> `outputs` (the files).

mod baseline;
mod cases;
mod diff;
mod fault;
mod gtest;
mod isolate;
mod log;
mod outputs;
mod page;
mod peer;
mod pixel;
mod reduce;
mod repeat;
mod run;
mod run_info;
mod select;
mod status;
mod synthetic;
mod verdict;

pub use baseline::{
    read_baseline, verdict, Baseline, Expectations, Outcome, RunVerdict, RunnerStatus,
};
pub use cases::{
    case_from_file, case_name, case_tree, scene_cases, Case, CaseKind, ASYMMETRIC_MATRIX_DEGREES,
};
pub use diff::{compare_runs, Change, ChangeKind};
pub use fault::{garbles, FAULT_VAR};
pub use gtest::gtest_list;
pub use isolate::{run_isolated, CaseQueue, RESULT_PREFIX};
pub use log::{shell_word, write_case_log};
pub use outputs::{write_csvs, write_json, write_junit};
pub use page::{about_run, run_rows, write_page, Page, Row};
pub use peer::{peer_cases, FILES as PEER_FILES};
pub use reduce::{as_explicit, reduce, Reduced};
pub use repeat::run_repeated;
pub use run::{run_case, run_once, write_vertex_csv, Images};
pub use run_info::{
    count_words, driver_environment, read_run_files, records, write_run_files, CaseRecord,
    DeviceRecord, RunInfo, Tool,
};
pub use select::{parse_shard, read_patterns, Selection};
pub use status::{CaseResult, Status};
pub use verdict::{COLOUR_STAGE, FAILING_STAGES, SPEC_MINIMUM_PRECISION_BITS};

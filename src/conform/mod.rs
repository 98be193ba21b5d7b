//! The conformance harness: a tree of cases with stable dotted names, the CTS status
//! vocabulary, artefacts for failing cases, and the outputs CI systems read (results.csv,
//! failures.csv, JSON, JUnit, gtest's console format for deqp-runner's gtest-runner).
//!
//! The data flow, one file each: `cases` (the tree and its names) -> `run` (one case on the
//! device against the model; `fault` injects failures into it) -> `isolate` (worker
//! processes) -> `baseline` (the run's verdict; `repeat` finds flakes) -> `outputs` (the files).

mod baseline;
mod cases;
mod fault;
mod gtest;
mod isolate;
mod outputs;
mod peer;
mod reduce;
mod repeat;
mod run;
mod status;
mod synthetic;
mod verdict;

pub use baseline::{read_baseline, verdict, RunVerdict};
pub use cases::{
    case_from_file, case_name, case_tree, parse_shard, scene_cases, select, Case, CaseKind,
    ASYMMETRIC_MATRIX_DEGREES,
};
pub use fault::{garbles, FAULT_VAR};
pub use gtest::{dotted_name, gtest_name};
pub use isolate::{run_isolated, CaseQueue, RESULT_PREFIX};
pub use outputs::{write_csvs, write_json, write_junit};
pub use peer::{peer_cases, FILES as PEER_FILES};
pub use reduce::{as_explicit, reduce, Reduced};
pub use repeat::run_repeated;
pub use run::{run_case, run_once, write_vertex_csv, Images};
pub use status::{CaseResult, Status};
pub use verdict::{COLOUR_STAGE, SPEC_MINIMUM_PRECISION_BITS};

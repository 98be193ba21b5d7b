//! The integration tests, one binary: `cargo test` links the library and its dependencies once
//! instead of once per file, and its test threads fill both cores across files (run one after
//! another, a file whose last test is serial or waits on a child left a core idle). Each file
//! is a module named after it: `cargo test --release --test suite gpu::` runs tests/gpu.rs.
//!
//! The files share only what is in `common` and `plant`; each test still makes its own
//! validated context and its own scratch folders (named per test, `common::tempdir`).

mod common;
mod plant;

mod adversary;
mod bench;
mod bench_compare;
mod cleanup;
mod comparator;
mod deqp;
mod docs;
mod drivers;
mod fast_path;
mod fuzz;
mod gpu;
mod gpu_setup;
mod harness;
mod hello_reflect;
mod mip;
mod mipmaps;
mod planted_bugs;
mod ported;
mod results_page;
mod scene_keys;
mod stability;
mod swiftshader;
mod unit;
mod view;

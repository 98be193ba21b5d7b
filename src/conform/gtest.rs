//! Names in gtest's form, for deqp-runner's gtest-runner.

/// The gtest form of a dotted name: gtest-runner reads any line with a dot as a suite line, so
/// the test part carries no dots: `reflect.torus.hilo16.linear.256` <-> `reflect.torus_hilo16_linear_256`.
pub fn gtest_name(dotted: &str) -> String {
    match dotted.split_once('.') {
        Some((suite, rest)) => format!("{suite}.{}", rest.replace('.', "_")),
        None => dotted.to_string(),
    }
}

pub fn dotted_name(gtest: &str) -> String {
    match gtest.split_once('.') {
        Some((suite, rest)) => format!("{suite}.{}", rest.replace('_', ".")),
        None => gtest.to_string(),
    }
}

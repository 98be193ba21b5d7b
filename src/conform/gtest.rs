//! The case list in gtest's form, for deqp-runner's gtest-runner, with the native names kept
//! whole: one baseline then serves both runners.
//!
//! gtest-runner (src/gtest_command.rs `parse_test_list`) takes any line holding a dot as a
//! suite line, everything up to its last dot the suite, and joins each indented line after it
//! to that suite: so a name is listed as its part up to the last dot, then the rest indented,
//! and gtest-runner's name for the case is the native name, character for character
//! (`reflect.torus.hilo16.linear.256` is the suite `reflect.torus.hilo16.linear.` and the test
//! `256`). Its `--gtest_filter` and `[ RUN ]` lines carry the same names.

/// The gtest list of `names`, in their order: a suite line whenever the suite changes, then
/// each test indented.
pub fn gtest_list<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    let mut out = String::new();
    let mut suite = None;
    for name in names {
        let (s, test) = split(name);
        if suite != Some(s) {
            out.push_str(s);
            out.push('\n');
            suite = Some(s);
        }
        out.push_str("  ");
        out.push_str(test);
        out.push('\n');
    }
    out
}

/// (suite with its trailing dot, test): the split gtest-runner reads back as `suite + test`.
pub fn split(name: &str) -> (&str, &str) {
    match name.rfind('.') {
        Some(i) => name.split_at(i + 1),
        // Every case name has a dot (technique.scene...); an undotted one would need one.
        None => ("", name),
    }
}

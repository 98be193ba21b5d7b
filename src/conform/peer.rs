//! The ported cases (`peer.*`): published test cases of other projects' conformance suites,
//! as the scene files under examples/peer/ (their provenance in each file's header, their
//! expected colours as `[[expect]]`). They are built into the binary, so every `conform` run
//! carries them wherever it runs; each is self-contained (inline textures, no PNGs). The one
//! self-contained example file, examples/vertices-projective.toml, is built in the same way as
//! `example.vertices-projective`: the built-in case whose stage 0 and offset stage divide by q.

use super::{Case, CaseKind};

/// (case name after `peer.`, the file's text), in the order `conform` runs them.
pub const FILES: &[(&str, &str)] = &[
    (
        "piglit-ati-envmap-bumpmap-bump",
        include_str!("../../examples/peer/piglit-ati-envmap-bumpmap-bump.toml"),
    ),
    (
        "wine-d3d9-texbem",
        include_str!("../../examples/peer/wine-d3d9-texbem.toml"),
    ),
    (
        "wine-d3d9-texbem-projected",
        include_str!("../../examples/peer/wine-d3d9-texbem-projected.toml"),
    ),
    (
        "wine-d3d9-texbem-gradient",
        include_str!("../../examples/peer/wine-d3d9-texbem-gradient.toml"),
    ),
    (
        "wine-d3d9-texbem-gradient-projected",
        include_str!("../../examples/peer/wine-d3d9-texbem-gradient-projected.toml"),
    ),
    (
        "wine-d3d9-texbem-double-first",
        include_str!("../../examples/peer/wine-d3d9-texbem-double-first.toml"),
    ),
    (
        "wine-d3d9-texbem-double-second",
        include_str!("../../examples/peer/wine-d3d9-texbem-double-second.toml"),
    ),
    (
        "wine-d3d9-bumpenvmap-fixed-function",
        include_str!("../../examples/peer/wine-d3d9-bumpenvmap-fixed-function.toml"),
    ),
    (
        "wine-d3d9-bumpenvmapluminance-scale2-offset0.1",
        include_str!("../../examples/peer/wine-d3d9-bumpenvmapluminance-scale2-offset0.1.toml"),
    ),
    (
        "wine-d3d9-bumpenvmapluminance-scale10-offset10",
        include_str!("../../examples/peer/wine-d3d9-bumpenvmapluminance-scale10-offset10.toml"),
    ),
    (
        "wine-d3d9-bumpenvmapluminance-scale1000-offset-1",
        include_str!("../../examples/peer/wine-d3d9-bumpenvmapluminance-scale1000-offset-1.toml"),
    ),
];

/// The example files built in as `example.*` cases.
pub const EXAMPLES: &[(&str, &str)] = &[(
    "vertices-projective",
    include_str!("../../examples/vertices-projective.toml"),
)];

/// Every ported case, then the built-in examples; each file is parsed when its case runs.
pub fn peer_cases() -> Vec<Case> {
    let case = |prefix: &str, &(name, text): &(&str, &'static str)| Case {
        name: format!("{prefix}.{name}"),
        kind: CaseKind::SceneFile(text),
    };
    let peers = FILES.iter().map(|f| case("peer", f));
    let examples = EXAMPLES.iter().map(|f| case("example", f));
    peers.chain(examples).collect()
}

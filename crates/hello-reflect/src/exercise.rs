//! The exercises of docs/walkthrough.md: each changes one thing in the program or its inputs,
//! and the walkthrough says what the picture (or the validation layer) does then. `--exercise
//! NAME` runs one; crates/hello-reflect/tests/exercises.rs checks every prediction.

/// One change a learner can make, and see the result of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exercise {
    /// Every normal-map texel encodes (0, 0, 1): a flat mirror.
    FlatNormals,
    /// The texel matrix's first two rows swapped, as if T and B were mixed up.
    SwapRows,
    /// The shader uses the texel c itself as the normal, without EXPAND_NORMAL's 2c - 1.
    NoExpand,
    /// The eye vector E is (0, 0, 2) at every vertex: a viewer infinitely far away.
    ConstantEye,
    /// The barrier between the normal map's upload and its sampling is left out.
    NoUploadBarrier,
    /// That barrier keeps its layout change but waits for nothing: its first scope is empty.
    NoUploadWait,
}

impl Exercise {
    pub const ALL: [Exercise; 6] = [
        Exercise::FlatNormals,
        Exercise::SwapRows,
        Exercise::NoExpand,
        Exercise::ConstantEye,
        Exercise::NoUploadBarrier,
        Exercise::NoUploadWait,
    ];

    /// The name `--exercise` takes.
    pub fn name(self) -> &'static str {
        match self {
            Exercise::FlatNormals => "flat-normals",
            Exercise::SwapRows => "swap-rows",
            Exercise::NoExpand => "no-expand",
            Exercise::ConstantEye => "constant-eye",
            Exercise::NoUploadBarrier => "no-upload-barrier",
            Exercise::NoUploadWait => "no-upload-wait",
        }
    }

    /// What a learner should see, as docs/walkthrough.md predicts it.
    pub fn prediction(self) -> &'static str {
        match self {
            Exercise::FlatNormals => "every pixel shows the +Z face (blue)",
            Exercise::SwapRows => {
                "the X faces' stripes turn from vertical to horizontal, the Y faces' the other way"
            }
            Exercise::NoExpand => "every normal leans to +x +y: no pixel shows -X, -Y or -Z",
            Exercise::ConstantEye => {
                "with flat-normals too, the whole mirror is one colour: E made the picture"
            }
            Exercise::NoUploadBarrier => {
                "exit status 1: the \"normal map\" is sampled in the wrong layout"
            }
            Exercise::NoUploadWait => {
                "exit status 1: synchronization validation's write-after-write on the \"normal map\""
            }
        }
    }

    /// The exercise called `name`, or an error that lists the names there are.
    pub fn parse(name: &str) -> Result<Exercise, String> {
        Exercise::ALL
            .into_iter()
            .find(|e| e.name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = Exercise::ALL.iter().map(|e| e.name()).collect();
                format!(
                    "there is no exercise {name:?}; the exercises are {}",
                    names.join(", ")
                )
            })
    }
}

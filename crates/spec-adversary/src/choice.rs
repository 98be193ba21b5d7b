//! The seed and the choices it makes: at every operation a verdict depends on (a row of the
//! model's `freedoms::FREEDOMS`), which of the results the spec allows this implementation
//! returns. Spec-only seeds stay inside every row's Pass bound; CTS-tolerance seeds may also
//! use a row's relaxed tolerance, the one a QualityWarning stands for.

use model::freedoms::{FreedomId, FREEDOMS};

/// Which bounds a seed's choices stay within.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SeedKind {
    /// Every row's Pass bound: a run must Pass.
    Spec,
    /// The relaxed tolerance too, on the rows that have one: a run may be a QualityWarning,
    /// never a Fail.
    Cts,
}

/// How a seed picks within a bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pattern {
    /// At random (half the time an extreme), from this number.
    Random(u64),
    /// Always the low end: round down, the least allowed value, the first option.
    Low,
    /// Always the high end.
    High,
    /// Low and high in turn.
    Alternating,
}

/// A seed: what the adversary does at every choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Seed {
    /// Whose bounds it keeps.
    pub kind: SeedKind,
    /// How it picks.
    pub pattern: Pattern,
}

impl Seed {
    /// A spec-only seed at random from `n`.
    pub fn spec(n: u64) -> Self {
        Self {
            kind: SeedKind::Spec,
            pattern: Pattern::Random(n),
        }
    }

    /// `spec:N`, `cts:N`, or either with `low`, `high`, `alternating` in place of N.
    pub fn parse(text: &str) -> Result<Self, String> {
        let usage = "an adversary seed is KIND:PATTERN with KIND spec or cts and PATTERN a \
                     number, low, high or alternating (e.g. spec:7, cts:low)";
        let (kind, pattern) = text
            .split_once(':')
            .ok_or_else(|| format!("`{text}`: {usage}"))?;
        let kind = match kind {
            "spec" => SeedKind::Spec,
            "cts" => SeedKind::Cts,
            _ => return Err(format!("`{text}`: unknown kind `{kind}`; {usage}")),
        };
        let pattern = match pattern {
            "low" => Pattern::Low,
            "high" => Pattern::High,
            "alternating" => Pattern::Alternating,
            n => Pattern::Random(
                n.parse()
                    .map_err(|_| format!("`{text}`: `{n}` is not a pattern; {usage}"))?,
            ),
        };
        Ok(Self { kind, pattern })
    }

    /// The seed as `parse` reads it.
    pub fn name(&self) -> String {
        let kind = match self.kind {
            SeedKind::Spec => "spec",
            SeedKind::Cts => "cts",
        };
        let pattern = match self.pattern {
            Pattern::Random(n) => n.to_string(),
            Pattern::Low => "low".into(),
            Pattern::High => "high".into(),
            Pattern::Alternating => "alternating".into(),
        };
        format!("{kind}:{pattern}")
    }

    /// The seeds a soundness run takes of one kind: `random` at random and the three extremes.
    pub fn family(kind: SeedKind, random: u64) -> Vec<Seed> {
        let mut out: Vec<Seed> = (0..random)
            .map(|n| Seed {
                kind,
                pattern: Pattern::Random(n),
            })
            .collect();
        for pattern in [Pattern::Low, Pattern::High, Pattern::Alternating] {
            out.push(Seed { kind, pattern });
        }
        out
    }
}

/// The number of rows.
pub const ROWS: usize = FREEDOMS.len();

/// How often each row's choice moved a result off its nominal value, by `FreedomId` order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hits(pub [u64; ROWS]);

impl Default for Hits {
    fn default() -> Self {
        Hits([0; ROWS])
    }
}

impl Hits {
    /// The count of one row.
    pub fn of(&self, id: FreedomId) -> u64 {
        self.0[id as usize]
    }

    /// Both counts summed.
    pub fn add(&mut self, other: &Hits) {
        for (a, b) in self.0.iter_mut().zip(other.0) {
            *a += b;
        }
    }

    /// One line a row, `row hits`.
    pub fn table(&self) -> String {
        FREEDOMS
            .iter()
            .map(|f| format!("{:?} {}\n", f.id, self.of(f.id)))
            .collect()
    }
}

/// The choices of one stream of operations (a pixel, a vertex): deterministic in the seed and
/// the stream, so the plain and the probe draw compute the same colours.
#[derive(Clone, Debug)]
pub struct Chooser {
    seed: Seed,
    rng: fastrand::Rng,
    turn: bool,
    /// The rows whose choices are taken, by `FreedomId` bit; the others stay nominal.
    rows: u64,
    /// The choices made that moved a value off its nominal one.
    pub hits: Hits,
}

impl Chooser {
    /// The choices of `stream` under `seed`.
    pub fn new(seed: Seed, stream: u64) -> Self {
        let base = match seed.pattern {
            Pattern::Random(n) => n,
            _ => 0,
        };
        Self {
            seed,
            rng: fastrand::Rng::with_seed(mix(base ^ mix(stream))),
            turn: stream & 1 == 1,
            rows: u64::MAX,
            hits: Hits::default(),
        }
    }

    /// The same choices at `row` alone, every other row nominal: the test that each row's
    /// choice moves a result.
    pub fn only(mut self, row: FreedomId) -> Self {
        self.rows &= 1 << row as u64;
        self
    }

    /// Every row nominal: an exact-as-fp32-allows implementation (RTE, no fusing, in order).
    pub fn nominal(mut self) -> Self {
        self.rows = 0;
        self
    }

    /// The rows taken, by `FreedomId` bit.
    pub fn with_rows(mut self, rows: u64) -> Self {
        self.rows &= rows;
        self
    }

    /// Whether this stream takes `row`'s choices.
    pub fn enabled_row(&self, row: FreedomId) -> bool {
        self.enabled(row)
    }

    /// The seed.
    pub fn seed(&self) -> Seed {
        self.seed
    }

    fn enabled(&self, row: FreedomId) -> bool {
        self.rows & (1 << row as u64) != 0
    }

    /// Whether this seed may use `row`'s relaxed tolerance.
    pub fn relaxed(&self, row: FreedomId) -> bool {
        self.seed.kind == SeedKind::Cts
            && self.enabled(row)
            && model::freedoms::freedom(row).relaxed.is_some()
    }

    /// Where in a continuous bound to land: -1 the low end, 1 the high one, 0 nominal.
    pub fn lean(&mut self, row: FreedomId) -> f64 {
        if !self.enabled(row) {
            return 0.0;
        }
        let v = match self.seed.pattern {
            Pattern::Low => -1.0,
            Pattern::High => 1.0,
            Pattern::Alternating => {
                self.turn = !self.turn;
                if self.turn {
                    1.0
                } else {
                    -1.0
                }
            }
            Pattern::Random(_) => match self.rng.u32(0..4) {
                0 => -1.0,
                1 => 1.0,
                _ => self.rng.f64() * 2.0 - 1.0,
            },
        };
        self.hits.0[row as usize] += 1;
        v
    }

    /// One of `n` discrete options, 0 the nominal one.
    pub fn pick(&mut self, row: FreedomId, n: usize) -> usize {
        if n <= 1 || !self.enabled(row) {
            return 0;
        }
        let k = match self.seed.pattern {
            Pattern::Low => 0,
            Pattern::High => n - 1,
            Pattern::Alternating => {
                self.turn = !self.turn;
                if self.turn {
                    n - 1
                } else {
                    0
                }
            }
            Pattern::Random(_) => self.rng.usize(0..n),
        };
        if k != 0 {
            self.hits.0[row as usize] += 1;
        }
        k
    }

    /// A choice taken once for a whole draw (a tie rule, coarse or fine derivatives): the same
    /// for every stream of the seed; `salt` tells apart two such choices of one row.
    pub fn per_draw(seed: Seed, rows: u64, row: FreedomId, salt: u64, n: usize) -> usize {
        Chooser::new(seed, 0x5eed ^ ((row as u64) << 32) ^ (salt << 48))
            .with_rows(rows)
            .pick(row, n)
    }
}

/// splitmix64's finaliser: nearby streams (neighbouring pixels) get unrelated states.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

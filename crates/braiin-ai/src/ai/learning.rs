//! How the AI learns across games, as the lobby options set it: whether it learns, how much it
//! explores, and who makes the builders' greedy choice. The builders and the table store both read
//! these; neither owns them.

/// Share of random exploratory choices unless the `epsilon` option says otherwise (the thesis' 0.1).
pub const DEFAULT_EPSILON: f64 = 0.1;

/// Learning switches, from the AI options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LearningSettings {
    pub learning: bool,
    pub epsilon: f64,
    pub builder_policy: BuilderPolicy,
}

impl Default for LearningSettings {
    fn default() -> Self {
        LearningSettings {
            learning: true,
            epsilon: DEFAULT_EPSILON,
            builder_policy: BuilderPolicy::Rule,
        }
    }
}

/// Who makes the builders' greedy (non-exploring) choice. The rule is the default: the table trained
/// in the simulator (`braiin train-world`) does not beat it on held-out seeds there, and an earlier
/// table won fewer engine games than the rule (5 against 7 of 16 against KAIK, 3 against 5 of 8
/// against AAI); docs/results.md, "Learning whole games in the simulator".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BuilderPolicy {
    /// The table's values where it values a well-tried action clearly above the rule's choice;
    /// the rule elsewhere.
    Learned,
    /// The rule everywhere. The table still learns from the games (the rule's values, with
    /// exploration), so it can be judged or used later.
    Rule,
}

/// A state-action counts as experienced from this many starts on (see `Builders::choose`): with
/// [`BuilderPolicy::Learned`] the table compares only experienced actions, the rule's choice among
/// them. After 30 updates of a tenth an entry keeps 0.9^30, 4%, of its start value.
pub const EXPERIENCED: f64 = 30.0;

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
            builder_policy: BuilderPolicy::Learned,
        }
    }
}

/// Who makes the builders' greedy (non-exploring) choice. The learned table is the default: with the
/// shipped tables the learned builders win at least as often as the rule on 128 held-out simulated
/// seeds against both scripted opponents (124 / 0 and 123 / 3 against 124 / 2 and 121 / 6), and in
/// the engine on the test game's 32 seeds more often against KAIK (29 / 2 / 1 against 26 / 2 / 4) but
/// less often against AAI (18 / 2 / 12 against 26 / 0 / 6); docs/results.md, "Learning whole games
/// in the simulator". A game with no table of its own yet (BA) follows the rule until its states are
/// experienced.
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

//! Reinforcement learning for brAIIn. Knows nothing of Spring: states and actions are dense indices.
//!
//! - [`QTable`]: dense action values.
//! - [`Learner`] and [`Agent`]: one-step Q-learning (Eq. 2.4.1), SMDPQ (Eq. 2.4.2), time-based
//!   reward shaping (TRS, Eq. 3.3.1), Watkins' Q(lambda) and potential-based shaping (Eq. 2.4.3),
//!   over one table shared by identical agents that each keep their own pending decision.
//! - [`ProductEncoder`] and [`Intervals`]: named discrete state variables into one index.
//! - [`ConcurrencyEncoder`]: the concurrency state spaces of section 4.3 (approaches 1-4, App. A).
//! - [`StateSelector`]: the parametrised state selector of section 5.3.
//! - [`persist`]: versioned, atomically written table files (JSON or postcard).
//!
//! One agent learning a build order over building counts, SMDPQ with TRS:
//!
//! ```
//! use braiin_learn::{Agent, Hyperparameters, Learner, ProductEncoder, QTable, UpdateRule, Variable};
//! use rand::SeedableRng;
//!
//! let states = ProductEncoder::new("base", [Variable::new("labs", 5), Variable::new("mex", 20)])?;
//! let hp = Hyperparameters { rule: UpdateRule::Smdpq, time_penalty: 1.0, ..Default::default() };
//! let mut learner = Learner::new(QTable::new(states.state_count(), 2, 0.0)?, hp)?;
//! let mut agent = Agent::new();
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//! let (mut labs, mut mex, mut time) = (0, 0, 0.0);
//! while labs < 4 {
//!     let s = states.encode(&[labs, mex])?;
//!     // Completes the previous action into s (if any) and starts the next one.
//!     let action = learner.step(&mut agent, s, time, &mut rng)?;
//!     time += if action == 0 { 60.0 / (1.0 + mex as f64) } else { 10.0 };
//!     if action == 0 { labs += 1 } else { mex = (mex + 1).min(19) }
//! }
//! learner.reward(&mut agent, 100.0, time)?;
//! learner.finish(&mut agent, time)?;
//! assert!(learner.update_count() >= 4);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![forbid(unsafe_code)]

pub mod concurrency;
pub mod encode;
pub mod hyper;
pub mod learner;
pub mod persist;
pub mod selector;
pub mod table;

pub use concurrency::{Activity, Approach, ConcurrencyEncoder, ConcurrencyState, OtherAgent};
pub use encode::{EncodeError, EncoderDescription, Intervals, ProductEncoder, Variable};
pub use hyper::{Hyperparameters, TieBreak, UpdateRule};
pub use learner::{discounted_duration, value_noise, Agent, Bootstrap, Choice, Learner, Potential};
pub use persist::{Format, LoadOutcome, PersistError, SavedTable};
pub use selector::{Selection, StateSelector};
pub use table::QTable;

/// Errors of the tables and learners.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnError {
    #[error("a Q-table needs at least one state and one action (got {states} states, {actions} actions)")]
    EmptyTable { states: usize, actions: usize },
    #[error("a Q-table of {states} states x {actions} actions does not fit in memory")]
    TableTooLarge { states: usize, actions: usize },
    #[error("{values} values do not fill a table of {states} states x {actions} actions")]
    ValueCount {
        states: usize,
        actions: usize,
        values: usize,
    },
    #[error("state {state} is out of range (the table has {states} states)")]
    StateOutOfRange { state: usize, states: usize },
    #[error("action {action} is out of range (the table has {actions} actions)")]
    ActionOutOfRange { action: usize, actions: usize },
    #[error(
        "a spread table of {states} states x {actions} actions does not match the value table"
    )]
    SpreadShape { states: usize, actions: usize },
    #[error("the agent has no action running")]
    NoPendingAction,
    #[error("the agent already has an action running; complete it first")]
    ActionPending,
    #[error("hyperparameter {name} = {value} is invalid: expected {expected}")]
    Hyperparameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
}

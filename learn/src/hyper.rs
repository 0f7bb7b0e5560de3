//! Hyperparameters of the learners, in one plain serialisable struct.

use serde::{Deserialize, Serialize};

use crate::LearnError;

/// How the value of the next state is discounted when an action completes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum UpdateRule {
    /// One-step Q-learning (Eq. 2.4.1): every action counts as one time step, whatever its duration.
    #[default]
    QLearning,
    /// SMDP Q-learning (Eq. 2.4.2): the next state's value is discounted by `gamma^tau`, and rewards
    /// arriving while the action runs by `gamma^(elapsed time)`.
    Smdpq,
}

/// How ties between equally valued actions (or candidates) are broken when acting greedily.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum TieBreak {
    /// The lowest index wins.
    Lowest,
    /// Uniformly at random, from the caller's rng (so still deterministic per seed).
    #[default]
    Random,
}

/// Everything that tunes a learner. The defaults are the thesis' chapter 3 settings
/// (alpha 0.1, gamma 0.9, epsilon 0.1, one-step Q-learning, no decay, no time penalty).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Hyperparameters {
    pub rule: UpdateRule,
    /// Step size, in (0, 1].
    pub alpha: f64,
    /// Discount factor, in [0, 1].
    pub gamma: f64,
    /// Trace decay of Watkins' Q(lambda), in [0, 1]; 0 gives the one-step update (no traces kept).
    pub lambda: f64,
    /// Exploration rate of epsilon-greedy selection at the start, in [0, 1].
    pub epsilon: f64,
    /// Factor applied to epsilon by each [`crate::Learner::decay_epsilon`] call; 1 means no decay.
    pub epsilon_decay: f64,
    /// Epsilon never decays below this.
    pub epsilon_min: f64,
    /// Time-based reward shaping (TRS, Eq. 3.3.1): an action of duration `tau` costs
    /// `time_penalty` per time unit. Under one-step Q-learning it is given as `-time_penalty * tau`
    /// when the action completes; under SMDPQ it is paid unit by unit and discounted like any
    /// reward during the action ([`crate::learner::discounted_duration`]). 0 switches it off; 1 is
    /// the thesis' F = -tau(a).
    pub time_penalty: f64,
    /// Eligibility traces that have decayed below this are dropped.
    pub trace_cutoff: f64,
    pub tie_break: TieBreak,
}

impl Default for Hyperparameters {
    fn default() -> Self {
        Hyperparameters {
            rule: UpdateRule::QLearning,
            alpha: 0.1,
            gamma: 0.9,
            lambda: 0.0,
            epsilon: 0.1,
            epsilon_decay: 1.0,
            epsilon_min: 0.0,
            time_penalty: 0.0,
            trace_cutoff: 1e-4,
            tie_break: TieBreak::Random,
        }
    }
}

impl Hyperparameters {
    /// Checks every value is in its range.
    pub fn validate(&self) -> Result<(), LearnError> {
        fn check(
            name: &'static str,
            value: f64,
            ok: bool,
            expected: &'static str,
        ) -> Result<(), LearnError> {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(LearnError::Hyperparameter {
                    name,
                    value,
                    expected,
                })
            }
        }
        check(
            "alpha",
            self.alpha,
            self.alpha >= 0.0 && self.alpha <= 1.0,
            "0 <= alpha <= 1",
        )?;
        check(
            "gamma",
            self.gamma,
            (0.0..=1.0).contains(&self.gamma),
            "0 <= gamma <= 1",
        )?;
        check(
            "lambda",
            self.lambda,
            (0.0..=1.0).contains(&self.lambda),
            "0 <= lambda <= 1",
        )?;
        check(
            "epsilon",
            self.epsilon,
            (0.0..=1.0).contains(&self.epsilon),
            "0 <= epsilon <= 1",
        )?;
        check(
            "epsilon_decay",
            self.epsilon_decay,
            self.epsilon_decay > 0.0 && self.epsilon_decay <= 1.0,
            "0 < epsilon_decay <= 1",
        )?;
        check(
            "epsilon_min",
            self.epsilon_min,
            (0.0..=1.0).contains(&self.epsilon_min),
            "0 <= epsilon_min <= 1",
        )?;
        check("time_penalty", self.time_penalty, true, "a finite number")?;
        check(
            "trace_cutoff",
            self.trace_cutoff,
            self.trace_cutoff > 0.0 && self.trace_cutoff < 1.0,
            "0 < trace_cutoff < 1",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_partial_json_fills_in() {
        Hyperparameters::default().validate().unwrap();
        let hp: Hyperparameters = serde_json::from_str(r#"{"rule":"Smdpq","gamma":0.99}"#).unwrap();
        assert_eq!(hp.rule, UpdateRule::Smdpq);
        assert_eq!(hp.gamma, 0.99);
        assert_eq!(hp.alpha, 0.1);
    }

    #[test]
    fn out_of_range_is_named() {
        let hp = Hyperparameters {
            gamma: 1.5,
            ..Default::default()
        };
        let err = hp.validate().unwrap_err().to_string();
        assert!(err.contains("gamma"), "{err}");
        let hp = Hyperparameters {
            alpha: f64::NAN,
            ..Default::default()
        };
        assert!(hp.validate().is_err());
    }
}

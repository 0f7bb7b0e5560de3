//! The parametrised state selector of section 5.3: the agent picks one of any number of similar
//! candidates (e.g. groups of enemy buildings) by the value of the state each candidate puts it in.
//!
//! The caller encodes each candidate's features into a state index of one state space; the table
//! holds one value per state, so its size does not depend on the number of candidates, and a choice
//! costs one look-up per candidate.

use rand::Rng;

use crate::{LearnError, QTable, TieBreak};

/// A candidate chosen by [`StateSelector::choose`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Selection {
    /// Position of the chosen candidate in the slice passed to `choose`.
    pub candidate: usize,
    /// Its state index.
    pub state: usize,
    /// Its value when it was chosen.
    pub value: f64,
    /// Its value is below the best candidate's.
    pub exploratory: bool,
}

/// State values for a parametrised state space, with epsilon-greedy choice among candidates.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSelector {
    values: QTable,
    alpha: f64,
    epsilon: f64,
    tie_break: TieBreak,
}

impl StateSelector {
    /// A selector over `states` states, all valued `initial`.
    pub fn new(states: usize, initial: f64, alpha: f64, epsilon: f64) -> Result<Self, LearnError> {
        StateSelector::from_table(QTable::new(states, 1, initial)?, alpha, epsilon)
    }

    /// A selector over a saved table (one action column: the state value).
    pub fn from_table(values: QTable, alpha: f64, epsilon: f64) -> Result<Self, LearnError> {
        if values.action_count() != 1 {
            return Err(LearnError::ValueCount {
                states: values.state_count(),
                actions: 1,
                values: values.values().len(),
            });
        }
        let hp = crate::Hyperparameters {
            alpha,
            epsilon,
            ..Default::default()
        };
        hp.validate()?;
        Ok(StateSelector {
            values,
            alpha,
            epsilon,
            tie_break: TieBreak::Random,
        })
    }

    pub fn with_tie_break(mut self, tie_break: TieBreak) -> Self {
        self.tie_break = tie_break;
        self
    }

    pub fn table(&self) -> &QTable {
        &self.values
    }

    pub fn into_table(self) -> QTable {
        self.values
    }

    pub fn state_count(&self) -> usize {
        self.values.state_count()
    }

    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    pub fn set_epsilon(&mut self, epsilon: f64) {
        self.epsilon = epsilon.clamp(0.0, 1.0);
    }

    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// The value of `state`.
    pub fn value(&self, state: usize) -> Result<f64, LearnError> {
        self.values.check_state(state)?;
        Ok(self.values.get(state, 0))
    }

    /// Chooses among candidates given by their state indices: with probability epsilon a uniformly
    /// random one, otherwise the best valued. `None` when there are no candidates.
    pub fn choose<R: Rng + ?Sized>(
        &self,
        candidates: &[usize],
        rng: &mut R,
    ) -> Result<Option<Selection>, LearnError> {
        if candidates.is_empty() {
            return Ok(None);
        }
        let mut best = 0;
        let mut best_value = f64::NEG_INFINITY;
        let mut ties = 0u32;
        for (k, &state) in candidates.iter().enumerate() {
            self.values.check_state(state)?;
            let v = self.values.get(state, 0);
            if v > best_value {
                best = k;
                best_value = v;
                ties = 1;
            } else if v == best_value && self.tie_break == TieBreak::Random {
                ties += 1;
                if rng.random_range(0..ties) == 0 {
                    best = k;
                }
            }
        }
        let candidate = if rng.random::<f64>() < self.epsilon {
            rng.random_range(0..candidates.len())
        } else {
            best
        };
        let state = candidates[candidate];
        let value = self.values.get(state, 0);
        Ok(Some(Selection {
            candidate,
            state,
            value,
            exploratory: value < best_value,
        }))
    }

    /// Learns from the outcome of the chosen candidate, an atomic action that ended the episode:
    /// V(s) += alpha * (reward - V(s)). Only this state's value changes. Returns the error.
    pub fn update(&mut self, state: usize, reward: f64) -> Result<f64, LearnError> {
        self.values.check_state(state)?;
        let td = reward - self.values.get(state, 0);
        self.values.add(state, 0, self.alpha * td);
        Ok(td)
    }

    /// Learns from a chosen candidate whose outcome leads to further choices:
    /// V(s) += alpha * (reward + discount * next_value - V(s)), `next_value` being e.g. the best
    /// candidate's value at the next decision.
    pub fn update_bootstrap(
        &mut self,
        state: usize,
        reward: f64,
        discount: f64,
        next_value: f64,
    ) -> Result<f64, LearnError> {
        self.values.check_state(state)?;
        let td = reward + discount * next_value - self.values.get(state, 0);
        self.values.add(state, 0, self.alpha * td);
        Ok(td)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn greedy_choice_and_single_entry_update() {
        let mut sel = StateSelector::new(10, 0.0, 0.5, 0.0).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        assert_eq!(sel.choose(&[], &mut rng).unwrap(), None);
        sel.update(7, 10.0).unwrap();
        let before = sel.table().clone();
        let pick = sel.choose(&[3, 7, 3, 9], &mut rng).unwrap().unwrap();
        assert_eq!((pick.candidate, pick.state, pick.value), (1, 7, 5.0));
        assert!(!pick.exploratory);
        sel.update(pick.state, 0.0).unwrap();
        let changed: Vec<usize> = (0..10)
            .filter(|&s| sel.table().get(s, 0) != before.get(s, 0))
            .collect();
        assert_eq!(changed, vec![7]);
        assert_eq!(sel.value(7).unwrap(), 2.5);
        assert!(sel.choose(&[10], &mut rng).is_err());
    }

    #[test]
    fn full_exploration_is_uniform() {
        let sel = StateSelector::new(4, 0.0, 0.1, 1.0).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut seen = [0; 3];
        for _ in 0..3000 {
            seen[sel.choose(&[0, 1, 2], &mut rng).unwrap().unwrap().candidate] += 1;
        }
        assert!(seen.iter().all(|&n| (850..1150).contains(&n)), "{seen:?}");
    }
}

//! The Q-table: one dense `f64` per (state, action) pair, stored row by row.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::LearnError;

/// Action values over dense state and action indices. Row `s` holds the values of all actions in `s`.
///
/// Index arguments out of range panic (like slice indexing); the learners check their inputs and
/// return [`LearnError`] instead, so only direct users of the table need to care.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawTable", into = "RawTable")]
pub struct QTable {
    states: usize,
    actions: usize,
    values: Vec<f64>,
}

#[inline]
fn below(
    index: usize,
    count: usize,
    out_of_range: impl FnOnce(usize, usize) -> LearnError,
) -> Result<(), LearnError> {
    if index < count {
        Ok(())
    } else {
        Err(out_of_range(index, count))
    }
}

impl QTable {
    /// A table with every value set to `initial`.
    pub fn new(states: usize, actions: usize, initial: f64) -> Result<Self, LearnError> {
        if states == 0 || actions == 0 {
            return Err(LearnError::EmptyTable { states, actions });
        }
        let len = states
            .checked_mul(actions)
            .ok_or(LearnError::TableTooLarge { states, actions })?;
        Ok(QTable {
            states,
            actions,
            values: vec![initial; len],
        })
    }

    /// A table from its values, row by row (`values[s * actions + a]`).
    pub fn from_values(
        states: usize,
        actions: usize,
        values: Vec<f64>,
    ) -> Result<Self, LearnError> {
        if states == 0 || actions == 0 {
            return Err(LearnError::EmptyTable { states, actions });
        }
        if states.checked_mul(actions) != Some(values.len()) {
            return Err(LearnError::ValueCount {
                states,
                actions,
                values: values.len(),
            });
        }
        Ok(QTable {
            states,
            actions,
            values,
        })
    }

    pub fn state_count(&self) -> usize {
        self.states
    }

    pub fn action_count(&self) -> usize {
        self.actions
    }

    /// `Ok` for a state index of this table, the learners' error for any other.
    #[inline]
    pub(crate) fn check_state(&self, state: usize) -> Result<(), LearnError> {
        below(state, self.states, |state, states| {
            LearnError::StateOutOfRange { state, states }
        })
    }

    /// `Ok` for an action index of this table, the learners' error for any other.
    #[inline]
    pub(crate) fn check_action(&self, action: usize) -> Result<(), LearnError> {
        below(action, self.actions, |action, actions| {
            LearnError::ActionOutOfRange { action, actions }
        })
    }

    /// All values, row by row.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    #[inline]
    pub fn get(&self, state: usize, action: usize) -> f64 {
        self.values[self.slot(state, action)]
    }

    #[inline]
    pub fn set(&mut self, state: usize, action: usize, value: f64) {
        let i = self.slot(state, action);
        self.values[i] = value;
    }

    /// Adds `delta` to one value.
    #[inline]
    pub fn add(&mut self, state: usize, action: usize, delta: f64) {
        let i = self.slot(state, action);
        self.values[i] += delta;
    }

    /// The values of all actions in `state`.
    #[inline]
    pub fn row(&self, state: usize) -> &[f64] {
        let start = state * self.actions;
        &self.values[start..start + self.actions]
    }

    #[inline]
    pub fn row_mut(&mut self, state: usize) -> &mut [f64] {
        let start = state * self.actions;
        &mut self.values[start..start + self.actions]
    }

    /// The highest value in `state`.
    #[inline]
    pub fn max(&self, state: usize) -> f64 {
        let row = self.row(state);
        row[1..]
            .iter()
            .fold(row[0], |m, &v| if v > m { v } else { m })
    }

    /// The best action in `state`; ties go to the lowest action index.
    #[inline]
    pub fn greedy(&self, state: usize) -> usize {
        let row = self.row(state);
        let mut best = 0;
        for (a, &v) in row.iter().enumerate().skip(1) {
            if v > row[best] {
                best = a;
            }
        }
        best
    }

    /// The best action in `state`; ties are broken uniformly at random by `rng`. The rng is only
    /// drawn from when there is a tie.
    #[inline]
    pub fn greedy_random_tie<R: Rng + ?Sized>(&self, state: usize, rng: &mut R) -> usize {
        let row = self.row(state);
        let mut best = 0;
        let mut ties = 1u32;
        for (a, &v) in row.iter().enumerate().skip(1) {
            if v > row[best] {
                best = a;
                ties = 1;
            } else if v == row[best] {
                // Reservoir sampling over the tied actions keeps the choice uniform in one pass.
                ties += 1;
                if rng.random_range(0..ties) == 0 {
                    best = a;
                }
            }
        }
        best
    }

    /// Sets every value to `value`.
    pub fn fill(&mut self, value: f64) {
        self.values.fill(value);
    }

    #[inline]
    fn slot(&self, state: usize, action: usize) -> usize {
        assert!(
            state < self.states && action < self.actions,
            "Q-table index ({state}, {action}) out of range ({} states, {} actions)",
            self.states,
            self.actions
        );
        state * self.actions + action
    }
}

/// The stored form of a table, checked on the way in.
#[derive(Serialize, Deserialize)]
struct RawTable {
    states: usize,
    actions: usize,
    values: Vec<f64>,
}

impl TryFrom<RawTable> for QTable {
    type Error = LearnError;
    fn try_from(raw: RawTable) -> Result<Self, LearnError> {
        QTable::from_values(raw.states, raw.actions, raw.values)
    }
}

impl From<QTable> for RawTable {
    fn from(t: QTable) -> Self {
        RawTable {
            states: t.states,
            actions: t.actions,
            values: t.values,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn greedy_and_max() {
        let mut t = QTable::new(2, 3, 0.0).unwrap();
        t.set(1, 2, 5.0);
        t.set(1, 0, -1.0);
        assert_eq!(t.greedy(1), 2);
        assert_eq!(t.max(1), 5.0);
        assert_eq!(t.greedy(0), 0, "ties go to the lowest index");
        assert_eq!(t.row(1), &[-1.0, 0.0, 5.0]);
    }

    #[test]
    fn random_ties_cover_all_tied_actions() {
        let mut t = QTable::new(1, 4, 1.0).unwrap();
        t.set(0, 3, 0.0);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut seen = [0usize; 4];
        for _ in 0..3000 {
            seen[t.greedy_random_tie(0, &mut rng)] += 1;
        }
        assert_eq!(seen[3], 0);
        for &n in &seen[..3] {
            assert!((800..1200).contains(&n), "{seen:?}");
        }
    }

    #[test]
    fn rejects_bad_shapes() {
        assert!(QTable::new(0, 3, 0.0).is_err());
        assert!(QTable::from_values(2, 2, vec![0.0; 3]).is_err());
        assert!(QTable::new(usize::MAX, 2, 0.0).is_err());
    }
}

//! The concurrent part of the state space (section 4.3 and Appendix A): what the other agents are
//! doing, encoded as a dense index.
//!
//! With `n` identical agents and `a` actions (not counting the *nil* action of an agent that has
//! started nothing), an agent sees the `n - 1` others:
//!
//! | approach | information | states |
//! |---|---|---|
//! | [`Approach::None`] (S0) | nothing | 1 |
//! | [`Approach::Actions`] (1) | each other agent's action or nil | (a+1)^(n-1) |
//! | [`Approach::Progress`] (2) | each other agent's action and progress interval, or nil | (a·t+1)^(n-1) |
//! | [`Approach::Counts`] (3) | how many agents run each action | C(n+a-1, a) |
//! | [`Approach::CappedCounts`] (4) | those counts capped at i−1 | calc-states(a, i, n) |
//!
//! Approaches 3 and 4 rank the count vectors densely in the order Algorithm 2 enumerates them (the
//! first action's count varies fastest), with a small precomputed table: no hashing.

use serde::{Deserialize, Serialize};

use crate::encode::{EncodeError, Variable};

/// Approaches 3 and 4 support at most this many actions (the counts live in a stack array).
pub const MAX_COUNTED_ACTIONS: usize = 64;

/// Which information about the other agents goes into the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Approach {
    /// S0: no cooperative information.
    None,
    /// Approach 1: the action (or nil) of each other agent.
    Actions,
    /// Approach 2: the action of each other agent and how far it is, in `intervals` equal intervals.
    Progress { intervals: usize },
    /// Approach 3: the number of other agents running each action.
    Counts,
    /// Approach 4: the number of other agents running each action, capped at `cap - 1`
    /// (`cap` = 2: whether anyone runs it).
    CappedCounts { cap: usize },
}

/// What one other agent is doing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OtherAgent {
    /// Its running action, or `None` for nil.
    pub action: Option<usize>,
    /// How far the action is, in [0, 1) (only approach 2 looks at it).
    pub progress: f64,
}

impl OtherAgent {
    pub const IDLE: OtherAgent = OtherAgent {
        action: None,
        progress: 0.0,
    };

    pub fn running(action: usize, progress: f64) -> Self {
        OtherAgent {
            action: Some(action),
            progress,
        }
    }
}

impl From<Option<usize>> for OtherAgent {
    fn from(action: Option<usize>) -> Self {
        OtherAgent {
            action,
            progress: 0.0,
        }
    }
}

/// One other agent's activity as an index decodes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Activity {
    pub action: usize,
    /// The progress interval (approach 2 only).
    pub interval: Option<usize>,
}

/// A decoded concurrency index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ConcurrencyState {
    /// S0 has one state that says nothing.
    Nothing,
    /// Approaches 1 and 2: per other agent, its activity or `None` for nil.
    Agents(Vec<Option<Activity>>),
    /// Approaches 3 and 4: per action, how many other agents run it (capped for approach 4).
    Counts(Vec<usize>),
}

/// Maps the other agents' activities to a dense index, for `agents` identical agents with `actions`
/// actions each.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConcurrencyEncoder {
    approach: Approach,
    agents: usize,
    actions: usize,
    states: usize,
    /// Radix of approaches 1 and 2 (values per other agent).
    radix: usize,
    /// Count cap of approaches 3 and 4 (n for approach 3: no count can reach it).
    cap: usize,
    /// Approaches 3 and 4: `cumulative[k * (n + 1) + b + 1]` = sum over j <= b of the number of
    /// count vectors over k actions, each below `cap`, with sum at most j; the slot for b = -1 is 0.
    cumulative: Vec<usize>,
}

impl ConcurrencyEncoder {
    pub fn new(approach: Approach, agents: usize, actions: usize) -> Result<Self, EncodeError> {
        let fail = |m: String| Err(EncodeError::Concurrency(m));
        if agents == 0 {
            return fail("there must be at least one agent".into());
        }
        if actions == 0 {
            return fail("there must be at least one action".into());
        }
        let others = agents - 1;
        let too_many = || EncodeError::TooManyStates {
            what: format!("{approach:?} with {agents} agents and {actions} actions"),
        };
        let mut enc = ConcurrencyEncoder {
            approach,
            agents,
            actions,
            states: 1,
            radix: 1,
            cap: 1,
            cumulative: Vec::new(),
        };
        match approach {
            Approach::None => {}
            Approach::Actions | Approach::Progress { .. } => {
                let per_agent = match approach {
                    Approach::Progress { intervals } => {
                        if intervals == 0 {
                            return fail("approach 2 needs at least one progress interval".into());
                        }
                        actions
                            .checked_mul(intervals)
                            .and_then(|v| v.checked_add(1))
                    }
                    _ => actions.checked_add(1),
                }
                .ok_or_else(too_many)?;
                enc.radix = per_agent;
                enc.states = checked_pow(per_agent, others).ok_or_else(too_many)?;
            }
            Approach::Counts | Approach::CappedCounts { .. } => {
                if actions > MAX_COUNTED_ACTIONS {
                    return fail(format!(
                        "approaches 3 and 4 support at most {MAX_COUNTED_ACTIONS} actions"
                    ));
                }
                enc.cap = match approach {
                    Approach::CappedCounts { cap: 0 } => {
                        return fail("approach 4 needs a cap of at least 1".into())
                    }
                    Approach::CappedCounts { cap } => cap.min(agents),
                    _ => agents,
                };
                enc.cumulative = cumulative_ways(actions, enc.cap, others).ok_or_else(too_many)?;
                enc.states = enc.ways(actions, others as isize);
            }
        }
        Ok(enc)
    }

    pub fn approach(&self) -> Approach {
        self.approach
    }

    pub fn agents(&self) -> usize {
        self.agents
    }

    pub fn actions(&self) -> usize {
        self.actions
    }

    pub fn state_count(&self) -> usize {
        self.states
    }

    /// This encoder as one variable of a [`crate::ProductEncoder`].
    pub fn variable(&self, name: impl Into<String>) -> Variable {
        Variable::new(name, self.states)
    }

    /// The index for the other agents' activities, at most `agents - 1` of them in a fixed order
    /// (missing ones count as nil). Approaches 3 and 4 ignore the order.
    #[inline]
    pub fn encode<I>(&self, others: I) -> Result<usize, EncodeError>
    where
        I: IntoIterator,
        I::Item: Into<OtherAgent>,
    {
        match self.approach {
            Approach::None => Ok(0),
            Approach::Actions | Approach::Progress { .. } => {
                let mut index = 0usize;
                let mut weight = 1usize;
                for (k, other) in others.into_iter().enumerate() {
                    let other = other.into();
                    self.check_other(k, other)?;
                    index += weight * self.digit(other);
                    weight = weight.wrapping_mul(self.radix);
                }
                Ok(index)
            }
            Approach::Counts | Approach::CappedCounts { .. } => {
                let mut counts = [0usize; MAX_COUNTED_ACTIONS];
                for (k, other) in others.into_iter().enumerate() {
                    let other = other.into();
                    self.check_other(k, other)?;
                    if let Some(a) = other.action {
                        counts[a] += 1;
                    }
                }
                for c in &mut counts[..self.actions] {
                    *c = (*c).min(self.cap - 1);
                }
                Ok(self.rank(&counts[..self.actions]))
            }
        }
    }

    /// Approaches 3 and 4 from the counts directly: `counts[a]` other agents run action `a`
    /// (capped here for approach 4).
    pub fn encode_counts(&self, counts: &[usize]) -> Result<usize, EncodeError> {
        if !matches!(
            self.approach,
            Approach::Counts | Approach::CappedCounts { .. }
        ) {
            return Err(EncodeError::Concurrency(format!(
                "{:?} is not a counting approach",
                self.approach
            )));
        }
        if counts.len() != self.actions {
            return Err(EncodeError::WrongArity {
                expected: self.actions,
                got: counts.len(),
            });
        }
        let total: usize = counts.iter().sum();
        if total >= self.agents {
            return Err(EncodeError::Concurrency(format!(
                "{total} agents counted but only {} others exist",
                self.agents - 1
            )));
        }
        let mut capped = [0usize; MAX_COUNTED_ACTIONS];
        for (c, &v) in capped.iter_mut().zip(counts) {
            *c = v.min(self.cap - 1);
        }
        Ok(self.rank(&capped[..self.actions]))
    }

    /// What state `index` says about the other agents.
    pub fn decode(&self, index: usize) -> Result<ConcurrencyState, EncodeError> {
        if index >= self.states {
            return Err(EncodeError::IndexOutOfRange {
                index,
                states: self.states,
            });
        }
        Ok(match self.approach {
            Approach::None => ConcurrencyState::Nothing,
            Approach::Actions | Approach::Progress { .. } => {
                let intervals = match self.approach {
                    Approach::Progress { intervals } => Some(intervals),
                    _ => None,
                };
                let mut rest = index;
                let agents = (0..self.agents - 1)
                    .map(|_| {
                        let digit = rest % self.radix;
                        rest /= self.radix;
                        (digit > 0).then(|| match intervals {
                            Some(t) => Activity {
                                action: (digit - 1) / t,
                                interval: Some((digit - 1) % t),
                            },
                            None => Activity {
                                action: digit - 1,
                                interval: None,
                            },
                        })
                    })
                    .collect();
                ConcurrencyState::Agents(agents)
            }
            Approach::Counts | Approach::CappedCounts { .. } => {
                ConcurrencyState::Counts(self.unrank(index))
            }
        })
    }

    #[inline]
    fn check_other(&self, k: usize, other: OtherAgent) -> Result<(), EncodeError> {
        if k + 1 >= self.agents {
            return Err(EncodeError::Concurrency(format!(
                "more than the {} other agents given",
                self.agents - 1
            )));
        }
        match other.action {
            Some(a) if a >= self.actions => Err(EncodeError::ValueOutOfRange {
                name: format!("action of other agent {k}"),
                value: a,
                size: self.actions,
            }),
            _ => Ok(()),
        }
    }

    #[inline]
    fn digit(&self, other: OtherAgent) -> usize {
        match (other.action, self.approach) {
            (None, _) => 0,
            (Some(a), Approach::Progress { intervals }) => {
                let scaled = other.progress * intervals as f64;
                let interval = if scaled >= intervals as f64 {
                    intervals - 1
                } else if scaled > 0.0 {
                    scaled as usize
                } else {
                    0
                };
                1 + a * intervals + interval
            }
            (Some(a), _) => 1 + a,
        }
    }

    /// Number of count vectors over `k` actions with sum at most `budget` (0 for a negative budget).
    #[inline]
    fn ways(&self, k: usize, budget: isize) -> usize {
        self.cumulative_at(k, budget) - self.cumulative_at(k, budget - 1)
    }

    /// Sum of `ways(k, b)` for b = 0..=budget.
    #[inline]
    fn cumulative_at(&self, k: usize, budget: isize) -> usize {
        let row = self.agents + 1;
        self.cumulative[k * row + (budget + 1) as usize]
    }

    /// Position of `counts` in Algorithm 2's enumeration order (the last action most significant).
    #[inline]
    fn rank(&self, counts: &[usize]) -> usize {
        let mut remaining = (self.agents - 1) as isize;
        let mut rank = 0;
        for x in (0..counts.len()).rev() {
            let c = counts[x] as isize;
            // Vectors agreeing above x with a smaller count v at x: ways(x, remaining - v), v < c.
            rank += self.cumulative_at(x, remaining) - self.cumulative_at(x, remaining - c);
            remaining -= c;
        }
        rank
    }

    fn unrank(&self, mut offset: usize) -> Vec<usize> {
        let mut counts = vec![0; self.actions];
        let mut remaining = (self.agents - 1) as isize;
        for x in (0..self.actions).rev() {
            let mut c = 0;
            while c + 1 < self.cap && (c as isize) < remaining {
                let below = self.ways(x, remaining - c as isize);
                if below > offset {
                    break;
                }
                offset -= below;
                c += 1;
            }
            counts[x] = c;
            remaining -= c as isize;
        }
        counts
    }
}

fn checked_pow(base: usize, exp: usize) -> Option<usize> {
    (0..exp).try_fold(1usize, |acc, _| acc.checked_mul(base))
}

/// The table behind [`ConcurrencyEncoder::rank`]: for k = 0..=actions and b = -1..=max_sum, the
/// cumulative sums over b of the number of vectors of k counts, each below `cap`, with sum at most b.
fn cumulative_ways(actions: usize, cap: usize, max_sum: usize) -> Option<Vec<usize>> {
    let row = max_sum + 2;
    // ways[k][b]: vectors of k counts in 0..cap with sum at most b.
    let mut ways = vec![vec![0usize; max_sum + 1]; actions + 1];
    ways[0].fill(1);
    for k in 1..=actions {
        for b in 0..=max_sum {
            let mut total = 0usize;
            for v in 0..cap.min(b + 1) {
                total = total.checked_add(ways[k - 1][b - v])?;
            }
            ways[k][b] = total;
        }
    }
    let mut cumulative = vec![0usize; (actions + 1) * row];
    for k in 0..=actions {
        for b in 0..=max_sum {
            cumulative[k * row + b + 1] = cumulative[k * row + b].checked_add(ways[k][b])?;
        }
    }
    Some(cumulative)
}

/// Binomial coefficient C(n, k) ("pascal(n, k)" of Eq. 4.3.3); `None` on overflow.
pub fn pascal(n: usize, k: usize) -> Option<usize> {
    if k > n {
        return Some(0);
    }
    let k = k.min(n - k);
    let mut result: u128 = 1;
    for j in 0..k {
        result = result * (n - j) as u128 / (j + 1) as u128;
        if result > usize::MAX as u128 {
            return None;
        }
    }
    Some(result as usize)
}

/// Eq. 4.3.1: states of approach 1, (a+1)^(n-1).
pub fn approach1_states(actions: usize, agents: usize) -> Option<usize> {
    checked_pow(actions.checked_add(1)?, agents.checked_sub(1)?)
}

/// Eq. 4.3.2: states of approach 2, (a·t+1)^(n-1).
pub fn approach2_states(actions: usize, agents: usize, intervals: usize) -> Option<usize> {
    checked_pow(
        actions.checked_mul(intervals)?.checked_add(1)?,
        agents.checked_sub(1)?,
    )
}

/// Eq. 4.3.3: states of approach 3, C(n+a-1, a).
pub fn approach3_states(actions: usize, agents: usize) -> Option<usize> {
    pascal((agents + actions).checked_sub(1)?, actions)
}

/// Eq. 4.3.4: the upper bound i^a of approach 4's state count.
pub fn approach4_upper_bound(actions: usize, cap: usize) -> Option<usize> {
    checked_pow(cap, actions)
}

/// Algorithm 2 of Appendix A, run as written: counts the count vectors over `actions` actions
/// (each below `cap`, `None` for no cap) whose sum stays below `agents`, by stepping an odometer
/// through all of them. Exponential; for checking and small cases. See [`ConcurrencyEncoder`] for
/// the fast dense ranking.
pub fn calc_states(actions: usize, cap: Option<usize>, agents: usize) -> usize {
    calc_states_list(actions, cap, agents).len()
}

/// The states Algorithm 2 visits, in its order (Tables A.1 and A.2 list them).
pub fn calc_states_list(actions: usize, cap: Option<usize>, agents: usize) -> Vec<Vec<usize>> {
    fn inc(counts: &mut [usize], x: usize, cap: Option<usize>, agents: usize) -> bool {
        if x >= counts.len() {
            return false;
        }
        counts[x] += 1;
        let sum: usize = counts.iter().sum();
        if cap.is_some_and(|i| counts[x] >= i) || sum >= agents {
            counts[x] = 0;
            return inc(counts, x + 1, cap, agents);
        }
        true
    }
    let mut counts = vec![0; actions];
    let mut states = Vec::new();
    loop {
        states.push(counts.clone());
        if !inc(&mut counts, 0, cap, agents) {
            return states;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_ranking_is_a_bijection_in_algorithm_order() {
        for agents in 1..=6 {
            for actions in 1..=4 {
                for cap in [None, Some(1), Some(2), Some(3)] {
                    let approach = match cap {
                        None => Approach::Counts,
                        Some(cap) => Approach::CappedCounts { cap },
                    };
                    let enc = ConcurrencyEncoder::new(approach, agents, actions).unwrap();
                    let list = calc_states_list(actions, cap, agents);
                    assert_eq!(
                        enc.state_count(),
                        list.len(),
                        "{approach:?} n={agents} a={actions}"
                    );
                    for (i, counts) in list.iter().enumerate() {
                        assert_eq!(enc.encode_counts(counts).unwrap(), i);
                        assert_eq!(
                            enc.decode(i).unwrap(),
                            ConcurrencyState::Counts(counts.clone())
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn per_agent_approaches_round_trip() {
        let enc = ConcurrencyEncoder::new(Approach::Progress { intervals: 3 }, 3, 2).unwrap();
        assert_eq!(enc.state_count(), 49);
        let i = enc
            .encode([OtherAgent::running(1, 0.5), OtherAgent::IDLE])
            .unwrap();
        assert_eq!(
            enc.decode(i).unwrap(),
            ConcurrencyState::Agents(vec![
                Some(Activity {
                    action: 1,
                    interval: Some(1)
                }),
                None
            ])
        );
        assert_eq!(
            enc.encode([OtherAgent::running(0, 1.0)]).unwrap(),
            3,
            "progress 1 is the last interval"
        );
        let enc = ConcurrencyEncoder::new(Approach::Actions, 3, 2).unwrap();
        let mut seen = vec![false; enc.state_count()];
        for a in [None, Some(0), Some(1)] {
            for b in [None, Some(0), Some(1)] {
                let i = enc.encode([a, b]).unwrap();
                assert!(!seen[i]);
                seen[i] = true;
            }
        }
        assert!(seen.iter().all(|&s| s));
    }

    #[test]
    fn bad_input_is_an_error() {
        let enc = ConcurrencyEncoder::new(Approach::Counts, 3, 2).unwrap();
        assert!(enc.encode([Some(2)]).is_err());
        assert!(enc.encode([Some(0), Some(0), Some(0)]).is_err());
        assert!(enc.encode_counts(&[2, 1]).is_err());
        assert!(enc.decode(6).is_err());
        assert!(ConcurrencyEncoder::new(Approach::Counts, 0, 2).is_err());
        assert!(ConcurrencyEncoder::new(Approach::Progress { intervals: 0 }, 3, 2).is_err());
        assert!(ConcurrencyEncoder::new(Approach::Actions, 100, 10).is_err());
    }
}

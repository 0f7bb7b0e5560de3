//! Small deterministic SMDPs for the tests, a driver that lets the library's learners run episodes
//! in them, and value iteration to know their optimal values independently.

#![allow(dead_code)]

use braiin_learn::{Agent, Hyperparameters, Learner, QTable, UpdateRule};
use rand::Rng;

/// Value of actions a state does not have: never the max, so never bootstrapped from.
pub const NO_ACTION: f64 = -1e12;

#[derive(Clone, Debug)]
pub struct Transition {
    pub action: usize,
    /// `None`: the action terminates the episode.
    pub next: Option<usize>,
    pub tau: f64,
    /// Given when the action completes.
    pub reward: f64,
}

#[derive(Clone, Debug)]
pub struct Smdp {
    pub states: usize,
    pub actions: usize,
    /// Per state, its available actions.
    pub moves: Vec<Vec<Transition>>,
}

impl Smdp {
    pub fn fresh_table(&self) -> QTable {
        let mut t = QTable::new(self.states, self.actions, NO_ACTION).unwrap();
        for (s, moves) in self.moves.iter().enumerate() {
            for m in moves {
                t.set(s, m.action, 0.0);
            }
        }
        t
    }

    pub fn learner(&self, hp: Hyperparameters) -> Learner {
        Learner::new(self.fresh_table(), hp).unwrap()
    }

    fn best_move(&self, learner: &Learner, s: usize) -> usize {
        let moves = &self.moves[s];
        let mut best = 0;
        for k in 1..moves.len() {
            if learner.table().get(s, moves[k].action) > learner.table().get(s, moves[best].action)
            {
                best = k;
            }
        }
        best
    }

    /// One episode from `start`: moves are chosen uniformly at random with probability `explore`,
    /// else greedily among the state's own actions; rewards arrive at completion. Stops after
    /// `max_steps` decisions (the pending action is then dropped).
    pub fn episode<R: Rng>(
        &self,
        learner: &mut Learner,
        agent: &mut Agent,
        start: usize,
        explore: f64,
        max_steps: usize,
        rng: &mut R,
    ) {
        let mut s = start;
        let mut t = 0.0;
        for _ in 0..max_steps {
            let moves = &self.moves[s];
            let k = if rng.random::<f64>() < explore {
                rng.random_range(0..moves.len())
            } else {
                self.best_move(learner, s)
            };
            let m = &moves[k];
            learner.start(agent, s, m.action, t).unwrap();
            t += m.tau;
            learner.reward(agent, m.reward, t).unwrap();
            match m.next {
                Some(next) => {
                    learner.complete(agent, next, t).unwrap();
                    s = next;
                }
                None => {
                    learner.complete_terminal(agent, t).unwrap();
                    return;
                }
            }
        }
        agent.abandon();
    }

    /// Optimal action values under the library's discounting convention (see `learner` docs):
    /// Q(s,a) = d * (r - penalty * tau) + d * max Q(s'), d = gamma (Q-learning) or gamma^tau (SMDPQ).
    pub fn value_iteration(&self, hp: &Hyperparameters, sweeps: usize) -> Vec<Vec<f64>> {
        let mut q: Vec<Vec<f64>> = self.moves.iter().map(|m| vec![0.0; m.len()]).collect();
        for _ in 0..sweeps {
            let max: Vec<f64> = q
                .iter()
                .map(|row| row.iter().cloned().fold(f64::NEG_INFINITY, f64::max))
                .collect();
            for (s, moves) in self.moves.iter().enumerate() {
                for (k, m) in moves.iter().enumerate() {
                    let d = match hp.rule {
                        UpdateRule::QLearning => hp.gamma,
                        UpdateRule::Smdpq => hp.gamma.powf(m.tau),
                    };
                    let future = m.next.map_or(0.0, |n| max[n]);
                    q[s][k] = d * (m.reward - hp.time_penalty * m.tau) + d * future;
                }
            }
        }
        q
    }

    /// The learnt values of each state's own actions, in the order of `moves`.
    pub fn learnt(&self, learner: &Learner) -> Vec<Vec<f64>> {
        self.moves
            .iter()
            .enumerate()
            .map(|(s, moves)| {
                moves
                    .iter()
                    .map(|m| learner.table().get(s, m.action))
                    .collect()
            })
            .collect()
    }
}

/// The positions of the values within `tol` of the row's best.
pub fn best_set(row: &[f64], tol: f64) -> Vec<usize> {
    let best = row.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    (0..row.len()).filter(|&k| row[k] >= best - tol).collect()
}

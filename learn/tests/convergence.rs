//! Property tests: on random small deterministic problems the learners, driven by their own
//! epsilon-greedy choice, reach the optimal values found by value iteration; and TRS picks the same
//! actions as SMDPQ whenever the three properties of section 3.3.1 hold.

mod common;

use braiin_learn::{Agent, Hyperparameters, Learner, UpdateRule};
use common::{best_set, Smdp, Transition};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Runs episodes from random start states with the learner's own epsilon-greedy choice.
fn train(problem: &Smdp, learner: &mut Learner, seed: u64, episodes: usize, max_steps: usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut agent = Agent::new();
    for _ in 0..episodes {
        let mut s = rng.random_range(0..problem.states);
        let mut t = 0.0;
        let mut ended = false;
        for _ in 0..max_steps {
            let a = learner.act(&mut agent, s, t, &mut rng).unwrap();
            let m = problem.moves[s].iter().find(|m| m.action == a).unwrap();
            t += m.tau;
            learner.reward(&mut agent, m.reward, t).unwrap();
            match m.next {
                Some(next) => {
                    learner.complete(&mut agent, next, t).unwrap();
                    s = next;
                }
                None => {
                    learner.finish(&mut agent, t).unwrap();
                    ended = true;
                    break;
                }
            }
        }
        if !ended {
            agent.abandon();
        }
    }
}

/// Random SMDPs of 2 to `max_states - 1` states and 2 or 3 actions: each state's action `a` is
/// `transition(states, s, a, cell)` for a random `cell` (its next state, drawn as a chance of
/// ending, and a number) of `number`.
fn random_smdp<N: Strategy + Clone + 'static>(
    max_states: usize,
    number: N,
    transition: impl Fn(usize, usize, usize, (Option<usize>, N::Value)) -> Transition + Clone + 'static,
) -> impl Strategy<Value = Smdp> {
    (2usize..max_states, 2usize..4).prop_flat_map(move |(states, actions)| {
        let cell = (prop::option::weighted(0.7, 0..states), number.clone());
        let transition = transition.clone();
        prop::collection::vec(prop::collection::vec(cell, actions), states).prop_map(move |rows| {
            Smdp {
                states,
                actions,
                moves: rows
                    .into_iter()
                    .enumerate()
                    .map(|(s, row)| {
                        row.into_iter()
                            .enumerate()
                            .map(|(action, cell)| transition(states, s, action, cell))
                            .collect()
                    })
                    .collect(),
            }
        })
    })
}

/// A random deterministic chain: every action of every state leads to a random state or ends the
/// episode, with a random reward; all actions take one step.
fn chain() -> impl Strategy<Value = Smdp> {
    random_smdp(6, -10.0f64..10.0, |_, _, action, (next, reward)| {
        Transition {
            action,
            next,
            tau: 1.0,
            reward,
        }
    })
}

/// A random SMDP with the three properties: reward only on termination, the same for every
/// terminal, and time to minimise. Action 0 of state s moves on to s + 1 (or ends from the last
/// state), so every state can terminate; the other actions go anywhere, cycles included.
fn timed_problem() -> impl Strategy<Value = Smdp> {
    random_smdp(7, 1u32..9, |states, s, action, (next, tau)| {
        let next = if action == 0 {
            (s + 1 < states).then_some(s + 1)
        } else {
            next
        };
        Transition {
            action,
            next,
            tau: tau as f64,
            reward: if next.is_none() { 100.0 } else { 0.0 },
        }
    })
}

fn assert_close(
    problem: &Smdp,
    learner: &Learner,
    hp: &Hyperparameters,
    tol: f64,
) -> Result<(), TestCaseError> {
    let optimal = problem.value_iteration(hp, 2000);
    let learnt = problem.learnt(learner);
    for (s, (o, l)) in optimal.iter().zip(&learnt).enumerate() {
        for (a, (x, y)) in o.iter().zip(l).enumerate() {
            prop_assert!(
                (x - y).abs() <= tol * (1.0 + x.abs()),
                "state {} action {}: optimal {} learnt {}",
                s,
                a,
                x,
                y
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn q_learning_reaches_the_optimal_values(problem in chain(), seed in any::<u64>()) {
        let hp = Hyperparameters { alpha: 0.5, gamma: 0.9, epsilon: 0.5, ..Default::default() };
        let mut learner = problem.learner(hp);
        train(&problem, &mut learner, seed, 3000, 30);
        assert_close(&problem, &learner, &hp, 1e-6)?;
    }

    #[test]
    fn q_lambda_reaches_the_optimal_values(problem in chain(), seed in any::<u64>(), lambda in 0.1f64..0.95) {
        let hp = Hyperparameters { alpha: 0.3, gamma: 0.9, lambda, epsilon: 0.5, ..Default::default() };
        let mut learner = problem.learner(hp);
        train(&problem, &mut learner, seed, 4000, 30);
        assert_close(&problem, &learner, &hp, 1e-6)?;
    }

    #[test]
    fn potential_shaping_shifts_values_by_the_potential(problem in chain(), seed in any::<u64>(),
                                                      phi in prop::collection::vec(-20.0f64..20.0, 6)) {
        let hp = Hyperparameters { alpha: 0.5, gamma: 0.9, epsilon: 0.5, ..Default::default() };
        let mut learner = problem.learner(hp);
        let potential = phi.clone();
        learner.set_potential(move |s| potential[s]);
        train(&problem, &mut learner, seed, 3000, 30);
        // Shaped values are Q*(s, a) - phi(s), so every greedy choice is the unshaped one.
        let optimal = problem.value_iteration(&hp, 2000);
        for (s, row) in problem.learnt(&learner).iter().enumerate() {
            for (k, v) in row.iter().enumerate() {
                let expected = optimal[s][k] - phi[s];
                prop_assert!((v - expected).abs() < 1e-6 * (1.0 + expected.abs()), "{} vs {}", v, expected);
            }
        }
    }

    #[test]
    fn trs_and_smdpq_choose_the_same_actions(problem in timed_problem(), seed in any::<u64>()) {
        // TRS as in Eq. 3.3.2: one-step Q-learning, gamma 1, reward -tau per action.
        let trs = Hyperparameters { rule: UpdateRule::QLearning, alpha: 1.0, gamma: 1.0,
                                    time_penalty: 1.0, epsilon: 1.0, ..Default::default() };
        let smdpq = Hyperparameters { rule: UpdateRule::Smdpq, alpha: 1.0, gamma: 0.9,
                                      epsilon: 1.0, ..Default::default() };
        let mut with_trs = problem.learner(trs);
        let mut with_smdpq = problem.learner(smdpq);
        train(&problem, &mut with_trs, seed, 3000, 60);
        train(&problem, &mut with_smdpq, seed ^ 1, 3000, 60);
        assert_close(&problem, &with_trs, &trs, 1e-9)?;
        assert_close(&problem, &with_smdpq, &smdpq, 1e-9)?;
        let (a, b) = (problem.learnt(&with_trs), problem.learnt(&with_smdpq));
        for s in 0..problem.states {
            prop_assert_eq!(best_set(&a[s], 1e-9), best_set(&b[s], 1e-12), "state {}: {:?} vs {:?}", s, a[s], b[s]);
        }
    }
}

//! Section 3.3.2: the two SMDPs where Q-learning with TRS and SMDPQ disagree, solved by the
//! library's learners (alpha = 1, gamma = 0.99) and checked against the values the thesis prints.

mod common;

use braiin_learn::{Agent, Hyperparameters, Learner, UpdateRule};
use common::{Smdp, Transition};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const S: usize = 0;
const S_PRIME: usize = 1;
const A1: usize = 0;
const A2: usize = 1;
const A3: usize = 2;

fn trs() -> Hyperparameters {
    Hyperparameters {
        rule: UpdateRule::QLearning,
        alpha: 1.0,
        gamma: 0.99,
        time_penalty: 1.0,
        ..Default::default()
    }
}

fn smdpq() -> Hyperparameters {
    Hyperparameters {
        rule: UpdateRule::Smdpq,
        alpha: 1.0,
        gamma: 0.99,
        ..Default::default()
    }
}

/// Fig. 3.1: S -A1 (tau 1, +100)-> T, or S -A2 (tau 2, +50)-> S' -A3 (tau 50, +100)-> T.
fn figure_3_1() -> Smdp {
    let t = |action, next, tau, reward| Transition {
        action,
        next,
        tau,
        reward,
    };
    Smdp {
        states: 2,
        actions: 3,
        moves: vec![
            vec![t(A1, None, 1.0, 100.0), t(A2, Some(S_PRIME), 2.0, 50.0)],
            vec![t(A3, None, 50.0, 100.0)],
        ],
    }
}

/// Fig. 3.2: S -A1 (tau 60, +100)-> T1, or S -A2 (tau 1, +50)-> T2.
fn figure_3_2() -> Smdp {
    Smdp {
        states: 1,
        actions: 2,
        moves: vec![vec![
            Transition {
                action: A1,
                next: None,
                tau: 60.0,
                reward: 100.0,
            },
            Transition {
                action: A2,
                next: None,
                tau: 1.0,
                reward: 50.0,
            },
        ]],
    }
}

/// Explores uniformly until the values stop changing.
fn learn(problem: &Smdp, hp: Hyperparameters) -> Learner {
    let mut learner = problem.learner(hp);
    let mut agent = Agent::new();
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    for _ in 0..200 {
        problem.episode(&mut learner, &mut agent, S, 1.0, 10, &mut rng);
    }
    learner
}

fn one_decimal(x: f64) -> String {
    format!("{x:.1}")
}

/// `problem` learnt with TRS and with SMDPQ, each checked against what it should have learnt: the
/// values of A1 and A2 at S (to one decimal) and the action it then prefers at S. The two
/// learners, TRS's first.
fn learn_and_check(
    problem: &Smdp,
    trs_learns: ([&str; 2], usize),
    smdpq_learns: ([&str; 2], usize),
) -> [Learner; 2] {
    [(trs(), trs_learns), (smdpq(), smdpq_learns)].map(|(hp, (values, best))| {
        let learner = learn(problem, hp);
        let q = |a| one_decimal(learner.table().get(S, a));
        assert_eq!([q(A1), q(A2)], values, "{:?}", hp.rule);
        assert_eq!(learner.best_action(S).unwrap(), best, "{:?}", hp.rule);
        learner
    })
}

#[test]
fn figure_3_1_rewards_in_non_terminal_states() {
    let problem = figure_3_1();
    // TRS goes straight to T, SMDPQ through S'.
    let [with_trs, with_smdpq] =
        learn_and_check(&problem, (["98.0", "96.5"], A1), (["99.0", "108.3"], A2));
    // Both agree with value iteration.
    for (l, hp) in [(&with_trs, trs()), (&with_smdpq, smdpq())] {
        let vi = problem.value_iteration(&hp, 10);
        let learnt = problem.learnt(l);
        for (a, b) in vi.iter().flatten().zip(learnt.iter().flatten()) {
            assert!((a - b).abs() < 1e-9, "{vi:?} vs {learnt:?}");
        }
    }
}

#[test]
fn figure_3_2_different_rewards_in_terminal_states() {
    // TRS prefers the quick T2, SMDPQ the richer T1.
    learn_and_check(
        &figure_3_2(),
        (["39.6", "48.5"], A2),
        (["54.7", "49.5"], A1),
    );
}

#[test]
fn figure_3_1_by_single_alpha_one_updates() {
    // The thesis' own calculation: one update per transition, back to front, with alpha = 1.
    for (hp, expected) in [(trs(), ["98.0", "96.5"]), (smdpq(), ["99.0", "108.3"])] {
        let problem = figure_3_1();
        let mut learner = problem.learner(hp);
        let mut agent = Agent::new();
        learner.start(&mut agent, S_PRIME, A3, 2.0).unwrap();
        learner.reward(&mut agent, 100.0, 52.0).unwrap();
        learner.complete_terminal(&mut agent, 52.0).unwrap();
        learner.start(&mut agent, S, A2, 0.0).unwrap();
        learner.reward(&mut agent, 50.0, 2.0).unwrap();
        learner.complete(&mut agent, S_PRIME, 2.0).unwrap();
        learner.start(&mut agent, S, A1, 0.0).unwrap();
        learner.reward(&mut agent, 100.0, 1.0).unwrap();
        learner.complete_terminal(&mut agent, 1.0).unwrap();
        let got = [A1, A2].map(|a| one_decimal(learner.table().get(S, a)));
        assert_eq!(got, expected.map(String::from), "{:?}", hp.rule);
    }
}

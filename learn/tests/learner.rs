//! The learner's bookkeeping: shared tables, per-agent pending decisions, reward timing, traces,
//! exploration and errors.

use braiin_learn::{
    Agent, Bootstrap, Hyperparameters, LearnError, Learner, QTable, TieBreak, UpdateRule,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn learner(states: usize, actions: usize, hp: Hyperparameters) -> Learner {
    Learner::new(QTable::new(states, actions, 0.0).unwrap(), hp).unwrap()
}

const G: f64 = 0.9;

/// What one action of `tau` time units that ends the episode earns in a one-state table.
fn terminal_value(hp: Hyperparameters, tau: f64) -> f64 {
    let mut l = learner(1, 1, hp);
    let mut agent = Agent::new();
    l.start(&mut agent, 0, 0, 0.0).unwrap();
    l.complete_terminal(&mut agent, tau).unwrap();
    l.table().get(0, 0)
}

fn smdpq() -> Hyperparameters {
    Hyperparameters {
        rule: UpdateRule::Smdpq,
        alpha: 0.5,
        gamma: G,
        ..Default::default()
    }
}

#[test]
fn agents_sharing_a_table_keep_their_own_decisions() {
    let mut l = learner(3, 2, smdpq());
    l.table_mut().set(2, 1, 10.0);
    let (mut a, mut b) = (Agent::new(), Agent::new());
    l.start(&mut a, 0, 0, 0.0).unwrap();
    l.start(&mut b, 1, 1, 1.0).unwrap();
    assert_eq!(a.pending(), Some((0, 0)));
    assert_eq!(b.pending(), Some((1, 1)));
    // b runs from 1 to 3, a from 0 to 5; both end in state 2 (max value 10).
    l.complete(&mut b, 2, 3.0).unwrap();
    l.complete(&mut a, 2, 5.0).unwrap();
    assert!((l.table().get(1, 1) - 0.5 * G.powi(2) * 10.0).abs() < 1e-12);
    assert!((l.table().get(0, 0) - 0.5 * G.powi(5) * 10.0).abs() < 1e-12);
    assert_eq!(a.pending(), None);
    assert_eq!(l.update_count(), 2);
}

#[test]
fn rewards_are_discounted_to_the_start_of_the_action() {
    let mut l = learner(
        2,
        1,
        Hyperparameters {
            alpha: 1.0,
            ..smdpq()
        },
    );
    let mut agent = Agent::new();
    l.start(&mut agent, 0, 0, 10.0).unwrap();
    l.reward(&mut agent, 4.0, 11.0).unwrap(); // 1 unit in
    l.reward(&mut agent, 2.0, 13.0).unwrap(); // at completion
    l.complete_terminal(&mut agent, 13.0).unwrap();
    let expected = 4.0 * G + 2.0 * G.powi(3);
    assert!((l.table().get(0, 0) - expected).abs() < 1e-12);

    // One-step Q-learning counts the whole action as one step: every reward is worth gamma.
    let mut l = learner(
        2,
        1,
        Hyperparameters {
            alpha: 1.0,
            gamma: G,
            ..Default::default()
        },
    );
    l.start(&mut agent, 0, 0, 10.0).unwrap();
    l.reward(&mut agent, 4.0, 11.0).unwrap();
    l.reward(&mut agent, 2.0, 13.0).unwrap();
    l.complete_terminal(&mut agent, 13.0).unwrap();
    assert!((l.table().get(0, 0) - 6.0 * G).abs() < 1e-12);
}

#[test]
fn deferred_rewards_reach_each_agent_when_its_own_action_ends() {
    // tau_cont: a reward for all agents at time 4; a ends at 4, b only at 9.
    let mut l = learner(
        1,
        1,
        Hyperparameters {
            alpha: 1.0,
            ..smdpq()
        },
    );
    let (mut a, mut b) = (Agent::new(), Agent::new());
    l.start(&mut a, 0, 0, 0.0).unwrap();
    l.start(&mut b, 0, 0, 1.0).unwrap();
    l.defer_reward(&mut a, 100.0);
    l.defer_reward(&mut b, 100.0);
    l.complete_terminal(&mut a, 4.0).unwrap();
    assert!((l.table().get(0, 0) - 100.0 * G.powi(4)).abs() < 1e-9);
    l.table_mut().set(0, 0, 0.0);
    l.complete_terminal(&mut b, 9.0).unwrap();
    assert!((l.table().get(0, 0) - 100.0 * G.powi(8)).abs() < 1e-9);
    // A deferred reward given while idle is picked up by the next action.
    l.defer_reward(&mut a, 7.0);
    l.table_mut().set(0, 0, 0.0);
    l.start(&mut a, 0, 0, 0.0).unwrap();
    l.complete_terminal(&mut a, 1.0).unwrap();
    assert!((l.table().get(0, 0) - 7.0 * G).abs() < 1e-12);
}

#[test]
fn time_penalty_is_trs() {
    for rule in [UpdateRule::QLearning, UpdateRule::Smdpq] {
        let hp = Hyperparameters {
            rule,
            alpha: 1.0,
            gamma: G,
            time_penalty: 0.2,
            ..Default::default()
        };
        let value = terminal_value(hp, 5.0);
        // One-step Q-learning: the thesis' lump -0.2 * 5, discounted by gamma like any completion
        // reward. SMDPQ: 0.2 per time unit while the action runs, each discounted to its start.
        let expected = match rule {
            UpdateRule::QLearning => -G * 0.2 * 5.0,
            UpdateRule::Smdpq => -0.2 * (1.0 + G + G * G + G.powi(3) + G.powi(4)),
        };
        assert!(
            (value - expected).abs() < 1e-12,
            "{rule:?}: {value} vs {expected}"
        );
    }
}

#[test]
fn under_smdpq_a_longer_action_always_costs_more_time_penalty() {
    // gamma 0.99 per second: a lump -c * tau * gamma^tau would peak at tau = 100 s and then make
    // slower actions look cheaper.
    let hp = Hyperparameters {
        rule: UpdateRule::Smdpq,
        alpha: 1.0,
        gamma: 0.99,
        time_penalty: 0.2,
        ..Default::default()
    };
    let mut previous = 0.0;
    for tau in [10.0, 50.0, 100.0, 200.0, 400.0, 1000.0] {
        let value = terminal_value(hp, tau);
        assert!(
            value < previous,
            "tau {tau}: {value} is not below {previous}"
        );
        previous = value;
    }
}

#[test]
fn watkins_traces_spread_the_error_and_are_cut_by_exploration() {
    let hp = Hyperparameters {
        alpha: 0.5,
        gamma: G,
        lambda: 0.8,
        ..Default::default()
    };
    let mut l = learner(4, 2, hp);
    let mut agent = Agent::new();
    // 0 -a0-> 1 -a0-> terminal with reward 10, all greedy (ties count as greedy).
    l.start(&mut agent, 0, 0, 0.0).unwrap();
    l.complete(&mut agent, 1, 1.0).unwrap();
    assert_eq!(l.table().get(0, 0), 0.0);
    assert_eq!(agent.trace_len(), 1);
    l.start(&mut agent, 1, 0, 1.0).unwrap();
    l.reward(&mut agent, 10.0, 2.0).unwrap();
    let td = l.complete_terminal(&mut agent, 2.0).unwrap();
    assert!((td - 10.0 * G).abs() < 1e-12);
    assert!((l.table().get(1, 0) - 0.5 * td).abs() < 1e-12);
    // The earlier pair moved by alpha * td * (gamma * lambda).
    assert!((l.table().get(0, 0) - 0.5 * td * G * 0.8).abs() < 1e-12);
    assert_eq!(agent.trace_len(), 0, "terminal completion ends the traces");

    // Now state 2 -> 1 greedily, then an exploratory action in 1 cuts the trace of (2, 0).
    l.start(&mut agent, 2, 0, 0.0).unwrap();
    l.complete(&mut agent, 1, 1.0).unwrap();
    let before = l.table().get(2, 0);
    assert_eq!(agent.trace_len(), 1);
    l.start(&mut agent, 1, 1, 1.0).unwrap(); // (1, 1) = 0 < (1, 0): exploratory
    assert_eq!(agent.trace_len(), 0);
    l.reward(&mut agent, 50.0, 2.0).unwrap();
    l.complete_terminal(&mut agent, 2.0).unwrap();
    assert_eq!(
        l.table().get(2, 0),
        before,
        "the exploratory step's error must not reach (2, 0)"
    );
    assert!(l.table().get(1, 1) > 0.0);
}

#[test]
fn runs_are_deterministic_per_seed() {
    let run = |seed| {
        let mut l = learner(
            50,
            3,
            Hyperparameters {
                epsilon: 0.3,
                lambda: 0.5,
                ..Default::default()
            },
        );
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut agents = [Agent::new(), Agent::new(), Agent::new()];
        for step in 0..3000usize {
            let k = step % 3;
            let s = (step * 7 + k) % 50;
            let a = l.step(&mut agents[k], s, step as f64, &mut rng).unwrap();
            l.reward(
                &mut agents[k],
                (s * (a + 1)) as f64 % 5.0,
                step as f64 + 0.5,
            )
            .unwrap();
        }
        l.into_table()
    };
    assert_eq!(run(1), run(1));
    assert_ne!(run(1), run(2));
}

#[test]
fn epsilon_greedy_explores_at_the_set_rate_and_decays() {
    let mut l = learner(
        1,
        4,
        Hyperparameters {
            epsilon: 0.2,
            epsilon_decay: 0.5,
            epsilon_min: 0.01,
            tie_break: TieBreak::Lowest,
            ..Default::default()
        },
    );
    l.table_mut().set(0, 2, 1.0);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let n = 20000;
    let off_greedy = (0..n)
        .filter(|_| l.choose(0, &mut rng).unwrap().action != 2)
        .count();
    // Exploration picks one of 4 actions, 3 of them not greedy: 0.2 * 3/4 = 15%.
    let rate = off_greedy as f64 / n as f64;
    assert!((rate - 0.15).abs() < 0.01, "{rate}");
    l.decay_epsilon();
    assert_eq!(l.epsilon(), 0.1);
    for _ in 0..10 {
        l.decay_epsilon();
    }
    assert_eq!(l.epsilon(), 0.01);
    l.set_epsilon(0.0);
    assert!((0..100).all(|_| l.choose(0, &mut rng).unwrap()
        == braiin_learn::Choice {
            action: 2,
            exploratory: false
        }));
}

#[test]
fn misuse_is_an_error_not_a_panic() {
    let mut l = learner(3, 2, Hyperparameters::default());
    let mut agent = Agent::new();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    assert_eq!(
        l.complete(&mut agent, 1, 1.0),
        Err(LearnError::NoPendingAction)
    );
    assert_eq!(
        l.reward(&mut agent, 1.0, 1.0),
        Err(LearnError::NoPendingAction)
    );
    assert!(matches!(
        l.start(&mut agent, 3, 0, 0.0),
        Err(LearnError::StateOutOfRange { .. })
    ));
    assert!(matches!(
        l.start(&mut agent, 0, 2, 0.0),
        Err(LearnError::ActionOutOfRange { .. })
    ));
    assert!(matches!(
        l.act(&mut agent, 9, 0.0, &mut rng),
        Err(LearnError::StateOutOfRange { .. })
    ));
    l.start(&mut agent, 0, 0, 0.0).unwrap();
    assert_eq!(
        l.start(&mut agent, 0, 1, 0.0),
        Err(LearnError::ActionPending)
    );
    assert!(matches!(
        l.complete(&mut agent, 7, 1.0),
        Err(LearnError::StateOutOfRange { .. })
    ));
    assert_eq!(
        agent.pending(),
        Some((0, 0)),
        "a rejected completion keeps the action pending"
    );
    assert!(l.finish(&mut agent, 1.0).unwrap().is_some());
    assert_eq!(l.finish(&mut agent, 2.0).unwrap(), None);
    let bad = Hyperparameters {
        lambda: -0.1,
        ..Default::default()
    };
    assert!(Learner::new(QTable::new(1, 1, 0.0).unwrap(), bad).is_err());
}

/// An on-policy learner of 2 states and 2 actions that takes the whole error (alpha 1).
fn on_policy() -> Learner {
    let hp = Hyperparameters {
        alpha: 1.0,
        ..smdpq()
    };
    let mut l = learner(2, 2, hp);
    l.set_bootstrap(Bootstrap::NextAction);
    l
}

#[test]
fn on_policy_updates_bootstrap_from_the_next_action_taken() {
    let mut l = on_policy();
    // State 1: action 0 is worth 10, action 1 (the best) 20.
    l.table_mut().set(1, 0, 10.0);
    l.table_mut().set(1, 1, 20.0);
    let mut agent = Agent::new();
    l.start(&mut agent, 0, 0, 0.0).unwrap();
    l.reward(&mut agent, 1.0, 0.0).unwrap();
    l.complete(&mut agent, 1, 2.0).unwrap();
    // Nothing is learnt until the next action is known.
    assert_eq!(l.table().get(0, 0), 0.0);
    assert!(agent.awaiting_next() && agent.unlearnt() && agent.pending().is_none());
    // A reward after the completion still belongs to the completed action.
    l.reward(&mut agent, 2.0, 3.0).unwrap();
    l.start(&mut agent, 1, 0, 3.0).unwrap();
    // Q-learning would bootstrap from 20; the action taken is worth 10.
    let expected = 1.0 + G.powi(3) * 2.0 + G.powi(2) * 10.0;
    assert!((l.table().get(0, 0) - expected).abs() < 1e-12);
    assert!(!agent.awaiting_next());
    assert_eq!(l.update_count(), 1);
}

#[test]
fn on_policy_steps_without_a_next_action_still_learn() {
    // The game ends after the action completed: a terminal state, no bootstrap.
    let mut l = on_policy();
    l.table_mut().set(1, 1, 20.0);
    let mut agent = Agent::new();
    l.start(&mut agent, 0, 0, 0.0).unwrap();
    l.complete(&mut agent, 1, 1.0).unwrap();
    l.reward(&mut agent, -5.0, 1.0).unwrap();
    l.complete_terminal(&mut agent, 4.0).unwrap();
    assert!((l.table().get(0, 0) - G * -5.0).abs() < 1e-12);
    assert!(!agent.unlearnt());
    // The game stops undecided after it completed: the state's best value, as Q-learning.
    let mut agent = Agent::new();
    l.start(&mut agent, 0, 1, 0.0).unwrap();
    l.complete(&mut agent, 1, 1.0).unwrap();
    let td = l.complete_undecided(&mut agent, 1, 3.0).unwrap();
    assert!(td.is_some());
    assert!((l.table().get(0, 1) - G * 20.0).abs() < 1e-12);
    assert_eq!(l.complete_undecided(&mut agent, 1, 3.0).unwrap(), None);
    // A running action stops undecided the same way, at the stop.
    l.table_mut().set(0, 1, 0.0);
    l.start(&mut agent, 0, 1, 0.0).unwrap();
    assert!(l.complete_undecided(&mut agent, 1, 2.0).unwrap().is_some());
    assert!((l.table().get(0, 1) - G * G * 20.0).abs() < 1e-12);
    assert!(!agent.unlearnt());
    // Abandoning forgets a waiting step too.
    l.start(&mut agent, 0, 1, 5.0).unwrap();
    l.complete(&mut agent, 1, 6.0).unwrap();
    agent.abandon();
    assert!(!agent.unlearnt());
}

#[test]
fn on_policy_traces_are_not_cut_by_an_action_below_the_best() {
    let hp = Hyperparameters {
        alpha: 1.0,
        lambda: 1.0,
        gamma: 1.0,
        ..smdpq()
    };
    // (bootstrap, traces after the second start, value of the first step at the end)
    for (bootstrap, traces, first) in [
        (Bootstrap::NextAction, 1, 3.0),
        (Bootstrap::BestNext, 0, 5.0),
    ] {
        let mut l = learner(2, 2, hp);
        l.set_bootstrap(bootstrap);
        assert_eq!(l.bootstrap(), bootstrap);
        l.table_mut().set(1, 1, 5.0);
        let mut agent = Agent::new();
        l.start(&mut agent, 0, 0, 0.0).unwrap();
        l.complete(&mut agent, 1, 1.0).unwrap();
        // Action 0 of state 1 is below its best (action 1): Watkins' Q(lambda) cuts the traces.
        l.start(&mut agent, 1, 0, 1.0).unwrap();
        assert_eq!(agent.trace_len(), traces, "{bootstrap:?}");
        l.reward(&mut agent, 3.0, 2.0).unwrap();
        l.complete_terminal(&mut agent, 2.0).unwrap();
        assert_eq!(l.table().get(1, 0), 3.0);
        // On-policy, the end reaches the first step along its trace (0 + 3); Q-learning keeps the
        // best next value it bootstrapped from (5).
        assert_eq!(l.table().get(0, 0), first, "{bootstrap:?}");
    }
}

/// Plays `episodes` two-step episodes (state 0, then state 1, then the end) whose final reward
/// alternates between +10 and −10, tracking the spread; returns it.
fn spread_of_a_noisy_end(lambda: f64, episodes: usize) -> QTable {
    let hp = Hyperparameters {
        rule: UpdateRule::Smdpq,
        alpha: 0.1,
        gamma: 1.0,
        lambda,
        ..Default::default()
    };
    let mut l = learner(2, 1, hp);
    l.track_spread(QTable::new(2, 1, 0.0).unwrap()).unwrap();
    for k in 0..episodes {
        let mut agent = Agent::new();
        l.start(&mut agent, 0, 0, 0.0).unwrap();
        l.complete(&mut agent, 1, 1.0).unwrap();
        l.start(&mut agent, 1, 0, 1.0).unwrap();
        let end = if k % 2 == 0 { 10.0 } else { -10.0 };
        l.reward(&mut agent, end, 2.0).unwrap();
        l.complete_terminal(&mut agent, 2.0).unwrap();
    }
    l.spread().unwrap().clone()
}

#[test]
fn the_spread_is_the_mean_square_error_of_the_targets_each_visit_met() {
    // The last step's targets are +10 and −10 around a value near 0: a mean square near 100.
    let one_step = spread_of_a_noisy_end(0.0, 400);
    assert!((90.0..115.0).contains(&one_step.get(1, 0)), "{one_step:?}");
    // One-step, the first step's target is the second's value, which hardly moves: a small spread.
    assert!(one_step.get(0, 0) < 10.0, "{one_step:?}");
    // With traces the end's error reaches the first step too: its visits met the same noise.
    let traced = spread_of_a_noisy_end(1.0, 400);
    assert!((90.0..115.0).contains(&traced.get(0, 0)), "{traced:?}");
    assert!((90.0..115.0).contains(&traced.get(1, 0)), "{traced:?}");
}

#[test]
fn a_spread_of_another_shape_is_refused() {
    let mut l = learner(2, 3, smdpq());
    assert!(matches!(
        l.track_spread(QTable::new(2, 2, 0.0).unwrap()),
        Err(LearnError::SpreadShape {
            states: 2,
            actions: 2
        })
    ));
    assert!(l.spread().is_none());
}

#[test]
fn a_values_noise_follows_its_visits_and_never_drops_below_the_forgetting_floor() {
    use braiin_learn::value_noise;
    assert_eq!(value_noise(0.0, 50.0, 0.1), None, "nothing recorded");
    assert_eq!(value_noise(100.0, 0.0, 0.1), None, "never visited");
    // One visit: the spread moved a tenth of the way to the square (100 -> 10), the value a tenth
    // of the way to the target: a tenth of the error's 10.
    let once = value_noise(10.0, 1.0, 0.1).unwrap();
    assert!((once - 1.0).abs() < 1e-9, "{once}");
    // Many visits: sqrt(100 * 0.1 / 1.9).
    let many = value_noise(100.0, 10_000.0, 0.1).unwrap();
    assert!(
        (many - (100.0_f64 * 0.1 / 1.9).sqrt()).abs() < 1e-9,
        "{many}"
    );
    let more = |n: f64| value_noise(100.0 * (1.0 - 0.9_f64.powf(n)), n, 0.1).unwrap();
    assert!(more(1.0) < more(5.0) && more(5.0) < more(30.0) && more(30.0) <= many + 1e-12);
}

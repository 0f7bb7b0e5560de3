//! The experiments end to end, in small versions: ch. 3 reaching the exact optimum, results that do
//! not depend on the thread count, ch. 4 episodes, and the train / policy / qtable outputs.

use braiin_experiments::ch3::{self, Algorithm, Ch3Params};
use braiin_experiments::ch4::{
    self, ApproachName, Ch4Params, EconomyModel, Episode, EpisodeRules, Setting, Termination,
};
use braiin_experiments::optimum::{optimal_build, sequence_time};
use braiin_experiments::run_rng;
use braiin_learn::{Hyperparameters, Learner, QTable, UpdateRule};
use braiin_sim::base::BaseSim;
use braiin_sim::economy::{Economy, EconomyActivity, Res};
use braiin_sim::scenario::{Build, Scenario};

#[test]
fn economy_numbers_by_hand() {
    // Two labs by two construction kbots on 100 M and 2 M/s: each wants 8 M/s; after 100/14 s the stock
    // is empty and both run at 2/16 speed.
    let mut e = Economy::new(
        Res::new(100.0, 5000.0),
        Res::new(1000.0, 5000.0),
        Res::new(2.0, 1000.0),
    );
    let lab = || EconomyActivity::construction(Res::new(650.0, 1200.0), 6500.0, 80.0);
    e.add_activity(lab());
    e.add_activity(lab());
    let f = e.flows();
    assert!((f.usage.metal - 16.0).abs() < 1e-12);
    e.advance(100.0 / 14.0);
    assert!(e.metal.current.abs() < 1e-9);
    let f = e.flows();
    assert!((f.ratio.metal - 0.125).abs() < 1e-12, "{:?}", f.ratio);
    // Progress so far 100/14 s at 1/81.25 per s; the rest at 1/8 speed.
    let done = (100.0 / 14.0) / 81.25;
    let (t, _) = e.next_event().unwrap();
    assert!((t - (1.0 - done) * 81.25 * 8.0).abs() < 1e-6);
}

#[test]
fn the_optimum_is_exact_on_small_goals() {
    // Goal 1 lab: nothing beats building it at once (the start stock pays for it).
    let sc = Scenario {
        goal_labs: 1,
        ..Scenario::ch3()
    };
    let opt = optimal_build(&sc, [19, 19, 1]).unwrap();
    assert_eq!(opt.sequence, vec![Build::Lab]);
    assert!((opt.time - 6500.0 / 80.0).abs() < 1e-9);
    // The default ch. 3 scenario: every sequence of at most 4 resource buildings is no faster.
    let sc = Scenario::ch3();
    let opt = ch3::optimum(&sc).unwrap();
    assert_eq!(sequence_time(&sc, &opt.sequence), Some(opt.time));
    let mut best = f64::INFINITY;
    for code in 0..3u32.pow(8) {
        let mut seq = Vec::new();
        let mut c = code;
        let mut labs = 0;
        while labs < 4 {
            let b = Build::from_index((c % 3) as usize);
            c /= 3;
            seq.push(b);
            if b == Build::Lab {
                labs += 1;
            }
            if seq.len() > 8 {
                break;
            }
        }
        if labs == 4 {
            best = best.min(sequence_time(&sc, &seq).unwrap());
        }
    }
    assert!(opt.time <= best + 1e-9, "{} vs {best}", opt.time);
}

#[test]
fn short_ch3_run_reaches_the_optimum() {
    let sc = Scenario::ch3();
    let opt = ch3::optimum(&sc).unwrap();
    let mut rng = run_rng(1, Algorithm::QLambdaTrs as u64);
    let r = ch3::run_one(
        &sc,
        &Ch3Params::default(),
        Algorithm::QLambdaTrs,
        3000,
        &mut rng,
    )
    .unwrap();
    let (first, keep) = ch3::convergence(&r.greedy_time, opt.time);
    assert!(first.is_some(), "never reached {}", opt.time);
    assert!(
        keep.is_some(),
        "did not keep the optimum: final {}",
        r.greedy_time.last().unwrap()
    );
    assert!((r.greedy_time.last().unwrap() - opt.time).abs() < 1e-6);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let sc = Scenario::ch3();
    let p = Ch3Params::default();
    let algs = [Algorithm::QTrs, Algorithm::Smdpq];
    let one = ch3::run_all(&sc, &p, &algs, 1..4, 300, 1, None).unwrap();
    let two = ch3::run_all(&sc, &p, &algs, 1..4, 300, 2, None).unwrap();
    assert_eq!(one.len(), 6);
    for (a, b) in one.iter().zip(&two) {
        assert_eq!((a.0, a.1), (b.0, b.1));
        assert_eq!(a.2, b.2, "run {:?} seed {}", a.0, a.1);
    }
}

fn ch4_learner(model: &EconomyModel) -> Learner {
    let hp = Hyperparameters {
        rule: UpdateRule::Smdpq,
        gamma: 0.99,
        ..Hyperparameters::default()
    };
    Learner::new(
        QTable::new(
            braiin_experiments::ch4::BuildModel::state_count(model),
            3,
            0.0,
        )
        .unwrap(),
        hp,
    )
    .unwrap()
}

#[test]
fn ch4_episodes_reach_the_goal_under_both_terminations() {
    for term in [Termination::All, Termination::Cont] {
        let sc = Scenario::ch4(3);
        let model = EconomyModel::new(&sc, ApproachName::S3, 3).unwrap();
        let mut learner = ch4_learner(&model);
        let rules = EpisodeRules::one_second_steps(term, sc.goal_labs);
        let mut ep = Episode::new(&sc);
        let mut rng = run_rng(3, 0);
        for _ in 0..50 {
            let o = ep
                .run(&model, &mut learner, &rules, &mut rng, true, true)
                .unwrap();
            assert!(o.labs as usize >= sc.goal_labs, "{term:?}: {} labs", o.labs);
            assert!(o.goal_time.is_finite() && o.goal_time > 0.0);
            // Each builder's actions follow one another without overlap.
            for b in 0..3 {
                let mut spans: Vec<_> = o.actions.iter().filter(|a| a.builder == b).collect();
                spans.sort_by(|x, y| x.start.total_cmp(&y.start));
                for w in spans.windows(2) {
                    assert!(w[0].end <= w[1].start + 1e-9);
                }
            }
            if term == Termination::All {
                // After a lab, nobody starts anything before every builder is done.
                let labs: Vec<f64> = o
                    .actions
                    .iter()
                    .filter(|a| a.build == Build::Lab)
                    .map(|a| a.end)
                    .collect();
                for a in &o.actions {
                    for &t in &labs {
                        let last_end = o
                            .actions
                            .iter()
                            .filter(|x| x.start < t)
                            .map(|x| x.end)
                            .fold(t, f64::max);
                        assert!(
                            !(a.start > t + 1e-9 && a.start < last_end - 1e-9),
                            "started at {} inside a task end",
                            a.start
                        );
                    }
                }
            }
        }
        assert!(learner.update_count() > 0);
    }
}

#[test]
fn ch4_runs_are_deterministic_per_seed() {
    let sc = Scenario::ch4(2);
    let s = Setting {
        builders: 2,
        approach: ApproachName::S1,
        termination: Termination::Cont,
        time_factor: 0.2,
    };
    let p = Ch4Params::default();
    let a = ch4::run_setting(&sc, &s, &p, 200, &mut run_rng(5, 1), |_| {}).unwrap();
    let b = ch4::run_setting(&sc, &s, &p, 200, &mut run_rng(5, 1), |_| {}).unwrap();
    assert_eq!(a.rewards.len(), 200);
    assert_eq!(a.table, b.table);
    assert_eq!(a.rewards, b.rewards);
}

#[test]
fn event_jumps_and_frames_agree() {
    // The same build orders, once event-driven and once in 30 Hz frames where a builder can only
    // start a new action at a frame boundary: each action's end may shift by less than a frame.
    let sc = Scenario::ch4(2);
    let orders = [
        vec![Build::MetalExtractor, Build::Solar, Build::Lab, Build::Lab],
        vec![Build::Lab, Build::MetalExtractor, Build::Lab, Build::Solar],
    ];
    let mut sim = BaseSim::new(&sc);
    let mut frames = BaseSim::new(&sc);
    let mut next = [0usize; 2];
    let mut ends_events: Vec<Vec<f64>> = vec![vec![]; 2];
    let mut ends_frames: Vec<Vec<f64>> = vec![vec![]; 2];
    let mut out = Vec::new();
    for b in 0..2 {
        sim.start(b, orders[b][0]);
        frames.start(b, orders[b][0]);
        next[b] = 1;
    }
    while sim.run_to_completion(&mut out).is_ok() {
        for f in out.clone() {
            ends_events[f.builder].push(sim.time());
            if let Some(&b) = orders[f.builder].get(ends_events[f.builder].len()) {
                sim.start(f.builder, b);
            }
        }
    }
    let mut left = 2;
    while left > 0 {
        frames.advance(1.0 / 30.0, &mut out);
        for f in out.clone() {
            let done = &mut ends_frames[f.builder];
            done.push(frames.time());
            match orders[f.builder].get(next[f.builder]) {
                Some(&b) => {
                    frames.start(f.builder, b);
                    next[f.builder] += 1;
                }
                None => left -= 1,
            }
        }
        assert!(frames.time() < 10_000.0);
    }
    for b in 0..2 {
        assert_eq!(ends_events[b].len(), 4);
        for (k, (e, f)) in ends_events[b].iter().zip(&ends_frames[b]).enumerate() {
            // Frame ends are reported at the frame boundary after the exact moment.
            assert!(
                (f - e).abs() <= (k + 2) as f64 * 2.0 / 30.0,
                "builder {b} action {k}: {e} vs {f}"
            );
        }
    }
    // Without any waiting on frame boundaries the two walks are identical.
    let mut a = BaseSim::new(&sc);
    let mut c = BaseSim::new(&sc);
    a.start(0, Build::Lab);
    c.start(0, Build::Lab);
    a.run_to_completion(&mut out).unwrap();
    let t = a.time();
    while c.builders() > 0 && c.job(0).is_some() {
        c.advance(1.0 / 30.0, &mut out);
    }
    assert!((c.time() - t) <= 1.0 / 30.0 + 1e-9);
    assert!((c.economy.metal.current - a.economy.metal.current).abs() < 1.5 / 30.0 * 2.0);
}

#[test]
fn train_writes_table_plots_and_policy() {
    let dir = tempfile::tempdir().unwrap();
    let args = braiin_experiments::train::TrainOptions {
        out: dir.path().join("train"),
        episodes: 300,
        builders: 3,
        seed: 1,
        scenario: None,
        smoothing: 0.02,
    };
    let s = braiin_experiments::train::train(&args, false).unwrap();
    for f in [
        "builders.bin",
        "curves.csv",
        "train.svg",
        "train.png",
        "policy.html",
        "summary.json",
    ] {
        assert!(args.out.join(f).exists(), "{f} missing");
    }
    assert!(s.greedy_goal_time.is_finite());
    // The table is of `braiin train`'s economy model.
    let model = braiin_experiments::tables::TrainModel::standard();
    let saved = braiin_learn::persist::load_unchecked(&args.out.join("builders.bin")).unwrap();
    assert_eq!(saved.encoder, model.description());
    assert_eq!(saved.episodes, 300);
    // `braiin policy`'s path: a greedy episode of the saved table through its model.
    let (o, n) = braiin_experiments::tables::greedy_episode(
        &saved,
        &Scenario::ch4(3),
        Some(3),
        Termination::Cont,
    )
    .unwrap();
    assert_eq!(n, 3);
    assert!(!o.actions.is_empty());
    let html = std::fs::read_to_string(args.out.join("policy.html")).unwrap();
    assert!(html.contains("<svg") && html.contains("class=\"action\""));
    // qtable reads it back.
    let view = braiin_experiments::report::qtable::view(
        &braiin_experiments::report::qtable::QtableOptions {
            table: args.out.join("builders.bin"),
            filters: vec!["metal stored=5".into()],
            greedy: None,
            visited: true,
            limit: 5,
            json: true,
            scenario: None,
        },
    )
    .unwrap();
    assert!(view.visited_states > 0);
    assert!(view.rows.len() <= 5);
    for r in &view.rows {
        assert_eq!(r.variables[0].index, 5);
        assert!(
            r.variables[0].meaning.as_deref() == Some("[833.3333333333333, inf)"),
            "{:?}",
            r.variables[0].meaning
        );
    }
}

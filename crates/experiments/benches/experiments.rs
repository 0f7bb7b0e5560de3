//! Criterion benchmarks of the event-driven simulator: one learning episode of ch. 3 and of ch. 4 with
//! 5 and 10 builders, and the economy's event jump. `braiin bench` prints decisions per second.

use braiin_experiments::ch3::{self, Algorithm, Ch3Params};
use braiin_experiments::ch4::{
    ApproachName, BuildModel, Ch4Params, EconomyModel, Episode, EpisodeRules, Termination,
};
use braiin_experiments::run_rng;
use braiin_learn::{Learner, QTable};
use braiin_sim::economy::{Economy, EconomyActivity, Res};
use braiin_sim::scenario::Scenario;
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};

fn ch3_episodes(c: &mut Criterion) {
    let sc = Scenario::ch3();
    let p = Ch3Params::default();
    c.bench_function("ch3 Q-learning+TRS, 100 learning episodes", |b| {
        let mut rng = run_rng(1, 0);
        b.iter(|| {
            ch3::run_one_with(&sc, &p, Algorithm::QTrs, 100, false, &mut rng)
                .unwrap()
                .decisions
        })
    });
}

fn ch4_episode(c: &mut Criterion) {
    for builders in [5, 10] {
        for term in [Termination::All, Termination::Cont] {
            let sc = Scenario::ch4(builders);
            let model = EconomyModel::new(&sc, ApproachName::S3, builders).unwrap();
            let params = Ch4Params::default();
            let mut learner = Learner::new(
                QTable::new(model.state_count(), 3, 0.0).unwrap(),
                params.hyperparameters(),
            )
            .unwrap();
            let rules = EpisodeRules::one_second_steps(term, sc.goal_labs);
            let mut ep = Episode::new(&sc);
            let mut rng = run_rng(1, 0);
            c.bench_function(
                &format!("ch4 S3 x{builders} tau_{} learning episode", term.key()),
                |b| {
                    b.iter(|| {
                        ep.run(&model, &mut learner, &rules, &mut rng, true, false)
                            .unwrap()
                            .decisions
                    })
                },
            );
        }
    }
}

fn economy_jump(c: &mut Criterion) {
    let mut e = Economy::new(
        Res::new(300.0, 500.0),
        Res::new(1000.0, 1000.0),
        Res::new(1.5, 25.0),
    );
    e.add_activity(EconomyActivity::construction(
        Res::new(650.0, 1200.0),
        6500.0,
        80.0,
    ));
    e.add_activity(EconomyActivity::construction(
        Res::new(53.0, 560.0),
        1800.0,
        80.0,
    ));
    e.add_activity(EconomyActivity::upkeep(
        Res::new(0.0, 3.0),
        Res::new(2.0, 0.0),
        4,
    ));
    c.bench_function("economy: jump to the next event", |b| {
        b.iter_batched(
            || e.clone(),
            |mut x| {
                let mut done = Vec::new();
                x.advance_to_next_event(f64::INFINITY, &mut done)
            },
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, ch3_episodes, ch4_episode, economy_jump);
criterion_main!(benches);

//! Q updates per second on dense tables of 2,000 and 1,000,000 states (3 actions each).
//!
//! `cargo bench -p braiin-learn --bench q_update -- --warm-up-time 1 --measurement-time 3`
//!
//! - `update/*`: start an action and complete it (the update alone, states from a precomputed
//!   random sequence);
//! - `decision/*`: `Learner::step`, the whole decision of the simulator's loop: complete the
//!   pending action, then choose epsilon-greedily (ChaCha8 rng) and start the next.

use std::hint::black_box;

use braiin_learn::{Agent, Hyperparameters, Learner, QTable, UpdateRule};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ACTIONS: usize = 3;
const BATCH: usize = 4096;

fn rules() -> [(&'static str, Hyperparameters); 4] {
    let base = Hyperparameters::default();
    [
        ("q-learning", base),
        (
            "smdpq+trs",
            Hyperparameters {
                rule: UpdateRule::Smdpq,
                time_penalty: 1.0,
                ..base
            },
        ),
        (
            "q-lambda-0.9",
            Hyperparameters {
                lambda: 0.9,
                ..base
            },
        ),
        ("q-learning+shaping", base),
    ]
}

fn learner(states: usize, name: &str, hp: Hyperparameters) -> Learner {
    let mut l = Learner::new(QTable::new(states, ACTIONS, 0.0).unwrap(), hp).unwrap();
    if name.ends_with("shaping") {
        l.set_potential(|s| (s % 17) as f64);
    }
    l
}

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    for states in [2_000usize, 1_000_000] {
        let visits: Vec<(usize, usize, f64)> = (0..BATCH + 1)
            .map(|_| {
                (
                    rng.random_range(0..states),
                    rng.random_range(0..ACTIONS),
                    rng.random_range(1.0..20.0),
                )
            })
            .collect();

        let mut group = c.benchmark_group(format!("update/{states}-states"));
        group.throughput(Throughput::Elements(BATCH as u64));
        for (name, hp) in rules() {
            let mut l = learner(states, name, hp);
            let mut agent = Agent::new();
            group.bench_function(BenchmarkId::from_parameter(name), |b| {
                b.iter(|| {
                    let mut t = 0.0;
                    for w in visits.windows(2) {
                        let (s, a, tau) = w[0];
                        l.start(&mut agent, s, a, t).unwrap();
                        t += tau;
                        l.reward(&mut agent, 1.0, t).unwrap();
                        black_box(l.complete(&mut agent, w[1].0, t).unwrap());
                    }
                })
            });
        }
        group.finish();

        let mut group = c.benchmark_group(format!("decision/{states}-states"));
        group.throughput(Throughput::Elements(BATCH as u64));
        for (name, hp) in rules() {
            let mut l = learner(states, name, hp);
            let mut agent = Agent::new();
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            group.bench_function(BenchmarkId::from_parameter(name), |b| {
                b.iter(|| {
                    let mut t = 0.0;
                    for &(s, _, tau) in &visits[..BATCH] {
                        black_box(l.step(&mut agent, s, t, &mut rng).unwrap());
                        t += tau;
                    }
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Speed of the frame-stepped world: one frame with a few hundred units, a 200-unit battle, and whole
//! 20-minute games with brAIIn and the scripted opponents. A game frame is 1/30 s, so "x real time"
//! = 33.3 ms / frame time.
//!
//! The Balanced Annihilation games (from `tests/data/ba_game.json`, a 4096-elmo map) print their
//! real-time factor: game seconds over wall seconds, on one core.
//!
//! `cargo bench -p braiin-sim --bench world`

use braiin_ai::game::{Game, Order, Pos};
use braiin_ai::game_file::GameFile;
use braiin_sim::world::{play, PlayerKind, Seat, Simulation, WorldConfig};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use std::time::Duration;

/// A world with `per_team` light kbots of each team in loose blocks on their own half, out of reach
/// of each other, and idle players (so the frame cost is the world's alone).
fn crowd(per_team: usize) -> Simulation {
    let mut world =
        Simulation::new(WorldConfig::duel(1, PlayerKind::Idle, PlayerKind::Idle).minutes(600.0))
            .expect("valid config");
    let kbot = world.unit_types().by_name("lightkbot").unwrap().def.id;
    let side = world.map().width;
    for team in 0..2 {
        for i in 0..per_team {
            let (col, row) = ((i % 15) as f32, (i / 15) as f32);
            let x = side * 0.1 + col * 40.0 + team as f32 * side * 0.45;
            // Rows across the middle, away from both commanders in the corners.
            let z = side * 0.44 + row * 40.0;
            world.place_unit(team, kbot, Pos::new(x, 0.0, z)).unwrap();
        }
    }
    world.step();
    world
}

fn battle(per_team: usize) -> Simulation {
    let mut world =
        Simulation::new(WorldConfig::duel(1, PlayerKind::Idle, PlayerKind::Idle).minutes(600.0))
            .expect("valid config");
    let kbot = world.unit_types().by_name("lightkbot").unwrap().def.id;
    let mid = world.map().width / 2.0;
    for team in 0..2 {
        for i in 0..per_team {
            let (col, row) = ((i % 10) as f32, (i / 10) as f32);
            let x = mid - 300.0 + col * 24.0 + team as f32 * 380.0;
            let z = mid - 120.0 + row * 24.0;
            let id = world.place_unit(team, kbot, Pos::new(x, 0.0, z)).unwrap();
            // Each side fights its way through the other's block.
            let goal = Pos::new(mid + 40.0 - team as f32 * 80.0, 0.0, mid);
            world.view(team).order(id, Order::Fight(goal)).unwrap();
        }
    }
    world.step();
    world
}

fn frames(c: &mut Criterion) {
    let mut world = crowd(150);
    c.bench_function("frame with 300 light kbots and 2 commanders", |b| {
        b.iter(|| assert!(world.step(), "the game must go on while measured"))
    });
    assert_eq!(world.units().len(), 302, "nobody died in the crowd");
    let fight = |mut world: Simulation| {
        let alive = |w: &Simulation, t: i32| w.units().iter().filter(|u| u.team == t).count();
        // Both commanders stay out of it; the battle is over when one side's kbots are gone.
        while alive(&world, 0) > 1 && alive(&world, 1) > 1 && world.frame() < 3000 {
            for _ in 0..30 {
                world.step();
            }
        }
        world.frame()
    };
    eprintln!("the battle lasts {} frames", fight(battle(100)));
    c.bench_function("battle of 100 vs 100 light kbots to the end", |b| {
        b.iter_batched(|| battle(100), fight, BatchSize::LargeInput)
    });
}

/// The games both game benches play: a name, team 0's player and team 1's.
const MATCHUPS: [(&str, PlayerKind, PlayerKind); 2] = [
    (
        "brAIIn vs scripted",
        PlayerKind::Braiin,
        PlayerKind::Scripted,
    ),
    (
        "attacker vs attacker",
        PlayerKind::Attacker,
        PlayerKind::Attacker,
    ),
];

fn games(c: &mut Criterion) {
    let mut group = c.benchmark_group("20 game minutes");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    for (name, first, second) in MATCHUPS {
        group.bench_function(name, |b| {
            b.iter(|| play(WorldConfig::duel(1, first, second).minutes(20.0)))
        });
    }
    group.finish();
}

fn ba_game(file: &GameFile, first: PlayerKind, second: PlayerKind) -> WorldConfig {
    WorldConfig::from_game_file(file, 1, vec![Seat::from(first), Seat::from(second)])
        .expect("the BA file makes a world")
        .minutes(20.0)
}

fn ba_games(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ba_game.json");
    let file = GameFile::load(&path).expect("the BA game file");
    let mut group = c.benchmark_group("BA 20 game minutes");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(30));
    for (name, first, second) in MATCHUPS {
        let summary = play(ba_game(&file, first, second));
        eprintln!(
            "BA {name}: {:.0} game s in {:.2} wall s: {:.0}x real time ({:?}, {} frames)",
            summary.game_seconds,
            summary.wall_seconds,
            summary.game_seconds / summary.wall_seconds,
            summary.end,
            summary.frames
        );
        group.bench_function(name, |b| b.iter(|| play(ba_game(&file, first, second))));
    }
    group.finish();
}

criterion_group!(benches, frames, games, ba_games);
criterion_main!(benches);

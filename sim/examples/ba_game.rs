//! Plays one 20-minute BA game (the checked-in `tests/data/ba_game.json`) and prints its speed: a
//! small binary to profile the world and the AI with (`valgrind --tool=callgrind`, `perf`).
//!
//! `cargo run --release -p braiin-sim --example ba_game -- [minutes] [seed] [opponent]`

use braiin_ai::game_file::GameFile;
use braiin_sim::world::{play, PlayerKind, Seat, WorldConfig};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let minutes: f64 = args.get(1).map_or(20.0, |a| a.parse().expect("minutes"));
    let seed: u64 = args.get(2).map_or(1, |a| a.parse().expect("seed"));
    let second = match args.get(3).map(String::as_str) {
        None | Some("scripted") => PlayerKind::Scripted,
        Some("attacker") => PlayerKind::Attacker,
        Some("braiin") => PlayerKind::Braiin,
        Some(other) => panic!("unknown opponent {other}"),
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ba_game.json");
    let file = GameFile::load(&path).expect("the BA game file");
    let config = WorldConfig::from_game_file(
        &file,
        seed,
        vec![Seat::from(PlayerKind::Braiin), Seat::from(second)],
    )
    .expect("the BA file makes a world")
    .minutes(minutes);
    let summary = play(config);
    println!(
        "{:.0} game s in {:.2} wall s: {:.0}x real time ({:?}, winner {:?}, {} frames)",
        summary.game_seconds,
        summary.wall_seconds,
        summary.game_seconds / summary.wall_seconds,
        summary.end,
        summary.winner,
        summary.frames
    );
    // Everything but the wall time, to check that a change keeps the game the same.
    println!(
        "{}",
        serde_json::to_string(&summary.teams).expect("a summary is JSON")
    );
}

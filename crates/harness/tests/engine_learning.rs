//! What brAIIn learns survives the real engine's ways of ending: two brAIIn teams in one
//! spring-headless match share one write dir and both count their games; a match killed with
//! SIGKILL while it plays (and saves) leaves tables the next game loads.
//!
//! Needs the release library (`cargo xtask test` builds it first) and spring-headless.

use braiin_ai::ai::store;
use braiin_harness::install::install_release_ai;
use braiin_harness::{play, MatchConfig};
use braiin_learn::persist;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// Where brAIIn keeps the test game's tables under an engine write dir.
fn learned_dir(write_dir: &Path) -> PathBuf {
    write_dir
        .join("AI/Skirmish")
        .join(braiin_ai::SHORT_NAME)
        .join(braiin_ai::VERSION)
        .join("learned")
        .join(store::game_dir_name(&braiin_sim::testgame::game_type()))
}

/// Games the builders' table and its visit counts say they learnt from.
fn games_recorded(write_dir: &Path) -> (u64, u64) {
    let dir = learned_dir(write_dir);
    let read = |file: &str| {
        persist::load_unchecked(&dir.join(file))
            .unwrap_or_else(|e| panic!("{} does not load: {e}", dir.join(file).display()))
            .episodes
    };
    (read("builders.bin"), read("builders_visits.bin"))
}

#[test]
fn two_braiin_teams_in_one_match_both_count_their_games() {
    let data = tempfile::tempdir().unwrap();
    install_release_ai(data.path());
    let write = tempfile::tempdir().unwrap();
    for seed in [1, 2] {
        let mut config = MatchConfig::new(&["BrAIIn", "BrAIIn"], 2.0, seed);
        config.data_dirs.push(data.path().to_path_buf());
        config.write_dir = Some(write.path().to_path_buf());
        let summary = play(&config).unwrap_or_else(|e| panic!("match {seed} failed: {e}"));
        for team in &summary.teams {
            assert!(!team.built.is_empty(), "both brAIIn teams play: {summary}");
        }
    }
    // two instances, two games each
    assert_eq!(games_recorded(write.path()), (4, 4));
}

#[test]
fn a_match_killed_while_it_plays_leaves_tables_the_next_game_loads() {
    let data = tempfile::tempdir().unwrap();
    install_release_ai(data.path());
    let write = tempfile::tempdir().unwrap();
    // One whole game first, so there are tables on disk to be torn.
    let mut config = MatchConfig::new(&["BrAIIn", "NullAI"], 4.0, 3);
    config.data_dirs.push(data.path().to_path_buf());
    config.write_dir = Some(write.path().to_path_buf());
    play(&config).unwrap_or_else(|e| panic!("the first match failed: {e}"));
    assert_eq!(games_recorded(write.path()), (1, 1));

    // A second game, killed at several moments (the AI saves every 3 game minutes and the game
    // runs many times faster than real time, so some kills land during a save).
    for (i, after) in [5.0f64, 7.5, 10.0].into_iter().enumerate() {
        let mut config = MatchConfig::new(&["BrAIIn", "NullAI"], 30.0, 10 + i as u64);
        config.data_dirs.push(data.path().to_path_buf());
        config.write_dir = Some(write.path().to_path_buf());
        let started = Instant::now();
        let runner = std::thread::spawn(move || play(&config));
        std::thread::sleep(Duration::from_secs_f64(after));
        // SIGKILL every engine of this write dir: no release, no last save.
        let status = Command::new("pkill")
            .args(["-KILL", "-f", &write.path().display().to_string()])
            .status()
            .expect("pkill runs");
        let _ = runner.join();
        println!(
            "kill {i} after {:.1} s (pkill {status})",
            started.elapsed().as_secs_f64()
        );
        let (table, visits) = games_recorded(write.path());
        assert!(table >= 1 && visits >= 1, "tables lost: {table}, {visits}");
    }

    // The next game loads them and adds itself.
    let before = games_recorded(write.path()).0;
    let mut config = MatchConfig::new(&["BrAIIn", "NullAI"], 2.0, 20);
    config.data_dirs.push(data.path().to_path_buf());
    config.write_dir = Some(write.path().to_path_buf());
    play(&config).unwrap_or_else(|e| panic!("the match after the kills failed: {e}"));
    let set_aside: Vec<String> = std::fs::read_dir(learned_dir(write.path()))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".corrupt-"))
        .collect();
    assert!(
        set_aside.is_empty(),
        "torn tables were set aside: {set_aside:?}"
    );
    assert_eq!(games_recorded(write.path()).0, before + 1);
}

//! BrAIIn in the real engine: spring-headless on the generated test game, against NullAI. Within 20
//! game minutes it must build labs, produce units from them and destroy the enemy commander.
//!
//! Needs the release library (`cargo xtask test` builds it first) and spring-headless (Debian's
//! `spring` package); without them the test fails and says what is missing.

use braiin_harness::install::install_release_ai;
use braiin_harness::{play, MatchConfig, Outcome};

#[test]
fn braiin_beats_nullai_in_spring_headless() {
    let data = tempfile::tempdir().unwrap();
    install_release_ai(data.path());
    let mut config = MatchConfig::new(&["BrAIIn", "NullAI"], 20.0, 3);
    config.data_dirs.push(data.path().to_path_buf());
    let summary = play(&config).unwrap_or_else(|e| panic!("the match failed: {e}"));
    let ours = &summary.teams[0];
    println!(
        "{:?} after {:.0} game s, winner {:?}\n{:#?}",
        summary.outcome, summary.game_seconds, summary.winner, summary.teams
    );
    assert!(
        ours.built_of("kbotlab") >= 1,
        "no lab built: {:?}",
        ours.built
    );
    assert!(
        ours.built_of("lightkbot") >= 1,
        "no units produced: {:?}",
        ours.built
    );
    assert_eq!(
        summary.outcome,
        Outcome::Victory,
        "no victory in 20 game minutes"
    );
    assert_eq!(summary.winner, Some(0), "BrAIIn did not win");
    assert!(
        !summary.teams[1].commander_alive,
        "the enemy commander survived"
    );
}

//! The learning fault tests of `engine_learning.rs` on Balanced Annihilation V15.8.2 (the archive
//! in `../shared/games/` beside the repository, or in $BRAIIN_GAMES_DIR) on a generated land map:
//! two brAIIn teams in one match, enemies or allies, share one write dir and both count their
//! games; a match killed with SIGKILL while it saves leaves tables the next game loads.
//!
//! These tests fail, never skip, when the archive is missing. They need spring-headless and the
//! release library (`cargo build --release -p braiin`, or $BRAIIN_AI_LIB).

use braiin_harness::game::{ba_archive, BA_GAME_TYPE};
use braiin_harness::{GameChoice, MapChoice, MapKind, MatchConfig, TerrainSpec};

mod learning;
use learning::*;

/// A BA match of `ais` on a 256-square land map.
fn ba_match(ais: &[&str], minutes: f64) -> MatchConfig {
    let archive = ba_archive().unwrap_or_else(|e| {
        panic!(
            "the Balanced Annihilation learning tests need the BA archive and it is missing: {e}"
        )
    });
    let mut config = MatchConfig::new(ais, minutes, 1);
    config.game = GameChoice::Archive(archive);
    config.map = MapChoice::Terrain(TerrainSpec {
        kind: MapKind::Land,
        size: 256,
        seed: 0,
    });
    config
}

#[test]
fn two_braiin_teams_in_one_ba_match_both_count_their_games() {
    let config = ba_match(&["BrAIIn", "BrAIIn"], 3.0);
    braiin_teams_count_their_games(&config, BA_GAME_TYPE);
}

#[test]
fn two_allied_braiin_teams_in_one_ba_match_both_count_their_games() {
    let mut config = ba_match(&["BrAIIn", "BrAIIn", "NullAI"], 3.0);
    config.ally_teams = vec![0, 0, 1];
    let summaries = braiin_teams_count_their_games(&config, BA_GAME_TYPE);
    for summary in summaries {
        let allies: Vec<u32> = summary.teams.iter().map(|t| t.ally_team).collect();
        assert_eq!(allies, [0, 0, 1], "{summary}");
    }
}

#[test]
fn a_ba_match_killed_during_a_save_leaves_tables_the_next_game_loads() {
    let config = ba_match(&["BrAIIn", "NullAI"], 4.0);
    killed_matches_leave_tables_the_next_game_loads(&config, BA_GAME_TYPE, 4.0, 3, 180.0);
}

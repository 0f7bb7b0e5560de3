//! What brAIIn learns survives the real engine's ways of ending, on the test game: two brAIIn
//! teams in one spring-headless match, enemies or allies, share one write dir and both count
//! their games; a match killed with SIGKILL while it saves leaves tables the next game loads.
//! (The same on Balanced Annihilation: `engine_ba_learning.rs`.)
//!
//! Needs the release library (`cargo xtask test` builds it first) and spring-headless.

use braiin_harness::MatchConfig;

mod learning;
use learning::*;

fn game_type() -> String {
    braiin_sim::testgame::game_type()
}

#[test]
fn two_braiin_teams_in_one_match_both_count_their_games() {
    let config = MatchConfig::new(&["BrAIIn", "BrAIIn"], 2.0, 1);
    braiin_teams_count_their_games(&config, &game_type());
}

#[test]
fn two_allied_braiin_teams_in_one_match_both_count_their_games() {
    let mut config = MatchConfig::new(&["BrAIIn", "BrAIIn", "NullAI"], 2.0, 1);
    config.ally_teams = vec![0, 0, 1];
    let summaries = braiin_teams_count_their_games(&config, &game_type());
    for summary in summaries {
        let allies: Vec<u32> = summary.teams.iter().map(|t| t.ally_team).collect();
        assert_eq!(allies, [0, 0, 1], "{summary}");
    }
}

#[test]
fn a_match_killed_during_a_save_leaves_tables_the_next_game_loads() {
    let config = MatchConfig::new(&["BrAIIn", "NullAI"], 4.0, 3);
    killed_matches_leave_tables_the_next_game_loads(&config, &game_type(), 4.0, 3, 90.0);
}

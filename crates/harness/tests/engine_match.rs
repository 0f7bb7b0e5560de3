//! Matches in the real engine (spring-headless from the Debian package `spring`) on the generated
//! test game and map. Each test asserts on the match summary the game's rules write.

use braiin_harness::{
    engine_installed, play, AiSpec, MatchConfig, MatchError, MatchSummary, Outcome,
};

fn engine_present() {
    assert!(
        engine_installed(),
        "spring-headless is not installed: `cargo xtask setup` installs the Debian package `spring`"
    );
}

/// A match of `ais` on the test game, played to its end.
fn played(ais: &[&str], minutes: f64, seed: u64) -> MatchSummary {
    engine_present();
    play(&MatchConfig::new(ais, minutes, seed)).expect("match")
}

/// Team `team` is played by `ai` and built a kbot lab, at least `kbots` light kbots and at least
/// `mexes` metal extractors.
fn assert_built_lab_kbots_and_mexes(
    summary: &MatchSummary,
    team: usize,
    ai: &str,
    kbots: u32,
    mexes: u32,
) {
    let stats = &summary.teams[team];
    assert!(stats.ai.starts_with(ai), "{summary}");
    assert!(stats.built_of("kbotlab") >= 1, "{summary}");
    assert!(stats.built_of("lightkbot") >= kbots, "{summary}");
    assert!(stats.built_of("mex") >= mexes, "{summary}");
}

#[test]
fn null_ais_play_to_the_time_limit_on_the_commanders_income() {
    let summary = played(&["NullAI", "NullAI"], 2.0, 3);
    assert_eq!(summary.outcome, Outcome::TimeLimit, "{summary}");
    assert_eq!(summary.winner, None);
    assert!(
        (summary.game_seconds - 120.0).abs() < 1.0,
        "{}",
        summary.game_seconds
    );
    assert_eq!(summary.teams.len(), 2);
    for team in &summary.teams {
        assert!(team.commander_alive, "{summary}");
        assert!(team.built.is_empty(), "NullAI builds nothing: {summary}");
        assert_eq!(team.alive.get("commander"), Some(&1));
        assert_eq!(team.lost, 0);
        // the commander alone makes 1.5 metal and 25 energy per second
        assert!((team.metal_produced - 180.0).abs() < 10.0, "{summary}");
        assert!((team.energy_produced - 3000.0).abs() < 100.0, "{summary}");
        // 1000 of each at the start, 1000 of storage: full stores
        assert_eq!(team.metal_storage, 1000.0, "{summary:?}");
        assert_eq!(team.energy_storage, 1000.0, "{summary:?}");
        assert!(team.metal_at_end > 990.0, "{summary:?}");
        assert!(team.energy_at_end > 990.0, "{summary:?}");
    }
    assert_ne!(summary.teams[0].start, summary.teams[1].start);
    assert!(summary.infolog.contains("BRAIIN_MATCH_RESULT"));
    assert!(
        summary.write_dir.is_none(),
        "the temporary write dir is removed after success"
    );
}

#[test]
fn kaik_builds_a_lab_and_light_kbots_and_attacks() {
    // KAIK attacks once its group outweighs the commander; it won every observed match in 8 to 10
    // game minutes, so 12 leave room
    let summary = played(&["KAIK", "NullAI"], 12.0, 1);
    assert_built_lab_kbots_and_mexes(&summary, 0, "KAIK", 5, 3);
    let kaik = &summary.teams[0];
    assert!(
        kaik.metal_produced > summary.teams[1].metal_produced * 2.0,
        "{summary}"
    );
    assert!(kaik.damage_dealt > 500.0, "KAIK attacked: {summary}");
    assert!(
        summary.teams[1].damage_taken >= kaik.damage_dealt - 1.0,
        "{summary}"
    );
}

#[test]
fn aai_builds_labs_and_light_kbots_with_its_config_for_the_game() {
    // Now and then AAI stops after its first extractors and solars on this map (seen in 1 of 5
    // runs of this test, under the load of the whole suite): it must play the game in at least one
    // of two matches, and each match says what AAI built.
    let summaries: Vec<MatchSummary> = [2, 3]
        .into_iter()
        .map(|seed| played(&["NullAI", "AAI"], 10.0, seed))
        .collect();
    let played_the_game = |s: &MatchSummary| {
        let aai = &s.teams[1];
        aai.ai.starts_with("AAI")
            && aai.built_of("kbotlab") >= 1
            && aai.built_of("lightkbot") >= 3
            && aai.built_of("mex") >= 2
    };
    assert!(
        summaries.iter().any(played_the_game),
        "AAI built no lab, 3 light kbots and 2 extractors in either match:\n{}\n{}",
        summaries[0],
        summaries[1]
    );
    for s in &summaries {
        assert!(s.teams[1].built_of("mex") >= 1, "AAI built nothing: {s}");
    }
}

#[test]
fn an_ai_that_fails_to_initialise_is_an_error_with_its_infolog_lines() {
    engine_present();
    // CircuitAI has no configuration for this game and refuses to start
    let err = play(&MatchConfig::new(&["CircuitAI", "NullAI"], 1.0, 1)).unwrap_err();
    match &err {
        MatchError::AiFailed { lines, infolog } => {
            assert!(lines.contains("EVENT_INIT"), "{lines}");
            assert!(infolog.is_file());
            // a failed match keeps its write dir for inspection
            let _ = std::fs::remove_dir_all(infolog.parent().unwrap());
        }
        other => panic!("expected AiFailed, got {other}"),
    }
}

#[test]
fn unknown_ais_and_bad_setups_fail_before_the_engine_starts() {
    let err = play(&MatchConfig::new(&["NoSuchAI", "NullAI"], 1.0, 1)).unwrap_err();
    assert!(
        matches!(
            err,
            MatchError::AiNotFound { .. } | MatchError::EngineMissing(_)
        ),
        "{err}"
    );
    let err = play(&MatchConfig::new(&["NullAI"], 1.0, 1)).unwrap_err();
    assert!(matches!(err, MatchError::Config(_)), "{err}");
    let mut config = MatchConfig::new(&["NullAI", "NullAI"], 1.0, 1);
    config.ais[0] = "NullAI:9.9".parse::<AiSpec>().unwrap();
    assert!(play(&config).is_err());
}

#[test]
fn matches_run_side_by_side_in_their_own_write_dirs() {
    engine_present();
    let handles: Vec<_> = (0..2)
        .map(|seed| {
            std::thread::spawn(move || play(&MatchConfig::new(&["NullAI", "NullAI"], 1.0, seed)))
        })
        .collect();
    let summaries: Vec<_> = handles
        .into_iter()
        .map(|h| h.join().unwrap().expect("match"))
        .collect();
    for s in &summaries {
        assert_eq!(s.outcome, Outcome::TimeLimit);
        assert!((s.game_seconds - 60.0).abs() < 1.0);
    }
    // seeds 0 and 1 use the two different diagonals of the map
    assert_ne!(summaries[0].teams[0].start, summaries[1].teams[0].start);
}

#[test]
fn a_write_dir_given_relative_to_the_working_dir_is_played_in() {
    engine_present();
    // the engine refuses a relative write dir and runs in it; the harness passes it from the root
    let cwd = std::env::current_dir().unwrap();
    let dir = tempfile::tempdir_in(&cwd).unwrap();
    let relative = dir.path().strip_prefix(&cwd).unwrap().join("wd");
    let mut config = MatchConfig::new(&["NullAI", "NullAI"], 0.5, 2);
    config.write_dir = Some(relative.clone());
    let summary = play(&config).unwrap_or_else(|e| panic!("{}: {e}", relative.display()));
    assert_eq!(summary.outcome, Outcome::TimeLimit, "{summary}");
    assert!(relative.join("infolog.txt").is_file(), "{summary}");
}

#[test]
fn a_match_over_its_wall_clock_limit_is_stopped_and_reported() {
    engine_present();
    let mut config = MatchConfig::new(&["NullAI", "NullAI"], 600.0, 1);
    config.timeout = Some(std::time::Duration::from_secs(3));
    let err = play(&config).unwrap_err();
    assert!(matches!(err, MatchError::Timeout { .. }), "{err}");
    // the write dir is kept for inspection (the engine may not have written its log yet)
    let write_dir = err
        .infolog_path()
        .expect("the engine ran")
        .parent()
        .unwrap()
        .to_path_buf();
    assert!(write_dir.join("script.txt").is_file());
    let _ = std::fs::remove_dir_all(write_dir);
}

#[test]
fn an_installed_map_is_played_from_its_own_start_positions() {
    engine_present();
    let data = tempfile::tempdir().unwrap();
    let content = braiin_harness::generate_content(data.path()).unwrap();
    let mut config = MatchConfig::new(&["NullAI", "NullAI"], 1.0, 5);
    config.map = braiin_harness::MapChoice::Installed(content.map.name.clone());
    config.data_dirs.push(data.path().to_path_buf());
    let summary = play(&config).expect("match");
    assert_eq!(summary.map, content.map.name);
    assert_eq!(summary.outcome, Outcome::TimeLimit);
    // fixed start positions: team i starts at the map's position i
    for (team, &(x, z)) in summary.teams.iter().zip(&content.map.start_positions) {
        assert!(
            (team.start.0 - x).abs() < 1.0 && (team.start.1 - z).abs() < 1.0,
            "{summary}"
        );
    }
}

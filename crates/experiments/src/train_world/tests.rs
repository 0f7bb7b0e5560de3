//! Tests of `braiin train-world`: batches, the league, evaluations, outputs, resuming.

use super::*;
use braiin_ai::ai::builders::INITIAL_VALUE;

fn args(out: &Path, games: u32) -> TrainWorldOptions {
    TrainWorldOptions {
        games,
        minutes: 4.0,
        opponents: vec![PlayerKind::Scripted, PlayerKind::Attacker],
        seed: 1,
        eval_every: 1,
        eval_games: 2,
        epsilon: 0.1,
        builder_policy: "learned".into(),
        batch: 32,
        snapshot_every: 0,
        league_share: 0.25,
        threads: 0,
        game: None,
        out: out.to_path_buf(),
        resume: false,
        eval_attack_rule: false,
        eval_head_to_head: false,
    }
}

fn tables(out: &Path) -> PathBuf {
    tables_dir(out)
}

/// A small run with a league: 4 games of 2 minutes in batches of 2, a frozen copy after 2
/// games that plays the last two, no evaluation.
fn small_league_run(out: &Path) -> TrainWorldOptions {
    let mut a = args(out, 4);
    a.minutes = 2.0;
    a.batch = 2;
    a.snapshot_every = 2;
    a.league_share = 1.0;
    a.eval_games = 0;
    a.eval_every = 0;
    a
}

fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    crate::with_threads(threads, f).unwrap()
}

#[test]
fn one_thread_and_two_give_the_same_games_and_tables() {
    let dir = tempfile::tempdir().unwrap();
    let run = |threads: usize| {
        let out = dir.path().join(format!("threads-{threads}"));
        let (records, _) = on_threads(threads, || train_world(&small_league_run(&out)).unwrap());
        let shared = read_tables(&tables(&out)).unwrap();
        let frozen = read_tables(&tables_dir(&out.join("league").join("games-2"))).unwrap();
        (records, shared, frozen)
    };
    let (records_1, shared_1, frozen_1) = run(1);
    let (records_2, shared_2, frozen_2) = run(2);
    assert_eq!(records_1, records_2);
    assert_eq!(shared_1, shared_2);
    assert_eq!(frozen_1, frozen_2);
    // Games 3 and 4 were played against the copy frozen after 2 games.
    let league: Vec<Option<u64>> = records_1.iter().map(|r| r.league).collect();
    assert_eq!(league, [None, None, Some(2), Some(2)]);
    assert_eq!(records_1[2].opponent, PlayerKind::Braiin);
    assert!(
        shared_1.iter().all(Option::is_some),
        "all three tables written"
    );
    assert_eq!(frozen_1[0].as_ref().unwrap().episodes, 2);
    assert!(
        !dir.path().join("threads-1").join("work").exists(),
        "game dirs removed"
    );
}

#[test]
fn a_small_run_writes_tables_the_ai_accepts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tw");
    let a = small_league_run(&out);
    let (records, _) = train_world(&a).unwrap();
    assert_eq!(records.len(), 4);
    let model = braiin_ai::ai::builders::BuilderModel::standard();
    let path = |file: &str| tables(&out).join(file);
    let load = |file: &str| {
        persist::load(&path(file), &model.description(), model.action_count()).unwrap()
    };
    let (table, visits) = (load("builders.bin"), load("builders_visits.bin"));
    assert_eq!(
        (table.episodes, visits.episodes),
        (4, 4),
        "every game counted once"
    );
    let counts = visits.table.values();
    assert!(counts.iter().all(|&c| c >= 0.0 && c.fract() == 0.0));
    let started: f64 = counts.iter().sum();
    assert!(started > 0.0, "the builders started actions");
    // The spread is recorded where actions were started, and nowhere else.
    let spread = load("builders_spread.bin");
    assert_eq!(spread.episodes, 4);
    let recorded = spread.table.values().iter().zip(counts);
    assert!(recorded.clone().any(|(&v, _)| v > 0.0), "spread recorded");
    assert!(recorded
        .clone()
        .all(|(&v, &c)| v >= 0.0 && (v == 0.0 || c > 0.0)));
    // A value only moves where an action was started.
    let moved = table.table.values().iter().zip(counts);
    assert!(
        moved.clone().any(|(&q, _)| q != INITIAL_VALUE),
        "the games were learnt from"
    );
    assert!(moved
        .filter(|(&q, _)| q != INITIAL_VALUE)
        .all(|(_, &c)| c > 0.0));
    let attack = persist::load_unchecked(&path("attack.json")).unwrap();
    assert_eq!(attack.table.action_count(), 1);
}

#[test]
fn batches_end_at_evaluations_snapshots_and_the_last_game() {
    assert_eq!(batch_end(0, 192, 32, 32, 64), 32);
    assert_eq!(batch_end(0, 200, 32, 25, 0), 25);
    assert_eq!(batch_end(25, 200, 32, 25, 40), 40);
    assert_eq!(batch_end(40, 200, 32, 25, 40), 50);
    assert_eq!(batch_end(192, 200, 32, 32, 64), 200);
    assert_eq!(batch_end(0, 10, 4, 0, 0), 4);
    assert_eq!(batch_end(3, 10, 1, 0, 0), 4);
    // The loop's evaluations are as many as the count gives.
    for (games, every) in [(192, 32), (200, 32), (2, 1), (5, 0), (0, 3), (7, 3)] {
        let mut played = 0;
        let mut evaluations = 1;
        while played < games {
            played = batch_end(played, games, 8, every, 0);
            if played == games || (every > 0 && played % every == 0) {
                evaluations += 1;
            }
        }
        assert_eq!(
            evaluation_count(games, every),
            evaluations,
            "{games} / {every}"
        );
    }
}

#[test]
fn opponents_come_in_turn_and_from_the_league_by_the_seed() {
    let opponents = [PlayerKind::Scripted, PlayerKind::Attacker];
    for k in 0..20 {
        let expected = Opponent::Scripted(opponents[k as usize % 2]);
        assert_eq!(
            choose_opponent(1 + k as u64, k, &opponents, 0, 1.0),
            expected
        );
        assert_eq!(
            choose_opponent(1 + k as u64, k, &opponents, 3, 0.0),
            expected
        );
        assert!(matches!(
            choose_opponent(1 + k as u64, k, &opponents, 3, 1.0),
            Opponent::Frozen(i) if i < 3
        ));
    }
    let picks: Vec<Opponent> = (0..400)
        .map(|k| choose_opponent(7 + k as u64, k, &opponents, 4, 0.25))
        .collect();
    let again: Vec<Opponent> = (0..400)
        .map(|k| choose_opponent(7 + k as u64, k, &opponents, 4, 0.25))
        .collect();
    assert_eq!(picks, again, "the same seeds, the same opponents");
    let league = picks
        .iter()
        .filter(|o| matches!(o, Opponent::Frozen(_)))
        .count();
    assert!(
        (60..=140).contains(&league),
        "{league} of 400 league games at share 0.25"
    );
    for i in 0..4 {
        assert!(picks.contains(&Opponent::Frozen(i)), "copy {i} drawn");
    }
}

#[test]
fn wilson_intervals_match_known_values() {
    let close = |(lo, hi): (f64, f64), (a, b): (f64, f64)| {
        assert!(
            (lo - a).abs() < 5e-4 && (hi - b).abs() < 5e-4,
            "({lo}, {hi})"
        );
    };
    close(wilson_interval(0, 10), (0.0, 0.2775));
    close(wilson_interval(5, 10), (0.2366, 0.7634));
    close(wilson_interval(10, 10), (0.7225, 1.0));
    close(wilson_interval(13, 16), (0.5699, 0.9341));
    assert_eq!(wilson_interval(0, 0), (0.0, 1.0));
}

#[test]
fn training_games_keep_tables_and_evaluations_only_read_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tw");
    let (records, evaluations) = train_world(&args(&out, 2)).unwrap();
    assert_eq!(records.len(), 2);
    assert_eq!(
        (records[0].opponent, records[1].opponent),
        (PlayerKind::Scripted, PlayerKind::Attacker),
        "opponents in turn"
    );
    // Before training, after game 1 and after game 2; each against both opponents with both
    // builders' policies.
    let after: Vec<u32> = evaluations.iter().map(|e| e.after_games).collect();
    assert_eq!(after, [0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2]);
    let policies: Vec<&str> = evaluations[..4].iter().map(|e| e.builders).collect();
    assert_eq!(policies, ["learned", "learned", "rule", "rule"]);
    assert!(evaluations.iter().all(|e| e.games == 2));
    let dir_of_tables = tables(&out);
    for file in [
        "builders.bin",
        "builders_visits.bin",
        "builders_spread.bin",
        "attack.json",
    ] {
        assert!(dir_of_tables.join(file).is_file(), "{file} saved");
    }
    // Greedy evaluation games do not write: the tables stay as the last training game left them.
    let before = std::fs::read(dir_of_tables.join("builders.bin")).unwrap();
    evaluate(
        &out,
        4.0,
        &[PlayerKind::Scripted],
        2,
        2,
        None,
        &eval_arms(true),
    )
    .unwrap();
    assert_eq!(
        std::fs::read(dir_of_tables.join("builders.bin")).unwrap(),
        before
    );
    // The two games were learnt from.
    let saved = braiin_learn::persist::load_unchecked(&dir_of_tables.join("builders.bin")).unwrap();
    assert_eq!(saved.episodes, 2);
    write_outputs(&out, &records, &evaluations).unwrap();
    let games_csv = std::fs::read_to_string(out.join("games.csv")).unwrap();
    assert_eq!(games_csv.lines().count(), 3, "{games_csv}");
    let eval_csv = std::fs::read_to_string(out.join("eval.csv")).unwrap();
    assert_eq!(eval_csv.lines().count(), 13, "{eval_csv}");
    assert!(eval_csv.starts_with(
        "after_games,opponent,builders,games,wins,losses,win_rate,win_rate_low95,win_rate_high95,"
    ));
    for plot in ["eval_win_rate.png", "eval_win_minutes.svg"] {
        assert!(out.join(plot).is_file(), "{plot}");
    }
}

#[test]
fn a_new_run_starts_fresh_unless_resumed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tw");
    let mut a = args(&out, 1);
    a.eval_games = 1;
    a.eval_every = 0;
    train_world(&a).unwrap();
    let table = tables(&out).join("builders.bin");
    let games = || {
        braiin_learn::persist::load_unchecked(&table)
            .unwrap()
            .episodes
    };
    assert_eq!(games(), 1);
    a.resume = true;
    train_world(&a).unwrap();
    assert_eq!(games(), 2, "resumed from the saved tables");
    a.resume = false;
    train_world(&a).unwrap();
    assert_eq!(games(), 1, "old tables removed first");
}

#[test]
fn every_seed_moves_the_starts_its_own_way() {
    let starts = |seed| {
        let mut map = SimMap::test_map(braiin_sim::world::DEFAULT_MAP_SQUARES, 2, seed).unwrap();
        let plain = map.start_positions.clone();
        jitter_starts(&mut map, seed);
        (plain, map.start_positions)
    };
    let (plain_1, moved_1) = starts(1);
    let (plain_5, moved_5) = starts(5);
    // Seeds 1 and 5 share the start arrangement, and no longer the positions.
    assert_eq!(plain_1, plain_5);
    assert_ne!(moved_1, moved_5);
    assert_eq!(starts(1).1, moved_1, "the same seed, the same starts");
    for (p, q) in plain_1.iter().zip(&moved_1) {
        assert!((p.x - q.x).abs() <= START_JITTER && (p.z - q.z).abs() <= START_JITTER);
    }
}

#[test]
fn bad_arguments_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = args(dir.path(), 1);
    a.opponents = vec![PlayerKind::Braiin];
    assert!(train_world(&a).unwrap_err().to_string().contains("braiin"));
    let mut a = args(dir.path(), 1);
    a.minutes = 0.0;
    assert!(train_world(&a).is_err());
    let mut a = args(dir.path(), 1);
    a.epsilon = 2.0;
    assert!(train_world(&a).is_err());
}

#[test]
fn evaluations_count_wins_and_average_their_minutes() {
    let record = |won: bool, lost: bool, secs: f64| GameRecord {
        seed: 1,
        opponent: PlayerKind::Scripted,
        league: None,
        won,
        lost,
        game_seconds: secs,
        metal_produced: secs * 2.0,
        enemy_buildings_destroyed: 0,
        enemies_killed: if won { 6 } else { 1 },
        units_lost: 2,
    };
    let e = Evaluation::of(
        3,
        PlayerKind::Scripted,
        "rule",
        &[
            record(true, false, 600.0),
            record(true, false, 720.0),
            record(false, true, 300.0),
            record(false, false, 1200.0),
        ],
    );
    assert_eq!((e.games, e.wins, e.losses), (4, 2, 1));
    assert!((e.mean_win_minutes - 11.0).abs() < 1e-9);
    assert!((e.mean_metal_per_minute - 120.0).abs() < 1e-9);
    assert_eq!(e.win_rate(), 0.5);
    assert_eq!(e.kills_per_loss, 14.0 / 8.0);
}

#[test]
fn head_to_head_games_meet_the_rule_from_both_starts() {
    let dir = tempfile::tempdir().unwrap();
    let greedy = [("builder_policy", "learned".to_string())];
    let arm = eval_arms(false)[0];
    let of = |k: u64| head_to_head(k, 2.0, dir.path(), &greedy, &arm, None).unwrap();
    let plain = |k: u64| {
        config(
            EVAL_SEED_BASE + k,
            2.0,
            PlayerKind::Idle,
            dir.path(),
            &greedy,
            None,
        )
        .unwrap()
        .map
        .start_positions
    };
    let (even, odd) = (of(2), of(3));
    assert_eq!(even.map.start_positions, plain(1));
    let mut swapped = plain(1);
    swapped.swap(0, 1);
    assert_eq!(
        odd.map.start_positions, swapped,
        "the pair's second game plays the same seed from the other's start"
    );
    // On a game file's map (one pair of starts, swapped by the seed's parity) each side starts
    // from each in two of four games.
    let file = braiin_ai::game_file::GameFile::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sim/tests/data/ba_game.json"),
    )
    .unwrap();
    let start = file.map.info.start_pos;
    let from_the_files_start: Vec<bool> = (0..4)
        .map(|k| {
            let starts = head_to_head(k, 2.0, dir.path(), &greedy, &arm, Some(&file))
                .unwrap()
                .map
                .start_positions;
            starts[0].distance_2d(start) < starts[1].distance_2d(start)
        })
        .collect();
    let first = from_the_files_start.iter().filter(|&&b| b).count();
    assert_eq!(
        first, 2,
        "team 0 at the file's start: {from_the_files_start:?}"
    );
    for config in [&even, &odd] {
        let [us, them] = &config.players[..] else {
            panic!("two players");
        };
        assert_eq!(us.options["builder_policy"], "learned");
        assert_eq!(them.options["builder_policy"], "rule");
        assert_eq!(them.options["learning"], "off");
        assert_eq!(
            them.data_dir.as_deref(),
            Some(dir.path()),
            "the same tables"
        );
    }
}

#[test]
fn a_run_evaluates_head_to_head_and_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tw");
    let mut a = args(&out, 0);
    a.minutes = 2.0;
    a.opponents = vec![PlayerKind::Scripted];
    a.eval_head_to_head = true;
    let (records, evaluations) = train_world(&a).unwrap();
    let rows: Vec<(String, &str, usize)> = evaluations
        .iter()
        .map(|e| (eval_name(e.opponent), e.builders, e.games))
        .collect();
    let row = |o: &str, b| (o.to_string(), b, 2);
    assert_eq!(
        rows,
        [
            row("scripted", "learned"),
            row("braiin-rule", "learned"),
            row("scripted", "rule"),
            row("braiin-rule", "rule"),
        ]
    );
    // With empty tables the learned builders are the rule's, head to head too.
    assert_eq!(
        (evaluations[1].wins, evaluations[1].losses),
        (evaluations[3].wins, evaluations[3].losses)
    );
    write_outputs(&out, &records, &evaluations).unwrap();
    let eval_csv = std::fs::read_to_string(out.join("eval.csv")).unwrap();
    assert!(
        eval_csv.contains("\n0,braiin-rule,learned,2,"),
        "{eval_csv}"
    );
}

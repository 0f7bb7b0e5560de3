//! What the learning fault tests of the test game and of Balanced Annihilation share: installing
//! brAIIn, reading the games its tables say they learnt from, two brAIIn teams in one match, and
//! killing a match with SIGKILL while it saves.

// Each test file uses a part of it.
#![allow(dead_code)]

use braiin_ai::ai::store;
use braiin_harness::{play, MatchConfig, MatchSummary};
use braiin_learn::persist;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

pub use braiin_harness::install::install_release_ai as install_braiin;

/// Where brAIIn keeps the tables of `game_type` under an engine write dir.
pub fn learned_dir(write_dir: &Path, game_type: &str) -> PathBuf {
    write_dir
        .join("AI/Skirmish")
        .join(braiin_ai::SHORT_NAME)
        .join(braiin_ai::VERSION)
        .join("learned")
        .join(store::game_dir_name(game_type))
}

/// Games the builders' table and its visit counts say they learnt from.
pub fn games_recorded(write_dir: &Path, game_type: &str) -> (u64, u64) {
    let dir = learned_dir(write_dir, game_type);
    let read = |file: &str| {
        persist::load_unchecked(&dir.join(file))
            .unwrap_or_else(|e| panic!("{} does not load: {e}", dir.join(file).display()))
            .episodes
    };
    (read("builders.bin"), read("builders_visits.bin"))
}

/// Games the tables shipped for `game_type` in the install under `data_dir` learnt from (0 if none
/// are shipped): a game without tables of its own starts from them and counts on from there.
pub fn shipped_games(data_dir: &Path, game_type: &str) -> u64 {
    let path = braiin_harness::install::ai_dir(data_dir)
        .join(store::PRETRAINED_DIR)
        .join(store::game_dir_name(game_type))
        .join(store::BUILDERS_FILE);
    persist::load_unchecked(&path).map_or(0, |t| t.episodes)
}

/// The names of the files in `dir` that contain `marker` (none if `dir` cannot be read).
fn names_containing<C: FromIterator<String> + Default>(dir: &Path, marker: &str) -> C {
    std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.contains(marker))
                .collect()
        })
        .unwrap_or_default()
}

/// Files in the learned dir the AI set aside as torn (`.corrupt-<time>`).
pub fn set_aside(write_dir: &Path, game_type: &str) -> Vec<String> {
    names_containing(&learned_dir(write_dir, game_type), ".corrupt-")
}

/// Two matches of `base` (its AIs: two brAIIn teams and maybe more) sharing one write dir, with
/// learning on: every brAIIn team plays (builds something) in each, and the shared tables count
/// every game of every brAIIn team. The two summaries.
pub fn braiin_teams_count_their_games(base: &MatchConfig, game_type: &str) -> Vec<MatchSummary> {
    let data = tempfile::tempdir().unwrap();
    install_braiin(data.path());
    let write = tempfile::tempdir().unwrap();
    let braiins: Vec<usize> = (0..base.ais.len())
        .filter(|&t| base.ais[t].short_name == "BrAIIn")
        .collect();
    assert_eq!(braiins.len(), 2, "two brAIIn teams: {:?}", base.ais);
    let mut summaries = Vec::new();
    for seed in [1, 2] {
        let mut config = MatchConfig {
            seed,
            ..base.clone()
        };
        config.data_dirs.push(data.path().to_path_buf());
        config.write_dir = Some(write.path().to_path_buf());
        let summary = play(&config).unwrap_or_else(|e| panic!("match {seed} failed: {e}"));
        println!("{summary}");
        for &team in &braiins {
            assert!(
                !summary.teams[team].built.is_empty(),
                "brAIIn team {team} built nothing: {summary}"
            );
        }
        summaries.push(summary);
    }
    // two instances, two games each, on top of the shipped tables' games
    let shipped = shipped_games(data.path(), game_type);
    assert_eq!(
        games_recorded(write.path(), game_type),
        (shipped + 4, shipped + 4)
    );
    let aside = set_aside(write.path(), game_type);
    assert!(aside.is_empty(), "tables were set aside: {aside:?}");
    summaries
}

/// The process ids of the engines running with `write_dir` on their command line.
fn engines_of(write_dir: &Path) -> Vec<u32> {
    let needle = write_dir.display().to_string();
    let own = std::process::id();
    std::fs::read_dir("/proc")
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|&pid| pid != own)
        .filter(|pid| {
            std::fs::read(format!("/proc/{pid}/cmdline"))
                .map(|c| String::from_utf8_lossy(&c).contains(&needle))
                .unwrap_or(false)
        })
        .collect()
}

/// The temporary files of saves in `dir` (see `persist::write_atomically`).
fn temp_files(dir: &Path) -> BTreeSet<String> {
    names_containing(dir, ".tmp-")
}

/// How a killed match ended.
#[derive(Debug)]
pub struct Kill {
    /// The kill was sent while a temporary file of a save was in the learned dir.
    pub during_save: bool,
    /// A temporary file of the killed save is still there (the kill landed before its rename).
    pub torn_save_left: bool,
    pub after_seconds: f64,
}

/// Play `config` and SIGKILL its engine (no release, no last save) as soon as a save is seen in
/// progress in the learned dir of `game_type`, or after `limit` wall seconds if none is.
pub fn kill_during_a_save(config: MatchConfig, game_type: &str, limit: f64) -> Kill {
    let write = config
        .write_dir
        .clone()
        .expect("a write dir of the test's own");
    let dir = learned_dir(&write, game_type);
    // Temporary files an earlier killed save left are not this match's.
    let before = temp_files(&dir);
    let saving = || temp_files(&dir).difference(&before).next().is_some();
    let started = Instant::now();
    let runner = std::thread::spawn(move || play(&config));
    let mut pids = Vec::new();
    let mut looked = Instant::now() - Duration::from_secs(1);
    let mut during_save = false;
    while started.elapsed().as_secs_f64() < limit && !runner.is_finished() {
        if pids.is_empty() && looked.elapsed() > Duration::from_millis(20) {
            pids = engines_of(&write);
            looked = Instant::now();
        }
        if !pids.is_empty() && saving() {
            during_save = true;
            break;
        }
        std::thread::sleep(Duration::from_micros(200));
    }
    let after_seconds = started.elapsed().as_secs_f64();
    for pid in pids.iter().chain(&engines_of(&write)) {
        let _ = Command::new("kill")
            .args(["-KILL", &pid.to_string()])
            .status();
    }
    let _ = runner.join();
    Kill {
        during_save,
        torn_save_left: saving(),
        after_seconds,
    }
}

/// The SIGKILL test on `base` (a brAIIn team against NullAI): one whole game first, then games
/// killed during their saves, then a game that must load the tables (nothing set aside) and add
/// itself to them. `kills` matches are killed, each after at most `limit` wall seconds.
pub fn killed_matches_leave_tables_the_next_game_loads(
    base: &MatchConfig,
    game_type: &str,
    whole_minutes: f64,
    kills: u64,
    limit: f64,
) {
    let data = tempfile::tempdir().unwrap();
    install_braiin(data.path());
    let write = tempfile::tempdir().unwrap();
    let with_dirs = |minutes: f64, seed: u64| {
        let mut config = MatchConfig {
            minutes,
            seed,
            ..base.clone()
        };
        config.data_dirs.push(data.path().to_path_buf());
        config.write_dir = Some(write.path().to_path_buf());
        config
    };
    // One whole game first, so there are tables on disk to be torn.
    let summary: MatchSummary = play(&with_dirs(whole_minutes, 3))
        .unwrap_or_else(|e| panic!("the first match failed: {e}"));
    println!("{summary}");
    let shipped = shipped_games(data.path(), game_type);
    assert_eq!(
        games_recorded(write.path(), game_type),
        (shipped + 1, shipped + 1)
    );

    let mut landed = 0;
    for i in 0..kills {
        let kill = kill_during_a_save(with_dirs(30.0, 10 + i), game_type, limit);
        println!("kill {i}: {kill:?}");
        landed += u64::from(kill.during_save);
        let (table, visits) = games_recorded(write.path(), game_type);
        assert!(
            table > shipped && visits > shipped,
            "tables lost: {table}, {visits}"
        );
    }
    assert!(landed > 0, "no kill landed while a save was in progress");

    // The next game loads them and adds itself.
    let before = games_recorded(write.path(), game_type).0;
    play(&with_dirs(whole_minutes, 20))
        .unwrap_or_else(|e| panic!("the match after the kills failed: {e}"));
    let aside = set_aside(write.path(), game_type);
    assert!(aside.is_empty(), "torn tables were set aside: {aside:?}");
    assert_eq!(games_recorded(write.path(), game_type).0, before + 1);
}

//! A whole run: the work dir with the user's files, the worlds, the events, and the report of
//! what happened to the library and the files.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spring_ai_sys::*;
use std::collections::{BTreeMap, BTreeSet};
use std::ffi::{c_int, CString};
use std::path::{Path, PathBuf};
use std::sync::PoisonError;
use std::time::Instant;

use crate::events::*;
use crate::table::table_for;
use crate::world::*;
use crate::{entry, Config, Report};

/// Games the table in `dir`'s learned directory says it learnt from (0 if there is none).
fn games_on_disk(data_dir: &Path, game: &str) -> u64 {
    let path = data_dir
        .join("learned")
        .join(braiin_ai::ai::store::game_dir_name(game))
        .join("builders.bin");
    braiin_learn::persist::load_unchecked(&path).map_or(0, |t| t.episodes)
}

const SHARED_GAME: &str = "Fuzz Game 1";

/// The crash the first audit found, replayed: UNIT_DAMAGED and ENEMY_DAMAGED with every
/// `paralyzer` byte and damage 0.0 (with bytes other than 0 and 1 the decoded result was misread,
/// and a pointer made of the damage bits freed). Answers of the library per event, and its panics.
pub fn replay_paralyzer_bytes() -> (Vec<c_int>, u64) {
    let _one = RUN.lock().unwrap_or_else(PoisonError::into_inner);
    let dir = tempfile::tempdir().expect("temporary dir");
    let ai = 1;
    let mut world = new_world(ai, true, dir.path(), SHARED_GAME, 5);
    world.hostility = 0.0;
    world
        .options
        .insert("learning".into(), CString::new("off").expect("no NUL"));
    *state() = Some(State {
        worlds: BTreeMap::from([(ai, world)]),
        callbacks: 0,
        reentrant: 0,
        live: BTreeSet::new(),
    });
    let e = entry();
    let mut answers = Vec::new();
    // SAFETY: the table lives for the whole process; the event structs live for each call.
    unsafe {
        answers.push((e.init)(ai, table_for(ai)));
        let init = words_of(SInitEvent {
            skirmishAIId: ai,
            callback: table_for(ai),
        });
        answers.push((e.handle_event)(
            ai,
            EVENT_INIT as c_int,
            init.as_ptr().cast(),
        ));
        for byte in 0..=255u8 {
            let unit = SUnitDamagedEvent {
                unit: 10_001,
                attacker: -1,
                damage: 0.0,
                ..Default::default()
            };
            let enemy = SEnemyDamagedEvent {
                enemy: 5,
                attacker: 10_001,
                damage: 0.0,
                ..Default::default()
            };
            for (topic, words) in [
                (EVENT_UNIT_DAMAGED, damage_words(unit, byte)),
                (EVENT_ENEMY_DAMAGED, damage_words(enemy, byte)),
            ] {
                answers.push((e.handle_event)(ai, topic as c_int, words.as_ptr().cast()));
            }
        }
        answers.push((e.release)(ai));
    }
    let panics = state().take().map_or(0, |s| s.worlds[&ai].panics);
    (answers, panics)
}

/// Run `config.events` events against the loaded library (see [`load`]).
pub fn run(config: &Config) -> Report {
    let _one = RUN.lock().unwrap_or_else(PoisonError::into_inner);
    let temp;
    let work = match &config.work_dir {
        Some(dir) => {
            std::fs::create_dir_all(dir).expect("work dir");
            dir.clone()
        }
        None => {
            temp = tempfile::tempdir().expect("temporary dir");
            temp.path().to_path_buf()
        }
    };
    let alone = work.join("alone");
    let shared = work.join("shared");
    for d in [&alone, &shared] {
        std::fs::create_dir_all(d).expect("data dir");
    }
    let _ = std::process::Command::new("mkfifo")
        .arg(work.join("fifo"))
        .status();
    let notes = work.join("my_notes.txt");
    std::fs::write(&notes, b"a user's notes, not a table").expect("notes");
    let foreign = work.join("other_layout.bin");
    let table = braiin_learn::QTable::new(10, 2, 1.5).expect("table");
    let encoder =
        braiin_learn::ProductEncoder::new("other", [braiin_learn::Variable::new("x", 10)])
            .expect("encoder")
            .description();
    let saved =
        braiin_learn::SavedTable::new(encoder, braiin_learn::Hyperparameters::default(), table);
    braiin_learn::persist::save(&foreign, &saved).expect("foreign table");
    let user_files: Vec<(PathBuf, Vec<u8>)> = [notes, foreign]
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).expect("just written");
            (p, bytes)
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let mut worlds = BTreeMap::new();
    for ai in IDS {
        let countable = ai != 0;
        let dir = if countable { &shared } else { &alone };
        let name = if countable { SHARED_GAME } else { ".." };
        worlds.insert(ai, new_world(ai, countable, dir, name, rng.next_u64()));
    }
    *state() = Some(State {
        worlds,
        callbacks: 0,
        reentrant: 0,
        live: BTreeSet::new(),
    });
    let mut run = Run {
        rng,
        report: Report {
            seed: config.seed,
            ..Report::default()
        },
        work: work.clone(),
        user_files,
        message: CString::new("hello from player 3 \u{1f600}").expect("no NUL"),
    };
    let started = Instant::now();
    while run.report.events < config.events {
        run.step();
    }
    // Every instance ends, so every game played is saved.
    for ai in IDS {
        let live = state().as_ref().is_some_and(|s| s.live.contains(&ai));
        if live {
            run.release(ai, true);
        }
    }
    let mut report = run.report;
    report.seconds = started.elapsed().as_secs_f64();
    let finished = state().take().expect("state of this run");
    report.callbacks = finished.callbacks;
    report.reentrant_calls = finished.reentrant;
    for (ai, w) in &finished.worlds {
        report.panics += w.panics;
        report.odd_bool_answers += w.odd_bools;
        report.panic_lines.extend(w.log_panics.iter().cloned());
        report
            .violations
            .extend(w.violations.iter().map(|v| format!("ai {ai}: {v}")));
        if w.countable {
            report.shared_games_played += w.summaries;
        }
    }
    report.shared_games_on_disk = games_on_disk(&shared, SHARED_GAME);
    for (path, bytes) in &run.user_files {
        if std::fs::read(path).ok().as_deref() != Some(bytes.as_slice()) {
            report.user_files_changed.push(path.display().to_string());
        }
    }
    // Nothing may appear outside the data dirs (a game named ".." must stay inside).
    for entry in std::fs::read_dir(&work).into_iter().flatten().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if ![
            "alone",
            "shared",
            "fifo",
            "my_notes.txt",
            "other_layout.bin",
        ]
        .contains(&name.as_str())
        {
            report
                .user_files_changed
                .push(format!("{} appeared", entry.path().display()));
        }
    }
    report
}

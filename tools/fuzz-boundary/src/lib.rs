//! A seeded, structured fuzzer for the engine boundary of brAIIn: it loads the built
//! `libbraiin.so` as the engine does and drives it through its real C entry points (`init`,
//! `handleEvent`, `release`) with a callback table written here, in Rust, that lies.
//!
//! What it throws at the library, each decided by a seeded random generator (the same seed gives
//! the same run):
//! - callback answers: NaN, ±inf, ±`f32::MAX`, −1, `i32` extremes, null and odd strings (empty,
//!   long, not UTF-8, path-like), list counts far above the room the caller gave, unknown unit
//!   def ids in lists, missing callbacks, refused orders, C `bool` answers of any byte (true as
//!   2 or 0xFF as well as 1);
//! - events: invalid topic numbers, null data for known topics, random bytes for known topics
//!   (any byte in the `bool` fields), random and extreme unit ids and frames;
//! - the life cycle: a second `init` with the same id, `release` without EVENT_RELEASE, a second
//!   EVENT_INIT, events for unknown ids, and events (even `release` and `init`) delivered from
//!   inside a callback;
//! - three AI ids at once: id 0 alone in its data dir (with hostile game names, data dirs and
//!   option files: `/dev/zero`, a FIFO, a text file), ids 1 and 2 sharing one data dir with
//!   learning on, so the run can check that every game they played is counted on disk.
//!
//! A run reports events sent, callbacks answered, panics the library logged, calls the real
//! engine would have crashed on (violations), games lost from the shared table and whether a
//! user's file was changed. An abort or crash of the library ends the process: the command line
//! tool runs the events in child processes to count those.

#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

use libloading::Library;
use serde::{Deserialize, Serialize};
use spring_ai_sys::SSkirmishAICallback;
use std::ffi::{c_int, c_void};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

mod events;
mod run;
mod table;
mod world;

pub use run::{replay_paralyzer_bytes, run};

type InitFn = unsafe extern "C" fn(c_int, *const SSkirmishAICallback) -> c_int;
type ReleaseFn = unsafe extern "C" fn(c_int) -> c_int;
type EventFn = unsafe extern "C" fn(c_int, c_int, *const c_void) -> c_int;

/// The entry points of the library under test.
#[derive(Clone, Copy)]
struct Entry {
    init: InitFn,
    release: ReleaseFn,
    handle_event: EventFn,
}

static ENTRY: OnceLock<Entry> = OnceLock::new();

/// Load the library at `path` (once per process; later calls must name the same file).
pub fn load(path: &Path) -> Result<(), String> {
    if ENTRY.get().is_some() {
        return Ok(());
    }
    if !path.is_file() {
        return Err(format!(
            "{} is missing (build the library first)",
            path.display()
        ));
    }
    // SAFETY: loading our own library runs no code of it but static initialisers (it has none).
    let lib = unsafe { Library::new(path) }.map_err(|e| format!("{}: {e}", path.display()))?;
    // SAFETY: the symbols have these types: the library checks its exports against the engine's
    // declaration of the library table at compile time.
    let entry = unsafe {
        let init = *lib.get::<InitFn>(b"init\0").map_err(|e| e.to_string())?;
        let release = *lib
            .get::<ReleaseFn>(b"release\0")
            .map_err(|e| e.to_string())?;
        let handle_event = *lib
            .get::<EventFn>(b"handleEvent\0")
            .map_err(|e| e.to_string())?;
        Entry {
            init,
            release,
            handle_event,
        }
    };
    // Never unloaded: a Rust library with thread-locals must not be closed while threads live.
    std::mem::forget(lib);
    let _ = ENTRY.set(entry);
    Ok(())
}

fn entry() -> Entry {
    *ENTRY.get().expect("fuzz_boundary::load was called")
}

/// The library built next to a test or tool binary, or `$BRAIIN_AI_LIB`: `<target>/<profile>/`
/// and its `deps/` are searched, the newest file winning.
pub fn default_library() -> PathBuf {
    if let Some(path) = std::env::var_os("BRAIIN_AI_LIB") {
        return PathBuf::from(path);
    }
    let exe = std::env::current_exe().unwrap_or_default();
    let mut candidates = Vec::new();
    for dir in exe.ancestors().skip(1).take(2) {
        for sub in [dir.to_path_buf(), dir.join("deps")] {
            let lib = sub.join("libbraiin.so");
            if let Ok(meta) = lib.metadata() {
                candidates.push((meta.modified().ok(), lib));
            }
        }
    }
    candidates.sort();
    candidates
        .pop()
        .map(|(_, p)| p)
        .unwrap_or_else(|| PathBuf::from("target/release/libbraiin.so"))
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Config {
    pub seed: u64,
    pub events: u64,
    /// Where the AI ids' data dirs go (a fresh temporary directory if `None`).
    pub work_dir: Option<PathBuf>,
}

/// What a run found.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub seed: u64,
    pub events: u64,
    pub callbacks: u64,
    pub seconds: f64,
    /// Non-zero answers of the entry points (expected for bad input).
    pub nonzero_answers: u64,
    /// Panics the library caught and logged ("panic in ...").
    pub panics: u64,
    /// The first few panic lines.
    pub panic_lines: Vec<String>,
    /// Calls the real engine would have crashed on (unknown unit def ids, bad command data).
    pub violations: Vec<String>,
    /// Life-cycle faults injected.
    pub inits: u64,
    pub second_inits: u64,
    pub releases_without_event: u64,
    pub second_event_inits: u64,
    pub reentrant_calls: u64,
    pub random_byte_events: u64,
    pub null_data_events: u64,
    pub invalid_topics: u64,
    /// C `bool` callback answers of a byte other than 0 and 1.
    #[serde(default)]
    pub odd_bool_answers: u64,
    /// Games the instances sharing a data dir ended (their summary lines) and the games their
    /// table has on disk at the end.
    pub shared_games_played: u64,
    pub shared_games_on_disk: u64,
    /// A file the options named that was moved or changed.
    pub user_files_changed: Vec<String>,
}

impl Report {
    /// Nothing went wrong: no panic, no violation, no game lost, no user file touched.
    pub fn clean(&self) -> bool {
        self.panics == 0
            && self.violations.is_empty()
            && self.shared_games_on_disk == self.shared_games_played
            && self.user_files_changed.is_empty()
    }

    /// Add another run's numbers (a chunk of a longer run).
    pub fn add(&mut self, other: &Report) {
        // Counts add up; of the lists, the first few entries of each run are kept.
        macro_rules! sum {
            ($($count:ident),*) => {
                $(self.$count += other.$count;)*
            };
        }
        sum!(
            events,
            callbacks,
            seconds,
            nonzero_answers,
            panics,
            inits,
            second_inits,
            releases_without_event,
            second_event_inits,
            reentrant_calls,
            random_byte_events,
            null_data_events,
            invalid_topics,
            odd_bool_answers,
            shared_games_played,
            shared_games_on_disk
        );
        self.panic_lines
            .extend(other.panic_lines.iter().take(10).cloned());
        self.violations
            .extend(other.violations.iter().take(10).cloned());
        self.user_files_changed
            .extend(other.user_files_changed.iter().cloned());
    }
}

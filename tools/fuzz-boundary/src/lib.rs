//! A seeded, structured fuzzer for the engine boundary of brAIIn: it loads the built
//! `libbraiin.so` as the engine does and drives it through its real C entry points (`init`,
//! `handleEvent`, `release`) with a callback table written here, in Rust, that lies.
//!
//! What it throws at the library, each decided by a seeded random generator (the same seed gives
//! the same run):
//! - callback answers: NaN, ±inf, ±`f32::MAX`, −1, `i32` extremes, null and odd strings (empty,
//!   long, not UTF-8, path-like), list counts far above the room the caller gave, unknown unit
//!   def ids in lists, missing callbacks, refused orders;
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
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use spring_ai_sys::*;
use std::collections::{BTreeMap, BTreeSet};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, OnceLock, PoisonError};
use std::time::Instant;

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
        self.events += other.events;
        self.callbacks += other.callbacks;
        self.seconds += other.seconds;
        self.nonzero_answers += other.nonzero_answers;
        self.panics += other.panics;
        self.panic_lines
            .extend(other.panic_lines.iter().take(10).cloned());
        self.violations
            .extend(other.violations.iter().take(10).cloned());
        self.inits += other.inits;
        self.second_inits += other.second_inits;
        self.releases_without_event += other.releases_without_event;
        self.second_event_inits += other.second_event_inits;
        self.reentrant_calls += other.reentrant_calls;
        self.random_byte_events += other.random_byte_events;
        self.null_data_events += other.null_data_events;
        self.invalid_topics += other.invalid_topics;
        self.shared_games_played += other.shared_games_played;
        self.shared_games_on_disk += other.shared_games_on_disk;
        self.user_files_changed
            .extend(other.user_files_changed.iter().cloned());
    }
}

// ---------------------------------------------------------------------------------------------
// The hostile world behind the callback table, one per AI id

/// The AI ids of a run: 0 alone, 1 and 2 sharing a data dir.
const IDS: [c_int; 3] = [0, 1, 2];
const METAL: c_int = 0;
const ENERGY: c_int = 1;
/// Unit defs: 1 commander, 2 builder, 3 extractor, 4 solar, 5 lab, 6 combat unit, 7 tower.
const DEFS: [c_int; 7] = [1, 2, 3, 4, 5, 6, 7];
const WEAPON_DEFS: c_int = 3;
/// Unit ids per world (see [`World::new_unit`]).
const UNIT_WINDOW: c_int = 400;

struct World {
    rng: ChaCha8Rng,
    team: c_int,
    frame: c_int,
    /// Chance that a callback answers with a hostile value.
    hostility: f64,
    /// Learning must stay countable: a fixed game name and data dir, learning on.
    countable: bool,
    /// The unit def ids the last getUnitDefs handed out (the only ones the engine accepts).
    listed_defs: BTreeSet<c_int>,
    own: BTreeMap<c_int, (c_int, [f32; 3])>,
    enemies: BTreeMap<c_int, (c_int, [f32; 3])>,
    next_unit: c_int,
    unit_base: c_int,
    data_dir: CString,
    game_name: CString,
    options: BTreeMap<String, CString>,
    /// Strings handed out live until the world is dropped (the engine keeps its strings alive).
    strings: Vec<CString>,
    log_panics: Vec<String>,
    panics: u64,
    summaries: u64,
    violations: Vec<String>,
}

impl World {
    fn chance(&mut self, p: f64) -> bool {
        self.rng.random_bool(p.clamp(0.0, 1.0))
    }

    fn hostile(&mut self) -> bool {
        let p = self.hostility;
        self.chance(p)
    }

    fn float(&mut self, normal: f32) -> f32 {
        if !self.hostile() {
            return normal;
        }
        const ODD: [f32; 11] = [
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MAX,
            -f32::MAX,
            -1.0,
            0.0,
            1.0e30,
            -1.0e-30,
            f32::MIN_POSITIVE,
            1.0e-38,
        ];
        if self.chance(0.2) {
            f32::from_bits(self.rng.next_u32())
        } else {
            ODD[self.rng.random_range(0..ODD.len())]
        }
    }

    fn int(&mut self, normal: c_int) -> c_int {
        if !self.hostile() {
            return normal;
        }
        const ODD: [c_int; 8] = [
            -1,
            0,
            c_int::MAX,
            c_int::MIN,
            1 << 30,
            -(1 << 30),
            2,
            100_000,
        ];
        if self.chance(0.2) {
            self.rng.next_u32() as c_int
        } else {
            ODD[self.rng.random_range(0..ODD.len())]
        }
    }

    /// Keep `text` alive for the rest of the world's life and hand out its pointer.
    fn keep(&mut self, text: CString) -> *const c_char {
        self.strings.push(text);
        if self.strings.len() > 4096 {
            // Old strings are dropped only long after they were handed out.
            self.strings.drain(..2048);
        }
        self.strings.last().expect("just pushed").as_ptr()
    }

    /// A string answer: `normal`, or (hostile) null, empty, long, not UTF-8 or path-like.
    fn string(&mut self, normal: &str) -> *const c_char {
        if !self.hostile() {
            let s = CString::new(normal).expect("no NUL");
            return self.keep(s);
        }
        let odd: Vec<u8> = match self.rng.random_range(0..7) {
            0 => return std::ptr::null(),
            1 => Vec::new(),
            2 => vec![b'x'; 10_000],
            3 => vec![0xff, 0xfe, b'a', 0x80],
            4 => b"..".to_vec(),
            5 => b"../../etc/passwd".to_vec(),
            _ => b"line\nbreak\x1b[31m".to_vec(),
        };
        let s = CString::new(odd).expect("no NUL");
        self.keep(s)
    }

    /// The answer to a `(buffer, max) -> count` list call: writes at most `max` entries of
    /// `items` and answers their number, or (hostile) a count far from it.
    ///
    /// # Safety
    /// `out` must be null or have room for `max` values.
    unsafe fn list<T: Copy>(&mut self, items: &[T], out: *mut T, max: c_int) -> c_int {
        let n = if out.is_null() {
            0
        } else {
            items.len().min(usize::try_from(max).unwrap_or(0))
        };
        if n > 0 {
            // SAFETY: `out` has room for `max` >= `n` values (the caller's promise).
            unsafe { std::ptr::copy_nonoverlapping(items.as_ptr(), out, n) };
        }
        let honest = if out.is_null() {
            items.len() as c_int
        } else {
            n as c_int
        };
        if self.hostile() {
            const ODD: [c_int; 5] = [c_int::MAX, -1, c_int::MIN, 1 << 21, 3_000_000];
            ODD[self.rng.random_range(0..ODD.len())]
        } else {
            honest
        }
    }

    fn def_ok(&mut self, def: c_int, call: &str) -> bool {
        let ok = self.listed_defs.contains(&def);
        if !ok && self.violations.len() < 20 {
            self.violations
                .push(format!("{call} with unit def id {def} not listed"));
        }
        ok
    }

    fn pos(&mut self, normal: [f32; 3]) -> [f32; 3] {
        [
            self.float(normal[0]),
            self.float(normal[1]),
            self.float(normal[2]),
        ]
    }

    /// A new unit id: ids cycle through a window of [`UNIT_WINDOW`] per world, as the engine
    /// reuses the ids of dead units, so the game never holds more units than a real one.
    fn new_unit(&mut self) -> c_int {
        let id = self.next_unit;
        let base = self.unit_base;
        self.next_unit = base + (id - base + 1) % UNIT_WINDOW;
        self.own.remove(&id);
        self.enemies.remove(&id);
        id
    }

    fn unit_of(&self, unit: c_int) -> Option<(c_int, [f32; 3], c_int)> {
        self.own
            .get(&unit)
            .map(|&(d, p)| (d, p, self.team))
            .or_else(|| self.enemies.get(&unit).map(|&(d, p)| (d, p, self.team + 1)))
    }
}

struct State {
    worlds: BTreeMap<c_int, World>,
    callbacks: u64,
    reentrant: u64,
    /// Which instances are initialised (as the host believes).
    live: BTreeSet<c_int>,
}

static STATE: Mutex<Option<State>> = Mutex::new(None);
/// One run at a time per process (the library's instances and this state are process-wide).
static RUN: Mutex<()> = Mutex::new(());

fn state() -> MutexGuard<'static, Option<State>> {
    STATE.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Run `f` on the world of `ai`; an unknown id gets the default. Callbacks must not panic (a
/// panic cannot unwind into the library), so nothing here unwraps.
fn with<T: Default>(ai: c_int, f: impl FnOnce(&mut World) -> T) -> T {
    let mut guard = state();
    let Some(state) = guard.as_mut() else {
        return T::default();
    };
    state.callbacks += 1;
    state.worlds.get_mut(&ai).map(f).unwrap_or_default()
}

// --- the callbacks ---

unsafe extern "C" fn log_log(ai: c_int, text: *const c_char) {
    if text.is_null() {
        return;
    }
    // SAFETY: the library passes a NUL-terminated string.
    let text = unsafe { CStr::from_ptr(text) }
        .to_string_lossy()
        .into_owned();
    with(ai, |w| {
        if text.contains("panic in") {
            w.panics += 1;
            if w.log_panics.len() < 10 {
                w.log_panics.push(text.clone());
            }
        }
        if text.contains("BrAIIn summary:") {
            w.summaries += 1;
        }
    });
}
unsafe extern "C" fn my_team(ai: c_int) -> c_int {
    with(ai, |w| {
        let t = w.team;
        w.int(t)
    })
}
unsafe extern "C" fn current_frame(ai: c_int) -> c_int {
    with(ai, |w| {
        let f = w.frame;
        w.int(f)
    })
}
unsafe extern "C" fn game_name(ai: c_int) -> *const c_char {
    with(ai, |w| {
        if w.countable {
            Some(w.game_name.as_ptr())
        } else {
            let name = w.game_name.to_string_lossy().into_owned();
            Some(w.string(&name))
        }
    })
    .unwrap_or(std::ptr::null())
}
unsafe extern "C" fn resource_by_name(ai: c_int, name: *const c_char) -> c_int {
    if name.is_null() {
        return -1;
    }
    // SAFETY: the library passes a NUL-terminated string.
    let normal = match unsafe { CStr::from_ptr(name) }.to_bytes() {
        b"Metal" => METAL,
        b"Energy" => ENERGY,
        _ => -1,
    };
    with(ai, |w| w.int(normal))
}
unsafe extern "C" fn option_value(ai: c_int, key: *const c_char) -> *const c_char {
    if key.is_null() {
        return std::ptr::null();
    }
    // SAFETY: the library passes a NUL-terminated string.
    let key = unsafe { CStr::from_ptr(key) }
        .to_string_lossy()
        .into_owned();
    with(ai, |w| w.options.get(&key).map(|v| v.as_ptr())).unwrap_or(std::ptr::null())
}
unsafe extern "C" fn writable_dir(ai: c_int) -> *const c_char {
    with(ai, |w| {
        if w.countable || !w.hostile() {
            return Some(w.data_dir.as_ptr());
        }
        let dir = w.data_dir.to_string_lossy().into_owned();
        let odd = match w.rng.random_range(0..4) {
            0 => return None,
            1 => String::new(),
            2 => "/nonexistent/brAIIn-fuzz".to_string(),
            _ => format!("{dir}/sub/../"),
        };
        Some(w.keep(CString::new(odd).expect("no NUL")))
    })
    .unwrap_or(std::ptr::null())
}
fn economy(ai: c_int, res: c_int, normal: [f32; 2]) -> f32 {
    with(ai, |w| {
        let v = match res {
            METAL => normal[0],
            ENERGY => normal[1],
            _ => -1.0,
        };
        w.float(v)
    })
}
unsafe extern "C" fn eco_current(ai: c_int, res: c_int) -> f32 {
    economy(ai, res, [300.0, 800.0])
}
unsafe extern "C" fn eco_income(ai: c_int, res: c_int) -> f32 {
    economy(ai, res, [2.0, 30.0])
}
unsafe extern "C" fn eco_usage(ai: c_int, res: c_int) -> f32 {
    economy(ai, res, [1.0, 10.0])
}
unsafe extern "C" fn eco_storage(ai: c_int, res: c_int) -> f32 {
    economy(ai, res, [1000.0, 1000.0])
}
unsafe extern "C" fn unit_defs(ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
    with(ai, |w| {
        let mut list = DEFS.to_vec();
        if w.hostile() {
            // Ids the engine does list but the AI has never seen the like of.
            list.extend([0, -3, 99_999, c_int::MAX]);
        }
        w.listed_defs = list.iter().copied().filter(|&d| d >= 1).collect();
        // SAFETY: `ids` is null or has room for `max` ids (the library's promise).
        unsafe { w.list(&list, ids, max) }
    })
}
unsafe extern "C" fn weapon_defs(ai: c_int) -> c_int {
    with(ai, |w| w.int(WEAPON_DEFS))
}
unsafe extern "C" fn unit_max(ai: c_int) -> c_int {
    with(ai, |w| w.int(2000))
}
/// Per def: metal, energy, build time, worker time, health, speed, extracts, energy make.
fn def_numbers(def: c_int) -> [f32; 8] {
    match def {
        1 => [2500.0, 25000.0, 75000.0, 300.0, 3000.0, 37.0, 0.0, 25.0],
        2 => [100.0, 1000.0, 3000.0, 90.0, 500.0, 40.0, 0.0, 0.0],
        3 => [50.0, 500.0, 1800.0, 0.0, 280.0, 0.0, 0.002, 0.0],
        4 => [150.0, 0.0, 2800.0, 0.0, 500.0, 0.0, 0.0, 20.0],
        5 => [650.0, 1200.0, 6500.0, 100.0, 2900.0, 0.0, 0.0, 0.0],
        6 => [50.0, 900.0, 1400.0, 0.0, 300.0, 80.0, 0.0, 0.0],
        _ => [200.0, 2000.0, 4000.0, 0.0, 1200.0, 0.0, 0.0, 0.0],
    }
}
fn def_float(ai: c_int, def: c_int, index: usize, call: &str) -> f32 {
    with(ai, |w| {
        let v = if w.def_ok(def, call) {
            def_numbers(def)[index]
        } else {
            0.0
        };
        w.float(v)
    })
}
unsafe extern "C" fn def_name(ai: c_int, def: c_int) -> *const c_char {
    with(ai, |w| {
        w.def_ok(def, "UnitDef_getName");
        Some(w.string(&format!("unit{def}")))
    })
    .unwrap_or(std::ptr::null())
}
unsafe extern "C" fn def_cost(ai: c_int, def: c_int, res: c_int) -> f32 {
    def_float(ai, def, if res == METAL { 0 } else { 1 }, "UnitDef_getCost")
}
unsafe extern "C" fn def_build_time(ai: c_int, def: c_int) -> f32 {
    def_float(ai, def, 2, "UnitDef_getBuildTime")
}
unsafe extern "C" fn def_build_speed(ai: c_int, def: c_int) -> f32 {
    def_float(ai, def, 3, "UnitDef_getBuildSpeed")
}
unsafe extern "C" fn def_health(ai: c_int, def: c_int) -> f32 {
    def_float(ai, def, 4, "UnitDef_getHealth")
}
unsafe extern "C" fn def_speed(ai: c_int, def: c_int) -> f32 {
    def_float(ai, def, 5, "UnitDef_getSpeed")
}
unsafe extern "C" fn def_extracts(ai: c_int, def: c_int, res: c_int) -> f32 {
    if res == METAL {
        def_float(ai, def, 6, "UnitDef_getExtractsResource")
    } else {
        with(ai, |w| w.float(0.0))
    }
}
unsafe extern "C" fn def_make(ai: c_int, def: c_int, res: c_int) -> f32 {
    if res == ENERGY {
        def_float(ai, def, 7, "UnitDef_getResourceMake")
    } else {
        with(ai, |w| w.float(0.0))
    }
}
unsafe extern "C" fn def_upkeep(ai: c_int, _def: c_int, _res: c_int) -> f32 {
    with(ai, |w| w.float(0.0))
}
unsafe extern "C" fn def_storage(ai: c_int, _def: c_int, _res: c_int) -> f32 {
    with(ai, |w| w.float(0.0))
}
unsafe extern "C" fn def_is_builder(ai: c_int, def: c_int) -> bool {
    with(ai, |w| {
        let normal = w.def_ok(def, "UnitDef_isBuilder") && matches!(def, 1 | 2 | 5);
        if w.hostile() {
            w.rng.random()
        } else {
            normal
        }
    })
}
unsafe extern "C" fn def_can_move(ai: c_int, def: c_int) -> bool {
    with(ai, |w| {
        let normal = w.def_ok(def, "UnitDef_isAbleToMove") && matches!(def, 1 | 2 | 6);
        if w.hostile() {
            w.rng.random()
        } else {
            normal
        }
    })
}
unsafe extern "C" fn def_size(ai: c_int, def: c_int) -> c_int {
    with(ai, |w| {
        w.def_ok(def, "UnitDef_getXSize");
        w.int(if def == 5 { 6 } else { 2 })
    })
}
unsafe extern "C" fn def_build_options(
    ai: c_int,
    def: c_int,
    ids: *mut c_int,
    max: c_int,
) -> c_int {
    with(ai, |w| {
        if !w.def_ok(def, "UnitDef_getBuildOptions") {
            return 0;
        }
        let mut options: Vec<c_int> = match def {
            1 | 2 => vec![3, 4, 5, 7],
            5 => vec![2, 6],
            _ => Vec::new(),
        };
        if w.hostile() {
            options.extend([0, -1, 12345]);
        }
        // SAFETY: `ids` is null or has room for `max` ids (the library's promise).
        unsafe { w.list(&options, ids, max) }
    })
}
unsafe extern "C" fn def_category(ai: c_int, def: c_int) -> *const c_char {
    with(ai, |w| {
        w.def_ok(def, "UnitDef_getCategoryString");
        Some(w.string(if def == 1 { "ALL COMMANDER" } else { "ALL" }))
    })
    .unwrap_or(std::ptr::null())
}
unsafe extern "C" fn def_custom_params(
    ai: c_int,
    def: c_int,
    keys: *mut *const c_char,
    values: *mut *const c_char,
) -> c_int {
    with(ai, |w| {
        w.def_ok(def, "UnitDef_getCustomParams");
        // This call has no size argument: the count answered must be what is written.
        if def != 1 {
            return 0;
        }
        if !keys.is_null() && !values.is_null() {
            let k = w.string("iscommander");
            let v = w.string("1");
            // SAFETY: a count query answered 1, so both arrays have room for one entry.
            unsafe {
                *keys = k;
                *values = v;
            }
        }
        1
    })
}
unsafe extern "C" fn def_mounts(ai: c_int, def: c_int) -> c_int {
    with(ai, |w| {
        w.def_ok(def, "UnitDef_getWeaponMounts");
        w.int(if matches!(def, 1 | 6 | 7) { 1 } else { 0 })
    })
}
unsafe extern "C" fn mount_weapon(ai: c_int, def: c_int, _mount: c_int) -> c_int {
    with(ai, |w| {
        w.def_ok(def, "UnitDef_WeaponMount_getWeaponDef");
        w.int(def % WEAPON_DEFS)
    })
}
unsafe extern "C" fn weapon_int(ai: c_int, _wdef: c_int) -> c_int {
    with(ai, |w| w.int(1))
}
unsafe extern "C" fn weapon_name(ai: c_int, wdef: c_int) -> *const c_char {
    with(ai, |w| Some(w.string(&format!("weapon{wdef}")))).unwrap_or(std::ptr::null())
}
unsafe extern "C" fn weapon_range(ai: c_int, _wdef: c_int) -> f32 {
    with(ai, |w| w.float(300.0))
}
unsafe extern "C" fn weapon_reload(ai: c_int, _wdef: c_int) -> f32 {
    with(ai, |w| w.float(1.0))
}
unsafe extern "C" fn weapon_damage(ai: c_int, _wdef: c_int, types: *mut f32, max: c_int) -> c_int {
    with(ai, |w| {
        let d = [w.float(20.0), 10.0, 5.0];
        // SAFETY: `types` is null or has room for `max` floats (the library's promise).
        unsafe { w.list(&d, types, max) }
    })
}
unsafe extern "C" fn unit_def(ai: c_int, unit: c_int) -> c_int {
    with(ai, |w| {
        let d = w.unit_of(unit).map_or(-1, |u| u.0);
        w.int(d)
    })
}
unsafe extern "C" fn unit_pos(ai: c_int, unit: c_int, out: *mut f32) {
    let p = with(ai, |w| {
        let p = w.unit_of(unit).map_or([0.0; 3], |u| u.1);
        w.pos(p)
    });
    if !out.is_null() {
        // SAFETY: the library passes room for three floats.
        unsafe { std::ptr::copy_nonoverlapping(p.as_ptr(), out, 3) };
    }
}
unsafe extern "C" fn unit_team(ai: c_int, unit: c_int) -> c_int {
    with(ai, |w| {
        let t = w.unit_of(unit).map_or(-1, |u| u.2);
        w.int(t)
    })
}
unsafe extern "C" fn unit_float(ai: c_int, _unit: c_int) -> f32 {
    with(ai, |w| w.float(1.0))
}
unsafe extern "C" fn unit_health(ai: c_int, _unit: c_int) -> f32 {
    with(ai, |w| w.float(500.0))
}
unsafe extern "C" fn map_size(ai: c_int) -> c_int {
    with(ai, |w| w.int(256))
}
unsafe extern "C" fn map_start(ai: c_int, out: *mut f32) {
    let p = with(ai, |w| {
        let s = [300.0 + 1000.0 * w.team as f32, 10.0, 300.0];
        w.pos(s)
    });
    if !out.is_null() {
        // SAFETY: the library passes room for three floats.
        unsafe { std::ptr::copy_nonoverlapping(p.as_ptr(), out, 3) };
    }
}
unsafe extern "C" fn resource_spots(ai: c_int, _res: c_int, out: *mut f32, max: c_int) -> c_int {
    with(ai, |w| {
        let mut spots = Vec::new();
        for k in 0..8 {
            let p = w.pos([200.0 + 150.0 * k as f32, 10.0, 400.0 + 90.0 * k as f32]);
            spots.extend(p);
        }
        // SAFETY: `out` is null or has room for `max` floats (the library's promise).
        unsafe { w.list(&spots, out, max) }
    })
}
unsafe extern "C" fn team_units(ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
    with(ai, |w| {
        let own: Vec<c_int> = w.own.keys().copied().collect();
        // SAFETY: `ids` is null or has room for `max` ids (the library's promise).
        unsafe { w.list(&own, ids, max) }
    })
}
unsafe extern "C" fn enemy_units(ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
    with(ai, |w| {
        let mut enemies: Vec<c_int> = w.enemies.keys().copied().collect();
        if w.hostile() {
            enemies.extend([-1, c_int::MAX, 0]);
        }
        // SAFETY: `ids` is null or has room for `max` ids (the library's promise).
        unsafe { w.list(&enemies, ids, max) }
    })
}
unsafe extern "C" fn build_site(
    ai: c_int,
    def: c_int,
    pos: *mut f32,
    _radius: f32,
    _min: c_int,
    _facing: c_int,
    out: *mut f32,
) {
    let at = if pos.is_null() {
        [0.0; 3]
    } else {
        // SAFETY: the library passes three floats.
        unsafe { [*pos, *pos.add(1), *pos.add(2)] }
    };
    let p = with(ai, |w| {
        w.def_ok(def, "Map_findClosestBuildSite");
        w.pos(at)
    });
    if !out.is_null() {
        // SAFETY: the library passes room for three floats.
        unsafe { std::ptr::copy_nonoverlapping(p.as_ptr(), out, 3) };
    }
}

/// What a command callback may do besides answering: call back into the library.
#[derive(Default)]
enum Reenter {
    #[default]
    None,
    Event(c_int, c_int, Vec<u64>),
    Release(c_int),
    Init(c_int),
}

unsafe extern "C" fn handle_command(
    ai: c_int,
    to: c_int,
    _id: c_int,
    topic: c_int,
    data: *mut c_void,
) -> c_int {
    let (answer, reenter) = with(ai, |w| {
        if to != COMMAND_TO_ID_ENGINE || data.is_null() {
            if w.violations.len() < 20 {
                w.violations
                    .push(format!("command {topic} to {to} with data {data:?}"));
            }
            return (-1, Reenter::None);
        }
        if topic == COMMAND_UNIT_BUILD as c_int {
            // SAFETY: a build command's data is an SBuildUnitCommand.
            let c = unsafe { std::ptr::read(data.cast::<SBuildUnitCommand>()) };
            w.def_ok(c.toBuildUnitDefId, "COMMAND_UNIT_BUILD");
        }
        let answer = if w.chance(0.3) { w.int(-1).min(-1) } else { 0 };
        let reenter = if w.chance(0.02) {
            let unit = w.new_unit();
            match w.rng.random_range(0..10) {
                0 => Reenter::Release(ai),
                1 => Reenter::Init(ai),
                2 => Reenter::Event(
                    IDS[w.rng.random_range(0..3)],
                    EVENT_UPDATE as c_int,
                    vec![w.frame as u64],
                ),
                _ => {
                    // SAFETY: every unit order starts with the unit id.
                    let builder = unsafe { std::ptr::read(data.cast::<c_int>()) };
                    let def = DEFS[w.rng.random_range(0..DEFS.len())];
                    w.own.insert(unit, (def, [500.0, 10.0, 500.0]));
                    let words = (unit as u32 as u64) | ((builder as u32 as u64) << 32);
                    Reenter::Event(ai, EVENT_UNIT_CREATED as c_int, vec![words])
                }
            }
        } else {
            Reenter::None
        };
        (answer, reenter)
    });
    reenter_now(ai, reenter);
    answer
}

fn reenter_now(ai: c_int, reenter: Reenter) {
    let e = entry();
    let note = |live: Option<bool>, id: c_int| {
        let mut guard = state();
        if let Some(s) = guard.as_mut() {
            s.reentrant += 1;
            match live {
                Some(true) => {
                    s.live.insert(id);
                }
                Some(false) => {
                    s.live.remove(&id);
                }
                None => {}
            }
        }
    };
    match reenter {
        Reenter::None => {}
        Reenter::Event(to, topic, words) => {
            note(None, to);
            // SAFETY: `words` holds the event struct (plain ints) for `topic`, alive for the call.
            unsafe { (e.handle_event)(to, topic, words.as_ptr().cast()) };
        }
        Reenter::Release(id) => {
            note(Some(false), id);
            // SAFETY: releasing an id is valid whether or not it is live.
            unsafe { (e.release)(id) };
        }
        Reenter::Init(id) => {
            note(Some(true), id);
            // SAFETY: the table lives for the whole process.
            unsafe { (e.init)(id, table_for(ai)) };
        }
    }
}

fn full_table() -> SSkirmishAICallback {
    SSkirmishAICallback {
        Engine_handleCommand: Some(handle_command),
        SkirmishAI_OptionValues_getValueByKey: Some(option_value),
        Log_log: Some(log_log),
        DataDirs_getWriteableDir: Some(writable_dir),
        Game_getCurrentFrame: Some(current_frame),
        Game_getMyTeam: Some(my_team),
        getResourceByName: Some(resource_by_name),
        Economy_getCurrent: Some(eco_current),
        Economy_getIncome: Some(eco_income),
        Economy_getUsage: Some(eco_usage),
        Economy_getStorage: Some(eco_storage),
        getUnitDefs: Some(unit_defs),
        UnitDef_getName: Some(def_name),
        UnitDef_getHumanName: Some(def_name),
        UnitDef_getCost: Some(def_cost),
        UnitDef_getBuildTime: Some(def_build_time),
        UnitDef_getBuildSpeed: Some(def_build_speed),
        UnitDef_getHealth: Some(def_health),
        UnitDef_getSpeed: Some(def_speed),
        UnitDef_getExtractsResource: Some(def_extracts),
        UnitDef_getResourceMake: Some(def_make),
        UnitDef_getUpkeep: Some(def_upkeep),
        UnitDef_getStorage: Some(def_storage),
        UnitDef_isBuilder: Some(def_is_builder),
        UnitDef_isAbleToMove: Some(def_can_move),
        UnitDef_getXSize: Some(def_size),
        UnitDef_getZSize: Some(def_size),
        UnitDef_getBuildOptions: Some(def_build_options),
        UnitDef_getCategoryString: Some(def_category),
        UnitDef_getCustomParams: Some(def_custom_params),
        UnitDef_getWeaponMounts: Some(def_mounts),
        UnitDef_WeaponMount_getWeaponDef: Some(mount_weapon),
        WeaponDef_getSalvoSize: Some(weapon_int),
        WeaponDef_getProjectilesPerShot: Some(weapon_int),
        WeaponDef_getName: Some(weapon_name),
        WeaponDef_getRange: Some(weapon_range),
        WeaponDef_getReload: Some(weapon_reload),
        WeaponDef_Damage_getTypes: Some(weapon_damage),
        getWeaponDefs: Some(weapon_defs),
        Unit_getMax: Some(unit_max),
        getTeamUnits: Some(team_units),
        getEnemyUnitsInRadarAndLos: Some(enemy_units),
        Unit_getDef: Some(unit_def),
        Unit_getPos: Some(unit_pos),
        Unit_getBuildProgress: Some(unit_float),
        Unit_getHealth: Some(unit_health),
        Unit_getMaxHealth: Some(unit_health),
        Unit_getTeam: Some(unit_team),
        Mod_getHumanName: Some(game_name),
        Map_getStartPos: Some(map_start),
        Map_getWidth: Some(map_size),
        Map_getHeight: Some(map_size),
        Map_getResourceMapSpotsPositions: Some(resource_spots),
        Map_findClosestBuildSite: Some(build_site),
        ..Default::default()
    }
}

/// The tables handed to `init`: the full one, and one with callbacks missing (for id 0). They
/// live for the whole process, as the engine's do for an instance's life.
fn table_for(ai: c_int) -> *const SSkirmishAICallback {
    static FULL: OnceLock<SSkirmishAICallback> = OnceLock::new();
    static SPARSE: OnceLock<SSkirmishAICallback> = OnceLock::new();
    if ai == 0 {
        SPARSE.get_or_init(|| SSkirmishAICallback {
            Economy_getUsage: None,
            UnitDef_getBuildOptions: None,
            Unit_getPos: None,
            Map_findClosestBuildSite: None,
            WeaponDef_Damage_getTypes: None,
            ..full_table()
        })
    } else {
        FULL.get_or_init(full_table)
    }
}

// ---------------------------------------------------------------------------------------------
// The run

/// An event struct as 64-bit words (aligned for any of them; 64 bytes is more than the largest).
type Words = [u64; 8];

fn words_of<T: Copy>(value: T) -> Words {
    let mut words = [0u64; 8];
    assert!(std::mem::size_of::<T>() <= std::mem::size_of::<Words>());
    // SAFETY: `words` is large enough and aligned for `T` (align <= 8); `T` is plain data.
    unsafe { std::ptr::write(words.as_mut_ptr().cast::<T>(), value) };
    words
}

struct Run {
    rng: ChaCha8Rng,
    report: Report,
    work: PathBuf,
    user_files: Vec<(PathBuf, Vec<u8>)>,
    message: CString,
}

impl Run {
    fn send(&mut self, ai: c_int, topic: c_int, data: *const c_void) {
        self.report.events += 1;
        // SAFETY: `data` is null or points to a live struct of at least the topic's size, whose
        // pointer fields (only EVENT_MESSAGE's is read) are null or valid strings.
        let answer = unsafe { (entry().handle_event)(ai, topic, data) };
        if answer != 0 {
            self.report.nonzero_answers += 1;
        }
    }

    fn send_words(&mut self, ai: c_int, topic: EventTopic, words: Words) {
        self.send(ai, topic as c_int, words.as_ptr().cast());
    }

    fn init(&mut self, ai: c_int) {
        self.report.inits += 1;
        let was_live = state().as_ref().is_some_and(|s| s.live.contains(&ai));
        if was_live {
            self.report.second_inits += 1;
        }
        self.new_options(ai);
        // SAFETY: the table lives for the whole process.
        let answer = unsafe { (entry().init)(ai, table_for(ai)) };
        if answer != 0 {
            self.report.nonzero_answers += 1;
        }
        if let Some(s) = state().as_mut() {
            s.live.insert(ai);
        }
        let init = SInitEvent {
            skirmishAIId: ai,
            callback: table_for(ai),
        };
        self.send_words(ai, EVENT_INIT, words_of(init));
    }

    fn release(&mut self, ai: c_int, with_event: bool) {
        if with_event {
            self.send_words(ai, EVENT_RELEASE, words_of(SReleaseEvent { reason: 0 }));
        } else {
            self.report.releases_without_event += 1;
        }
        // SAFETY: releasing an id is valid whether or not it is live.
        let answer = unsafe { (entry().release)(ai) };
        if answer != 0 {
            self.report.nonzero_answers += 1;
        }
        if let Some(s) = state().as_mut() {
            s.live.remove(&ai);
        }
    }

    /// New lobby options for `ai` (id 0 gets hostile files and values).
    fn new_options(&mut self, ai: c_int) {
        let files: Vec<String> = self
            .user_files
            .iter()
            .map(|(p, _)| p.display().to_string())
            .collect();
        let fifo = self.work.join("fifo").display().to_string();
        let pick =
            |rng: &mut ChaCha8Rng, from: &[&str]| from[rng.random_range(0..from.len())].to_string();
        let mut options = BTreeMap::new();
        let epsilon = pick(&mut self.rng, &["0", "0.1", "1", "-3", "NaN", "x"]);
        options.insert("epsilon".to_string(), epsilon);
        let policy = pick(&mut self.rng, &["rule", "learned", "??"]);
        options.insert("builder_policy".to_string(), policy);
        if ai == 0 {
            let mut paths = vec![
                "/dev/zero".to_string(),
                fifo,
                String::new(),
                "/nonexistent".into(),
            ];
            paths.extend(files);
            for key in ["pretrained", "pretrained_attack"] {
                let p = paths[self.rng.random_range(0..paths.len())].clone();
                options.insert(key.to_string(), p);
            }
            let learning = pick(&mut self.rng, &["on", "off", "maybe"]);
            options.insert("learning".to_string(), learning);
            let level = pick(&mut self.rng, &["info", "trace", "bogus", "off"]);
            options.insert("log_level".to_string(), level);
        } else {
            options.insert("learning".to_string(), "on".to_string());
            options.insert("log_level".to_string(), "info".to_string());
        }
        with(ai, |w| {
            w.options = options
                .into_iter()
                .map(|(k, v)| (k, CString::new(v).unwrap_or_default()))
                .collect();
        });
    }

    /// A unit id: mostly one the world knows, sometimes anything.
    fn unit_id(&mut self, ai: c_int, enemy: bool) -> c_int {
        let known = with(ai, |w| {
            let pool = if enemy { &w.enemies } else { &w.own };
            if pool.is_empty() {
                None
            } else {
                let k = w.rng.random_range(0..pool.len());
                pool.keys().nth(k).copied()
            }
        });
        match (known, self.rng.random_range(0..10)) {
            (Some(id), 0..=7) => id,
            (_, 8) => [-1, 0, c_int::MAX, c_int::MIN][self.rng.random_range(0..4)],
            _ => self.rng.random_range(-5..500),
        }
    }

    fn step(&mut self) {
        let ai = IDS[self.rng.random_range(0..IDS.len())];
        let live = state().as_ref().is_some_and(|s| s.live.contains(&ai));
        if !live {
            if self.rng.random_bool(0.05) {
                // An event for an instance that does not exist.
                self.send_words(ai, EVENT_UPDATE, words_of(SUpdateEvent { frame: 1 }));
            } else {
                self.init(ai);
            }
            return;
        }
        let roll = self.rng.random_range(0..10_000);
        match roll {
            0..=4 => self.release(ai, true),
            5..=7 => self.release(ai, false),
            8..=10 => self.init(ai),
            11..=13 => {
                self.report.second_event_inits += 1;
                let init = SInitEvent {
                    skirmishAIId: ai,
                    callback: table_for(ai),
                };
                self.send_words(ai, EVENT_INIT, words_of(init));
            }
            14..=113 => {
                self.report.invalid_topics += 1;
                const ODD: [c_int; 6] = [-1, 28, 29, 1000, c_int::MAX, c_int::MIN];
                let topic = ODD[self.rng.random_range(0..ODD.len())];
                let words: Words = self.rng.random();
                self.send(ai, topic, words.as_ptr().cast());
            }
            114..=213 => {
                self.report.null_data_events += 1;
                let topic = self.rng.random_range(0..=27);
                self.send(ai, topic, std::ptr::null());
            }
            214..=513 => {
                self.report.random_byte_events += 1;
                // Any topic but INIT and RELEASE (those are the life cycle's).
                let topic = self.rng.random_range(3..=27);
                let mut words: Words = self.rng.random();
                if topic == EVENT_MESSAGE as c_int {
                    // The one pointer the library reads must be a string (or null).
                    let message = SMessageEvent {
                        player: words[0] as c_int,
                        message: if self.rng.random() {
                            self.message.as_ptr()
                        } else {
                            std::ptr::null()
                        },
                    };
                    words = words_of(message);
                }
                self.send(ai, topic, words.as_ptr().cast());
            }
            _ => self.ordinary_event(ai),
        }
    }

    /// An event as the engine sends them (with hostile ids and numbers now and then).
    fn ordinary_event(&mut self, ai: c_int) {
        let roll = self.rng.random_range(0..100);
        if roll < 45 {
            let frame = with(ai, |w| {
                w.frame = if w.chance(0.002) {
                    [c_int::MAX, c_int::MIN, -1, c_int::MAX - 5][w.rng.random_range(0..4)]
                } else {
                    w.frame.saturating_add(1).max(0)
                };
                w.frame
            });
            self.send_words(ai, EVENT_UPDATE, words_of(SUpdateEvent { frame }));
            return;
        }
        let unit = self.unit_id(ai, false);
        let enemy = self.unit_id(ai, true);
        let attacker = if self.rng.random() { enemy } else { -1 };
        let damage = with(ai, |w| w.float(25.0));
        let words = match roll {
            45..=54 => {
                let (id, def) = with(ai, |w| {
                    let id = w.new_unit();
                    let def = DEFS[w.rng.random_range(0..DEFS.len())];
                    let pos = w.pos([400.0, 10.0, 400.0]);
                    w.own.insert(id, (def, pos));
                    (id, def)
                });
                let _ = def;
                words_of(SUnitCreatedEvent {
                    unit: id,
                    builder: unit,
                })
                .map_topic(EVENT_UNIT_CREATED)
            }
            55..=62 => words_of(SUnitFinishedEvent { unit }).map_topic(EVENT_UNIT_FINISHED),
            63..=68 => words_of(SUnitIdleEvent { unit }).map_topic(EVENT_UNIT_IDLE),
            69..=70 => words_of(SUnitMoveFailedEvent { unit }).map_topic(EVENT_UNIT_MOVE_FAILED),
            71..=74 => {
                let mut e = SUnitDamagedEvent {
                    unit,
                    attacker,
                    damage,
                    ..Default::default()
                };
                e.weaponDefId = self.rng.random_range(-1..5);
                let mut w = words_of(e);
                // Any byte in the C bool.
                set_byte(
                    &mut w,
                    std::mem::offset_of!(SUnitDamagedEvent, paralyzer),
                    self.rng.random(),
                );
                (w, EVENT_UNIT_DAMAGED)
            }
            75..=77 => {
                with(ai, |w| w.own.remove(&unit));
                words_of(SUnitDestroyedEvent { unit, attacker }).map_topic(EVENT_UNIT_DESTROYED)
            }
            78 => words_of(SUnitGivenEvent {
                unitId: unit,
                oldTeamId: self.rng.random_range(-1..4),
                newTeamId: self.rng.random_range(-1..4),
            })
            .map_topic(EVENT_UNIT_GIVEN),
            79 => words_of(SUnitCapturedEvent {
                unitId: unit,
                oldTeamId: self.rng.random_range(-1..4),
                newTeamId: self.rng.random_range(-1..4),
            })
            .map_topic(EVENT_UNIT_CAPTURED),
            80..=84 => {
                let id = with(ai, |w| {
                    let id = w.new_unit();
                    let def = DEFS[w.rng.random_range(0..DEFS.len())];
                    let pos = w.pos([1500.0, 10.0, 1500.0]);
                    w.enemies.insert(id, (def, pos));
                    id
                });
                words_of(SEnemyEnterLOSEvent { enemy: id }).map_topic(EVENT_ENEMY_ENTER_LOS)
            }
            85..=86 => words_of(SEnemyLeaveLOSEvent { enemy }).map_topic(EVENT_ENEMY_LEAVE_LOS),
            87 => words_of(SEnemyEnterRadarEvent { enemy }).map_topic(EVENT_ENEMY_ENTER_RADAR),
            88 => words_of(SEnemyLeaveRadarEvent { enemy }).map_topic(EVENT_ENEMY_LEAVE_RADAR),
            89..=91 => {
                let mut w = words_of(SEnemyDamagedEvent {
                    enemy,
                    attacker: unit,
                    damage,
                    ..Default::default()
                });
                set_byte(
                    &mut w,
                    std::mem::offset_of!(SEnemyDamagedEvent, paralyzer),
                    self.rng.random(),
                );
                (w, EVENT_ENEMY_DAMAGED)
            }
            92..=93 => {
                with(ai, |w| w.enemies.remove(&enemy));
                words_of(SEnemyDestroyedEvent {
                    enemy,
                    attacker: unit,
                })
                .map_topic(EVENT_ENEMY_DESTROYED)
            }
            94 => words_of(SEnemyCreatedEvent { enemy }).map_topic(EVENT_ENEMY_CREATED),
            95 => words_of(SEnemyFinishedEvent { enemy }).map_topic(EVENT_ENEMY_FINISHED),
            96..=97 => words_of(SCommandFinishedEvent {
                unitId: unit,
                commandId: -1,
                commandTopicId: self.rng.random_range(-2..100),
            })
            .map_topic(EVENT_COMMAND_FINISHED),
            _ => {
                let message = SMessageEvent {
                    player: self.rng.random_range(-1..8),
                    message: self.message.as_ptr(),
                };
                words_of(message).map_topic(EVENT_MESSAGE)
            }
        };
        self.send_words(ai, words.1, words.0);
    }
}

fn set_byte(words: &mut Words, at: usize, value: u8) {
    let (word, byte) = (at / 8, at % 8);
    let mut bytes = words[word].to_ne_bytes();
    bytes[byte] = value;
    words[word] = u64::from_ne_bytes(bytes);
}

trait MapTopic {
    fn map_topic(self, topic: EventTopic) -> (Words, EventTopic);
}

impl MapTopic for Words {
    fn map_topic(self, topic: EventTopic) -> (Words, EventTopic) {
        (self, topic)
    }
}

/// Games the table in `dir`'s learned directory says it learnt from (0 if there is none).
fn games_on_disk(data_dir: &Path, game: &str) -> u64 {
    let path = data_dir
        .join("learned")
        .join(braiin_ai::ai::store::game_dir_name(game))
        .join("builders.bin");
    braiin_learn::persist::load_unchecked(&path).map_or(0, |t| t.episodes)
}

const SHARED_GAME: &str = "Fuzz Game 1";

fn new_world(ai: c_int, countable: bool, dir: &Path, name: &str, seed: u64) -> World {
    World {
        rng: ChaCha8Rng::seed_from_u64(seed),
        team: ai,
        frame: 0,
        hostility: if countable { 0.01 } else { 0.15 },
        countable,
        listed_defs: DEFS.iter().copied().collect(),
        own: BTreeMap::from([(10_000 + ai, (1, [300.0 + 1000.0 * ai as f32, 10.0, 300.0]))]),
        enemies: BTreeMap::new(),
        next_unit: 100 + 100_000 * ai,
        unit_base: 100 + 100_000 * ai,
        data_dir: CString::new(dir.display().to_string()).expect("no NUL"),
        game_name: CString::new(name).expect("no NUL"),
        options: BTreeMap::new(),
        strings: Vec::new(),
        log_panics: Vec::new(),
        panics: 0,
        summaries: 0,
        violations: Vec::new(),
    }
}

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
            let mut unit = words_of(SUnitDamagedEvent {
                unit: 10_001,
                attacker: -1,
                damage: 0.0,
                ..Default::default()
            });
            set_byte(
                &mut unit,
                std::mem::offset_of!(SUnitDamagedEvent, paralyzer),
                byte,
            );
            answers.push((e.handle_event)(
                ai,
                EVENT_UNIT_DAMAGED as c_int,
                unit.as_ptr().cast(),
            ));
            let mut enemy = words_of(SEnemyDamagedEvent {
                enemy: 5,
                attacker: 10_001,
                damage: 0.0,
                ..Default::default()
            });
            set_byte(
                &mut enemy,
                std::mem::offset_of!(SEnemyDamagedEvent, paralyzer),
                byte,
            );
            answers.push((e.handle_event)(
                ai,
                EVENT_ENEMY_DAMAGED as c_int,
                enemy.as_ptr().cast(),
            ));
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

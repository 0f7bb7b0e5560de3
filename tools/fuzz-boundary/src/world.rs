//! The hostile world behind the callback table, one per AI id, and the process-wide state the
//! callbacks reach it through.

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, BTreeSet};
use std::ffi::{c_char, c_int, CString};
use std::path::Path;
use std::sync::{Mutex, MutexGuard, PoisonError};

/// The AI ids of a run: 0 alone, 1 and 2 sharing a data dir.
pub(crate) const IDS: [c_int; 3] = [0, 1, 2];
pub(crate) use braiin_callback_table::{ENERGY, METAL};
/// Unit defs: 1 commander, 2 builder, 3 extractor, 4 solar, 5 lab, 6 combat unit, 7 tower.
pub(crate) const DEFS: [c_int; 7] = [1, 2, 3, 4, 5, 6, 7];
pub(crate) const WEAPON_DEFS: c_int = 3;
/// Unit ids per world (see [`World::new_unit`]).
const UNIT_WINDOW: c_int = 400;

pub(crate) struct World {
    pub(crate) rng: ChaCha8Rng,
    pub(crate) team: c_int,
    pub(crate) frame: c_int,
    /// Chance that a callback answers with a hostile value.
    pub(crate) hostility: f64,
    /// Learning must stay countable: a fixed game name and data dir, learning on.
    pub(crate) countable: bool,
    /// The unit def ids the last getUnitDefs handed out (the only ones the engine accepts).
    pub(crate) listed_defs: BTreeSet<c_int>,
    pub(crate) own: BTreeMap<c_int, (c_int, [f32; 3])>,
    pub(crate) enemies: BTreeMap<c_int, (c_int, [f32; 3])>,
    pub(crate) next_unit: c_int,
    pub(crate) unit_base: c_int,
    pub(crate) data_dir: CString,
    pub(crate) game_name: CString,
    pub(crate) options: BTreeMap<String, CString>,
    /// Strings handed out live until the world is dropped (the engine keeps its strings alive).
    pub(crate) strings: Vec<CString>,
    pub(crate) log_panics: Vec<String>,
    pub(crate) panics: u64,
    pub(crate) summaries: u64,
    pub(crate) violations: Vec<String>,
    /// C `bool` answers of a byte other than 0 and 1.
    pub(crate) odd_bools: u64,
}

impl World {
    pub(crate) fn chance(&mut self, p: f64) -> bool {
        self.rng.random_bool(p.clamp(0.0, 1.0))
    }

    pub(crate) fn hostile(&mut self) -> bool {
        let p = self.hostility;
        self.chance(p)
    }

    pub(crate) fn float(&mut self, normal: f32) -> f32 {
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

    pub(crate) fn int(&mut self, normal: c_int) -> c_int {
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

    /// A C `bool` answer as a byte: true is 1 or (one time in four) another non-zero byte, as a
    /// host returning an int or a bit field through a `bool` slot leaves it; hostile, any byte.
    pub(crate) fn c_bool(&mut self, normal: bool) -> u8 {
        let byte = if self.hostile() {
            self.rng.random()
        } else if normal && self.chance(0.25) {
            self.rng.random_range(2..=u8::MAX)
        } else {
            u8::from(normal)
        };
        if byte > 1 {
            self.odd_bools += 1;
        }
        byte
    }

    /// Keep `text` alive for the rest of the world's life and hand out its pointer.
    pub(crate) fn keep(&mut self, text: CString) -> *const c_char {
        self.strings.push(text);
        if self.strings.len() > 4096 {
            // Old strings are dropped only long after they were handed out.
            self.strings.drain(..2048);
        }
        self.strings.last().expect("just pushed").as_ptr()
    }

    /// A string answer: `normal`, or (hostile) null, empty, long, not UTF-8 or path-like.
    pub(crate) fn string(&mut self, normal: &str) -> *const c_char {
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
    pub(crate) unsafe fn list<T: Copy>(&mut self, items: &[T], out: *mut T, max: c_int) -> c_int {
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

    pub(crate) fn def_ok(&mut self, def: c_int, call: &str) -> bool {
        let ok = self.listed_defs.contains(&def);
        if !ok && self.violations.len() < 20 {
            self.violations
                .push(format!("{call} with unit def id {def} not listed"));
        }
        ok
    }

    pub(crate) fn pos(&mut self, normal: [f32; 3]) -> [f32; 3] {
        [
            self.float(normal[0]),
            self.float(normal[1]),
            self.float(normal[2]),
        ]
    }

    /// A new unit id: ids cycle through a window of [`UNIT_WINDOW`] per world, as the engine
    /// reuses the ids of dead units, so the game never holds more units than a real one.
    pub(crate) fn new_unit(&mut self) -> c_int {
        let id = self.next_unit;
        let base = self.unit_base;
        self.next_unit = base + (id - base + 1) % UNIT_WINDOW;
        self.own.remove(&id);
        self.enemies.remove(&id);
        id
    }

    pub(crate) fn unit_of(&self, unit: c_int) -> Option<(c_int, [f32; 3], c_int)> {
        self.own
            .get(&unit)
            .map(|&(d, p)| (d, p, self.team))
            .or_else(|| self.enemies.get(&unit).map(|&(d, p)| (d, p, self.team + 1)))
    }
}

pub(crate) struct State {
    pub(crate) worlds: BTreeMap<c_int, World>,
    pub(crate) callbacks: u64,
    pub(crate) reentrant: u64,
    /// Which instances are initialised (as the host believes).
    pub(crate) live: BTreeSet<c_int>,
}

static STATE: Mutex<Option<State>> = Mutex::new(None);
/// One run at a time per process (the library's instances and this state are process-wide).
pub(crate) static RUN: Mutex<()> = Mutex::new(());

pub(crate) fn state() -> MutexGuard<'static, Option<State>> {
    STATE.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Run `f` on the world of `ai`; an unknown id gets the default. Callbacks must not panic (a
/// panic cannot unwind into the library), so nothing here unwraps.
pub(crate) fn with<T: Default>(ai: c_int, f: impl FnOnce(&mut World) -> T) -> T {
    let mut guard = state();
    let Some(state) = guard.as_mut() else {
        return T::default();
    };
    state.callbacks += 1;
    state.worlds.get_mut(&ai).map(f).unwrap_or_default()
}

pub(crate) fn new_world(ai: c_int, countable: bool, dir: &Path, name: &str, seed: u64) -> World {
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
        odd_bools: 0,
    }
}

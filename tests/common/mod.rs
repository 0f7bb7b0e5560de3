//! The fake engine of the fake-engine tests: the built `libbraiin.so` loaded as the engine loads
//! it, a callback table of Rust `extern "C"` functions over a small fake world per AI id, and a
//! [`Session`] that sends events and reads back the orders, log lines and answers.

// Each test file uses a part of it.
#![allow(dead_code)]

use braiin_callback_table::{DefFlag, DefNumber, Host, Stat, Strings};
pub use braiin_callback_table::{ENERGY, METAL};
use libloading::Library;
use spring_ai_sys::*;
use std::collections::BTreeMap;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, OnceLock, PoisonError};

// ---------------------------------------------------------------------------------------------
// The library under test

pub type InitFn = unsafe extern "C" fn(c_int, *const SSkirmishAICallback) -> c_int;
pub type ReleaseFn = unsafe extern "C" fn(c_int) -> c_int;
pub type EventFn = unsafe extern "C" fn(c_int, c_int, *const c_void) -> c_int;

pub struct Braiin {
    pub init: InitFn,
    pub release: ReleaseFn,
    pub handle_event: EventFn,
}

/// The library cargo built for this test run, or $BRAIIN_AI_LIB. Cargo builds the crate's cdylib
/// into `<target>/<profile>/deps/`, next to this test binary (the copy one level up is only
/// refreshed by `cargo build`).
pub fn library_path() -> PathBuf {
    if let Some(path) = std::env::var_os("BRAIIN_AI_LIB") {
        return PathBuf::from(path);
    }
    let exe = std::env::current_exe().expect("test binary path");
    exe.parent()
        .expect("test binary directory")
        .join("libbraiin.so")
}

pub fn braiin() -> &'static Braiin {
    static LIB: OnceLock<Braiin> = OnceLock::new();
    LIB.get_or_init(|| {
        let path = library_path();
        assert!(
            path.is_file(),
            "{} is missing: `cargo test -p braiin` builds it",
            path.display()
        );
        // SAFETY: our own library; loading runs no code of it but static initialisers (none).
        let lib = unsafe { Library::new(&path) }
            .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
        // SAFETY: the symbols have these types (tests/abi.rs and the library's own compile-time
        // check tie them to the engine's declaration).
        let braiin = unsafe {
            Braiin {
                init: *lib.get::<InitFn>(b"init\0").expect("init exported"),
                release: *lib
                    .get::<ReleaseFn>(b"release\0")
                    .expect("release exported"),
                handle_event: *lib
                    .get::<EventFn>(b"handleEvent\0")
                    .expect("handleEvent exported"),
            }
        };
        // Never unloaded: a Rust library with thread-locals must not be closed while threads live.
        std::mem::forget(lib);
        braiin
    })
}

// ---------------------------------------------------------------------------------------------
// The fake world behind the callback table, one per AI id

pub const COMMANDER: c_int = 1;
pub const MEX: c_int = 2;
pub const SOLAR: c_int = 3;
pub const LAB: c_int = 4;
pub const KBOT: c_int = 5;
pub const DEFS: [c_int; 5] = [COMMANDER, MEX, SOLAR, LAB, KBOT];
pub const SPOTS: [[f32; 3]; 3] = [
    [900.0, 10.0, 1500.0],
    [480.0, 10.0, 560.0],
    [1500.0, 10.0, 300.0],
];

#[derive(Clone, Debug)]
pub struct Unit {
    pub def: c_int,
    pub pos: [f32; 3],
    pub team: c_int,
    pub progress: f32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct BuildOrder {
    pub unit: c_int,
    pub def: c_int,
    pub pos: [f32; 3],
}

pub struct World {
    pub team: c_int,
    pub frame: c_int,
    pub units: BTreeMap<c_int, Unit>,
    /// [current, income, usage, storage] of metal and energy.
    pub economy: [[f32; 4]; 2],
    pub builds: Vec<BuildOrder>,
    pub other_orders: Vec<(c_int, c_int)>,
    pub log: Vec<String>,
    /// Calls the real engine would have crashed on or refused to make sense of.
    pub violations: Vec<String>,
    /// Refuse every unit order (as the engine does for a unit that cannot take it).
    pub refuse_orders: bool,
    pub refused: usize,
    /// The byte the `bool` callbacks (`UnitDef_isBuilder`, `UnitDef_isAbleToMove`) answer for
    /// true: 1 as C's `_Bool`, or any other non-zero byte a host might leave in the register.
    pub true_byte: u8,
    pub options: BTreeMap<&'static str, CString>,
    // Strings handed out must outlive the call: they live here.
    pub game_name: CString,
    pub data_dir: CString,
    pub def_names: BTreeMap<c_int, CString>,
    pub commander_key: CString,
    pub commander_value: CString,
    pub commander_category: CString,
    pub empty: CString,
}

impl World {
    pub fn new(team: c_int, data_dir: &std::path::Path) -> World {
        let names = [
            (COMMANDER, "commander"),
            (MEX, "mex"),
            (SOLAR, "solar"),
            (LAB, "kbotlab"),
            (KBOT, "lightkbot"),
        ];
        World {
            team,
            frame: 0,
            units: BTreeMap::new(),
            economy: [[100.0, 1.5, 0.0, 1000.0], [900.0, 25.0, 0.0, 1000.0]],
            builds: Vec::new(),
            other_orders: Vec::new(),
            log: Vec::new(),
            violations: Vec::new(),
            refuse_orders: false,
            refused: 0,
            true_byte: 1,
            options: BTreeMap::new(),
            game_name: CString::new("Fake Game 1").unwrap(),
            data_dir: CString::new(data_dir.to_str().unwrap()).unwrap(),
            def_names: names
                .iter()
                .map(|(id, n)| (*id, CString::new(*n).unwrap()))
                .collect(),
            commander_key: CString::new("iscommander").unwrap(),
            commander_value: CString::new("1").unwrap(),
            commander_category: CString::new("ALL COMMANDER MOBILE").unwrap(),
            empty: CString::new("").unwrap(),
        }
    }
}

pub static WORLDS: Mutex<BTreeMap<c_int, World>> = Mutex::new(BTreeMap::new());

pub fn worlds() -> MutexGuard<'static, BTreeMap<c_int, World>> {
    WORLDS.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Run `f` on the world of AI `ai`. Callbacks must not panic (that would abort the process), so
/// an unknown id is recorded nowhere and answered with the default.
pub fn with<T: Default>(ai: c_int, f: impl FnOnce(&mut World) -> T) -> T {
    worlds().get_mut(&ai).map(f).unwrap_or_default()
}

/// Check a unit def id as the real engine does not (it dereferences whatever it gets).
pub fn check_def(w: &mut World, def: c_int, call: &str) -> bool {
    let ok = DEFS.contains(&def);
    if !ok {
        w.violations.push(format!("{call} with unit def id {def}"));
    }
    ok
}

pub unsafe fn read3(p: *const f32) -> [f32; 3] {
    if p.is_null() {
        [f32::NAN; 3]
    } else {
        [*p, *p.add(1), *p.add(2)]
    }
}

/// Copy `ids` into the engine-style `(buffer, max)` pair; answer the count written.
pub unsafe fn fill(ids: &[c_int], out: *mut c_int, max: c_int) -> c_int {
    if out.is_null() {
        return ids.len() as c_int;
    }
    let n = ids.len().min(max.max(0) as usize);
    std::ptr::copy_nonoverlapping(ids.as_ptr(), out, n);
    n as c_int
}

pub fn economy_value(ai: c_int, res: c_int, index: usize) -> f32 {
    with(ai, |w| match res {
        METAL | ENERGY => w.economy[res as usize][index],
        _ => {
            w.violations.push(format!("economy of resource {res}"));
            -1.0
        }
    })
}

/// Per def, in the columns of [`DefNumber::column`]: metal, energy, build time, worker time,
/// health, speed, extracts, metal make, energy make.
pub fn def_numbers(def: c_int) -> [f32; 9] {
    match def {
        COMMANDER => [
            2667.0, 26667.0, 75000.0, 300.0, 3000.0, 37.5, 0.0, 1.5, 25.0,
        ],
        MEX => [53.0, 560.0, 1800.0, 0.0, 280.0, 0.0, 0.001, 0.0, 0.0],
        SOLAR => [150.0, 0.0, 2800.0, 0.0, 500.0, 0.0, 0.0, 0.0, 20.0],
        LAB => [650.0, 1200.0, 6500.0, 100.0, 2900.0, 0.0, 0.0, 0.0, 0.0],
        _ => [47.0, 938.0, 1420.0, 0.0, 300.0, 84.0, 0.0, 0.0, 0.0],
    }
}

pub fn def_number(ai: c_int, def: c_int, index: usize, call: &str) -> f32 {
    if with(ai, |w| check_def(w, def, call)) {
        def_numbers(def)[index]
    } else {
        0.0
    }
}

/// A C `bool` answer as the byte the world gives for true (0 for false).
fn c_bool(ai: c_int, yes: bool) -> u8 {
    if yes {
        with(ai, |w| w.true_byte)
    } else {
        0
    }
}

pub fn unit_field<T: Default>(ai: c_int, unit: c_int, f: impl FnOnce(&Unit) -> T) -> T {
    with(ai, |w| w.units.get(&unit).map(f).unwrap_or_default())
}

// --- the callbacks ---

/// The answers of the callback table: the fake world of the calling AI id.
pub struct FakeWorld;

impl Host for FakeWorld {
    unsafe fn command(ai: c_int, to: c_int, _id: c_int, topic: c_int, data: *mut c_void) -> c_int {
        with(ai, |w| {
            if to != COMMAND_TO_ID_ENGINE || data.is_null() {
                w.violations
                    .push(format!("command {topic} to {to} with data {data:?}"));
                return -1;
            }
            // Every unit order starts with the unit id.
            let unit = *data.cast::<c_int>();
            let ours = w.units.get(&unit).is_some_and(|u| u.team == w.team);
            if topic == COMMAND_SEND_TEXT_MESSAGE as c_int {
                return 0;
            }
            if !ours {
                return -1; // the engine refuses orders to units not ours
            }
            if w.refuse_orders {
                w.refused += 1;
                return -1;
            }
            if topic == COMMAND_UNIT_BUILD as c_int {
                let c = *data.cast::<SBuildUnitCommand>();
                if !check_def(w, c.toBuildUnitDefId, "COMMAND_UNIT_BUILD") {
                    return -1;
                }
                w.builds.push(BuildOrder {
                    unit,
                    def: c.toBuildUnitDefId,
                    pos: read3(c.buildPos_posF3),
                });
            } else {
                w.other_orders.push((topic, unit));
            }
            0
        })
    }
    fn option(ai: c_int, key: &str) -> *const c_char {
        with(ai, |w| w.options.get(key).map(|v| v.as_ptr())).unwrap_or(std::ptr::null())
    }
    fn log(ai: c_int, text: &CStr) {
        let text = text.to_string_lossy().into_owned();
        with(ai, |w| w.log.push(text));
    }
    fn writable_dir(ai: c_int) -> *const c_char {
        with(ai, |w| Some(w.data_dir.as_ptr())).unwrap_or(std::ptr::null())
    }
    fn frame(ai: c_int) -> c_int {
        with(ai, |w| w.frame)
    }
    fn team(ai: c_int) -> c_int {
        with(ai, |w| w.team)
    }
    fn resource(_ai: c_int, name: Option<&CStr>) -> c_int {
        match name.map(CStr::to_bytes) {
            Some(b"Metal") => METAL,
            Some(b"Energy") => ENERGY,
            _ => -1,
        }
    }
    fn economy(ai: c_int, res: c_int, stat: Stat) -> f32 {
        economy_value(ai, res, stat as usize)
    }
    unsafe fn unit_defs(_ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
        fill(&DEFS, ids, max)
    }
    fn weapon_defs(_ai: c_int) -> c_int {
        0
    }
    fn def_name(ai: c_int, def: c_int) -> *const c_char {
        with(ai, |w| {
            if check_def(w, def, "UnitDef_getName") {
                Some(w.def_names[&def].as_ptr())
            } else {
                None
            }
        })
        .unwrap_or(std::ptr::null())
    }
    fn def_number(ai: c_int, def: c_int, what: DefNumber) -> f32 {
        what.column()
            .map_or(0.0, |column| def_number(ai, def, column, what.call()))
    }
    fn def_flag(ai: c_int, def: c_int, flag: DefFlag) -> u8 {
        let has = match flag {
            DefFlag::Builder => matches!(def, COMMANDER | LAB),
            DefFlag::CanMove => matches!(def, COMMANDER | KBOT),
        };
        let yes = with(ai, |w| check_def(w, def, flag.call())) && has;
        c_bool(ai, yes)
    }
    fn def_size(ai: c_int, def: c_int) -> c_int {
        if with(ai, |w| check_def(w, def, "UnitDef_getXSize")) {
            match def {
                LAB => 6,
                COMMANDER | KBOT => 2,
                _ => 3,
            }
        } else {
            0
        }
    }
    unsafe fn build_options(ai: c_int, def: c_int, ids: *mut c_int, max: c_int) -> c_int {
        if !with(ai, |w| check_def(w, def, "UnitDef_getBuildOptions")) {
            return 0;
        }
        match def {
            COMMANDER => fill(&[MEX, SOLAR, LAB], ids, max),
            LAB => fill(&[KBOT], ids, max),
            _ => 0,
        }
    }
    fn category(ai: c_int, def: c_int) -> *const c_char {
        with(ai, |w| {
            check_def(w, def, "UnitDef_getCategoryString").then(|| {
                if def == COMMANDER {
                    w.commander_category.as_ptr()
                } else {
                    w.empty.as_ptr()
                }
            })
        })
        .unwrap_or(std::ptr::null())
    }
    unsafe fn custom_params(ai: c_int, def: c_int, keys: Strings, values: Strings) -> c_int {
        with(ai, |w| {
            if !check_def(w, def, "UnitDef_getCustomParams") || def != COMMANDER {
                return 0;
            }
            if !keys.is_null() && !values.is_null() {
                *keys = w.commander_key.as_ptr();
                *values = w.commander_value.as_ptr();
            }
            1
        })
    }
    fn unit_max(_ai: c_int) -> c_int {
        500
    }
    unsafe fn team_units(ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
        let own: Vec<c_int> = with(ai, |w| {
            w.units
                .iter()
                .filter(|(_, u)| u.team == w.team)
                .map(|(id, _)| *id)
                .collect()
        });
        if ids.is_null() {
            // As the engine: no room, nothing counted.
            return 0;
        }
        fill(&own, ids, max)
    }
    unsafe fn enemy_units(_ai: c_int, _ids: *mut c_int, _max: c_int) -> c_int {
        0
    }
    fn unit_def(ai: c_int, unit: c_int) -> c_int {
        with(ai, |w| w.units.get(&unit).map(|u| u.def).unwrap_or(-1))
    }
    fn unit_pos(ai: c_int, unit: c_int) -> [f32; 3] {
        unit_field(ai, unit, |u| u.pos)
    }
    fn unit_progress(ai: c_int, unit: c_int) -> f32 {
        with(ai, |w| {
            w.units.get(&unit).map(|u| u.progress).unwrap_or(-1.0)
        })
    }
    fn unit_health(ai: c_int, unit: c_int) -> f32 {
        unit_field(ai, unit, |u| def_numbers(u.def)[4])
    }
    fn unit_team(ai: c_int, unit: c_int) -> c_int {
        unit_field(ai, unit, |u| u.team)
    }
    fn game_name(ai: c_int) -> *const c_char {
        with(ai, |w| Some(w.game_name.as_ptr())).unwrap_or(std::ptr::null())
    }
    fn start_pos(ai: c_int) -> [f32; 3] {
        if with(ai, |w| w.team) == 0 {
            [600.0, 10.0, 600.0]
        } else {
            [1500.0, 10.0, 1500.0]
        }
    }
    fn map_size(_ai: c_int) -> c_int {
        256
    }
    unsafe fn resource_spots(_ai: c_int, res: c_int, out: *mut f32, max: c_int) -> c_int {
        if res != METAL {
            return 0;
        }
        let floats: Vec<f32> = SPOTS.iter().flatten().copied().collect();
        if out.is_null() {
            return floats.len() as c_int;
        }
        let n = floats.len().min(max.max(0) as usize);
        std::ptr::copy_nonoverlapping(floats.as_ptr(), out, n);
        n as c_int
    }
    fn build_site(ai: c_int, def: c_int, pos: Option<[f32; 3]>) -> [f32; 3] {
        let ok = with(ai, |w| check_def(w, def, "Map_findClosestBuildSite"));
        let at = pos.unwrap_or([f32::NAN; 3]);
        if !ok || at.iter().any(|v| !v.is_finite()) {
            return [-1.0, 0.0, 0.0];
        }
        // Snap to the 16-elmo build grid, as the engine does.
        [
            (at[0] / 16.0).round() * 16.0,
            at[1],
            (at[2] / 16.0).round() * 16.0,
        ]
    }
}

pub fn callback_table() -> SSkirmishAICallback {
    braiin_callback_table::callback_table::<FakeWorld>()
}

// ---------------------------------------------------------------------------------------------
// Driving the library

/// One AI instance of the library, over its own fake world.
pub struct Session {
    pub ai: c_int,
    pub table: Box<SSkirmishAICallback>,
    pub _data: tempfile::TempDir,
}

impl Session {
    pub fn start(ai: c_int, team: c_int, options: &[(&'static str, &str)]) -> Session {
        Session::start_with(ai, team, options, |_| {})
    }

    /// As [`Session::start`], with `setup` changing the world before the library first sees it.
    pub fn start_with(
        ai: c_int,
        team: c_int,
        options: &[(&'static str, &str)],
        setup: impl FnOnce(&mut World),
    ) -> Session {
        let data = tempfile::tempdir().unwrap();
        let mut world = World::new(team, data.path());
        setup(&mut world);
        for (k, v) in options {
            world.options.insert(k, CString::new(*v).unwrap());
        }
        world
            .options
            .entry("epsilon")
            .or_insert_with(|| CString::new("0").unwrap());
        let start = if team == 0 {
            [600.0, 10.0, 600.0]
        } else {
            [1500.0, 10.0, 1500.0]
        };
        world.units.insert(
            commander_of(team),
            Unit {
                def: COMMANDER,
                pos: start,
                team,
                progress: 1.0,
            },
        );
        worlds().insert(ai, world);
        let session = Session {
            ai,
            table: Box::new(callback_table()),
            _data: data,
        };
        assert_eq!(
            unsafe { (braiin().init)(ai, &*session.table) },
            0,
            "init answered an error"
        );
        let init = SInitEvent {
            skirmishAIId: ai,
            callback: &*session.table,
        };
        assert_eq!(
            session.event(EVENT_INIT, &init),
            0,
            "EVENT_INIT answered an error"
        );
        session
    }

    pub fn event<T>(&self, topic: EventTopic, data: &T) -> c_int {
        unsafe { (braiin().handle_event)(self.ai, topic as c_int, (data as *const T).cast()) }
    }

    pub fn update(&self, frame: c_int) -> c_int {
        with(self.ai, |w| w.frame = frame);
        self.event(EVENT_UPDATE, &SUpdateEvent { frame })
    }

    pub fn world<T>(&self, f: impl FnOnce(&mut World) -> T) -> T {
        f(worlds().get_mut(&self.ai).expect("world of this session"))
    }

    pub fn log(&self) -> Vec<String> {
        self.world(|w| w.log.clone())
    }

    /// Fails, showing the whole log, unless a line of it starts with `prefix`.
    pub fn assert_logged(&self, prefix: &str) {
        let log = self.log();
        assert!(has_line(&log, prefix), "no `{prefix}` in {log:?}");
    }

    /// Finish the construction an order asked for: the unit appears, completes, the builder idles.
    pub fn construct(&self, order: &BuildOrder, id: c_int) {
        let team = self.world(|w| w.team);
        self.world(|w| {
            w.units.insert(
                id,
                Unit {
                    def: order.def,
                    pos: order.pos,
                    team,
                    progress: 0.0,
                },
            )
        });
        assert_eq!(
            self.event(
                EVENT_UNIT_CREATED,
                &SUnitCreatedEvent {
                    unit: id,
                    builder: order.unit
                }
            ),
            0
        );
        self.world(|w| w.units.get_mut(&id).unwrap().progress = 1.0);
        assert_eq!(
            self.event(EVENT_UNIT_FINISHED, &SUnitFinishedEvent { unit: id }),
            0
        );
        assert_eq!(
            self.event(EVENT_UNIT_IDLE, &SUnitIdleEvent { unit: order.unit }),
            0
        );
    }

    /// Frames from `from` until the AI gives its `n`-th build order (at most `limit` frames).
    pub fn run_until_builds(&self, from: c_int, n: usize, limit: c_int) -> c_int {
        for frame in from..from + limit {
            assert_eq!(self.update(frame), 0, "UPDATE {frame} answered an error");
            if self.world(|w| w.builds.len()) >= n {
                return frame;
            }
        }
        panic!(
            "no build order #{n} within {limit} frames; log:\n{}",
            self.log().join("\n")
        );
    }

    pub fn stop(self) {
        assert_eq!(self.event(EVENT_RELEASE, &SReleaseEvent { reason: 0 }), 0);
        assert_eq!(unsafe { (braiin().release)(self.ai) }, 0);
    }
}

pub fn commander_of(team: c_int) -> c_int {
    100 + team
}

pub fn has_line(log: &[String], prefix: &str) -> bool {
    log.iter().any(|l| l.starts_with(prefix))
}

//! The callback table handed to `init`: the shared table's slots answering from the [`World`] of
//! the calling AI id, lying now and then, and a few slots more.

use braiin_callback_table::{bool_slot, callback_table, DefFlag, DefNumber, Host, Stat, Strings};
use rand::Rng;
use spring_ai_sys::*;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::OnceLock;

use crate::entry;
use crate::world::*;

/// The answers of the shared table's slots.
struct Fuzz;

impl Host for Fuzz {
    unsafe fn command(ai: c_int, to: c_int, _id: c_int, topic: c_int, data: *mut c_void) -> c_int {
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
    fn option(ai: c_int, key: &str) -> *const c_char {
        with(ai, |w| w.options.get(key).map(|v| v.as_ptr())).unwrap_or(std::ptr::null())
    }
    fn log(ai: c_int, text: &CStr) {
        let text = text.to_string_lossy().into_owned();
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
    fn writable_dir(ai: c_int) -> *const c_char {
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
    fn frame(ai: c_int) -> c_int {
        with(ai, |w| {
            let f = w.frame;
            w.int(f)
        })
    }
    fn team(ai: c_int) -> c_int {
        with(ai, |w| {
            let t = w.team;
            w.int(t)
        })
    }
    fn resource(ai: c_int, name: Option<&CStr>) -> c_int {
        let normal = match name {
            None => return -1,
            Some(name) => match name.to_bytes() {
                b"Metal" => METAL,
                b"Energy" => ENERGY,
                _ => -1,
            },
        };
        with(ai, |w| w.int(normal))
    }
    fn economy(ai: c_int, res: c_int, stat: Stat) -> f32 {
        let normal = match stat {
            Stat::Current => [300.0, 800.0],
            Stat::Income => [2.0, 30.0],
            Stat::Usage => [1.0, 10.0],
            Stat::Storage => [1000.0, 1000.0],
        };
        with(ai, |w| {
            let v = match res {
                METAL => normal[0],
                ENERGY => normal[1],
                _ => -1.0,
            };
            w.float(v)
        })
    }
    unsafe fn unit_defs(ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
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
    fn weapon_defs(ai: c_int) -> c_int {
        with(ai, |w| w.int(WEAPON_DEFS))
    }
    fn def_name(ai: c_int, def: c_int) -> *const c_char {
        with(ai, |w| {
            w.def_ok(def, "UnitDef_getName");
            Some(w.string(&format!("unit{def}")))
        })
        .unwrap_or(std::ptr::null())
    }
    fn def_number(ai: c_int, def: c_int, what: DefNumber) -> f32 {
        match (what, what.column()) {
            // Only energy is made: the making of anything else, like the extraction of anything
            // but metal, is answered without a look at the id.
            (DefNumber::Make(res), _) if res != ENERGY => with(ai, |w| w.float(0.0)),
            (_, Some(column)) => def_float(ai, def, column, what.call()),
            (_, None) => with(ai, |w| w.float(0.0)),
        }
    }
    fn def_flag(ai: c_int, def: c_int, flag: DefFlag) -> u8 {
        with(ai, |w| {
            let has = match flag {
                DefFlag::Builder => matches!(def, 1 | 2 | 5),
                DefFlag::CanMove => matches!(def, 1 | 2 | 6),
            };
            let normal = w.def_ok(def, flag.call()) && has;
            w.c_bool(normal)
        })
    }
    fn def_size(ai: c_int, def: c_int) -> c_int {
        with(ai, |w| {
            w.def_ok(def, "UnitDef_getXSize");
            w.int(if def == 5 { 6 } else { 2 })
        })
    }
    unsafe fn build_options(ai: c_int, def: c_int, ids: *mut c_int, max: c_int) -> c_int {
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
    fn category(ai: c_int, def: c_int) -> *const c_char {
        with(ai, |w| {
            w.def_ok(def, "UnitDef_getCategoryString");
            Some(w.string(if def == 1 { "ALL COMMANDER" } else { "ALL" }))
        })
        .unwrap_or(std::ptr::null())
    }
    unsafe fn custom_params(ai: c_int, def: c_int, keys: Strings, values: Strings) -> c_int {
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
    fn unit_max(ai: c_int) -> c_int {
        with(ai, |w| w.int(2000))
    }
    unsafe fn team_units(ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
        with(ai, |w| {
            let own: Vec<c_int> = w.own.keys().copied().collect();
            // SAFETY: `ids` is null or has room for `max` ids (the library's promise).
            unsafe { w.list(&own, ids, max) }
        })
    }
    unsafe fn enemy_units(ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
        with(ai, |w| {
            let mut enemies: Vec<c_int> = w.enemies.keys().copied().collect();
            if w.hostile() {
                enemies.extend([-1, c_int::MAX, 0]);
            }
            // SAFETY: `ids` is null or has room for `max` ids (the library's promise).
            unsafe { w.list(&enemies, ids, max) }
        })
    }
    fn unit_def(ai: c_int, unit: c_int) -> c_int {
        with(ai, |w| {
            let d = w.unit_of(unit).map_or(-1, |u| u.0);
            w.int(d)
        })
    }
    fn unit_pos(ai: c_int, unit: c_int) -> [f32; 3] {
        with(ai, |w| {
            let p = w.unit_of(unit).map_or([0.0; 3], |u| u.1);
            w.pos(p)
        })
    }
    fn unit_progress(ai: c_int, _unit: c_int) -> f32 {
        with(ai, |w| w.float(1.0))
    }
    fn unit_health(ai: c_int, _unit: c_int) -> f32 {
        with(ai, |w| w.float(500.0))
    }
    fn unit_team(ai: c_int, unit: c_int) -> c_int {
        with(ai, |w| {
            let t = w.unit_of(unit).map_or(-1, |u| u.2);
            w.int(t)
        })
    }
    fn game_name(ai: c_int) -> *const c_char {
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
    fn start_pos(ai: c_int) -> [f32; 3] {
        with(ai, |w| {
            let s = [300.0 + 1000.0 * w.team as f32, 10.0, 300.0];
            w.pos(s)
        })
    }
    fn map_size(ai: c_int) -> c_int {
        with(ai, |w| w.int(256))
    }
    unsafe fn resource_spots(ai: c_int, _res: c_int, out: *mut f32, max: c_int) -> c_int {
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
    fn build_site(ai: c_int, def: c_int, pos: Option<[f32; 3]>) -> [f32; 3] {
        let at = pos.unwrap_or([0.0; 3]);
        with(ai, |w| {
            w.def_ok(def, "Map_findClosestBuildSite");
            w.pos(at)
        })
    }
}

/// Per def, in the columns of [`DefNumber::column`]: metal, energy, build time, worker time,
/// health, speed, extracts, metal make (never read: see `def_number`), energy make.
fn def_numbers(def: c_int) -> [f32; 9] {
    match def {
        1 => [
            2500.0, 25000.0, 75000.0, 300.0, 3000.0, 37.0, 0.0, 0.0, 25.0,
        ],
        2 => [100.0, 1000.0, 3000.0, 90.0, 500.0, 40.0, 0.0, 0.0, 0.0],
        3 => [50.0, 500.0, 1800.0, 0.0, 280.0, 0.0, 0.002, 0.0, 0.0],
        4 => [150.0, 0.0, 2800.0, 0.0, 500.0, 0.0, 0.0, 0.0, 20.0],
        5 => [650.0, 1200.0, 6500.0, 100.0, 2900.0, 0.0, 0.0, 0.0, 0.0],
        6 => [50.0, 900.0, 1400.0, 0.0, 300.0, 80.0, 0.0, 0.0, 0.0],
        _ => [200.0, 2000.0, 4000.0, 0.0, 1200.0, 0.0, 0.0, 0.0, 0.0],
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

// The slots only the fuzzer fills. The C `bool` callbacks answer a byte (see `World::c_bool`) and
// go in their slots through `bool_slot`.
unsafe extern "C" fn def_upkeep(ai: c_int, _def: c_int, _res: c_int) -> f32 {
    with(ai, |w| w.float(0.0))
}
unsafe extern "C" fn def_storage(ai: c_int, _def: c_int, _res: c_int) -> f32 {
    with(ai, |w| w.float(0.0))
}
unsafe extern "C" fn def_can_fly(ai: c_int, def: c_int) -> u8 {
    with(ai, |w| {
        w.def_ok(def, "UnitDef_isAbleToFly");
        w.c_bool(false)
    })
}
unsafe extern "C" fn weapon_manual_fire(ai: c_int, wdef: c_int) -> u8 {
    with(ai, |w| w.c_bool(wdef == 2))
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

/// What a command callback may do besides answering: call back into the library.
#[derive(Default)]
enum Reenter {
    #[default]
    None,
    Event(c_int, c_int, Vec<u64>),
    Release(c_int),
    Init(c_int),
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
        UnitDef_getUpkeep: Some(def_upkeep),
        UnitDef_getStorage: Some(def_storage),
        UnitDef_isAbleToFly: bool_slot(def_can_fly),
        // No UnitDef_isNeedGeo: it is read as the other flags are, and a hostile "true" (a
        // geothermal plant on a map without vents) made the AI's site search cost ~50 times the
        // callbacks per event, slowing the whole run down as much.
        WeaponDef_isManualFire: bool_slot(weapon_manual_fire),
        UnitDef_getWeaponMounts: Some(def_mounts),
        UnitDef_WeaponMount_getWeaponDef: Some(mount_weapon),
        WeaponDef_getSalvoSize: Some(weapon_int),
        WeaponDef_getProjectilesPerShot: Some(weapon_int),
        WeaponDef_getName: Some(weapon_name),
        WeaponDef_getRange: Some(weapon_range),
        WeaponDef_getReload: Some(weapon_reload),
        WeaponDef_Damage_getTypes: Some(weapon_damage),
        ..callback_table::<Fuzz>()
    }
}

/// The tables handed to `init`: the full one, and one with callbacks missing (for id 0). They
/// live for the whole process, as the engine's do for an instance's life.
pub(crate) fn table_for(ai: c_int) -> *const SSkirmishAICallback {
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

//! `EngineGame`: the engine's callback table behind the safe [`Game`] interface.
//!
//! Rules kept here so that nothing above has to know them:
//! - every call passes our AI id first and happens inside an entry point the engine called, on
//!   the engine's thread (the AI is only ever run from those entry points);
//! - a unit def id is passed to the engine only if the engine listed it (ids start at 1; the
//!   engine dereferences whatever it is given), a weapon def id only if below the engine's count;
//! - a missing callback or a refused order is an error value, never a panic;
//! - every number the engine gives is made safe for the AI's arithmetic here: floats are finite
//!   and within generous bounds ([`num`]), frames within `0..=MAX_FRAME`, counts (weapon mounts,
//!   salvo sizes, footprints, map sizes, list lengths) capped.

use super::bindings::*;
use super::events::{clamp_float, clamp_frame};
use crate::game::{
    Feature, Game, GameError, MapInfo, Order, Pos, Resource, ResourceState, UnitDef, UnitDefId,
    UnitId, UnitInfo, WeaponDef,
};
use std::cell::OnceCell;
use std::ffi::{c_char, c_int, c_short, c_void, CStr, CString};
use std::path::PathBuf;

/// Elmos per map square: the engine gives map sizes in squares.
const SQUARE: f32 = 8.0;
/// Game frames per second.
const FRAMES_PER_SECOND: f32 = 30.0;
/// Elmos along one side of a metal-map square (two map squares).
const METAL_SQUARE: f32 = 2.0 * SQUARE;
/// Unit ids fetched at most per list query, if the engine does not say how many units exist.
const FALLBACK_MAX_UNITS: usize = 32_000;
/// Longest list we make room for, whatever count the engine announces (a garbled count must not
/// turn into a huge allocation).
const MAX_LIST: usize = 1 << 20;
/// Features read around a point at most (a forest holds thousands; wrecks are what we look for).
const MAX_FEATURES: usize = 2048;
/// Water depth limits at least this large mean "no limit" (the engine's default is 10^6).
const NO_DEPTH_LIMIT: f32 = 100_000.0;

/// The largest coordinate (in elmos) the AI is given: maps are at most 2^16 squares wide.
const MAX_COORD: f32 = 1.0e6;
/// The largest amount (cost, health, storage, rate...) the AI is given.
const MAX_AMOUNT: f32 = 1.0e9;
/// The most weapon mounts per unit type read.
const MAX_MOUNTS: c_int = 64;
/// The largest salvo size or projectiles per shot taken.
const MAX_SALVO: c_int = 1000;
/// The largest footprint side, in squares.
const MAX_FOOTPRINT: c_int = 256;
/// The largest map side, in squares.
const MAX_MAP_SQUARES: c_int = 1 << 16;

/// A float from the engine within `-MAX_AMOUNT..=MAX_AMOUNT` (or `0..` if `signed` is false);
/// NaN reads as 0.
fn num(value: f32, signed: bool) -> f32 {
    clamp_float(value, if signed { -MAX_AMOUNT } else { 0.0 }, MAX_AMOUNT)
}

/// A position from the engine with finite coordinates within `MAX_COORD`.
fn safe_pos(x: f32, y: f32, z: f32) -> Pos {
    let c = |v| clamp_float(v, -MAX_COORD, MAX_COORD);
    Pos::new(c(x), c(y), c(z))
}

/// Room for a list of `count` entries the engine announced.
fn room(count: c_int) -> usize {
    usize::try_from(count).unwrap_or(0).min(MAX_LIST)
}

/// One AI instance's handle on the engine: its id and the callback table the engine gave it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Callback {
    id: c_int,
    table: *const SSkirmishAICallback,
}

// SAFETY: the table is the engine's, valid from `init` until `release` of this id. We call through
// it only from inside entry points the engine called, on the thread that called them, while it
// waits for us. The engine uses more than one thread over a game (instances are created on its
// loading thread, events come from its main thread) but never two at once, so the handle may move.
unsafe impl Send for Callback {}
// SAFETY: as for Send: the engine never calls into one instance from two threads at once, so a
// shared handle is never used concurrently.
unsafe impl Sync for Callback {}

impl Callback {
    /// `table` must be the non-null table the engine passed to `init` for `id`.
    pub(crate) fn new(id: c_int, table: *const SSkirmishAICallback) -> Option<Callback> {
        (!table.is_null()).then_some(Callback { id, table })
    }

    pub(crate) fn id(&self) -> c_int {
        self.id
    }

    pub(crate) fn table(&self) -> &SSkirmishAICallback {
        // SAFETY: non-null (checked in `new`) and alive until this instance's `release`, after
        // which no Callback of it is used any more (its slot is gone).
        unsafe { &*self.table }
    }

    /// Write one line per text line into the engine's log, whatever the log level.
    pub(crate) fn log(&self, text: &str) {
        let Some(log) = self.table().Log_log else {
            eprintln!("{}: {text}", crate::SHORT_NAME);
            return;
        };
        for line in text.lines() {
            let line = c_text(line);
            // SAFETY: a valid C string, our id; see `Callback`.
            unsafe { log(self.id, line.as_ptr()) };
        }
    }
}

/// A C string of `text`, NUL bytes replaced (the engine would cut the text at them).
fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', "?")).expect("no NUL bytes left")
}

/// Copy a string the engine returned; a null pointer reads as "".
///
/// # Safety
/// `p` must be null or point to a NUL-terminated string that lives for the duration of the call.
unsafe fn rust_string(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: non-null, and the caller guarantees a NUL-terminated string alive for the call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

fn missing(name: &str) -> GameError {
    GameError::CallFailed(format!("the engine's callback table has no {name}"))
}

/// The return types of callbacks read as they are: every bit pattern is a valid value. A C `bool`
/// is not one of them (a Rust `bool` other than 0 or 1 is undefined behaviour, and nothing makes
/// a host's byte 0 or 1): those callbacks are read as a byte through [`EngineGame::flag`].
trait AnyBits: Default {}
impl AnyBits for () {}
impl AnyBits for c_int {}
impl AnyBits for f32 {}
impl AnyBits for *const c_char {}

/// `value`, if its type has no invalid values (a compile-time check on what [`call!`] reads).
fn any_bits<T: AnyBits>(value: T) -> T {
    value
}

/// Call a callback of the table: `call!(cb, Name(args...))` gives `Result<R, GameError>`.
macro_rules! call {
    ($cb:expr, $name:ident ( $($arg:expr),* )) => {
        match $cb.table().$name {
            // SAFETY: see `Callback`; arguments are checked by the callers (valid ids, live
            // buffers of the stated sizes). The return type has no invalid values (`any_bits`).
            Some(f) => Ok(any_bits(unsafe { f($cb.id() $(, $arg)*) })),
            None => Err(missing(stringify!($name))),
        }
    };
}

/// The four fields every unit order starts with: no group, no option keys, no time-out.
macro_rules! unit_order {
    ($ty:ident { unit: $unit:expr $(, $field:ident: $value:expr)* $(,)? }) => {
        $ty { unitId: $unit, groupId: -1, options: 0, timeOut: c_int::MAX $(, $field: $value)* }
    };
}

type ById<T> = Option<unsafe extern "C" fn(c_int, c_int) -> T>;
/// A callback by id returning C `bool`, as the bindings declare it.
type FlagFn = unsafe extern "C" fn(c_int, c_int) -> bool;
/// The same callback as it is called: returning the byte C's `bool` is returned in.
type FlagByteFn = unsafe extern "C" fn(c_int, c_int) -> u8;
type ByIdRes<T> = Option<unsafe extern "C" fn(c_int, c_int, c_int) -> T>;
type IdList = Option<unsafe extern "C" fn(c_int, *mut c_int, c_int) -> c_int>;

/// The engine as the AI sees it (see the module notes).
pub(crate) struct EngineGame {
    cb: Callback,
    team: i32,
    metal: Option<c_int>,
    energy: Option<c_int>,
    /// The unit def ids the engine listed, sorted: the only ones we ever pass back.
    def_ids: Vec<c_int>,
    weapon_defs: c_int,
    /// The game's category flag of aircraft (0 if it has none).
    vtol_flag: c_int,
    max_units: usize,
    defs: OnceCell<Vec<UnitDef>>,
    spot_yields: OnceCell<Vec<f32>>,
    /// Whether this AI's cheats were turned on (only ever for [`Game::spawn_unit`]).
    cheats_on: bool,
}

impl EngineGame {
    /// Read what stays fixed for the game: our team, the resource ids, the valid unit def ids.
    pub(crate) fn new(cb: Callback) -> Result<EngineGame, GameError> {
        let team = call!(cb, Game_getMyTeam())?;
        let resource = |name: &str| -> Option<c_int> {
            let name = c_text(name);
            call!(cb, getResourceByName(name.as_ptr()))
                .ok()
                .filter(|&id| id >= 0)
        };
        let (metal, energy) = (resource("Metal"), resource("Energy"));
        let mut game = EngineGame {
            cb,
            team,
            metal,
            energy,
            def_ids: Vec::new(),
            weapon_defs: call!(cb, getWeaponDefs()).unwrap_or(0).max(0),
            vtol_flag: {
                let name = c_text("VTOL");
                call!(cb, Game_getCategoryFlag(name.as_ptr())).unwrap_or(0)
            },
            max_units: call!(cb, Unit_getMax())
                .ok()
                .and_then(|n| usize::try_from(n).ok())
                .filter(|&n| n > 0)
                .unwrap_or(FALLBACK_MAX_UNITS),
            defs: OnceCell::new(),
            spot_yields: OnceCell::new(),
            cheats_on: false,
        };
        let count = call!(cb, getUnitDefs(std::ptr::null_mut(), 0))?;
        let mut ids = game.fetch_ids(cb.table().getUnitDefs, room(count));
        ids.retain(|&id| id >= 1);
        ids.sort_unstable();
        ids.dedup();
        game.def_ids = ids;
        Ok(game)
    }

    fn def_ok(&self, def: c_int) -> bool {
        self.def_ids.binary_search(&def).is_ok()
    }

    /// Turns this AI's cheats on (once): what [`Game::spawn_unit`] needs.
    fn enable_cheats(&mut self) -> Result<(), GameError> {
        if self.cheats_on {
            return Ok(());
        }
        let Some(f) = self.cb.table().Cheats_setEnabled else {
            return Err(missing("Cheats_setEnabled"));
        };
        type SetFn = unsafe extern "C" fn(c_int, bool) -> bool;
        type SetByteFn = unsafe extern "C" fn(c_int, bool) -> u8;
        // SAFETY: only the declared return type changes, from `bool` to `u8`, as in `flag`.
        let f = unsafe { std::mem::transmute::<SetFn, SetByteFn>(f) };
        // SAFETY: see `Callback`; the argument is a plain flag.
        let on = unsafe { f(self.cb.id, true) } != 0;
        if !on {
            return Err(GameError::CallFailed(
                "the engine would not turn this AI's cheats on".to_string(),
            ));
        }
        log::info!("cheats on: this game places units for a scenario");
        self.cheats_on = true;
        Ok(())
    }

    fn weapon_ok(&self, wdef: c_int) -> bool {
        (0..self.weapon_defs).contains(&wdef)
    }

    /// A value of one object (unit def, unit, weapon def...), or the default if the call is missing.
    fn by_id<T: AnyBits>(&self, f: ById<T>, id: c_int) -> T {
        match f {
            // SAFETY: see `Callback`; the callers check `id`.
            Some(f) => unsafe { f(self.cb.id, id) },
            None => T::default(),
        }
    }

    fn by_id_res<T: AnyBits>(&self, f: ByIdRes<T>, id: c_int, res: Option<c_int>) -> T {
        match (f, res) {
            // SAFETY: as `by_id`; `res` is a resource id the engine gave us.
            (Some(f), Some(res)) => unsafe { f(self.cb.id, id, res) },
            _ => T::default(),
        }
    }

    /// A C `bool` of one object: any non-zero byte is true; false if the call is missing.
    fn flag(&self, f: ById<bool>, id: c_int) -> bool {
        let Some(f) = f else { return false };
        // SAFETY: only the declared return type changes, from `bool` to `u8`. C's `_Bool` and
        // `unsigned char` have the same size and are returned alike on every target the engine
        // runs on (the low byte of the integer return register: x86 `al`, x86-64 `al`, AArch64
        // `w0`), so the call reads the very byte a Rust `bool` would; a `u8` has no invalid
        // values, so whatever byte the host left there is a defined value.
        let f = unsafe { std::mem::transmute::<FlagFn, FlagByteFn>(f) };
        // SAFETY: as `by_id`; the callers check `id`.
        unsafe { f(self.cb.id, id) != 0 }
    }

    fn str_by_id(&self, f: ById<*const c_char>, id: c_int) -> String {
        match f {
            // SAFETY: as `by_id`; the engine returns null or a string it keeps alive.
            Some(f) => unsafe { rust_string(f(self.cb.id, id)) },
            None => String::new(),
        }
    }

    /// Fill a list of ids through a `(ids, max) -> count` call with room for `capacity` entries.
    fn fetch_ids(&self, f: IdList, capacity: usize) -> Vec<c_int> {
        let Some(f) = f else { return Vec::new() };
        let capacity = capacity.min(MAX_LIST);
        let mut ids = vec![0; capacity];
        let max = c_int::try_from(capacity).unwrap_or(c_int::MAX);
        // SAFETY: `ids` has room for `max` entries and outlives the call.
        let n = unsafe { f(self.cb.id, ids.as_mut_ptr(), max) };
        ids.truncate(usize::try_from(n).unwrap_or(0).min(capacity));
        ids
    }

    fn pos_of(&self, f: Option<unsafe extern "C" fn(c_int, c_int, *mut f32)>, id: c_int) -> Pos {
        let mut out = [0.0f32; 3];
        if let Some(f) = f {
            // SAFETY: `out` holds the three floats the engine writes.
            unsafe { f(self.cb.id, id, out.as_mut_ptr()) };
        }
        safe_pos(out[0], out[1], out[2])
    }

    fn read_unit_def(&self, def: c_int) -> UnitDef {
        let t = self.cb.table();
        let (metal, energy) = (self.metal, self.energy);
        let mut build_options = self.build_options(def);
        build_options.sort();
        build_options.dedup();
        let category = self.str_by_id(t.UnitDef_getCategoryString, def);
        let params = self.custom_params(def);
        // The move data getters dereference the def's move type unchecked: only ask a def that
        // has one.
        let moves = self.flag(t.UnitDef_isMoveDataAvailable, def);
        let move_data = |getter| {
            if moves {
                num(self.by_id::<f32>(getter, def), false)
            } else {
                0.0
            }
        };
        let name = self.str_by_id(t.UnitDef_getName, def);
        let conversion = self.energy_conversion(&name);
        let flag = |key: &str| {
            params.iter().any(|(k, v)| {
                k.eq_ignore_ascii_case(key) && !matches!(v.trim(), "" | "0" | "false")
            })
        };
        UnitDef {
            id: UnitDefId(def),
            name,
            human_name: self.str_by_id(t.UnitDef_getHumanName, def),
            metal_cost: num(self.by_id_res(t.UnitDef_getCost, def, metal), false),
            energy_cost: num(self.by_id_res(t.UnitDef_getCost, def, energy), false),
            build_time: num(self.by_id(t.UnitDef_getBuildTime, def), false),
            worker_time: num(self.by_id(t.UnitDef_getBuildSpeed, def), false),
            max_health: num(self.by_id(t.UnitDef_getHealth, def), false),
            speed: num(self.by_id(t.UnitDef_getSpeed, def), false),
            extracts_metal: num(
                self.by_id_res(t.UnitDef_getExtractsResource, def, metal),
                false,
            ),
            metal_make: num(self.by_id_res(t.UnitDef_getResourceMake, def, metal), true),
            energy_make: num(self.by_id_res(t.UnitDef_getResourceMake, def, energy), true),
            metal_upkeep: num(self.by_id_res(t.UnitDef_getUpkeep, def, metal), true),
            energy_upkeep: num(self.by_id_res(t.UnitDef_getUpkeep, def, energy), true),
            metal_storage: num(self.by_id_res(t.UnitDef_getStorage, def, metal), false),
            energy_storage: num(self.by_id_res(t.UnitDef_getStorage, def, energy), false),
            is_builder: self.flag(t.UnitDef_isBuilder, def),
            can_move: self.flag(t.UnitDef_isAbleToMove, def),
            // The engine has no commander flag; games mark commanders by a custom parameter
            // or (TA-like games) by the COMMANDER category.
            is_commander: flag("iscommander")
                || flag("commander")
                || category
                    .split_whitespace()
                    .any(|c| c.eq_ignore_ascii_case("COMMANDER")),
            build_options,
            weapons: self.weapons(def),
            footprint: (
                self.by_id::<c_int>(t.UnitDef_getXSize, def)
                    .clamp(0, MAX_FOOTPRINT),
                self.by_id::<c_int>(t.UnitDef_getZSize, def)
                    .clamp(0, MAX_FOOTPRINT),
            ),
            min_water_depth: self.by_id(t.UnitDef_getMinWaterDepth, def),
            // The engine's "no limit" is a huge number.
            max_water_depth: Some(self.by_id::<f32>(t.UnitDef_getMaxWaterDepth, def))
                .filter(|&d| d < NO_DEPTH_LIMIT),
            can_fly: self.flag(t.UnitDef_isAbleToFly, def),
            wind_generator: self.by_id_res(t.UnitDef_getWindResourceGenerator, def, energy),
            tidal_generator: self.by_id_res(t.UnitDef_getTidalResourceGenerator, def, energy),
            needs_geo: self.flag(t.UnitDef_isNeedGeo, def),
            converts_energy: conversion.0,
            conversion_ratio: conversion.1,
            floats: self.flag(t.UnitDef_isFloater, def),
            can_hover: self.flag(t.UnitDef_isAbleToHover, def),
            build_distance: num(self.by_id(t.UnitDef_getBuildDistance, def), false),
            los_radius: num(self.by_id(t.UnitDef_getLosRadius, def), false),
            // The engine counts turns in 65536ths of a circle per frame and speeds per frame.
            turn_rate: num(self.by_id::<f32>(t.UnitDef_getTurnRate, def), false)
                * std::f32::consts::TAU
                / 65536.0
                * FRAMES_PER_SECOND,
            acceleration: num(self.by_id::<f32>(t.UnitDef_getMaxAcceleration, def), false)
                * FRAMES_PER_SECOND
                * FRAMES_PER_SECOND,
            brake_rate: num(self.by_id::<f32>(t.UnitDef_getMaxDeceleration, def), false)
                * FRAMES_PER_SECOND
                * FRAMES_PER_SECOND,
            slope_mod: move_data(t.UnitDef_MoveData_getSlopeMod),
            max_slope: move_data(t.UnitDef_MoveData_getMaxSlope),
        }
    }

    /// An energy converter's capacity (energy per second) and ratio (metal per energy), as games
    /// whose rules run the converters publish them: the game rules parameters
    /// `<name>_mm_capacity` and `<name>_mm_ratio`. (0, 0) where the game says nothing.
    fn energy_conversion(&self, name: &str) -> (f32, f32) {
        let Some(f) = self.cb.table().Game_getRulesParamFloat else {
            return (0.0, 0.0);
        };
        let read = |suffix: &str| {
            let key = c_text(&format!("{name}{suffix}"));
            // SAFETY: `key` is a NUL-terminated string that outlives the call; the engine only
            // reads it.
            let v = unsafe { f(self.cb.id, key.as_ptr(), 0.0) };
            num(v, false)
        };
        let capacity = read("_mm_capacity");
        let ratio = read("_mm_ratio");
        if capacity > 0.0 && ratio > 0.0 && ratio <= 1.0 {
            (capacity, ratio)
        } else {
            (0.0, 0.0)
        }
    }

    fn build_options(&self, def: c_int) -> Vec<UnitDefId> {
        let Some(f) = self.cb.table().UnitDef_getBuildOptions else {
            return Vec::new();
        };
        // SAFETY: a null buffer asks for the count only.
        let count = unsafe { f(self.cb.id, def, std::ptr::null_mut(), 0) };
        let capacity = room(count);
        let mut ids = vec![0; capacity];
        // SAFETY: `ids` has room for `capacity` entries (at most MAX_LIST, so it fits a c_int).
        let n = unsafe { f(self.cb.id, def, ids.as_mut_ptr(), capacity as c_int) };
        ids.truncate(usize::try_from(n).unwrap_or(0).min(capacity));
        ids.into_iter()
            .filter(|&id| self.def_ok(id))
            .map(UnitDefId)
            .collect()
    }

    fn custom_params(&self, def: c_int) -> Vec<(String, String)> {
        let Some(f) = self.cb.table().UnitDef_getCustomParams else {
            return Vec::new();
        };
        // SAFETY: null buffers ask for the count only.
        let count = unsafe { f(self.cb.id, def, std::ptr::null_mut(), std::ptr::null_mut()) };
        let n = room(count);
        // This call has no size limit: the engine writes all `count` entries.
        if n == 0 || usize::try_from(count) != Ok(n) {
            return Vec::new();
        }
        let mut keys = vec![std::ptr::null::<c_char>(); n];
        let mut values = vec![std::ptr::null::<c_char>(); n];
        // SAFETY: both arrays have room for the `count` entries the engine just announced.
        unsafe { f(self.cb.id, def, keys.as_mut_ptr(), values.as_mut_ptr()) };
        keys.iter()
            .zip(&values)
            // SAFETY: the engine filled the entries with its own strings (or left them null).
            .map(|(&k, &v)| unsafe { (rust_string(k), rust_string(v)) })
            .collect()
    }

    fn weapons(&self, def: c_int) -> Vec<WeaponDef> {
        let t = self.cb.table();
        let mounts: c_int = self.by_id(t.UnitDef_getWeaponMounts, def);
        let mut weapons = Vec::new();
        for mount in 0..mounts.clamp(0, MAX_MOUNTS) {
            let Ok(wdef) = call!(self.cb, UnitDef_WeaponMount_getWeaponDef(def, mount)) else {
                break;
            };
            if !self.weapon_ok(wdef) {
                log::warn!("unit def {def} mounts an unknown weapon def {wdef}; skipped");
                continue;
            }
            let salvo = self
                .by_id::<c_int>(t.WeaponDef_getSalvoSize, wdef)
                .clamp(1, MAX_SALVO) as f32;
            let projectiles = self
                .by_id::<c_int>(t.WeaponDef_getProjectilesPerShot, wdef)
                .clamp(1, MAX_SALVO) as f32;
            // A weapon whose only targets are aircraft (TA-like games: category VTOL).
            let only = call!(
                self.cb,
                UnitDef_WeaponMount_getOnlyTargetCategory(def, mount)
            )
            .unwrap_or(-1);
            let air_only = self.vtol_flag != 0 && only != 0 && only & !self.vtol_flag == 0;
            // the engine keeps both as sines of the error angle
            let error = |f| clamp_float(self.by_id(f, wdef), 0.0, 1.0);
            let (aim, spray) = (
                error(t.WeaponDef_getAccuracy),
                error(t.WeaponDef_getSprayAngle),
            );
            weapons.push(WeaponDef {
                name: self.str_by_id(t.WeaponDef_getName, wdef),
                range: clamp_float(self.by_id(t.WeaponDef_getRange, wdef), 0.0, MAX_COORD),
                damage: num(self.default_damage(wdef) * salvo * projectiles, false),
                reload_time: num(self.by_id(t.WeaponDef_getReload, wdef), false),
                manual_fire: self.flag(t.WeaponDef_isManualFire, wdef),
                air_only,
                interceptor: self.by_id::<c_int>(t.WeaponDef_getInterceptor, wdef) != 0,
                paralyzer: self.flag(t.WeaponDef_isParalyzer, wdef),
                // The engine keeps the stockpile time in frames.
                stockpile_time: if self.flag(t.WeaponDef_isStockpileable, wdef) {
                    num(self.by_id(t.WeaponDef_getStockpileTime, wdef), false) / FRAMES_PER_SECOND
                } else {
                    0.0
                },
                inaccuracy: aim.hypot(spray).min(1.0),
            });
        }
        weapons
    }

    /// Damage of one projectile against the default armour type (index 0).
    fn default_damage(&self, wdef: c_int) -> f32 {
        let Some(f) = self.cb.table().WeaponDef_Damage_getTypes else {
            return 0.0;
        };
        // SAFETY: a null buffer asks for the count only.
        let count = unsafe { f(self.cb.id, wdef, std::ptr::null_mut(), 0) };
        if count <= 0 {
            return 0.0;
        }
        let mut types = vec![0.0f32; room(count)];
        // SAFETY: `types` has room for the `types.len()` floats we allow.
        unsafe { f(self.cb.id, wdef, types.as_mut_ptr(), types.len() as c_int) };
        types[0]
    }

    fn unit_info(&self, unit: UnitId) -> Option<UnitInfo> {
        if unit < 0 {
            return None;
        }
        let t = self.cb.table();
        let def: c_int = self.by_id(t.Unit_getDef, unit);
        let def = (def > 0 && self.def_ok(def)).then_some(UnitDefId(def));
        let pos = self.pos_of(t.Unit_getPos, unit);
        if def.is_none() && pos == Pos::default() {
            return None; // neither seen nor on radar
        }
        let team: c_int = self.by_id(t.Unit_getTeam, unit);
        // The engine answers (0,0,0) for enemies whose position it does not reveal (outside LOS
        // and radar); without the position call there is none either. Such enemies are unknown.
        if team != self.team && (t.Unit_getPos.is_none() || pos == Pos::default()) {
            return None;
        }
        let progress = clamp_float(self.by_id(t.Unit_getBuildProgress, unit), -1.0, 1.0);
        Some(UnitInfo {
            id: unit,
            def,
            pos,
            health: num(self.by_id(t.Unit_getHealth, unit), false),
            max_health: num(self.by_id(t.Unit_getMaxHealth, unit), false),
            // The engine answers -1 for units it does not let us inspect (radar blips).
            build_progress: if progress < 0.0 {
                1.0
            } else {
                progress.min(1.0)
            },
            team,
        })
    }

    /// Where the map's geothermal vents are (features whose def is geothermal).
    fn geo_vents(&self) -> Vec<Pos> {
        let t = self.cb.table();
        let count = call!(self.cb, getFeatures(std::ptr::null_mut(), 0)).unwrap_or(0);
        self.fetch_ids(t.getFeatures, room(count))
            .into_iter()
            .filter(|&f| {
                let fdef: c_int = self.by_id(t.Feature_getDef, f);
                fdef >= 0 && self.flag(t.FeatureDef_isGeoThermal, fdef)
            })
            .map(|f| self.pos_of(t.Feature_getPosition, f))
            .collect()
    }

    /// What an extractor of depth 1 makes on each spot (see [`MapInfo::spot_yields`]), from the
    /// raw metal map; empty if the engine does not give it.
    fn read_spot_yields(&self, spots: &[Pos], columns: usize, rows: usize) -> Vec<f32> {
        let (Some(raw), Some(metal)) = (self.cb.table().Map_getResourceMapRaw, self.metal) else {
            return Vec::new();
        };
        let radius = num(
            call!(self.cb, Map_getExtractorRadius(metal)).unwrap_or(0.0),
            false,
        );
        let scale = num(
            call!(self.cb, Map_getMaxResource(metal)).unwrap_or(0.0),
            false,
        );
        let cells = columns * rows;
        if cells == 0 || cells > MAX_LIST || radius <= 0.0 {
            return Vec::new();
        }
        let mut map = vec![0 as c_short; cells];
        // SAFETY: `map` has room for `cells` shorts, the count passed.
        let got = unsafe { raw(self.cb.id, metal, map.as_mut_ptr(), cells as c_int) };
        if usize::try_from(got).ok() != Some(cells) {
            return Vec::new();
        }
        spots
            .iter()
            .map(|s| {
                let span = |centre: f32, n: usize| {
                    let lo = ((centre - radius) / METAL_SQUARE).floor().max(0.0) as usize;
                    let hi = (((centre + radius) / METAL_SQUARE) as usize).min(n - 1);
                    lo..=hi
                };
                let mut sum = 0.0;
                for z in span(s.z, rows) {
                    for x in span(s.x, columns) {
                        let (cx, cz) = (
                            (x as f32 + 0.5) * METAL_SQUARE,
                            (z as f32 + 0.5) * METAL_SQUARE,
                        );
                        if (cx - s.x).powi(2) + (cz - s.z).powi(2) < radius * radius {
                            sum += f32::from(map[z * columns + x].max(0)) * scale;
                        }
                    }
                }
                sum
            })
            .collect()
    }

    fn resource(&self, resource: Resource) -> Option<c_int> {
        match resource {
            Resource::Metal => self.metal,
            Resource::Energy => self.energy,
        }
    }
}

impl Game for EngineGame {
    fn frame(&self) -> i32 {
        clamp_frame(call!(self.cb, Game_getCurrentFrame()).unwrap_or(0))
    }

    fn team(&self) -> i32 {
        self.team
    }

    fn game_name(&self) -> String {
        match call!(self.cb, Mod_getHumanName()) {
            // SAFETY: the engine returns null or a string it keeps alive.
            Ok(p) => unsafe { rust_string(p) },
            Err(_) => String::new(),
        }
    }

    fn game_version(&self) -> String {
        match call!(self.cb, Mod_getVersion()) {
            // SAFETY: the engine returns null or a string it keeps alive.
            Ok(p) => unsafe { rust_string(p) },
            Err(_) => String::new(),
        }
    }

    fn map_name(&self) -> String {
        match call!(self.cb, Map_getName()) {
            // SAFETY: the engine returns null or a string it keeps alive.
            Ok(p) => unsafe { rust_string(p) },
            Err(_) => String::new(),
        }
    }

    fn economy(&self, resource: Resource) -> Result<ResourceState, GameError> {
        let res = self.resource(resource).ok_or_else(|| {
            GameError::CallFailed(format!("the game has no resource {resource:?}"))
        })?;
        Ok(ResourceState {
            current: num(call!(self.cb, Economy_getCurrent(res))?, false),
            income: num(call!(self.cb, Economy_getIncome(res))?, false),
            usage: num(call!(self.cb, Economy_getUsage(res))?, false),
            storage: num(call!(self.cb, Economy_getStorage(res))?, false),
        })
    }

    fn unit_defs(&self) -> Vec<UnitDef> {
        self.defs
            .get_or_init(|| {
                self.def_ids
                    .iter()
                    .map(|&def| self.read_unit_def(def))
                    .collect()
            })
            .clone()
    }

    fn map(&self) -> MapInfo {
        let t = self.cb.table();
        let mut metal_spots = Vec::new();
        if let (Some(f), Some(metal)) = (t.Map_getResourceMapSpotsPositions, self.metal) {
            // SAFETY: a null buffer asks for the count (of floats, 3 per spot).
            let floats = unsafe { f(self.cb.id, metal, std::ptr::null_mut(), 0) };
            let n = room(floats);
            let mut buffer = vec![0.0f32; n];
            // SAFETY: `buffer` has room for `n` floats (at most MAX_LIST).
            let got = unsafe { f(self.cb.id, metal, buffer.as_mut_ptr(), n as c_int) };
            buffer.truncate(usize::try_from(got).unwrap_or(0).min(n));
            metal_spots = buffer
                .chunks_exact(3)
                .map(|s| safe_pos(s[0], s[1], s[2]))
                .collect();
        }
        let mut start = [0.0f32; 3];
        // SAFETY: `start` holds the three floats the engine writes.
        let _ = call!(self.cb, Map_getStartPos(start.as_mut_ptr()));
        let side = |n: Result<c_int, GameError>| n.unwrap_or(0).clamp(0, MAX_MAP_SQUARES) as f32;
        let (columns, rows) = (
            side(call!(self.cb, Map_getWidth())),
            side(call!(self.cb, Map_getHeight())),
        );
        let spot_yields = self
            .spot_yields
            .get_or_init(|| {
                let per_square = (columns / 2.0) as usize;
                self.read_spot_yields(&metal_spots, per_square, (rows / 2.0) as usize)
            })
            .clone();
        MapInfo {
            width: columns * SQUARE,
            height: rows * SQUARE,
            spot_yields,
            metal_spots,
            start_pos: safe_pos(start[0], start[1], start[2]),
            min_wind: num(call!(self.cb, Map_getMinWind()).unwrap_or(0.0), false),
            max_wind: num(call!(self.cb, Map_getMaxWind()).unwrap_or(0.0), false),
            tidal_strength: num(call!(self.cb, Map_getTidalStrength()).unwrap_or(0.0), false),
            geo_vents: self.geo_vents(),
        }
    }

    fn current_wind(&self) -> Option<f32> {
        let wind = call!(self.cb, Map_getCurWind()).ok()?;
        wind.is_finite().then_some(wind)
    }

    fn elevation(&self, pos: Pos) -> Option<f32> {
        let h = call!(self.cb, Map_getElevationAt(pos.x, pos.z)).ok()?;
        h.is_finite().then_some(h)
    }

    fn own_units(&self) -> Vec<UnitInfo> {
        let ids = self.fetch_ids(self.cb.table().getTeamUnits, self.max_units);
        ids.into_iter()
            .filter_map(|id| self.unit_info(id))
            .collect()
    }

    fn enemy_units(&self) -> Vec<UnitInfo> {
        let ids = self.fetch_ids(self.cb.table().getEnemyUnitsInRadarAndLos, self.max_units);
        ids.into_iter()
            .filter_map(|id| self.unit_info(id))
            .collect()
    }

    fn unit(&self, id: UnitId) -> Option<UnitInfo> {
        self.unit_info(id)
    }

    fn metal_features(&self, centre: Pos, radius: f32) -> Vec<Feature> {
        let t = self.cb.table();
        let (Some(list), Some(metal)) = (t.getFeaturesIn, self.metal) else {
            return Vec::new();
        };
        let mut at = [centre.x, centre.y, centre.z];
        let mut ids = vec![0 as c_int; MAX_FEATURES];
        // SAFETY: `at` holds the three floats of a position and `ids` has room for the count
        // passed; both outlive the call.
        let n = unsafe {
            list(
                self.cb.id,
                at.as_mut_ptr(),
                num(radius, false),
                ids.as_mut_ptr(),
                MAX_FEATURES as c_int,
            )
        };
        ids.truncate(usize::try_from(n).unwrap_or(0).min(MAX_FEATURES));
        ids.into_iter()
            .filter_map(|id| {
                let def: c_int = self.by_id(t.Feature_getDef, id);
                if def < 0 || !self.flag(t.FeatureDef_isReclaimable, def) {
                    return None;
                }
                let full = self.by_id_res(t.FeatureDef_getContainedResource, def, Some(metal));
                let left = clamp_float(self.by_id(t.Feature_getReclaimLeft, id), 0.0, 1.0);
                let metal = num(full, false) * left;
                (metal > 0.0).then(|| Feature {
                    pos: self.pos_of(t.Feature_getPosition, id),
                    metal,
                })
            })
            .collect()
    }

    fn find_build_site(&self, def: UnitDefId, near: Pos, radius: f32) -> Option<Pos> {
        if !self.def_ok(def.0) {
            log::warn!("find_build_site: {}", GameError::UnknownUnitDef(def));
            return None;
        }
        let mut at = [near.x, near.y, near.z];
        let mut out = [-1.0f32, 0.0, 0.0];
        let facing = 0;
        let min_distance = 0;
        let found = call!(
            self.cb,
            Map_findClosestBuildSite(
                def.0,
                at.as_mut_ptr(),
                radius,
                min_distance,
                facing,
                out.as_mut_ptr()
            )
        );
        if let Err(e) = found {
            log::warn!("find_build_site: {e}");
            return None;
        }
        // The engine answers x = -1 when there is no site.
        (out[0] >= 0.0).then(|| safe_pos(out[0], out[1], out[2]))
    }

    fn order(&mut self, unit: UnitId, order: Order) -> Result<(), GameError> {
        let result = self.give(unit, order);
        match &result {
            // Our own mistake: say so louder than a refusal by the engine.
            Err(e @ GameError::UnknownUnitDef(_)) => log::warn!("order for unit {unit}: {e}"),
            Err(e) => log::debug!("order for unit {unit}: {e}"),
            Ok(()) => {}
        }
        result
    }

    fn spawn_unit(&mut self, def: UnitDefId, at: Pos) -> Result<UnitId, GameError> {
        if !self.def_ok(def.0) {
            return Err(GameError::UnknownUnitDef(def));
        }
        self.enable_cheats()?;
        let mut pos = [at.x, at.y, at.z];
        let mut c = SGiveMeNewUnitCheatCommand {
            unitDefId: def.0,
            pos_posF3: pos.as_mut_ptr(),
            ret_newUnitId: -1,
        };
        let data = (&mut c as *mut SGiveMeNewUnitCheatCommand).cast::<c_void>();
        let topic = COMMAND_CHEATS_GIVE_ME_NEW_UNIT as c_int;
        let answer = call!(
            self.cb,
            Engine_handleCommand(COMMAND_TO_ID_ENGINE, -1, topic, data)
        )?;
        // -1: cheats are off; -2: the engine would not (more than one player: only passive
        // cheats), or could not place it there.
        if answer < 0 || c.ret_newUnitId <= 0 {
            return Err(GameError::OrderRefused(format!(
                "placing a unit of def {} at ({:.0}, {:.0}): engine answered {answer}",
                def.0, at.x, at.z
            )));
        }
        Ok(c.ret_newUnitId)
    }

    fn say(&mut self, text: &str) {
        let text_c = c_text(text);
        let mut c = SSendTextMessageCommand {
            text: text_c.as_ptr(),
            zone: 0,
        };
        let data = (&mut c as *mut SSendTextMessageCommand).cast::<c_void>();
        let topic = COMMAND_SEND_TEXT_MESSAGE as c_int;
        match call!(
            self.cb,
            Engine_handleCommand(COMMAND_TO_ID_ENGINE, -1, topic, data)
        ) {
            Ok(answer) if answer >= 0 => {}
            Ok(answer) => log::warn!("the engine refused a text message ({answer})"),
            Err(e) => log::warn!("say: {e}"),
        }
    }

    fn data_dir(&self) -> Option<PathBuf> {
        let p = call!(self.cb, DataDirs_getWriteableDir()).ok()?;
        // SAFETY: the engine returns null or a path string it keeps for the game.
        let dir = unsafe { rust_string(p) };
        (!dir.is_empty()).then(|| PathBuf::from(dir))
    }

    fn install_dir(&self) -> Option<PathBuf> {
        let p = call!(self.cb, DataDirs_getConfigDir()).ok()?;
        // SAFETY: the engine returns null or a path string it keeps for the game.
        let dir = unsafe { rust_string(p) };
        (!dir.is_empty()).then(|| PathBuf::from(dir))
    }

    fn option(&self, key: &str) -> Option<String> {
        let key = c_text(key);
        let p = call!(self.cb, SkirmishAI_OptionValues_getValueByKey(key.as_ptr())).ok()?;
        // SAFETY: the engine returns null (no such option) or a string it keeps alive.
        (!p.is_null()).then(|| unsafe { rust_string(p) })
    }
}

mod orders;

#[cfg(test)]
mod tests;

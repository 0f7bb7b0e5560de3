//! The callback table a stand-in engine hands the library's `init`: an `extern "C"` function for
//! each slot the library reads, forwarding to the answers of a [`Host`]. The fake-engine tests and
//! the boundary fuzzer answer differently (a small honest world, a lying one) but fill the same
//! slots, so the table and the C-side plumbing (null pointers, out-parameters, `bool` returns) are
//! written once, here.

use spring_ai_sys::SSkirmishAICallback;
use std::ffi::{c_char, c_int, c_void, CStr};

/// What an economy callback asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stat {
    Current,
    Income,
    Usage,
    Storage,
}

impl Stat {
    /// In the order of the variants: a stat's index here is its discriminant.
    pub const ALL: [Stat; 4] = [Stat::Current, Stat::Income, Stat::Usage, Stat::Storage];
}

/// An out-array of C strings the library passes.
pub type Strings = *mut *const c_char;

/// The resources by the ids the hosts give them in `getResourceByName`.
pub const METAL: c_int = 0;
pub const ENERGY: c_int = 1;

/// A number of a unit def the library asks for; resources by id.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DefNumber {
    Cost(c_int),
    BuildTime,
    BuildSpeed,
    Health,
    Speed,
    Extraction(c_int),
    Make(c_int),
}

impl DefNumber {
    /// The numbers asked for by def id alone.
    pub const BY_ID: [DefNumber; 4] = [
        DefNumber::BuildTime,
        DefNumber::BuildSpeed,
        DefNumber::Health,
        DefNumber::Speed,
    ];

    /// The callback the library calls for it (named in violation reports).
    pub fn call(self) -> &'static str {
        match self {
            DefNumber::Cost(_) => "UnitDef_getCost",
            DefNumber::BuildTime => "UnitDef_getBuildTime",
            DefNumber::BuildSpeed => "UnitDef_getBuildSpeed",
            DefNumber::Health => "UnitDef_getHealth",
            DefNumber::Speed => "UnitDef_getSpeed",
            DefNumber::Extraction(_) => "UnitDef_getExtractsResource",
            DefNumber::Make(_) => "UnitDef_getResourceMake",
        }
    }

    /// Its column in a host's row of numbers per def: metal cost, energy cost, build time, build
    /// speed, health, speed, metal extraction, metal make, energy make. `None` for the extraction
    /// of anything but metal, which no def has.
    pub fn column(self) -> Option<usize> {
        let other = |res: c_int| usize::from(res != METAL);
        Some(match self {
            DefNumber::Cost(res) => other(res),
            DefNumber::BuildTime => 2,
            DefNumber::BuildSpeed => 3,
            DefNumber::Health => 4,
            DefNumber::Speed => 5,
            DefNumber::Extraction(METAL) => 6,
            DefNumber::Extraction(_) => return None,
            DefNumber::Make(res) => 7 + other(res),
        })
    }
}

/// A C `bool` property of a unit def.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DefFlag {
    Builder,
    CanMove,
}

impl DefFlag {
    pub fn call(self) -> &'static str {
        match self {
            DefFlag::Builder => "UnitDef_isBuilder",
            DefFlag::CanMove => "UnitDef_isAbleToMove",
        }
    }
}

/// The answers of a stand-in engine, per AI id. Callbacks run inside the library's calls through
/// the C ABI: they must not panic. List callbacks get the library's `(buffer, max)` pair as is.
pub trait Host {
    /// `Engine_handleCommand`.
    ///
    /// # Safety
    /// `data` is null or the command struct of `topic`.
    unsafe fn command(ai: c_int, to: c_int, id: c_int, topic: c_int, data: *mut c_void) -> c_int;
    fn option(ai: c_int, key: &str) -> *const c_char;
    fn log(ai: c_int, text: &CStr);
    fn writable_dir(ai: c_int) -> *const c_char;
    fn frame(ai: c_int) -> c_int;
    fn team(ai: c_int) -> c_int;
    /// The id of a resource by its name (`None`: the library passed a null name).
    fn resource(ai: c_int, name: Option<&CStr>) -> c_int;
    fn economy(ai: c_int, res: c_int, stat: Stat) -> f32;
    /// # Safety
    /// `ids` is null or has room for `max` ids (so for the other list callbacks).
    unsafe fn unit_defs(ai: c_int, ids: *mut c_int, max: c_int) -> c_int;
    fn weapon_defs(ai: c_int) -> c_int;
    fn def_name(ai: c_int, def: c_int) -> *const c_char;
    fn def_number(ai: c_int, def: c_int, what: DefNumber) -> f32;
    /// A `bool` answer as a byte, which may be one C's `_Bool` never holds (see [`bool_slot`]).
    fn def_flag(ai: c_int, def: c_int, flag: DefFlag) -> u8;
    /// The footprint's side (both slots, x and z).
    fn def_size(ai: c_int, def: c_int) -> c_int;
    /// # Safety
    /// As [`Host::unit_defs`].
    unsafe fn build_options(ai: c_int, def: c_int, ids: *mut c_int, max: c_int) -> c_int;
    fn category(ai: c_int, def: c_int) -> *const c_char;
    /// # Safety
    /// `keys` and `values` are null or have room for as many entries as a count query answered.
    unsafe fn custom_params(ai: c_int, def: c_int, keys: Strings, values: Strings) -> c_int;
    fn unit_max(ai: c_int) -> c_int;
    /// # Safety
    /// As [`Host::unit_defs`].
    unsafe fn team_units(ai: c_int, ids: *mut c_int, max: c_int) -> c_int;
    /// # Safety
    /// As [`Host::unit_defs`].
    unsafe fn enemy_units(ai: c_int, ids: *mut c_int, max: c_int) -> c_int;
    fn unit_def(ai: c_int, unit: c_int) -> c_int;
    fn unit_pos(ai: c_int, unit: c_int) -> [f32; 3];
    fn unit_progress(ai: c_int, unit: c_int) -> f32;
    /// Health, and maximum health.
    fn unit_health(ai: c_int, unit: c_int) -> f32;
    fn unit_team(ai: c_int, unit: c_int) -> c_int;
    fn game_name(ai: c_int) -> *const c_char;
    fn start_pos(ai: c_int) -> [f32; 3];
    /// Width and height in squares.
    fn map_size(ai: c_int) -> c_int;
    /// # Safety
    /// `out` is null or has room for `max` floats.
    unsafe fn resource_spots(ai: c_int, res: c_int, out: *mut f32, max: c_int) -> c_int;
    /// The build site for `def` nearest to `pos` (`None`: the library passed a null position).
    fn build_site(ai: c_int, def: c_int, pos: Option<[f32; 3]>) -> [f32; 3];
}

/// Write a position to an out-parameter the library may leave null.
///
/// # Safety
/// `out` is null or has room for three floats.
pub unsafe fn write3(out: *mut f32, v: [f32; 3]) {
    if !out.is_null() {
        // SAFETY: room for three floats (the caller's promise).
        unsafe { std::ptr::copy_nonoverlapping(v.as_ptr(), out, 3) };
    }
}

/// The slot type of a C `bool` callback by id, as the bindings declare it.
pub type BoolById = unsafe extern "C" fn(c_int, c_int) -> bool;

/// A byte-answering callback in a slot declared to return C `bool`. The library calls it only
/// through the C ABI, where `_Bool` and `unsigned char` are returned alike (the low byte of the
/// return register), so it sees the byte as is, even one C's `_Bool` never holds.
pub fn bool_slot(f: unsafe extern "C" fn(c_int, c_int) -> u8) -> Option<BoolById> {
    // SAFETY: the two function pointer types have the same size and calling convention; the
    // pointer is never called from Rust as returning `bool`.
    Some(unsafe { std::mem::transmute::<unsafe extern "C" fn(c_int, c_int) -> u8, BoolById>(f) })
}

// The slot functions, one per callback (some serve two slots).

unsafe extern "C" fn handle_command<H: Host>(
    ai: c_int,
    to: c_int,
    id: c_int,
    topic: c_int,
    data: *mut c_void,
) -> c_int {
    // SAFETY: the library passes the command struct of `topic` (or, hostile to itself, null).
    unsafe { H::command(ai, to, id, topic, data) }
}
unsafe extern "C" fn option_value<H: Host>(ai: c_int, key: *const c_char) -> *const c_char {
    if key.is_null() {
        return std::ptr::null();
    }
    // SAFETY: the library passes a NUL-terminated string.
    let key = unsafe { CStr::from_ptr(key) }.to_string_lossy();
    H::option(ai, &key)
}
unsafe extern "C" fn log_log<H: Host>(ai: c_int, text: *const c_char) {
    if !text.is_null() {
        // SAFETY: the library passes a NUL-terminated string.
        H::log(ai, unsafe { CStr::from_ptr(text) });
    }
}
unsafe extern "C" fn writable_dir<H: Host>(ai: c_int) -> *const c_char {
    H::writable_dir(ai)
}
unsafe extern "C" fn frame<H: Host>(ai: c_int) -> c_int {
    H::frame(ai)
}
unsafe extern "C" fn my_team<H: Host>(ai: c_int) -> c_int {
    H::team(ai)
}
unsafe extern "C" fn resource_by_name<H: Host>(ai: c_int, name: *const c_char) -> c_int {
    // SAFETY: the library passes null or a NUL-terminated string.
    H::resource(
        ai,
        (!name.is_null()).then(|| unsafe { CStr::from_ptr(name) }),
    )
}
/// The economy slots, by what they ask for (a [`Stat`] as its index in [`Stat::ALL`]).
unsafe extern "C" fn economy<H: Host, const STAT: usize>(ai: c_int, res: c_int) -> f32 {
    H::economy(ai, res, Stat::ALL[STAT])
}
unsafe extern "C" fn unit_defs<H: Host>(ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
    // SAFETY: `ids` is null or has room for `max` ids (the library's promise).
    unsafe { H::unit_defs(ai, ids, max) }
}
unsafe extern "C" fn weapon_defs<H: Host>(ai: c_int) -> c_int {
    H::weapon_defs(ai)
}
unsafe extern "C" fn def_name<H: Host>(ai: c_int, def: c_int) -> *const c_char {
    H::def_name(ai, def)
}
unsafe extern "C" fn def_cost<H: Host>(ai: c_int, def: c_int, res: c_int) -> f32 {
    H::def_number(ai, def, DefNumber::Cost(res))
}
/// The slots of the numbers every def has, by their index in [`DefNumber::BY_ID`].
unsafe extern "C" fn def_number<H: Host, const N: usize>(ai: c_int, def: c_int) -> f32 {
    H::def_number(ai, def, DefNumber::BY_ID[N])
}
unsafe extern "C" fn def_extracts<H: Host>(ai: c_int, def: c_int, res: c_int) -> f32 {
    H::def_number(ai, def, DefNumber::Extraction(res))
}
unsafe extern "C" fn def_make<H: Host>(ai: c_int, def: c_int, res: c_int) -> f32 {
    H::def_number(ai, def, DefNumber::Make(res))
}
unsafe extern "C" fn def_is_builder<H: Host>(ai: c_int, def: c_int) -> u8 {
    H::def_flag(ai, def, DefFlag::Builder)
}
unsafe extern "C" fn def_can_move<H: Host>(ai: c_int, def: c_int) -> u8 {
    H::def_flag(ai, def, DefFlag::CanMove)
}
unsafe extern "C" fn def_size<H: Host>(ai: c_int, def: c_int) -> c_int {
    H::def_size(ai, def)
}
unsafe extern "C" fn def_build_options<H: Host>(
    ai: c_int,
    def: c_int,
    ids: *mut c_int,
    max: c_int,
) -> c_int {
    // SAFETY: `ids` is null or has room for `max` ids (the library's promise).
    unsafe { H::build_options(ai, def, ids, max) }
}
unsafe extern "C" fn def_category<H: Host>(ai: c_int, def: c_int) -> *const c_char {
    H::category(ai, def)
}
unsafe extern "C" fn def_custom_params<H: Host>(
    ai: c_int,
    def: c_int,
    keys: *mut *const c_char,
    values: *mut *const c_char,
) -> c_int {
    // SAFETY: the arrays are null or as large as a count query answered (the library's promise).
    unsafe { H::custom_params(ai, def, keys, values) }
}
unsafe extern "C" fn unit_max<H: Host>(ai: c_int) -> c_int {
    H::unit_max(ai)
}
unsafe extern "C" fn team_units<H: Host>(ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
    // SAFETY: `ids` is null or has room for `max` ids (the library's promise).
    unsafe { H::team_units(ai, ids, max) }
}
unsafe extern "C" fn enemy_units<H: Host>(ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
    // SAFETY: `ids` is null or has room for `max` ids (the library's promise).
    unsafe { H::enemy_units(ai, ids, max) }
}
unsafe extern "C" fn unit_def<H: Host>(ai: c_int, unit: c_int) -> c_int {
    H::unit_def(ai, unit)
}
unsafe extern "C" fn unit_pos<H: Host>(ai: c_int, unit: c_int, out: *mut f32) {
    let p = H::unit_pos(ai, unit);
    // SAFETY: the library passes room for three floats.
    unsafe { write3(out, p) };
}
unsafe extern "C" fn unit_progress<H: Host>(ai: c_int, unit: c_int) -> f32 {
    H::unit_progress(ai, unit)
}
unsafe extern "C" fn unit_health<H: Host>(ai: c_int, unit: c_int) -> f32 {
    H::unit_health(ai, unit)
}
unsafe extern "C" fn unit_team<H: Host>(ai: c_int, unit: c_int) -> c_int {
    H::unit_team(ai, unit)
}
unsafe extern "C" fn game_name<H: Host>(ai: c_int) -> *const c_char {
    H::game_name(ai)
}
unsafe extern "C" fn map_start<H: Host>(ai: c_int, out: *mut f32) {
    let p = H::start_pos(ai);
    // SAFETY: the library passes room for three floats.
    unsafe { write3(out, p) };
}
unsafe extern "C" fn map_size<H: Host>(ai: c_int) -> c_int {
    H::map_size(ai)
}
unsafe extern "C" fn resource_spots<H: Host>(
    ai: c_int,
    res: c_int,
    out: *mut f32,
    max: c_int,
) -> c_int {
    // SAFETY: `out` is null or has room for `max` floats (the library's promise).
    unsafe { H::resource_spots(ai, res, out, max) }
}
unsafe extern "C" fn build_site<H: Host>(
    ai: c_int,
    def: c_int,
    pos: *mut f32,
    _radius: f32,
    _min_distance: c_int,
    _facing: c_int,
    out: *mut f32,
) {
    // SAFETY: the library passes null or three floats.
    let at = (!pos.is_null()).then(|| unsafe { [*pos, *pos.add(1), *pos.add(2)] });
    let site = H::build_site(ai, def, at);
    // SAFETY: the library passes room for three floats.
    unsafe { write3(out, site) };
}

/// The table over `H`'s answers; the slots it leaves empty are `None` (hosts add more with
/// struct update syntax).
pub fn callback_table<H: Host>() -> SSkirmishAICallback {
    SSkirmishAICallback {
        Engine_handleCommand: Some(handle_command::<H>),
        SkirmishAI_OptionValues_getValueByKey: Some(option_value::<H>),
        Log_log: Some(log_log::<H>),
        DataDirs_getWriteableDir: Some(writable_dir::<H>),
        Game_getCurrentFrame: Some(frame::<H>),
        Game_getMyTeam: Some(my_team::<H>),
        getResourceByName: Some(resource_by_name::<H>),
        Economy_getCurrent: Some(economy::<H, { Stat::Current as usize }>),
        Economy_getIncome: Some(economy::<H, { Stat::Income as usize }>),
        Economy_getUsage: Some(economy::<H, { Stat::Usage as usize }>),
        Economy_getStorage: Some(economy::<H, { Stat::Storage as usize }>),
        getUnitDefs: Some(unit_defs::<H>),
        getWeaponDefs: Some(weapon_defs::<H>),
        UnitDef_getName: Some(def_name::<H>),
        UnitDef_getHumanName: Some(def_name::<H>),
        UnitDef_getCost: Some(def_cost::<H>),
        UnitDef_getBuildTime: Some(def_number::<H, 0>),
        UnitDef_getBuildSpeed: Some(def_number::<H, 1>),
        UnitDef_getHealth: Some(def_number::<H, 2>),
        UnitDef_getSpeed: Some(def_number::<H, 3>),
        UnitDef_getExtractsResource: Some(def_extracts::<H>),
        UnitDef_getResourceMake: Some(def_make::<H>),
        UnitDef_isBuilder: bool_slot(def_is_builder::<H>),
        UnitDef_isAbleToMove: bool_slot(def_can_move::<H>),
        UnitDef_getXSize: Some(def_size::<H>),
        UnitDef_getZSize: Some(def_size::<H>),
        UnitDef_getBuildOptions: Some(def_build_options::<H>),
        UnitDef_getCategoryString: Some(def_category::<H>),
        UnitDef_getCustomParams: Some(def_custom_params::<H>),
        Unit_getMax: Some(unit_max::<H>),
        getTeamUnits: Some(team_units::<H>),
        getEnemyUnitsInRadarAndLos: Some(enemy_units::<H>),
        Unit_getDef: Some(unit_def::<H>),
        Unit_getPos: Some(unit_pos::<H>),
        Unit_getBuildProgress: Some(unit_progress::<H>),
        Unit_getHealth: Some(unit_health::<H>),
        Unit_getMaxHealth: Some(unit_health::<H>),
        Unit_getTeam: Some(unit_team::<H>),
        Mod_getHumanName: Some(game_name::<H>),
        Map_getStartPos: Some(map_start::<H>),
        Map_getWidth: Some(map_size::<H>),
        Map_getHeight: Some(map_size::<H>),
        Map_getResourceMapSpotsPositions: Some(resource_spots::<H>),
        Map_findClosestBuildSite: Some(build_site::<H>),
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slots_by_index_ask_for_what_their_names_say() {
        let calls = DefNumber::BY_ID.map(DefNumber::call);
        assert_eq!(
            calls,
            [
                "UnitDef_getBuildTime",
                "UnitDef_getBuildSpeed",
                "UnitDef_getHealth",
                "UnitDef_getSpeed"
            ]
        );
        let stats = Stat::ALL.map(|s| format!("{s:?}"));
        assert_eq!(stats, ["Current", "Income", "Usage", "Storage"]);
    }

    #[test]
    fn columns_follow_the_documented_row() {
        let columns = [
            DefNumber::Cost(METAL),
            DefNumber::Cost(ENERGY),
            DefNumber::BuildTime,
            DefNumber::BuildSpeed,
            DefNumber::Health,
            DefNumber::Speed,
            DefNumber::Extraction(METAL),
            DefNumber::Make(METAL),
            DefNumber::Make(ENERGY),
        ]
        .map(DefNumber::column);
        assert_eq!(columns, [0, 1, 2, 3, 4, 5, 6, 7, 8].map(Some));
        assert_eq!(DefNumber::Extraction(ENERGY).column(), None);
    }
}

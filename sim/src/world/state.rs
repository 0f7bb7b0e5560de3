//! The world's state and one 30 Hz frame of it: orders, movement, construction paid through the team
//! economy, combat, deaths, line of sight and the events each team's AI receives.

use super::defs::{UnitTable, UnitType};
use super::grid::{Entry, FrameGrid, Grid, Presence, CELL};
use super::map::{SimMap, STANDARD_EXTRACTION};
use super::path::{PathMaps, Route};
use crate::economy::{ActivityId, Economy, EconomyActivity, Res};
use crate::testgame::SQUARE_SIZE;
use braiin_ai::game::{Event, GameError, Order, Pos, UnitDefId, UnitId, UnitInfo};
use std::collections::{BTreeMap, VecDeque};

mod combat;
mod construction;
mod movement;
pub use movement::{BUILD_STANCE_FRAMES, COMMAND_INTERVAL};
mod orders;
mod sites;

/// Game frames per game second.
pub const FRAMES_PER_SECOND: i32 = 30;
pub const DT: f32 = 1.0 / FRAMES_PER_SECOND as f32;

/// The engine's command ids, reported in `CommandFinished` (build commands are minus the def id).
pub mod command_id {
    pub const STOP: i32 = 0;
    pub const MOVE: i32 = 10;
    pub const PATROL: i32 = 15;
    pub const FIGHT: i32 = 16;
    pub const ATTACK: i32 = 20;
    pub const GUARD: i32 = 25;
    pub const REPAIR: i32 = 40;
    pub const RECLAIM: i32 = 90;
}

/// Share of the energy storage the game's rules leave to other uses before converters draw on it
/// (Balanced Annihilation's energy-conversion rules: 75%, the default of its `mmLevel`).
pub const CONVERSION_FLOOR: f64 = 0.75;

/// How far beyond its weapon's reach an idle or fighting unit goes after an enemy it sees.
const ENGAGE_MARGIN: f32 = 150.0;
/// How far an idle unit strays from where it stopped to fight.
const LEASH: f32 = 250.0;
/// How close a guard stays to the unit it guards.
const GUARD_DISTANCE: f32 = 120.0;
/// How far from a metal spot's centre an extractor may be placed (it snaps to the centre).
const SPOT_SNAP: f32 = 48.0;

/// Bit of a team in visibility masks (up to 32 teams).
fn bit(team: i32) -> u32 {
    1u32 << (team as u32 & 31)
}

/// One unit in the world.
#[derive(Clone, Debug)]
pub struct Unit {
    pub id: UnitId,
    pub team: i32,
    pub def: UnitDefId,
    pub pos: Pos,
    pub health: f32,
    /// Construction progress in [0, 1].
    pub progress: f32,
    /// Orders, the current one first.
    pub queue: VecDeque<Order>,
    /// The queue ran out this frame: UnitIdle is due (the engine reports idle only when a command
    /// finishes and leaves the queue empty, never for a unit that has had no orders).
    pub idle_due: bool,
    /// Seconds until each weapon may fire again.
    pub reloads: Vec<f32>,
    /// The nanoframe this builder or factory works on for its current order.
    pub working_on: Option<UnitId>,
    /// Patrol: the other end of the route.
    pub patrol_from: Option<Pos>,
    /// Factory: the order its finished units get.
    pub rally: Option<Order>,
    /// Factory: the unit it finished last, which must walk off the build pad before the next
    /// one starts there (the engine waits while the pad is blocked).
    pub on_pad: Option<UnitId>,
    /// Metal extractor: the spot it stands on.
    pub spot: Option<usize>,
    /// Teams that see this unit (bit per team; its own always).
    pub seen_by: u32,
    /// Nanoframe: its construction in the team economy, while someone works on it.
    pub activity: Option<ActivityId>,
    /// Builders' total worker time on this nanoframe this frame.
    pub work_this_frame: f32,
    /// Last unit that damaged this one.
    pub last_attacker: Option<UnitId>,
    /// Its team (kept, since the attacker may die first).
    pub last_attacker_team: Option<i32>,
    /// Idle: where the unit stopped, which it does not stray far from.
    pub anchor: Option<Pos>,
    /// Mobile builder: frames it has stood in range of its current build order's site, turning
    /// to it and taking up its build stance (see `BUILD_STANCE_FRAMES`).
    pub stance: i32,
    pub motion: Motion,
    /// The way planned round water to where it is moving (see [`super::path`]).
    pub route: Option<Route>,
}

/// How a mobile unit is moving.
#[derive(Clone, Copy, Debug)]
pub struct Motion {
    /// Where it faces (radians; 0 is +x, π/2 is +z, the engine's "south").
    pub heading: f32,
    /// Its speed (elmos per second) as of `frame`, the last frame it moved.
    pub speed: f32,
    pub frame: i32,
}

impl Default for Motion {
    /// At rest, facing south as units are created.
    fn default() -> Self {
        Motion {
            heading: std::f32::consts::FRAC_PI_2,
            speed: 0.0,
            frame: i32::MIN,
        }
    }
}

impl Unit {
    pub fn is_finished(&self) -> bool {
        self.progress >= 1.0
    }
}

/// Per-team statistics for the match summary.
#[derive(Clone, Debug, Default)]
pub struct TeamStats {
    pub built: BTreeMap<String, u32>,
    pub lost: BTreeMap<String, u32>,
    pub buildings_lost: u32,
    pub kills: u32,
    pub buildings_killed: u32,
    pub damage_dealt: f64,
    pub damage_taken: f64,
    pub produced: Res,
}

/// One team: its economy, its AI's pending events and its statistics.
#[derive(Clone, Debug)]
pub struct Team {
    pub id: i32,
    pub start: Pos,
    pub economy: Economy,
    /// Events waiting to be delivered to the team's player.
    pub events: Vec<Event>,
    pub commander: Option<UnitId>,
    pub commander_alive: bool,
    /// The team lost (its commander or all its units died); it receives no more events.
    pub defeated: bool,
    pub stats: TeamStats,
    /// Income this team's finished units add (kept to remove it when they die).
    income_by_unit: BTreeMap<UnitId, (Res, Option<ActivityId>)>,
}

/// The whole world.
pub struct State {
    pub frame: i32,
    pub types: UnitTable,
    pub map: SimMap,
    /// Slot `id` holds unit `id` while it lives (ids are never reused).
    units: Vec<Option<Unit>>,
    /// Living unit ids, ascending.
    live: Vec<UnitId>,
    pub teams: Vec<Team>,
    /// Orders given this frame, applied at the start of the next one.
    pending: Vec<(i32, UnitId, Order)>,
    /// Each team's living units at the positions of the end of the last frame (per team, so that
    /// looking for enemies never walks through a crowd of friends): team `t`'s mobile units in
    /// `grids[2 * t]`, rebuilt every frame, and its buildings, which never move, in
    /// `grids[2 * t + 1]`, where they are added at the first rebuild after their creation and
    /// removed when they die. See [`State::enemy_grids`].
    grids: Vec<FrameGrid>,
    /// Buildings created since the last rebuild of the grids.
    new_buildings: Vec<UnitId>,
    /// Where each team's enemies are in the grids (rebuilt with them; deaths before the next
    /// rebuild only leave it claiming more than there is).
    presence: Vec<Presence>,
    /// Each unit type's longest weapon range (by def id - 1), looked up every frame.
    max_ranges: Vec<f32>,
    /// How many cells around its own [`Presence`] reaches: enough for the widest weapon query
    /// and sight of the unit types, within a limit.
    presence_reach: usize,
    /// Scratch of [`State::update_los`]: who sees each unit slot.
    los_masks: Vec<u32>,
    /// Buildings (finished or not), kept up to date at once for placement.
    buildings: Grid,
    /// Extractor standing on each metal spot.
    spot_owner: Vec<Option<UnitId>>,
    /// Half the widest footprint of any unit type, in elmos.
    largest_half_extent: f32,
    /// The wind's strength now (see `SimMap::wind_at`).
    pub wind: f32,
    /// Where ground units and ships can go, for routes round water.
    paths: PathMaps,
}

/// Why a build site cannot take a building.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SiteProblem {
    OutsideMap,
    /// Extractors need a free metal spot.
    NoFreeSpot,
    /// Overlaps this building.
    Occupied(UnitId),
    /// Other buildings keep metal spots free.
    /// The water there is too deep or too shallow for the type (or it is land, or not).
    WrongDepth,
    /// The type is built only on a geothermal vent, and none is there.
    NoGeoVent,
}

impl State {
    /// A world with one team per start position; team `i` starts with a finished unit of
    /// `commanders[i]` on its start (none where the list has no entry).
    pub fn new(
        types: UnitTable,
        map: SimMap,
        stock: Res,
        storage: Res,
        commanders: &[UnitDefId],
    ) -> Self {
        let teams: Vec<Team> = map
            .start_positions
            .iter()
            .enumerate()
            .map(|(i, &start)| Team {
                id: i as i32,
                start,
                economy: Economy::new(stock, storage, Res::ZERO)
                    .with_conversion_floor(CONVERSION_FLOOR),
                events: Vec::new(),
                commander: None,
                commander_alive: false,
                defeated: false,
                stats: TeamStats::default(),
                income_by_unit: BTreeMap::new(),
            })
            .collect();
        let grid = Grid::new(map.width, map.height);
        let teams_len = teams.len();
        let spot_owner = vec![None; map.metal_spots.len()];
        let half = |t: &UnitType| t.half_extent().0.max(t.half_extent().1);
        let largest_half_extent = types.iter().map(half).fold(0.0, f32::max);
        // The widest query: a weapon's reach plus the engage margin and the grid slack, or a
        // cell's sight (see `update_los`).
        let widest = types
            .iter()
            .map(|t| (t.def.max_range() + ENGAGE_MARGIN + 8.0).max(t.los_radius + CELL))
            .fold(0.0, f32::max);
        let presence_reach = ((widest / CELL) as usize + 2).min(6);
        let max_ranges = types.iter().map(|t| t.def.max_range()).collect();
        let paths = PathMaps::new(&map, types.iter().map(|t| &t.def));
        let mut state = State {
            paths,
            largest_half_extent,
            frame: 0,
            wind: map.wind_at(0),
            types,
            units: vec![None],
            live: Vec::new(),
            teams,
            pending: Vec::new(),
            grids: vec![FrameGrid::new(map.width, map.height); 2 * teams_len],
            new_buildings: Vec::new(),
            presence: vec![Presence::default(); teams_len],
            presence_reach,
            max_ranges,
            los_masks: Vec::new(),
            buildings: grid,
            spot_owner,
            map,
        };
        for (t, &def) in commanders.iter().enumerate().take(state.teams.len()) {
            let start = state.teams[t].start;
            let id = state.spawn(t as i32, def, start, 1.0);
            state.teams[t].commander = Some(id);
            state.teams[t].commander_alive = true;
            state.on_finished(id, false);
        }
        state.rebuild_grid();
        state.update_los(false);
        state
    }

    /// The grids of the teams other than `team`.
    fn enemy_grids(&self, team: i32) -> impl Iterator<Item = &FrameGrid> {
        self.grids
            .iter()
            .enumerate()
            .filter(move |&(i, _)| (i / 2) as i32 != team)
            .map(|(_, g)| g)
    }

    pub fn unit(&self, id: UnitId) -> Option<&Unit> {
        usize::try_from(id)
            .ok()
            .and_then(|i| self.units.get(i))
            .and_then(Option::as_ref)
    }

    fn unit_mut(&mut self, id: UnitId) -> Option<&mut Unit> {
        usize::try_from(id)
            .ok()
            .and_then(|i| self.units.get_mut(i))
            .and_then(Option::as_mut)
    }

    pub fn live_units(&self) -> impl Iterator<Item = &Unit> {
        self.live.iter().filter_map(|&id| self.unit(id))
    }

    pub fn unit_type(&self, def: UnitDefId) -> &UnitType {
        self.types
            .get(def)
            .expect("units only ever have defs of the table")
    }

    pub fn info(&self, u: &Unit) -> UnitInfo {
        UnitInfo {
            id: u.id,
            def: Some(u.def),
            pos: u.pos,
            health: u.health,
            max_health: self.unit_type(u.def).def.max_health,
            build_progress: u.progress,
            team: u.team,
        }
    }

    /// Whether `team` sees unit `id` now (its own units always).
    pub fn visible_to(&self, team: i32, id: UnitId) -> bool {
        self.unit(id).is_some_and(|u| u.seen_by & bit(team) != 0)
    }

    fn push_event(&mut self, team: i32, event: Event) {
        if let Some(t) = self.teams.get_mut(team as usize) {
            if !t.defeated {
                t.events.push(event);
            }
        }
    }

    /// Places a finished unit (scenario set-up); the team hears of it as of a unit given to it.
    pub fn place(&mut self, team: i32, def: UnitDefId, pos: Pos) -> Result<UnitId, GameError> {
        if team < 0 || team as usize >= self.teams.len() {
            return Err(GameError::CallFailed(format!("no team {team}")));
        }
        let ty = self.types.get(def).ok_or(GameError::UnknownUnitDef(def))?;
        if !self.map.contains(pos) {
            return Err(GameError::CallFailed(format!("{pos:?} is outside the map")));
        }
        let pos = if ty.is_building() {
            self.check_site(def, pos, 0.0)
                .map_err(|p| GameError::CallFailed(format!("cannot place there: {p:?}")))?
        } else {
            pos
        };
        let id = self.spawn(team, def, pos, 1.0);
        self.push_event(
            team,
            Event::UnitCreated {
                unit: id,
                builder: None,
            },
        );
        self.on_finished(id, false);
        self.rebuild_grid();
        self.update_los(true);
        Ok(id)
    }

    /// Creates a unit; progress 1 makes it finished at once (start units).
    fn spawn(&mut self, team: i32, def: UnitDefId, pos: Pos, progress: f32) -> UnitId {
        let ty = self.unit_type(def);
        let id = self.units.len() as UnitId;
        let max_health = ty.def.max_health;
        let weapons = ty.def.weapons.len();
        let is_building = ty.is_building();
        let extracts = ty.def.extracts_metal > 0.0;
        let unit = Unit {
            id,
            team,
            def,
            pos,
            health: if progress >= 1.0 {
                max_health
            } else {
                (max_health * 0.01).max(1.0)
            },
            progress,
            queue: VecDeque::new(),
            idle_due: false,
            reloads: vec![0.0; weapons],
            working_on: None,
            patrol_from: None,
            rally: None,
            on_pad: None,
            spot: None,
            seen_by: bit(team),
            activity: None,
            work_this_frame: 0.0,
            last_attacker: None,
            last_attacker_team: None,
            anchor: None,
            stance: 0,
            motion: Motion::default(),
            route: None,
        };
        if is_building {
            self.buildings.insert(Entry { id, pos, los: 0.0 });
            self.new_buildings.push(id);
        }
        if extracts {
            if let Some(i) = self.spot_at(pos) {
                self.spot_owner[i] = Some(id);
                let mut unit = unit;
                unit.spot = Some(i);
                self.units.push(Some(unit));
                self.live.push(id);
                return id;
            }
        }
        self.units.push(Some(unit));
        self.live.push(id);
        id
    }
}

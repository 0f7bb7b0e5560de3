//! The world's state and one 30 Hz frame of it: orders, movement, construction paid through the team
//! economy, combat, deaths, line of sight and the events each team's AI receives.

use super::defs::{UnitTable, UnitType};
use super::grid::{Entry, Grid};
use super::map::{SimMap, STANDARD_EXTRACTION};
use crate::economy::{ActivityId, Economy, EconomyActivity, Res};
use braiin_ai::game::{Event, GameError, Order, Pos, UnitDefId, UnitId, UnitInfo};
use std::collections::{BTreeMap, VecDeque};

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
}

/// How far beyond its weapon's reach an idle or fighting unit goes after an enemy it sees.
const ENGAGE_MARGIN: f32 = 150.0;
/// How far an idle unit strays from where it stopped to fight.
const LEASH: f32 = 250.0;
/// How close a guard stays to the unit it guards.
const GUARD_DISTANCE: f32 = 120.0;
/// How far from a metal spot's centre an extractor may be placed (it snaps to the centre).
const SPOT_SNAP: f32 = 48.0;
/// Free space [`State::find_build_site`] leaves around a new building, in elmos.
const SITE_GAP: f32 = 16.0;
/// Lattice of candidate build sites, in elmos (two map squares).
const SITE_STEP: f32 = 16.0;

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
    /// looking for enemies never walks through a crowd of friends).
    grids: Vec<Grid>,
    /// Buildings (finished or not), kept up to date at once for placement.
    buildings: Grid,
    /// Extractor standing on each metal spot.
    spot_owner: Vec<Option<UnitId>>,
    /// Half the widest footprint of any unit type, in elmos.
    largest_half_extent: f32,
    /// Room other buildings leave around a metal spot: half the widest extractor.
    extractor_half_extent: f32,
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
    CoversMetalSpot,
}

impl State {
    pub fn new(types: UnitTable, map: SimMap, stock: Res, storage: Res) -> Self {
        let teams: Vec<Team> = map
            .start_positions
            .iter()
            .enumerate()
            .map(|(i, &start)| Team {
                id: i as i32,
                start,
                economy: Economy::new(stock, storage, Res::ZERO),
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
        let extractor_half_extent = types
            .iter()
            .filter(|t| t.def.extracts_metal > 0.0)
            .map(half)
            .fold(0.0, f32::max);
        let mut state = State {
            largest_half_extent,
            extractor_half_extent,
            frame: 0,
            types,
            units: vec![None],
            live: Vec::new(),
            teams,
            pending: Vec::new(),
            grids: vec![grid.clone(); teams_len],
            buildings: grid,
            spot_owner,
            map,
        };
        let commander = state.types.commander().map(|t| t.def.id);
        if let Some(def) = commander {
            for t in 0..state.teams.len() {
                let start = state.teams[t].start;
                let id = state.spawn(t as i32, def, start, 1.0);
                state.teams[t].commander = Some(id);
                state.teams[t].commander_alive = true;
                state.on_finished(id, false);
            }
        }
        state.rebuild_grid();
        state.update_los(false);
        state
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
            spot: None,
            seen_by: bit(team),
            activity: None,
            work_this_frame: 0.0,
            last_attacker: None,
            last_attacker_team: None,
            anchor: None,
        };
        if is_building {
            self.buildings.insert(Entry { id, pos });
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

    /// The metal spot whose centre is within snapping distance of `pos`.
    fn spot_at(&self, pos: Pos) -> Option<usize> {
        self.map
            .metal_spots
            .iter()
            .enumerate()
            .filter(|(_, s)| s.pos.distance_2d(pos) <= SPOT_SNAP)
            .min_by(|a, b| {
                a.1.pos
                    .distance_2d(pos)
                    .total_cmp(&b.1.pos.distance_2d(pos))
            })
            .map(|(i, _)| i)
    }

    /// Where a building of type `def` near `pos` would stand (extractors snap to their spot), or why
    /// it cannot; `gap` is extra free space demanded around it.
    pub fn check_site(&self, def: UnitDefId, pos: Pos, gap: f32) -> Result<Pos, SiteProblem> {
        let ty = self.unit_type(def);
        let mut pos = pos;
        if ty.def.extracts_metal > 0.0 {
            let spot = self.spot_at(pos).ok_or(SiteProblem::NoFreeSpot)?;
            if let Some(owner) = self.spot_owner[spot] {
                return Err(SiteProblem::Occupied(owner));
            }
            pos = self.map.metal_spots[spot].pos;
        }
        let (hx, hz) = ty.half_extent();
        if !(pos.x.is_finite() && pos.z.is_finite())
            || pos.x - hx < 0.0
            || pos.z - hz < 0.0
            || pos.x + hx > self.map.width
            || pos.z + hz > self.map.height
        {
            return Err(SiteProblem::OutsideMap);
        }
        let mut blocker = None;
        // Buildings whose centres lie within this reach can overlap; the check below is exact.
        let reach = hx.max(hz) + gap + self.largest_half_extent;
        self.buildings.for_each_within(pos, reach * 1.5, |e, _| {
            if blocker.is_some() {
                return;
            }
            if let Some(other) = self.unit(e.id) {
                let (ox, oz) = self.unit_type(other.def).half_extent();
                if (other.pos.x - pos.x).abs() < hx + ox + gap
                    && (other.pos.z - pos.z).abs() < hz + oz + gap
                {
                    blocker = Some(e.id);
                }
            }
        });
        if let Some(b) = blocker {
            return Err(SiteProblem::Occupied(b));
        }
        if ty.def.extracts_metal <= 0.0 {
            let room = self.extractor_half_extent;
            let covers = self.map.metal_spots.iter().any(|s| {
                (s.pos.x - pos.x).abs() < hx + room && (s.pos.z - pos.z).abs() < hz + room
            });
            if covers {
                return Err(SiteProblem::CoversMetalSpot);
            }
        }
        Ok(pos)
    }

    /// The engine's build-site search: the closest site to `near` within `radius` where `def` fits
    /// with a little room around it; extractors: the closest free metal spot.
    pub fn find_build_site(&self, def: UnitDefId, near: Pos, radius: f32) -> Option<Pos> {
        let ty = self.types.get(def)?;
        if !(near.x.is_finite() && near.z.is_finite() && radius.is_finite()) || radius < 0.0 {
            return None;
        }
        // Nothing lies farther than the map's diagonal.
        let radius = radius.min(self.map.width.hypot(self.map.height));
        if ty.def.extracts_metal > 0.0 {
            let mut spots: Vec<&super::map::MetalSpot> = self
                .map
                .metal_spots
                .iter()
                .filter(|s| s.pos.distance_2d(near) <= radius)
                .collect();
            spots.sort_by(|a, b| a.pos.distance_2d(near).total_cmp(&b.pos.distance_2d(near)));
            return spots
                .into_iter()
                .find_map(|s| self.check_site(def, s.pos, 0.0).ok());
        }
        let snap = |v: f32| (v / SITE_STEP).round() * SITE_STEP;
        let centre = Pos::new(snap(near.x), near.y, snap(near.z));
        let rings = (radius / SITE_STEP).ceil() as i32;
        let mut best: Option<(f32, Pos)> = None;
        for ring in 0..=rings {
            if let Some((d, _)) = best {
                if ring as f32 * SITE_STEP > d {
                    break;
                }
            }
            let mut consider = |dx: i32, dz: i32| {
                let p = Pos::new(
                    centre.x + dx as f32 * SITE_STEP,
                    near.y,
                    centre.z + dz as f32 * SITE_STEP,
                );
                let d = p.distance_2d(near);
                if d > radius || best.is_some_and(|(b, _)| d >= b) {
                    return;
                }
                if self.check_site(def, p, SITE_GAP).is_ok() {
                    best = Some((d, p));
                }
            };
            if ring == 0 {
                consider(0, 0);
                continue;
            }
            for k in -ring..ring {
                consider(k, -ring);
                consider(ring, k);
                consider(-k, ring);
                consider(-ring, -k);
            }
        }
        best.map(|(_, p)| p)
    }

    /// Checks an order as the engine would when it is given (the unit must be ours and able to do it).
    pub fn validate_order(&self, team: i32, id: UnitId, order: &Order) -> Result<(), GameError> {
        let unit = self
            .unit(id)
            .filter(|u| u.team == team)
            .ok_or(GameError::UnknownUnit(id))?;
        let ty = self.unit_type(unit.def);
        // Units under construction take orders too (as in the engine); they start once finished.
        let refuse = |why: String| Err(GameError::OrderRefused(why));
        match order {
            Order::Stop => Ok(()),
            Order::Build { def, pos, .. } => {
                let target = self
                    .types
                    .get(*def)
                    .ok_or(GameError::UnknownUnitDef(*def))?;
                if !ty.def.build_options.contains(def) {
                    return refuse(format!("{} cannot build {}", ty.def.name, target.def.name));
                }
                if ty.is_factory() {
                    return Ok(());
                }
                if !self.map.contains(*pos) {
                    return refuse(format!("build position {pos:?} is outside the map"));
                }
                if target.is_building() {
                    match self.check_site(*def, *pos, 0.0) {
                        Ok(_) => {}
                        Err(SiteProblem::Occupied(other))
                            if self.unit(other).is_some_and(|o| {
                                o.def == *def && !o.is_finished() && o.team == team
                            }) => {}
                        Err(problem) => return refuse(format!("cannot build there: {problem:?}")),
                    }
                }
                Ok(())
            }
            Order::Move(p) | Order::Fight(p) | Order::Patrol(p) => {
                if ty.is_building() && !ty.is_factory() {
                    return refuse(format!("{} cannot move", ty.def.name));
                }
                if !self.map.contains(*p) {
                    return refuse(format!("position {p:?} is outside the map"));
                }
                Ok(())
            }
            Order::Attack(target) => {
                if !ty.is_armed() {
                    return refuse(format!("{} has no weapon", ty.def.name));
                }
                match self.unit(*target) {
                    Some(t) if t.team != team && t.seen_by & bit(team) != 0 => Ok(()),
                    Some(t) if t.team == team => refuse(format!("unit {target} is ours")),
                    _ => refuse(format!("unit {target} is not in sight")),
                }
            }
            Order::Guard(target) => {
                if ty.is_building() && !ty.is_factory() {
                    return refuse(format!("{} cannot move", ty.def.name));
                }
                match self.unit(*target) {
                    Some(t) if t.team == team && *target != id => Ok(()),
                    _ => refuse(format!("unit {target} cannot be guarded")),
                }
            }
            Order::Repair(target) => {
                if !ty.def.is_builder || ty.is_factory() {
                    return refuse(format!("{} cannot repair", ty.def.name));
                }
                match self.unit(*target) {
                    Some(t) if t.team == team && *target != id => Ok(()),
                    _ => refuse(format!("unit {target} cannot be repaired")),
                }
            }
        }
    }

    /// Queues an order for the next frame, after checking it.
    pub fn give_order(&mut self, team: i32, id: UnitId, order: Order) -> Result<(), GameError> {
        self.validate_order(team, id, &order)?;
        self.pending.push((team, id, order));
        Ok(())
    }

    fn apply_order(&mut self, id: UnitId, order: Order) {
        let factory = self
            .unit(id)
            .is_some_and(|u| self.unit_type(u.def).is_factory());
        let Some(u) = self.unit_mut(id) else { return };
        u.idle_due = false;
        u.anchor = None;
        match order {
            // Stop is a command of its own: it finishes at once (CommandFinished, then idle).
            Order::Stop => {
                u.queue.clear();
                u.queue.push_back(Order::Stop);
                u.working_on = None;
                u.patrol_from = None;
            }
            // A factory's build orders add to its queue, as in the engine.
            Order::Build { .. } if factory => u.queue.push_back(order),
            Order::Move(_) | Order::Fight(_) | Order::Patrol(_) | Order::Guard(_) if factory => {
                u.rally = Some(order);
            }
            _ => {
                u.patrol_from = match order {
                    Order::Patrol(_) => Some(u.pos),
                    _ => None,
                };
                u.queue.clear();
                u.queue.push_back(order);
                u.working_on = None;
            }
        }
    }

    /// One frame of the world.
    pub fn step(&mut self) {
        self.frame += 1;
        for (team, id, order) in std::mem::take(&mut self.pending) {
            if self.unit(id).is_some_and(|u| u.team == team) {
                self.apply_order(id, order);
            }
        }
        for i in 0..self.live.len() {
            let id = self.live[i];
            self.act(id);
        }
        self.construct();
        self.combat();
        self.remove_dead();
        self.heal();
        self.rebuild_grid();
        self.update_los(true);
        self.report_idle();
    }

    fn rebuild_grid(&mut self) {
        for grid in &mut self.grids {
            grid.clear();
        }
        for &id in &self.live {
            if let Some(u) = self.units[id as usize].as_ref() {
                self.grids[u.team as usize].insert(Entry { id, pos: u.pos });
            }
        }
    }

    /// Moves `id` towards `goal` at its speed, stopping `keep` elmos short; true once there.
    fn move_towards(&mut self, id: UnitId, goal: Pos, keep: f32) -> bool {
        let speed = self
            .unit(id)
            .map_or(0.0, |u| self.unit_type(u.def).def.speed);
        let map = (self.map.width, self.map.height);
        let Some(u) = self.unit_mut(id) else {
            return false;
        };
        let d = u.pos.distance_2d(goal);
        let left = d - keep;
        if left <= 0.0 {
            return true;
        }
        let step = speed * DT;
        if step <= 0.0 {
            return false;
        }
        let k = step.min(left) / d;
        u.pos.x = (u.pos.x + (goal.x - u.pos.x) * k).clamp(0.0, map.0);
        u.pos.z = (u.pos.z + (goal.z - u.pos.z) * k).clamp(0.0, map.1);
        step >= left
    }

    /// The nearest enemy `id`'s team sees within `radius`.
    fn nearest_enemy(&self, id: UnitId, radius: f32) -> Option<(UnitId, f32)> {
        let u = self.unit(id)?;
        let mask = bit(u.team);
        let mut best: Option<(UnitId, f32)> = None;
        for (team, grid) in self.grids.iter().enumerate() {
            if team as i32 == u.team {
                continue;
            }
            grid.for_each_within(u.pos, radius + 8.0, |e, _| {
                if let Some(v) = self.unit(e.id) {
                    let d = v.pos.distance_2d(u.pos);
                    if v.health > 0.0
                        && v.seen_by & mask != 0
                        && d <= radius
                        && best.map_or(true, |(bid, bd)| d < bd || (d == bd && e.id < bid))
                    {
                        best = Some((e.id, d));
                    }
                }
            });
        }
        best
    }

    /// Ends `id`'s current command and reports it.
    fn finish_command(&mut self, id: UnitId, command_id: i32) {
        let team = match self.unit_mut(id) {
            Some(u) => {
                u.queue.pop_front();
                u.working_on = None;
                u.idle_due = u.queue.is_empty();
                u.team
            }
            None => return,
        };
        self.push_event(
            team,
            Event::CommandFinished {
                unit: id,
                command_id,
            },
        );
    }

    /// One unit's behaviour for this frame.
    fn act(&mut self, id: UnitId) {
        let Some(u) = self.unit(id) else { return };
        if !u.is_finished() {
            return;
        }
        let ty = self.unit_type(u.def);
        let range = ty.def.max_range();
        let mobile = ty.def.can_move && ty.def.speed > 0.0;
        let build_reach = ty.build_distance;
        let is_factory = ty.is_factory();
        let is_builder = ty.def.is_builder;
        let pos = u.pos;
        let team = u.team;
        let working_on = u.working_on;
        let front = u.queue.front().cloned();
        let patrol = matches!(front, Some(Order::Patrol(_)));
        match front {
            None => {
                // Idle armed units engage what comes near, but stay close to where they stopped
                // (the engine's default "manoeuvre" move state).
                if mobile && range > 0.0 {
                    let anchor = u.anchor.unwrap_or(pos);
                    if u.anchor.is_none() {
                        if let Some(me) = self.unit_mut(id) {
                            me.anchor = Some(pos);
                        }
                    }
                    let chase = self
                        .nearest_enemy(id, range + ENGAGE_MARGIN)
                        .filter(|_| pos.distance_2d(anchor) < LEASH);
                    match chase {
                        Some((enemy, d)) if d > range * 0.9 => {
                            let goal = self.unit(enemy).map_or(pos, |e| e.pos);
                            self.move_towards(id, goal, range * 0.9);
                        }
                        Some(_) => {}
                        None if self.nearest_enemy(id, range).is_none() => {
                            self.move_towards(id, anchor, 0.0);
                        }
                        None => {}
                    }
                }
            }
            Some(Order::Stop) => self.finish_command(id, command_id::STOP),
            Some(Order::Move(goal)) => {
                if self.move_towards(id, goal, 0.0) {
                    self.finish_command(id, command_id::MOVE);
                }
            }
            Some(Order::Fight(goal)) | Some(Order::Patrol(goal)) => {
                if range > 0.0 {
                    if let Some((enemy, d)) = self.nearest_enemy(id, range + ENGAGE_MARGIN) {
                        if d > range * 0.9 {
                            let goal = self.unit(enemy).map_or(pos, |e| e.pos);
                            self.move_towards(id, goal, range * 0.9);
                        }
                        return;
                    }
                }
                if self.move_towards(id, goal, 0.0) {
                    if patrol {
                        let back = self.unit(id).and_then(|u| u.patrol_from).unwrap_or(goal);
                        if let Some(u) = self.unit_mut(id) {
                            u.patrol_from = Some(goal);
                            if let Some(front) = u.queue.front_mut() {
                                *front = Order::Patrol(back);
                            }
                        }
                    } else {
                        self.finish_command(id, command_id::FIGHT);
                    }
                }
            }
            Some(Order::Attack(target)) => match self.unit(target) {
                Some(t) if t.health > 0.0 => {
                    let goal = t.pos;
                    if mobile {
                        self.move_towards(id, goal, range * 0.9);
                    }
                }
                _ => self.finish_command(id, command_id::ATTACK),
            },
            Some(Order::Guard(target)) => match self.unit(target) {
                Some(t) => {
                    let goal = t.pos;
                    let assist = t.working_on;
                    let target_extent = self.unit_type(t.def).half_extent().0;
                    if is_builder {
                        if let Some(frame) = assist {
                            self.work_on(id, frame, build_reach);
                            return;
                        }
                    }
                    self.move_towards(id, goal, GUARD_DISTANCE + target_extent);
                }
                None => self.finish_command(id, command_id::GUARD),
            },
            Some(Order::Repair(target)) => {
                let done = match self.unit(target) {
                    None => true,
                    Some(t) => t.is_finished() && t.health >= self.unit_type(t.def).def.max_health,
                };
                if done {
                    self.finish_command(id, command_id::REPAIR);
                } else {
                    self.work_on(id, target, build_reach);
                }
            }
            Some(Order::Build {
                def,
                pos: site,
                facing: _,
            }) => {
                let cmd = -def.0;
                if let Some(frame) = working_on {
                    match self.unit(frame) {
                        Some(f) if !f.is_finished() => {
                            self.work_on(id, frame, build_reach);
                        }
                        // Finished frames complete their builders' orders; a vanished one ends it.
                        _ => self.finish_command(id, cmd),
                    }
                    return;
                }
                if is_factory {
                    let frame = self.spawn(team, def, pos, 0.0);
                    if let Some(me) = self.unit_mut(id) {
                        me.working_on = Some(frame);
                    }
                    self.push_event(
                        team,
                        Event::UnitCreated {
                            unit: frame,
                            builder: Some(id),
                        },
                    );
                    self.work_on(id, frame, 0.0);
                    return;
                }
                let target_ty = self.unit_type(def);
                let target_is_building = target_ty.is_building();
                let extent = target_ty.half_extent().0.max(target_ty.half_extent().1);
                if pos.distance_2d(site) > build_reach + extent {
                    self.move_towards(id, site, build_reach + extent - 1.0);
                    return;
                }
                let place = if target_is_building {
                    match self.check_site(def, site, 0.0) {
                        Ok(p) => Ok(p),
                        Err(SiteProblem::Occupied(other))
                            if self.unit(other).is_some_and(|o| {
                                o.def == def && !o.is_finished() && o.team == team
                            }) =>
                        {
                            Err(Some(other))
                        }
                        Err(_) => Err(None),
                    }
                } else {
                    Ok(self.map.clamp(site))
                };
                match place {
                    Ok(p) => {
                        let frame = self.spawn(team, def, p, 0.0);
                        if let Some(me) = self.unit_mut(id) {
                            me.working_on = Some(frame);
                        }
                        self.push_event(
                            team,
                            Event::UnitCreated {
                                unit: frame,
                                builder: Some(id),
                            },
                        );
                        self.work_on(id, frame, build_reach);
                    }
                    Err(Some(existing)) => {
                        if let Some(me) = self.unit_mut(id) {
                            me.working_on = Some(existing);
                        }
                        self.work_on(id, existing, build_reach);
                    }
                    // The site was taken meanwhile: the engine drops the command.
                    Err(None) => self.finish_command(id, cmd),
                }
            }
        }
    }

    /// Builder `id` works on `target` (a nanoframe to build on, or a damaged unit to repair) once in
    /// reach, walking there first.
    fn work_on(&mut self, id: UnitId, target: UnitId, reach: f32) {
        let Some(t) = self.unit(target) else { return };
        let goal = t.pos;
        let extent = {
            let (x, z) = self.unit_type(t.def).half_extent();
            x.max(z)
        };
        let finished = t.is_finished();
        let Some(me) = self.unit(id) else { return };
        let worker_time = self.unit_type(me.def).def.worker_time;
        let factory = self.unit_type(me.def).is_factory();
        if !factory && me.pos.distance_2d(goal) > reach + extent {
            self.move_towards(id, goal, reach + extent - 1.0);
            return;
        }
        if finished {
            // Repairs cost nothing here; they restore health at the unit's build speed.
            let ty = self.unit_type(self.unit(target).map_or(UnitDefId(1), |t| t.def));
            let heal = ty.def.max_health * worker_time / ty.def.build_time.max(1.0) * DT;
            let max = ty.def.max_health;
            if let Some(t) = self.unit_mut(target) {
                t.health = (t.health + heal).min(max);
            }
        } else if let Some(t) = self.unit_mut(target) {
            t.work_this_frame += worker_time;
        }
    }

    /// Pays this frame's construction through each team's economy and finishes what is complete.
    fn construct(&mut self) {
        let mut frames_by_team: Vec<Vec<UnitId>> = vec![Vec::new(); self.teams.len()];
        for &id in &self.live {
            let u = self.units[id as usize].as_ref().expect("live units exist");
            if !u.is_finished() && (u.work_this_frame > 0.0 || u.activity.is_some()) {
                frames_by_team[u.team as usize].push(id);
            }
        }
        let mut finished = Vec::new();
        let mut done = Vec::new();
        for (team, frames) in frames_by_team.iter().enumerate() {
            // Sync activities with who works on what this frame.
            for &id in frames {
                let (def, work, activity, progress) = {
                    let u = self.unit(id).expect("listed above");
                    (u.def, u.work_this_frame, u.activity, u.progress)
                };
                let ty = &self.unit_type(def).def;
                let cost = Res::new(ty.metal_cost as f64, ty.energy_cost as f64);
                let build_time = ty.build_time.max(1.0) as f64;
                let economy = &mut self.teams[team].economy;
                let activity = match (activity, work > 0.0) {
                    (Some(a), true) => {
                        if let Some(act) = economy.activity_mut(a) {
                            let rate = work as f64 / build_time;
                            act.work_rate = rate;
                            act.demand = cost.scale(rate);
                        }
                        Some(a)
                    }
                    (None, true) => {
                        let mut act = EconomyActivity::construction(cost, build_time, work as f64);
                        act.progress = progress as f64;
                        Some(economy.add_activity(act))
                    }
                    (Some(a), false) => {
                        economy.remove_activity(a);
                        None
                    }
                    (None, false) => None,
                };
                if let Some(u) = self.unit_mut(id) {
                    u.activity = activity;
                    u.work_this_frame = 0.0;
                }
            }
            let economy = &mut self.teams[team].economy;
            let flows = economy.flows();
            self.teams[team].stats.produced += flows.income.scale(DT as f64);
            done.clear();
            self.teams[team].economy.advance_into(DT as f64, &mut done);
            for &id in frames {
                let Some(a) = self.unit(id).and_then(|u| u.activity) else {
                    continue;
                };
                let Some(act) = self.teams[team].economy.activity(a) else {
                    continue;
                };
                let new_progress = if act.is_done() {
                    1.0
                } else {
                    act.progress as f32
                };
                let max_health = self
                    .unit_type(self.unit(id).expect("listed").def)
                    .def
                    .max_health;
                if let Some(u) = self.unit_mut(id) {
                    let gained = (new_progress - u.progress).max(0.0);
                    u.health = (u.health + gained * max_health).min(max_health);
                    u.progress = new_progress;
                    if new_progress >= 1.0 {
                        finished.push((team, id, a));
                    }
                }
            }
        }
        for (team, id, a) in finished {
            self.teams[team].economy.remove_activity(a);
            if let Some(u) = self.unit_mut(id) {
                u.activity = None;
            }
            self.on_finished(id, true);
        }
    }

    /// A unit was completed: its income starts, its builders' orders end, factory units walk out.
    /// `built`: count it in the team's statistics (not for units placed by the scenario).
    fn on_finished(&mut self, id: UnitId, built: bool) {
        let Some(u) = self.unit(id) else { return };
        let team = u.team;
        let ty = self.unit_type(u.def).clone();
        let spot_metal = u.spot.map(|s| self.map.metal_spots[s].metal as f64);
        let extracted = spot_metal.map_or(0.0, |m| {
            m * ty.def.extracts_metal as f64 / STANDARD_EXTRACTION as f64
        });
        let output = Res::new(
            ty.def.metal_make as f64 + extracted,
            ty.def.energy_make as f64,
        );
        let upkeep = Res::new(ty.def.metal_upkeep as f64, ty.def.energy_upkeep as f64);
        {
            let t = &mut self.teams[team as usize];
            let economy = &mut t.economy;
            economy.add_storage(Res::new(
                ty.def.metal_storage as f64,
                ty.def.energy_storage as f64,
            ));
            let activity = if upkeep.metal > 0.0 || upkeep.energy > 0.0 {
                // Output that needs upkeep runs at the speed the team can pay for.
                Some(economy.add_activity(EconomyActivity::upkeep(upkeep, output, 1)))
            } else {
                economy.add_income(output);
                None
            };
            t.income_by_unit.insert(id, (output, activity));
        }
        if built {
            *self.teams[team as usize]
                .stats
                .built
                .entry(ty.def.name.clone())
                .or_default() += 1;
        }
        // Enemies that see it hear first, as the engine does (EnemyCreated never reaches an AI there:
        // a new unit's sight status is set only after its creation is announced).
        let seen_by = self.unit(id).map_or(0, |u| u.seen_by);
        for t in 0..self.teams.len() as i32 {
            if t != team && seen_by & bit(t) != 0 {
                self.push_event(t, Event::EnemyFinished { enemy: id });
            }
        }
        self.push_event(team, Event::UnitFinished { unit: id });
        // Whoever built it is done with that order.
        let builders: Vec<UnitId> = self
            .live
            .iter()
            .copied()
            .filter(|&b| {
                self.unit(b).is_some_and(|bu| {
                    bu.team == team
                        && (bu.working_on == Some(id)
                            || bu.queue.front() == Some(&Order::Repair(id)))
                })
            })
            .collect();
        let mut factory_rally = None;
        for b in builders {
            let Some(bu) = self.unit(b) else { continue };
            let cmd = match bu.queue.front() {
                Some(Order::Build { def, .. }) => -def.0,
                Some(Order::Repair(_)) => command_id::REPAIR,
                // A guard keeps guarding after helping.
                _ => {
                    if let Some(bu) = self.unit_mut(b) {
                        bu.working_on = None;
                    }
                    continue;
                }
            };
            let bty = self.unit_type(bu.def);
            if bty.is_factory() && !ty.is_building() {
                let (_, hz) = bty.half_extent();
                factory_rally = Some((bu.pos, hz, bu.rally.clone()));
            }
            self.finish_command(b, cmd);
        }
        if let Some((factory_pos, hz, rally)) = factory_rally {
            let exit = self.map.clamp(Pos::new(
                factory_pos.x,
                factory_pos.y,
                factory_pos.z + hz + 24.0,
            ));
            if let Some(u) = self.unit_mut(id) {
                u.pos = exit;
                match rally {
                    // Orders given while it was built come first.
                    _ if !u.queue.is_empty() => {}
                    Some(order) => u.queue.push_back(order),
                    // It has walked out of the factory: that command finished, nothing follows.
                    None => u.idle_due = true,
                }
            }
        }
    }

    /// Every armed unit fires the weapons that are loaded: at its attack target if in reach, else at
    /// the nearest enemy its team sees.
    fn combat(&mut self) {
        let mut hits: Vec<(UnitId, UnitId, f32)> = Vec::new();
        for i in 0..self.live.len() {
            let id = self.live[i];
            let Some(u) = self.unit(id) else { continue };
            if !u.is_finished() || u.reloads.is_empty() {
                continue;
            }
            let ty = self.unit_type(u.def);
            let team = u.team;
            let explicit = match u.queue.front() {
                Some(Order::Attack(t)) => Some(*t),
                _ => None,
            };
            let weapons: Vec<(f32, f32, f32)> = ty
                .def
                .weapons
                .iter()
                .map(|w| (w.range, w.damage, w.reload_time))
                .collect();
            let pos = u.pos;
            let mut reloads = u.reloads.clone();
            for (w, &(range, damage, reload)) in weapons.iter().enumerate() {
                // Ready when the reload has run down (a little slack for float steps of 1/30 s).
                if reloads[w] <= 1e-4 {
                    let target = explicit
                        .filter(|&t| {
                            self.unit(t).is_some_and(|v| {
                                v.health > 0.0
                                    && v.seen_by & bit(team) != 0
                                    && v.pos.distance_2d(pos) <= range
                            })
                        })
                        .or_else(|| self.nearest_enemy(id, range).map(|(t, _)| t));
                    if let Some(t) = target {
                        reloads[w] = reloads[w].max(0.0) + reload.max(DT);
                        hits.push((id, t, damage));
                        // Damage lands now, so later shooters this frame see the wound.
                        if let Some(v) = self.unit_mut(t) {
                            v.health -= damage;
                        }
                    }
                }
                reloads[w] = (reloads[w] - DT).max(0.0);
            }
            if let Some(u) = self.unit_mut(id) {
                u.reloads = reloads;
            }
        }
        for (attacker, victim, damage) in hits {
            let Some(v) = self.unit(victim) else { continue };
            let victim_team = v.team;
            let attacker_team = self.unit(attacker).map_or(-1, |a| a.team);
            let seen = self.visible_to(victim_team, attacker);
            if let Some(v) = self.unit_mut(victim) {
                v.last_attacker = Some(attacker);
                v.last_attacker_team = (attacker_team >= 0).then_some(attacker_team);
            }
            // As the engine's statistics: the full damage of each hit.
            if attacker_team >= 0 {
                self.teams[attacker_team as usize].stats.damage_dealt += damage as f64;
            }
            self.teams[victim_team as usize].stats.damage_taken += damage as f64;
            self.push_event(
                victim_team,
                Event::UnitDamaged {
                    unit: victim,
                    attacker: seen.then_some(attacker),
                    damage,
                },
            );
            self.push_event(
                attacker_team,
                Event::EnemyDamaged {
                    enemy: victim,
                    attacker: Some(attacker),
                    damage,
                },
            );
        }
    }

    fn remove_dead(&mut self) {
        let dead: Vec<UnitId> = self
            .live
            .iter()
            .copied()
            .filter(|&id| self.unit(id).is_some_and(|u| u.health <= 0.0))
            .collect();
        if dead.is_empty() {
            return;
        }
        for &id in &dead {
            let u = self.units[id as usize]
                .take()
                .expect("dead units were alive");
            let ty = self.unit_type(u.def);
            let name = ty.def.name.clone();
            let is_building = ty.is_building();
            if is_building {
                self.buildings.remove(id, u.pos);
            }
            if let Some(s) = u.spot {
                self.spot_owner[s] = None;
            }
            // A unit half-built inside a destroyed factory goes with it.
            if let Some(frame) = u.working_on.filter(|_| is_building) {
                if let Some(f) = self.unit_mut(frame) {
                    if f.progress < 1.0 {
                        f.health = 0.0;
                    }
                }
            }
            let team = u.team as usize;
            if let Some(a) = u.activity {
                self.teams[team].economy.remove_activity(a);
            }
            if let Some((output, activity)) = self.teams[team].income_by_unit.remove(&id) {
                let ty = self.unit_type(u.def);
                let storage = Res::new(
                    -(ty.def.metal_storage as f64),
                    -(ty.def.energy_storage as f64),
                );
                let economy = &mut self.teams[team].economy;
                match activity {
                    Some(a) => {
                        economy.remove_activity(a);
                    }
                    None => economy.add_income(output.scale(-1.0)),
                }
                economy.add_storage(storage);
            }
            if self.teams[team].commander == Some(id) {
                self.teams[team].commander_alive = false;
            }
            // Losses and kills count finished units only, as the test game's statistics do.
            let finished = u.is_finished();
            if finished {
                *self.teams[team].stats.lost.entry(name).or_default() += 1;
                if is_building {
                    self.teams[team].stats.buildings_lost += 1;
                }
            }
            let attacker = u.last_attacker;
            let killer_team = u.last_attacker_team;
            if let Some(killer_team) = killer_team.map(|t| t as usize).filter(|_| finished) {
                self.teams[killer_team].stats.kills += 1;
                if is_building {
                    self.teams[killer_team].stats.buildings_killed += 1;
                }
            }
            let seen = self.visible_to(u.team, attacker.unwrap_or(-1));
            self.push_event(
                u.team,
                Event::UnitDestroyed {
                    unit: id,
                    attacker: if seen { attacker } else { None },
                },
            );
            // Teams that saw it die hear of it; the killer's id only if it was theirs (as the engine).
            for t in 0..self.teams.len() as i32 {
                if t != u.team && u.seen_by & bit(t) != 0 {
                    self.push_event(
                        t,
                        Event::EnemyDestroyed {
                            enemy: id,
                            attacker: attacker.filter(|_| killer_team == Some(t)),
                        },
                    );
                }
            }
        }
        self.live.retain(|&id| self.units[id as usize].is_some());
    }

    /// Units that heal by themselves (the commander) do so.
    fn heal(&mut self) {
        for i in 0..self.live.len() {
            let id = self.live[i];
            let Some(u) = self.unit(id) else { continue };
            let ty = self.unit_type(u.def);
            let (rate, max) = (ty.auto_heal, ty.def.max_health);
            if rate > 0.0 && u.is_finished() {
                if let Some(u) = self.unit_mut(id) {
                    u.health = (u.health + rate * DT).min(max);
                }
            }
        }
    }

    /// Recomputes which team sees which unit; `report` sends EnemyEnterLos/EnemyLeaveLos.
    fn update_los(&mut self, report: bool) {
        let mut masks: Vec<u32> = vec![0; self.units.len()];
        for &id in &self.live {
            let u = self.units[id as usize].as_ref().expect("live");
            let los = self.unit_type(u.def).los_radius;
            let team = u.team;
            let b = bit(team);
            masks[id as usize] |= b;
            for (other, grid) in self.grids.iter().enumerate() {
                if other as i32 != team {
                    grid.for_each_within(u.pos, los, |e, _| masks[e.id as usize] |= b);
                }
            }
        }
        let teams = self.teams.len() as i32;
        for i in 0..self.live.len() {
            let id = self.live[i];
            let new = masks[id as usize];
            let Some(u) = self.unit_mut(id) else { continue };
            let old = u.seen_by;
            u.seen_by = new;
            if !report || old == new {
                continue;
            }
            for t in 0..teams {
                let b = bit(t);
                if new & b != 0 && old & b == 0 {
                    self.push_event(t, Event::EnemyEnterLos { enemy: id });
                } else if new & b == 0 && old & b != 0 {
                    self.push_event(t, Event::EnemyLeaveLos { enemy: id });
                }
            }
        }
    }

    fn report_idle(&mut self) {
        for i in 0..self.live.len() {
            let id = self.live[i];
            let Some(u) = self.unit(id) else { continue };
            if !u.idle_due {
                continue;
            }
            let (team, idle) = (u.team, u.queue.is_empty());
            if let Some(u) = self.unit_mut(id) {
                u.idle_due = false;
            }
            if idle {
                self.push_event(team, Event::UnitIdle { unit: id });
            }
        }
    }

    /// Teams still in the game: commander alive (if it ever had one) and some unit left.
    pub fn update_defeats(&mut self) -> Vec<i32> {
        let mut newly = Vec::new();
        for t in 0..self.teams.len() {
            if self.teams[t].defeated {
                continue;
            }
            let has_units = self.live_units().any(|u| u.team == t as i32);
            let commander_lost =
                self.teams[t].commander.is_some() && !self.teams[t].commander_alive;
            if commander_lost || !has_units {
                newly.push(t as i32);
            }
        }
        newly
    }

    pub fn mark_defeated(&mut self, team: i32) {
        if let Some(t) = self.teams.get_mut(team as usize) {
            t.defeated = true;
            t.events.clear();
        }
    }
}

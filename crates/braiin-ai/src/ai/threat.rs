//! The threat map: how much damage per second each side can deal on every patch of the map.
//!
//! The map is a grid laid over the ground plane with two layers, ours and the enemy's. Every known
//! armed unit *stamps* its weapons onto the grid: a weapon adds its damage per second to each cell
//! whose centre lies within the weapon's range of the unit, and always to the cell the unit stands
//! in (without that rule a short-ranged unit on a coarse grid would threaten nothing). A read of a
//! cell averages it with its in-grid neighbours (3×3, fewer at the border), so the threat of a strong
//! group bleeds into the cells next to it and paths keep a safe distance. Comparing the two layers
//! answers [`ThreatLevel`]: no enemy threat, inferior, equal or superior, a side being stronger only
//! with a margin (25% by default) and a minimum damage.
//!
//! The map is kept up to date incrementally: adding, moving (remove + add) and removing a unit touch
//! only the cells its weapons reach. Cells hold fixed-point integers (thousandths of a damage point
//! per second), so removing a stamp undoes adding it exactly and any sequence of updates leaves the
//! same grid as stamping all units afresh ([`ThreatMap::recomputed`]).
//!
//! Enemies that leave line of sight and radar are not forgotten at once: they stay where they were
//! last seen at full strength for [`ThreatConfig::hold_secs`], then their contribution fades
//! linearly in eighths until [`ThreatConfig::forget_secs`] after the sighting, when they are dropped
//! ([`ThreatMap::decay`]). Quantising the fade to eighths restamps a lost unit at most eight times.
//!
//! What-if queries ([`ThreatMap::what_if`]) answer "what would the map say if these units stood
//! there?" from the live grid plus the changed units' stamps, without copying or touching the grid.

use crate::game::{Event, Game, MapInfo, Pos, UnitDef, UnitDefId, UnitId, UnitInfo, WeaponDef};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BinaryHeap};

mod path;
mod what_if;

pub use what_if::WhatIf;

/// Fixed-point scale of the grid: one stored unit is 1/1000 damage per second.
const FIXED_POINT: f32 = 1000.0;

/// The most cells a map may have (a 2048 × 2048 grid), so a bad size fails instead of exhausting memory.
const MAX_CELLS: usize = 1 << 22;

/// Steps of the fade of a lost enemy's contribution.
const FADE_STEPS: u8 = 8;

/// Which layer a unit belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Side {
    Own,
    Enemy,
}

impl Side {
    fn layer(self) -> usize {
        match self {
            Side::Own => 0,
            Side::Enemy => 1,
        }
    }
}

/// The answer of a threat comparison at a place, from our point of view.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ThreatLevel {
    /// The enemy can deal no damage here.
    NoEnemyThreat,
    /// The enemy deals at least the margin more damage than we do (and at least the minimum).
    Inferior,
    /// Neither side is stronger by the margin, or the stronger side deals less than the minimum.
    Equal,
    /// We deal at least the margin more damage than the enemy (and at least the minimum).
    Superior,
}

impl ThreatLevel {
    /// All levels, in the order of their dense index.
    pub const ALL: [ThreatLevel; 4] = [
        ThreatLevel::NoEnemyThreat,
        ThreatLevel::Inferior,
        ThreatLevel::Equal,
        ThreatLevel::Superior,
    ];

    /// Dense index 0..4, for state encodings.
    pub fn index(self) -> usize {
        match self {
            ThreatLevel::NoEnemyThreat => 0,
            ThreatLevel::Inferior => 1,
            ThreatLevel::Equal => 2,
            ThreatLevel::Superior => 3,
        }
    }
}

/// Tuning of the comparison and of forgetting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThreatConfig {
    /// How much stronger a side must be to count as superior: 0.25 means at least 1.25 times the other.
    pub margin: f32,
    /// The stronger side must deal at least this much damage per second to be called stronger.
    pub min_damage: f32,
    /// Seconds a lost enemy keeps its full contribution at its last known position.
    pub hold_secs: f32,
    /// Seconds after its last sighting when a lost enemy is dropped from the map.
    pub forget_secs: f32,
}

impl Default for ThreatConfig {
    fn default() -> Self {
        ThreatConfig {
            margin: 0.25,
            min_damage: 1.0,
            hold_secs: 15.0,
            forget_secs: 120.0,
        }
    }
}

/// Compare our damage per second with the enemy's at one place.
pub fn compare_threat(own: f32, enemy: f32, config: &ThreatConfig) -> ThreatLevel {
    if enemy <= 0.0 {
        return ThreatLevel::NoEnemyThreat;
    }
    let factor = 1.0 + config.margin;
    if own >= enemy * factor && own >= config.min_damage {
        ThreatLevel::Superior
    } else if enemy >= own * factor && enemy >= config.min_damage {
        ThreatLevel::Inferior
    } else {
        ThreatLevel::Equal
    }
}

/// Errors of threat-map calls.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ThreatError {
    #[error("the threat map needs 1 to 4194304 cells and a positive map size (got {cols}x{rows} cells over {width}x{height} elmos)")]
    BadGrid {
        cols: usize,
        rows: usize,
        width: f32,
        height: f32,
    },
    #[error("a threat cell must be a positive number of elmos wide (got {0})")]
    BadCellSize(f32),
    #[error("unit {0} is not on the threat map")]
    UnknownUnit(UnitId),
    #[error("a weapon needs a finite range >= 0 and damage per second >= 0 (got range {range}, dps {dps})")]
    BadWeapon { range: f32, dps: f32 },
    #[error("position ({x}, {z}) is not a finite position")]
    BadPos { x: f32, z: f32 },
}

/// One weapon as the threat map sees it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThreatWeapon {
    /// Reach in elmos.
    pub range: f32,
    /// Damage per second.
    pub dps: f32,
}

impl ThreatWeapon {
    pub fn from_def(weapon: &WeaponDef) -> Self {
        ThreatWeapon {
            range: weapon.range,
            dps: weapon.dps(),
        }
    }

    /// The weapons of a unit type.
    pub fn of_unit(def: &UnitDef) -> Vec<ThreatWeapon> {
        def.weapons.iter().map(ThreatWeapon::from_def).collect()
    }
}

/// A unit on the map: where it is, what it carries, and how sure we are of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Entry {
    side: Side,
    pos: Pos,
    weapons: Vec<ThreatWeapon>,
    /// Game second of the last sighting, for lost enemies; `None` while the unit is seen.
    lost_since: Option<f32>,
    /// Strength in eighths: 8 while seen, fading to 1 before the unit is dropped.
    strength: u8,
}

/// A grid cell, by column (x) and row (z).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    pub col: usize,
    pub row: usize,
}

/// The grid geometry, separate from the data so stamps can be computed while the layers are borrowed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Grid {
    cols: usize,
    rows: usize,
    cell_w: f32,
    cell_h: f32,
}

impl Grid {
    fn cell_of(&self, pos: Pos) -> Cell {
        let col = ((pos.x / self.cell_w).floor().max(0.0) as usize).min(self.cols - 1);
        let row = ((pos.z / self.cell_h).floor().max(0.0) as usize).min(self.rows - 1);
        Cell { col, row }
    }

    fn centre(&self, cell: Cell) -> Pos {
        Pos::new(
            (cell.col as f32 + 0.5) * self.cell_w,
            0.0,
            (cell.row as f32 + 0.5) * self.cell_h,
        )
    }

    fn index(&self, cell: Cell) -> usize {
        cell.row * self.cols + cell.col
    }

    /// Does a weapon at `pos` with `range` threaten `cell`? Its centre in range, or the unit's own cell.
    fn covers(&self, pos: Pos, range: f32, cell: Cell) -> bool {
        cell == self.cell_of(pos) || self.centre(cell).distance_2d(pos) <= range
    }

    /// Call `f(cell index, fixed-point amount)` for every cell a unit's weapons threaten.
    fn stamp(
        &self,
        pos: Pos,
        weapons: &[ThreatWeapon],
        strength: u8,
        mut f: impl FnMut(usize, i64),
    ) {
        for weapon in weapons {
            let amount = fixed(weapon.dps, strength);
            if amount == 0 {
                continue;
            }
            let lo = self.cell_of(Pos::new(pos.x - weapon.range, 0.0, pos.z - weapon.range));
            let hi = self.cell_of(Pos::new(pos.x + weapon.range, 0.0, pos.z + weapon.range));
            // The unit's own cell lies between `lo` and `hi`, so the box holds every covered cell.
            for row in lo.row..=hi.row {
                for col in lo.col..=hi.col {
                    let cell = Cell { col, row };
                    if self.covers(pos, weapon.range, cell) {
                        f(self.index(cell), amount);
                    }
                }
            }
        }
    }

    /// The fixed-point amount a unit's weapons put on one cell.
    fn amount_at(&self, pos: Pos, weapons: &[ThreatWeapon], strength: u8, cell: Cell) -> i64 {
        weapons
            .iter()
            .filter(|w| self.covers(pos, w.range, cell))
            .map(|w| fixed(w.dps, strength))
            .sum()
    }

    /// The cell and its in-grid neighbours.
    fn neighbourhood(&self, cell: Cell) -> impl Iterator<Item = Cell> + '_ {
        let rows = cell.row.saturating_sub(1)..=(cell.row + 1).min(self.rows - 1);
        rows.flat_map(move |row| {
            (cell.col.saturating_sub(1)..=(cell.col + 1).min(self.cols - 1))
                .map(move |col| Cell { col, row })
        })
    }
}

/// The most damage per second one weapon counts for on the map. Amounts are capped here so that
/// the map's sums cannot overflow: one weapon is at most 10^10 in fixed point, so even 10^8 weapons
/// over one cell stay below `i64::MAX` (about 9.2 * 10^18).
pub const MAX_WEAPON_DPS: f32 = 1.0e7;

/// A weapon's damage per second at a strength (in eighths), as a fixed-point amount.
fn fixed(dps: f32, strength: u8) -> i64 {
    (dps.min(MAX_WEAPON_DPS) * FIXED_POINT * f32::from(strength) / f32::from(FADE_STEPS)).round()
        as i64
}

fn check_pos(pos: Pos) -> Result<(), ThreatError> {
    if pos.x.is_finite() && pos.z.is_finite() {
        Ok(())
    } else {
        Err(ThreatError::BadPos { x: pos.x, z: pos.z })
    }
}

/// The threat map. See the module documentation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThreatMap {
    grid: Grid,
    config: ThreatConfig,
    /// Own and enemy layers, row-major, fixed-point.
    layers: [Vec<i64>; 2],
    units: BTreeMap<UnitId, Entry>,
}

impl ThreatMap {
    /// A map of `width` × `height` elmos divided into `cols` × `rows` cells.
    pub fn new(
        width: f32,
        height: f32,
        cols: usize,
        rows: usize,
        config: ThreatConfig,
    ) -> Result<Self, ThreatError> {
        let finite = width.is_finite() && height.is_finite();
        let too_many = cols.checked_mul(rows).map_or(true, |n| n > MAX_CELLS);
        if cols == 0 || rows == 0 || too_many || !finite || width <= 0.0 || height <= 0.0 {
            return Err(ThreatError::BadGrid {
                cols,
                rows,
                width,
                height,
            });
        }
        Ok(ThreatMap {
            grid: Grid {
                cols,
                rows,
                cell_w: width / cols as f32,
                cell_h: height / rows as f32,
            },
            config,
            layers: [vec![0; cols * rows], vec![0; cols * rows]],
            units: BTreeMap::new(),
        })
    }

    /// A map over the game's map with square-ish cells of about `cell_size` elmos.
    pub fn for_map(
        map: &MapInfo,
        cell_size: f32,
        config: ThreatConfig,
    ) -> Result<Self, ThreatError> {
        if !(cell_size.is_finite() && cell_size > 0.0) {
            return Err(ThreatError::BadCellSize(cell_size));
        }
        let cols = (map.width / cell_size).round().max(1.0) as usize;
        let rows = (map.height / cell_size).round().max(1.0) as usize;
        Self::new(map.width, map.height, cols, rows, config)
    }

    pub fn config(&self) -> &ThreatConfig {
        &self.config
    }

    /// Columns and rows of the grid.
    pub fn size(&self) -> (usize, usize) {
        (self.grid.cols, self.grid.rows)
    }

    /// Width and height of one cell in elmos.
    pub fn cell_size(&self) -> (f32, f32) {
        (self.grid.cell_w, self.grid.cell_h)
    }

    /// The cell a position falls in (positions off the map go to the nearest border cell).
    pub fn cell_of(&self, pos: Pos) -> Cell {
        self.grid.cell_of(pos)
    }

    /// The centre of a cell.
    pub fn centre(&self, cell: Cell) -> Pos {
        self.grid.centre(cell)
    }

    /// Number of units on the map, seen and lost.
    pub fn unit_count(&self) -> usize {
        self.units.len()
    }

    pub fn contains(&self, unit: UnitId) -> bool {
        self.units.contains_key(&unit)
    }

    /// Where the map believes a unit is.
    pub fn unit_pos(&self, unit: UnitId) -> Option<Pos> {
        self.units.get(&unit).map(|e| e.pos)
    }

    /// Put a unit on the map, or refresh it: a known unit is removed and stamped anew (a move, and
    /// a lost enemy seen again regains its full strength). Units without weapons are not kept.
    pub fn set_unit(
        &mut self,
        unit: UnitId,
        side: Side,
        pos: Pos,
        weapons: &[ThreatWeapon],
    ) -> Result<(), ThreatError> {
        check_pos(pos)?;
        for w in weapons {
            if !(w.range.is_finite() && w.dps.is_finite() && w.range >= 0.0 && w.dps >= 0.0) {
                return Err(ThreatError::BadWeapon {
                    range: w.range,
                    dps: w.dps,
                });
            }
        }
        self.remove_unit(unit);
        if weapons.iter().all(|w| w.dps == 0.0) {
            return Ok(());
        }
        let entry = Entry {
            side,
            pos,
            weapons: weapons.to_vec(),
            lost_since: None,
            strength: FADE_STEPS,
        };
        self.apply(&entry, 1);
        self.units.insert(unit, entry);
        Ok(())
    }

    /// Move a known unit (remove its stamp, stamp it at `pos`). Moving a lost enemy keeps it lost.
    pub fn move_unit(&mut self, unit: UnitId, pos: Pos) -> Result<(), ThreatError> {
        check_pos(pos)?;
        let mut entry = self
            .units
            .remove(&unit)
            .ok_or(ThreatError::UnknownUnit(unit))?;
        self.apply(&entry, -1);
        entry.pos = pos;
        self.apply(&entry, 1);
        self.units.insert(unit, entry);
        Ok(())
    }

    /// Take a unit off the map (destroyed, given away). Unknown units are ignored; returns whether
    /// the unit was there.
    pub fn remove_unit(&mut self, unit: UnitId) -> bool {
        match self.units.remove(&unit) {
            Some(entry) => {
                self.apply(&entry, -1);
                true
            }
            None => false,
        }
    }

    /// An enemy left line of sight and radar at game second `now`: it stays at its last position and
    /// starts to fade (see [`ThreatMap::decay`]). Ignored for unknown units and units already lost.
    pub fn mark_lost(&mut self, unit: UnitId, now: f32) {
        if let Some(entry) = self.units.get_mut(&unit) {
            if entry.lost_since.is_none() {
                entry.lost_since = Some(now);
            }
        }
    }

    /// Fade and drop lost enemies as of game second `now`. Cheap when nothing changes: a unit is
    /// restamped only when its strength drops an eighth.
    pub fn decay(&mut self, now: f32) {
        let changes: Vec<(UnitId, u8)> = self
            .units
            .iter()
            .filter_map(|(&id, e)| {
                let since = e.lost_since?;
                let strength = self.strength_after(now - since);
                (strength != e.strength).then_some((id, strength))
            })
            .collect();
        for (id, strength) in changes {
            let mut entry = self.units.remove(&id).expect("collected from the map");
            self.apply(&entry, -1);
            if strength > 0 {
                entry.strength = strength;
                self.apply(&entry, 1);
                self.units.insert(id, entry);
            }
        }
    }

    /// Strength in eighths of an enemy lost `age` seconds ago.
    fn strength_after(&self, age: f32) -> u8 {
        let (hold, forget) = (self.config.hold_secs, self.config.forget_secs);
        if age <= hold {
            FADE_STEPS
        } else if age >= forget {
            0
        } else {
            let left = (forget - age) / (forget - hold);
            ((left * f32::from(FADE_STEPS)).ceil() as u8).clamp(1, FADE_STEPS)
        }
    }

    fn apply(&mut self, entry: &Entry, sign: i64) {
        let layer = &mut self.layers[entry.side.layer()];
        self.grid
            .stamp(entry.pos, &entry.weapons, entry.strength, |i, amount| {
                layer[i] += sign * amount
            });
    }

    /// The same map with its grid stamped afresh from its units: equal to `self` whenever the
    /// incremental updates are right.
    pub fn recomputed(&self) -> ThreatMap {
        let mut fresh = ThreatMap {
            grid: self.grid,
            config: self.config.clone(),
            layers: [vec![0; self.layers[0].len()], vec![0; self.layers[1].len()]],
            units: BTreeMap::new(),
        };
        for entry in self.units.values() {
            fresh.apply(entry, 1);
        }
        fresh.units = self.units.clone();
        fresh
    }

    /// The raw damage per second stored in one cell (no averaging).
    pub fn cell_value(&self, side: Side, cell: Cell) -> f32 {
        self.layers[side.layer()][self.grid.index(cell)] as f32 / FIXED_POINT
    }

    /// Damage per second one side can deal at `pos`: the average over its cell and the cell's
    /// in-grid neighbours.
    pub fn read(&self, side: Side, pos: Pos) -> f32 {
        self.read_cell(side, self.cell_of(pos))
    }

    /// [`ThreatMap::read`] for a cell.
    pub fn read_cell(&self, side: Side, cell: Cell) -> f32 {
        let layer = &self.layers[side.layer()];
        let (sum, count) = self
            .grid
            .neighbourhood(cell)
            .fold((0i64, 0i64), |(s, n), c| {
                (s + layer[self.grid.index(c)], n + 1)
            });
        sum as f32 / count as f32 / FIXED_POINT
    }

    /// Our strength against the enemy's at `pos`.
    pub fn compare(&self, pos: Pos) -> ThreatLevel {
        self.compare_cell(self.cell_of(pos))
    }

    pub fn compare_cell(&self, cell: Cell) -> ThreatLevel {
        compare_threat(
            self.read_cell(Side::Own, cell),
            self.read_cell(Side::Enemy, cell),
            &self.config,
        )
    }

    /// Start a what-if query: the map as it would be after some changes, evaluated lazily from the
    /// live grid. The live map is only borrowed.
    pub fn what_if(&self) -> WhatIf<'_> {
        WhatIf {
            map: self,
            changes: Vec::new(),
        }
    }

    /// The map as if the units `group` all stood at `at`.
    pub fn with_group_at(&self, group: &[UnitId], at: Pos) -> Result<WhatIf<'_>, ThreatError> {
        let mut what_if = self.what_if();
        for &unit in group {
            what_if = what_if.move_unit(unit, at)?;
        }
        Ok(what_if)
    }

    /// Bring the map up to date with one event from the host. `defs` maps unit types to their
    /// weapons; `radar_weapons` stands in for enemies seen only on radar (type unknown); pass an
    /// empty slice to ignore them. Positions are not evented by the host, so call
    /// [`ThreatMap::refresh`] now and then as well.
    pub fn on_event(
        &mut self,
        game: &dyn Game,
        defs: &BTreeMap<UnitDefId, UnitDef>,
        radar_weapons: &[ThreatWeapon],
        event: &Event,
    ) {
        let now = game.frame() as f32 / 30.0;
        match *event {
            Event::UnitFinished { unit } => {
                if let Some(info) = game.unit(unit) {
                    self.put(&info, Side::Own, defs, radar_weapons);
                }
            }
            Event::UnitDestroyed { unit, .. } => {
                self.remove_unit(unit);
            }
            Event::UnitGiven { unit, new_team, .. } if new_team != game.team() => {
                self.remove_unit(unit);
            }
            Event::UnitGiven { unit, .. } => {
                if let Some(info) = game.unit(unit) {
                    self.put(&info, Side::Own, defs, radar_weapons);
                }
            }
            Event::EnemyEnterLos { enemy }
            | Event::EnemyEnterRadar { enemy }
            | Event::EnemyFinished { enemy } => {
                if let Some(info) = game.unit(enemy) {
                    self.put(&info, Side::Enemy, defs, radar_weapons);
                }
            }
            Event::EnemyLeaveLos { enemy } | Event::EnemyLeaveRadar { enemy } => {
                match game.unit(enemy) {
                    // Still on radar or in sight: keep it, at its current position.
                    Some(info) => self.put(&info, Side::Enemy, defs, radar_weapons),
                    None => self.mark_lost(enemy, now),
                }
            }
            Event::EnemyDestroyed { enemy, .. } => {
                self.remove_unit(enemy);
            }
            _ => {}
        }
    }

    /// Re-read the positions of the units the host still shows (ours and enemies in sight or on
    /// radar), restamping those that moved more than `min_move` elmos, and decay lost enemies.
    pub fn refresh(&mut self, game: &dyn Game, min_move: f32) {
        let now = game.frame() as f32 / 30.0;
        let ids: Vec<UnitId> = self
            .units
            .iter()
            .filter(|(_, e)| e.lost_since.is_none())
            .map(|(&id, _)| id)
            .collect();
        for id in ids {
            match game.unit(id) {
                Some(info) => {
                    let moved = self.units[&id].pos.distance_2d(info.pos) > min_move;
                    if moved && info.pos.x.is_finite() && info.pos.z.is_finite() {
                        let _ = self.move_unit(id, info.pos);
                    }
                }
                None if self.units[&id].side == Side::Enemy => self.mark_lost(id, now),
                None => {
                    self.remove_unit(id);
                }
            }
        }
        self.decay(now);
    }

    fn put(
        &mut self,
        info: &UnitInfo,
        side: Side,
        defs: &BTreeMap<UnitDefId, UnitDef>,
        radar_weapons: &[ThreatWeapon],
    ) {
        if !info.is_finished() {
            return;
        }
        let weapons = match info.def {
            Some(def) => defs
                .get(&def)
                .map(ThreatWeapon::of_unit)
                .unwrap_or_default(),
            // Type unknown (radar only): a unit we already know keeps its weapons.
            None => match self.units.get(&info.id) {
                Some(entry) => entry.weapons.clone(),
                None => radar_weapons.to_vec(),
            },
        };
        // A bad position from the host is dropped; the map stays as it was.
        let _ = self.set_unit(info.id, side, info.pos, &weapons);
    }
}

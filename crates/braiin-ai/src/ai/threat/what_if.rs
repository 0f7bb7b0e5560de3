//! What-if reads: the live grid plus the stamps of units moved, removed or added, without copying
//! or changing the map.

use super::*;

/// One hypothetical change of a what-if query.
#[derive(Clone, Debug)]
pub(super) struct Change {
    /// The unit on the map this change is about; `None` for an added hypothetical unit.
    pub(super) unit: Option<UnitId>,
    pub(super) side: Side,
    pub(super) weapons: Vec<ThreatWeapon>,
    pub(super) strength: u8,
    /// Where the unit's stamp is taken away (`None` for a unit that is not on the map).
    pub(super) from: Option<Pos>,
    /// Where it is stamped instead (`None` for a unit taken away).
    pub(super) to: Option<Pos>,
}

/// The threat map as it would be after some hypothetical changes. Reads cost the live read plus,
/// per changed unit, a look at its weapons for each of the nine cells read.
#[derive(Clone, Debug)]
pub struct WhatIf<'a> {
    pub(super) map: &'a ThreatMap,
    pub(super) changes: Vec<Change>,
}

impl<'a> WhatIf<'a> {
    /// As if a unit on the map stood at `to`.
    pub fn move_unit(self, unit: UnitId, to: Pos) -> Result<Self, ThreatError> {
        check_pos(to)?;
        self.change_unit(unit, Some(to))
    }

    /// As if a unit on the map were gone.
    pub fn remove_unit(self, unit: UnitId) -> Result<Self, ThreatError> {
        self.change_unit(unit, None)
    }

    /// A unit of the map moved to `to` or (`None`) taken away; a later change of the same unit
    /// replaces the earlier one.
    fn change_unit(mut self, unit: UnitId, to: Option<Pos>) -> Result<Self, ThreatError> {
        let entry = self
            .map
            .units
            .get(&unit)
            .ok_or(ThreatError::UnknownUnit(unit))?;
        self.changes.retain(|c| c.unit != Some(unit));
        self.changes.push(Change {
            unit: Some(unit),
            side: entry.side,
            weapons: entry.weapons.clone(),
            strength: entry.strength,
            from: Some(entry.pos),
            to,
        });
        Ok(self)
    }

    /// As if a unit that is not on the map (e.g. one not built yet) stood at `at`.
    pub fn add_unit(
        mut self,
        side: Side,
        at: Pos,
        weapons: &[ThreatWeapon],
    ) -> Result<Self, ThreatError> {
        check_pos(at)?;
        self.changes.push(Change {
            unit: None,
            side,
            weapons: weapons.to_vec(),
            strength: FADE_STEPS,
            from: None,
            to: Some(at),
        });
        Ok(self)
    }

    /// The raw value of a cell after the changes, fixed-point.
    fn raw(&self, side: Side, cell: Cell) -> i64 {
        let grid = &self.map.grid;
        let mut value = self.map.layers[side.layer()][grid.index(cell)];
        for change in self.changes.iter().filter(|c| c.side == side) {
            if let Some(from) = change.from {
                value -= grid.amount_at(from, &change.weapons, change.strength, cell);
            }
            if let Some(to) = change.to {
                value += grid.amount_at(to, &change.weapons, change.strength, cell);
            }
        }
        value
    }

    /// The raw damage per second in one cell after the changes.
    pub fn cell_value(&self, side: Side, cell: Cell) -> f32 {
        self.raw(side, cell) as f32 / FIXED_POINT
    }

    /// [`ThreatMap::read`] after the changes.
    pub fn read(&self, side: Side, pos: Pos) -> f32 {
        self.read_cell(side, self.map.cell_of(pos))
    }

    pub fn read_cell(&self, side: Side, cell: Cell) -> f32 {
        let (sum, count) = self
            .map
            .grid
            .neighbourhood(cell)
            .fold((0i64, 0i64), |(s, n), c| (s + self.raw(side, c), n + 1));
        sum as f32 / count as f32 / FIXED_POINT
    }

    /// [`ThreatMap::compare`] after the changes.
    pub fn compare(&self, pos: Pos) -> ThreatLevel {
        self.compare_cell(self.map.cell_of(pos))
    }

    pub fn compare_cell(&self, cell: Cell) -> ThreatLevel {
        compare_threat(
            self.read_cell(Side::Own, cell),
            self.read_cell(Side::Enemy, cell),
            &self.map.config,
        )
    }
}

//! A uniform bucket grid over the map, so that "who is near" costs the units of a few cells instead of
//! all units.

use braiin_ai::game::{Pos, UnitId};

pub const CELL: f32 = 256.0;

/// One entry: a unit and where it was at the last rebuild.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    pub id: UnitId,
    pub pos: Pos,
}

#[derive(Clone, Debug, Default)]
pub struct Grid {
    columns: usize,
    rows: usize,
    cells: Vec<Vec<Entry>>,
}

impl Grid {
    pub fn new(width: f32, height: f32) -> Self {
        let columns = (width / CELL).ceil().max(1.0) as usize + 1;
        let rows = (height / CELL).ceil().max(1.0) as usize + 1;
        Grid {
            columns,
            rows,
            cells: vec![Vec::new(); columns * rows],
        }
    }

    fn cell_of(&self, x: f32, z: f32) -> (usize, usize) {
        let c = ((x / CELL).max(0.0) as usize).min(self.columns - 1);
        let r = ((z / CELL).max(0.0) as usize).min(self.rows - 1);
        (c, r)
    }

    pub fn clear(&mut self) {
        for cell in &mut self.cells {
            cell.clear();
        }
    }

    pub fn insert(&mut self, entry: Entry) {
        let (c, r) = self.cell_of(entry.pos.x, entry.pos.z);
        self.cells[r * self.columns + c].push(entry);
    }

    /// Removes one unit (searching the cell of `pos`, where it was inserted).
    pub fn remove(&mut self, id: UnitId, pos: Pos) {
        let (c, r) = self.cell_of(pos.x, pos.z);
        self.cells[r * self.columns + c].retain(|e| e.id != id);
    }

    /// Calls `f` for every entry within `radius` of `centre`, with its distance.
    pub fn for_each_within(&self, centre: Pos, radius: f32, mut f: impl FnMut(&Entry, f32)) {
        let (c0, r0) = self.cell_of(centre.x - radius, centre.z - radius);
        let (c1, r1) = self.cell_of(centre.x + radius, centre.z + radius);
        let r2 = radius * radius;
        for r in r0..=r1 {
            for c in c0..=c1 {
                for e in &self.cells[r * self.columns + c] {
                    let d2 = (e.pos.x - centre.x).powi(2) + (e.pos.z - centre.z).powi(2);
                    if d2 <= r2 {
                        f(e, d2.sqrt());
                    }
                }
            }
        }
    }
}

//! A uniform bucket grid over the map, so that "who is near" costs the units of a few cells instead of
//! all units.

use braiin_ai::game::{Pos, UnitId};

pub const CELL: f32 = 256.0;

/// One entry: a unit and where it was at the last rebuild.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    pub id: UnitId,
    pub pos: Pos,
    /// The unit's line-of-sight radius in the teams' unit grids (0 in the buildings grid).
    pub los: f32,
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

/// Buckets for units, with a bit per occupied cell in each row
/// (a row's bits in one word), so that a query skips empty cells, and a query away from every
/// entry stops after a few word tests. It visits the entries in the order [`Grid::for_each_within`]
/// would (rows, then columns, then insertion).
#[derive(Clone, Debug)]
pub struct FrameGrid {
    /// Cell side in elmos: [`CELL`], doubled as often as a row needs to fit in a mask.
    cell: f32,
    /// 1 / `cell`: a power of two, so multiplying by it is exactly dividing by `cell`.
    inv_cell: f32,
    columns: usize,
    rows: usize,
    cells: Vec<Vec<Entry>>,
    /// Bit `c` of `occupied[r]`: cell (c, r) has entries.
    occupied: Vec<u64>,
}

impl FrameGrid {
    pub fn new(width: f32, height: f32) -> Self {
        let mut cell = CELL;
        while (width / cell).ceil() + 1.0 > 64.0 {
            cell *= 2.0;
        }
        let columns = (width / cell).ceil().max(1.0) as usize + 1;
        let rows = (height / cell).ceil().max(1.0) as usize + 1;
        FrameGrid {
            cell,
            inv_cell: 1.0 / cell,
            columns,
            rows,
            cells: vec![Vec::new(); columns * rows],
            occupied: vec![0; rows],
        }
    }

    /// Column and row of (x, z), clamped to the grid: the cells of
    /// `((x / cell).max(0.0) as usize).min(columns - 1)`, with cheaper conversions.
    fn cell_of(&self, x: f32, z: f32) -> (usize, usize) {
        let clamp = |v: f32, n: usize| ((v * self.inv_cell) as i32).clamp(0, n as i32 - 1) as usize;
        (clamp(x, self.columns), clamp(z, self.rows))
    }

    /// Empties the grid (only the cells that hold entries are visited).
    pub fn clear(&mut self) {
        for r in 0..self.rows {
            let mut bits = std::mem::take(&mut self.occupied[r]);
            while bits != 0 {
                let c = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                self.cells[r * self.columns + c].clear();
            }
        }
    }

    #[inline]
    pub fn insert(&mut self, entry: Entry) {
        let (c, r) = self.cell_of(entry.pos.x, entry.pos.z);
        self.cells[r * self.columns + c].push(entry);
        self.occupied[r] |= 1 << c;
    }

    /// Removes one unit (searching the cell of `pos`, where it was inserted).
    pub fn remove(&mut self, id: UnitId, pos: Pos) {
        let (c, r) = self.cell_of(pos.x, pos.z);
        let cell = &mut self.cells[r * self.columns + c];
        cell.retain(|e| e.id != id);
        if cell.is_empty() {
            self.occupied[r] &= !(1 << c);
        }
    }

    /// The rows and the column mask of the cells a query of `radius` around `centre` looks at.
    fn window(&self, centre: Pos, radius: f32) -> (usize, usize, u64) {
        let (c0, r0) = self.cell_of(centre.x - radius, centre.z - radius);
        let (c1, r1) = self.cell_of(centre.x + radius, centre.z + radius);
        (r0, r1, columns_mask(c0, c1))
    }

    /// Whether some entry lies in a cell that a query of `radius` around `centre` would look at.
    pub fn any_near(&self, centre: Pos, radius: f32) -> bool {
        let (r0, r1, mask) = self.window(centre, radius);
        r0 <= r1 && self.occupied[r0..=r1].iter().any(|&bits| bits & mask != 0)
    }

    /// Calls `f` for every entry within `radius` of `centre`, with its distance.
    #[inline]
    pub fn for_each_within(&self, centre: Pos, radius: f32, mut f: impl FnMut(&Entry, f32)) {
        let (r0, r1, mask) = self.window(centre, radius);
        let r2 = radius * radius;
        for r in r0..=r1 {
            let mut bits = self.occupied[r] & mask;
            while bits != 0 {
                let c = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                for e in &self.cells[r * self.columns + c] {
                    let d2 = (e.pos.x - centre.x).powi(2) + (e.pos.z - centre.z).powi(2);
                    if d2 <= r2 {
                        f(e, d2.sqrt());
                    }
                }
            }
        }
    }

    /// Each occupied cell's entries, with the centre and the half side of the cell, in row order.
    pub fn for_each_cell(&self, mut f: impl FnMut(&[Entry], Pos, f32)) {
        let half = self.cell / 2.0;
        for r in 0..self.rows {
            let mut bits = self.occupied[r];
            while bits != 0 {
                let c = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let centre = Pos::new(
                    c as f32 * self.cell + half,
                    0.0,
                    r as f32 * self.cell + half,
                );
                f(&self.cells[r * self.columns + c], centre, half);
            }
        }
    }
}

/// Bits `c0..=c1` (none if `c0 > c1`); both below 64.
fn columns_mask(c0: usize, c1: usize) -> u64 {
    (u64::MAX >> (63 - c1)) & (u64::MAX << c0)
}

/// Where some entry of a set of [`FrameGrid`]s (of one shape) is near: for each `k` up to a
/// limit, a bit per cell telling whether an occupied cell lies within `k` cells of it along
/// both axes. A query whose cells all lie that close to its centre's cell finds nothing where
/// the bit is clear, which costs two conversions instead of a walk over the grids.
#[derive(Clone, Debug, Default)]
pub struct Presence {
    inv_cell: f32,
    columns: usize,
    rows: usize,
    /// Row `r` of level `k` at `levels[k * rows + r]`.
    levels: Vec<u64>,
    /// Queries of up to this many cells (radius / cell) are decided: the levels' count minus 2.
    decided: f32,
}

impl Presence {
    /// Presence in `grids` (all of one shape) up to `max_k` cells away.
    pub fn rebuild<'a>(&mut self, mut grids: impl Iterator<Item = &'a FrameGrid>, max_k: usize) {
        let Some(first) = grids.next() else {
            *self = Presence::default();
            return;
        };
        let (rows, columns) = (first.rows, first.columns);
        self.inv_cell = first.inv_cell;
        self.columns = columns;
        self.rows = rows;
        self.decided = max_k as f32 - 1.0;
        self.levels.resize((max_k + 1) * rows, 0);
        self.levels[..rows].copy_from_slice(&first.occupied);
        for g in grids {
            debug_assert_eq!((g.rows, g.columns), (rows, columns));
            for (m, &bits) in self.levels.iter_mut().zip(&g.occupied) {
                *m |= bits;
            }
        }
        let all = u64::MAX >> (64 - columns);
        for k in 1..=max_k {
            let (near, next) = self.levels[(k - 1) * rows..(k + 1) * rows].split_at_mut(rows);
            for r in 0..rows {
                let mut m = near[r];
                if r > 0 {
                    m |= near[r - 1];
                }
                if r + 1 < rows {
                    m |= near[r + 1];
                }
                next[r] = (m | m << 1 | m >> 1) & all;
            }
        }
    }

    /// True when a [`FrameGrid::for_each_within`] of `radius` around `centre` in one of the grids
    /// cannot find anything; false when it may.
    #[inline]
    pub fn none_near(&self, centre: Pos, radius: f32) -> bool {
        // The query's cells lie within ceil(radius / cell) of the centre's (one more covers the
        // rounding of `centre - radius`), at most the truncation plus 2; a NaN, negative or huge
        // radius is not decided here (nor anything before the first rebuild).
        let cells = radius * self.inv_cell;
        if !(cells >= 0.0 && cells < self.decided) {
            return false;
        }
        let k = cells as i32 as usize + 2;
        let clamp = |v: f32, n: usize| ((v * self.inv_cell) as i32).clamp(0, n as i32 - 1) as usize;
        let (c, r) = (clamp(centre.x, self.columns), clamp(centre.z, self.rows));
        self.levels[k * self.rows + r] & (1 << c) == 0
    }
}

//! Safe paths over the threat map: A* through cells where the moving group would not be inferior,
//! straightened where a straight line stays safe.

use super::*;

impl ThreatMap {
    /// A safe path for the units `group` from `from` to `to`: A* over the grid (8 neighbours, cost
    /// by distance) through cells where, were the group standing there, we would not be inferior.
    /// The start and goal cells are always allowed. The grid path is then straightened: waypoints
    /// are dropped where a straight line to a later one crosses only safe cells. Returns the
    /// waypoints after `from` (cell centres) ending with `to` itself, or `None` if every way is
    /// blocked.
    pub fn safe_path(
        &self,
        group: &[UnitId],
        from: Pos,
        to: Pos,
    ) -> Result<Option<Vec<Pos>>, ThreatError> {
        check_pos(from)?;
        check_pos(to)?;
        for &unit in group {
            if !self.units.contains_key(&unit) {
                return Err(ThreatError::UnknownUnit(unit));
            }
        }
        let (start, goal) = (self.cell_of(from), self.cell_of(to));
        let n = self.grid.cols * self.grid.rows;
        // Safety of a cell, computed when A* first looks at it: 0 unknown, 1 safe, 2 blocked.
        let mut safety = vec![0u8; n];
        let mut is_safe = |cell: Cell| -> bool {
            let i = self.grid.index(cell);
            if safety[i] == 0 {
                let centre = self.grid.centre(cell);
                let level = self
                    .with_group_at(group, centre)
                    .map(|w| w.compare_cell(cell))
                    .unwrap_or(ThreatLevel::Inferior);
                safety[i] = if level == ThreatLevel::Inferior { 2 } else { 1 };
            }
            safety[i] == 1
        };
        let (cw, ch) = (self.grid.cell_w, self.grid.cell_h);
        let heuristic = |c: Cell| -> f32 {
            let dx = (c.col as f32 - goal.col as f32) * cw;
            let dz = (c.row as f32 - goal.row as f32) * ch;
            (dx * dx + dz * dz).sqrt()
        };
        let mut best = vec![f32::INFINITY; n];
        let mut came_from = vec![usize::MAX; n];
        let mut open = BinaryHeap::new();
        best[self.grid.index(start)] = 0.0;
        open.push(Open {
            priority: heuristic(start),
            cost: 0.0,
            cell: start,
        });
        while let Some(Open { cost, cell, .. }) = open.pop() {
            let ci = self.grid.index(cell);
            if cost > best[ci] {
                continue;
            }
            if cell == goal {
                let mut cells = vec![goal];
                let mut i = ci;
                while came_from[i] != usize::MAX {
                    i = came_from[i];
                    cells.push(Cell {
                        col: i % self.grid.cols,
                        row: i / self.grid.cols,
                    });
                }
                cells.reverse(); // start .. goal
                let last = cells.len() - 1;
                let point = |k: usize| -> Pos {
                    match k {
                        0 => from,
                        k if k == last => to,
                        k => self.grid.centre(cells[k]),
                    }
                };
                // String pulling: from each kept point, go straight to the farthest later point
                // the straight line reaches through safe cells only.
                let mut path = Vec::new();
                let mut anchor = 0;
                while anchor < last {
                    let mut reach = anchor + 1;
                    while reach < last
                        && self.segment_is_safe(
                            point(anchor),
                            point(reach + 1),
                            start,
                            goal,
                            &mut is_safe,
                        )
                    {
                        reach += 1;
                    }
                    path.push(point(reach));
                    anchor = reach;
                }
                if path.is_empty() {
                    path.push(to);
                }
                return Ok(Some(path));
            }
            for next in self.grid.neighbourhood(cell) {
                if next == cell || (next != goal && !is_safe(next)) {
                    continue;
                }
                let dx = (next.col as f32 - cell.col as f32) * cw;
                let dz = (next.row as f32 - cell.row as f32) * ch;
                let step = cost + (dx * dx + dz * dz).sqrt();
                let ni = self.grid.index(next);
                if step < best[ni] {
                    best[ni] = step;
                    came_from[ni] = ci;
                    open.push(Open {
                        priority: step + heuristic(next),
                        cost: step,
                        cell: next,
                    });
                }
            }
        }
        Ok(None)
    }

    /// Does the straight line from `a` to `b` cross only cells `is_safe` accepts (or the start or
    /// goal cell)? Sampled at a quarter cell.
    fn segment_is_safe(
        &self,
        a: Pos,
        b: Pos,
        start: Cell,
        goal: Cell,
        is_safe: &mut impl FnMut(Cell) -> bool,
    ) -> bool {
        let step = self.grid.cell_w.min(self.grid.cell_h) / 4.0;
        let samples = (a.distance_2d(b) / step).ceil().max(1.0) as usize;
        (0..=samples).all(|k| {
            let t = k as f32 / samples as f32;
            let p = Pos::new(a.x + (b.x - a.x) * t, 0.0, a.z + (b.z - a.z) * t);
            let cell = self.grid.cell_of(p);
            cell == start || cell == goal || is_safe(cell)
        })
    }
}

/// An A* frontier entry, ordered so the heap pops the lowest priority first.
#[derive(Clone, Copy, Debug)]
pub(super) struct Open {
    pub(super) priority: f32,
    pub(super) cost: f32,
    pub(super) cell: Cell,
}

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other
            .priority
            .total_cmp(&self.priority)
            .then_with(|| other.cell.cmp(&self.cell))
    }
}

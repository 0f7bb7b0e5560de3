//! Path finding for ground units and ships: the engine's units walk around a lake (or sail around
//! a headland) to reach a goal on the other side, where a straight line would leave them standing
//! at the shore.
//!
//! The cells are the height field's samples, the same ones [`SimMap::suits`] reads for every step:
//! a cell is open to a unit type when its water depth is within the type's limits and, for a ground
//! unit, its slope no steeper than the type's `max_slope` (a cliff). Types with the same limits
//! share one [`Passability`]. A route is planned with A* over the open cells (eight
//! neighbours; a diagonal only where both cells beside it are open, so no corner is cut), smoothed
//! by dropping every waypoint the unit can see past, and ends at the goal, or at the open cell
//! nearest to it that the unit can reach.

use super::map::SimMap;
use braiin_ai::game::{Pos, UnitDef};
use braiin_ai::game_file::HeightField;
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap, VecDeque};

/// Which cells of the height field a unit type may stand on, and which of them are connected.
#[derive(Clone, Debug)]
pub struct Passability {
    step: f32,
    columns: usize,
    rows: usize,
    /// Connected region of each open cell (`None`: closed).
    region: Vec<Option<u32>>,
    /// Whether any cell is closed (else every straight line is clear).
    any_closed: bool,
}

/// A unit's planned way to its goal: the goal it was planned for and the points still to pass,
/// the last one the goal itself or the reachable point nearest to it.
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    pub goal: Pos,
    pub waypoints: VecDeque<Pos>,
}

/// A goal that moved at most this share of a cell from the one a route was planned for keeps it.
const REPLAN_SHARE: f32 = 1.0;

impl Passability {
    /// The cells of `heights` open to units that `fits` lets stand at a water depth and a slope
    /// (1 − the ground normal's height at the cell's centre).
    pub fn new(heights: &HeightField, fits: impl Fn(f32, f32) -> bool) -> Self {
        let (columns, rows) = (heights.columns, heights.rows);
        let open: Vec<bool> = heights
            .heights
            .iter()
            .enumerate()
            .map(|(c, &h)| {
                let (x, z) = (
                    ((c % columns) as f32 + 0.5) * heights.step,
                    ((c / columns) as f32 + 0.5) * heights.step,
                );
                let slope = heights.slope(x, z).map_or(0.0, |(s, _)| s);
                fits((-h).max(0.0), slope)
            })
            .collect();
        let mut region = vec![None; open.len()];
        let mut next = 0u32;
        for start in 0..open.len() {
            if !open[start] || region[start].is_some() {
                continue;
            }
            region[start] = Some(next);
            let mut queue = VecDeque::from([start]);
            while let Some(c) = queue.pop_front() {
                for n in neighbours(c, columns, rows, &open) {
                    if region[n].is_none() {
                        region[n] = Some(next);
                        queue.push_back(n);
                    }
                }
            }
            next += 1;
        }
        Passability {
            step: heights.step,
            columns,
            rows,
            any_closed: open.iter().any(|o| !o),
            region,
        }
    }

    /// Elmos a cell is wide.
    pub fn step(&self) -> f32 {
        self.step
    }

    fn cell(&self, p: Pos) -> usize {
        let index = |v: f32, n: usize| ((v / self.step) as usize).min(n.saturating_sub(1));
        index(p.z, self.rows) * self.columns + index(p.x, self.columns)
    }

    fn centre(&self, c: usize) -> Pos {
        let (i, j) = (c % self.columns, c / self.columns);
        Pos::new(
            (i as f32 + 0.5) * self.step,
            0.0,
            (j as f32 + 0.5) * self.step,
        )
    }

    fn open(&self, c: usize) -> bool {
        self.region.get(c).is_some_and(Option::is_some)
    }

    /// Whether every cell the segment from `a` to `b` crosses is open (sampled at a quarter of a
    /// cell).
    pub fn line_clear(&self, a: Pos, b: Pos) -> bool {
        if !self.any_closed {
            return true;
        }
        let d = a.distance_2d(b);
        let samples = (d / (self.step / 4.0)).ceil().max(1.0) as usize;
        (0..=samples).all(|k| {
            let t = k as f32 / samples as f32;
            self.open(self.cell(Pos::new(a.x + (b.x - a.x) * t, 0.0, a.z + (b.z - a.z) * t)))
        })
    }

    /// The way from `from` to `goal`: empty when the straight line is clear, else the smoothed
    /// waypoints ending at `goal` (or, when it cannot be reached, at the centre of the reachable
    /// cell nearest to it). `None` when `from` is on a closed cell (a ship on its yard's shore),
    /// where any step is allowed and the straight line is the best guess.
    pub fn route(&self, from: Pos, goal: Pos) -> Option<VecDeque<Pos>> {
        if self.line_clear(from, goal) {
            return Some(VecDeque::new());
        }
        let start = self.cell(from);
        let region = self.region[start]?;
        let goal_cell = self.cell(goal);
        let (target, reachable) = if self.region[goal_cell] == Some(region) {
            (goal_cell, true)
        } else {
            let nearest = (0..self.region.len())
                .filter(|&c| self.region[c] == Some(region))
                .min_by(|&a, &b| {
                    self.centre(a)
                        .distance_2d(goal)
                        .total_cmp(&self.centre(b).distance_2d(goal))
                        .then(a.cmp(&b))
                })?;
            (nearest, false)
        };
        let cells = self.a_star(start, target)?;
        let mut points: Vec<Pos> = cells.iter().skip(1).map(|&c| self.centre(c)).collect();
        let end = if reachable { goal } else { self.centre(target) };
        match points.last_mut() {
            Some(last) => *last = end,
            None => points.push(end),
        }
        // Keep only the points that cannot be seen past.
        let mut smoothed = VecDeque::new();
        let mut at = from;
        let mut i = 0;
        while i < points.len() {
            let farthest = (i..points.len())
                .rev()
                .find(|&j| self.line_clear(at, points[j]))
                .unwrap_or(i);
            at = points[farthest];
            smoothed.push_back(at);
            i = farthest + 1;
        }
        Some(smoothed)
    }

    /// The cells from `start` to `target` (both included), by A* with the octile distance.
    fn a_star(&self, start: usize, target: usize) -> Option<Vec<usize>> {
        let xy = |c: usize| ((c % self.columns) as i64, (c / self.columns) as i64);
        // Costs in thousandths of a cell, so that the heap orders integers.
        let h = |c: usize| {
            let ((x, z), (tx, tz)) = (xy(c), xy(target));
            let (dx, dz) = ((x - tx).abs(), (z - tz).abs());
            1000 * dx.max(dz) + 414 * dx.min(dz)
        };
        let mut cost = vec![i64::MAX; self.region.len()];
        let mut from = vec![usize::MAX; self.region.len()];
        let mut heap = BinaryHeap::new();
        cost[start] = 0;
        heap.push(Reverse((h(start), start)));
        let open: Vec<bool> = self.region.iter().map(Option::is_some).collect();
        while let Some(Reverse((_, c))) = heap.pop() {
            if c == target {
                let mut way = vec![c];
                let mut at = c;
                while at != start {
                    at = from[at];
                    way.push(at);
                }
                way.reverse();
                return Some(way);
            }
            for n in neighbours(c, self.columns, self.rows, &open) {
                let diagonal = xy(n).0 != xy(c).0 && xy(n).1 != xy(c).1;
                let next = cost[c] + if diagonal { 1414 } else { 1000 };
                if next < cost[n] {
                    cost[n] = next;
                    from[n] = c;
                    heap.push(Reverse((next + h(n), n)));
                }
            }
        }
        None
    }
}

/// The open cells next to `c`: the four beside it, and the four diagonal ones whose two cells
/// beside both `c` and them are open too.
fn neighbours<'a>(
    c: usize,
    columns: usize,
    rows: usize,
    open: &'a [bool],
) -> impl Iterator<Item = usize> + 'a {
    let (i, j) = ((c % columns) as i64, (c / columns) as i64);
    let at = move |di: i64, dj: i64| {
        let (x, z) = (i + di, j + dj);
        (x >= 0 && z >= 0 && x < columns as i64 && z < rows as i64)
            .then(|| z as usize * columns + x as usize)
            .filter(|&n| open[n])
    };
    let open_at = move |di, dj| at(di, dj).is_some();
    [
        (1, 0),
        (-1, 0),
        (0, 1),
        (0, -1),
        (1, 1),
        (1, -1),
        (-1, 1),
        (-1, -1),
    ]
    .into_iter()
    .filter(move |&(di, dj)| di == 0 || dj == 0 || (open_at(di, 0) && open_at(0, dj)))
    .filter_map(move |(di, dj)| at(di, dj))
}

/// The passability of every unit type that walks or sails, by its water depth and slope limits.
#[derive(Clone, Debug, Default)]
pub struct PathMaps {
    /// Index into `classes` by def id - 1 (`None`: flies, hovers, or does not move).
    class_of: Vec<Option<usize>>,
    classes: Vec<Passability>,
}

impl PathMaps {
    /// The classes of `defs` (in def id order) on `map`; none on a map without heights.
    pub fn new<'a>(map: &SimMap, defs: impl Iterator<Item = &'a UnitDef>) -> Self {
        let Some(heights) = map.heights.as_ref().filter(|h| h.step > 0.0) else {
            return PathMaps::default();
        };
        let mut by_limits: BTreeMap<(u32, Option<u32>, u32), usize> = BTreeMap::new();
        let mut classes = Vec::new();
        let class_of = defs
            .map(|d| {
                if d.can_fly || d.can_hover || !d.can_move || d.speed <= 0.0 {
                    return None;
                }
                let key = (
                    d.min_water_depth.to_bits(),
                    d.max_water_depth.map(f32::to_bits),
                    d.max_slope.to_bits(),
                );
                let class = *by_limits.entry(key).or_insert_with(|| {
                    // Ships float: the sea floor's slope does not stop them.
                    let climbs = |slope: f32| {
                        d.max_slope <= 0.0 || d.min_water_depth > 0.0 || slope <= d.max_slope
                    };
                    classes.push(Passability::new(heights, |depth, slope| {
                        d.fits_depth(depth) && climbs(slope)
                    }));
                    classes.len() - 1
                });
                // A class with every cell open needs no routes.
                classes[class].any_closed.then_some(class)
            })
            .collect();
        PathMaps { class_of, classes }
    }

    /// The passability units of `def_index` (def id - 1) move by, if they need routes.
    pub fn of(&self, def_index: usize) -> Option<&Passability> {
        self.class_of
            .get(def_index)
            .copied()
            .flatten()
            .map(|c| &self.classes[c])
    }
}

impl Route {
    /// Whether this route still serves `goal`.
    pub fn serves(&self, goal: Pos, step: f32) -> bool {
        self.goal.distance_2d(goal) <= step * REPLAN_SHARE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 10 × 10 field of 64-elmo cells with a wall of water from z = 0 to z = 7 at column 5.
    fn walled() -> HeightField {
        let (columns, rows) = (10, 10);
        let heights = (0..rows)
            .flat_map(|j| (0..columns).map(move |i| if i == 5 && j < 8 { -50.0 } else { 10.0 }))
            .collect();
        HeightField {
            step: 64.0,
            columns,
            rows,
            heights,
        }
    }

    fn land(depth: f32, _slope: f32) -> bool {
        depth <= 20.0
    }

    #[test]
    fn a_clear_line_needs_no_waypoints() {
        let p = Passability::new(&walled(), land);
        let route = p.route(Pos::new(32.0, 0.0, 32.0), Pos::new(32.0, 0.0, 600.0));
        assert_eq!(route, Some(VecDeque::new()));
    }

    #[test]
    fn the_way_round_a_wall_passes_its_open_end_and_every_leg_is_clear() {
        let p = Passability::new(&walled(), land);
        let (from, goal) = (Pos::new(100.0, 0.0, 100.0), Pos::new(600.0, 0.0, 100.0));
        assert!(!p.line_clear(from, goal));
        let route = p.route(from, goal).expect("a route");
        assert_eq!(route.back(), Some(&goal));
        // It goes round the wall's end at z >= 8 cells.
        assert!(route.iter().any(|w| w.z >= 8.0 * 64.0), "{route:?}");
        let mut at = from;
        for &w in &route {
            assert!(p.line_clear(at, w), "leg {at:?} -> {w:?} crosses water");
            at = w;
        }
    }

    #[test]
    fn an_unreachable_goal_ends_the_route_at_the_nearest_reachable_cell() {
        // A closed ring of water round the goal's cell.
        let mut h = walled();
        h.heights = vec![10.0; 100];
        for (i, j) in [
            (6, 6),
            (7, 6),
            (8, 6),
            (6, 7),
            (8, 7),
            (6, 8),
            (7, 8),
            (8, 8),
        ] {
            h.heights[j * 10 + i] = -50.0;
        }
        let p = Passability::new(&h, land);
        let goal = Pos::new(7.5 * 64.0, 0.0, 7.5 * 64.0);
        let route = p.route(Pos::new(32.0, 0.0, 32.0), goal).expect("a route");
        let end = *route.back().expect("a waypoint");
        assert!(end.distance_2d(goal) <= 2.0 * 64.0, "{end:?}");
        assert!(p.open(p.cell(end)));
    }

    #[test]
    fn a_ridge_too_steep_to_climb_is_walked_round() {
        // Column 5 stands 200 elmos high from z = 0 to z = 7 cells: the cells either side of it
        // slope by 0.46.
        let mut h = walled();
        for (c, height) in h.heights.iter_mut().enumerate() {
            *height = if c % 10 == 5 && c / 10 < 8 {
                200.0
            } else {
                0.0
            };
        }
        let (from, goal) = (Pos::new(100.0, 0.0, 100.0), Pos::new(600.0, 0.0, 100.0));
        let climber = Passability::new(&h, |_, slope| slope <= 0.5);
        assert_eq!(climber.route(from, goal), Some(VecDeque::new()));
        let kbot = Passability::new(&h, |_, slope| slope <= 0.3);
        let route = kbot.route(from, goal).expect("a route");
        assert!(route.iter().any(|w| w.z >= 8.0 * 64.0), "{route:?}");
    }

    #[test]
    fn ships_route_through_water_only() {
        let p = Passability::new(&walled(), |depth, _| depth >= 30.0);
        let route = p.route(
            Pos::new(5.5 * 64.0, 0.0, 32.0),
            Pos::new(5.5 * 64.0, 0.0, 7.5 * 64.0),
        );
        assert_eq!(route, Some(VecDeque::new()));
        // From land there is no route (any step is allowed there).
        assert_eq!(
            p.route(Pos::new(32.0, 0.0, 32.0), Pos::new(5.5 * 64.0, 0.0, 32.0)),
            None
        );
    }
}

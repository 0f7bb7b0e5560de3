//! The simulated map: its size, metal spots, start positions and terrain (heights, water, wind,
//! tide, geothermal vents).

use crate::testgame::{
    layout, terrain_elmos_at, MapLayout, MapSpec, ENGINE_SPOT_METAL_PER_SECOND, SQUARE_SIZE,
};
use braiin_ai::game::{Pos, UnitDef};
use braiin_ai::game_file::{HeightField, HEIGHT_STEP};
use serde::{Deserialize, Serialize};

/// A metal spot and how rich it is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetalSpot {
    pub pos: Pos,
    /// Metal per second an extractor of depth 0.001 (TA's standard `extractsmetal`) yields here.
    pub metal: f32,
}

/// The map a simulated game is played on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimMap {
    /// Width (x) and height (z) in elmos.
    pub width: f32,
    pub height: f32,
    pub metal_spots: Vec<MetalSpot>,
    /// One per team, in team order.
    pub start_positions: Vec<Pos>,
    /// The ground's height (water where it is below 0); `None`: flat land at height 0.
    #[serde(default)]
    pub heights: Option<HeightField>,
    /// The wind's range (energy per second of a generator taking all of it).
    #[serde(default)]
    pub min_wind: f32,
    #[serde(default)]
    pub max_wind: f32,
    /// The wind's strength from each frame on (frame, strength), in frame order; empty: the
    /// wind blows the middle of its range all game. The engine's wind wanders at random; a
    /// schedule replays one game's (see `braiin fidelity`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub wind_schedule: Vec<(i32, f32)>,
    /// Energy per second of a tidal generator of factor 1.
    #[serde(default)]
    pub tidal_strength: f32,
    /// Geothermal vents: the only sites of buildings that need one.
    #[serde(default)]
    pub geo_vents: Vec<Pos>,
}

/// Extraction depth the spots' `metal` figure is given for.
pub const STANDARD_EXTRACTION: f32 = 0.001;

/// Why a map cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error(transparent)]
    Layout(#[from] std::io::Error),
    #[error("{teams} teams but the map has {starts} start positions")]
    TooManyTeams { teams: usize, starts: usize },
}

impl SimMap {
    /// The layout of the real-engine test map of `size_squares` squares (start positions near the
    /// corners, four spots around each, four contested ones), each spot yielding what one
    /// extractor makes there in the engine. The seed chooses the start positions as the match
    /// runner does for real matches: a duel is played across one of the two diagonals, and the
    /// seed picks the diagonal and who starts where.
    pub fn test_map(size_squares: u32, teams: usize, seed: u64) -> Result<Self, MapError> {
        let spec = MapSpec {
            size: size_squares,
            seed: 0,
        };
        let info = layout(&spec)?;
        let starts = &info.start_positions;
        if teams > starts.len() {
            return Err(MapError::TooManyTeams {
                teams,
                starts: starts.len(),
            });
        }
        let mut order: Vec<usize> = (0..starts.len()).collect();
        if teams == 2 && starts.len() >= 4 {
            // Starts 0/1 and 2/3 face each other across the map.
            let pair = if seed % 2 == 0 { [0, 1] } else { [2, 3] };
            order = if (seed / 2) % 2 == 0 {
                pair.to_vec()
            } else {
                vec![pair[1], pair[0]]
            };
        } else {
            order.rotate_left((seed % starts.len() as u64) as usize);
        }
        let side = info.size_squares as f32 * SQUARE_SIZE;
        Ok(SimMap {
            width: side,
            height: side,
            metal_spots: info
                .metal_spots
                .iter()
                .map(|&(x, z)| MetalSpot {
                    pos: Pos::new(x, 0.0, z),
                    metal: ENGINE_SPOT_METAL_PER_SECOND,
                })
                .collect(),
            start_positions: order
                .into_iter()
                .take(teams.max(1))
                .map(|i| Pos::new(starts[i].0, 0.0, starts[i].1))
                .collect(),
            heights: Some(test_map_heights(&spec, &info, side)),
            min_wind: 0.0,
            max_wind: 0.0,
            wind_schedule: Vec::new(),
            tidal_strength: 0.0,
            geo_vents: Vec::new(),
        })
    }

    /// The ground's height at (x, z): the nearest sample of the height field, 0 without one.
    pub fn height_at(&self, x: f32, z: f32) -> f32 {
        self.heights
            .as_ref()
            .and_then(|h| h.at(x, z))
            .unwrap_or(0.0)
    }

    /// Water depth at (x, z): positive under water, negative on land (minus the height).
    pub fn depth_at(&self, x: f32, z: f32) -> f32 {
        -self.height_at(x, z)
    }

    /// Whether a unit of `def` may stand or be built at (x, z): aircraft and hovercraft anywhere,
    /// others where the water depth is within their limits (ships and water buildings need their
    /// `min_water_depth`, land units and buildings no more than their `max_water_depth`).
    pub fn suits(&self, def: &UnitDef, x: f32, z: f32) -> bool {
        if def.can_fly || def.can_hover {
            return true;
        }
        // The engine compares the water's depth, 0 on land.
        def.fits_depth(self.depth_at(x, z).max(0.0))
    }

    /// Whether some sample of the height field within `radius` of `near` lies under at least
    /// `depth` of water (never without a height field).
    pub fn any_depth_within(&self, near: Pos, radius: f32, depth: f32) -> bool {
        let Some(h) = self.heights.as_ref().filter(|h| h.step > 0.0) else {
            return false;
        };
        let cells = |v: f32, n: usize| {
            let lo = ((v - radius) / h.step - 1.0).floor().max(0.0) as usize;
            let hi = (((v + radius) / h.step + 1.0).ceil().max(0.0) as usize).min(n);
            lo..hi
        };
        cells(near.z, h.rows).any(|j| {
            cells(near.x, h.columns).any(|i| {
                h.heights
                    .get(j * h.columns + i)
                    .is_some_and(|&height| -height >= depth)
            })
        })
    }

    /// Energy per second a wind generator taking at most `cap` makes on average here: the mean of
    /// the map's wind range, capped (the engine's wind changes at random within the range; the
    /// world blows the mean all the time).
    pub fn mean_wind(&self, cap: f32) -> f32 {
        ((self.min_wind + self.max_wind) / 2.0).clamp(0.0, cap.max(0.0))
    }

    /// The wind's strength at `frame`: the schedule's, else the middle of the range.
    pub fn wind_at(&self, frame: i32) -> f32 {
        let i = self.wind_schedule.partition_point(|&(f, _)| f <= frame);
        match i.checked_sub(1) {
            Some(last) => self.wind_schedule[last].1.max(0.0),
            None => self
                .wind_schedule
                .first()
                .map_or(self.mean_wind(f32::INFINITY), |&(_, w)| w.max(0.0)),
        }
    }

    pub fn contains(&self, pos: Pos) -> bool {
        pos.x >= 0.0 && pos.z >= 0.0 && pos.x <= self.width && pos.z <= self.height
    }

    pub fn clamp(&self, pos: Pos) -> Pos {
        Pos::new(
            pos.x.clamp(0.0, self.width),
            pos.y,
            pos.z.clamp(0.0, self.height),
        )
    }
}

/// The generated terrain of a test map sampled as brAIIn's game file samples the engine's ground:
/// every [`HEIGHT_STEP`] elmos, at the centres of the steps, from the nearest of the map's
/// vertices (8 elmos apart; only those are computed).
fn test_map_heights(spec: &MapSpec, info: &MapLayout, side: f32) -> HeightField {
    let count = ((side / HEIGHT_STEP).ceil() as usize).max(1);
    let last = spec.size as f32 * SQUARE_SIZE;
    let vertex = |v: f32| ((v / SQUARE_SIZE).round() * SQUARE_SIZE).min(last);
    let points: Vec<(f32, f32)> = (0..count * count)
        .map(|k| {
            let (i, j) = (k % count, k / count);
            (
                vertex((i as f32 + 0.5) * HEIGHT_STEP),
                vertex((j as f32 + 0.5) * HEIGHT_STEP),
            )
        })
        .collect();
    HeightField {
        step: HEIGHT_STEP,
        columns: count,
        rows: count,
        heights: terrain_elmos_at(spec, info, &points),
    }
}

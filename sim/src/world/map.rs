//! The simulated map: its size, metal spots and start positions.

use crate::testgame::{layout, MapSpec, SPOT_METAL_PER_SECOND, SQUARE_SIZE};
use braiin_ai::game::Pos;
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
        let info = layout(&MapSpec {
            size: size_squares,
            seed: 0,
        })?;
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
                    metal: SPOT_METAL_PER_SECOND,
                })
                .collect(),
            start_positions: order
                .into_iter()
                .take(teams.max(1))
                .map(|i| Pos::new(starts[i].0, 0.0, starts[i].1))
                .collect(),
        })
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

//! The test game as both hosts know it: its name, and the layout of the maps generated for it (start
//! positions and metal spots). The real-engine harness writes the game and map files from these facts;
//! the frame-stepped world plays on the same layout.

use serde::{Deserialize, Serialize};
use std::io;

/// The game's name in modinfo. It contains "BA" on purpose: KAIK only plays games whose archive or
/// name contains one of the names it supports.
pub const GAME_NAME: &str = "BraiinBA";
pub const GAME_VERSION: &str = "1";

/// The game's full name as the engine knows it (start script `GameType`).
pub fn game_type() -> String {
    format!("{GAME_NAME} {GAME_VERSION}")
}

/// Elmos per map square.
pub const SQUARE_SIZE: f32 = 8.0;
/// Elmos per metal-map cell (two squares).
pub const METAL_CELL: f32 = 16.0;
/// Target income of one extractor on one spot, in metal per second.
pub const SPOT_METAL_PER_SECOND: f32 = 2.0;

/// What to generate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapSpec {
    /// Side length in map squares (a multiple of 128).
    pub size: u32,
    /// Seed of the relief.
    pub seed: u64,
}

impl Default for MapSpec {
    fn default() -> Self {
        MapSpec { size: 256, seed: 0 }
    }
}

impl MapSpec {
    /// The map's name as the engine and start scripts know it.
    pub fn name(&self) -> String {
        if self.seed == 0 {
            format!("BraiinMap_{}", self.size)
        } else {
            format!("BraiinMap_{}_{}", self.size, self.seed)
        }
    }
}

/// A generated map: where it is and what it holds (positions in elmos, x then z).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapLayout {
    pub name: String,
    pub size_squares: u32,
    pub start_positions: Vec<(f32, f32)>,
    pub metal_spots: Vec<(f32, f32)>,
}

impl MapLayout {
    pub fn size_elmos(&self) -> f32 {
        self.size_squares as f32 * SQUARE_SIZE
    }
}

/// The map's layout: four start positions near the corners, four metal spots around each, and four
/// contested spots around the centre (20 spots).
pub fn layout(spec: &MapSpec) -> Result<MapLayout, io::Error> {
    if spec.size == 0 || spec.size % 128 != 0 || spec.size > 1024 {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "map size {} is not a multiple of 128 between 128 and 1024",
                spec.size
            ),
        ));
    }
    let side = spec.size as f32 * SQUARE_SIZE;
    let margin = (side * 0.15).max(200.0);
    let starts = vec![
        (margin, margin),
        (side - margin, side - margin),
        (side - margin, margin),
        (margin, side - margin),
    ];
    let centre = side / 2.0;
    let mut spots = Vec::new();
    for &(x, z) in &starts {
        // towards the centre of the map on both axes, and one on the far sides of the start
        let dx = if x < centre { 1.0 } else { -1.0 };
        let dz = if z < centre { 1.0 } else { -1.0 };
        for (ox, oz) in [(160.0, 0.0), (0.0, 160.0), (-120.0, -120.0), (150.0, 150.0)] {
            spots.push(snap_to_metal_cells(x + dx * ox, z + dz * oz));
        }
    }
    let mid = side * 0.18;
    for (ox, oz) in [(-mid, 0.0), (mid, 0.0), (0.0, -mid), (0.0, mid)] {
        spots.push(snap_to_metal_cells(centre + ox, centre + oz));
    }
    Ok(MapLayout {
        name: spec.name(),
        size_squares: spec.size,
        start_positions: starts,
        metal_spots: spots,
    })
}

fn snap_to_metal_cells(x: f32, z: f32) -> (f32, f32) {
    (
        (x / METAL_CELL).round() * METAL_CELL,
        (z / METAL_CELL).round() * METAL_CELL,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_has_four_starts_and_twenty_spots_inside_the_map() {
        let info = layout(&MapSpec::default()).unwrap();
        assert_eq!(info.start_positions.len(), 4);
        assert_eq!(info.metal_spots.len(), 20);
        let side = info.size_elmos();
        for &(x, z) in info.start_positions.iter().chain(&info.metal_spots) {
            assert!(
                x > 50.0 && x < side - 50.0 && z > 50.0 && z < side - 50.0,
                "{x},{z}"
            );
        }
    }

    #[test]
    fn sizes_must_be_multiples_of_128() {
        assert!(layout(&MapSpec { size: 200, seed: 0 }).is_err());
        assert!(layout(&MapSpec { size: 384, seed: 0 }).is_ok());
    }
}

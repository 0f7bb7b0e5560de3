//! Worlds of any game the engine runs: a [`WorldConfig`] from a game file (`braiin dump-game`),
//! and each team's side (its start commander).

use super::defs::{TableError, UnitTable, UnitType};
use super::map::{MetalSpot, SimMap, STANDARD_EXTRACTION};
use super::{Seat, WorldConfig, WorldError, FRAMES_PER_SECOND};
use crate::economy::Res;
use crate::testgame::SPOT_METAL_PER_SECOND;
use braiin_ai::game::{Pos, UnitDefId};
use braiin_ai::game_file::GameFile;

/// Why a game file cannot make a world.
#[derive(Debug, thiserror::Error)]
pub enum GameSetupError {
    #[error("the game file's unit defs: {0}")]
    Units(#[from] TableError),
    #[error(
        "the game file has no commander (a unit def with the commander flag starts each team)"
    )]
    NoCommander,
    #[error("the game file's map is {width} × {height} elmos; the world needs a map of some size")]
    EmptyMap { width: f32, height: f32 },
    #[error("the game file's start position ({x}, {z}) is off its {width} × {height} map")]
    StartOffMap {
        x: f32,
        z: f32,
        width: f32,
        height: f32,
    },
    #[error("a game of a game file has 1 or 2 players (the file holds one start position, the second is its mirror image), not {0}")]
    Players(usize),
}

impl WorldConfig {
    /// A game of `file`: its unit defs (ids the engine's dense 1..N), its map (size, metal spots,
    /// height field, wind, tide, geothermal vents) and its start resources, 20 game minutes.
    ///
    /// The file holds only the start position of the team that wrote it; a second player starts
    /// at the point opposite it through the map's centre, and the seed's parity picks who starts
    /// where. The vents are the ones the writing team saw at start plus their mirror images. Each
    /// team starts with the file's resources; its storage is the file's less what the start
    /// commander adds (the world adds that when the commander is finished).
    pub fn from_game_file(
        file: &GameFile,
        seed: u64,
        players: Vec<Seat>,
    ) -> Result<Self, GameSetupError> {
        if players.is_empty() || players.len() > 2 {
            return Err(GameSetupError::Players(players.len()));
        }
        let units = UnitTable::from_defs(&file.unit_defs)?;
        let commander = units
            .start_commanders()
            .first()
            .map(|t| (t.def.metal_storage, t.def.energy_storage))
            .ok_or(GameSetupError::NoCommander)?;
        let info = &file.map.info;
        let (width, height) = (info.width, info.height);
        if !(width > 0.0 && height > 0.0) {
            return Err(GameSetupError::EmptyMap { width, height });
        }
        let start = info.start_pos;
        if !(start.x >= 0.0 && start.z >= 0.0 && start.x <= width && start.z <= height) {
            return Err(GameSetupError::StartOffMap {
                x: start.x,
                z: start.z,
                width,
                height,
            });
        }
        let mirror = |p: Pos| Pos::new(width - p.x, p.y, height - p.z);
        let mut starts = vec![start, mirror(start)];
        if seed % 2 == 1 {
            starts.swap(0, 1);
        }
        starts.truncate(players.len());
        let mut geo_vents = info.geo_vents.clone();
        for v in &info.geo_vents {
            let m = mirror(*v);
            if geo_vents.iter().all(|g| g.distance_2d(m) > 1.0) {
                geo_vents.push(m);
            }
        }
        // What an extractor makes there: the engine's own sum over the metal map where the file
        // has it, else the spot query's estimate (its y), which our maps showed 20% too high.
        let yields =
            (info.spot_yields.len() == info.metal_spots.len()).then_some(&info.spot_yields);
        let metal_spots = info
            .metal_spots
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let per_depth = yields.map_or(p.y, |y| y[i]);
                MetalSpot {
                    pos: Pos::new(p.x, 0.0, p.z),
                    metal: if per_depth.is_finite() && per_depth > 0.0 {
                        per_depth * STANDARD_EXTRACTION
                    } else {
                        SPOT_METAL_PER_SECOND
                    },
                }
            })
            .collect();
        let heights = (!file.map.heights.heights.is_empty()).then(|| file.map.heights.clone());
        let map = SimMap {
            width,
            height,
            metal_spots,
            start_positions: starts,
            heights,
            min_wind: info.min_wind,
            max_wind: info.max_wind,
            wind_schedule: Vec::new(),
            tidal_strength: info.tidal_strength,
            geo_vents,
        };
        let (m, e) = (&file.start.metal, &file.start.energy);
        let finite = |v: f32| if v.is_finite() { v.max(0.0) } else { 0.0 } as f64;
        Ok(WorldConfig {
            seed,
            map,
            units,
            max_frames: 20 * 60 * FRAMES_PER_SECOND,
            game_name: file.game.name.clone(),
            start: Res::new(finite(m.current), finite(e.current)),
            storage: Res::new(
                finite(m.storage - commander.0),
                finite(e.storage - commander.1),
            ),
            players,
        })
    }
}

/// Each seat's start commander (see [`Seat::side`]).
pub(super) fn side_commanders(
    units: &UnitTable,
    seats: &[Seat],
) -> Result<Vec<UnitDefId>, WorldError> {
    let starts: Vec<&UnitType> = units.start_commanders();
    if starts.is_empty() {
        return Err(WorldError::NoCommander);
    }
    seats
        .iter()
        .enumerate()
        .map(|(team, seat)| match &seat.side {
            None => Ok(starts[team % starts.len()].def.id),
            Some(side) => {
                let side = side.trim();
                let by_index = side.parse::<usize>().ok().and_then(|i| starts.get(i));
                let by_name = units
                    .by_name(side)
                    .filter(|t| t.def.is_commander)
                    .or_else(|| by_index.copied());
                by_name
                    .map(|t| t.def.id)
                    .ok_or_else(|| WorldError::UnknownSide {
                        team,
                        side: side.to_string(),
                        sides: starts
                            .iter()
                            .enumerate()
                            .map(|(i, t)| format!("{i}: {}", t.def.name))
                            .collect::<Vec<_>>()
                            .join(", "),
                    })
            }
        })
        .collect()
}

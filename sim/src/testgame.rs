//! The test game as both hosts know it, and the maps the project generates for games: their name,
//! kinds and layouts (start positions, metal spots, geothermal vents, lakes and islands, wind and
//! tide). The real-engine harness writes the game and map files from these facts; the frame-stepped
//! world plays on the same layout.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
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
/// Target income of one extractor on one spot, in metal per second: what the map writer values
/// the metal map for, and what the engine's metal spot query estimates.
pub const SPOT_METAL_PER_SECOND: f32 = 2.0;
/// What one extractor really makes on a spot of our generated maps in the engine, in metal per
/// second: the metal map summed by the engine's extraction rule (brAIIn reads it as
/// `MapInfo::spot_yields`, 1,670 per unit of extraction depth; the engine test
/// `the_world_plays_the_test_games_scripted_opening_as_the_engine_does` checks it). The world's
/// built-in test map yields this.
pub const ENGINE_SPOT_METAL_PER_SECOND: f32 = 1.67;
pub const MIN_HEIGHT: f32 = 20.0;
pub const MAX_HEIGHT: f32 = 220.0;

/// Elmos of water over a lake's floor and over the open sea.
pub const LAKE_DEPTH: f32 = 60.0;
pub const SEA_DEPTH: f32 = 100.0;
/// Width of an island's shore, from the open sea up to its land, in elmos.
pub const SHORE: f32 = 150.0;
/// Radius of the flat ground around a geothermal vent, in elmos.
pub const VENT_FLAT: f32 = 60.0;

/// What kind of map to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MapKind {
    /// The test game's map: hills, no water, no geothermal vents.
    #[default]
    Plain,
    /// The same relief with a geothermal vent at each start and one in the centre; windy.
    Land,
    /// Land with four lakes between neighbouring corners (ships fit), vents as on land; wind and
    /// tidal power.
    Lakes,
    /// An island at each corner and one in the centre in a deep sea; vents on the islands.
    Island,
    /// The land map's starts, spots and vents on ground of one height: for fights that terrain
    /// should not decide (`braiin fidelity --combat`).
    Flat,
}

impl MapKind {
    pub const ALL: [MapKind; 5] = [
        MapKind::Plain,
        MapKind::Land,
        MapKind::Lakes,
        MapKind::Island,
        MapKind::Flat,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            MapKind::Plain => "plain",
            MapKind::Land => "land",
            MapKind::Lakes => "lakes",
            MapKind::Island => "island",
            MapKind::Flat => "flat",
        }
    }

    /// The SMF height range (elmos of 0 and 0xffff in the height map).
    pub fn height_range(self) -> (f32, f32) {
        match self {
            MapKind::Plain | MapKind::Land | MapKind::Flat => (MIN_HEIGHT, MAX_HEIGHT),
            MapKind::Lakes => (-LAKE_DEPTH - 20.0, MAX_HEIGHT),
            MapKind::Island => (-SEA_DEPTH - 20.0, MAX_HEIGHT),
        }
    }

    /// Wind (min, max) and tidal strength of the map's mapinfo.
    pub fn weather(self) -> ((f32, f32), f32) {
        match self {
            MapKind::Plain => ((5.0, 20.0), 0.0),
            MapKind::Land | MapKind::Flat => ((8.0, 22.0), 0.0),
            MapKind::Lakes => ((5.0, 15.0), 18.0),
            MapKind::Island => ((12.0, 25.0), 20.0),
        }
    }
}

impl std::fmt::Display for MapKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for MapKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        MapKind::ALL
            .into_iter()
            .find(|k| k.as_str().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("{s:?} is not a map kind (plain, land, lakes, island, flat)"))
    }
}

/// A map of any kind to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TerrainSpec {
    pub kind: MapKind,
    /// Side length in map squares (a multiple of 128).
    pub size: u32,
    /// Seed of the relief.
    pub seed: u64,
}

impl TerrainSpec {
    pub fn base(&self) -> MapSpec {
        MapSpec {
            size: self.size,
            seed: self.seed,
        }
    }

    /// The map's name: the plain kind's is [`MapSpec::name`], the others `BraiinLakes_512` etc.
    pub fn name(&self) -> String {
        let prefix = match self.kind {
            MapKind::Plain => return self.base().name(),
            MapKind::Land => "BraiinLand",
            MapKind::Lakes => "BraiinLakes",
            MapKind::Island => "BraiinIsland",
            MapKind::Flat => "BraiinFlat",
        };
        map_name(prefix, self.size, self.seed)
    }
}

/// A generated map's name: `prefix`, its size and, unless 0, its relief's seed.
fn map_name(prefix: &str, size: u32, seed: u64) -> String {
    if seed == 0 {
        format!("{prefix}_{size}")
    } else {
        format!("{prefix}_{size}_{seed}")
    }
}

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
        map_name("BraiinMap", self.size, self.seed)
    }
}

/// A generated map: where it is and what it holds (positions in elmos, x then z).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapLayout {
    pub name: String,
    pub size_squares: u32,
    pub start_positions: Vec<(f32, f32)>,
    pub metal_spots: Vec<(f32, f32)>,
    #[serde(default)]
    pub kind: MapKind,
    /// Geothermal vents (map features `geovent`).
    #[serde(default)]
    pub geovents: Vec<(f32, f32)>,
    /// Lakes: centre (x, z) and radius in elmos; water where the ground is below 0.
    #[serde(default)]
    pub lakes: Vec<(f32, f32, f32)>,
    /// Islands: centre (x, z) and radius in elmos (the sea around them).
    #[serde(default)]
    pub islands: Vec<(f32, f32, f32)>,
    /// Wind strength range (min, max) and tidal strength, as mapinfo.lua gives them.
    #[serde(default = "default_wind")]
    pub wind: (f32, f32),
    #[serde(default)]
    pub tidal: f32,
}

pub fn default_wind() -> (f32, f32) {
    MapKind::Plain.weather().0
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
        kind: MapKind::Plain,
        geovents: Vec::new(),
        lakes: Vec::new(),
        islands: Vec::new(),
        wind: MapKind::Plain.weather().0,
        tidal: MapKind::Plain.weather().1,
    })
}

/// The layout of a map of any kind: the plain map's starts and spots (on an island map the centre
/// spots closer in, to fit the centre island), a geothermal vent beside each start and one in the
/// centre, and the kind's lakes or islands.
pub fn terrain_layout(spec: &TerrainSpec) -> Result<MapLayout, io::Error> {
    let mut info = layout(&spec.base())?;
    if spec.kind == MapKind::Plain {
        return Ok(info);
    }
    if spec.kind == MapKind::Island && spec.size < 256 {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "an island map needs a size of at least 256 squares (its bases would not fit)",
        ));
    }
    info.name = spec.name();
    info.kind = spec.kind;
    (info.wind, info.tidal) = spec.kind.weather();
    let side = info.size_elmos();
    let centre = side / 2.0;
    if spec.kind == MapKind::Island {
        // the last four spots are the contested ones around the centre
        let n = info.metal_spots.len();
        // inside the centre island's level middle (its shore starts SHORE within its radius)
        let mid = side * 0.08;
        for (spot, (ox, oz)) in info.metal_spots[n - 4..].iter_mut().zip([
            (-mid, 0.0),
            (mid, 0.0),
            (0.0, -mid),
            (0.0, mid),
        ]) {
            *spot = snap_to_metal_cells(centre + ox, centre + oz);
        }
        info.islands = info
            .start_positions
            .iter()
            .map(|&(x, z)| (x, z, side * 0.2))
            .chain([(centre, centre, side * 0.17)])
            .collect();
    }
    if spec.kind == MapKind::Lakes {
        let (near, far) = (side * 0.16, side * 0.84);
        let r = side * 0.1;
        info.lakes = vec![
            (centre, near, r),
            (centre, far, r),
            (near, centre, r),
            (far, centre, r),
        ];
    }
    // behind each start (away from the centre), inside its flat area; one in the centre
    info.geovents = info
        .start_positions
        .iter()
        .map(|&(x, z)| {
            let dx = if x < centre { 1.0 } else { -1.0 };
            let dz = if z < centre { 1.0 } else { -1.0 };
            snap_to_metal_cells(x - 150.0 * dx, z + 90.0 * dz)
        })
        .chain([(centre, centre)])
        .collect();
    Ok(info)
}

pub fn snap_to_metal_cells(x: f32, z: f32) -> (f32, f32) {
    (
        (x / METAL_CELL).round() * METAL_CELL,
        (z / METAL_CELL).round() * METAL_CELL,
    )
}

/// The flat kind's one height, as a share of the land's range.
const FLAT_RELIEF: f32 = 0.5;

/// The map's (size + 1)² vertices, row by row, as (x, z) in elmos.
fn vertices(spec: &MapSpec) -> Vec<(f32, f32)> {
    let n = spec.size as usize + 1;
    (0..n * n)
        .map(|i| ((i % n) as f32 * SQUARE_SIZE, (i / n) as f32 * SQUARE_SIZE))
        .collect()
}

/// Ground height in elmos over the map, (size + 1)² vertices row by row: the relief of
/// [`height_field`], cut by the kind's lakes or sunk into its sea around the islands.
pub fn terrain_elmos(spec: &MapSpec, info: &MapLayout) -> Vec<f32> {
    terrain_elmos_at(spec, info, &vertices(spec))
}

/// [`terrain_elmos`] at the given points only (x, z in elmos).
pub fn terrain_elmos_at(spec: &MapSpec, info: &MapLayout, points: &[(f32, f32)]) -> Vec<f32> {
    let relief = if info.kind == MapKind::Flat {
        vec![FLAT_RELIEF; points.len()]
    } else {
        height_field_at(spec, info, points)
    };
    let land = |h: f32| MIN_HEIGHT + (MAX_HEIGHT - MIN_HEIGHT) * h;
    points
        .iter()
        .zip(relief)
        .map(|(&(x, z), relief)| {
            let mut h = land(relief);
            for &(lx, lz, r) in &info.lakes {
                // flat floor within 55% of the radius, rising to the land at the rim
                let d = (x - lx).hypot(z - lz);
                let t = smoothstep(((d - 0.55 * r) / (0.45 * r)).clamp(0.0, 1.0));
                h = h.min(-LAKE_DEPTH + (h + LAKE_DEPTH) * t);
            }
            if !info.islands.is_empty() {
                let on_land = info
                    .islands
                    .iter()
                    .map(|&(ix, iz, r)| {
                        smoothstep(((r - (x - ix).hypot(z - iz)) / SHORE).clamp(0.0, 1.0))
                    })
                    .fold(0.0f32, f32::max);
                h = -SEA_DEPTH + (h + SEA_DEPTH) * on_land;
            }
            h
        })
        .collect()
}

/// Height in [0, 1] over the map's vertices, row by row: a few seeded hills, flattened around
/// start positions and metal spots so that buildings fit there.
pub fn height_field(spec: &MapSpec, info: &MapLayout) -> Vec<f32> {
    height_field_at(spec, info, &vertices(spec))
}

/// [`height_field`] at the given points only (x, z in elmos).
fn height_field_at(spec: &MapSpec, info: &MapLayout, points: &[(f32, f32)]) -> Vec<f32> {
    let side = info.size_elmos();
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed ^ 0x6272_6169_696e);
    let hills: Vec<(f32, f32, f32, f32)> = (0..12)
        .map(|_| {
            (
                rng.random_range(0.0..side),
                rng.random_range(0.0..side),
                rng.random_range(side * 0.08..side * 0.16),
                rng.random_range(0.12..0.3f32),
            )
        })
        .collect();
    let flats: Vec<(f32, f32, f32)> = info
        .start_positions
        .iter()
        .map(|&(x, z)| (x, z, 260.0))
        .chain(info.metal_spots.iter().map(|&(x, z)| (x, z, 60.0)))
        .chain(info.geovents.iter().map(|&(x, z)| (x, z, VENT_FLAT)))
        .collect();
    let base = 0.3;
    points
        .iter()
        .map(|&(x, z)| {
            let relief: f32 = hills
                .iter()
                .map(|&(hx, hz, r, a)| {
                    a * (-((x - hx).powi(2) + (z - hz).powi(2)) / (2.0 * r * r)).exp()
                })
                .sum();
            // 0 within a flat area's radius, rising to 1 over the next FLAT_EDGE elmos
            let keep = flats
                .iter()
                .map(|&(fx, fz, r)| {
                    let d = ((x - fx).powi(2) + (z - fz).powi(2)).sqrt();
                    smoothstep(((d - r) / FLAT_EDGE).clamp(0.0, 1.0))
                })
                .fold(1.0f32, f32::min);
            // soft cap where hills overlap, so slopes stay walkable (kbots climb 36 degrees)
            let capped = 0.35 * (1.0 - (-3.0 * relief).exp());
            (base + capped * keep).clamp(0.0, 1.0)
        })
        .collect()
}

/// Width of the slope from a flat area up into the hills, in elmos.
const FLAT_EDGE: f32 = 250.0;

pub fn smoothstep(t: f32) -> f32 {
    t * t * (3.0 - 2.0 * t)
}

//! Generated maps written for the engine: a Spring map archive directory (`NAME.sdd`) with `mapinfo.lua`, an SMF file
//! (height map, type map, minimap, metal map, tile indices, features) and an SMT tile file, written
//! directly.
//!
//! [`MapKind::Plain`] is the test game's map ([`write_map`]); the other kinds suit Balanced
//! Annihilation ([`write_terrain`]): the same relief and metal spots with geothermal vents (map
//! features named `geovent`, which the engine turns into geothermal features when the game
//! defines none), wind and tidal strength in `mapinfo.lua`, and water where the ground is below 0
//! (lakes on land, or islands in a sea), deep enough for shipyards (BA's need 30 elmos).
//!
//! Their layouts (kinds, starts, spots, vents, water) are `braiin_sim::testgame`'s.

use std::fs;
use std::io;
use std::path::Path;

use braiin_sim::testgame::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Metal a square of value 255 yields per extractsmetal unit; with the units' extractsmetal 0.001 a
/// spot yields about [`SPOT_METAL_PER_SECOND`].
const MAX_METAL: f32 = 1.0;
const EXTRACTOR_RADIUS: f32 = 80.0;
/// 1024×1024 DXT1 minimap with 9 mip levels, as the SMF format fixes it.
const MINIMAP_BYTES: usize = 699_048;
/// One 32×32 DXT1 tile with 4 mip levels.
const TILE_BYTES: usize = 680;

/// Writes the test map archive `<maps_dir>/<name>.sdd` and returns its layout.
pub fn write_map(maps_dir: &Path, spec: &MapSpec) -> io::Result<MapLayout> {
    write_terrain(
        maps_dir,
        &TerrainSpec {
            kind: MapKind::Plain,
            size: spec.size,
            seed: spec.seed,
        },
    )
}

/// Writes a map archive of any kind, `<maps_dir>/<name>.sdd`, and returns its layout.
pub fn write_terrain(maps_dir: &Path, spec: &TerrainSpec) -> io::Result<MapLayout> {
    let info = terrain_layout(spec)?;
    let dir = maps_dir.join(format!("{}.sdd", info.name));
    let inner = dir.join("maps");
    fs::create_dir_all(&inner)?;
    let file_stem = info.name.to_lowercase();
    fs::write(
        inner.join(format!("{file_stem}.smf")),
        smf(&spec.base(), &info, &format!("{file_stem}.smt")),
    )?;
    fs::write(inner.join(format!("{file_stem}.smt")), smt())?;
    fs::write(dir.join("mapinfo.lua"), mapinfo_lua(&info, &file_stem))?;
    Ok(info)
}

/// Ground height in elmos at (x, z), from the vertex grid of [`terrain_elmos`].
fn height_at(heights: &[f32], size: u32, x: f32, z: f32) -> f32 {
    let n = size as usize + 1;
    let xi = ((x / SQUARE_SIZE).round() as usize).min(n - 1);
    let zi = ((z / SQUARE_SIZE).round() as usize).min(n - 1);
    heights[zi * n + xi]
}

/// Metal map (one byte per 2×2 squares): discs of two cells' radius around each spot, valued so that
/// one extractor there makes about [`SPOT_METAL_PER_SECOND`].
fn metal_map(spec: &MapSpec, info: &MapLayout) -> Vec<u8> {
    let n = spec.size as usize / 2;
    let mut map = vec![0u8; n * n];
    let radius = 2.0 * METAL_CELL;
    for &(sx, sz) in &info.metal_spots {
        let cells: Vec<usize> = (0..n * n)
            .filter(|&i| {
                let (cx, cz) = (
                    ((i % n) as f32 + 0.5) * METAL_CELL,
                    ((i / n) as f32 + 0.5) * METAL_CELL,
                );
                (cx - sx).powi(2) + (cz - sz).powi(2) <= radius * radius
            })
            .collect();
        // metal per second = extractsmetal (0.001) * sum(value * MAX_METAL)
        let value = (SPOT_METAL_PER_SECOND / (0.001 * MAX_METAL * cells.len() as f32))
            .round()
            .clamp(1.0, 255.0);
        for i in cells {
            map[i] = value as u8;
        }
    }
    map
}

/// One DXT1 block of a single colour.
fn dxt1_block(rgb565: u16) -> [u8; 8] {
    let c = rgb565.to_le_bytes();
    [c[0], c[1], c[0], c[1], 0, 0, 0, 0]
}

fn rgb565(r: u8, g: u8, b: u8) -> u16 {
    ((r as u16 >> 3) << 11) | ((g as u16 >> 2) << 5) | (b as u16 >> 3)
}

/// Colours of the tiles, by height band (low to high).
const TILE_COLOURS: [(u8, u8, u8); 4] = [
    (70, 110, 50),
    (95, 125, 60),
    (120, 115, 80),
    (150, 140, 120),
];

fn smt() -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(b"spring tilefile\0");
    for v in [1i32, TILE_COLOURS.len() as i32, 32, 1] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for &(r, g, b) in &TILE_COLOURS {
        let block = dxt1_block(rgb565(r, g, b));
        for _ in 0..TILE_BYTES / 8 {
            out.extend_from_slice(&block);
        }
    }
    out
}

fn smf(spec: &MapSpec, info: &MapLayout, smt_name: &str) -> Vec<u8> {
    let size = spec.size as usize;
    let (min_height, max_height) = info.kind.height_range();
    // the plain map's heights straight from the relief, as it always was
    let (heights, elmos): (Vec<f32>, Vec<f32>) = if info.kind == MapKind::Plain {
        (height_field(spec, info), Vec::new())
    } else {
        let elmos = terrain_elmos(spec, info);
        let heights = elmos
            .iter()
            .map(|h| ((h - min_height) / (max_height - min_height)).clamp(0.0, 1.0))
            .collect();
        (heights, elmos)
    };
    let metal = metal_map(spec, info);

    let header_len = 80usize;
    let heightmap_at = header_len;
    let typemap_at = heightmap_at + heights.len() * 2;
    let minimap_at = typemap_at + (size / 2) * (size / 2);
    let metalmap_at = minimap_at + MINIMAP_BYTES;
    let tiles_at = metalmap_at + metal.len();
    let tiles_per_side = size / 4;
    let tile_section = 8 + 4 + smt_name.len() + 1 + tiles_per_side * tiles_per_side * 4;
    let features_at = tiles_at + tile_section;

    let mut out = Vec::with_capacity(features_at + 8);
    out.extend_from_slice(b"spring map file\0");
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed.wrapping_add(spec.size as u64));
    let map_id: i32 = rng.random_range(1..i32::MAX);
    for v in [1, map_id, size as i32, size as i32, 8, 8, 32] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&min_height.to_le_bytes());
    out.extend_from_slice(&max_height.to_le_bytes());
    for v in [
        heightmap_at,
        typemap_at,
        tiles_at,
        minimap_at,
        metalmap_at,
        features_at,
        0,
    ] {
        out.extend_from_slice(&(v as i32).to_le_bytes());
    }
    debug_assert_eq!(out.len(), header_len);

    for h in &heights {
        out.extend_from_slice(&((h * 65535.0).round() as u16).to_le_bytes());
    }
    out.resize(minimap_at, 0); // type map: all terrain type 0
    let block = dxt1_block(rgb565(
        TILE_COLOURS[1].0,
        TILE_COLOURS[1].1,
        TILE_COLOURS[1].2,
    ));
    for _ in 0..MINIMAP_BYTES / 8 {
        out.extend_from_slice(&block);
    }
    out.extend_from_slice(&metal);

    out.extend_from_slice(&1i32.to_le_bytes());
    out.extend_from_slice(&(TILE_COLOURS.len() as i32).to_le_bytes());
    out.extend_from_slice(&(TILE_COLOURS.len() as i32).to_le_bytes());
    out.extend_from_slice(smt_name.as_bytes());
    out.push(0);
    let n = size + 1;
    for tz in 0..tiles_per_side {
        for tx in 0..tiles_per_side {
            let h = heights[(tz * 4 + 2) * n + tx * 4 + 2];
            let band = ((h - 0.3).max(0.0) / 0.7 * TILE_COLOURS.len() as f32) as usize;
            out.extend_from_slice(&(band.min(TILE_COLOURS.len() - 1) as i32).to_le_bytes());
        }
    }
    debug_assert_eq!(out.len(), features_at);
    // features: the types' names, then each feature's type, position, rotation and scale
    let types: &[&str] = if info.geovents.is_empty() {
        &[]
    } else {
        &["geovent"]
    };
    out.extend_from_slice(&(types.len() as i32).to_le_bytes());
    out.extend_from_slice(&(info.geovents.len() as i32).to_le_bytes());
    for name in types {
        out.extend_from_slice(name.as_bytes());
        out.push(0);
    }
    for &(x, z) in &info.geovents {
        out.extend_from_slice(&0i32.to_le_bytes());
        for v in [x, height_at(&elmos, spec.size, x, z), z, 0.0, 1.0] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

fn mapinfo_lua(info: &MapLayout, file_stem: &str) -> String {
    let teams: String = info
        .start_positions
        .iter()
        .enumerate()
        .map(|(i, (x, z))| format!("    [{i}] = {{ startPos = {{ x = {x:.0}, z = {z:.0} }} }},\n"))
        .collect();
    let description = match info.kind {
        MapKind::Plain => format!(
            "brAIIn test map: {size}x{size} squares, {spots} metal spots, {starts} start positions",
            size = info.size_squares,
            spots = info.metal_spots.len(),
            starts = info.start_positions.len(),
        ),
        kind => format!(
            "brAIIn {kind} map: {size}x{size} squares, {spots} metal spots, {vents} geothermal vents, \
             {starts} start positions",
            size = info.size_squares,
            spots = info.metal_spots.len(),
            vents = info.geovents.len(),
            starts = info.start_positions.len(),
        ),
    };
    let (min_height, max_height) = info.kind.height_range();
    format!(
        r#"-- Generated by brAIIn's map generator.
return {{
  name = "{name}",
  shortname = "{name}",
  description = "{description}",
  author = "brAIIn",
  version = "",
  mapfile = "maps/{file_stem}.smf",
  modtype = 3,
  depend = {{ "Map Helper v1" }},
  maphardness = 100,
  notDeformable = false,
  gravity = 130,
  tidalStrength = {tidal:.0},
  maxMetal = {max_metal:.3},
  extractorRadius = {extractor_radius:.0},
  voidWater = false,
  autoShowMetal = true,
  smf = {{ minheight = {min_height:.0}, maxheight = {max_height:.0} }},
  atmosphere = {{ minWind = {min_wind:.0}, maxWind = {max_wind:.0} }},
  terrainTypes = {{
    [0] = {{ name = "ground", hardness = 1.0, receiveTracks = false,
            moveSpeeds = {{ tank = 1.0, kbot = 1.0, hover = 1.0, ship = 1.0 }} }},
  }},
  teams = {{
{teams}  }},
}}
"#,
        name = info.name,
        max_metal = MAX_METAL,
        extractor_radius = EXTRACTOR_RADIUS,
        tidal = info.tidal,
        min_wind = info.wind.0,
        max_wind = info.wind.1,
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

    #[test]
    fn metal_spots_yield_about_two_metal_per_second() {
        let spec = MapSpec::default();
        let info = layout(&spec).unwrap();
        let metal = metal_map(&spec, &info);
        let n = spec.size as usize / 2;
        let &(sx, sz) = &info.metal_spots[0];
        let mut total = 0.0;
        for (i, &v) in metal.iter().enumerate() {
            let (cx, cz) = (
                ((i % n) as f32 + 0.5) * METAL_CELL,
                ((i / n) as f32 + 0.5) * METAL_CELL,
            );
            if (cx - sx).powi(2) + (cz - sz).powi(2) < EXTRACTOR_RADIUS * EXTRACTOR_RADIUS {
                total += 0.001 * v as f32 * MAX_METAL;
            }
        }
        assert!((total - SPOT_METAL_PER_SECOND).abs() < 0.2, "{total}");
    }

    /// Slope in degrees of every square, row by row.
    fn slopes(spec: &MapSpec) -> Vec<f32> {
        let info = layout(spec).unwrap();
        let h = height_field(spec, &info);
        let n = spec.size as usize + 1;
        let elmos = |v: f32| MIN_HEIGHT + (MAX_HEIGHT - MIN_HEIGHT) * v;
        let mut out = Vec::new();
        for z in 0..n - 1 {
            for x in 0..n - 1 {
                let a = elmos(h[z * n + x]);
                let dx = elmos(h[z * n + x + 1]) - a;
                let dz = elmos(h[(z + 1) * n + x]) - a;
                out.push((dx.hypot(dz) / SQUARE_SIZE).atan().to_degrees());
            }
        }
        out
    }

    #[test]
    fn relief_is_gentle_enough_to_walk_and_build_on() {
        for seed in 0..4 {
            let spec = MapSpec { size: 256, seed };
            let s = slopes(&spec);
            let max = s.iter().copied().fold(0.0, f32::max);
            let steep = s.iter().filter(|&&d| d > 15.0).count() as f32 / s.len() as f32;
            assert!(max < 30.0, "seed {seed}: max slope {max}");
            assert!(
                steep < 0.05,
                "seed {seed}: {steep} of the map steeper than 15 degrees"
            );
            assert!(max > 3.0, "seed {seed}: the map has some relief");
            // flat around the start positions, where bases go
            let info = layout(&spec).unwrap();
            let n = spec.size as usize;
            for &(sx, sz) in &info.start_positions {
                for (i, d) in s.iter().enumerate() {
                    let (x, z) = ((i % n) as f32 * SQUARE_SIZE, (i / n) as f32 * SQUARE_SIZE);
                    if (x - sx).hypot(z - sz) < 240.0 {
                        assert!(*d < 5.0, "seed {seed}: slope {d} near start {sx},{sz}");
                    }
                }
            }
        }
    }

    fn terrain(kind: MapKind, size: u32) -> (TerrainSpec, MapLayout, Vec<f32>) {
        let spec = TerrainSpec {
            kind,
            size,
            seed: 0,
        };
        let info = terrain_layout(&spec).unwrap();
        let heights = terrain_elmos(&spec.base(), &info);
        (spec, info, heights)
    }

    #[test]
    fn kinds_parse_and_the_plain_kind_is_the_test_map() {
        for kind in MapKind::ALL {
            assert_eq!(kind.to_string().parse::<MapKind>(), Ok(kind));
        }
        assert!("swamp".parse::<MapKind>().is_err());
        let plain = TerrainSpec {
            kind: MapKind::Plain,
            size: 256,
            seed: 0,
        };
        assert_eq!(
            terrain_layout(&plain).unwrap(),
            layout(&MapSpec::default()).unwrap()
        );
        assert_eq!(plain.name(), "BraiinMap_256");
        let lakes = TerrainSpec {
            kind: MapKind::Lakes,
            size: 512,
            seed: 3,
        };
        assert_eq!(lakes.name(), "BraiinLakes_512_3");
    }

    #[test]
    fn bases_spots_and_vents_stand_on_dry_flat_land_on_every_kind() {
        for kind in [
            MapKind::Land,
            MapKind::Lakes,
            MapKind::Island,
            MapKind::Flat,
        ] {
            for size in [256, 512] {
                let (spec, info, h) = terrain(kind, size);
                assert_eq!(info.geovents.len(), 5, "{kind}");
                for &(x, z) in info
                    .start_positions
                    .iter()
                    .chain(&info.metal_spots)
                    .chain(&info.geovents)
                {
                    let here = height_at(&h, spec.size, x, z);
                    assert!(here >= MIN_HEIGHT - 0.5, "{kind} {size}: {here} at {x},{z}");
                    // level within 24 elmos (a building's footprint)
                    for (dx, dz) in [(-24.0, 0.0), (24.0, 0.0), (0.0, -24.0), (0.0, 24.0)] {
                        let there = height_at(&h, spec.size, x + dx, z + dz);
                        assert!(
                            (there - here).abs() < 4.0,
                            "{kind} {size}: slope at {x},{z}"
                        );
                    }
                }
                // every vent is its own place, apart from the metal spots
                for &(vx, vz) in &info.geovents {
                    for &(sx, sz) in &info.metal_spots {
                        assert!((vx - sx).hypot(vz - sz) > 100.0, "{kind}: vent on a spot");
                    }
                }
            }
        }
    }

    /// Whether a square of `side` elmos centred at (x, z) is all at least `depth` under water.
    fn deep_square(h: &[f32], size: u32, x: f32, z: f32, side: f32, depth: f32) -> bool {
        let steps = (side / SQUARE_SIZE) as i32;
        (0..=steps).all(|i| {
            (0..=steps).all(|j| {
                let (px, pz) = (
                    x - side / 2.0 + i as f32 * SQUARE_SIZE,
                    z - side / 2.0 + j as f32 * SQUARE_SIZE,
                );
                height_at(h, size, px, pz) <= -depth
            })
        })
    }

    #[test]
    fn water_is_deep_enough_for_shipyards_where_there_is_water() {
        // BA's shipyards need 30 elmos of water under their footprint (about 96 elmos across)
        let (_, info, h) = terrain(MapKind::Lakes, 256);
        assert_eq!(info.lakes.len(), 4);
        for &(x, z, _) in &info.lakes {
            assert!(deep_square(&h, 256, x, z, 96.0, 30.0), "lake at {x},{z}");
        }
        let (_, info, h) = terrain(MapKind::Island, 256);
        let side = info.size_elmos();
        // the strait between a corner island and the centre one
        let (sx, sz) = info.start_positions[0];
        let t = 0.53;
        let strait = (sx + t * (side / 2.0 - sx), sz + t * (side / 2.0 - sz));
        assert!(
            deep_square(&h, 256, strait.0, strait.1, 48.0, 30.0),
            "{strait:?}"
        );
        // the open sea along the edges between the corners
        assert!(deep_square(
            &h,
            256,
            side / 2.0,
            100.0,
            96.0,
            SEA_DEPTH - 1.0
        ));
        let (_, info, h) = terrain(MapKind::Land, 256);
        assert!(info.lakes.is_empty() && info.islands.is_empty());
        assert!(h.iter().all(|&v| v >= MIN_HEIGHT - 0.5));
    }

    #[test]
    fn mapinfo_gives_the_kinds_weather_and_the_smf_its_vents() {
        let (spec, info, _) = terrain(MapKind::Island, 256);
        let text = mapinfo_lua(&info, "x");
        assert!(text.contains("tidalStrength = 20,"), "{text}");
        assert!(text.contains("minWind = 12, maxWind = 25"), "{text}");
        assert!(text.contains("minheight = -120"), "{text}");
        let bytes = smf(&spec.base(), &info, "x.smt");
        let features_at = i32::from_le_bytes(bytes[72..76].try_into().unwrap()) as usize;
        let at = |i: usize| i32::from_le_bytes(bytes[i..i + 4].try_into().unwrap());
        assert_eq!((at(features_at), at(features_at + 4)), (1, 5));
        assert_eq!(&bytes[features_at + 8..features_at + 16], b"geovent\0");
        // 5 features of 24 bytes after the name
        assert_eq!(bytes.len(), features_at + 16 + 5 * 24);
        let plain = mapinfo_lua(&layout(&MapSpec::default()).unwrap(), "x");
        assert!(
            plain.contains("tidalStrength = 0,") && plain.contains("minWind = 5, maxWind = 20")
        );
    }

    #[test]
    fn smf_sections_line_up() {
        let spec = MapSpec::default();
        let info = layout(&spec).unwrap();
        let bytes = smf(&spec, &info, "x.smt");
        let at = |i: usize| {
            i32::from_le_bytes(bytes[16 + 4 * i..20 + 4 * i].try_into().unwrap()) as usize
        };
        // header fields: version, mapid, mapx, mapy, squareSize, texelPerSquare, tilesize, minh, maxh,
        // heightmapPtr (9), typeMapPtr, tilesPtr, minimapPtr, metalmapPtr, featurePtr (14)
        assert_eq!(at(2), 256);
        assert_eq!(at(9), 80);
        assert_eq!(at(13) + 128 * 128, at(11));
        assert_eq!(at(14) + 8, bytes.len());
        assert_eq!(&bytes[at(11) + 12..at(11) + 17], b"x.smt");
    }
}

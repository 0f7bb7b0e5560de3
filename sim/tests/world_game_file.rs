//! Worlds of game files on a made-up game: the test game's units plus a water building, on a map
//! whose west half is sea. Sites and movement follow the water; bad files are clear errors.

mod common;

use braiin_ai::game::{MapInfo, ResourceState, UnitDef, UnitDefId};
use braiin_ai::game_file::{
    GameFile, GameId, HeightField, MapData, StartResources, GAME_FILE_FORMAT, GAME_FILE_VERSION,
};
use braiin_sim::world::{GameSetupError, TableError, UnitTable, WorldError};
use common::*;

const SIDE: f32 = 2048.0;
/// The sea: x below this.
const SHORE: f32 = 1024.0;

/// The test game's seven defs (its buildings only on land) and a tidal generator (id 8, needs 20
/// elmos of water) the commander builds; the west half of the map is 60 elmos deep, the east half 40 elmos high.
fn sea_game() -> GameFile {
    let mut defs = UnitTable::test_game().defs();
    let tidal = UnitDef {
        id: UnitDefId(8),
        name: "tidal".into(),
        human_name: "Tidal Generator".into(),
        metal_cost: 80.0,
        energy_cost: 500.0,
        build_time: 2000.0,
        max_health: 300.0,
        tidal_generator: 1.0,
        min_water_depth: 20.0,
        floats: true,
        footprint: (6, 6),
        ..UnitDef::default()
    };
    for d in &mut defs {
        if d.is_commander {
            d.build_options.push(tidal.id);
        }
        // Land buildings, as BA's: no water at all.
        if d.speed <= 0.0 {
            d.max_water_depth = Some(0.0);
        }
    }
    defs.push(tidal);
    let step = 64.0;
    let n = (SIDE / step) as usize;
    let heights = (0..n * n)
        .map(|k| {
            let x = ((k % n) as f32 + 0.5) * step;
            if x < SHORE {
                -60.0
            } else {
                40.0
            }
        })
        .collect();
    let spots = [
        (1300.0, 300.0),
        (1400.0, 600.0),
        (1700.0, 1700.0),
        (1800.0, 1400.0),
    ];
    GameFile {
        format: GAME_FILE_FORMAT.into(),
        version: GAME_FILE_VERSION,
        game: GameId {
            name: "Sea Game".into(),
            version: "1".into(),
        },
        map: MapData {
            name: "sea".into(),
            info: MapInfo {
                width: SIDE,
                height: SIDE,
                metal_spots: spots.iter().map(|&(x, z)| Pos::new(x, 1500.0, z)).collect(),
                start_pos: Pos::new(1300.0, 0.0, 400.0),
                min_wind: 0.0,
                max_wind: 10.0,
                tidal_strength: 18.0,
                geo_vents: Vec::new(),
                spot_yields: Vec::new(),
            },
            heights: HeightField {
                step,
                columns: n,
                rows: n,
                heights,
            },
        },
        start: StartResources {
            metal: ResourceState {
                current: 900.0,
                storage: 1000.0,
                ..ResourceState::default()
            },
            energy: ResourceState {
                current: 800.0,
                storage: 1000.0,
                ..ResourceState::default()
            },
        },
        team: 0,
        unit_defs: defs,
    }
}

fn sea_world(seed: u64) -> Simulation {
    let (_, a) = recorded();
    let (_, b) = recorded();
    let config = WorldConfig::from_game_file(&sea_game(), seed, vec![a, b]).expect("valid file");
    Simulation::new(config).expect("valid config")
}

#[test]
fn a_file_gives_the_map_the_units_and_the_mirrored_start() {
    let file = sea_game();
    let (_, a) = recorded();
    let (_, b) = recorded();
    let config = WorldConfig::from_game_file(&file, 2, vec![a, b]).unwrap();
    assert_eq!(config.units.iter().count(), 8);
    assert_eq!(config.map.start_positions[0], Pos::new(1300.0, 0.0, 400.0));
    assert_eq!(
        config.map.start_positions[1],
        Pos::new(SIDE - 1300.0, 0.0, SIDE - 400.0)
    );
    assert!(
        (config.map.metal_spots[0].metal - 1.5).abs() < 1e-4,
        "the spot's y is the metal under it"
    );
    assert_eq!(config.start.metal, 900.0);
    assert_eq!(config.game_name, "Sea Game");
    assert!(config.map.depth_at(100.0, 100.0) > 50.0);
    assert!(config.map.depth_at(1900.0, 100.0) < 0.0);
    // An odd seed swaps the starts.
    let (_, a) = recorded();
    let (_, b) = recorded();
    let swapped = WorldConfig::from_game_file(&file, 3, vec![a, b]).unwrap();
    assert_eq!(swapped.map.start_positions[1], Pos::new(1300.0, 0.0, 400.0));
}

#[test]
fn a_water_building_stands_only_in_water_and_a_land_one_only_on_land() {
    let mut world = sea_world(0);
    let tidal = UnitDefId(8);
    let solar = world.unit_types().by_name("solar").unwrap().def.id;
    let land = Pos::new(1500.0, 0.0, 1000.0);
    let sea = Pos::new(500.0, 0.0, 1000.0);
    let site = world.view(0).find_build_site(tidal, land, 1500.0).unwrap();
    assert!(
        site.x < SHORE - 24.0,
        "tidal site {site:?} is not in the sea"
    );
    assert!(world.place_unit(0, tidal, land).is_err());
    assert!(world.view(0).find_build_site(solar, sea, 300.0).is_none());
    let solar_site = world.view(0).find_build_site(solar, sea, 1500.0).unwrap();
    assert!(
        solar_site.x > SHORE,
        "solar site {solar_site:?} is in the sea"
    );
    let id = world.place_unit(0, tidal, site).unwrap();
    // Finished at once: its energy comes from the tide (18 per second).
    world.step();
    let before = world
        .view(0)
        .economy(braiin_ai::game::Resource::Energy)
        .unwrap();
    assert!(world.unit(id).is_some());
    assert!(
        before.income >= 18.0 + 25.0 - 0.01,
        "tide and commander energy: {before:?}"
    );
}

/// A unit of type `id` placed on land at x 1200 and ordered west to x 200, into the sea.
fn send_towards_the_sea(world: &mut Simulation, id: UnitDefId) -> UnitId {
    let unit = world
        .place_unit(0, id, Pos::new(1200.0, 0.0, 1000.0))
        .unwrap();
    world.step();
    world
        .view(0)
        .order(unit, Order::Move(Pos::new(200.0, 0.0, 1000.0)))
        .unwrap();
    unit
}

#[test]
fn a_land_unit_does_not_walk_into_the_sea() {
    let mut world = sea_world(0);
    let kbot = world.unit_types().by_name("lightkbot").unwrap();
    let (id, mut max_depth) = (kbot.def.id, 0.0f32);
    let mut def = kbot.def.clone();
    def.max_water_depth = Some(10.0);
    // The test game's kbots have no depth limit; give this one the usual land unit's.
    let mut file = sea_game();
    file.unit_defs[(id.0 - 1) as usize] = def;
    let (_, a) = recorded();
    let (_, b) = recorded();
    let mut world2 =
        Simulation::new(WorldConfig::from_game_file(&file, 0, vec![a, b]).unwrap()).unwrap();
    let unit = send_towards_the_sea(&mut world2, id);
    for _ in 0..600 {
        world2.step();
        let p = world2.unit(unit).unwrap().pos;
        max_depth = max_depth.max(world2.map().depth_at(p.x, p.z));
    }
    assert!(
        max_depth <= 10.0,
        "the kbot walked into water {max_depth} deep"
    );
    // Without a limit (the test game's kbot) it walks in.
    let unit = send_towards_the_sea(&mut world, id);
    world.run_until(world.frame() + 600);
    assert!(world.unit(unit).unwrap().pos.x < SHORE);
}

#[test]
fn bad_files_and_sides_are_clear_errors() {
    let seats = || {
        let (_, a) = recorded();
        let (_, b) = recorded();
        vec![a, b]
    };
    let mut gap = sea_game();
    gap.unit_defs.remove(3);
    let err = WorldConfig::from_game_file(&gap, 0, seats()).err().unwrap();
    assert!(
        matches!(
            err,
            GameSetupError::Units(TableError::NotDense {
                found: 5,
                expected: 4,
                ..
            })
        ),
        "{err}"
    );
    assert!(err.to_string().contains("dense unit def ids"), "{err}");
    let mut no_commander = sea_game();
    for d in &mut no_commander.unit_defs {
        d.is_commander = false;
    }
    let err = WorldConfig::from_game_file(&no_commander, 0, seats())
        .err()
        .unwrap();
    assert!(matches!(err, GameSetupError::NoCommander), "{err}");
    let mut three = seats();
    three.push(recorded().1);
    let err = WorldConfig::from_game_file(&sea_game(), 0, three)
        .err()
        .unwrap();
    assert!(matches!(err, GameSetupError::Players(3)), "{err}");
    let mut empty = sea_game();
    empty.map.info.width = 0.0;
    let err = WorldConfig::from_game_file(&empty, 0, seats())
        .err()
        .unwrap();
    assert!(matches!(err, GameSetupError::EmptyMap { .. }), "{err}");
    let mut sided = seats();
    sided[1].side = Some("tidal".into());
    let config = WorldConfig::from_game_file(&sea_game(), 0, sided).unwrap();
    let err = Simulation::new(config).err().unwrap();
    assert!(
        matches!(&err, WorldError::UnknownSide { team: 1, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("0: commander"), "{err}");
}

/// How far a light kbot whose def has `slope_mod` walks in 10 s from the middle of a ramp that
/// rises 0.3 elmos per elmo along x, up the ramp (`dir` 1) or down it (-1).
fn walked_on_a_ramp(slope_mod: f32, dir: f32) -> f32 {
    let mut file = sea_game();
    let heights = &mut file.map.heights;
    let n = heights.columns;
    heights.heights = (0..n * heights.rows)
        .map(|k| ((k % n) as f32 + 0.5) * heights.step * 0.3)
        .collect();
    let id = file
        .unit_defs
        .iter()
        .find(|d| d.name == "lightkbot")
        .unwrap()
        .id;
    file.unit_defs[(id.0 - 1) as usize].slope_mod = slope_mod;
    let (_, a) = recorded();
    let (_, b) = recorded();
    let mut world =
        Simulation::new(WorldConfig::from_game_file(&file, 0, vec![a, b]).unwrap()).unwrap();
    let from = Pos::new(1000.0, 0.0, 1000.0);
    let unit = world.place_unit(0, id, from).unwrap();
    world.step();
    let goal = Pos::new(1000.0 + dir * 900.0, 0.0, 1000.0);
    world.view(0).order(unit, Order::Move(goal)).unwrap();
    world.run_until(world.frame() + 300);
    world.unit(unit).unwrap().pos.distance_2d(from)
}

#[test]
fn ground_units_slow_down_uphill_as_their_slope_mod_says() {
    let (up, down) = (walked_on_a_ramp(20.0, 1.0), walked_on_a_ramp(20.0, -1.0));
    let (flat_up, flat_down) = (walked_on_a_ramp(0.0, 1.0), walked_on_a_ramp(0.0, -1.0));
    // Downhill is no faster than without a slope_mod; uphill is slower.
    assert!((down - flat_down).abs() < 1.0, "{down} / {flat_down}");
    assert!((flat_up - flat_down).abs() < 1.0, "{flat_up} / {flat_down}");
    // The ramp's normal has height 1 / sqrt(1.09): slope 0.0422, so 1 / (1 + 0.0422 * 20) = 0.54
    // of the speed (the start, at rest, is the same both ways).
    let share = up / flat_up;
    assert!(
        share > 0.5 && share < 0.62,
        "uphill {up}, flat {flat_up}: {share}"
    );
}

/// The sea game's map turned into land 40 elmos high with a lake 60 elmos deep from x = 700 to
/// 1300 and z = 300 to 1700; its light kbots wade at most 10 elmos deep.
fn lake_game() -> GameFile {
    let mut file = sea_game();
    for d in &mut file.unit_defs {
        if d.name == "lightkbot" {
            d.max_water_depth = Some(10.0);
        }
    }
    let heights = &mut file.map.heights;
    let (n, step) = (heights.columns, heights.step);
    heights.heights = (0..n * heights.rows)
        .map(|k| {
            let (x, z) = (((k % n) as f32 + 0.5) * step, ((k / n) as f32 + 0.5) * step);
            if (700.0..1300.0).contains(&x) && (300.0..1700.0).contains(&z) {
                -60.0
            } else {
                40.0
            }
        })
        .collect();
    file
}

#[test]
fn ground_units_walk_round_a_lake_to_the_other_shore() {
    let file = lake_game();
    let kbot = file
        .unit_defs
        .iter()
        .find(|d| d.name == "lightkbot")
        .unwrap()
        .clone();
    let (_, a) = recorded();
    let (_, b) = recorded();
    let mut world =
        Simulation::new(WorldConfig::from_game_file(&file, 0, vec![a, b]).unwrap()).unwrap();
    let from = Pos::new(400.0, 0.0, 1000.0);
    let goal = Pos::new(1600.0, 0.0, 1000.0);
    let unit = world.place_unit(0, kbot.id, from).unwrap();
    world.step();
    world.view(0).order(unit, Order::Move(goal)).unwrap();
    // The way round the lake's end is about 2 × 700 + 600 elmos; give it twice the time.
    let frames = (2.0 * 2000.0 / kbot.speed * 30.0) as i32;
    let mut deepest: f32 = f32::NEG_INFINITY;
    for _ in 0..frames {
        world.step();
        let at = world.unit(unit).unwrap().pos;
        // Under water where the height field's sample of the unit's cell is.
        let centre = |v: f32| ((v / 64.0).floor() + 0.5) * 64.0;
        let in_lake =
            (700.0..1300.0).contains(&centre(at.x)) && (300.0..1700.0).contains(&centre(at.z));
        deepest = deepest.max(if in_lake { 60.0 } else { 0.0 });
    }
    let end = world.unit(unit).unwrap().pos;
    assert!(end.distance_2d(goal) < 10.0, "stopped at {end:?}");
    assert_eq!(deepest, 0.0, "walked through the lake");
}

//! Game files made by the real engine (`braiin dump-game`): BrAIIn writes what it reads through the
//! callbacks, for the generated test game and for Balanced Annihilation V15.8.2 (the archive in
//! `../shared/games/` beside the repository, or in $BRAIIN_GAMES_DIR). Each test checks the file
//! against what the harness knows independently of the AI: the game's own unit list, the generated
//! map's layout, the game's rules' report of the map.
//!
//! Needs spring-headless and the release library (`cargo build --release -p braiin`, or
//! $BRAIIN_AI_LIB); without them, or without the BA archive, the tests fail and say what is
//! missing.

use std::collections::BTreeSet;
use std::path::Path;

use braiin_ai::ai::catalog::Role;
use braiin_ai::game_file::{GameFile, GAME_FILE_VERSION, HEIGHT_STEP};
use braiin_harness::game::ba_archive;
use braiin_harness::install::install_release_ai;
use braiin_harness::{
    dump_game, engine_installed, DumpOptions, Dumped, GameChoice, MapChoice, MapKind, MapSpec,
    TerrainSpec, GAME_NAME, UNIT_NAMES,
};

/// Installs the release library as BrAIIn under `data_dir` and dumps `game` on `map` there.
fn dump(game: GameChoice, map: MapChoice, data_dir: &Path) -> Dumped {
    assert!(
        engine_installed(),
        "spring-headless is not installed: `cargo xtask setup` installs the Debian package `spring`"
    );
    install_release_ai(data_dir);
    let mut options = DumpOptions::new(game, map, &data_dir.join("out/game.json"));
    options.data_dirs.push(data_dir.to_path_buf());
    let dumped = dump_game(&options).unwrap_or_else(|e| panic!("the dump failed: {e:#}"));
    println!("{}", braiin_harness::dump::describe(&dumped));
    assert_eq!(dumped.file.version, GAME_FILE_VERSION);
    // what is on disk is what was read back, and it reads again the same
    assert_eq!(GameFile::load(&dumped.path).unwrap(), dumped.file);
    dumped
}

/// Checks every game file must pass: heights over the whole map, the defs the catalog is built
/// from, start resources within their stores, the map as the game's rules saw it.
fn check_common(d: &Dumped) {
    let f = &d.file;
    let h = &f.map.heights;
    let (w, z) = (f.map.info.width, f.map.info.height);
    assert!(w > 0.0 && z > 0.0, "{:?}", f.map.info);
    assert_eq!(h.step, HEIGHT_STEP);
    assert_eq!(h.columns as f32, (w / h.step).ceil());
    assert_eq!(h.rows as f32, (z / h.step).ceil());
    assert_eq!(h.heights.len(), h.columns * h.rows);
    let catalog = f.catalog();
    assert_eq!(catalog.len(), f.unit_defs.len());
    for r in [f.start.metal, f.start.energy] {
        assert!(r.storage > 0.0 && r.current > 0.0, "{:?}", f.start);
        assert!(r.current <= r.storage + 1.0, "{:?}", f.start);
    }
    // the game's own rules report the map where they do (BA's widget): the same numbers
    if let Some(facts) = &d.map_facts {
        assert_eq!((facts.size_x, facts.size_z), (f64::from(w), f64::from(z)));
        let info = &f.map.info;
        assert_eq!(
            (f64::from(info.min_wind), f64::from(info.max_wind)),
            (facts.wind_min, facts.wind_max)
        );
        assert_eq!(f64::from(info.tidal_strength), facts.tidal);
        // the samples lie within the map's full height range
        let (lo, hi) = h.range().expect("heights");
        assert!(
            f64::from(lo) >= facts.min_height - 0.5 && f64::from(hi) <= facts.max_height + 0.5,
            "samples {lo}..{hi}, map {facts:?}"
        );
    }
    // our start is on the map and the file knows its height there
    let start = f.map.info.start_pos;
    assert!(
        start.x > 0.0 && start.x < w && start.z > 0.0 && start.z < z,
        "{start:?}"
    );
    assert!(h.at(start.x, start.z).is_some());
}

#[test]
fn the_test_game_dumps_its_seven_defs_and_its_map() {
    let data = tempfile::tempdir().unwrap();
    let spec = MapSpec::default();
    let layout = braiin_sim::testgame::layout(&spec).unwrap();
    let d = dump(GameChoice::Test, MapChoice::Generated(spec), data.path());
    check_common(&d);
    let f = &d.file;
    // the engine's name of a game carries its version
    assert_eq!(f.game.name, braiin_harness::content::game_type());
    assert!(f.game.name.starts_with(GAME_NAME));
    assert_eq!(f.game.version, braiin_harness::content::GAME_VERSION);
    assert_eq!(f.map.name, layout.name);
    let names: BTreeSet<&str> = f.unit_defs.iter().map(|u| u.name.as_str()).collect();
    assert_eq!(names, UNIT_NAMES.into_iter().collect::<BTreeSet<_>>());
    let catalog = f.catalog();
    let commanders: Vec<_> = f.unit_defs.iter().filter(|u| u.is_commander).collect();
    assert_eq!(commanders.len(), 1, "{names:?}");
    let commander = commanders[0];
    assert!(
        commander.is_builder && commander.worker_time > 0.0,
        "{commander:?}"
    );
    assert!(!commander.build_options.is_empty(), "{commander:?}");
    assert!(
        commander.build_distance > 0.0 && commander.los_radius > 0.0,
        "{commander:?}"
    );
    assert_eq!(catalog.role(commander.id), Role::Commander);
    let built: Vec<Role> = commander
        .build_options
        .iter()
        .map(|&o| catalog.role(o))
        .collect();
    for role in [Role::MetalExtractor, Role::EnergyProducer, Role::Factory] {
        assert!(
            built.contains(&role),
            "the commander builds no {role:?}: {built:?}"
        );
    }
    assert!(f
        .unit_defs
        .iter()
        .any(|u| !u.weapons.is_empty() && u.speed > 0.0));
    // the map the harness generated
    let info = &f.map.info;
    assert_eq!(info.width, layout.size_squares as f32 * 8.0);
    assert_eq!(info.metal_spots.len(), layout.metal_spots.len(), "{info:?}");
    assert_eq!(
        (info.min_wind, info.max_wind, info.tidal_strength),
        (layout.wind.0, layout.wind.1, layout.tidal)
    );
    assert!(
        layout
            .start_positions
            .iter()
            .any(|&(x, z)| (x - info.start_pos.x).abs() < 64.0
                && (z - info.start_pos.z).abs() < 64.0),
        "start {:?} is none of the map's {:?}",
        info.start_pos,
        layout.start_positions
    );
}

#[test]
fn balanced_annihilation_dumps_both_factions_ships_and_wind() {
    let archive = ba_archive()
        .unwrap_or_else(|e| panic!("the Balanced Annihilation game file needs the archive: {e}"));
    let game_type = archive.game_type.clone();
    let data = tempfile::tempdir().unwrap();
    // a map with lakes, so the shipyards' water is there to be read too
    let spec = TerrainSpec {
        kind: MapKind::Lakes,
        size: 256,
        seed: 0,
    };
    let layout = braiin_sim::testgame::terrain_layout(&spec).unwrap();
    let d = dump(
        GameChoice::Archive(archive),
        MapChoice::Terrain(spec),
        data.path(),
    );
    check_common(&d);
    let f = &d.file;
    assert_eq!(f.game.name, game_type);
    assert!(!f.game.version.is_empty() && game_type.ends_with(&f.game.version));
    assert!(d.map_facts.is_some(), "BA's rules report the map");
    let n = f.unit_defs.len();
    assert!((300..=450).contains(&n), "{n} unit defs");
    let catalog = f.catalog();
    for name in ["armcom", "corcom"] {
        let com = f.def_named(name).unwrap_or_else(|| panic!("no {name}"));
        assert!(com.is_builder && com.is_commander, "{com:?}");
        assert!(com.build_distance > 0.0 && com.los_radius > 0.0, "{com:?}");
        assert_eq!(catalog.role(com.id), Role::Commander);
        let roles: Vec<Role> = com.build_options.iter().map(|&o| catalog.role(o)).collect();
        for role in [Role::MetalExtractor, Role::EnergyProducer, Role::Factory] {
            assert!(roles.contains(&role), "{name} builds no {role:?}");
        }
        assert!(
            com.weapons.iter().any(|w| w.manual_fire),
            "{name}: no d-gun"
        );
    }
    let shipyards: Vec<&str> = f
        .unit_defs
        .iter()
        .filter(|u| catalog.role(u.id) == Role::Factory && u.min_water_depth > 0.0)
        .map(|u| u.name.as_str())
        .collect();
    assert!(shipyards.len() >= 2, "shipyards {shipyards:?}");
    let wind: Vec<&str> = f
        .unit_defs
        .iter()
        .filter(|u| u.wind_generator > 0.0)
        .map(|u| u.name.as_str())
        .collect();
    assert!(wind.len() >= 2, "wind generators {wind:?}");
    assert!(f.unit_defs.iter().any(|u| u.tidal_generator > 0.0));
    assert!(f.unit_defs.iter().any(|u| u.can_fly && u.speed > 0.0));
    assert!(f.unit_defs.iter().any(|u| u.can_hover && u.speed > 0.0));
    let ships: Vec<_> = f
        .unit_defs
        .iter()
        .filter(|u| u.speed > 0.0 && u.min_water_depth > 0.0)
        .collect();
    assert!(ships.len() >= 10, "{} ships", ships.len());
    assert!(ships.iter().any(|u| u.floats));
    let info = &f.map.info;
    assert_eq!((info.min_wind, info.max_wind), layout.wind);
    assert!(info.max_wind > 0.0);
    // vents are features: the AI sees those in its sight at start, each one of the map's
    for v in &info.geo_vents {
        assert!(
            layout
                .geovents
                .iter()
                .any(|&(x, z)| (x - v.x).abs() < 64.0 && (z - v.z).abs() < 64.0),
            "vent {v:?} is none of the map's {:?}",
            layout.geovents
        );
    }
    assert!(!info.metal_spots.is_empty());
    // the lakes are in the height field: water somewhere, land elsewhere
    let (lo, hi) = f.map.heights.range().unwrap();
    assert!(lo < 0.0 && hi > 0.0, "heights {lo}..{hi}");
    println!(
        "BA: {n} unit defs, {} bytes, {:.1} wall seconds; shipyards {shipyards:?}",
        d.bytes, d.wall_seconds
    );
}

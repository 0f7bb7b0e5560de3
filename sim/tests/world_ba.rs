//! Balanced Annihilation in the world, from the game file the engine wrote (`tests/data/ba_game.json`,
//! `braiin dump-game --game ba`): it loads, both factions play, and brAIIn against the scripted
//! opponent builds a real base and army.

use braiin_ai::ai::catalog::{Catalog, Role};
use braiin_ai::game_file::GameFile;
use braiin_sim::world::{PlayerKind, Seat, SimSummary, Simulation, WorldConfig};
use std::collections::BTreeMap;
use std::path::Path;

fn ba() -> GameFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ba_game.json");
    GameFile::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Units of each role a team completed.
fn built_by_role(catalog: &Catalog, summary: &SimSummary, team: usize) -> BTreeMap<String, u32> {
    let mut by_role = BTreeMap::new();
    for (name, &n) in &summary.teams[team].units_built {
        let def = catalog
            .defs()
            .values()
            .find(|d| &d.name == name)
            .expect("built units are the game's");
        *by_role
            .entry(format!("{:?}", catalog.role(def.id)))
            .or_insert(0) += n;
    }
    by_role
}

#[test]
fn the_ba_file_makes_a_world_of_both_factions() {
    let file = ba();
    let config = WorldConfig::from_game_file(
        &file,
        0,
        vec![Seat::from(PlayerKind::Idle), Seat::from(PlayerKind::Idle)],
    )
    .unwrap();
    assert_eq!(config.units.iter().count(), file.unit_defs.len());
    let sides: Vec<&str> = config
        .units
        .start_commanders()
        .iter()
        .map(|t| t.def.name.as_str())
        .collect();
    assert_eq!(sides, ["armcom", "corcom"]);
    assert_eq!(config.map.start_positions[0], file.map.info.start_pos);
    assert!(config.map.heights.is_some());
    let world = Simulation::new(config).unwrap();
    let name = |team| {
        let c = world.unit(world.commander(team).unwrap()).unwrap();
        world
            .unit_types()
            .get(c.def.unwrap())
            .unwrap()
            .def
            .name
            .clone()
    };
    assert_eq!((name(0), name(1)), ("armcom".into(), "corcom".into()));
    // A side chosen by name.
    let config = WorldConfig::from_game_file(
        &file,
        0,
        vec![
            Seat::from(PlayerKind::Idle).with_side("corcom"),
            Seat::from(PlayerKind::Idle).with_side("0"),
        ],
    )
    .unwrap();
    let world = Simulation::new(config).unwrap();
    let c = world.unit(world.commander(0).unwrap()).unwrap();
    assert_eq!(
        world.unit_types().get(c.def.unwrap()).unwrap().def.name,
        "corcom"
    );
}

/// A 1v1 of `first` against `second`, checking every game second that every building stands
/// where its type may (water buildings in water deep enough, land ones on land).
fn play_checked(config: WorldConfig) -> SimSummary {
    let mut world = Simulation::new(config).unwrap();
    let mut checked = 0;
    while world.step() {
        if world.frame() % 30 != 0 {
            continue;
        }
        for u in world.units() {
            let ty = world.unit_types().get(u.def.unwrap()).unwrap();
            if ty.is_building() {
                checked += 1;
                assert!(
                    world.map().suits(&ty.def, u.pos.x, u.pos.z),
                    "{} at {:?} (water depth {}) needs {}..{:?}",
                    ty.def.name,
                    u.pos,
                    world.map().depth_at(u.pos.x, u.pos.z),
                    ty.def.min_water_depth,
                    ty.def.max_water_depth
                );
            }
        }
    }
    assert!(checked > 0);
    world.summary()
}

#[test]
fn braiin_and_the_scripted_opponent_build_bases_and_armies_in_ba() {
    let file = ba();
    let catalog = file.catalog();
    for (seed, braiin_side) in [(1, "armcom"), (2, "corcom")] {
        let mut seats = vec![
            Seat::from(PlayerKind::Braiin).with_side(braiin_side),
            Seat::from(PlayerKind::Scripted),
        ];
        // The scripted opponent plays the other faction.
        seats[1].side = Some(
            if braiin_side == "armcom" {
                "corcom"
            } else {
                "armcom"
            }
            .into(),
        );
        let config = WorldConfig::from_game_file(&file, seed, seats)
            .unwrap()
            .minutes(20.0);
        let summary = play_checked(config);
        println!("{summary}");
        let ours = built_by_role(&catalog, &summary, 0);
        let theirs = built_by_role(&catalog, &summary, 1);
        println!("brAIIn ({braiin_side}) built {ours:?}; scripted built {theirs:?}");
        let n = |m: &BTreeMap<String, u32>, role: Role| {
            m.get(&format!("{role:?}")).copied().unwrap_or(0)
        };
        assert!(n(&ours, Role::MetalExtractor) >= 4, "{ours:?}\n{summary}");
        assert!(n(&ours, Role::EnergyProducer) >= 2, "{ours:?}\n{summary}");
        assert!(n(&ours, Role::Factory) >= 1, "{ours:?}\n{summary}");
        assert!(n(&ours, Role::Combat) >= 5, "{ours:?}\n{summary}");
        assert!(
            n(&theirs, Role::MetalExtractor) >= 2,
            "{theirs:?}\n{summary}"
        );
        assert!(n(&theirs, Role::Factory) >= 1, "{theirs:?}\n{summary}");
        assert!(n(&theirs, Role::Combat) >= 1, "{theirs:?}\n{summary}");
        assert!(summary.teams[0].metal_produced > 1000.0, "{summary}");
    }
}

#[test]
fn an_anti_nuke_never_fires_at_units_and_a_tower_beside_it_does() {
    let file = ba();
    let world_with = |tower: &str| {
        let config = WorldConfig::from_game_file(
            &file,
            0,
            vec![Seat::from(PlayerKind::Idle), Seat::from(PlayerKind::Idle)],
        )
        .unwrap();
        let mut world = Simulation::new(config).unwrap();
        let def = |name: &str| {
            world
                .unit_types()
                .iter()
                .find(|t| t.def.name == name)
                .map(|t| t.def.id)
                .unwrap()
        };
        let (tower_def, kbot_def) = (def(tower), def("armpw"));
        // 700 elmos from our commander (out of its reach), the kbot 150 elmos off the building:
        // in its sight and the tower's reach.
        let start = world.unit(world.commander(0).unwrap()).unwrap().pos;
        let toward_centre = if start.z < world.map().height / 2.0 {
            700.0
        } else {
            -700.0
        };
        let at = braiin_ai::game::Pos::new(start.x, start.y, start.z + toward_centre);
        world.place_unit(0, tower_def, at).unwrap();
        let kbot = world
            .place_unit(
                1,
                kbot_def,
                braiin_ai::game::Pos::new(at.x + 150.0, at.y, at.z),
            )
            .unwrap();
        let placed = world.frame();
        world.run_until(placed + 5 * 30);
        world.unit(kbot).map(|u| u.health)
    };
    let full = {
        let t = ba();
        t.unit_defs
            .iter()
            .find(|d| d.name == "armpw")
            .unwrap()
            .max_health
    };
    let beside_anti_nuke = world_with("armamd");
    let beside_tower = world_with("armllt");
    assert!(
        !beside_tower.is_some_and(|h| h >= full),
        "the tower hits: {beside_tower:?}"
    );
    assert!(
        beside_anti_nuke.is_some_and(|h| h > beside_tower.unwrap_or(0.0)),
        "the anti-nuke adds nothing: {beside_anti_nuke:?} against {beside_tower:?}"
    );
}

/// Health a light laser kbot has left after `seconds` under the fire of a peewee 150 elmos away
/// whose shots stray by `inaccuracy`.
fn target_health_after(inaccuracy: f32, seconds: i32) -> f32 {
    let mut file = ba();
    for def in file.unit_defs.iter_mut().filter(|d| d.name == "armpw") {
        for w in &mut def.weapons {
            w.inaccuracy = inaccuracy;
        }
    }
    let config = WorldConfig::from_game_file(
        &file,
        0,
        vec![Seat::from(PlayerKind::Idle), Seat::from(PlayerKind::Idle)],
    )
    .unwrap();
    let mut world = Simulation::new(config).unwrap();
    let id = |world: &Simulation, name: &str| world.unit_types().by_name(name).unwrap().def.id;
    let (pw, ak) = (id(&world, "armpw"), id(&world, "corak"));
    let at = braiin_ai::game::Pos::new(2048.0, 0.0, 2048.0);
    world.place_unit(0, pw, at).unwrap();
    let target = world
        .place_unit(1, ak, braiin_ai::game::Pos::new(at.x + 150.0, 0.0, at.z))
        .unwrap();
    world.run_until(world.frame() + seconds * 30);
    world.unit(target).map_or(0.0, |u| u.health)
}

#[test]
fn stray_shots_deal_less_damage_the_farther_they_stray() {
    let full = 260.0;
    let (sure, stray) = (target_health_after(0.0, 2), target_health_after(0.3, 2));
    assert!(sure < full, "the peewee hits: {sure}");
    assert!(
        full - stray < 0.2 * (full - sure),
        "shots that stray by 45 elmos at 150 hit a light kbot (21 elmos wide) less than a fifth as \
         often: {} against {} damage",
        full - stray,
        full - sure
    );
}

#[test]
fn the_combat_script_places_both_groups_and_the_larger_one_wins() {
    let seat = |units: &str| {
        Seat::new(Box::new(braiin_ai::ai::Ai::new()))
            .with_option("script", "combat")
            .with_option("combat_units", units)
            .with_option("learning", "false")
    };
    let config = WorldConfig::from_game_file(&ba(), 0, vec![seat("armpw:12"), seat("corak:4")])
        .unwrap()
        .minutes(1.0);
    let mut world = Simulation::new(config).unwrap();
    let count = |world: &Simulation, team: i32, name: &str| {
        let def = world.unit_types().by_name(name).unwrap().def.id;
        world
            .units()
            .iter()
            .filter(|u| u.team == team && u.def == Some(def))
            .count()
    };
    world.run_until(60);
    assert_eq!(
        (count(&world, 0, "armpw"), count(&world, 1, "corak")),
        (12, 4)
    );
    world.run();
    assert_eq!(count(&world, 1, "corak"), 0, "the four A.K.s fell");
    assert!(count(&world, 0, "armpw") >= 8, "most Peewees stand");
    // the commanders at their starts were left out of it
    assert!(world.commander(0).is_some() && world.commander(1).is_some());
}

/// BA's tech 2 as the catalog finds it from the unit defs alone: the advanced labs and vehicle
/// plants open it (their constructors build moho extractors), the hovercraft platform, which also
/// needs a constructor, does not; and each factory's constructor is the one that builds the
/// economy (not the advanced lab's fast assistant or the combat engineer).
#[test]
fn the_catalog_finds_bas_tech_two_from_the_unit_defs() {
    let file = ba();
    let catalog = file.catalog();
    let id = |name: &str| file.def_named(name).unwrap_or_else(|| panic!("{name}")).id;
    for lab in ["armalab", "armavp", "coralab", "coravp"] {
        assert!(catalog.opens_tech_two(id(lab)), "{lab}");
    }
    for other in ["armlab", "armvp", "armhp", "corhp", "corlab"] {
        assert!(!catalog.opens_tech_two(id(other)), "{other}");
    }
    for (factory, constructor) in [
        ("armalab", "armack"),
        ("armavp", "armacv"),
        ("coralab", "corack"),
        ("coravp", "coracv"),
        ("armlab", "armck"),
        ("corvp", "corcv"),
    ] {
        assert_eq!(
            catalog.best_constructor(id(factory)),
            Some(id(constructor)),
            "{factory}"
        );
        assert_eq!(
            catalog.is_advanced_constructor(id(constructor)),
            catalog.opens_tech_two(id(factory)),
            "{constructor}"
        );
    }
    for helper in ["armfark", "consul", "armch"] {
        assert!(!catalog.is_advanced_constructor(id(helper)), "{helper}");
    }
}

/// With its economy grown, brAIIn builds a tech-2 factory and advanced constructors in BA.
#[test]
fn braiin_reaches_tech_two_in_ba() {
    let file = ba();
    let catalog = file.catalog();
    let mut reached = 0;
    for seed in [1, 2] {
        let seats = vec![
            Seat::from(PlayerKind::Braiin).with_side("armcom"),
            Seat::from(PlayerKind::Scripted).with_side("corcom"),
        ];
        let config = WorldConfig::from_game_file(&file, seed, seats)
            .unwrap()
            .minutes(20.0);
        let mut world = Simulation::new(config).unwrap();
        world.run();
        let summary = world.summary();
        let built = &summary.teams[0].units_built;
        let of = |test: &dyn Fn(braiin_ai::game::UnitDefId) -> bool| -> u32 {
            built
                .iter()
                .filter(|(name, _)| file.def_named(name).is_some_and(|d| test(d.id)))
                .map(|(_, &n)| n)
                .sum()
        };
        let labs = of(&|d| catalog.opens_tech_two(d));
        let constructors = of(&|d| catalog.is_advanced_constructor(d));
        println!(
            "seed {seed}: tech-2 factories {labs}, advanced constructors {constructors}: {built:?}"
        );
        if labs >= 1 && constructors >= 1 {
            reached += 1;
        }
    }
    assert!(reached >= 1, "no game reached tech 2");
}

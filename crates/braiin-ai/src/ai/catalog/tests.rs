//! Tests of the classification, and the small TA-like unit set the AI's unit tests use.

use super::*;
use crate::game::WeaponDef;

/// A small TA-like set of unit types, numbered as listed; used by the AI's unit tests.
pub fn test_defs() -> Vec<UnitDef> {
    let weapon = |range: f32, damage: f32| WeaponDef {
        name: "gun".into(),
        range,
        damage,
        reload_time: 1.0,
        ..WeaponDef::default()
    };
    // Costs: metal, energy, build time.
    let base = |id: i32, name: &str, [metal_cost, energy_cost, build_time]: [f32; 3]| UnitDef {
        id: UnitDefId(id),
        name: name.into(),
        human_name: name.into(),
        metal_cost,
        energy_cost,
        build_time,
        max_health: 100.0,
        footprint: (2, 2),
        ..UnitDef::default()
    };
    vec![
        UnitDef {
            worker_time: 300.0,
            speed: 1.25,
            can_move: true,
            is_builder: true,
            is_commander: true,
            metal_make: 1.5,
            energy_make: 25.0,
            build_options: vec![UnitDefId(3), UnitDefId(4), UnitDefId(5), UnitDefId(7)],
            weapons: vec![weapon(300.0, 100.0)],
            max_health: 3000.0,
            ..base(1, "boss", [2500.0, 25000.0, 75000.0])
        },
        UnitDef {
            worker_time: 80.0,
            speed: 1.2,
            can_move: true,
            is_builder: true,
            build_options: vec![UnitDefId(3), UnitDefId(4), UnitDefId(5), UnitDefId(7)],
            ..base(2, "worker", [110.0, 1600.0, 3450.0])
        },
        UnitDef {
            worker_time: 100.0,
            is_builder: true,
            build_options: vec![UnitDefId(2), UnitDefId(6)],
            footprint: (6, 6),
            ..base(3, "lab", [650.0, 1200.0, 6500.0])
        },
        UnitDef {
            extracts_metal: 0.001,
            energy_upkeep: 3.0,
            ..base(4, "drill", [50.0, 520.0, 1800.0])
        },
        UnitDef {
            energy_upkeep: -20.0,
            ..base(5, "sun", [150.0, 0.0, 2800.0])
        },
        UnitDef {
            speed: 2.8,
            can_move: true,
            weapons: vec![weapon(180.0, 12.0)],
            max_health: 300.0,
            ..base(6, "grunt", [47.0, 900.0, 1420.0])
        },
        UnitDef {
            weapons: vec![weapon(430.0, 40.0)],
            max_health: 560.0,
            ..base(7, "tower", [86.0, 680.0, 2660.0])
        },
    ]
}

/// Ids of [`ba_defs`], numbered as listed.
pub mod ba {
    pub const COMMANDER: i32 = 1;
    pub const KBOT_LAB: i32 = 2;
    pub const VEHICLE_PLANT: i32 = 3;
    pub const SHIPYARD: i32 = 4;
    pub const AIR_PLANT: i32 = 5;
    pub const EXTRACTOR: i32 = 6;
    pub const SOLAR: i32 = 7;
    pub const WIND: i32 = 8;
    pub const TIDAL: i32 = 9;
    pub const GEO: i32 = 10;
    pub const TOWER: i32 = 11;
    pub const AA_TOWER: i32 = 12;
    pub const CON_KBOT: i32 = 13;
    pub const RAIDER: i32 = 14;
    pub const ASSAULT: i32 = 15;
    pub const AA_KBOT: i32 = 16;
    pub const MINELAYER: i32 = 17;
    pub const CON_VEHICLE: i32 = 18;
    pub const FAST_TANK: i32 = 19;
    pub const CON_SHIP: i32 = 20;
    pub const BOAT: i32 = 21;
    pub const AIR_CON: i32 = 22;
    pub const FIGHTER: i32 = 23;
    pub const ADV_KBOT_LAB: i32 = 24;
    pub const ADV_CON_KBOT: i32 = 25;
    pub const MINE: i32 = 26;
    pub const ADV_KBOT: i32 = 27;
    pub const MOHO: i32 = 28;
    pub const FUSION: i32 = 29;
    pub const CONVERTER: i32 = 30;
}

/// A unit set shaped like Balanced Annihilation's (one faction, the figures of its defs
/// rounded): a shipyard cheaper than the land factories but needing 30 elmos of water, wind
/// and tidal generators whose output depends on the map, a geothermal plant, a minelayer
/// cheaper than the construction vehicle, anti-air, a commander with a manual-fire weapon of
/// 99,999 damage, a tech-2 lab, constructor, extractor and fusion plant, and an energy converter
/// the game's rules run (70 energy into 1 metal per second).
pub fn ba_defs() -> Vec<UnitDef> {
    use ba::*;
    let gun = |range: f32, damage: f32, reload_time: f32| WeaponDef {
        name: "gun".into(),
        range,
        damage,
        reload_time,
        ..WeaponDef::default()
    };
    let aa = |range: f32, damage: f32| WeaponDef {
        air_only: true,
        ..gun(range, damage, 1.0)
    };
    let ids = |v: &[i32]| v.iter().map(|&i| UnitDefId(i)).collect::<Vec<_>>();
    let base = |id: i32, name: &str, metal: f32, energy: f32, build_time: f32| UnitDef {
        id: UnitDefId(id),
        name: name.into(),
        human_name: name.into(),
        metal_cost: metal,
        energy_cost: energy,
        build_time,
        max_health: 500.0,
        footprint: (4, 4),
        min_water_depth: -10e6,
        ..UnitDef::default()
    };
    let mobile = |d: UnitDef, speed: f32| UnitDef {
        speed,
        can_move: true,
        footprint: (2, 2),
        ..d
    };
    let builder = |d: UnitDef, worker: f32, options: &[i32]| UnitDef {
        is_builder: true,
        worker_time: worker,
        build_options: ids(options),
        ..d
    };
    let factory = |id, name, metal, options: &[i32]| UnitDef {
        footprint: (8, 8),
        ..builder(
            base(id, name, metal, metal * 2.0, metal * 10.0),
            100.0,
            options,
        )
    };
    // An extractor of `rate` per spot that takes `upkeep` energy per second.
    let extractor = |id, name, metal, energy, build_time, rate, upkeep| UnitDef {
        extracts_metal: rate,
        energy_upkeep: upkeep,
        footprint: (3, 3),
        ..base(id, name, metal, energy, build_time)
    };
    // One weapon, and the health to carry it.
    let armed = |d: UnitDef, weapon: WeaponDef, max_health: f32| UnitDef {
        weapons: vec![weapon],
        max_health,
        ..d
    };
    let land_eco = [
        EXTRACTOR, SOLAR, WIND, TIDAL, GEO, TOWER, AA_TOWER, CONVERTER,
    ];
    let mut com_options = vec![KBOT_LAB, VEHICLE_PLANT, SHIPYARD, AIR_PLANT];
    com_options.extend(land_eco);
    let mut con_kbot_options = vec![KBOT_LAB, VEHICLE_PLANT, ADV_KBOT_LAB];
    con_kbot_options.extend(land_eco);
    vec![
        UnitDef {
            is_commander: true,
            metal_make: 1.5,
            energy_make: 25.0,
            max_health: 3000.0,
            weapons: vec![
                gun(300.0, 75.0, 1.0),
                WeaponDef {
                    manual_fire: true,
                    ..gun(250.0, 99999.0, 1.0)
                },
            ],
            ..builder(
                mobile(base(COMMANDER, "com", 2500.0, 25000.0, 75000.0), 37.0),
                300.0,
                &com_options,
            )
        },
        factory(
            KBOT_LAB,
            "klab",
            645.0,
            &[CON_KBOT, RAIDER, ASSAULT, AA_KBOT],
        ),
        factory(
            VEHICLE_PLANT,
            "vplant",
            793.0,
            &[MINELAYER, CON_VEHICLE, FAST_TANK],
        ),
        UnitDef {
            min_water_depth: 30.0,
            ..factory(SHIPYARD, "yard", 453.0, &[CON_SHIP, BOAT])
        },
        factory(AIR_PLANT, "aplant", 907.0, &[AIR_CON, FIGHTER]),
        extractor(EXTRACTOR, "mex", 50.0, 520.0, 1800.0, 0.001, 3.0),
        UnitDef {
            energy_upkeep: -20.0,
            ..base(SOLAR, "solar", 150.0, 0.0, 2800.0)
        },
        UnitDef {
            wind_generator: 25.0,
            ..base(WIND, "wind", 37.0, 175.0, 1600.0)
        },
        UnitDef {
            tidal_generator: 1.0,
            min_water_depth: 20.0,
            ..base(TIDAL, "tidal", 90.0, 700.0, 2100.0)
        },
        UnitDef {
            energy_make: 300.0,
            needs_geo: true,
            ..base(GEO, "geo", 560.0, 13000.0, 13000.0)
        },
        UnitDef {
            weapons: vec![gun(430.0, 75.0, 1.0)],
            ..base(TOWER, "llt", 85.0, 680.0, 2600.0)
        },
        UnitDef {
            weapons: vec![aa(800.0, 120.0)],
            ..base(AA_TOWER, "aatower", 75.0, 900.0, 2200.0)
        },
        builder(
            mobile(base(CON_KBOT, "ck", 120.0, 1600.0, 3500.0), 40.0),
            90.0,
            &con_kbot_options,
        ),
        armed(
            mobile(base(RAIDER, "raider", 47.0, 900.0, 1400.0), 80.0),
            gun(180.0, 12.0, 0.2),
            300.0,
        ),
        armed(
            mobile(base(ASSAULT, "assault", 130.0, 1300.0, 2600.0), 45.0),
            gun(300.0, 80.0, 1.2),
            900.0,
        ),
        UnitDef {
            weapons: vec![aa(700.0, 100.0)],
            ..mobile(base(AA_KBOT, "aakbot", 100.0, 1100.0, 2100.0), 50.0)
        },
        builder(
            mobile(base(MINELAYER, "minelayer", 60.0, 800.0, 2500.0), 60.0),
            50.0,
            &[MINE],
        ),
        builder(
            mobile(base(CON_VEHICLE, "cv", 145.0, 1800.0, 4000.0), 50.0),
            100.0,
            &[
                VEHICLE_PLANT,
                KBOT_LAB,
                EXTRACTOR,
                SOLAR,
                WIND,
                TIDAL,
                GEO,
                TOWER,
            ],
        ),
        armed(
            mobile(base(FAST_TANK, "tank", 100.0, 1000.0, 1800.0), 110.0),
            gun(200.0, 15.0, 0.3),
            600.0,
        ),
        UnitDef {
            min_water_depth: 15.0,
            ..builder(
                mobile(base(CON_SHIP, "cs", 250.0, 2000.0, 5000.0), 60.0),
                120.0,
                &[SHIPYARD, TIDAL, EXTRACTOR],
            )
        },
        UnitDef {
            min_water_depth: 15.0,
            weapons: vec![gun(400.0, 100.0, 1.0)],
            max_health: 1500.0,
            ..mobile(base(BOAT, "boat", 300.0, 2500.0, 4000.0), 60.0)
        },
        UnitDef {
            can_fly: true,
            ..builder(
                mobile(base(AIR_CON, "ca", 110.0, 3000.0, 6000.0), 150.0),
                60.0,
                &[AIR_PLANT, EXTRACTOR, SOLAR, WIND],
            )
        },
        UnitDef {
            can_fly: true,
            weapons: vec![aa(500.0, 60.0)],
            ..mobile(base(FIGHTER, "fighter", 90.0, 2500.0, 3500.0), 300.0)
        },
        factory(ADV_KBOT_LAB, "alab", 2900.0, &[ADV_CON_KBOT, ADV_KBOT]),
        builder(
            mobile(base(ADV_CON_KBOT, "ack", 450.0, 6000.0, 10000.0), 35.0),
            200.0,
            &[ADV_KBOT_LAB, MOHO, FUSION, KBOT_LAB],
        ),
        UnitDef {
            weapons: vec![gun(64.0, 800.0, 1.0)],
            footprint: (1, 1),
            ..base(MINE, "mine", 10.0, 100.0, 300.0)
        },
        armed(
            mobile(base(ADV_KBOT, "advkbot", 600.0, 9000.0, 15000.0), 40.0),
            gun(500.0, 300.0, 1.5),
            3000.0,
        ),
        extractor(MOHO, "moho", 600.0, 7000.0, 14000.0, 0.004, 20.0),
        UnitDef {
            energy_make: 1000.0,
            ..base(FUSION, "fusion", 3500.0, 17000.0, 60000.0)
        },
        UnitDef {
            converts_energy: 70.0,
            conversion_ratio: 1.0 / 70.0,
            footprint: (3, 3),
            ..base(CONVERTER, "converter", 1.0, 1150.0, 2600.0)
        },
    ]
}

#[test]
fn ba_like_roles_tech_and_constructors() {
    use ba::*;
    let c = Catalog::new(ba_defs());
    let role = |i| c.role(UnitDefId(i));
    assert_eq!(role(WIND), Role::EnergyProducer, "wind makes energy");
    assert_eq!(role(TIDAL), Role::EnergyProducer, "so does the tide");
    assert_eq!(role(MINE), Role::Defence);
    assert_eq!(role(MINELAYER), Role::MobileBuilder);
    assert_eq!(role(SHIPYARD), Role::Factory);
    assert_eq!(role(CONVERTER), Role::Converter);
    // The construction vehicle, not the cheaper minelayer.
    let constructor = |i| c.best_constructor(UnitDefId(i));
    assert_eq!(constructor(VEHICLE_PLANT), Some(UnitDefId(CON_VEHICLE)));
    assert_eq!(constructor(KBOT_LAB), Some(UnitDefId(CON_KBOT)));
    // Tech levels from the build tree.
    let tech = |i| c.tech(UnitDefId(i));
    assert_eq!(
        [
            tech(KBOT_LAB),
            tech(RAIDER),
            tech(ADV_KBOT_LAB),
            tech(ADV_CON_KBOT),
            tech(MOHO)
        ],
        [0, 1, 1, 2, 2]
    );
    assert!(c.is_advanced(UnitDefId(FUSION)) && !c.is_advanced(UnitDefId(SOLAR)));
    // An advanced constructor builds the advanced extractor; a basic one the basic.
    let extractor = |i| c.best_extractor(UnitDefId(i));
    assert_eq!(extractor(ADV_CON_KBOT), Some(UnitDefId(MOHO)));
    assert_eq!(extractor(CON_KBOT), Some(UnitDefId(EXTRACTOR)));
    // Mines are no towers; the anti-air tower is for aircraft only.
    assert_eq!(c.best_defence(UnitDefId(COMMANDER)), Some(UnitDefId(TOWER)));
    assert_eq!(
        c.defence_candidates(UnitDefId(COMMANDER), true),
        vec![UnitDefId(AA_TOWER)]
    );
    assert!(c.is_air_factory(UnitDefId(AIR_PLANT)));
    assert!(!c.is_air_factory(UnitDefId(KBOT_LAB)));
}

#[test]
fn the_manual_fire_weapon_does_not_count_and_absurd_damage_is_capped() {
    let c = Catalog::new(ba_defs());
    let com = c.def(UnitDefId(ba::COMMANDER)).unwrap();
    assert_eq!(com.dps(), 75.0, "the laser only");
    let one_shot = WeaponDef {
        damage: 99999.0,
        reload_time: 1.0,
        ..WeaponDef::default()
    };
    assert_eq!(one_shot.dps(), crate::game::MAX_WEAPON_DPS);
}

#[test]
fn an_anti_nuke_is_no_combat_unit_and_a_missile_fires_as_fast_as_it_is_stockpiled() {
    // BA's Hedgehog: a vehicle whose one weapon (500 damage every 2 s on paper) shoots missiles
    // down and nothing else. A factory that took it for its best combat unit built nothing else.
    let mut defs = ba_defs();
    let hedgehog = UnitDef {
        id: UnitDefId(900),
        name: "hedgehog".into(),
        weapons: vec![WeaponDef {
            range: 72000.0,
            damage: 500.0,
            reload_time: 2.0,
            interceptor: true,
            stockpile_time: 90.0,
            ..WeaponDef::default()
        }],
        ..defs
            .iter()
            .find(|d| d.id == UnitDefId(ba::RAIDER))
            .unwrap()
            .clone()
    };
    defs.push(hedgehog);
    let c = Catalog::new(defs);
    assert_eq!(c.def(UnitDefId(900)).unwrap().dps(), 0.0);
    assert_ne!(c.role(UnitDefId(900)), Role::Combat);
    let missile = WeaponDef {
        damage: 3000.0,
        reload_time: 2.0,
        stockpile_time: 60.0,
        ..WeaponDef::default()
    };
    assert_eq!(missile.dps(), 50.0);
    let emp = WeaponDef {
        damage: 3000.0,
        reload_time: 1.0,
        paralyzer: true,
        ..WeaponDef::default()
    };
    assert_eq!(emp.dps(), 0.0, "paralysis destroys nothing");
}

#[test]
fn energy_is_chosen_by_what_the_map_gives() {
    use ba::*;
    let c = Catalog::new(ba_defs());
    let com = UnitDefId(COMMANDER);
    let windy = MapInfo {
        min_wind: 5.0,
        max_wind: 25.0,
        ..MapInfo::default()
    };
    let calm = MapInfo {
        max_wind: 3.0,
        ..MapInfo::default()
    };
    // No water by the base, no vents: wind on a windy map, solar on a calm one.
    assert_eq!(
        c.energy_candidates(com, &windy, -50.0),
        vec![UnitDefId(WIND), UnitDefId(SOLAR)]
    );
    assert_eq!(
        c.energy_candidates(com, &calm, -50.0),
        vec![UnitDefId(SOLAR), UnitDefId(WIND)]
    );
    // Vents and water bring the geothermal and tidal plants in.
    let rich = MapInfo {
        tidal_strength: 20.0,
        geo_vents: vec![crate::game::Pos::new(100.0, 0.0, 100.0)],
        ..calm
    };
    let options = c.energy_candidates(com, &rich, 40.0);
    assert!(options.contains(&UnitDefId(TIDAL)), "{options:?}");
    assert!(options.contains(&UnitDefId(GEO)), "{options:?}");
    assert_eq!(options[0], UnitDefId(GEO), "300 energy for 1860: the best");
    assert!(
        options.iter().position(|&o| o == UnitDefId(TIDAL))
            < options.iter().position(|&o| o == UnitDefId(WIND)),
        "a calm map's wind is worth less than the tide: {options:?}"
    );
}

#[test]
fn a_factory_makes_a_mix_and_anti_air_once_aircraft_are_seen() {
    use ba::*;
    let c = Catalog::new(ba_defs());
    let lab = UnitDefId(KBOT_LAB);
    let mix = c.combat_mix(lab, false);
    let units: Vec<UnitDefId> = mix.iter().map(|m| m.0).collect();
    assert_eq!(
        units,
        vec![UnitDefId(ASSAULT), UnitDefId(RAIDER)],
        "the assault kbot's range puts it first: {mix:?}"
    );
    let total: f32 = mix.iter().map(|m| m.1).sum();
    assert!((total - 1.0).abs() < 1e-4, "{mix:?}");
    let with_aa = c.combat_mix(lab, true);
    let aa = with_aa.iter().find(|m| m.0 == UnitDefId(AA_KBOT)).unwrap();
    assert!((aa.1 - ANTI_AIR_SHARE).abs() < 1e-4, "{with_aa:?}");
}

#[test]
fn roles_come_from_properties() {
    let c = Catalog::new(test_defs());
    let roles: Vec<Role> = (1..=7).map(|i| c.role(UnitDefId(i))).collect();
    assert_eq!(
        roles,
        vec![
            Role::Commander,
            Role::MobileBuilder,
            Role::Factory,
            Role::MetalExtractor,
            Role::EnergyProducer,
            Role::Combat,
            Role::Defence
        ]
    );
}

#[test]
fn picks_buildings_for_a_builder() {
    let c = Catalog::new(test_defs());
    assert_eq!(c.best_extractor(UnitDefId(1)), Some(UnitDefId(4)));
    assert_eq!(c.best_energy(UnitDefId(2)), Some(UnitDefId(5)));
    assert_eq!(c.best_factory(UnitDefId(1)), Some(UnitDefId(3)));
    assert_eq!(c.best_combat(UnitDefId(3)), Some(UnitDefId(6)));
    assert_eq!(c.best_constructor(UnitDefId(3)), Some(UnitDefId(2)));
    assert_eq!(c.best_factory(UnitDefId(6)), None);
}

#[test]
fn names_do_not_matter() {
    let mut defs = test_defs();
    for d in &mut defs {
        d.name = "x".into();
        d.human_name = "x".into();
    }
    let c = Catalog::new(defs);
    assert_eq!(c.role(UnitDefId(4)), Role::MetalExtractor);
}

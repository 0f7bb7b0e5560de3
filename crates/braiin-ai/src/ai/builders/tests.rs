//! Tests of the builders' rules: exit lanes, what feeds another factory.

use super::*;
use crate::ai::catalog;
use crate::ai::fake::FakeGame;
use crate::game::Feature;

fn world() -> (FakeGame, World) {
    let game = FakeGame::new(catalog::tests::test_defs());
    let world = World::new(&game);
    (game, world)
}

#[test]
fn the_lane_in_front_of_a_factory_is_kept_free() {
    let (_, world) = world();
    // A factory in the map's south-west quarter faces the centre: east or north.
    let factory = Pos::new(500.0, 0.0, 3500.0);
    let ahead = match facing_towards(factory, world.map.width, world.map.height) {
        1 => Pos::new(650.0, 0.0, 3500.0),
        2 => Pos::new(500.0, 0.0, 3350.0),
        f => panic!("a factory south-west of the centre faced {f}"),
    };
    assert!(in_exit_lane(&world, factory, ahead, 16.0));
    // Behind it, or well to the side, is fine.
    let behind = Pos::new(2.0 * factory.x - ahead.x, 0.0, 2.0 * factory.z - ahead.z);
    assert!(!in_exit_lane(&world, factory, behind, 16.0));
    let side = Pos::new(
        factory.x + (ahead.z - factory.z) * 2.0,
        0.0,
        factory.z + (ahead.x - factory.x) * 2.0,
    );
    assert!(!in_exit_lane(&world, factory, side, 16.0));
}

#[test]
fn another_factory_needs_the_metal_income_to_feed_it() {
    let (mut game, mut world) = world();
    let cmd = game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
    let lab = game.spawn(3, Pos::new(700.0, 0.0, 700.0), 0);
    world.refresh_own(&game);
    let def = world.own[&cmd].def;
    assert_eq!(world.count_finished(Role::Factory), 1, "{lab}");
    let draw = world.catalog.factory_metal_draw(UnitDefId(3));
    assert!(draw > 3.0, "lab draw {draw}");
    let state = |current: f32, income: f32| ResourceState {
        current,
        income,
        usage: 0.0,
        storage: 1000.0,
    };
    let energy = state(500.0, 50.0);
    let needed = FACTORY_INCOME_MARGIN * draw * 2.0;
    let offered = |metal: ResourceState, energy: ResourceState| {
        worth_it(&world, def, BuildAction::Factory, &metal, &energy)
    };
    assert!(!offered(state(100.0, needed - 0.5), energy));
    assert!(offered(state(100.0, needed + 0.5), energy));
    // Metal piling up: a factory is worth it whatever the income.
    assert!(offered(state(600.0, 1.0), energy));
    // Never into an empty energy store.
    assert!(!offered(state(100.0, needed + 0.5), state(10.0, 50.0)));
    // Energy into a full store is not offered; into a draining one it is.
    let full = state(900.0, 50.0);
    assert!(!worth_it(
        &world,
        def,
        BuildAction::EnergyBuilding,
        &full,
        &full
    ));
    let draining = ResourceState {
        usage: 80.0,
        ..full
    };
    assert!(worth_it(
        &world,
        def,
        BuildAction::EnergyBuilding,
        &full,
        &draining
    ));
}

#[test]
fn builders_reclaim_the_richest_wrecks_for_the_way_and_keep_off_armed_enemies() {
    let (mut game, mut world) = world();
    let at = Pos::new(500.0, 0.0, 500.0);
    let wreck = |x: f32, z: f32, metal: f32| Feature {
        pos: Pos::new(x, 0.0, z),
        metal,
    };
    // Three wrecks of 40 metal 600 elmos away, one of 200 at 1400, a lone 30 beside the builder.
    game.features = vec![
        wreck(1100.0, 500.0, 40.0),
        wreck(1150.0, 520.0, 40.0),
        wreck(1120.0, 560.0, 40.0),
        wreck(500.0, 1900.0, 200.0),
        wreck(520.0, 520.0, 30.0),
    ];
    let site = |game: &FakeGame, world: &World| reclaim_site(game, world, at, |_| true);
    let (pos, metal) = site(&game, &world).expect("a field worth the walk");
    assert_eq!((pos.x, metal), (1100.0, 120.0), "the near field");
    // An armed enemy seen by the field leaves the far wreck.
    let enemy = game.spawn(6, Pos::new(1200.0, 0.0, 600.0), 1);
    world.frame = 10;
    world.enemies.insert(
        enemy,
        crate::ai::world::Enemy {
            def: Some(UnitDefId(6)),
            pos: Pos::new(1200.0, 0.0, 600.0),
            seen_frame: 5,
            visible: true,
        },
    );
    assert_eq!(site(&game, &world).map(|(p, _)| p.z), Some(1900.0));
    // What is out of reach (the commander's range) is left, and a lone small wreck is not worth it.
    let near = |p: &Pos| p.distance_2d(at) < 300.0;
    assert_eq!(reclaim_site(&game, &world, at, near), None);
}

#[test]
fn the_first_tech_two_factory_is_offered_and_saved_up_for_once_the_economy_carries_it() {
    use crate::ai::catalog::tests::{ba, ba_defs};
    let mut game = FakeGame::new(ba_defs());
    game.spawn(ba::KBOT_LAB, Pos::new(700.0, 0.0, 700.0), 0);
    game.spawn(ba::VEHICLE_PLANT, Pos::new(900.0, 0.0, 700.0), 0);
    let world = World::new(&game);
    let builder = UnitDefId(ba::CON_KBOT);
    let state = |current: f32, income: f32| ResourceState {
        current,
        income,
        usage: income,
        storage: 1000.0,
    };
    // The factories spend the metal as it comes: the store is near empty.
    let rich_income = build_choice::ADVANCED_METAL_INCOME + 0.5;
    let (poor, rich) = (state(20.0, 5.0), state(20.0, rich_income));
    let energy = state(800.0, 300.0);
    assert!(!build_choice::advanced_due(&world, &poor, &energy));
    assert!(!worth_it(
        &world,
        builder,
        BuildAction::Factory,
        &poor,
        &energy
    ));
    assert!(build_choice::advanced_due(&world, &rich, &energy));
    assert!(worth_it(
        &world,
        builder,
        BuildAction::Factory,
        &rich,
        &energy
    ));
    // Not within a minute's income, and still first: it is saved up for.
    let candidates = build_choice::factory_candidates(&world, builder, &rich, &energy);
    assert_eq!(
        candidates.first(),
        Some(&UnitDefId(ba::ADV_KBOT_LAB)),
        "{candidates:?}"
    );
    assert!(!build_choice::affordable(
        &world,
        UnitDefId(ba::ADV_KBOT_LAB),
        &rich
    ));
    // Never into an empty energy store.
    assert!(!worth_it(
        &world,
        builder,
        BuildAction::Factory,
        &rich,
        &state(10.0, 300.0)
    ));
    // The commander cannot build it, and a construction kbot of ours can: the commander starts no
    // factory meanwhile (one factory is started at a time), even with the income for one.
    let commander = UnitDefId(ba::COMMANDER);
    let flush = state(20.0, 100.0);
    assert!(worth_it(
        &world,
        commander,
        BuildAction::Factory,
        &flush,
        &energy
    ));
    game.spawn(ba::CON_KBOT, Pos::new(600.0, 0.0, 600.0), 0);
    let world = World::new(&game);
    assert!(!worth_it(
        &world,
        commander,
        BuildAction::Factory,
        &flush,
        &energy
    ));
    // Once one stands, another is no longer due.
    game.spawn(ba::ADV_KBOT_LAB, Pos::new(1100.0, 0.0, 700.0), 0);
    let world = World::new(&game);
    assert!(!build_choice::advanced_due(&world, &rich, &energy));
}

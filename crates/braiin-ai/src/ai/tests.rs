//! Tests of the AI as a whole: its first orders, the tables across games, the frame cost.

use super::*;
use crate::game::{Pos, UnitDefId, UnitId};
use fake::FakeGame;

/// A fake game with a data dir of its own (kept while the returned guard lives).
fn game_with_data_dir() -> (tempfile::TempDir, FakeGame) {
    let dir = tempfile::tempdir().unwrap();
    let mut game = FakeGame::new(catalog::tests::test_defs());
    game.data_dir = Some(dir.path().to_path_buf());
    (dir, game)
}

/// Starts an AI without exploration in `game`, with a commander at (500, 500).
fn start_commander(game: &mut FakeGame) -> (Ai, crate::game::UnitId) {
    game.options.insert("epsilon".into(), "0".into());
    let cmd = game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
    let mut ai = Ai::new();
    ai.handle_event(game, &Event::Init { team: 0 });
    (ai, cmd)
}

/// The commander alone on 100 metal, 20 frames into the game.
fn commander_short_of_metal() -> (FakeGame, Ai, crate::game::UnitId) {
    let mut game = FakeGame::new(catalog::tests::test_defs());
    game.metal.current = 100.0;
    let (mut ai, cmd) = start_commander(&mut game);
    game.run_to(&mut ai, 20);
    (game, ai, cmd)
}

#[test]
fn commander_builds_extractor_on_nearest_spot_then_energy() {
    // Short of metal: an extractor first.
    let (mut game, mut ai, cmd) = commander_short_of_metal();
    let orders = game.build_orders();
    assert_eq!(orders.len(), 1, "{orders:?}");
    assert_eq!(orders[0], (cmd, UnitDefId(4), Pos::new(600.0, 0.0, 500.0)));
    // The construction starts and finishes; then comes the energy building.
    let mex = game.spawn(4, Pos::new(600.0, 0.0, 500.0), 0);
    ai.handle_event(
        &mut game,
        &Event::UnitCreated {
            unit: mex,
            builder: Some(cmd),
        },
    );
    game.run_to(&mut ai, 30);
    assert_eq!(game.build_orders().len(), 1, "no new order while building");
    // The extractor draws energy: now energy is what the economy lacks.
    game.energy.usage = 5.0;
    game.energy.current = 200.0;
    ai.handle_event(&mut game, &Event::UnitFinished { unit: mex });
    game.run_to(&mut ai, 50);
    let orders = game.build_orders();
    assert_eq!(orders.len(), 2, "{orders:?}");
    assert_eq!((orders[1].0, orders[1].1), (cmd, UnitDefId(5)));
}

#[test]
fn an_early_idle_report_does_not_end_a_build_order() {
    let mut game = FakeGame::new(catalog::tests::test_defs());
    let (mut ai, cmd) = start_commander(&mut game);
    game.run_to(&mut ai, 15);
    assert_eq!(game.build_orders().len(), 1);
    // The queue still looked empty when the host reported it: not a reason to order again.
    ai.handle_event(&mut game, &Event::UnitIdle { unit: cmd });
    game.run_to(&mut ai, 31);
    assert_eq!(game.build_orders().len(), 1, "{:?}", game.build_orders());
    // Idle well after the order: the order is over, a new decision follows.
    game.run_to(&mut ai, 50);
    ai.handle_event(&mut game, &Event::UnitIdle { unit: cmd });
    game.run_to(&mut ai, 150);
    assert_eq!(game.build_orders().len(), 2, "{:?}", game.build_orders());
}

#[test]
fn a_spot_where_the_order_failed_is_left_alone_for_a_while() {
    let (mut game, mut ai, cmd) = commander_short_of_metal();
    assert_eq!(game.build_orders()[0].2, Pos::new(600.0, 0.0, 500.0));
    // The order is dropped without a construction (say, an unseen enemy extractor is there).
    game.run_to(&mut ai, 60);
    ai.handle_event(&mut game, &Event::UnitIdle { unit: cmd });
    game.run_to(&mut ai, 200);
    let orders = game.build_orders();
    assert_eq!(orders.len(), 2, "{orders:?}");
    assert_eq!(
        (orders[1].0, orders[1].1, orders[1].2),
        (cmd, UnitDefId(4), Pos::new(900.0, 0.0, 900.0)),
        "the next extractor goes to the other spot in the commander's range"
    );
}

#[test]
fn a_commander_in_danger_takes_cover_behind_our_tower() {
    let mut game = FakeGame::new(catalog::tests::test_defs());
    let cmd = game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
    // The tower off to one side, so taking cover differs from running away from the enemy.
    let tower = Pos::new(1100.0, 0.0, 100.0);
    game.spawn(7, tower, 0);
    let mut ai = Ai::new();
    // The tower stands before the game starts: the threat map knows it from init on.
    ai.handle_event(&mut game, &Event::Init { team: 0 });
    // Forty light units next to the commander: far stronger than it is there.
    for i in 0..40 {
        let enemy = game.spawn(6, Pos::new(540.0 + (i % 5) as f32 * 10.0, 0.0, 560.0), 1);
        ai.handle_event(&mut game, &Event::EnemyEnterLos { enemy });
    }
    game.run_to(&mut ai, 130);
    let moves: Vec<Pos> = game
        .orders
        .iter()
        .filter(|(u, _)| *u == cmd)
        .filter_map(|(_, o)| match o {
            crate::game::Order::Move(p) => Some(*p),
            _ => None,
        })
        .collect();
    let last = *moves.last().expect("the commander was moved");
    // Just behind the tower, on the base side.
    assert!(last.distance_2d(tower) < 80.0, "{last:?}");
    assert!(
        last.distance_2d(Pos::new(500.0, 0.0, 500.0))
            < tower.distance_2d(Pos::new(500.0, 0.0, 500.0))
    );
}

#[test]
fn factories_make_constructors_then_combat_units() {
    let mut game = FakeGame::new(catalog::tests::test_defs());
    game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
    let lab = game.spawn(3, Pos::new(700.0, 0.0, 700.0), 0);
    let mut ai = Ai::new();
    ai.handle_event(&mut game, &Event::Init { team: 0 });
    ai.handle_event(&mut game, &Event::UnitFinished { unit: lab });
    let from_lab: Vec<UnitDefId> = game
        .build_orders()
        .into_iter()
        .filter(|o| o.0 == lab)
        .map(|o| o.1)
        .collect();
    assert_eq!(
        from_lab,
        vec![UnitDefId(2)],
        "one builder, one lab: a constructor first"
    );
    for _ in 0..4 {
        let w = game.spawn(2, Pos::new(700.0, 0.0, 700.0), 0);
        ai.handle_event(
            &mut game,
            &Event::UnitCreated {
                unit: w,
                builder: Some(lab),
            },
        );
        ai.handle_event(&mut game, &Event::UnitFinished { unit: w });
    }
    let last = game.build_orders().into_iter().rfind(|o| o.0 == lab);
    assert_eq!(
        last.map(|o| o.1),
        Some(UnitDefId(6)),
        "five builders: combat units"
    );
}

/// A base at (500, 500) with a finished lab at (700, 700) and eight metal spots around it, all on
/// our side of the map: the game, the AI, the lab and the spots.
fn lab_with_open_spots() -> (FakeGame, Ai, UnitId, Vec<Pos>) {
    let mut game = FakeGame::new(catalog::tests::test_defs());
    let spots: Vec<Pos> = (0..8)
        .map(|i| Pos::new(800.0 + 120.0 * i as f32, 0.0, 400.0 + 90.0 * (i % 3) as f32))
        .collect();
    game.map.metal_spots = spots.clone();
    game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
    let lab = game.spawn(3, Pos::new(700.0, 0.0, 700.0), 0);
    let mut ai = Ai::new();
    ai.handle_event(&mut game, &Event::Init { team: 0 });
    ai.handle_event(&mut game, &Event::UnitFinished { unit: lab });
    (game, ai, lab, spots)
}

/// The next `n` units `lab` was ordered to make, each finished as soon as ordered.
fn finish_from_lab(game: &mut FakeGame, ai: &mut Ai, lab: UnitId, n: usize) -> Vec<UnitDefId> {
    (0..n)
        .map(|_| {
            let def = game
                .build_orders()
                .into_iter()
                .rfind(|o| o.0 == lab)
                .unwrap()
                .1;
            let unit = game.spawn(def.0, Pos::new(700.0, 0.0, 760.0), 0);
            let builder = Some(lab);
            ai.handle_event(game, &Event::UnitCreated { unit, builder });
            ai.handle_event(game, &Event::UnitFinished { unit });
            def
        })
        .collect()
}

#[test]
fn open_metal_spots_on_our_side_keep_the_factories_making_constructors() {
    let (mut game, mut ai, lab, spots) = lab_with_open_spots();
    // The free constructors, then a combat unit; with eight open spots for four builders, a
    // constructor after one combat unit (one per two without them).
    let made = finish_from_lab(&mut game, &mut ai, lab, 5);
    let (c, g) = (UnitDefId(2), UnitDefId(6));
    assert_eq!(made, vec![c, c, c, g, c]);
    // Extractors on six spots leave two open for five builders: one per two combat units again.
    for &s in &spots[..6] {
        game.spawn(4, s, 0);
    }
    let made = finish_from_lab(&mut game, &mut ai, lab, 2);
    assert_eq!(made, vec![g, g]);
}

#[test]
fn constructors_with_nothing_to_build_stop_the_factories_making_more() {
    let (mut game, mut ai, lab, _) = lab_with_open_spots();
    let (c, g) = (UnitDefId(2), UnitDefId(6));
    let made = finish_from_lab(&mut game, &mut ai, lab, 5);
    assert_eq!(made, vec![c, c, c, g, c], "as with open spots above");
    // No extractor can be placed on any spot, and nothing else is worth building: the builders
    // are out of work, and the factory makes combat units although the spots are open.
    game.no_site.push(UnitDefId(4));
    game.metal.current = 0.0;
    game.energy.current = game.energy.storage;
    let frame = game.frame;
    game.run_to(&mut ai, frame + 120);
    let made = finish_from_lab(&mut game, &mut ai, lab, 3);
    assert_eq!(made, vec![g, g, g]);
}

#[test]
fn the_table_survives_games_and_a_bad_file_is_kept_aside() {
    let (_dir, game) = game_with_data_dir();
    let model = builders::BuilderModel::standard();
    let mut table = model.empty_table();
    table.set(5, 2, 42.0);
    store::save_table(&game, &model, &table, 3);
    let (loaded, games) = store::load_table(&game, &model);
    assert_eq!((loaded.get(5, 2), games), (42.0, 3));
    let path = store::table_path(&game).unwrap();
    std::fs::write(&path, b"not a table").unwrap();
    let (fresh, games) = store::load_table(&game, &model);
    assert_eq!((fresh.get(5, 2), games), (builders::INITIAL_VALUE, 0));
    let kept: Vec<_> = std::fs::read_dir(path.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("corrupt"))
        .collect();
    assert_eq!(kept.len(), 1, "the bad file is kept aside");
}

#[test]
fn a_background_save_writes_both_tables() {
    let (_dir, game) = game_with_data_dir();
    let model = builders::BuilderModel::standard();
    let mut table = model.empty_table();
    let attack = store::load_attack(&game, &builders::LearningSettings::default());
    let loaded = store::Snapshot::of(&table, &model.empty_counts(), 3, Some(&attack));
    let mut saver = store::TableStore::new(&game, &model, loaded);
    table.set(7, 1, -3.5);
    assert!(saver.start(store::Snapshot::of(&table, &table, 4, Some(&attack))));
    // The copy was taken at the start: later changes are not in this save.
    table.set(7, 1, 99.0);
    saver.finish();
    let (loaded, games) = store::load_table(&game, &model);
    assert_eq!((loaded.get(7, 1), games), (-3.5, 4));
    assert!(store::attack_table_path(&game).unwrap().exists());
    // Finished saves make room for the next one.
    assert!(saver.start(store::Snapshot::of(&table, &table, 5, None)));
    saver.finish();
    assert_eq!(store::load_table(&game, &model), (table, 5));
}

#[test]
fn every_way_an_instance_ends_saves_what_it_learnt() {
    let (_dir, mut game) = game_with_data_dir();
    game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
    let model = builders::BuilderModel::standard();
    let games_on_disk = |game: &FakeGame| store::load_table(game, &model).1;
    // The host releases the instance without EVENT_RELEASE.
    let mut ai = Ai::new();
    ai.handle_event(&mut game, &Event::Init { team: 0 });
    game.run_to(&mut ai, 20);
    assert!(ai.is_playing());
    ai.end(&mut game);
    assert!(!ai.is_playing());
    assert_eq!(games_on_disk(&game), 1, "saved at the end");
    ai.end(&mut game);
    assert_eq!(games_on_disk(&game), 1, "ending twice counts once");
    // A second EVENT_INIT ends the game so far (saved) and starts a new one from it.
    ai.handle_event(&mut game, &Event::Init { team: 0 });
    game.run_to(&mut ai, 40);
    ai.handle_event(&mut game, &Event::Init { team: 0 });
    assert_eq!(games_on_disk(&game), 2);
    // And the ordinary end.
    game.run_to(&mut ai, 60);
    ai.handle_event(&mut game, &Event::Release { reason: 0 });
    assert_eq!(games_on_disk(&game), 3);
    let visits = store::load_visits(&game, &model, &model.empty_table());
    let decisions: f64 = visits.values().iter().sum();
    assert!(
        decisions >= 3.0,
        "each game's decisions are kept ({decisions})"
    );
    let spread = store::load_game(&game, &model, &Default::default()).spread;
    let recorded = spread.values().iter().filter(|&&v| v > 0.0).count();
    assert!(recorded > 0, "the spread of the values is kept too");
}

/// The first build order of a commander whose table prefers energy where metal is short (by 55),
/// with `visits` starts recorded for every action of that state.
fn first_order_with_visits(visits: f64, policy: Option<&str>) -> UnitDefId {
    first_order_with_record(visits, None, policy)
}

/// [`first_order_with_visits`], with `spread` recorded for every action of that state.
fn first_order_with_record(visits: f64, spread: Option<f64>, policy: Option<&str>) -> UnitDefId {
    let (_dir, mut game) = game_with_data_dir();
    if let Some(policy) = policy {
        game.options
            .insert(store::OPTION_BUILDER_POLICY.into(), policy.into());
    }
    game.metal.current = 100.0;
    game.energy.current = 500.0;
    let model = builders::BuilderModel::standard();
    // metal is short, so the rule wants an extractor
    let situation = builders::Situation {
        seconds: 0.0,
        factories: 0,
        base: threat::ThreatLevel::NoEnemyThreat,
        army: threat::ThreatLevel::NoEnemyThreat,
        metal: game.metal,
        energy: game.energy,
    };
    let state = model.encode(&situation, BuildAction::MetalExtractor);
    let mut table = model.empty_table();
    let mut counts = model.empty_counts();
    for action in 0..model.action_count() {
        let energy = action == BuildAction::EnergyBuilding.index();
        table.set(state, action, if energy { 50.0 } else { -5.0 });
        counts.set(state, action, visits);
    }
    store::save_table(&game, &model, &table, 1);
    store::save_visits(&game, &model, &counts, 1);
    if let Some(spread) = spread {
        let mut record = model.empty_counts();
        for action in 0..model.action_count() {
            record.set(state, action, spread);
        }
        store::save_spread(&game, &model, &record, 1);
    }
    let (mut ai, _) = start_commander(&mut game);
    game.run_to(&mut ai, 20);
    game.build_orders()[0].1
}

#[test]
fn the_table_decides_only_among_experienced_actions() {
    // The learned policy is the default, and an unreadable value keeps the default.
    for learned in [Some("learned"), None, Some("sometimes")] {
        // One start short of experienced: the rule (metal short: an extractor) still decides.
        assert_eq!(
            first_order_with_visits(store::EXPERIENCED - 1.0, learned),
            UnitDefId(4),
            "{learned:?}"
        );
        // Experienced: the learnt values do (energy).
        assert_eq!(
            first_order_with_visits(store::EXPERIENCED, learned),
            UnitDefId(5),
            "{learned:?}"
        );
    }
    // With the rule policy the rule decides however experienced the state is.
    assert_eq!(
        first_order_with_visits(store::EXPERIENCED, Some("rule")),
        UnitDefId(4)
    );
}

#[test]
fn the_table_overrules_the_rule_only_by_a_lead_its_noise_cannot_make() {
    let visits = 200.0;
    // Targets scattering by 10: each value wanders by 2.3, the difference by 3.2; the lead of 55
    // is beyond the margin of 50 and beyond twice the noise, so the table decides (energy).
    assert_eq!(
        first_order_with_record(visits, Some(100.0), None),
        UnitDefId(5)
    );
    // Targets scattering by 100: the difference's noise is 32, twice that is more than the lead,
    // and the rule decides (an extractor).
    assert_eq!(
        first_order_with_record(visits, Some(10_000.0), None),
        UnitDefId(4)
    );
    // Nothing recorded (a table trained before the spread was kept): the margin alone.
    assert_eq!(first_order_with_record(visits, None, None), UnitDefId(5));
}

#[test]
fn visits_are_counted_saved_and_taken_as_experienced_for_offline_tables() {
    let (_dir, mut game) = game_with_data_dir();
    let model = builders::BuilderModel::standard();
    // A table without a visits file (one kept from before counts were saved): its learnt values count as
    // experienced, the rest as never tried.
    let mut table = model.empty_table();
    table.set(3, 1, 7.0);
    let visits = store::load_visits(&game, &model, &table);
    assert_eq!(
        (visits.get(3, 1), visits.get(3, 0)),
        (store::EXPERIENCED, 0.0)
    );
    // A game counts its starts and saves them at release.
    game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
    let mut ai = Ai::new();
    ai.handle_event(&mut game, &Event::Init { team: 0 });
    game.run_to(&mut ai, 20);
    assert_eq!(game.build_orders().len(), 1);
    ai.handle_event(&mut game, &Event::Release { reason: 0 });
    let (saved, _) = store::load_table(&game, &model);
    let counted = store::load_visits(&game, &model, &saved);
    let total: f64 = (0..counted.state_count())
        .flat_map(|s| (0..3).map(move |a| (s, a)))
        .map(|(s, a)| counted.get(s, a))
        .sum();
    assert_eq!(total, 1.0, "one decision, one start counted");
    // A bad visits file is kept aside; the counts start from the table again.
    let path = store::visits_path(&game).unwrap();
    std::fs::write(&path, b"garbage").unwrap();
    let again = store::load_visits(&game, &model, &table);
    assert_eq!(again.get(3, 1), store::EXPERIENCED);
    assert!(!path.exists(), "the bad file was moved aside");
}

#[test]
fn a_pretrained_table_brings_its_own_visit_counts() {
    let model = builders::BuilderModel::standard();
    // A trained table and its counts in another game's data dir (as `braiin train-world`
    // leaves them).
    let (_trained_dir, trained) = game_with_data_dir();
    let mut table = model.empty_table();
    table.set(3, 1, 7.0);
    let mut counts = model.empty_counts();
    counts.set(3, 1, 2.0);
    store::save_table(&trained, &model, &table, 9);
    store::save_visits(&trained, &model, &counts, 9);
    let (_dir, mut game) = game_with_data_dir();
    let pretrained = store::table_path(&trained).unwrap();
    game.options
        .insert("pretrained".into(), pretrained.display().to_string());
    let (loaded, visits, games) = store::load_learned(&game, &model);
    assert_eq!((loaded.get(3, 1), games), (7.0, 9));
    assert_eq!(visits.get(3, 1), 2.0, "the counts saved beside the table");
    // Without counts beside it, its learnt values count as experienced.
    std::fs::remove_file(store::visits_path(&trained).unwrap()).unwrap();
    let (_, visits, _) = store::load_learned(&game, &model);
    assert_eq!(visits.get(3, 1), store::EXPERIENCED);
}

#[test]
fn frame_cost_reports_median_p99_and_max() {
    let mut cost = FrameCost::default();
    for f in 0..=100 {
        cost.add(f, Duration::from_micros(f as u64 * 10));
    }
    // Frame 100 is still open; frames 0..99 are counted.
    assert_eq!(cost.stats(), Some((500, 980, 990, 100)));
}

#[test]
fn buildings_other_than_extractors_keep_off_metal_spots() {
    let game = FakeGame::new(catalog::tests::test_defs());
    let catalog = catalog::Catalog::new(game.unit_defs());
    let energy = *catalog
        .defs()
        .keys()
        .find(|&&d| catalog.role(d) == Role::EnergyProducer)
        .expect("the test game has energy buildings");
    let extractor = *catalog
        .defs()
        .keys()
        .find(|&&d| catalog.role(d) == Role::MetalExtractor)
        .expect("the test game has extractors");
    let spots = game.map.metal_spots.clone();
    let spot = spots[0];
    // The fake host's search answers the point asked about: on the spot itself.
    assert_eq!(game.find_build_site(energy, spot, 500.0), Some(spot));
    assert!(catalog.covers_metal_spot(energy, spot, &spots));
    let site = world::site_off_metal_spots(&game, &catalog, &spots, energy, spot, 500.0)
        .expect("room beside the spot");
    assert!(!catalog.covers_metal_spot(energy, site, &spots), "{site:?}");
    assert!(
        site.distance_2d(spot) < 300.0,
        "{site:?} is far from {spot:?}"
    );
    // An extractor belongs on the spot.
    assert!(!catalog.covers_metal_spot(extractor, spot, &spots));
    assert_eq!(
        world::site_off_metal_spots(&game, &catalog, &spots, extractor, spot, 500.0),
        Some(spot)
    );
}

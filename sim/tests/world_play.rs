//! The frame-stepped world over whole fights and games: weapons, sight, the end of a game, payment
//! for construction, assisting, attack orders, the build-site search.

mod common;
use common::*;

#[test]
fn a_tower_kills_a_light_kbot_in_the_time_its_damage_and_reload_give() {
    let (mut world, log0, log1) = started_duel();
    let tower_def = def(&world, "llt");
    let kbot_def = def(&world, "lightkbot");
    let tower_type = world.unit_types().get(tower_def).unwrap().def.clone();
    let kbot_type = world.unit_types().get(kbot_def).unwrap().def.clone();
    let centre = Pos::new(
        world.map().width / 2.0,
        0.0,
        world.map().height / 2.0 + 300.0,
    );
    let tower = world.place_unit(0, tower_def, centre).unwrap();
    // In the tower's reach (430) and sight (470), beyond the kbot's engage distance (180 + 150).
    let kbot = world
        .place_unit(1, kbot_def, shifted(centre, 400.0, 0.0))
        .unwrap();
    let placed = world.frame();
    world.run_until(placed + 10 * FRAMES_PER_SECOND);
    let weapon = &tower_type.weapons[0];
    let shots = (kbot_type.max_health / weapon.damage).ceil() as i32;
    // First shot at once, then one per reload.
    let expected = placed + 1 + ((shots - 1) as f32 * weapon.reload_time * 30.0).round() as i32;
    let destroyed = frame_of(
        &log1,
        &Event::UnitDestroyed {
            unit: kbot,
            attacker: Some(tower),
        },
    )
    .expect("the kbot died, and its team saw who killed it");
    assert!(
        (destroyed - expected).abs() <= 1,
        "died at frame {destroyed}, expected {expected}"
    );
    let hits: Vec<f32> = log1
        .borrow()
        .iter()
        .filter_map(|(_, e)| match e {
            Event::UnitDamaged { unit, damage, .. } if *unit == kbot => Some(*damage),
            _ => None,
        })
        .collect();
    assert_eq!(hits, vec![weapon.damage; shots as usize]);
    assert_eq!(
        frame_of(
            &log0,
            &Event::EnemyDestroyed {
                enemy: kbot,
                attacker: Some(tower)
            }
        ),
        Some(destroyed)
    );
    assert!(world.unit(kbot).is_none());
    assert_eq!(world.unit(tower).unwrap().health, tower_type.max_health);
    let summary = world.summary();
    assert_eq!(summary.teams[0].enemies_killed, 1);
    assert_eq!(summary.teams[1].units_lost, 1);
    assert!((summary.teams[0].damage_dealt - kbot_type.max_health as f64).abs() < 1e-3);
}

#[test]
fn line_of_sight_events_follow_distance() {
    let (mut world, log0, log1) = started_duel();
    let kbot_def = def(&world, "lightkbot");
    let sight = world.unit_types().get(kbot_def).unwrap().los_radius;
    // An enemy building in the middle, far from both bases; a kbot walks up to it and away again.
    let centre = Pos::new(world.map().width / 2.0, 0.0, world.map().height / 2.0);
    let solar = world.place_unit(1, def(&world, "solar"), centre).unwrap();
    let far = shifted(centre, -900.0, 0.0);
    let near = shifted(centre, -(sight - 50.0), 0.0);
    let kbot = world.place_unit(0, kbot_def, far).unwrap();
    world.step();
    assert!(world.view(0).enemy_units().is_empty());
    assert!(world.view(0).unit(solar).is_none());
    assert!(world.view(1).unit(kbot).is_none());
    world.view(0).order(kbot, Order::Move(near)).unwrap();
    let mut entered = None;
    for _ in 0..(15 * FRAMES_PER_SECOND) {
        world.step();
        let seen = world.view(0).enemy_units().iter().any(|u| u.id == solar);
        let d = world.unit(kbot).unwrap().pos.distance_2d(centre);
        assert_eq!(seen, d <= sight, "seen {seen} at distance {d}");
        assert_eq!(seen, world.view(0).unit(solar).is_some());
        if seen && entered.is_none() {
            entered = Some(world.frame());
        }
    }
    let entered = entered.expect("the kbot came within sight");
    assert_eq!(
        frame_of(&log0, &Event::EnemyEnterLos { enemy: solar }),
        Some(entered)
    );
    // The solar collector sees 250 elmos: it never saw the kbot stop at 350.
    assert!(world.view(1).unit(kbot).is_none());
    assert!(log1
        .borrow()
        .iter()
        .all(|(_, e)| *e != Event::EnemyEnterLos { enemy: kbot }));
    world.view(0).order(kbot, Order::Move(far)).unwrap();
    world.run_until(world.frame() + 15 * FRAMES_PER_SECOND);
    let left = frame_of(&log0, &Event::EnemyLeaveLos { enemy: solar }).expect("left sight");
    assert!(left > entered);
    assert!(world.view(0).enemy_units().is_empty());
}

#[test]
fn killing_the_commander_ends_the_game() {
    let (mut world, log0, log1) = started_duel();
    let kbot_def = def(&world, "lightkbot");
    let enemy_commander = world.commander(1).unwrap();
    let target = world.unit(enemy_commander).unwrap().pos;
    let front = toward_centre(&world, target, 150.0);
    for i in 0..12 {
        world
            .place_unit(0, kbot_def, shifted(front, 0.0, -60.0 + i as f32 * 10.0))
            .unwrap();
    }
    world.run();
    let summary = world.summary();
    assert_eq!(summary.winner, Some(0));
    assert!(!summary.teams[1].commander_alive);
    assert!(summary.frames < 60 * FRAMES_PER_SECOND);
    let last1: Vec<Event> = log1
        .borrow()
        .iter()
        .rev()
        .take(1)
        .map(|(_, e)| e.clone())
        .collect();
    assert_eq!(last1, vec![Event::Release { reason: 2 }]);
    assert!(log1.borrow().iter().any(
        |(_, e)| matches!(e, Event::UnitDestroyed { unit, attacker: Some(_) } if *unit == enemy_commander)
    ));
    assert_eq!(
        log0.borrow().last().unwrap().1,
        Event::Release { reason: 1 }
    );
    assert!(!world.step(), "the game is over");
}

#[test]
fn the_idle_opponent_builds_and_loses_nothing_against_the_scripted_base() {
    let summary = play(WorldConfig::duel(2, PlayerKind::Scripted, PlayerKind::Idle).minutes(8.0));
    let (scripted, idle) = (&summary.teams[0], &summary.teams[1]);
    assert!(idle.units_built.is_empty());
    assert_eq!(idle.units_lost, 0);
    assert_eq!(idle.units_alive, 1);
    assert!(idle.commander_alive);
    assert_eq!(summary.winner, None);
    // The scripted opponent built its base meanwhile.
    assert!(scripted.built("kbotlab") >= 1, "{summary}");
    assert!(scripted.built("mex") >= 4, "{summary}");
    assert!(scripted.built("llt") >= 1, "{summary}");
    assert!(scripted.built("lightkbot") >= 5, "{summary}");
    assert!(scripted.metal_produced > idle.metal_produced);
}

#[test]
fn the_same_seed_gives_the_same_game() {
    let run = |seed| {
        let mut world = Simulation::new(
            WorldConfig::duel(seed, PlayerKind::Attacker, PlayerKind::Scripted).minutes(6.0),
        )
        .unwrap();
        world.run();
        let mut summary = world.summary();
        summary.wall_seconds = 0.0;
        (summary, world.units())
    };
    let (a, units_a) = run(5);
    let (b, units_b) = run(5);
    assert_eq!(a, b);
    assert_eq!(units_a, units_b);
    assert!(
        a.teams[0].enemies_killed + a.teams[1].enemies_killed > 0,
        "{a}"
    );
    // Another seed starts the teams elsewhere.
    let (_, units_c) = run(6);
    assert_ne!(units_a, units_c);
}

#[test]
fn construction_slows_to_what_the_team_can_pay() {
    let (log, pa) = recorded();
    let mut config = WorldConfig::duel(1, pa, PlayerKind::Idle);
    // No metal in stock: the extractor (53 M) is paid from the commander's 1.5 M/s alone.
    config.start = braiin_sim::economy::Res::new(0.0, 1000.0);
    let mut world = Simulation::new(config).unwrap();
    world.step();
    let commander = world.commander(0).unwrap();
    let mex = def(&world, "mex");
    let start = world.map().start_positions[0];
    let site = world.view(0).find_build_site(mex, start, 1000.0).unwrap();
    order_build(&mut world, 0, commander, mex, site);
    world.run_until(90 * FRAMES_PER_SECOND);
    let (created, extractor) = built(&log, None).first().copied().unwrap();
    let finished = frame_of(&log, &Event::UnitFinished { unit: extractor }).unwrap();
    let seconds = (finished - created) as f32 / FRAMES_PER_SECOND as f32;
    // 6 s at full speed; paid from 1.5 M/s it takes what the metal gathered while the commander
    // walked there does not cover.
    let gathered = 1.5 * created as f32 / FRAMES_PER_SECOND as f32;
    let expected = (53.0 - gathered) / 1.5;
    assert!(expected > 30.0);
    assert!(
        (seconds - expected).abs() < 0.1,
        "took {seconds} s, expected {expected}"
    );
    let metal = world
        .view(0)
        .economy(braiin_ai::game::Resource::Metal)
        .unwrap();
    let expected = 1.5 + braiin_sim::testgame::ENGINE_SPOT_METAL_PER_SECOND;
    assert!(
        (metal.income - expected).abs() < 0.01,
        "income {}",
        metal.income
    );
}

#[test]
fn a_unit_ordered_while_built_carries_the_order_out_after_finishing() {
    let (mut world, log, kbot_def, lab) = world_with_a_lab();
    let lab_pos = world.unit(lab).unwrap().pos;
    order_build(&mut world, 0, lab, kbot_def, lab_pos);
    world.run_until(world.frame() + 30);
    let kbot = built(&log, Some(lab))
        .first()
        .copied()
        .map(|(_, unit)| unit)
        .expect("the lab started a kbot");
    assert!(!world.unit(kbot).unwrap().is_finished());
    let goal = toward_centre(&world, lab_pos, 300.0);
    world.view(0).order(kbot, Order::Move(goal)).unwrap();
    world.run_until(world.frame() + 30 * FRAMES_PER_SECOND);
    assert!(world.unit(kbot).unwrap().pos.distance_2d(goal) < 1.0);
    let finished = frame_of(&log, &Event::UnitFinished { unit: kbot }).unwrap();
    let move_done = Event::CommandFinished {
        unit: kbot,
        command_id: braiin_sim::world::command_id::MOVE,
    };
    // First the walk off the factory's pad ends, then the order given while it was built.
    let (walked_out, moved) = (
        frame_of(&log, &move_done).unwrap(),
        last_frame_of(&log, &move_done).unwrap(),
    );
    let idle = frame_of(&log, &Event::UnitIdle { unit: kbot }).unwrap();
    assert!(
        finished < walked_out && walked_out < moved && moved == idle,
        "{finished} {walked_out} {moved} {idle}"
    );
}

#[test]
fn an_attack_order_walks_into_reach_and_ends_with_the_target() {
    let (mut world, log0, log1) = started_duel();
    let kbot_def = def(&world, "lightkbot");
    let kbot_type = world.unit_types().get(kbot_def).unwrap().def.clone();
    let centre = Pos::new(world.map().width / 2.0, 0.0, world.map().height / 2.0);
    let solar = world.place_unit(1, def(&world, "solar"), centre).unwrap();
    let solar_health = world.unit(solar).unwrap().max_health;
    // In sight (400) but out of reach (180) and beyond what an idle kbot engages by itself (330).
    let kbot = world
        .place_unit(0, kbot_def, shifted(centre, -360.0, 0.0))
        .unwrap();
    world.step();
    assert!(world.view(0).unit(solar).is_some());
    world.run_until(world.frame() + 60);
    assert_eq!(
        world.unit(solar).unwrap().health,
        solar_health,
        "idle kbots hold"
    );
    world.view(0).order(kbot, Order::Attack(solar)).unwrap();
    let ordered = world.frame();
    world.run_until(ordered + 40 * FRAMES_PER_SECOND);
    // The solar collector sees 250 elmos: its team sees who kills it.
    let destroyed = frame_of(
        &log1,
        &Event::UnitDestroyed {
            unit: solar,
            attacker: Some(kbot),
        },
    )
    .expect("the solar collector died");
    let weapon = &kbot_type.weapons[0];
    let walk = (360.0 - weapon.range * 0.9) / kbot_type.speed;
    let shots = (solar_health / weapon.damage).ceil();
    let expected = walk + (shots - 1.0) * weapon.reload_time;
    let took = (destroyed - ordered) as f32 / FRAMES_PER_SECOND as f32;
    // It first turns a quarter circle to face the target and gets up to speed.
    let slack = std::f32::consts::FRAC_PI_2 / kbot_type.turn_rate
        + kbot_type.speed / kbot_type.acceleration
        + 0.2;
    assert!(
        took >= expected - 0.2 && took <= expected + slack,
        "took {took} s, expected {expected} to {}",
        expected + slack
    );
    assert_eq!(
        frame_of(
            &log0,
            &Event::CommandFinished {
                unit: kbot,
                command_id: braiin_sim::world::command_id::ATTACK
            }
        ),
        Some(destroyed + 1)
    );
    assert!(frame_of(&log0, &Event::UnitIdle { unit: kbot }).is_some());
    let summary = world.summary();
    assert_eq!(summary.teams[0].enemy_buildings_destroyed, 1);
    assert_eq!(summary.teams[1].buildings_lost, 1);
}

#[test]
fn builders_assisting_one_site_add_their_build_power() {
    let lab_time = |assist: bool| {
        let (mut world, log, _) = started_duel();
        let commander = world.commander(0).unwrap();
        let lab = def(&world, "kbotlab");
        let start = world.map().start_positions[0];
        let site = world.view(0).find_build_site(lab, start, 600.0).unwrap();
        let helper = world
            .place_unit(0, def(&world, "conkbot"), shifted(site, 0.0, 40.0))
            .unwrap();
        order_build(&mut world, 0, commander, lab, site);
        if assist {
            // The same build order on the same site joins the construction.
            order_build(&mut world, 0, helper, lab, site);
        }
        world.run_until(60 * FRAMES_PER_SECOND);
        let created = built(&log, None);
        assert_eq!(created.len(), 1, "one lab, however many builders");
        let (start_frame, unit) = created[0];
        let finished = frame_of(&log, &Event::UnitFinished { unit }).unwrap();
        if assist {
            assert!(log.borrow().iter().any(|(_, e)| *e
                == Event::CommandFinished {
                    unit: helper,
                    command_id: -lab.0
                }));
        }
        (finished - start_frame) as f32 / FRAMES_PER_SECOND as f32
    };
    let alone = lab_time(false);
    let together = lab_time(true);
    // 6500 work units: 300/s alone, 380/s with the construction kbot's 80.
    assert!((alone - 6500.0 / 300.0).abs() < 0.1, "alone {alone} s");
    assert!(
        (together - 6500.0 / 380.0).abs() < 0.1,
        "together {together} s"
    );
}

#[test]
fn build_site_search_is_bounded_and_rejects_bad_input() {
    let (mut world, _, _) = started_duel();
    let lab = def(&world, "kbotlab");
    let mex = def(&world, "mex");
    let start = world.map().start_positions[0];
    let game = world.view(0);
    assert!(game
        .find_build_site(lab, Pos::new(f32::NAN, 0.0, 10.0), 500.0)
        .is_none());
    assert!(game.find_build_site(lab, start, f32::INFINITY).is_none());
    assert!(game.find_build_site(lab, start, -1.0).is_none());
    assert!(game.find_build_site(UnitDefId(99), start, 500.0).is_none());
    // A huge radius is as good as the whole map, and answers.
    let site = game
        .find_build_site(lab, start, 1e9)
        .expect("room for a lab");
    assert!(site.distance_2d(start) < 600.0);
    // Every metal spot taken: no site for an extractor anywhere.
    let spots: Vec<Pos> = world.map().metal_spots.iter().map(|s| s.pos).collect();
    for p in spots {
        world.place_unit(0, mex, p).unwrap();
    }
    assert!(world.view(0).find_build_site(mex, start, 1e9).is_none());
}

#[test]
fn enemies_in_sight_hear_when_a_unit_is_finished() {
    let (mut world, log0, log1) = started_duel();
    let mex = def(&world, "mex");
    let enemy_start = world.map().start_positions[1];
    let enemy_commander = world.commander(1).unwrap();
    let spot = world
        .view(1)
        .find_build_site(mex, enemy_start, 1000.0)
        .unwrap();
    // A tower that sees the spot (470) but cannot reach it (430).
    let tower = world
        .place_unit(0, def(&world, "llt"), toward_centre(&world, spot, 450.0))
        .unwrap();
    order_build(&mut world, 1, enemy_commander, mex, spot);
    world.run_until(30 * FRAMES_PER_SECOND);
    let extractor = built(&log1, None)
        .first()
        .copied()
        .map(|(_, unit)| unit)
        .unwrap();
    let finished = frame_of(&log1, &Event::UnitFinished { unit: extractor }).unwrap();
    assert!(world.view(0).unit(extractor).is_some(), "the tower sees it");
    assert_eq!(
        frame_of(&log0, &Event::EnemyFinished { enemy: extractor }),
        Some(finished)
    );
    assert!(frame_of(&log0, &Event::EnemyEnterLos { enemy: extractor }).unwrap() < finished);
    assert!(log0
        .borrow()
        .iter()
        .all(|(_, e)| !matches!(e, Event::EnemyCreated { .. })));
    assert!(world.unit(tower).is_some());
}

#[test]
fn the_metal_first_opening_builds_extractors_first_and_runs_short_of_energy() {
    let dir = tempfile::tempdir().unwrap();
    let trace_path = dir.path().join("trace.json");
    let seat = Seat::new(Box::new(braiin_ai::ai::Ai::new()))
        .with_option(braiin_ai::scripted::OPTION_SCRIPT, "metal-first")
        .with_option(
            braiin_ai::trace::OPTION_TRACE,
            &trace_path.display().to_string(),
        )
        .with_option("learning", "false");
    play(WorldConfig::duel(2, seat, PlayerKind::Idle).minutes(5.0));
    let trace = braiin_ai::trace::Trace::load(&trace_path).unwrap();
    let order: Vec<&str> = trace.finished.iter().map(|f| f.def.as_str()).collect();
    let first_energy = order.iter().position(|&d| d == "solar").expect("{order:?}");
    assert!(
        order[..first_energy]
            .iter()
            .filter(|&&d| d == "mex")
            .count()
            >= 5,
        "{order:?}"
    );
    assert!(order[..first_energy].contains(&"kbotlab"), "{order:?}");
    // Until the first energy building stands, the energy store is as good as empty most of the time.
    let before: Vec<f32> = trace
        .samples
        .iter()
        .filter(|s| {
            s.frame >= 30 * FRAMES_PER_SECOND && s.frame < trace.finished[first_energy].frame
        })
        .map(|s| s.energy.current)
        .collect();
    let starved = before.iter().filter(|&&e| e < 20.0).count();
    assert!(
        before.len() >= 60 && starved * 10 >= before.len() * 9,
        "{starved} of {} samples starved",
        before.len()
    );
}

//! The frame-stepped world behaves like the engine towards an AI: orders and their events, combat
//! times from damage, reload and health, line of sight, refused orders, game end, determinism.

mod common;
use braiin_sim::world::{BUILD_STANCE_FRAMES, COMMAND_INTERVAL};
use common::*;

#[test]
fn start_events_come_in_engine_order() {
    let (mut world, log, _) = started_duel();
    let events_from = |first: usize| -> Vec<Event> {
        log.borrow()[first..]
            .iter()
            .map(|(_, e)| e.clone())
            .collect()
    };
    world.step();
    let commander = world.commander(0).unwrap();
    assert_eq!(
        events_from(0),
        vec![
            Event::Init { team: 0 },
            Event::UnitCreated {
                unit: commander,
                builder: None
            },
            Event::UnitFinished { unit: commander },
            Event::Update { frame: 0 },
            // No UnitIdle: the engine reports idle when a command finishes, not at the start.
            Event::Update { frame: 1 },
        ]
    );
    // Stop is a command that finishes at once: then the commander is idle.
    world.view(0).order(commander, Order::Stop).unwrap();
    world.step();
    assert_eq!(
        events_from(5),
        vec![
            // Update opens each frame's events, as in the engine.
            Event::Update { frame: 2 },
            Event::CommandFinished {
                unit: commander,
                command_id: 0
            },
            Event::UnitIdle { unit: commander },
        ]
    );
    // The world has no wrecks: a reclaim order finishes at once too, and a lab cannot reclaim.
    let reclaim = Order::Reclaim {
        pos: world.map().start_positions[0],
        radius: 300.0,
    };
    world.view(0).order(commander, reclaim.clone()).unwrap();
    world.step();
    assert_eq!(
        events_from(8),
        vec![
            Event::Update { frame: 3 },
            Event::CommandFinished {
                unit: commander,
                command_id: 90
            },
            Event::UnitIdle { unit: commander },
        ]
    );
    let lab = def(&world, "kbotlab");
    let lab = world
        .place_unit(0, lab, world.map().start_positions[0])
        .unwrap();
    assert!(matches!(
        world.view(0).order(lab, reclaim),
        Err(GameError::OrderRefused(_))
    ));
}

#[test]
fn build_order_gives_created_finished_command_finished_and_idle() {
    let (mut world, log, _) = started_duel();
    let commander = world.commander(0).unwrap();
    let mex = def(&world, "mex");
    let start = world.map().start_positions[0];
    let site = world
        .view(0)
        .find_build_site(mex, start, 1000.0)
        .expect("a free spot near the start");
    assert!(world
        .map()
        .metal_spots
        .iter()
        .any(|s| s.pos.distance_2d(site) < 1.0));
    order_build(&mut world, 0, commander, mex, site);
    // Orders are asynchronous: nothing is queued until the next frame.
    assert!(world.unit_orders(commander).is_empty());
    world.step();
    assert_eq!(world.unit_orders(commander).len(), 1);
    world.run_until(60 * FRAMES_PER_SECOND);

    let log_ref = log.borrow();
    let created = log_ref
        .iter()
        .find_map(|(f, e)| match e {
            Event::UnitCreated {
                unit,
                builder: Some(b),
            } if *b == commander => Some((*f, *unit)),
            _ => None,
        })
        .expect("the extractor was started");
    drop(log_ref);
    let (created_frame, extractor) = created;
    let finished = frame_of(&log, &Event::UnitFinished { unit: extractor }).expect("finished");
    let command = frame_of(
        &log,
        &Event::CommandFinished {
            unit: commander,
            command_id: -mex.0,
        },
    )
    .expect("command finished");
    let idle_frames: Vec<i32> = log
        .borrow()
        .iter()
        .filter(|(_, e)| *e == Event::UnitIdle { unit: commander })
        .map(|(f, _)| *f)
        .collect();
    // 1800 work units at the commander's 300 per second: 6 s, the team can pay all of it.
    let build_frames = finished - created_frame;
    assert!(
        (179..=181).contains(&build_frames),
        "built in {build_frames} frames"
    );
    // The builder sees the construction finished at its next look at its command.
    assert!(
        (finished..finished + COMMAND_INTERVAL).contains(&command),
        "finished at {finished}, command ended at {command}"
    );
    // No idle at the start (the order came first), once when the command is done.
    assert_eq!(idle_frames, vec![command]);
    // It walked there first, stopping within build distance, then took its build stance: at
    // least the straight walk at full speed (37.5 elmos/s) and the stance; at most that, a half
    // turn, getting up to speed and waiting for its next look at the command.
    let types = world.unit_types();
    let commander = types.commander().unwrap();
    let reach = commander.build_distance + types.get(mex).unwrap().half_extent().0;
    let walk = start.distance_2d(site) - reach;
    let least = (walk.max(0.0) / 37.5 * 30.0) as i32 + BUILD_STANCE_FRAMES;
    let def = &commander.def;
    let turn = (std::f32::consts::PI / def.turn_rate * 30.0).ceil() as i32;
    let speed_up = (def.speed / def.acceleration * 30.0).ceil() as i32;
    let most = least + turn + speed_up + COMMAND_INTERVAL;
    assert!(
        (least..=most).contains(&(created_frame - 1)),
        "started at {created_frame}, expected {least}..={most}"
    );
    let info = world.unit(extractor).unwrap();
    assert!(info.is_finished());
    assert_eq!(info.health, info.max_health);
    assert_eq!(info.pos, site);
    // The extractor's yield shows in the income (commander 1.5 + the engine's 1.67 a spot).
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
fn factory_builds_units_that_walk_out_and_report_idle() {
    let (mut world, log, kbot_def, lab) = world_with_a_lab();
    // Enough energy for both kbots at full speed (938 E each over 14.2 s).
    for _ in 0..3 {
        place_near_start(&mut world, 0, "solar");
    }
    world.step();
    let lab_pos = world.unit(lab).unwrap().pos;
    order_build(&mut world, 0, lab, kbot_def, lab_pos);
    order_build(&mut world, 0, lab, kbot_def, lab_pos);
    world.run_until(60 * FRAMES_PER_SECOND);
    let built: Vec<(i32, UnitId)> = built(&log, Some(lab));
    assert_eq!(built.len(), 2, "two queued orders, two units: {built:?}");
    for &(created, kbot) in &built {
        let finished = frame_of(&log, &Event::UnitFinished { unit: kbot }).unwrap();
        // 1420 work units at the lab's 100 per second: 14.2 s.
        assert!(
            (425..=428).contains(&(finished - created)),
            "{}",
            finished - created
        );
        assert!(frame_of(&log, &Event::UnitIdle { unit: kbot }).unwrap() >= finished);
        let pos = world.unit(kbot).unwrap().pos;
        assert!(pos.distance_2d(lab_pos) > 24.0, "walked out of the lab");
    }
    // The second waits for the first.
    assert!(built[1].0 > built[0].0 + 420);
    assert_eq!(
        log.borrow()
            .iter()
            .filter(|(_, e)| *e == Event::UnitIdle { unit: lab })
            .count(),
        1,
        "idle once its queue ran out"
    );
}

#[test]
fn refused_orders_are_errors_and_change_nothing() {
    let (mut world, _, _) = started_duel();
    let ours = world.commander(0).unwrap();
    let theirs = world.commander(1).unwrap();
    let mex = def(&world, "mex");
    let lab = def(&world, "kbotlab");
    let kbot = def(&world, "lightkbot");
    let start = world.map().start_positions[0];
    let spot = world.map().metal_spots[0].pos;
    let extractor = world.place_unit(0, mex, spot).unwrap();
    let goal = toward_centre(&world, start, 50.0);
    let mut game = world.view(0);
    assert_eq!(
        game.order(theirs, Order::Move(start)),
        Err(GameError::UnknownUnit(theirs))
    );
    assert_eq!(
        game.order(99_999, Order::Stop),
        Err(GameError::UnknownUnit(99_999))
    );
    assert_eq!(
        game.order(ours, build_order(UnitDefId(77), start)),
        Err(GameError::UnknownUnitDef(UnitDefId(77)))
    );
    let refused = |r: Result<(), GameError>| matches!(r, Err(GameError::OrderRefused(_)));
    // The commander cannot build kbots, and sites must be free.
    assert!(refused(game.order(ours, build_order(kbot, start))));
    assert!(refused(game.order(ours, build_order(mex, spot))));
    assert!(refused(game.order(ours, build_order(lab, spot))));
    assert!(refused(
        game.order(ours, build_order(lab, Pos::new(-500.0, 0.0, 10.0)))
    ));
    // Buildings do not walk, enemies out of sight cannot be attacked.
    assert!(refused(game.order(extractor, Order::Move(start))));
    assert!(refused(game.order(ours, Order::Attack(theirs))));
    // The test game's units have no manual-fire weapon.
    assert!(refused(game.order(ours, Order::ManualFire(theirs))));
    assert!(game.order(ours, Order::Move(goal)).is_ok());
    world.step();
    assert_eq!(world.unit_orders(ours), vec![Order::Move(goal)]);
    assert!(world.unit_orders(extractor).is_empty());
    assert!(world.unit_orders(theirs).is_empty());
}

//! The built `libbraiin.so` driven the way the engine drives it, without the engine (the fake
//! engine is in `common`): the AI starts (INIT line), reports its economy every 300 frames, orders
//! the commander to build a metal extractor on the nearest metal spot and, once energy runs low,
//! an energy building; it never passes the engine an unknown unit def id; two instances in one
//! process keep apart: each writes to its own log, at its own level, and orders its own units.

use spring_ai_sys::*;
use std::ffi::c_int;

mod common;
use common::*;

#[test]
fn plays_through_the_exported_functions() {
    let s = Session::start(21, 0, &[("learning", "false")]);
    let commander = commander_of(0);
    assert_eq!(
        s.event(
            EVENT_UNIT_CREATED,
            &SUnitCreatedEvent {
                unit: commander,
                builder: -1
            }
        ),
        0
    );
    assert_eq!(
        s.event(EVENT_UNIT_FINISHED, &SUnitFinishedEvent { unit: commander }),
        0
    );
    s.assert_logged("[info] BrAIIn init: team 0, game 'Fake Game 1', 5 unit defs");

    // Metal is short, energy plentiful: a metal extractor on the spot nearest the commander.
    let frame = s.run_until_builds(1, 1, 900);
    let first = s.world(|w| w.builds[0].clone());
    assert_eq!(first.unit, commander);
    assert_eq!(first.def, MEX, "first build order: {first:?}");
    let nearest = SPOTS[1];
    let off = ((first.pos[0] - nearest[0]).powi(2) + (first.pos[2] - nearest[2]).powi(2)).sqrt();
    assert!(
        off <= 16.0,
        "extractor at {:?}, nearest spot {nearest:?}",
        first.pos
    );

    s.construct(&first, 300);
    s.assert_logged("[info] built metal extractor unit 300");

    // Energy now runs down: an energy building next.
    s.world(|w| w.economy[1] = [50.0, 5.0, 30.0, 1000.0]);
    let frame = s.run_until_builds(frame + 1, 2, 900);
    let second = s.world(|w| w.builds[1].clone());
    assert_eq!(
        (second.unit, second.def),
        (commander, SOLAR),
        "second build order: {second:?}"
    );
    s.construct(&second, 301);
    s.assert_logged("[info] built energy producer unit 301");

    for f in frame + 1..=frame + 700 {
        assert_eq!(s.update(f), 0);
    }
    let economy = s
        .log()
        .iter()
        .filter(|l| l.starts_with("[info] economy frame "))
        .count();
    let expected = (frame + 700) / 300;
    assert!(
        economy as c_int >= expected,
        "{economy} economy lines by frame {}; {:?}",
        frame + 700,
        s.log()
    );
    // The report gives the engine's numbers: current/storage +income -usage.
    let last = (frame + 700) / 300 * 300;
    let wanted = format!(
        "[info] economy frame {last}: metal 100.0/1000.0 +1.5 -0.0, energy 50.0/1000.0 +5.0 -30.0"
    );
    s.assert_logged(&wanted);

    let violations = s.world(|w| w.violations.clone());
    assert!(
        violations.is_empty(),
        "calls the engine would crash on: {violations:?}"
    );
    s.stop();
    assert!(has_line(
        &worlds()[&21].log,
        "[info] BrAIIn release: reason 0"
    ));
}

#[test]
fn two_instances_keep_to_their_own_log_and_units() {
    let a = Session::start(31, 0, &[("learning", "false")]);
    let b = Session::start(32, 1, &[("learning", "false")]);
    for s in [&a, &b] {
        let team = s.world(|w| w.team);
        let commander = commander_of(team);
        assert_eq!(
            s.event(EVENT_UNIT_FINISHED, &SUnitFinishedEvent { unit: commander }),
            0
        );
    }
    for frame in 1..=600 {
        assert_eq!(a.update(frame), 0);
        assert_eq!(b.update(frame), 0);
    }
    a.assert_logged("[info] BrAIIn init: team 0,");
    b.assert_logged("[info] BrAIIn init: team 1,");
    assert!(
        !a.log().iter().any(|l| l.contains("team 1")),
        "team 1's lines in team 0's log"
    );
    assert!(
        !b.log().iter().any(|l| l.contains("team 0")),
        "team 0's lines in team 1's log"
    );
    for (s, team) in [(&a, 0), (&b, 1)] {
        let builds = s.world(|w| w.builds.clone());
        assert!(!builds.is_empty(), "team {team} gave no build order");
        assert!(
            builds.iter().all(|o| o.unit == commander_of(team)),
            "team {team} ordered others' units: {builds:?}"
        );
    }
    a.stop();
    b.stop();
}

#[test]
fn each_instance_logs_at_its_own_level() {
    let quiet = Session::start(41, 0, &[("learning", "false"), ("log_level", "warn")]);
    let chatty = Session::start(42, 1, &[("learning", "false"), ("log_level", "trace")]);
    for frame in 1..=300 {
        assert_eq!(quiet.update(frame), 0);
        assert_eq!(chatty.update(frame), 0);
    }
    let weapon = SWeaponFiredEvent {
        unitId: commander_of(1),
        weaponDefId: 0,
    };
    assert_eq!(chatty.event(EVENT_WEAPON_FIRED, &weapon), 0);
    assert!(
        quiet
            .log()
            .iter()
            .all(|l| l.starts_with("[warn]") || l.starts_with("[error]")),
        "{:?}",
        quiet.log()
    );
    // The quiet one played all the same.
    assert!(
        !quiet.world(|w| w.builds.is_empty()),
        "the warn-level instance gave no order"
    );
    chatty.assert_logged("[info] BrAIIn init: team 1,");
    chatty.assert_logged("[trace] event WEAPON_FIRED ignored");
    quiet.stop();
    chatty.stop();
}

//! The built `libbraiin.so` under faults, through the fake engine in `common`: a panic inside the
//! AI is written to the engine log and answered with non-zero, and the AI keeps playing; bad event
//! data and unknown instances are answered with non-zero too; orders the engine refuses become
//! logged errors.

use spring_ai_sys::*;
use std::ffi::c_int;

mod common;
use common::*;

#[test]
fn a_panic_is_logged_answered_non_zero_and_the_ai_plays_on() {
    let s = Session::start(
        22,
        0,
        &[("learning", "false"), ("debug_panic_frame", "200")],
    );
    let commander = commander_of(0);
    assert_eq!(
        s.event(EVENT_UNIT_FINISHED, &SUnitFinishedEvent { unit: commander }),
        0
    );
    for frame in 1..200 {
        assert_eq!(s.update(frame), 0);
    }
    assert_ne!(
        s.update(200),
        0,
        "a panicking event must be answered with non-zero"
    );
    let panic_line = s
        .log()
        .into_iter()
        .find(|l| l.contains("panic in event 3"))
        .expect("panic logged");
    assert!(
        panic_line
            .starts_with("[error] panic in event 3: debug_panic_frame: panicking at frame 200"),
        "{panic_line}"
    );
    assert!(
        panic_line.contains("src/ffi/exports.rs:"),
        "location missing: {panic_line}"
    );

    // Later events still work: economy reports go on, orders are still given.
    for frame in 201..=700 {
        assert_eq!(s.update(frame), 0, "UPDATE {frame} after the panic");
    }
    s.assert_logged("[info] economy frame 300: ");
    s.assert_logged("[info] economy frame 600: ");
    assert!(
        !s.world(|w| w.builds.is_empty()),
        "no build order after the panic: {:?}",
        s.log()
    );
    s.stop();
}

#[test]
fn bad_calls_are_answered_non_zero_without_harm() {
    let b = braiin();
    // No callback table.
    assert_ne!(unsafe { (b.init)(23, std::ptr::null()) }, 0);
    // Events and release for an instance that was never set up.
    let update = SUpdateEvent { frame: 1 };
    assert_ne!(
        unsafe {
            (b.handle_event)(
                24,
                EVENT_UPDATE as c_int,
                (&update as *const SUpdateEvent).cast(),
            )
        },
        0
    );
    assert_ne!(unsafe { (b.release)(24) }, 0);

    let s = Session::start(25, 0, &[("learning", "false")]);
    // Missing event data is refused, unknown topics are ignored, and the instance carries on.
    assert_ne!(
        unsafe { (b.handle_event)(25, EVENT_UPDATE as c_int, std::ptr::null()) },
        0
    );
    assert_eq!(unsafe { (b.handle_event)(25, 4242, std::ptr::null()) }, 0);
    s.assert_logged("[error] bad event 3: null data");
    for frame in 1..=300 {
        assert_eq!(s.update(frame), 0);
    }
    s.assert_logged("[info] economy frame 300: ");
    s.stop();
}

#[test]
fn refused_orders_become_logged_errors_not_crashes() {
    let s = Session::start(26, 0, &[("learning", "false"), ("log_level", "debug")]);
    s.world(|w| w.refuse_orders = true);
    let commander = commander_of(0);
    assert_eq!(
        s.event(EVENT_UNIT_FINISHED, &SUnitFinishedEvent { unit: commander }),
        0
    );
    for frame in 1..=900 {
        assert_eq!(s.update(frame), 0, "UPDATE {frame}");
    }
    assert!(
        s.world(|w| w.refused) > 0,
        "the AI gave no order to refuse; {:?}",
        s.log()
    );
    let wanted = format!("[debug] order for unit {commander}: the host refused the order (build for unit {commander}: engine answered -1)");
    s.assert_logged(&wanted);
    assert!(s.world(|w| w.builds.is_empty()));
    s.stop();
}

/// A C `bool` answer is a byte; a host may hand back any non-zero byte for true (C code that
/// returns an int or a bit field through a `bool` slot, a corrupted register). Every such byte
/// means true: the lab is a builder that cannot move (a factory), the commander a builder that
/// can. Read as a Rust `bool`, a byte other than 0 or 1 is undefined behaviour; in practice an
/// even byte was taken as false (only the lowest bit looked at): the lab was no factory.
#[test]
fn any_non_zero_byte_from_a_bool_callback_is_true() {
    for (k, byte) in [1u8, 2, 0x40, 0x80, 0xFE, 0xFF].into_iter().enumerate() {
        let ai = 40 + k as c_int;
        let s = Session::start_with(ai, 0, &[("learning", "false")], |w| w.true_byte = byte);
        let commander = commander_of(0);
        assert_eq!(
            s.event(EVENT_UNIT_FINISHED, &SUnitFinishedEvent { unit: commander }),
            0
        );
        s.run_until_builds(1, 1, 900);
        let lab = BuildOrder {
            unit: commander,
            def: LAB,
            pos: [700.0, 10.0, 700.0],
        };
        s.construct(&lab, 400);
        let log = s.log();
        assert!(
            has_line(&log, "[info] built factory unit 400"),
            "true answered as byte {byte:#x}: the lab is no factory; log:\n{}",
            log.join("\n")
        );
        let violations = s.world(|w| w.violations.clone());
        assert!(violations.is_empty(), "{violations:?}");
        s.stop();
    }
}

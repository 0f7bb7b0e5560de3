//! The boundary fuzzer in CI: a short fixed seed through the built library, and the crashes
//! earlier runs found, replayed.

use braiin_fuzz_boundary::{default_library, load, replay_paralyzer_bytes, run, Config};

fn loaded() {
    load(&default_library()).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn a_fixed_seed_of_100000_events_is_clean() {
    loaded();
    let report = run(&Config {
        seed: 20_261_216,
        events: 100_000,
        work_dir: None,
    });
    assert!(report.events >= 100_000);
    assert!(report.clean(), "{report:#?}");
    // The faults were injected, not only ordinary events.
    assert!(report.second_inits > 0, "{report:#?}");
    assert!(report.releases_without_event > 0, "{report:#?}");
    assert!(report.second_event_inits > 0, "{report:#?}");
    assert!(report.reentrant_calls > 0, "{report:#?}");
    assert!(report.random_byte_events > 1000, "{report:#?}");
    assert!(report.null_data_events > 100, "{report:#?}");
    assert!(report.invalid_topics > 100, "{report:#?}");
    assert!(report.odd_bool_answers > 100, "{report:#?}");
    assert!(report.shared_games_played > 0, "{report:#?}");
}

#[test]
fn every_paralyzer_byte_with_zero_damage_is_an_ordinary_event() {
    loaded();
    let (answers, panics) = replay_paralyzer_bytes();
    assert_eq!(answers.len(), 2 + 2 * 256 + 1);
    assert!(answers.iter().all(|&a| a == 0), "{answers:?}");
    assert_eq!(panics, 0);
}

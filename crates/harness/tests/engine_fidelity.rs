//! `braiin fidelity` in the real engine: the simulator's scripted base played by BrAIIn in
//! spring-headless and in the frame-stepped world, on the generated test game and on Balanced
//! Annihilation V15.8.2 (`../shared/games/` or $BRAIIN_GAMES_DIR); and `braiin fidelity --combat`,
//! a fight one side wins by far, in both hosts.
//!
//! The project's bar (every finish time and every minute's metal and energy produced within 10%
//! over the first five minutes) is met in some engine runs and missed by a few percent in others
//! (engine runs differ by more than that among themselves; see docs/results.md). These tests hold
//! what is met every time, so that it stays so: the world builds the same opening in the same
//! order, each of its constructions takes the same time once started, and the finish times and
//! the metal stay within the margins measured.
//!
//! The engine runs one at a time: a Skirmish AI's orders reach its units through the engine's
//! local server, so how many frames an order waits depends on how busy the machine is. Alone, a
//! run repeats its finish times to the frame; two engines on two cores spread them by a second or
//! two, and more load has put them over 20% late.
//!
//! Needs spring-headless and the release library (`cargo build --release -p braiin`, or
//! $BRAIIN_AI_LIB); without them, or without the BA archive, the tests fail and say what is
//! missing.

use braiin_harness::game::ba_archive;
use braiin_harness::install::install_release_ai;
use braiin_harness::{
    engine_installed, generated_map, run_combat, run_fidelity, Combat, CombatOptions, Fidelity,
    FidelityOptions, GameChoice, Opening,
};

/// Finish times may be off by this share at most (measured: at most 15%, over engine runs that
/// differ by as much among themselves).
const FINISH_MARGIN: f64 = 0.2;
/// Metal produced by a minute may be off by this share at most (measured: at most 13%).
const METAL_MARGIN: f64 = 0.2;

/// Held through every engine run of this file (see above); a failed test leaves it usable.
static ONE_ENGINE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn engine_to_ourselves() -> std::sync::MutexGuard<'static, ()> {
    ONE_ENGINE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

fn fidelity(game: GameChoice, opening: Opening) -> Fidelity {
    assert!(
        engine_installed(),
        "spring-headless is not installed: `cargo xtask setup` installs the Debian package `spring`"
    );
    let _engine = engine_to_ourselves();
    let data = tempfile::tempdir().unwrap();
    install_release_ai(data.path());
    let map = generated_map(&game, None, None, 0);
    let mut options = FidelityOptions::new(game, map, &data.path().join("fidelity"));
    options.data_dirs.push(data.path().to_path_buf());
    options.opening = opening;
    let run = run_fidelity(&options).unwrap_or_else(|e| panic!("fidelity failed: {e:#}"));
    println!("{}", run.report);
    run
}

/// Holds the run to the margins; the first `in_order` constructions must come in the same order
/// and take as long once started.
fn check(run: &Fidelity, in_order: usize) {
    let report = &run.report;
    // the opening: extractors, energy, the factory, its units and towers
    assert!(report.buildings.len() >= 12, "{report}");
    assert_eq!(report.resources.len(), 5, "{report}");
    for b in &report.buildings {
        let world = b.world_seconds.unwrap_or_else(|| {
            panic!(
                "{} #{} never finished in the world\n{report}",
                b.def,
                b.nth + 1
            )
        });
        let off = (world - b.engine_seconds) / b.engine_seconds.max(1.0);
        assert!(
            off.abs() <= FINISH_MARGIN,
            "{} #{} finished at {world:.1} s in the world, {:.1} s in the engine\n{report}",
            b.def,
            b.nth + 1,
            b.engine_seconds
        );
    }
    // the same order for the first ones (the commander's opening up to the factory), and each of
    // those constructions as long once started (later ones may wait for resources)
    let firsts = |t: &braiin_ai::trace::Trace| -> Vec<String> {
        t.finished
            .iter()
            .filter(|f| f.frame > 0)
            .take(in_order)
            .map(|f| f.def.clone())
            .collect()
    };
    assert_eq!(firsts(&run.engine), firsts(&run.world), "{report}");
    let duration = |t: &braiin_ai::trace::Trace, nth: usize| {
        let f = t.finished.iter().filter(|f| f.frame > 0).nth(nth).unwrap();
        f64::from(f.frame - f.started)
    };
    for nth in 0..in_order {
        let (de, dw) = (duration(&run.engine, nth), duration(&run.world, nth));
        assert!(
            (dw - de).abs() <= 0.1 * de.max(30.0),
            "the opening's building {} took {de} frames to build in the engine, {dw} in the world",
            nth + 1
        );
    }
    for r in &report.resources {
        assert!(
            r.metal_produced.off.abs() <= METAL_MARGIN,
            "metal by minute {}: {:?}\n{report}",
            r.minute,
            r.metal_produced
        );
    }
}

#[test]
fn the_world_plays_the_test_games_scripted_opening_as_the_engine_does() {
    let run = fidelity(GameChoice::Test, Opening::Scripted);
    check(&run, 6);
    the_built_in_test_map_is_the_engines(&run.game_file);
}

/// The world's built-in test map (what `braiin simulate` and `braiin train-world` play without a
/// game file) has the engine's spot yields and ground, as the engine run's game file tells them.
fn the_built_in_test_map_is_the_engines(file: &braiin_ai::game_file::GameFile) {
    let info = &file.map.info;
    let built_in = braiin_sim::world::SimMap::test_map(
        (info.width / braiin_sim::testgame::SQUARE_SIZE) as u32,
        2,
        0,
    )
    .unwrap();
    let extractor = file.def_named("mex").expect("the test game's extractor");
    assert_eq!(info.spot_yields.len(), built_in.metal_spots.len());
    for (engine, world) in info.spot_yields.iter().zip(&built_in.metal_spots) {
        let engine = engine * extractor.extracts_metal;
        assert!(
            (engine - world.metal).abs() < 0.01,
            "a spot yields {engine} metal/s in the engine, {} in the world's test map",
            world.metal
        );
    }
    let (engine, world) = (&file.map.heights, built_in.heights.as_ref().unwrap());
    assert_eq!(
        (engine.step, engine.columns, engine.rows),
        (world.step, world.columns, world.rows)
    );
    // Both sample the same generated vertices (the engine stores them in 16 bits).
    let worst = engine
        .heights
        .iter()
        .zip(&world.heights)
        .map(|(e, w)| (e - w).abs())
        .fold(0.0f32, f32::max);
    assert!(
        worst < 1.0,
        "the test map's ground is up to {worst} elmos off the engine's"
    );
}

#[test]
fn the_world_shares_energy_that_is_short_as_the_engine_does() {
    let run = fidelity(GameChoice::Test, Opening::MetalFirst);
    // three extractors and the factory; then the factory's first unit and the fourth extractor
    // finish seconds apart, in either order
    check(&run, 4);
    // The opening is short of energy for minutes: at the first minutes' samples the store is empty
    // in both hosts (the check above holds the builds and the metal to the engine's).
    let report = &run.report;
    for r in &report.resources[..3] {
        assert!(
            r.energy_stored.engine < 50.0 && r.energy_stored.world < 50.0,
            "minute {}: energy stored {:?}\n{report}",
            r.minute,
            r.energy_stored
        );
    }
}

#[test]
fn the_world_plays_balanced_annihilations_scripted_opening_as_the_engine_does() {
    let archive = ba_archive()
        .unwrap_or_else(|e| panic!("the Balanced Annihilation fidelity needs the archive: {e}"));
    check(
        &fidelity(GameChoice::Archive(archive), Opening::Scripted),
        6,
    );
}

/// One fight of the combat scenario in both hosts.
fn combat(game: GameChoice, kind: Option<braiin_harness::MapKind>, units: [&str; 2]) -> Combat {
    assert!(
        engine_installed(),
        "spring-headless is not installed: `cargo xtask setup` installs the Debian package `spring`"
    );
    let _engine = engine_to_ourselves();
    let data = tempfile::tempdir().unwrap();
    install_release_ai(data.path());
    let map = generated_map(&game, kind, None, 0);
    let mut options = CombatOptions::new(
        game,
        map,
        units.map(str::to_string),
        &data.path().join("combat"),
    );
    options.seconds = 60;
    options.data_dirs.push(data.path().to_path_buf());
    let run = run_combat(&options).unwrap_or_else(|e| panic!("combat failed: {e:#}"));
    println!("{}", run.report);
    run
}

/// A fight one side wins by far: both hosts place every unit (the engine through its cheat),
/// count the losses from their traces, and give the same winner, the loser gone within the minute.
fn check_lopsided(run: &Combat, placed: [usize; 2]) {
    let report = &run.report;
    for (host, fight) in [("engine", &report.engine), ("world", &report.world)] {
        for (team, (side, placed)) in fight.sides.iter().zip(placed).enumerate() {
            assert_eq!(side.placed, placed, "{host}, team {team}\n{report}");
        }
        assert_eq!(fight.winner(), Some(0), "{host}\n{report}");
        assert_eq!(fight.sides[1].lost, placed[1], "{host}\n{report}");
        assert!(fight.sides[0].lost < placed[0], "{host}\n{report}");
    }
}

#[test]
fn a_fight_is_placed_and_won_alike_in_the_engine_and_the_world_on_the_test_game() {
    let run = combat(GameChoice::Test, None, ["lightkbot:12", "lightkbot:4"]);
    check_lopsided(&run, [12, 4]);
}

#[test]
fn a_fight_is_placed_and_won_alike_in_the_engine_and_the_world_on_balanced_annihilation() {
    let archive = ba_archive()
        .unwrap_or_else(|e| panic!("the Balanced Annihilation combat needs the archive: {e}"));
    let run = combat(
        GameChoice::Archive(archive),
        Some(braiin_harness::MapKind::Flat),
        ["armpw:12", "corak:4"],
    );
    check_lopsided(&run, [12, 4]);
}

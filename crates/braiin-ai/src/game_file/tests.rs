//! Tests of the game file: reading a host, the round trip, refusing bad files, the AI option.

use super::*;
use crate::ai::catalog::{tests::test_defs, Role};
use crate::ai::fake::FakeGame;
use crate::ai::Ai;
use crate::game::UnitDefId;

/// A fake game with hills: the height rises with x and is under water near z = 0.
fn hilly_game() -> FakeGame {
    let mut game = FakeGame::new(test_defs());
    game.map.min_wind = 5.0;
    game.map.max_wind = 20.0;
    game.map.tidal_strength = 18.0;
    game.heights = Some(|p: Pos| p.x / 10.0 - 50.0 + p.z / 100.0);
    game.metal.current = 740.0;
    game.energy.storage = 2500.0;
    game
}

#[test]
fn a_file_holds_what_the_host_tells() {
    let game = hilly_game();
    let file = GameFile::read(&game);
    assert_eq!(file.format, GAME_FILE_FORMAT);
    assert_eq!(file.version, GAME_FILE_VERSION);
    assert_eq!(file.game.name, "Fake Game");
    assert_eq!(file.unit_defs, game.defs);
    assert_eq!(file.map.info, game.map);
    assert_eq!(file.start.metal, game.metal);
    assert_eq!(file.start.energy, game.energy);
    // 4096 elmos a side, one sample every 64
    let h = &file.map.heights;
    assert_eq!((h.step, h.columns, h.rows), (HEIGHT_STEP, 64, 64));
    assert_eq!(h.heights.len(), 64 * 64);
    let expected = |x: f32, z: f32| x / 10.0 - 50.0 + z / 100.0;
    assert_eq!(h.at(100.0, 10.0), Some(expected(96.0, 32.0)));
    assert_eq!(h.at(4095.0, 4095.0), Some(expected(4064.0, 4064.0)));
    let (lo, hi) = h.range().unwrap();
    assert!(lo < 0.0 && hi > 300.0, "{lo} {hi}");
}

#[test]
fn the_catalog_from_a_file_is_the_one_the_ai_builds_in_the_game() {
    let game = hilly_game();
    let file = GameFile::read(&game);
    let from_file = file.catalog();
    let in_game = crate::ai::world::World::new(&game).catalog;
    assert_eq!(from_file.defs(), in_game.defs());
    for id in file.unit_defs.iter().map(|d| d.id) {
        assert_eq!(from_file.role(id), in_game.role(id));
        assert_eq!(from_file.tech(id), in_game.tech(id));
    }
    assert_eq!(from_file.role(UnitDefId(1)), Role::Commander);
}

#[test]
fn a_file_round_trips_through_json_and_disk() {
    let file = GameFile::read(&hilly_game());
    let text = file.to_json().unwrap();
    assert_eq!(GameFile::from_json(&text).unwrap(), file);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("game.json");
    let bytes = file.save(&path).unwrap();
    assert_eq!(bytes as u64, std::fs::metadata(&path).unwrap().len());
    assert_eq!(GameFile::load(&path).unwrap(), file);
    // only the file itself is left: the temporary one was renamed
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

/// The file's JSON with one top-level field replaced.
fn with_field(file: &GameFile, key: &str, value: serde_json::Value) -> String {
    let mut v = serde_json::to_value(file).unwrap();
    v[key] = value;
    v.to_string()
}

#[test]
fn wrong_versions_and_formats_are_refused_by_name() {
    let file = GameFile::read(&hilly_game());
    for version in [
        serde_json::json!(2),
        serde_json::json!(0),
        serde_json::json!("1"),
    ] {
        let e = GameFile::from_json(&with_field(&file, "version", version.clone())).unwrap_err();
        assert!(matches!(e, GameFileError::WrongVersion { .. }), "{e}");
        assert!(e.to_string().contains("version"), "{e}");
    }
    let mut v = serde_json::to_value(&file).unwrap();
    v.as_object_mut().unwrap().remove("version");
    let e = GameFile::from_json(&v.to_string()).unwrap_err();
    assert!(e.to_string().contains("missing"), "{e}");
    let e = GameFile::from_json(&with_field(&file, "format", "braiin-table".into())).unwrap_err();
    assert!(matches!(e, GameFileError::WrongFormat { .. }), "{e}");
}

#[test]
fn malformed_input_is_an_error_never_a_panic() {
    let file = GameFile::read(&hilly_game());
    let text = file.to_json().unwrap();
    for bad in [
        "",
        "{",
        "[1, 2]",
        "null",
        "\"braiin-game\"",
        &text[..text.len() / 2],
    ] {
        let e = GameFile::from_json(bad).unwrap_err();
        assert!(matches!(e, GameFileError::Malformed(_)), "{bad:?}: {e}");
    }
    // right format and version, wrong layout
    let e = GameFile::from_json(&with_field(&file, "unit_defs", 7.into())).unwrap_err();
    assert!(matches!(e, GameFileError::Malformed(_)), "{e}");
    // every cut of the file fails cleanly
    for cut in (0..text.len()).step_by(97) {
        assert!(GameFile::from_json(&text[..cut]).is_err());
    }
    let e = GameFile::load(Path::new("/nonexistent/game.json")).unwrap_err();
    assert!(matches!(e, GameFileError::Io { .. }), "{e}");
}

#[test]
fn inconsistent_files_are_refused() {
    let file = GameFile::read(&hilly_game());
    let mut twice = file.clone();
    twice.unit_defs.push(file.unit_defs[0].clone());
    let mut unknown_option = file.clone();
    unknown_option.unit_defs[0]
        .build_options
        .push(UnitDefId(999));
    let mut short_heights = file.clone();
    short_heights.map.heights.heights.pop();
    let mut no_step = file.clone();
    no_step.map.heights.step = 0.0;
    let mut bad_id = file.clone();
    bad_id.unit_defs[0].id = UnitDefId(0);
    for bad in [twice, unknown_option, short_heights, no_step, bad_id] {
        let e = GameFile::from_json(&bad.to_json().unwrap()).unwrap_err();
        assert!(matches!(e, GameFileError::Invalid(_)), "{e}");
    }
}

#[test]
fn a_large_map_is_sampled_more_coarsely_and_an_unknown_height_is_counted() {
    let map = MapInfo {
        width: 65536.0,
        height: 1000.0,
        ..MapInfo::default()
    };
    let (field, missing) = HeightField::sample(&map, |p| (p.x < 32768.0).then_some(1.0));
    assert_eq!(field.columns, MAX_HEIGHT_SAMPLES);
    assert_eq!(field.step, 128.0);
    assert_eq!(field.rows, 8);
    assert_eq!(missing, field.columns * field.rows / 2);
    let (empty, _) = HeightField::sample(&MapInfo::default(), |_| Some(1.0));
    assert_eq!(
        (empty.columns, empty.rows, empty.at(0.0, 0.0)),
        (0, 0, None)
    );
}

#[test]
fn the_option_makes_the_ai_write_the_file_at_the_first_frame() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dump.json");
    let mut game = hilly_game();
    game.options
        .insert(OPTION_DUMP_GAME.into(), path.display().to_string());
    let mut ai = Ai::new();
    ai.handle_event(&mut game, &Event::Init { team: 0 });
    assert!(!path.exists(), "written at the first frame, not at init");
    game.run_to(&mut ai, 1);
    let file = GameFile::load(&path).unwrap();
    assert_eq!(file, GameFile::read(&game));
    // once only
    std::fs::remove_file(&path).unwrap();
    game.run_to(&mut ai, 5);
    assert!(!path.exists());
}

#[test]
fn a_failed_write_is_not_fatal() {
    let mut game = hilly_game();
    game.options
        .insert(OPTION_DUMP_GAME.into(), "/nonexistent/dir/game.json".into());
    let mut ai = Ai::new();
    ai.handle_event(&mut game, &Event::Init { team: 0 });
    game.run_to(&mut ai, 3);
    assert!(ai.is_playing());
    let mut none = hilly_game();
    none.options.insert(OPTION_DUMP_GAME.into(), "  ".into());
    assert!(PendingDump::from_options(&none).path.is_none());
}

#[test]
fn heights_interpolate_between_samples_and_give_the_engines_slope() {
    // A ramp rising 1 elmo per elmo along x (45 degrees), 4 x 3 samples 64 elmos apart.
    let step = 64.0;
    let field = HeightField {
        step,
        columns: 4,
        rows: 3,
        heights: (0..3)
            .flat_map(|_| (0..4).map(move |i| (i as f32 + 0.5) * step))
            .collect(),
    };
    let h = field.interpolated(100.0, 70.0).unwrap();
    assert!((h - 100.0).abs() < 1e-3, "{h}");
    // Beyond the outer samples the height stays at theirs.
    assert_eq!(field.interpolated(0.0, 0.0), Some(32.0));
    let (slope, uphill) = field.slope(128.0, 96.0).unwrap();
    // The normal of a 45-degree ramp has height 1 / sqrt(2).
    assert!((slope - (1.0 - 0.5f32.sqrt())).abs() < 1e-4, "{slope}");
    assert!(
        (uphill.0 - 1.0).abs() < 1e-6 && uphill.1.abs() < 1e-6,
        "{uphill:?}"
    );
    // Flat ground: no slope, no uphill direction.
    let flat = HeightField {
        heights: vec![5.0; 12],
        ..field.clone()
    };
    assert_eq!(flat.slope(100.0, 100.0), Some((0.0, (0.0, 0.0))));
    assert_eq!(HeightField::default().slope(1.0, 1.0), None);
}

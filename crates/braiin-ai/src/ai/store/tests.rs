//! Tests of the table store: options, files, the lock and merge, what is never touched.

use super::*;
use crate::ai::catalog;
use crate::ai::fake::FakeGame;

fn game_in(dir: &Path) -> FakeGame {
    let mut game = FakeGame::new(catalog::tests::test_defs());
    game.data_dir = Some(dir.to_path_buf());
    game
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn files_an_option_names_are_never_moved_or_changed() {
    let data = tempfile::tempdir().unwrap();
    let user = tempfile::tempdir().unwrap();
    let model = BuilderModel::standard();
    // A text file, and a table of another layout (a valid table file, wrong state space).
    let notes = user.path().join("my_notes.txt");
    std::fs::write(&notes, b"not a table at all").unwrap();
    let other = user.path().join("other_layout.bin");
    let table = QTable::new(6000, 3, 0.5).unwrap();
    let encoder = braiin_learn::ProductEncoder::new(
        "something else",
        [
            braiin_learn::Variable::new("a", 60),
            braiin_learn::Variable::new("b", 100),
        ],
    )
    .unwrap()
    .description();
    let foreign = SavedTable::new(encoder, BuilderModel::hyperparameters(), table);
    persist::save(&other, &foreign).unwrap();
    let other_bytes = std::fs::read(&other).unwrap();
    for (builders, attack) in [(&notes, &other), (&other, &notes)] {
        let mut game = game_in(data.path());
        game.options
            .insert(OPTION_PRETRAINED.into(), builders.display().to_string());
        game.options.insert(
            OPTION_PRETRAINED_ATTACK.into(),
            attack.display().to_string(),
        );
        let settings = LearningSettings::default();
        let Learnt {
            table,
            games,
            attack: learner,
            ..
        } = load_game(&game, &model, &settings);
        assert_eq!((table, games), (model.empty_table(), 0), "fresh");
        assert_eq!(learner.episodes, 0);
        assert_eq!(
            files_in(user.path()),
            ["my_notes.txt", "other_layout.bin"],
            "nothing moved, nothing added"
        );
        assert_eq!(std::fs::read(&notes).unwrap(), b"not a table at all");
        assert_eq!(std::fs::read(&other).unwrap(), other_bytes);
    }
}

#[test]
fn a_fifo_or_a_device_named_by_an_option_is_refused_at_once() {
    let data = tempfile::tempdir().unwrap();
    let user = tempfile::tempdir().unwrap();
    let fifo = user.path().join("pipe");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    let model = BuilderModel::standard();
    let mut names = vec!["/dev/zero".to_string()];
    if made.is_ok_and(|s| s.success()) {
        names.push(fifo.display().to_string());
    }
    for name in names {
        let mut game = game_in(data.path());
        game.options.insert(OPTION_PRETRAINED.into(), name.clone());
        game.options
            .insert(OPTION_PRETRAINED_ATTACK.into(), name.clone());
        let started = std::time::Instant::now();
        let Learnt { table, games, .. } = load_game(&game, &model, &LearningSettings::default());
        assert_eq!((table, games), (model.empty_table(), 0), "{name}");
        assert!(started.elapsed().as_secs() < 5, "{name} took long");
    }
}

#[test]
fn a_game_name_cannot_leave_the_learned_dir() {
    for (name, dir) in [
        ("..", "_."),
        (".", "_"),
        ("../../etc", "_._.._etc"),
        ("a/b\\c", "a_b_c"),
        ("line\nbreak\0", "line_break_"),
        ("", "unnamed"),
        ("Braiin BA 1.0", "Braiin_BA_1.0"),
    ] {
        assert_eq!(game_dir_name(name), dir, "{name:?}");
    }
    assert_eq!(game_dir_name(&"x".repeat(500)).len(), 100);
    let data = tempfile::tempdir().unwrap();
    let mut game = game_in(data.path());
    game.name = "..".into();
    let path = table_path(&game).unwrap();
    assert!(path.starts_with(data.path().join("learned")), "{path:?}");
    assert_eq!(path.parent().unwrap().file_name().unwrap(), "_.");
}

#[test]
fn the_visits_file_is_checked_even_when_the_table_starts_fresh() {
    let data = tempfile::tempdir().unwrap();
    let game = game_in(data.path());
    let model = BuilderModel::standard();
    let visits = visits_path(&game).unwrap();
    std::fs::create_dir_all(visits.parent().unwrap()).unwrap();
    std::fs::write(&visits, b"garbage").unwrap();
    let (table, counts, games) = load_learned(&game, &model);
    assert_eq!(
        (table, counts, games),
        (model.empty_table(), model.empty_counts(), 0)
    );
    assert_kept_aside(&visits);
}

/// `path` is gone, and a copy of it kept aside as `<name>.corrupt-<time>` beside it.
fn assert_kept_aside(path: &Path) {
    assert!(!path.exists(), "{} was kept aside", path.display());
    let names = files_in(path.parent().unwrap());
    let prefix = format!("{}.corrupt-", path.file_name().unwrap().to_string_lossy());
    assert!(names.iter().any(|n| n.starts_with(&prefix)), "{names:?}");
}

#[test]
fn a_bad_spread_file_is_kept_aside_and_the_spread_starts_unrecorded() {
    let data = tempfile::tempdir().unwrap();
    let game = game_in(data.path());
    let model = BuilderModel::standard();
    // A learnt table of our own, and a spread beside it that is not one.
    let mut table = model.empty_table();
    table.set(7, 2, 12.5);
    save_table(&game, &model, &table, 3);
    let spread = learned_dir(&game).unwrap().join(SPREAD_FILE);
    std::fs::write(&spread, b"garbage").unwrap();
    let learnt = load_game(&game, &model, &LearningSettings::default());
    assert_eq!(
        (learnt.table.get(7, 2), learnt.games),
        (12.5, 3),
        "the table is kept"
    );
    assert_eq!(learnt.spread, model.empty_counts());
    assert_kept_aside(&spread);
    // A good one is read back as saved.
    let mut recorded = model.empty_counts();
    recorded.set(7, 2, 400.0);
    save_spread(&game, &model, &recorded, 3);
    let learnt = load_game(&game, &model, &LearningSettings::default());
    assert_eq!(learnt.spread.get(7, 2), 400.0);
}

#[test]
fn a_table_of_the_state_space_before_the_rules_choice_is_kept_aside() {
    let data = tempfile::tempdir().unwrap();
    let game = game_in(data.path());
    let model = BuilderModel::standard();
    // The seven variables the builders' state had before the rule's choice joined it.
    let old_space = braiin_learn::ProductEncoder::new(
        "builders: game phase, factories, threat, economy, v3",
        BuilderModel::variables().into_iter().take(7),
    )
    .unwrap()
    .description();
    let old = QTable::new(2592, model.action_count(), -100.0).unwrap();
    let path = table_path(&game).unwrap();
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    persist::save(
        &path,
        &SavedTable::new(old_space, BuilderModel::hyperparameters(), old),
    )
    .unwrap();
    let learnt = load_game(&game, &model, &LearningSettings::default());
    assert_eq!((learnt.table, learnt.games), (model.empty_table(), 0));
    assert_kept_aside(&path);
}

#[test]
fn flipped_bits_in_the_attack_table_are_caught() {
    let data = tempfile::tempdir().unwrap();
    let game = game_in(data.path());
    let settings = LearningSettings::default();
    let mut learner = load_attack(&game, &settings);
    for s in 0..20 {
        learner.learn(s * 7 % 480, 50.0 + s as f64).unwrap();
    }
    save_attack(&game, &learner);
    let path = attack_table_path(&game).unwrap();
    let good = std::fs::read(&path).unwrap();
    assert_eq!(load_attack(&game, &settings).episodes, 20);
    let mut rng = 0x9e37_79b9_7f4a_7c15u64;
    for _ in 0..40 {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        let bit = (rng % (good.len() as u64 * 8)) as usize;
        let mut bad = good.clone();
        bad[bit / 8] ^= 1 << (bit % 8);
        std::fs::write(&path, &bad).unwrap();
        let loaded = load_attack(&game, &settings);
        assert_eq!(loaded.episodes, 0, "bit {bit} flipped and accepted");
        assert!(!path.exists(), "the damaged file is kept aside");
    }
}

/// Two instances that loaded the same tables, each with its own learning, both saved.
#[test]
fn two_instances_sharing_a_dir_both_count() {
    let data = tempfile::tempdir().unwrap();
    let game = game_in(data.path());
    let model = BuilderModel::standard();
    let settings = LearningSettings::default();
    let mut stores = Vec::new();
    let mut mine = Vec::new();
    for _ in 0..2 {
        let Learnt {
            table,
            visits,
            games,
            attack,
            ..
        } = load_game(&game, &model, &settings);
        let loaded = Snapshot::of(&table, &visits, games, Some(&attack));
        stores.push(TableStore::new(&game, &model, loaded));
        mine.push((table, visits, attack));
    }
    // Each starts actions in its own states and one in a shared one; each learns an attack.
    for (k, (table, visits, attack)) in mine.iter_mut().enumerate() {
        visits.set(10 + k, 0, 1.0);
        visits.set(99, 2, 1.0);
        table.set(10 + k, 0, 5.0 + k as f64);
        attack.learn(3 + k, 40.0).unwrap();
    }
    // A periodic save of the first, then both end.
    let (t, v, a) = &mine[0];
    assert!(stores[0].start(Snapshot::of(t, v, 0, Some(a))));
    stores[0].finish();
    for (store, (t, v, a)) in stores.iter_mut().zip(&mine) {
        store.save_now(Snapshot::of(t, v, 1, Some(a)));
    }
    let Learnt {
        table,
        visits,
        games,
        attack,
        ..
    } = load_game(&game, &model, &settings);
    assert_eq!(games, 2, "both games count");
    assert_eq!(
        (visits.get(10, 0), visits.get(11, 0), visits.get(99, 2)),
        (1.0, 1.0, 2.0)
    );
    assert_eq!((table.get(10, 0), table.get(11, 0)), (5.0, 6.0));
    assert_eq!(attack.episodes, 2);
    assert!(attack.value(3).unwrap() > 0.0 && attack.value(4).unwrap() > 0.0);
    // The manifest names the last save and the four files as they are.
    let dir = learned_dir(&game).unwrap();
    let manifest: Manifest =
        serde_json::from_slice(&std::fs::read(dir.join(MANIFEST_FILE)).unwrap()).unwrap();
    assert_eq!(manifest.generation, 3);
    assert_eq!(manifest.files.len(), 4);
    for (name, sum) in &manifest.files {
        assert_eq!(
            persist::checksum(&std::fs::read(dir.join(name)).unwrap()),
            *sum
        );
    }
}

/// Writers in parallel (each its own open of the lock file, as two processes have): no save
/// is lost.
#[test]
fn parallel_saves_lose_no_update() {
    let data = tempfile::tempdir().unwrap();
    let model = BuilderModel::standard();
    let (writers, saves) = (4, 8);
    std::thread::scope(|scope| {
        for w in 0..writers {
            let (path, model) = (data.path(), &model);
            scope.spawn(move || {
                let game = game_in(path);
                let loaded = Snapshot::of(&model.empty_table(), &model.empty_counts(), 0, None);
                let mut store = TableStore::new(&game, model, loaded);
                let mut visits = model.empty_counts();
                for k in 0..saves {
                    visits.add(w, 1, 1.0);
                    visits.add(500, 0, 1.0);
                    let last = k + 1 == saves;
                    let mine = Snapshot::of(&visits, &visits, u64::from(last), None);
                    store.save_now(mine);
                }
            });
        }
    });
    let game = game_in(data.path());
    let (_, visits, games) = load_learned(&game, &model);
    assert_eq!(games, writers as u64);
    assert_eq!(visits.get(500, 0), (writers * saves) as f64);
    for w in 0..writers {
        assert_eq!(visits.get(w, 1), saves as f64);
    }
}

#[test]
fn a_game_without_tables_of_its_own_starts_from_the_shipped_ones_and_keeps_them_intact() {
    let data = tempfile::tempdir().unwrap();
    let install = tempfile::tempdir().unwrap();
    let model = BuilderModel::standard();
    let mut game = game_in(data.path());
    game.install_dir = Some(install.path().to_path_buf());
    let shipped = shipped_path(&game, BUILDERS_FILE).unwrap();
    assert!(shipped.starts_with(install.path().join(PRETRAINED_DIR)));
    std::fs::create_dir_all(shipped.parent().unwrap()).unwrap();
    let mut table = model.empty_table();
    table.set(7, 2, 12.5);
    let mut visits = model.empty_counts();
    visits.set(7, 2, 9.0);
    let write = |path: &Path, t: &QTable| {
        persist::save(path, &saved_table(&model, t, 40)).unwrap();
    };
    write(&shipped, &table);
    write(&shipped.with_file_name(VISITS_FILE), &visits);
    let before = std::fs::read(&shipped).unwrap();
    let Learnt {
        table: loaded,
        visits: loaded_visits,
        games,
        ..
    } = load_game(&game, &model, &LearningSettings::default());
    assert_eq!(loaded.get(7, 2), 12.5);
    assert_eq!(loaded_visits.get(7, 2), 9.0);
    assert_eq!(games, 40);
    // What the game learns is its own: saved in its data dir, the shipped files untouched.
    let mut mine = loaded.clone();
    mine.set(7, 2, 20.0);
    save_table(&game, &model, &mine, 41);
    assert_eq!(std::fs::read(&shipped).unwrap(), before);
    let Learnt {
        table: again,
        games,
        ..
    } = load_game(&game, &model, &LearningSettings::default());
    assert_eq!((again.get(7, 2), games), (20.0, 41));
}

#[test]
fn a_game_that_does_not_learn_does_not_explore() {
    let dir = tempfile::tempdir().unwrap();
    let mut game = game_in(dir.path());
    game.options.insert(OPTION_EPSILON.into(), "0.3".into());
    assert_eq!(settings_from_options(&game).epsilon, 0.3);
    game.options.insert(OPTION_LEARNING.into(), "false".into());
    let off = settings_from_options(&game);
    assert!(!off.learning);
    assert_eq!(off.epsilon, 0.0);
}

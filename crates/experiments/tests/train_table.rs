//! A table that `braiin train` writes is one the in-game AI starts from (the `pretrained` option).

use braiin_ai::ai::builders::BuilderModel;
use braiin_ai::ai::store;
use braiin_ai::ai::Ai;
use braiin_experiments::train::{train, TrainOptions};
use braiin_sim::world::{PlayerKind, Seat, Simulation, WorldConfig};

#[test]
fn the_ai_starts_from_the_table_braiin_train_writes() {
    let dir = tempfile::tempdir().unwrap();
    let args = TrainOptions {
        out: dir.path().join("train"),
        episodes: 300,
        builders: 4,
        seed: 3,
        scenario: None,
        smoothing: 0.02,
    };
    let summary = train(&args, false).unwrap();
    let written = braiin_learn::persist::load_unchecked(&summary.table).unwrap();
    assert!(
        written.table.values().iter().any(|v| *v != 0.0),
        "training learnt nothing"
    );

    let data_dir = dir.path().join("data");
    let pretrained = summary.table.display().to_string();
    let player = Seat::new(Box::new(Ai::new()))
        .with_data_dir(&data_dir)
        .with_option("pretrained", &pretrained);
    let mut world = Simulation::new(WorldConfig::duel(1, player, PlayerKind::Idle)).unwrap();
    let game = world.view(0);
    let (table, _games) = store::load_table(&game, &BuilderModel::standard());
    assert_eq!(table.values(), written.table.values());
    // The pre-trained file is read, never moved aside or rewritten.
    assert!(summary.table.is_file());
}

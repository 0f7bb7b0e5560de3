//! A table that `braiin train` writes is of the thesis' economy model, not the in-game AI's: named
//! as the AI's `pretrained` table it is refused (the state spaces differ), the AI starts fresh and
//! the file is left as it is.

use braiin_ai::ai::builders::BuilderModel;
use braiin_ai::ai::store;
use braiin_ai::ai::Ai;
use braiin_experiments::train::{train, TrainOptions};
use braiin_sim::world::{PlayerKind, Seat, Simulation, WorldConfig};

#[test]
fn the_ai_refuses_a_braiin_train_table_and_leaves_it_alone() {
    let dir = tempfile::tempdir().unwrap();
    let args = TrainOptions {
        out: dir.path().join("train"),
        episodes: 50,
        builders: 4,
        seed: 3,
        scenario: None,
        smoothing: 0.02,
    };
    let summary = train(&args, false).unwrap();
    let before = std::fs::read(&summary.table).unwrap();
    let written = braiin_learn::persist::load_unchecked(&summary.table).unwrap();
    assert!(
        written.table.values().iter().any(|v| *v != 0.0),
        "training learnt nothing"
    );
    let model = BuilderModel::standard();
    assert_ne!(written.encoder, model.description());

    let data_dir = dir.path().join("data");
    let pretrained = summary.table.display().to_string();
    let player = Seat::new(Box::new(Ai::new()))
        .with_data_dir(&data_dir)
        .with_option("pretrained", &pretrained);
    let mut world = Simulation::new(WorldConfig::duel(1, player, PlayerKind::Idle)).unwrap();
    let game = world.view(0);
    let (table, games) = store::load_table(&game, &model);
    assert_eq!((table, games), (model.empty_table(), 0));
    assert_eq!(std::fs::read(&summary.table).unwrap(), before);
}

//! BrAIIn playing a whole simulated game against the scripted opponent through the same `Game`
//! interface the engine uses: it must build a base with at least three factories (what it builds
//! in most engine games of the test game: 2–4), destroy enemy buildings and win (the opponent's
//! commander destroyed).

use braiin_sim::world::{play, PlayerKind, WorldConfig};

#[test]
fn braiin_builds_labs_and_destroys_enemy_buildings() {
    let config = WorldConfig::duel(7, PlayerKind::Braiin, PlayerKind::Scripted).minutes(20.0);
    let units = config.units.clone();
    let summary = play(config);
    println!("{summary}");
    let ours = &summary.teams[0];
    let factories: u32 = units
        .iter()
        .filter(|t| t.is_factory())
        .map(|t| ours.built(&t.def.name))
        .sum();
    assert!(
        factories >= 3,
        "only {factories} factories built:\n{summary}"
    );
    assert!(
        ours.enemy_buildings_destroyed > 0,
        "no enemy building destroyed:\n{summary}"
    );
    assert_eq!(summary.winner, Some(0), "BrAIIn did not win:\n{summary}");
}

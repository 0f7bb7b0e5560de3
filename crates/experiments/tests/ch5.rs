//! The chapter 5 attack simulation: movement at unit speed, weapons by range and reload, the
//! figure layouts, and a short training run of the selector.

use braiin_ai::ai::threat::ThreatLevel;
use braiin_ai::game::Pos;
use braiin_experiments::ch5::{experiment, Ch5Options};
use braiin_sim::battle::fight::{run_attack, BattleConfig};
use braiin_sim::battle::layout::{
    figure_5_7, figure_5_8, random_layout, BattleRole, BattleSide, Layout,
};
use braiin_sim::battle::units::raider;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn at(x: f32, z: f32) -> Pos {
    Pos::new(x, 0.0, z)
}

#[test]
fn a_lone_raider_walks_up_and_shoots_an_unguarded_building_down() {
    let mut l = Layout::new("test", 4096.0, 4096.0, at(100.0, 100.0));
    l.add(
        BattleSide::Us,
        raider(),
        at(1000.0, 1000.0),
        BattleRole::Attacker,
    );
    l.add_buildings("target", at(1840.0, 1000.0), 1);
    let group = &l.candidate_groups()[0];
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let out = run_attack(&l, group, &BattleConfig::default(), &mut rng);
    assert_eq!((out.killed, out.group_size, out.attackers_lost), (1, 1, 0));
    assert_eq!(out.health_at_end, out.health_at_start);
    assert!((out.reward - 100.0 / 3.0).abs() < 1e-9);
    // 840 elmos, stopping at 90% of the 180 range: 678 elmos at 84 elmos/s = 8.1 s; then 25 shots
    // of 10 damage on 250 hp, one every 0.4 s: 9.6 s after the first.
    assert!(
        (17.2..18.6).contains(&out.seconds),
        "took {} s",
        out.seconds
    );
    assert!(!out.met_patrol);
}

#[test]
fn a_tower_kills_a_raider_with_four_shots_a_reload_apart() {
    let mut l = Layout::new("test", 4096.0, 4096.0, at(100.0, 100.0));
    l.add(
        BattleSide::Us,
        raider(),
        at(1000.0, 2000.0),
        BattleRole::Attacker,
    );
    l.add_buildings("target", at(2100.0, 2000.0), 1);
    l.add_towers(at(2000.0, 2000.0), 1);
    let group = &l.candidate_groups()[0];
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let out = run_attack(&l, group, &BattleConfig::default(), &mut rng);
    assert_eq!((out.killed, out.attackers_lost), (0, 1));
    assert_eq!((out.health_at_end, out.reward), (0.0, 0.0));
    // The tower (ring offset 110 at angle 0.4: x = 2101) comes within 430 of the raider after
    // (1101 - 430) / 84 = 8.0 s; 300 hp take 4 shots of 75, the last 3 × 1.25 s after the first.
    assert!(
        (11.5..12.1).contains(&out.seconds),
        "took {} s",
        out.seconds
    );
}

#[test]
fn the_figure_layouts_form_their_three_groups() {
    for (layout, sizes) in [
        (
            figure_5_7(),
            [("top left", 1), ("top right", 3), ("bottom left", 2)],
        ),
        (
            figure_5_8(),
            [("top right", 1), ("top left", 4), ("bottom left", 4)],
        ),
    ] {
        let groups = layout.candidate_groups();
        let found: Vec<(String, usize)> = groups
            .iter()
            .map(|g| (layout.group_name(g), g.len()))
            .collect();
        let want: Vec<(String, usize)> = sizes.iter().map(|&(n, s)| (n.to_string(), s)).collect();
        assert_eq!(found, want, "{}", layout.name);
    }
}

#[test]
fn guarded_groups_cost_more_than_open_ones_in_fig_5_7() {
    let layout = figure_5_7();
    let groups = layout.candidate_groups();
    let mean = |k: usize| {
        (0..30)
            .map(|r| {
                let mut rng = ChaCha8Rng::seed_from_u64(r);
                run_attack(&layout, &groups[k], &BattleConfig::default(), &mut rng).reward
            })
            .sum::<f64>()
            / 30.0
    };
    let (open, guarded_3, guarded_2) = (mean(0), mean(1), mean(2));
    assert!(open > 25.0 && open <= 100.0 / 3.0 + 1e-9, "{open}");
    assert!(
        guarded_3 < open && guarded_2 < open,
        "{open} {guarded_3} {guarded_2}"
    );
}

#[test]
fn attacks_are_reproducible_from_their_seed() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let layout = random_layout(&mut rng);
    let group = layout.candidate_groups()[0].clone();
    let run = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        run_attack(&layout, &group, &BattleConfig::default(), &mut rng)
    };
    assert_eq!(run(4), run(4));
}

/// A short run (the full one is `braiin experiment ch5`, 40,000 attacks): enough for Fig. 5.7's
/// choice and for Fig. 5.8's large groups to beat the lone building. Telling the near large group
/// from the far one (about 97 against 93 after the full run) needs the full run's precision.
#[test]
fn a_short_training_run_learns_the_thesis_choices() {
    let args = Ch5Options {
        episodes: 3000,
        alpha: 0.1,
        epsilon: 0.5,
        eval_runs: 20,
        threads: 2,
        ..Ch5Options::default()
    };
    let report = experiment(&args).unwrap();
    assert_eq!(report.states, 480);
    let value = |layout: usize, group: &str| {
        let c = report.layouts[layout]
            .candidates
            .iter()
            .find(|c| c.group == group)
            .unwrap();
        assert!(c.visits > 0, "{c:?}");
        c.learned_value
    };
    let fig_5_7 = &report.layouts[0];
    assert_eq!(fig_5_7.choice, "top left", "{fig_5_7:#?}");
    assert!((value(0, "top left") - 100.0 / 3.0).abs() < 3.0);
    let fig_5_8 = &report.layouts[1];
    assert_ne!(fig_5_8.choice, "top right", "{fig_5_8:#?}");
    assert!(value(1, "bottom left") > 2.0 * value(1, "top right"));
    assert!(value(1, "top left") > 2.0 * value(1, "top right"));
    // Unguarded groups: the learned values are close to what attacking them really brings.
    for l in &report.layouts {
        for c in l
            .candidates
            .iter()
            .filter(|c| c.features.influence_at_group == ThreatLevel::NoEnemyThreat)
        {
            assert!((c.learned_value - c.measured_reward).abs() < 15.0, "{c:?}");
        }
    }
}

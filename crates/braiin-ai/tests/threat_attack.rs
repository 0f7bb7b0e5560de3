//! The attack decisions: Algorithm 1, building clustering, the state features over the threat map,
//! the learned selector and its table file, and the attack hierarchy's rules.

use braiin_ai::ai::attack::{
    attack_reward, choose_target, cluster_buildings, damage_ratio, AttackDecision, AttackGroup,
    AttackLearner, AttackRecord, AttackSituation, AttackStateConfig, AttackStateSpace,
    AttackTarget, BuildingGroup,
};
use braiin_ai::ai::threat::{Side, ThreatConfig, ThreatLevel, ThreatMap, ThreatWeapon};
use braiin_ai::game::Pos;
use braiin_learn::LoadOutcome;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn at(x: f32, z: f32) -> Pos {
    Pos::new(x, 0.0, z)
}

fn t(id: i32, x: f32, z: f32) -> AttackTarget {
    AttackTarget { id, pos: at(x, z) }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn algorithm_1_by_hand() {
    assert!(close(attack_reward(1, 1, 1.0), 100.0 / 3.0));
    assert!(close(attack_reward(3, 3, 1.0), 100.0));
    assert!(close(attack_reward(3, 7, 1.0), 100.0), "3+ is one size");
    assert!(
        close(attack_reward(5, 7, 1.0), 100.0),
        "kills count up to 3"
    );
    assert!(close(attack_reward(2, 3, 1.0), 200.0 / 3.0 * 2.0 / 3.0));
    assert!(close(attack_reward(2, 2, 0.5), 100.0 * 2.0 / 3.0 * 0.5));
    assert!(close(attack_reward(1, 2, 0.9), 50.0 / 3.0 * 0.9));
    assert_eq!(attack_reward(0, 3, 1.0), 0.0);
    assert_eq!(attack_reward(3, 3, 0.0), 0.0);
    assert_eq!(attack_reward(1, 0, 1.0), 0.0);
    assert!(
        close(attack_reward(4, 2, 1.0), 200.0 / 3.0),
        "no more kills than buildings"
    );
    assert!(close(damage_ratio(1200.0, 900.0), 0.75));
    assert_eq!(damage_ratio(1200.0, 0.0), 0.0);
    assert_eq!(damage_ratio(0.0, 0.0), 0.0);
    assert_eq!(damage_ratio(100.0, 150.0), 1.0);
}

#[test]
fn buildings_cluster_through_chains_of_neighbours() {
    let buildings = [
        t(1, 0.0, 0.0),
        t(2, 1000.0, 0.0),
        t(3, 250.0, 0.0),
        t(4, 500.0, 0.0), // links 3 and, through it, 1 (chain 1-3-4)
        t(5, 1100.0, 100.0),
        t(6, 3000.0, 3000.0),
    ];
    let groups = cluster_buildings(&buildings, 300.0);
    let ids: Vec<Vec<i32>> = groups.iter().map(BuildingGroup::ids).collect();
    assert_eq!(ids, vec![vec![1, 3, 4], vec![2, 5], vec![6]]);
    assert_eq!(groups[0].centre, at(250.0, 0.0));
    assert_eq!(groups[1].centre, at(1050.0, 50.0));
    // 1000 - 500 = 500 > 300: 4 and 2 stay apart; at 500 they join.
    assert_eq!(cluster_buildings(&buildings, 500.0).len(), 2);
    assert!(cluster_buildings(&[], 300.0).is_empty());
}

/// 16×16 cells of 256 elmos over 4096×4096. Our two raiders (25 dps, range 180) at (2048, 2048);
/// a base tower of ours at the start (200, 200); two enemy towers (60 dps, range 430) at a guarded
/// group near (3000, 600).
fn scene() -> ThreatMap {
    let mut map = ThreatMap::new(4096.0, 4096.0, 16, 16, ThreatConfig::default()).unwrap();
    let raider = [ThreatWeapon {
        range: 180.0,
        dps: 25.0,
    }];
    let tower = [ThreatWeapon {
        range: 430.0,
        dps: 60.0,
    }];
    map.set_unit(1, Side::Own, at(2048.0, 2048.0), &raider)
        .unwrap();
    map.set_unit(2, Side::Own, at(2060.0, 2040.0), &raider)
        .unwrap();
    map.set_unit(3, Side::Own, at(200.0, 200.0), &tower)
        .unwrap();
    map.set_unit(50, Side::Enemy, at(2950.0, 600.0), &tower)
        .unwrap();
    map.set_unit(51, Side::Enemy, at(3050.0, 600.0), &tower)
        .unwrap();
    map
}

#[test]
fn features_follow_the_what_if_threat_map() {
    let map = scene();
    let before = map.clone();
    let space = AttackStateSpace::new(AttackStateConfig::default()).unwrap();
    assert_eq!(space.state_count(), 3 * 5 * 4 * 2 * 4);
    let group = AttackGroup {
        units: &[1, 2, 99], // 99: an unarmed unit, not on the threat map
        pos: at(2048.0, 2048.0),
        speed: 84.0,
    };
    let start = at(200.0, 200.0);
    let guarded = BuildingGroup::new(vec![t(10, 3000.0, 560.0), t(11, 3000.0, 640.0)]);
    let open = BuildingGroup::new(vec![t(20, 2048.0, 3500.0)]);
    let far = BuildingGroup::new(vec![
        t(30, 100.0, 4000.0),
        t(31, 150.0, 4000.0),
        t(32, 200.0, 4000.0),
        t(33, 250.0, 4000.0),
    ]);

    let f = space.features(&map, &group, &guarded, start).unwrap();
    assert_eq!(f.group_size, 2);
    // Distance from (2048, 2048) to (3000, 600): 1733 elmos, band 1 (1200..2400).
    assert_eq!(f.distance, 1);
    // 50 dps of raiders against 120 dps of towers there: inferior.
    assert_eq!(f.influence_at_group, ThreatLevel::Inferior);
    assert_eq!(f.speed, 1, "84 elmos/s is fast");
    assert_eq!(f.influence_at_start, ThreatLevel::NoEnemyThreat);

    let f = space.features(&map, &group, &open, start).unwrap();
    assert_eq!((f.group_size, f.distance), (1, 1)); // 1452 elmos
    assert_eq!(f.influence_at_group, ThreatLevel::NoEnemyThreat);

    let slow = AttackGroup {
        speed: 45.0,
        ..group
    };
    let f = space.features(&map, &slow, &far, start).unwrap();
    assert_eq!((f.group_size, f.distance, f.speed), (3, 2, 0)); // 2785 elmos
    assert_eq!(map, before, "features are what-if queries");

    // The start location under threat: an enemy raider of 200 dps next to our base tower. The
    // tower (range 430) covers the corner block's four cells with 60, the raider (range 180) only
    // cell (0,0): reads 240/4 = 60 against 200/4 = 50, within 25% of each other.
    let mut map = map;
    let raider = [ThreatWeapon {
        range: 180.0,
        dps: 200.0,
    }];
    map.set_unit(60, Side::Enemy, at(200.0, 200.0), &raider)
        .unwrap();
    assert_eq!(map.read(Side::Own, start), 60.0);
    assert_eq!(map.read(Side::Enemy, start), 50.0);
    let f = space.features(&map, &group, &open, start).unwrap();
    assert_eq!(f.influence_at_start, ThreatLevel::Equal);
    // Were the base tower the attack group, leaving would make the start inferior.
    let tower_group = AttackGroup {
        units: &[3],
        ..group
    };
    let f = space.features(&map, &tower_group, &open, start).unwrap();
    assert_eq!(f.influence_at_start, ThreatLevel::Inferior);
}

#[test]
fn every_state_round_trips_and_bands_have_edges() {
    let space = AttackStateSpace::new(AttackStateConfig::default()).unwrap();
    let mut distinct = std::collections::HashSet::new();
    for s in 0..space.state_count() {
        let f = space.decode(s).unwrap();
        assert_eq!(space.encode(&f).unwrap(), s);
        distinct.insert(f);
    }
    assert_eq!(distinct.len(), 480);
    assert!(space.decode(space.state_count()).is_err());
    assert!(AttackStateSpace::new(AttackStateConfig {
        distance_edges: vec![10.0, 5.0],
        speed_edges: vec![60.0],
    })
    .is_err());
    // Distance edges are inclusive lower bounds of the next band.
    let map = ThreatMap::new(8192.0, 8192.0, 8, 8, ThreatConfig::default()).unwrap();
    let group = AttackGroup {
        units: &[],
        pos: at(0.0, 0.0),
        speed: 60.0,
    };
    let band = |x: f32| {
        let target = BuildingGroup::new(vec![t(1, x, 0.0)]);
        space.features(&map, &group, &target, at(0.0, 0.0)).unwrap()
    };
    assert_eq!(band(1199.0).distance, 0);
    assert_eq!(band(1200.0).distance, 1);
    assert_eq!(band(5000.0).distance, 4);
    assert_eq!(band(8000.0).distance, 4);
    assert_eq!(band(10.0).speed, 1, "60 is the first fast speed");
}

#[test]
fn the_learner_picks_the_best_state_and_learns_only_it() {
    let map = scene();
    let space = AttackStateSpace::new(AttackStateConfig::default()).unwrap();
    let mut learner = AttackLearner::new(space.clone(), 0.0, 0.5, 0.0).unwrap();
    let group = AttackGroup {
        units: &[1, 2],
        pos: at(2048.0, 2048.0),
        speed: 84.0,
    };
    let targets = vec![
        BuildingGroup::new(vec![t(10, 3000.0, 560.0), t(11, 3000.0, 640.0)]),
        BuildingGroup::new(vec![t(20, 2048.0, 3500.0)]),
    ];
    let start = at(200.0, 200.0);
    let states: Vec<usize> = space
        .candidate_states(&map, &group, &targets, start)
        .unwrap()
        .into_iter()
        .map(|(_, s)| s)
        .collect();
    assert_ne!(states[0], states[1]);
    learner.learn(states[1], 30.0).unwrap();
    let before: Vec<f64> = (0..space.state_count())
        .map(|s| learner.value(s).unwrap())
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let choice = learner
        .choose(&map, &group, &targets, start, &mut rng)
        .unwrap()
        .unwrap();
    assert_eq!(
        (choice.group, choice.state, choice.value),
        (1, states[1], 15.0)
    );
    assert!(!choice.exploratory);
    learner.learn(choice.state, 5.0).unwrap();
    let changed: Vec<usize> = (0..space.state_count())
        .filter(|&s| learner.value(s).unwrap() != before[s])
        .collect();
    assert_eq!(changed, vec![states[1]]);
    assert_eq!(learner.value(states[1]).unwrap(), 10.0);
    assert_eq!(learner.episodes, 2);
    assert_eq!(
        learner.choose(&map, &group, &[], start, &mut rng).unwrap(),
        None
    );

    // The table file round-trips; a table of another state space is refused and kept aside.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("attack.json");
    learner.save(&path).unwrap();
    let (loaded, outcome) =
        AttackLearner::load_or_fresh(&path, space.clone(), 0.0, 0.5, 0.1).unwrap();
    assert!(matches!(outcome, LoadOutcome::Loaded));
    assert_eq!(loaded.value(states[1]).unwrap(), 10.0);
    assert_eq!(loaded.episodes, 2);
    let other = AttackStateSpace::new(AttackStateConfig {
        distance_edges: vec![1000.0],
        speed_edges: vec![60.0],
    })
    .unwrap();
    let (fresh, outcome) = AttackLearner::load_or_fresh(&path, other, 0.0, 0.5, 0.1).unwrap();
    assert!(matches!(outcome, LoadOutcome::Replaced { .. }));
    assert_eq!(fresh.episodes, 0);
    let missing = dir.path().join("none.postcard");
    let (_, outcome) = AttackLearner::load_or_fresh(&missing, space, 0.0, 0.5, 0.1).unwrap();
    assert!(matches!(outcome, LoadOutcome::Missing));
}

#[test]
fn an_attack_record_counts_kills_for_algorithm_1() {
    let group = BuildingGroup::new(vec![t(10, 0.0, 0.0), t(11, 0.0, 0.0), t(12, 0.0, 0.0)]);
    let mut record = AttackRecord::new(4, &group, 1000.0);
    assert!(!record.on_destroyed(99));
    assert!(record.on_destroyed(11));
    assert!(!record.on_destroyed(11));
    assert!(close(record.reward(1000.0), 100.0 / 3.0 * 1.0 / 3.0));
    assert!(record.on_destroyed(10) && record.on_destroyed(12));
    assert!(record.is_complete());
    assert!(close(record.reward(600.0), 60.0));
}

#[test]
fn the_hierarchy_rules() {
    let mut map = scene();
    let space = AttackStateSpace::new(AttackStateConfig::default()).unwrap();
    let learner = AttackLearner::new(space, 0.0, 0.1, 0.0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let group = AttackGroup {
        units: &[1, 2],
        pos: at(2048.0, 2048.0),
        speed: 84.0,
    };
    let resources = vec![BuildingGroup::new(vec![t(20, 2048.0, 3500.0)])];
    let lab_guarded = t(40, 3000.0, 600.0);
    let lab_open = t(41, 3500.0, 3500.0);
    let situation = AttackSituation {
        group,
        start: at(200.0, 200.0),
        resource_groups: &resources,
        production: &[lab_guarded, lab_open],
        commander: Some(t(70, 3000.0, 650.0)),
        army: &[],
    };
    // The commander stands among the towers: not superior there, so resources come first.
    let d = choose_target(&learner, &map, &situation, &mut rng).unwrap();
    assert!(matches!(d, Some(AttackDecision::Resources(c)) if c.group == 0));
    // Without resources: the nearest production building where we are not inferior.
    let no_resources = AttackSituation {
        resource_groups: &[],
        ..situation
    };
    let d = choose_target(&learner, &map, &no_resources, &mut rng).unwrap();
    assert_eq!(d, Some(AttackDecision::Production(lab_open)));
    // A lone commander in the open: we are superior there, it comes before everything.
    let lone = AttackSituation {
        commander: Some(t(70, 1000.0, 3000.0)),
        ..situation
    };
    let d = choose_target(&learner, &map, &lone, &mut rng).unwrap();
    assert_eq!(d, Some(AttackDecision::Commander(t(70, 1000.0, 3000.0))));
    // Nothing but guarded things: nothing to attack.
    map.remove_unit(3);
    let hopeless = AttackSituation {
        resource_groups: &[],
        production: &[lab_guarded],
        army: &[t(50, 2950.0, 600.0)],
        ..situation
    };
    assert_eq!(
        choose_target(&learner, &map, &hopeless, &mut rng).unwrap(),
        None
    );
    let army = AttackSituation {
        army: &[t(50, 2950.0, 600.0), t(80, 2100.0, 2100.0)],
        ..hopeless
    };
    assert_eq!(
        choose_target(&learner, &map, &army, &mut rng).unwrap(),
        Some(AttackDecision::Army(t(80, 2100.0, 2100.0)))
    );
}

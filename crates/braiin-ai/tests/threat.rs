//! The threat map against hand-computed values: spread by range, the 3×3 read, the 25% rule at its
//! boundaries, what-if queries leaving the live map alone, incremental updates equal to a rebuild,
//! fading of lost enemies, safe paths, and updates from host events.

use braiin_ai::ai::threat::{
    compare_threat, Cell, Side, ThreatConfig, ThreatError, ThreatLevel, ThreatMap, ThreatWeapon,
};
use braiin_ai::game::{
    Event, Game, GameError, MapInfo, Order, Pos, Resource, ResourceState, UnitDef, UnitDefId,
    UnitId, UnitInfo, WeaponDef,
};
use proptest::prelude::*;
use std::collections::HashMap;

/// 8×8 cells of 100 elmos: cell (c, r) has its centre at (100c + 50, 100r + 50).
fn map8() -> ThreatMap {
    map8_with(ThreatConfig::default())
}

fn map8_with(config: ThreatConfig) -> ThreatMap {
    ThreatMap::new(800.0, 800.0, 8, 8, config).unwrap()
}

/// 16×12 cells of 100 elmos, for the random operations.
fn map16x12() -> ThreatMap {
    ThreatMap::new(1600.0, 1200.0, 16, 12, ThreatConfig::default()).unwrap()
}

fn gun(range: f32, dps: f32) -> Vec<ThreatWeapon> {
    vec![ThreatWeapon { range, dps }]
}

/// Puts unit `id` of `side` with one gun at `pos`; the map must accept it.
fn put(map: &mut ThreatMap, id: UnitId, side: Side, pos: Pos, range: f32, dps: f32) {
    map.set_unit(id, side, pos, &gun(range, dps)).unwrap();
}

/// A unit type with one laser.
fn with_laser(range: f32, damage: f32, reload_time: f32) -> UnitDef {
    UnitDef {
        weapons: vec![WeaponDef {
            name: "laser".into(),
            range,
            damage,
            reload_time,
            ..WeaponDef::default()
        }],
        ..UnitDef::default()
    }
}

fn at(x: f32, z: f32) -> Pos {
    Pos::new(x, 0.0, z)
}

fn cell(col: usize, row: usize) -> Cell {
    Cell { col, row }
}

/// All cells of one layer with a value, as (col, row, dps).
fn nonzero(map: &ThreatMap, side: Side) -> Vec<(usize, usize, f32)> {
    let (cols, rows) = map.size();
    let mut out = Vec::new();
    for row in 0..rows {
        for col in 0..cols {
            let v = map.cell_value(side, cell(col, row));
            if v != 0.0 {
                out.push((col, row, v));
            }
        }
    }
    out
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() < 1e-4
}

#[test]
fn huge_damage_per_second_cannot_overflow_the_sums() {
    // A weapon of f32::MAX dps (a host's garbled reload time gives such values): before the cap a
    // single one saturated to i64::MAX and the second stamp on the cell overflowed.
    let mut map = map8();
    for unit in 0..1000 {
        put(
            &mut map,
            unit,
            Side::Enemy,
            at(350.0, 350.0),
            150.0,
            f32::MAX,
        );
    }
    let read = map.read(Side::Enemy, at(350.0, 350.0));
    assert!(read.is_finite() && read > 0.0, "{read}");
    let one = braiin_ai::ai::threat::MAX_WEAPON_DPS;
    let value = map.cell_value(Side::Enemy, cell(3, 3));
    assert!((value / (1000.0 * one) - 1.0).abs() < 1e-5, "{value}");
    // Removing them all leaves the map exactly empty again.
    for unit in 0..1000 {
        assert!(map.remove_unit(unit));
    }
    assert_eq!(map.cell_value(Side::Enemy, cell(3, 3)), 0.0);
    assert_eq!(map, map.recomputed());
}

#[test]
fn range_100_reaches_the_four_side_neighbours_but_not_the_diagonals() {
    let mut map = map8();
    // At the centre of cell (1,1): side neighbours' centres are 100 away, diagonals 141.4.
    put(&mut map, 1, Side::Own, at(150.0, 150.0), 100.0, 10.0);
    assert_eq!(
        nonzero(&map, Side::Own),
        vec![
            (1, 0, 10.0),
            (0, 1, 10.0),
            (1, 1, 10.0),
            (2, 1, 10.0),
            (1, 2, 10.0)
        ]
    );
    assert!(nonzero(&map, Side::Enemy).is_empty());
}

#[test]
fn range_150_reaches_the_diagonals_and_range_99_only_the_own_cell() {
    let mut map = map8();
    put(&mut map, 1, Side::Enemy, at(150.0, 150.0), 150.0, 4.0);
    let cells = nonzero(&map, Side::Enemy);
    assert_eq!(cells.len(), 9);
    assert!(cells.iter().all(|&(c, r, v)| c <= 2 && r <= 2 && v == 4.0));

    let mut map = map8();
    put(&mut map, 1, Side::Enemy, at(150.0, 150.0), 99.0, 4.0);
    assert_eq!(nonzero(&map, Side::Enemy), vec![(1, 1, 4.0)]);
}

#[test]
fn a_unit_always_threatens_its_own_cell() {
    let mut map = map8();
    // At (110, 110) the own cell's centre is 56.6 away, beyond the range of 40.
    put(&mut map, 1, Side::Own, at(110.0, 110.0), 40.0, 10.0);
    assert_eq!(nonzero(&map, Side::Own), vec![(1, 1, 10.0)]);
    // At (190, 150) with range 60: own cell (1,1) and (2,1) (centre 60 away), nothing else.
    let mut map = map8();
    put(&mut map, 1, Side::Own, at(190.0, 150.0), 60.0, 10.0);
    assert_eq!(nonzero(&map, Side::Own), vec![(1, 1, 10.0), (2, 1, 10.0)]);
}

#[test]
fn weapons_and_units_add_up() {
    let mut map = map8();
    let two_guns = vec![
        ThreatWeapon {
            range: 100.0,
            dps: 10.0,
        },
        ThreatWeapon {
            range: 20.0,
            dps: 2.5,
        },
    ];
    map.set_unit(1, Side::Own, at(150.0, 150.0), &two_guns)
        .unwrap();
    put(&mut map, 2, Side::Own, at(250.0, 150.0), 10.0, 1.0);
    assert_eq!(map.cell_value(Side::Own, cell(1, 1)), 12.5);
    assert_eq!(map.cell_value(Side::Own, cell(2, 1)), 11.0);
    assert_eq!(map.cell_value(Side::Own, cell(0, 1)), 10.0);
}

#[test]
fn weapon_dps_comes_from_damage_and_reload() {
    let def = with_laser(430.0, 75.0, 1.5);
    assert_eq!(ThreatWeapon::of_unit(&def), gun(430.0, 50.0));
}

#[test]
fn reads_average_the_cell_and_its_in_grid_neighbours() {
    let mut map = map8();
    put(&mut map, 1, Side::Own, at(150.0, 150.0), 100.0, 10.0);
    // The plus of five cells of 10 around (1,1): all of it in (1,1)'s 3×3 block.
    assert!(close(map.read_cell(Side::Own, cell(1, 1)), 50.0 / 9.0));
    // Corner (0,0): its block is (0,0), (1,0), (0,1), (1,1): 0 + 10 + 10 + 10 over 4 cells.
    assert!(close(map.read_cell(Side::Own, cell(0, 0)), 7.5));
    // Border (0,2): block cols 0-1, rows 1-3 (6 cells): (0,1), (1,1), (1,2) hold 10.
    assert!(close(map.read_cell(Side::Own, cell(0, 2)), 5.0));
    // (3,1): only (2,1) of its nine cells holds threat.
    assert!(close(map.read_cell(Side::Own, cell(3, 1)), 10.0 / 9.0));
    assert_eq!(map.read_cell(Side::Own, cell(4, 1)), 0.0);
    // A read by position uses the position's cell.
    assert_eq!(
        map.read(Side::Own, at(399.0, 101.0)),
        map.read_cell(Side::Own, cell(3, 1))
    );
}

#[test]
fn the_25_percent_rule_at_its_boundaries() {
    use ThreatLevel::*;
    let c = ThreatConfig::default(); // margin 0.25, minimum 1 dps
                                     // (own dps, enemy dps, level): the margin...
    let margin = [
        (0.0, 0.0, NoEnemyThreat),
        (50.0, 0.0, NoEnemyThreat),
        (125.0, 100.0, Superior),
        (124.9, 100.0, Equal),
        (100.0, 100.0, Equal),
        (100.0, 124.9, Equal),
        (100.0, 125.0, Inferior),
        (0.0, 10.0, Inferior),
    ];
    // ...and the minimum: 1.25 times stronger but below 1 dps is still equal.
    let minimum = [
        (0.9, 0.5, Equal),
        (1.0, 0.8, Superior),
        (0.0, 0.9, Equal),
        (0.0, 1.0, Inferior),
    ];
    for (own, enemy, level) in margin.into_iter().chain(minimum) {
        assert_eq!(compare_threat(own, enemy, &c), level, "{own} vs {enemy}");
    }
    let strict = ThreatConfig {
        margin: 0.5,
        min_damage: 20.0,
        ..ThreatConfig::default()
    };
    assert_eq!(compare_threat(149.0, 100.0, &strict), ThreatLevel::Equal);
    assert_eq!(compare_threat(150.0, 100.0, &strict), ThreatLevel::Superior);
    assert_eq!(compare_threat(19.0, 10.0, &strict), ThreatLevel::Equal);
}

#[test]
fn compare_on_the_map_uses_the_averaged_reads() {
    let mut map = map8();
    // Own: 45 dps on cell (4,4) only -> read 5 there. Enemy: 36 dps on (4,4) only -> read 4.
    put(&mut map, 1, Side::Own, at(450.0, 450.0), 10.0, 45.0);
    put(&mut map, 2, Side::Enemy, at(450.0, 450.0), 10.0, 36.0);
    assert_eq!(map.compare_cell(cell(4, 4)), ThreatLevel::Superior); // 5 >= 1.25 * 4
    put(&mut map, 2, Side::Enemy, at(450.0, 450.0), 10.0, 37.0);
    assert_eq!(map.compare_cell(cell(4, 4)), ThreatLevel::Equal); // 5 < 1.25 * 4.11
                                                                  // One cell away the enemy's 37 is still in the 3×3 block; ours too.
    assert_eq!(map.compare_cell(cell(5, 5)), ThreatLevel::Equal);
    // Two cells away nobody reaches.
    assert_eq!(map.compare_cell(cell(6, 4)), ThreatLevel::NoEnemyThreat);
    map.remove_unit(1);
    assert_eq!(map.compare(at(450.0, 450.0)), ThreatLevel::Inferior);
}

#[test]
fn what_if_answers_without_touching_the_live_map() {
    let mut map = map8();
    put(&mut map, 1, Side::Own, at(150.0, 150.0), 100.0, 10.0);
    put(&mut map, 2, Side::Own, at(150.0, 150.0), 100.0, 10.0);
    put(&mut map, 9, Side::Enemy, at(650.0, 650.0), 100.0, 30.0);
    let before = map.clone();
    assert_eq!(map.compare_cell(cell(6, 6)), ThreatLevel::Inferior);

    let what_if = map.with_group_at(&[1, 2], at(650.0, 650.0)).unwrap();
    // Both units' plus of 10 now around (6,6): 20 in five cells; the enemy's 30 in the same five.
    assert_eq!(what_if.cell_value(Side::Own, cell(6, 6)), 20.0);
    assert_eq!(what_if.cell_value(Side::Own, cell(1, 1)), 0.0);
    assert!(close(what_if.read_cell(Side::Own, cell(6, 6)), 100.0 / 9.0));
    assert!(close(
        what_if.read_cell(Side::Enemy, cell(6, 6)),
        150.0 / 9.0
    ));
    assert_eq!(what_if.compare_cell(cell(6, 6)), ThreatLevel::Inferior); // 16.7 >= 1.25 * 11.1
    assert_eq!(what_if.compare_cell(cell(1, 1)), ThreatLevel::NoEnemyThreat);
    // With a third gun added it turns: 30 vs 30 -> equal.
    let stronger = what_if
        .add_unit(Side::Own, at(650.0, 650.0), &gun(100.0, 10.0))
        .unwrap();
    assert_eq!(stronger.compare_cell(cell(6, 6)), ThreatLevel::Equal);
    // Taking the enemy away leaves no enemy threat.
    let gone = map.what_if().remove_unit(9).unwrap();
    assert_eq!(gone.compare_cell(cell(6, 6)), ThreatLevel::NoEnemyThreat);

    assert_eq!(map, before);
    assert_eq!(map.cell_value(Side::Own, cell(1, 1)), 20.0);
    assert_eq!(map.cell_value(Side::Own, cell(6, 6)), 0.0);
    assert_eq!(
        map.what_if().move_unit(77, at(0.0, 0.0)).err(),
        Some(ThreatError::UnknownUnit(77))
    );
}

#[test]
fn lost_enemies_hold_then_fade_in_eighths_then_vanish() {
    let mut map = map8_with(ThreatConfig {
        hold_secs: 10.0,
        forget_secs: 90.0,
        ..ThreatConfig::default()
    });
    put(&mut map, 5, Side::Enemy, at(450.0, 450.0), 10.0, 16.0);
    map.mark_lost(5, 100.0);
    map.mark_lost(5, 120.0); // already lost: the first sighting time stands
    let value = |m: &ThreatMap| m.cell_value(Side::Enemy, cell(4, 4));
    map.decay(110.0);
    assert_eq!(value(&map), 16.0);
    map.decay(150.0); // 40 of 80 fade seconds left: 4/8
    assert_eq!(value(&map), 8.0);
    assert_eq!(map, map.recomputed());
    map.decay(151.0); // 39/80 -> ceil(3.9) = 4/8 still
    assert_eq!(value(&map), 8.0);
    map.decay(189.0); // 1/80 -> 1/8
    assert_eq!(value(&map), 2.0);
    map.decay(190.0);
    assert_eq!(value(&map), 0.0);
    assert!(!map.contains(5));
    // Seen again before it vanished: full strength.
    put(&mut map, 6, Side::Enemy, at(450.0, 450.0), 10.0, 16.0);
    map.mark_lost(6, 0.0);
    map.decay(50.0);
    assert_eq!(value(&map), 8.0);
    put(&mut map, 6, Side::Enemy, at(450.0, 450.0), 10.0, 16.0);
    map.decay(80.0);
    assert_eq!(value(&map), 16.0);
}

#[test]
fn bad_input_is_refused_and_changes_nothing() {
    assert!(matches!(
        ThreatMap::new(0.0, 800.0, 8, 8, ThreatConfig::default()),
        Err(ThreatError::BadGrid { .. })
    ));
    assert!(ThreatMap::new(800.0, 800.0, 0, 8, ThreatConfig::default()).is_err());
    assert!(ThreatMap::new(800.0, 800.0, 100_000, 100_000, ThreatConfig::default()).is_err());
    let map_info = MapInfo {
        width: 8192.0,
        height: 8192.0,
        ..MapInfo::default()
    };
    assert!(ThreatMap::for_map(&map_info, 0.0, ThreatConfig::default()).is_err());
    assert!(ThreatMap::for_map(&map_info, f32::NAN, ThreatConfig::default()).is_err());
    let fine = ThreatMap::for_map(&map_info, 128.0, ThreatConfig::default()).unwrap();
    assert_eq!((fine.size(), fine.cell_size()), ((64, 64), (128.0, 128.0)));
    let mut map = map8();
    put(&mut map, 1, Side::Own, at(150.0, 150.0), 100.0, 10.0);
    let before = map.clone();
    assert!(map
        .set_unit(1, Side::Own, at(f32::NAN, 0.0), &gun(1.0, 1.0))
        .is_err());
    assert!(map
        .set_unit(1, Side::Own, at(1.0, 0.0), &gun(-1.0, 1.0))
        .is_err());
    assert!(map.move_unit(1, at(0.0, f32::INFINITY)).is_err());
    assert_eq!(
        map.move_unit(2, at(0.0, 0.0)),
        Err(ThreatError::UnknownUnit(2))
    );
    assert_eq!(map, before);
    // Off-map positions count in the border cell.
    put(&mut map, 3, Side::Enemy, at(-500.0, 5000.0), 1.0, 1.0);
    assert_eq!(map.cell_value(Side::Enemy, cell(0, 7)), 1.0);
}

#[derive(Clone, Debug)]
enum Op {
    Set(UnitId, bool, f32, f32, f32, f32),
    Move(UnitId, f32, f32),
    Remove(UnitId),
    Lose(UnitId, f32),
    Decay(f32),
}

fn op() -> impl Strategy<Value = Op> {
    let id = 0..12i32;
    let coord = -100.0f32..1700.0;
    prop_oneof![
        (
            id.clone(),
            any::<bool>(),
            coord.clone(),
            coord.clone(),
            0.0f32..500.0,
            0.0f32..80.0
        )
            .prop_map(|(i, own, x, z, r, d)| Op::Set(i, own, x, z, r, d)),
        (id.clone(), coord.clone(), coord).prop_map(|(i, x, z)| Op::Move(i, x, z)),
        id.clone().prop_map(Op::Remove),
        (id, 0.0f32..200.0).prop_map(|(i, t)| Op::Lose(i, t)),
        (0.0f32..400.0).prop_map(Op::Decay),
    ]
}

proptest! {
    #[test]
    fn incremental_updates_equal_a_full_rebuild(ops in proptest::collection::vec(op(), 1..60)) {
        let mut map = map16x12();
        for op in &ops {
            match *op {
                Op::Set(id, own, x, z, r, d) => {
                    let side = if own { Side::Own } else { Side::Enemy };
                    let weapons = vec![
                        ThreatWeapon { range: r, dps: d },
                        ThreatWeapon { range: r * 0.5, dps: d * 0.3 },
                    ];
                    map.set_unit(id, side, at(x, z), &weapons).unwrap();
                }
                Op::Move(id, x, z) => {
                    let known = map.contains(id);
                    prop_assert_eq!(map.move_unit(id, at(x, z)).is_ok(), known);
                }
                Op::Remove(id) => {
                    map.remove_unit(id);
                }
                Op::Lose(id, t) => map.mark_lost(id, t),
                Op::Decay(t) => map.decay(t),
            }
            prop_assert_eq!(&map, &map.recomputed());
        }
    }

    #[test]
    fn incremental_equals_stamping_the_final_units_in_another_order(
        ops in proptest::collection::vec(op(), 1..60)
    ) {
        let mut map = map16x12();
        let mut last: HashMap<UnitId, (Side, Pos, Vec<ThreatWeapon>)> = HashMap::new();
        for op in &ops {
            match *op {
                Op::Set(id, own, x, z, r, d) => {
                    let side = if own { Side::Own } else { Side::Enemy };
                    map.set_unit(id, side, at(x, z), &gun(r, d)).unwrap();
                    if d > 0.0 { last.insert(id, (side, at(x, z), gun(r, d))); } else { last.remove(&id); }
                }
                Op::Move(id, x, z) => {
                    if map.move_unit(id, at(x, z)).is_ok() {
                        last.get_mut(&id).unwrap().1 = at(x, z);
                    }
                }
                Op::Remove(id) => {
                    map.remove_unit(id);
                    last.remove(&id);
                }
                Op::Lose(..) | Op::Decay(_) => {}
            }
        }
        let mut fresh = map16x12();
        let mut ids: Vec<_> = last.keys().copied().collect();
        ids.sort_by(|a, b| b.cmp(a));
        for id in ids {
            let (side, pos, weapons) = &last[&id];
            fresh.set_unit(id, *side, *pos, weapons).unwrap();
        }
        prop_assert_eq!(map, fresh);
    }

    #[test]
    fn what_if_reads_equal_doing_it_on_a_copy(
        units in proptest::collection::vec((any::<bool>(), 0.0f32..1600.0, 0.0f32..1200.0, 0.0f32..400.0, 1.0f32..50.0), 1..10),
        moved in proptest::collection::vec(0usize..10, 0..4),
        tx in 0.0f32..1600.0, tz in 0.0f32..1200.0,
        qx in 0.0f32..1600.0, qz in 0.0f32..1200.0,
    ) {
        let mut map = map16x12();
        for (i, &(own, x, z, r, d)) in units.iter().enumerate() {
            let side = if own { Side::Own } else { Side::Enemy };
            map.set_unit(i as UnitId, side, at(x, z), &gun(r, d)).unwrap();
        }
        let mut group: Vec<UnitId> = moved.iter().filter(|&&i| i < units.len()).map(|&i| i as UnitId).collect();
        group.dedup();
        let before = map.clone();
        let what_if = map.with_group_at(&group, at(tx, tz)).unwrap();
        let mut copy = map.clone();
        for &id in &group {
            copy.move_unit(id, at(tx, tz)).unwrap();
        }
        for side in [Side::Own, Side::Enemy] {
            prop_assert_eq!(what_if.read(side, at(qx, qz)), copy.read(side, at(qx, qz)));
        }
        prop_assert_eq!(what_if.compare(at(qx, qz)), copy.compare(at(qx, qz)));
        prop_assert_eq!(&map, &before);
    }
}

/// Enemy towers (50 dps each) in column 5 of a grid of cells of 100, one per row of `rows`.
fn put_towers_in_column_5(map: &mut ThreatMap, rows: std::ops::Range<UnitId>) {
    for row in rows {
        put(
            map,
            100 + row,
            Side::Enemy,
            at(550.0, 100.0 * row as f32 + 50.0),
            10.0,
            50.0,
        );
    }
}

#[test]
fn safe_paths_go_round_superior_enemies() {
    // 10×10 cells of 100. A wall of enemy towers down column 5, rows 0-7; the gap is at rows 8-9.
    let mut map = ThreatMap::new(1000.0, 1000.0, 10, 10, ThreatConfig::default()).unwrap();
    put_towers_in_column_5(&mut map, 0..8);
    put(&mut map, 1, Side::Own, at(150.0, 150.0), 10.0, 10.0);
    let path = map
        .safe_path(&[1], at(150.0, 150.0), at(850.0, 150.0))
        .unwrap()
        .expect("a way round the wall");
    assert_eq!(*path.last().unwrap(), at(850.0, 150.0));
    // Walking the path's straight legs, every cell passed (but the goal's) is one where our unit
    // would not be inferior, and column 5 is crossed only in row 9, the one row whose 3×3 read
    // holds no tower (row 8 still sees the tower in row 7).
    let mut legs = vec![at(150.0, 150.0)];
    legs.extend(path.iter().copied());
    let goal = map.cell_of(at(850.0, 150.0));
    let mut crossed_column_5 = false;
    for leg in legs.windows(2) {
        for k in 0..=100 {
            let t = k as f32 / 100.0;
            let p = at(
                leg[0].x + (leg[1].x - leg[0].x) * t,
                leg[0].z + (leg[1].z - leg[0].z) * t,
            );
            let c = map.cell_of(p);
            if c == goal {
                continue;
            }
            let w = map.with_group_at(&[1], map.centre(c)).unwrap();
            assert_ne!(
                w.compare_cell(c),
                ThreatLevel::Inferior,
                "unsafe cell {c:?}"
            );
            if c.col == 5 {
                assert_eq!(c.row, 9);
                crossed_column_5 = true;
            }
        }
    }
    assert!(crossed_column_5);
    // The legs are straightened: far fewer waypoints than grid cells walked (about 16).
    assert!(path.len() <= 5, "{path:?}");

    // Close the gap: no safe way.
    put_towers_in_column_5(&mut map, 8..10);
    assert_eq!(
        map.safe_path(&[1], at(150.0, 150.0), at(850.0, 150.0))
            .unwrap(),
        None
    );
    // A strong enough group walks straight through: 400 dps against the towers' 50 per cell.
    put(&mut map, 1, Side::Own, at(150.0, 150.0), 10.0, 400.0);
    let straight = map
        .safe_path(&[1], at(150.0, 150.0), at(850.0, 150.0))
        .unwrap()
        .unwrap();
    assert_eq!(straight, vec![at(850.0, 150.0)]);
    assert_eq!(
        map.safe_path(&[42], at(0.0, 0.0), at(1.0, 1.0)),
        Err(ThreatError::UnknownUnit(42))
    );
    // From a cell to itself: just the goal.
    assert_eq!(
        map.safe_path(&[1], at(150.0, 150.0), at(160.0, 160.0))
            .unwrap(),
        Some(vec![at(160.0, 160.0)])
    );
}

/// A host that shows a fixed set of units, enough to drive the threat map from events.
struct Host {
    frame: i32,
    units: HashMap<UnitId, UnitInfo>,
}

impl Game for Host {
    fn frame(&self) -> i32 {
        self.frame
    }
    fn team(&self) -> i32 {
        0
    }
    fn game_name(&self) -> String {
        "threat test".into()
    }
    fn economy(&self, _: Resource) -> Result<ResourceState, GameError> {
        Ok(ResourceState::default())
    }
    fn unit_defs(&self) -> Vec<UnitDef> {
        Vec::new()
    }
    fn map(&self) -> MapInfo {
        MapInfo::default()
    }
    fn own_units(&self) -> Vec<UnitInfo> {
        self.units
            .values()
            .filter(|u| u.team == 0)
            .cloned()
            .collect()
    }
    fn enemy_units(&self) -> Vec<UnitInfo> {
        self.units
            .values()
            .filter(|u| u.team != 0)
            .cloned()
            .collect()
    }
    fn unit(&self, id: UnitId) -> Option<UnitInfo> {
        self.units.get(&id).cloned()
    }
    fn find_build_site(&self, _: UnitDefId, _: Pos, _: f32) -> Option<Pos> {
        None
    }
    fn order(&mut self, unit: UnitId, _: Order) -> Result<(), GameError> {
        Err(GameError::UnknownUnit(unit))
    }
    fn say(&mut self, _: &str) {}
    fn data_dir(&self) -> Option<std::path::PathBuf> {
        None
    }
    fn option(&self, _: &str) -> Option<String> {
        None
    }
}

fn info(id: UnitId, def: Option<i32>, x: f32, z: f32, team: i32) -> UnitInfo {
    UnitInfo {
        id,
        def: def.map(UnitDefId),
        pos: at(x, z),
        health: 100.0,
        max_health: 100.0,
        build_progress: 1.0,
        team,
    }
}

#[test]
fn host_events_keep_the_map_current() {
    let tower = UnitDef {
        id: UnitDefId(2),
        ..with_laser(10.0, 20.0, 2.0)
    };
    let solar = UnitDef {
        id: UnitDefId(3),
        ..UnitDef::default()
    };
    let defs: std::collections::BTreeMap<_, _> =
        [(tower.id, tower), (solar.id, solar)].into_iter().collect();
    let radar_guess = gun(10.0, 3.0);
    let mut host = Host {
        frame: 0,
        units: HashMap::new(),
    };
    let mut map = map8();
    let value = |m: &ThreatMap, side, c, r| m.cell_value(side, cell(c, r));

    host.units.insert(1, info(1, Some(2), 150.0, 150.0, 0));
    host.units.insert(2, info(2, Some(3), 250.0, 150.0, 0));
    map.on_event(&host, &defs, &radar_guess, &Event::UnitFinished { unit: 1 });
    map.on_event(&host, &defs, &radar_guess, &Event::UnitFinished { unit: 2 });
    assert_eq!(value(&map, Side::Own, 1, 1), 10.0);
    assert!(!map.contains(2), "unarmed units are not kept");

    host.units.insert(7, info(7, Some(2), 650.0, 650.0, 1));
    host.units.insert(8, info(8, None, 50.0, 750.0, 1));
    map.on_event(
        &host,
        &defs,
        &radar_guess,
        &Event::EnemyEnterLos { enemy: 7 },
    );
    map.on_event(
        &host,
        &defs,
        &radar_guess,
        &Event::EnemyEnterRadar { enemy: 8 },
    );
    assert_eq!(value(&map, Side::Enemy, 6, 6), 10.0);
    assert_eq!(value(&map, Side::Enemy, 0, 7), 3.0);

    // The enemy tower moves (towers do not, but positions are polled), then drops out of sight.
    host.units.get_mut(&7).unwrap().pos = at(550.0, 650.0);
    host.frame = 300;
    map.refresh(&host, 1.0);
    assert_eq!(value(&map, Side::Enemy, 6, 6), 0.0);
    assert_eq!(value(&map, Side::Enemy, 5, 6), 10.0);
    host.units.remove(&7);
    map.on_event(
        &host,
        &defs,
        &radar_guess,
        &Event::EnemyLeaveLos { enemy: 7 },
    );
    assert_eq!(
        value(&map, Side::Enemy, 5, 6),
        10.0,
        "held at its last position"
    );
    host.frame = 300 + 30 * 120; // forget_secs later
    map.refresh(&host, 1.0);
    assert!(!map.contains(7));

    map.on_event(
        &host,
        &defs,
        &radar_guess,
        &Event::EnemyDestroyed {
            enemy: 8,
            attacker: None,
        },
    );
    map.on_event(
        &host,
        &defs,
        &radar_guess,
        &Event::UnitDestroyed {
            unit: 1,
            attacker: None,
        },
    );
    assert_eq!(map.unit_count(), 0);
    assert_eq!(map, map.recomputed());
    assert!(nonzero(&map, Side::Own).is_empty() && nonzero(&map, Side::Enemy).is_empty());
}

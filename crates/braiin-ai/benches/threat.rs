//! Threat-map cost with 500 units on a 64×64 grid over an 8192-elmo map: moving a unit (remove and
//! stamp again), a full rebuild, the 3×3 read, the comparison, a what-if comparison of a group of
//! 20 and a safe path across the map.

use braiin_ai::ai::threat::{Side, ThreatConfig, ThreatMap, ThreatWeapon};
use braiin_ai::game::Pos;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SIZE: f32 = 8192.0;

/// 250 units a side: raiders (range 180), assault units (300) and towers (430), as in the
/// simulator's attack scenarios. Ours in the western half, the enemy's in the eastern half.
fn populated() -> (ThreatMap, Vec<Pos>) {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut map = ThreatMap::new(SIZE, SIZE, 64, 64, ThreatConfig::default()).unwrap();
    let kinds = [(180.0, 25.0), (300.0, 45.0), (430.0, 60.0)];
    let mut spots = Vec::new();
    for id in 0..500 {
        let side = if id % 2 == 0 { Side::Own } else { Side::Enemy };
        let x0 = if side == Side::Own { 0.0 } else { SIZE / 2.0 };
        let pos = Pos::new(
            rng.random_range(x0..x0 + SIZE / 2.0),
            0.0,
            rng.random_range(0.0..SIZE),
        );
        let (range, dps) = kinds[id as usize % 3];
        map.set_unit(id, side, pos, &[ThreatWeapon { range, dps }])
            .unwrap();
        spots.push(Pos::new(
            rng.random_range(0.0..SIZE),
            0.0,
            rng.random_range(0.0..SIZE),
        ));
    }
    (map, spots)
}

fn bench(c: &mut Criterion) {
    let (map, spots) = populated();
    let mut g = c.benchmark_group("threat map 64x64, 500 units");

    let mut live = map.clone();
    let mut k = 0usize;
    g.bench_function("move one unit", |b| {
        b.iter(|| {
            k = (k + 1) % 500;
            live.move_unit(k as i32, spots[(k * 7) % 500]).unwrap();
        })
    });
    let mut live = map.clone();
    g.bench_function("move all 500 units", |b| {
        let mut round = 0usize;
        b.iter(|| {
            round += 1;
            for id in 0..500 {
                live.move_unit(id as i32, spots[(id + round) % 500])
                    .unwrap();
            }
        })
    });
    g.bench_function("full rebuild", |b| b.iter(|| black_box(map.recomputed())));
    g.bench_function("read (3x3 average)", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % 500;
            black_box(map.read(Side::Enemy, spots[i]))
        })
    });
    g.bench_function("compare", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % 500;
            black_box(map.compare(spots[i]))
        })
    });
    let group: Vec<i32> = (0..40).step_by(2).collect(); // 20 of our units
    g.bench_function("what-if compare, group of 20", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % 500;
            let w = map.with_group_at(&group, spots[i]).unwrap();
            black_box(w.compare(spots[i]))
        })
    });
    let group: Vec<i32> = (0..10).step_by(2).collect();
    g.bench_function("safe path across the map, group of 5", |b| {
        b.iter(|| {
            black_box(
                map.safe_path(
                    &group,
                    Pos::new(300.0, 0.0, 300.0),
                    Pos::new(7900.0, 0.0, 7900.0),
                )
                .unwrap(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! The parametrised state selector on the "magic boxes" of section 5.3.1: each decision offers a
//! varying number of boxes; the state of a box is (room state, box kind); the reward of opening a
//! box depends only on that. The selector learns values of 4 x 5 = 20 states and then picks the best
//! box among any number of candidates.

use braiin_learn::{ProductEncoder, StateSelector, TieBreak, Variable};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ROOMS: usize = 4;
const KINDS: usize = 5;

fn reward(room: usize, kind: usize) -> f64 {
    // Each room favours another kind of box.
    let distance = (kind as isize - room as isize).unsigned_abs() as f64;
    10.0 - 3.0 * distance + room as f64
}

#[test]
fn learns_to_open_the_best_box_among_any_number() {
    let encoder = ProductEncoder::new(
        "magic boxes",
        [Variable::new("room", ROOMS), Variable::new("kind", KINDS)],
    )
    .unwrap();
    let mut selector = StateSelector::new(encoder.state_count(), 0.0, 0.2, 0.3).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut candidates = Vec::new();
    for _ in 0..5000 {
        let room = rng.random_range(0..ROOMS);
        candidates.clear();
        for _ in 0..rng.random_range(1..9) {
            candidates.push(encoder.encode(&[room, rng.random_range(0..KINDS)]).unwrap());
        }
        let pick = selector.choose(&candidates, &mut rng).unwrap().unwrap();
        let values = encoder.decode(pick.state).unwrap();
        selector
            .update(pick.state, reward(values[0], values[1]))
            .unwrap();
    }
    assert_eq!(selector.state_count(), ROOMS * KINDS);

    // Greedy now: the best of the offered boxes, for sets of 1 to 1000 boxes.
    selector.set_epsilon(0.0);
    let selector = selector.with_tie_break(TieBreak::Lowest);
    for n in [1, 2, 5, 50, 1000] {
        for _ in 0..20 {
            let room = rng.random_range(0..ROOMS);
            let kinds: Vec<usize> = (0..n).map(|_| rng.random_range(0..KINDS)).collect();
            let states: Vec<usize> = kinds
                .iter()
                .map(|&k| encoder.encode(&[room, k]).unwrap())
                .collect();
            let pick = selector.choose(&states, &mut rng).unwrap().unwrap();
            let best = kinds
                .iter()
                .map(|&k| reward(room, k))
                .fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(
                reward(room, kinds[pick.candidate]),
                best,
                "room {room}, kinds {kinds:?}"
            );
            assert!(!pick.exploratory);
        }
    }
    assert_eq!(
        selector.table().state_count(),
        ROOMS * KINDS,
        "the table does not grow with the candidates"
    );
}

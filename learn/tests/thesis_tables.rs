//! The state counts of section 4.3 and Appendix A, reproduced by the encoders. The expected numbers
//! are the thesis' tables, read from its text.

use braiin_learn::concurrency::{
    approach1_states, approach2_states, approach3_states, approach4_upper_bound, calc_states,
    calc_states_list,
};
use braiin_learn::{Approach, ConcurrencyEncoder, ConcurrencyState};

/// Table 4.1: agents, then the state counts of approaches 1-4 for a = 3, i = 2, t = 3.
const TABLE_4_1: [(usize, [usize; 4]); 9] = [
    (2, [4, 10, 4, 4]),
    (3, [16, 100, 10, 7]),
    (4, [64, 1000, 20, 8]),
    (5, [256, 10000, 35, 8]),
    (6, [1024, 100000, 56, 8]),
    (7, [4096, 1000000, 84, 8]),
    (8, [16384, 10000000, 120, 8]),
    (9, [65536, 100000000, 165, 8]),
    (10, [262144, 1000000000, 220, 8]),
];

/// Table A.3: rows a = 0..=10, columns n = 0..=10.
const TABLE_A_3: [[usize; 11]; 11] = [
    [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1],
    [1, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10],
    [1, 1, 3, 6, 10, 15, 21, 28, 36, 45, 55],
    [1, 1, 4, 10, 20, 35, 56, 84, 120, 165, 220],
    [1, 1, 5, 15, 35, 70, 126, 210, 330, 495, 715],
    [1, 1, 6, 21, 56, 126, 252, 462, 792, 1287, 2002],
    [1, 1, 7, 28, 84, 210, 462, 924, 1716, 3003, 5005],
    [1, 1, 8, 36, 120, 330, 792, 1716, 3432, 6435, 11440],
    [1, 1, 9, 45, 165, 495, 1287, 3003, 6435, 12870, 24310],
    [1, 1, 10, 55, 220, 715, 2002, 5005, 11440, 24310, 48620],
    [1, 1, 11, 66, 286, 1001, 3003, 8008, 19448, 43758, 92378],
];

#[test]
fn table_4_1_state_counts() {
    let (a, i, t) = (3, 2, 3);
    for (n, expected) in TABLE_4_1 {
        let approaches = [
            Approach::Actions,
            Approach::Progress { intervals: t },
            Approach::Counts,
            Approach::CappedCounts { cap: i },
        ];
        let from_encoders: Vec<usize> = approaches
            .iter()
            .map(|&ap| ConcurrencyEncoder::new(ap, n, a).unwrap().state_count())
            .collect();
        assert_eq!(from_encoders, expected, "encoders, {n} agents");
        let from_formulas = [
            approach1_states(a, n).unwrap(),
            approach2_states(a, n, t).unwrap(),
            approach3_states(a, n).unwrap(),
            calc_states(a, Some(i), n),
        ];
        assert_eq!(
            from_formulas, expected,
            "Eq. 4.3.1-4.3.3 and calc-states, {n} agents"
        );
        assert!(
            expected[3] <= approach4_upper_bound(a, i).unwrap(),
            "Eq. 4.3.4 bounds approach 4"
        );
    }
    assert_eq!(
        ConcurrencyEncoder::new(Approach::None, 10, 3)
            .unwrap()
            .state_count(),
        1,
        "S0"
    );
}

#[test]
fn table_a_3_state_counts() {
    for (a, row) in TABLE_A_3.iter().enumerate() {
        for (n, &expected) in row.iter().enumerate() {
            assert_eq!(
                calc_states(a, None, n),
                expected,
                "Algorithm 3 at a={a} n={n}"
            );
            if n >= 1 {
                // Eq. 4.3.3 and the dense encoder hold for at least one agent; Algorithm 2 counts its
                // starting state even for n = 0, hence the column of ones.
                assert_eq!(
                    approach3_states(a, n).unwrap(),
                    expected,
                    "Eq. 4.3.3 at a={a} n={n}"
                );
                if a >= 1 {
                    let enc = ConcurrencyEncoder::new(Approach::Counts, n, a).unwrap();
                    assert_eq!(enc.state_count(), expected, "encoder at a={a} n={n}");
                }
            }
        }
    }
}

#[test]
fn table_a_1_states_of_calc_states_2_inf_3() {
    // #, action1, action2
    let table_a_1 = [[0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [0, 2]];
    let listed = calc_states_list(2, None, 3);
    assert_eq!(listed, table_a_1.map(|r| r.to_vec()).to_vec());
    // The dense encoder numbers the states in the same order.
    let enc = ConcurrencyEncoder::new(Approach::Counts, 3, 2).unwrap();
    for (k, row) in table_a_1.iter().enumerate() {
        assert_eq!(enc.encode_counts(row).unwrap(), k);
        assert_eq!(
            enc.decode(k).unwrap(),
            ConcurrencyState::Counts(row.to_vec())
        );
    }
    // Two other agents both on action 2 is row 6.
    assert_eq!(enc.encode([Some(1), Some(1)]).unwrap(), 5);
}

#[test]
fn table_a_2_states_of_calc_states_2_2_3() {
    let table_a_2 = [[0, 0], [1, 0], [0, 1], [1, 1]];
    let listed = calc_states_list(2, Some(2), 3);
    assert_eq!(listed, table_a_2.map(|r| r.to_vec()).to_vec());
    let enc = ConcurrencyEncoder::new(Approach::CappedCounts { cap: 2 }, 3, 2).unwrap();
    assert_eq!(enc.state_count(), 4);
    for (k, row) in table_a_2.iter().enumerate() {
        assert_eq!(
            enc.decode(k).unwrap(),
            ConcurrencyState::Counts(row.to_vec())
        );
    }
    // Both others on action 1: capped to "someone runs action 1", row 2.
    assert_eq!(enc.encode([Some(0), Some(0)]).unwrap(), 1);
    assert_eq!(enc.encode([Some(0), Some(1)]).unwrap(), 3);
    assert_eq!(enc.encode([None::<usize>, None]).unwrap(), 0);
}

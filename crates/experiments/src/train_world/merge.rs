//! Merging what the games of one batch learnt back into the shared tables.
//!
//! Every game of a batch starts from the same snapshot of a table and ends with its own copy. For
//! every entry (state, action) the merged value is
//!
//! - [`MergeRule::MeanChange`] (values): the snapshot plus the mean, over the games that changed
//!   the entry, of (the game's value − the snapshot's); entries no game changed keep the snapshot.
//!   The result is a convex combination of the games' values, so it never overshoots what any
//!   game learnt, and an entry only one game reached takes that game's value;
//! - [`MergeRule::Sequential`] (the builders' values): as if the games had been played one after
//!   another, each visit moving the entry by the learning rate `alpha` towards what the game saw
//!   there. A game that changed an entry `n` times moved it `1 − (1 − alpha)^n` of the way to its
//!   target, so the target is read back from the change; the merged value moves `1 − (1 −
//!   alpha)^N` of the way to the visit-weighted mean target, `N` the batch's visits. An entry
//!   each of 32 games visits once thus moves as in 32 games played in turn (the mean change moves
//!   it as in one), and an action's value soon forgets the table's starting value. A change made
//!   without a visit (by an eligibility trace) counts as one visit that reached its target;
//! - [`MergeRule::SumChange`] (visit counts): the snapshot plus the sum of the games' changes.
//!
//! The changes of an entry are sorted before they are added, so the merged table does not depend
//! on the order of the games, bit for bit. The games counted (`episodes`) are the snapshot's plus
//! what each game added to the count its own copy started from.

use braiin_learn::persist::SavedTable;
use braiin_learn::QTable;

/// How the games' changes of one entry are combined.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MergeRule {
    /// The snapshot plus the mean change over the games that changed the entry.
    MeanChange,
    /// The games as if played in turn, each visit moving the entry by this learning rate (needs
    /// each game's visits, [`GameTable::visits`]).
    Sequential(f64),
    /// The snapshot plus the sum of the changes.
    SumChange,
}

/// The merged values of one table: `snapshot` and each game's values, entry for entry (all the
/// same length).
///
/// # Panics
/// If a game's values are not as many as the snapshot's.
pub fn merge_values(snapshot: &[f64], games: &[&[f64]], rule: MergeRule) -> Vec<f64> {
    for g in games {
        assert_eq!(g.len(), snapshot.len(), "a game's table has another size");
    }
    let mut changes = Vec::with_capacity(games.len());
    snapshot
        .iter()
        .enumerate()
        .map(|(i, &base)| {
            changes.clear();
            changes.extend(games.iter().map(|g| g[i] - base).filter(|&d| d != 0.0));
            if changes.is_empty() {
                return base;
            }
            changes.sort_by(f64::total_cmp);
            let sum: f64 = changes.iter().sum();
            let mean = sum / changes.len() as f64;
            match rule {
                MergeRule::MeanChange => base + mean,
                // Without the games' visits (see `merge_values_in_turn`), as the mean change.
                MergeRule::Sequential(_) => base + mean,
                MergeRule::SumChange => base + sum,
            }
        })
        .collect()
}

/// One game's copy of a table: the games count it started from and the table it ended with.
#[derive(Clone, Copy, Debug)]
pub struct GameTable<'a> {
    pub start_episodes: u64,
    pub table: &'a SavedTable,
    /// How often the game visited each entry (for [`MergeRule::Sequential`]).
    pub visits: Option<&'a [f64]>,
}

/// The merged values of one table by [`MergeRule::Sequential`]: `games` are each game's values and
/// visits of every entry.
///
/// # Panics
/// If a game's values or visits are not as many as the snapshot's.
pub fn merge_values_in_turn(snapshot: &[f64], games: &[(&[f64], &[f64])], alpha: f64) -> Vec<f64> {
    for (values, visits) in games {
        assert_eq!(
            values.len(),
            snapshot.len(),
            "a game's table has another size"
        );
        assert_eq!(
            visits.len(),
            snapshot.len(),
            "a game's visits have another size"
        );
    }
    let keep = 1.0 - alpha;
    snapshot
        .iter()
        .enumerate()
        .map(|(i, &base)| {
            // (visits, target) of every game that changed the entry, in a fixed order
            let mut seen: Vec<(f64, f64)> = games
                .iter()
                .filter(|(values, _)| values[i] != base)
                .map(|(values, visits)| {
                    let n = visits[i].round().max(0.0);
                    let change = values[i] - base;
                    if n >= 1.0 {
                        (n, base + change / (1.0 - keep.powf(n)))
                    } else {
                        (1.0, values[i])
                    }
                })
                .collect();
            if seen.is_empty() {
                return base;
            }
            seen.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
            let total: f64 = seen.iter().map(|(n, _)| n).sum();
            let target = seen.iter().map(|(n, t)| n * t).sum::<f64>() / total;
            base + (1.0 - keep.powf(total)) * (target - base)
        })
        .collect()
}

/// The merged table: the snapshot's description and hyperparameters (the first game's without a
/// snapshot, when every value started at `fresh`, as the AI's fresh table of this kind does), values
/// by `rule`, and the games counted. `None` if there is neither a snapshot nor a game's table.
pub fn merge_tables(
    snapshot: Option<&SavedTable>,
    games: &[GameTable],
    rule: MergeRule,
    fresh: f64,
) -> Result<Option<SavedTable>, String> {
    let Some(base) = snapshot.or(games.first().map(|g| g.table)) else {
        return Ok(None);
    };
    let (states, actions) = (base.table.state_count(), base.table.action_count());
    for g in games {
        if g.table.encoder != base.encoder {
            return Err(format!(
                "a game's table was learnt for `{}`, the snapshot for `{}`",
                g.table.encoder.name, base.encoder.name
            ));
        }
        if (g.table.table.state_count(), g.table.table.action_count()) != (states, actions) {
            return Err("a game's table has another size than the snapshot".into());
        }
    }
    let fresh_values;
    let start: &[f64] = match snapshot {
        Some(s) => s.table.values(),
        None => {
            fresh_values = vec![fresh; states * actions];
            &fresh_values
        }
    };
    let merged = match rule {
        MergeRule::Sequential(alpha) => {
            let zeros = vec![0.0; start.len()];
            let games: Vec<(&[f64], &[f64])> = games
                .iter()
                .map(|g| (g.table.table.values(), g.visits.unwrap_or(&zeros)))
                .collect();
            merge_values_in_turn(start, &games, alpha)
        }
        _ => {
            let values: Vec<&[f64]> = games.iter().map(|g| g.table.table.values()).collect();
            merge_values(start, &values, rule)
        }
    };
    let table = QTable::from_values(states, actions, merged).map_err(|e| e.to_string())?;
    let added: u64 = games
        .iter()
        .map(|g| g.table.episodes.saturating_sub(g.start_episodes))
        .sum();
    let mut out = SavedTable::new(base.encoder.clone(), base.hyperparameters, table);
    out.episodes = snapshot.map_or(0, |s| s.episodes) + added;
    Ok(Some(out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use braiin_learn::{EncoderDescription, Hyperparameters};
    use proptest::prelude::*;

    fn saved(values: Vec<f64>, episodes: u64) -> SavedTable {
        let states = values.len() / 2;
        let encoder = EncoderDescription {
            name: "test".into(),
            variables: vec![braiin_learn::Variable::new("x", states)],
        };
        let mut s = SavedTable::new(
            encoder,
            Hyperparameters::default(),
            QTable::from_values(states, 2, values).unwrap(),
        );
        s.episodes = episodes;
        s
    }

    fn game(start_episodes: u64, table: &SavedTable) -> GameTable<'_> {
        GameTable {
            start_episodes,
            table,
            visits: None,
        }
    }

    #[test]
    fn merging_in_turn_moves_as_games_played_one_after_another() {
        let alpha = 0.1;
        let snapshot = [-600.0, -600.0, 0.0, 5.0];
        // Entry 0: 32 games each visited it once, one step towards -100; entry 1: two games
        // visited it 40 times each and learnt -100 and -200; entry 2: a trace moved it in one
        // game without a visit; entry 3: no game changed it.
        let step = -600.0 + alpha * (-100.0 - -600.0);
        let full = |t: f64| -600.0 + (1.0 - 0.9f64.powi(40)) * (t - -600.0);
        let games: Vec<([f64; 4], [f64; 4])> = (0..32)
            .map(|g| match g {
                0 => ([step, full(-100.0), 2.0, 5.0], [1.0, 40.0, 0.0, 0.0]),
                1 => ([step, full(-200.0), 0.0, 5.0], [1.0, 40.0, 0.0, 0.0]),
                _ => ([step, -600.0, 0.0, 5.0], [1.0, 0.0, 0.0, 0.0]),
            })
            .collect();
        let refs: Vec<(&[f64], &[f64])> = games
            .iter()
            .map(|(v, n)| (v.as_slice(), n.as_slice()))
            .collect();
        let merged = merge_values_in_turn(&snapshot, &refs, alpha);
        let in_turn = -100.0 + (-600.0 - -100.0) * (1.0f64 - alpha).powi(32);
        assert!((merged[0] - in_turn).abs() < 1e-9, "{merged:?}, {in_turn}");
        let both = -150.0 + (-600.0 - -150.0) * (1.0f64 - alpha).powi(80);
        assert!((merged[1] - both).abs() < 1e-6, "{merged:?}, {both}");
        assert!((merged[2] - 0.2).abs() < 1e-9, "{merged:?}");
        assert_eq!(merged[3], 5.0);
        // The mean change keeps most of the starting value.
        let values: Vec<&[f64]> = games.iter().map(|(v, _)| v.as_slice()).collect();
        assert_eq!(
            merge_values(&snapshot, &values, MergeRule::MeanChange)[0],
            step
        );
    }

    #[test]
    fn values_move_by_the_mean_change_of_the_games_that_changed_them() {
        let snapshot = [1.0, 2.0, 3.0, 4.0];
        let a = [3.0, 2.0, 3.0, 0.0];
        let b = [2.0, 2.0, 5.0, 4.0];
        let merged = merge_values(&snapshot, &[&a, &b], MergeRule::MeanChange);
        // Entry 0: both changed it, by +2 and +1; entry 1: none; entry 2 and 3: one game each.
        assert_eq!(merged, [2.5, 2.0, 5.0, 0.0]);
        let counts = merge_values(&snapshot, &[&a, &b], MergeRule::SumChange);
        assert_eq!(counts, [4.0, 2.0, 5.0, 0.0]);
    }

    #[test]
    fn no_games_or_unchanged_games_keep_the_snapshot() {
        let snapshot = [0.5, -1.0];
        assert_eq!(
            merge_values(&snapshot, &[], MergeRule::MeanChange),
            snapshot
        );
        let same = snapshot;
        for rule in [MergeRule::MeanChange, MergeRule::SumChange] {
            assert_eq!(merge_values(&snapshot, &[&same, &same], rule), snapshot);
        }
    }

    proptest! {
        #[test]
        fn the_order_of_the_games_does_not_matter(
            snapshot in proptest::collection::vec(-100.0f64..100.0, 6),
            games in proptest::collection::vec(proptest::collection::vec(
                prop_oneof![Just(None), (-1e3f64..1e3).prop_map(Some)], 6), 1..6),
            rotate in 0usize..6,
        ) {
            // A game leaves an entry at the snapshot's value (None) or changes it.
            let games: Vec<Vec<f64>> = games
                .iter()
                .map(|g| g.iter().zip(&snapshot).map(|(v, s)| v.unwrap_or(*s)).collect())
                .collect();
            let mut shuffled = games.clone();
            shuffled.reverse();
            let by = rotate % shuffled.len();
            shuffled.rotate_left(by);
            let a: Vec<&[f64]> = games.iter().map(|g| g.as_slice()).collect();
            let b: Vec<&[f64]> = shuffled.iter().map(|g| g.as_slice()).collect();
            for rule in [MergeRule::MeanChange, MergeRule::SumChange] {
                let x = merge_values(&snapshot, &a, rule);
                prop_assert_eq!(&x, &merge_values(&snapshot, &b, rule));
                prop_assert_eq!(&x, &merge_values(&snapshot, &a, rule), "deterministic");
            }
            // The mean stays within the games' values wherever a game changed the entry.
            let mean = merge_values(&snapshot, &a, MergeRule::MeanChange);
            for (i, m) in mean.iter().enumerate() {
                let changed: Vec<f64> =
                    a.iter().map(|g| g[i]).filter(|&v| v != snapshot[i]).collect();
                if changed.is_empty() {
                    prop_assert_eq!(*m, snapshot[i]);
                } else {
                    let lo = changed.iter().cloned().fold(f64::INFINITY, f64::min);
                    let hi = changed.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                    prop_assert!(*m >= lo - 1e-9 && *m <= hi + 1e-9, "{} not in [{}, {}]", m, lo, hi);
                }
            }
        }
    }

    #[test]
    fn tables_merge_values_and_count_the_games_each_added() {
        let snapshot = saved(vec![0.0, 1.0, 2.0, 3.0], 10);
        // Two games whose copies started from counts 10 and 11 (their place in the batch).
        let a = saved(vec![1.0, 1.0, 2.0, 3.0], 11);
        let b = saved(vec![3.0, 1.0, 2.0, 5.0], 12);
        let games = [game(10, &a), game(11, &b)];
        let merged = merge_tables(Some(&snapshot), &games, MergeRule::MeanChange, 0.0)
            .unwrap()
            .unwrap();
        assert_eq!(merged.table.values(), &[2.0, 1.0, 2.0, 5.0]);
        assert_eq!(merged.episodes, 12);
        assert_eq!(merged.encoder, snapshot.encoder);
        let reversed = [games[1], games[0]];
        assert_eq!(
            merge_tables(Some(&snapshot), &reversed, MergeRule::MeanChange, 0.0).unwrap(),
            Some(merged)
        );
    }

    #[test]
    fn without_a_snapshot_the_games_started_from_zeros() {
        let a = saved(vec![0.0, 4.0, 0.0, 0.0], 1);
        let b = saved(vec![0.0, 2.0, 0.0, 1.0], 1);
        let games = [game(0, &a), game(0, &b)];
        let merged = merge_tables(None, &games, MergeRule::SumChange, 0.0)
            .unwrap()
            .unwrap();
        assert_eq!(merged.table.values(), &[0.0, 6.0, 0.0, 1.0]);
        assert_eq!(merged.episodes, 2);
        assert_eq!(
            merge_tables(None, &[], MergeRule::SumChange, 0.0).unwrap(),
            None
        );
    }

    #[test]
    fn tables_of_another_layout_are_refused() {
        let snapshot = saved(vec![0.0; 4], 0);
        let other = saved(vec![0.0; 6], 1);
        let games = [game(0, &other)];
        assert!(merge_tables(Some(&snapshot), &games, MergeRule::MeanChange, 0.0).is_err());
    }
}

//! The exact optimal build order of the single-builder scenario (ch. 3), by dynamic programming.
//!
//! With one builder and every building finished between decisions, the world at a decision epoch is
//! fully described by the building counts and the two stocks (incomes follow from the counts), plus the
//! time so far. The episode is deterministic, so the optimum over all policies is the fastest action
//! sequence. The learners' state holds the counts only (ch. 3: labs 0-4, each resource building 0-19);
//! counts never decrease, so a sequence never revisits a count state and every sequence is realised by
//! some count-state policy - except sequences with more than 19 of a resource building, which would
//! have to repeat an action forever in the capped state. The optimum is therefore taken over sequences
//! with at most `caps` of each building: this is both the optimum over full-state policies restricted
//! to what the table can express, and exactly the best a count-state policy can reach.
//!
//! Search: labels (time, metal, energy) per count state, expanded level by level (one more building
//! per level). A label is dropped when another at the same counts is no later and holds no less of
//! either resource (the remaining time is non-increasing in the stocks and does not depend on the
//! clock), or when even building the remaining labs at full speed cannot beat the best found.

use braiin_sim::base::{BaseSim, Finished};
use braiin_sim::economy::Res;
use braiin_sim::scenario::{Build, Scenario};
use std::collections::HashMap;

/// The optimal build order and its time.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Optimum {
    /// Game seconds until the last lab is finished.
    pub time: f64,
    pub sequence: Vec<Build>,
    /// Labels expanded by the search (its cost).
    pub expanded: usize,
}

#[derive(Clone, Copy)]
struct Label {
    time: f64,
    stock: Res,
    parent: usize,
    action: Option<Build>,
}

/// Fastest sequence for one builder to finish `scenario.goal_labs` labs, with at most `caps[b]` of each
/// building (by [`Build::index`]; labs are capped by the goal anyway). `None` if no sequence finishes.
pub fn optimal_build(scenario: &Scenario, caps: [u32; 3]) -> Option<Optimum> {
    let goal = scenario.goal_labs as u32;
    let lab_floor = scenario.lab.build_time / scenario.builder_worker_time + scenario.travel_time;
    let mut arena: Vec<Label> = vec![Label {
        time: 0.0,
        stock: start_stock(scenario),
        parent: usize::MAX,
        action: None,
    }];
    let mut level: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
    level.insert([0, 0, 0], vec![0]);
    let mut best: Option<(f64, usize)> = upper_bound(scenario, caps).map(|(t, seq)| {
        // Record the heuristic sequence in the arena so it can be returned if nothing beats it.
        let mut p = 0;
        for b in seq {
            arena.push(Label {
                time: t,
                stock: Res::ZERO,
                parent: p,
                action: Some(b),
            });
            p = arena.len() - 1;
        }
        (t, p)
    });
    let mut expanded = 0;
    let mut out: Vec<Finished> = Vec::new();
    while !level.is_empty() {
        let mut next: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
        let mut keys: Vec<_> = level.keys().copied().collect();
        keys.sort_unstable();
        for counts in keys {
            for &li in &level[&counts] {
                let label = arena[li];
                let left = goal - counts[Build::Lab.index()];
                if let Some((bt, _)) = best {
                    if label.time + left as f64 * lab_floor >= bt - 1e-9 {
                        continue;
                    }
                }
                expanded += 1;
                for b in Build::ALL {
                    if counts[b.index()] >= caps[b.index()] && b != Build::Lab {
                        continue;
                    }
                    let mut sim = BaseSim::from_counts(scenario, 1, counts, label.stock);
                    let Ok(dt) = sim.build_now(0, b, &mut out) else {
                        continue;
                    };
                    let time = label.time + dt;
                    let mut c = counts;
                    c[b.index()] += 1;
                    let new = Label {
                        time,
                        stock: sim.economy.current(),
                        parent: li,
                        action: Some(b),
                    };
                    if c[Build::Lab.index()] >= goal {
                        if best.is_none_or_worse(time) {
                            arena.push(new);
                            best = Some((time, arena.len() - 1));
                        }
                        continue;
                    }
                    if let Some((bt, _)) = best {
                        if time + (goal - c[Build::Lab.index()]) as f64 * lab_floor >= bt - 1e-9 {
                            continue;
                        }
                    }
                    let front = next.entry(c).or_default();
                    if front.iter().any(|&o| dominates(&arena[o], &new)) {
                        continue;
                    }
                    front.retain(|&o| !dominates(&new, &arena[o]));
                    arena.push(new);
                    front.push(arena.len() - 1);
                }
            }
        }
        level = next;
    }
    let (time, mut i) = best?;
    let mut sequence = Vec::new();
    while let Some(b) = arena[i].action {
        sequence.push(b);
        i = arena[i].parent;
    }
    sequence.reverse();
    Some(Optimum {
        time,
        sequence,
        expanded,
    })
}

trait WorseThan {
    fn is_none_or_worse(&self, t: f64) -> bool;
}

impl WorseThan for Option<(f64, usize)> {
    fn is_none_or_worse(&self, t: f64) -> bool {
        self.map_or(true, |(b, _)| t < b)
    }
}

fn dominates(a: &Label, b: &Label) -> bool {
    a.time <= b.time && a.stock.metal >= b.stock.metal && a.stock.energy >= b.stock.energy
}

fn start_stock(s: &Scenario) -> Res {
    Res::new(
        s.start_metal.min(s.metal_storage),
        s.start_energy.min(s.energy_storage),
    )
}

/// A quick first bound: the best of "k extractors, j solars, then the labs".
fn upper_bound(scenario: &Scenario, caps: [u32; 3]) -> Option<(f64, Vec<Build>)> {
    let mut best: Option<(f64, Vec<Build>)> = None;
    for k in 0..=caps[Build::MetalExtractor.index()].min(12) {
        for j in 0..=caps[Build::Solar.index()].min(8) {
            let mut seq = vec![Build::MetalExtractor; k as usize];
            seq.extend(std::iter::repeat(Build::Solar).take(j as usize));
            seq.extend(std::iter::repeat(Build::Lab).take(scenario.goal_labs));
            if let Some(t) = sequence_time(scenario, &seq) {
                if best.as_ref().map_or(true, |(b, _)| t < *b) {
                    best = Some((t, seq));
                }
            }
        }
    }
    best
}

/// Time for one builder to carry out `seq` from the start of the scenario; `None` if it gets stuck.
pub fn sequence_time(scenario: &Scenario, seq: &[Build]) -> Option<f64> {
    let mut sim = BaseSim::with_builders(scenario, 1);
    let mut out = Vec::new();
    for &b in seq {
        sim.build_now(0, b, &mut out).ok()?;
    }
    Some(sim.time())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every sequence with at most `caps` resource buildings that ends with the goal-th lab.
    fn brute_force(sc: &Scenario, caps: [u32; 3]) -> f64 {
        fn go(
            sc: &Scenario,
            caps: [u32; 3],
            seq: &mut Vec<Build>,
            counts: [u32; 3],
            best: &mut f64,
        ) {
            if counts[Build::Lab.index()] as usize == sc.goal_labs {
                if let Some(t) = sequence_time(sc, seq) {
                    *best = best.min(t);
                }
                return;
            }
            for b in Build::ALL {
                if b != Build::Lab && counts[b.index()] >= caps[b.index()] {
                    continue;
                }
                let mut c = counts;
                c[b.index()] += 1;
                seq.push(b);
                go(sc, caps, seq, c, best);
                seq.pop();
            }
        }
        let mut best = f64::INFINITY;
        go(sc, caps, &mut Vec::new(), [0; 3], &mut best);
        best
    }

    #[test]
    fn dynamic_programming_matches_brute_force_on_small_goals() {
        for goal in 1..=2 {
            let sc = Scenario {
                goal_labs: goal,
                ..Scenario::ch3()
            };
            let caps = [4, 3, goal as u32];
            let opt = optimal_build(&sc, caps).unwrap();
            let brute = brute_force(&sc, caps);
            assert!(
                (opt.time - brute).abs() < 1e-9,
                "goal {goal}: {} vs {brute}",
                opt.time
            );
            assert_eq!(sequence_time(&sc, &opt.sequence), Some(opt.time));
        }
    }

    #[test]
    fn a_poor_start_makes_resource_buildings_worth_it() {
        // Little metal: building only labs is much slower than investing in extractors first.
        let sc = Scenario {
            goal_labs: 2,
            start_metal: 100.0,
            ..Scenario::ch3()
        };
        let opt = optimal_build(&sc, [19, 19, 2]).unwrap();
        let labs_only = sequence_time(&sc, &[Build::Lab, Build::Lab]).unwrap();
        assert!(opt.time < labs_only - 1.0, "{} vs {labs_only}", opt.time);
        assert!(opt.sequence.contains(&Build::MetalExtractor));
        assert_eq!(opt.sequence.iter().filter(|&&b| b == Build::Lab).count(), 2);
    }
}

//! Ch. 3: one builder learns to finish 4 labs as fast as possible (Fig. 3.3).
//!
//! State: building counts (labs 0..=goal, extractors and solars 0..=19, larger counts shown as 19).
//! Actions: extractor, solar, lab. Every algorithm gets the same terminal reward when the goal is
//! reached; the TRS variants also get −τ per action (τ in time steps of `reward.time_step` seconds).
//! One-step Q-learning with TRS uses γ = 1 by default: with γ < 1 it would minimise a discounted sum of
//! action durations instead of the build time (Eq. 3.3.2 assumes γ = 1).
//!
//! After every learning episode the greedy policy is played once (ties to the lowest action); it has
//! converged when its build time equals the exact optimum of [`crate::optimum`].

use crate::optimum::{optimal_build, Optimum};
use crate::report::plot::{line_chart, Chart, RefLine, Series};
use crate::{cell, mean_curve, progress, run_rng, smooth, thin, with_threads, write_csv, Spread};
use anyhow::{Context, Result};
use braiin_learn::{Agent, Hyperparameters, Learner, ProductEncoder, QTable, UpdateRule, Variable};
use braiin_sim::base::{BaseSim, Finished};
use braiin_sim::scenario::{Build, Scenario};
use rand::Rng;
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;

/// Counts of a resource building the state tells apart (0..=19).
pub const RESOURCE_LEVELS: usize = 20;

/// The four settings of Fig. 3.3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Algorithm {
    /// One-step Q-learning with time-based reward shaping.
    QTrs,
    /// Watkins' Q(lambda) with time-based reward shaping.
    QLambdaTrs,
    /// SMDP Q-learning (discount gamma^tau), terminal reward only.
    Smdpq,
    /// SMDP Q-learning with time-based reward shaping.
    SmdpqTrs,
}

impl Algorithm {
    pub const ALL: [Algorithm; 4] = [
        Algorithm::QTrs,
        Algorithm::QLambdaTrs,
        Algorithm::Smdpq,
        Algorithm::SmdpqTrs,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Algorithm::QTrs => "Q-learning + TRS",
            Algorithm::QLambdaTrs => "Q(lambda) + TRS",
            Algorithm::Smdpq => "SMDPQ",
            Algorithm::SmdpqTrs => "SMDPQ + TRS",
        }
    }

    pub fn key(self) -> &'static str {
        match self {
            Algorithm::QTrs => "q-trs",
            Algorithm::QLambdaTrs => "q-lambda-trs",
            Algorithm::Smdpq => "smdpq",
            Algorithm::SmdpqTrs => "smdpq-trs",
        }
    }
}

#[derive(Debug, Clone)]
pub struct Ch3Options {
    /// Independent runs per algorithm.
    pub seeds: u64,
    /// The first seed (runs use seed, seed+1, ...).
    pub seed: u64,
    /// Learning episodes per run.
    pub episodes: usize,
    /// Algorithms to run (comma-separated).
    pub algorithms: Vec<Algorithm>,
    pub params: Ch3Params,
    /// Scenario file (TOML or JSON) overriding the built-in ch. 3 scenario.
    pub scenario: Option<PathBuf>,
    /// Output directory for CSV, JSON and plots.
    pub out: PathBuf,
    pub run: crate::RunOptions,
    /// Game seconds per time step of the time penalty and of SMDP discounting (default: the
    /// scenario's `reward.time_step`).
    pub time_step: Option<f64>,
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.key())
    }
}

/// The learning constants (thesis: alpha 0.1, epsilon 0.1, gamma 0.9).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Ch3Params {
    pub alpha: f64,
    pub epsilon: f64,
    /// Discount per time step of the SMDPQ variants.
    pub gamma: f64,
    /// Discount per decision of one-step Q-learning and Q(lambda) with TRS.
    pub trs_gamma: f64,
    /// Trace decay of Q(lambda).
    pub lambda: f64,
    /// Reward when the goal is reached (the same for every terminal state).
    pub terminal_reward: f64,
}

impl Default for Ch3Params {
    fn default() -> Self {
        Ch3Params {
            alpha: 0.1,
            epsilon: 0.1,
            gamma: 0.9,
            trs_gamma: 1.0,
            lambda: 0.9,
            terminal_reward: 100.0,
        }
    }
}

impl Ch3Params {
    pub fn hyperparameters(&self, alg: Algorithm) -> Hyperparameters {
        let base = Hyperparameters {
            alpha: self.alpha,
            epsilon: self.epsilon,
            ..Hyperparameters::default()
        };
        match alg {
            Algorithm::QTrs => Hyperparameters {
                rule: UpdateRule::QLearning,
                gamma: self.trs_gamma,
                time_penalty: 1.0,
                ..base
            },
            // Q-TRS with eligibility traces.
            Algorithm::QLambdaTrs => Hyperparameters {
                lambda: self.lambda,
                ..self.hyperparameters(Algorithm::QTrs)
            },
            // SMDPQ-TRS learns as SMDPQ does: its time penalty is paid as −1 per time step, each
            // step discounted (see `step_penalty`), not as a lump −τ discounted by γ^τ, which
            // would make long actions look cheap.
            Algorithm::Smdpq | Algorithm::SmdpqTrs => Hyperparameters {
                rule: UpdateRule::Smdpq,
                gamma: self.gamma,
                time_penalty: 0.0,
                ..base
            },
        }
    }
}

/// The count-state encoder of ch. 3: labs 0..=goal, extractors and solars 0..=19.
pub fn encoder(scenario: &Scenario) -> Result<ProductEncoder> {
    Ok(ProductEncoder::new(
        "ch3 building counts",
        [
            Variable::new("labs", scenario.goal_labs + 1),
            Variable::new("extractors", RESOURCE_LEVELS),
            Variable::new("solars", RESOURCE_LEVELS),
        ],
    )?)
}

/// The encoder's state for the building counts.
#[inline]
pub fn count_state(enc: &ProductEncoder, built: [u32; 3], goal: usize) -> usize {
    let cap = RESOURCE_LEVELS as u32 - 1;
    let labs = (built[Build::Lab.index()] as usize).min(goal);
    let mex = built[Build::MetalExtractor.index()].min(cap) as usize;
    let solar = built[Build::Solar.index()].min(cap) as usize;
    // The values are in range by construction, so encoding cannot fail.
    enc.encode(&[labs, mex, solar]).unwrap_or(0)
}

/// What one run produced.
#[derive(Clone, Debug, PartialEq)]
pub struct Ch3Run {
    /// Build time of each learning episode (infinite when cut off).
    pub episode_time: Vec<f64>,
    /// Build time of the greedy policy after each episode (infinite when it never finishes).
    pub greedy_time: Vec<f64>,
    /// Decisions taken while learning.
    pub decisions: u64,
    pub table: QTable,
}

/// Longest learning episode, in decisions, before it is cut off (a policy can loop in a capped state).
pub const MAX_EPISODE_DECISIONS: usize = 2000;

/// One learning run of `alg` for `episodes` episodes (all of the experiment's measurements).
pub fn run_one(
    scenario: &Scenario,
    params: &Ch3Params,
    alg: Algorithm,
    episodes: usize,
    rng: &mut impl Rng,
) -> Result<Ch3Run> {
    run_one_with(scenario, params, alg, episodes, true, rng)
}

/// [`run_one`], optionally without playing the greedy policy after each episode (benchmarks).
pub fn run_one_with(
    scenario: &Scenario,
    params: &Ch3Params,
    alg: Algorithm,
    episodes: usize,
    eval_greedy: bool,
    rng: &mut impl Rng,
) -> Result<Ch3Run> {
    let enc = encoder(scenario)?;
    let table = QTable::new(enc.state_count(), Build::ALL.len(), 0.0)?;
    let mut learner = Learner::new(table, params.hyperparameters(alg))?;
    let mut agent = Agent::new();
    let mut sim = BaseSim::with_builders(scenario, 1);
    let mut out: Vec<Finished> = Vec::with_capacity(4);
    let step = scenario.reward.time_step;
    let goal = scenario.goal_labs;
    let mut res = Ch3Run {
        episode_time: Vec::with_capacity(episodes),
        greedy_time: Vec::with_capacity(episodes),
        decisions: 0,
        table: QTable::new(1, 1, 0.0)?,
    };
    for _ in 0..episodes {
        sim.reset();
        agent.abandon();
        let mut finished = false;
        for _ in 0..MAX_EPISODE_DECISIONS {
            let s = count_state(&enc, sim.built, goal);
            let a = learner.act(&mut agent, s, sim.time() / step, rng)?;
            res.decisions += 1;
            if sim.build_now(0, Build::from_index(a), &mut out).is_err() {
                break;
            }
            let t = sim.time() / step;
            if alg == Algorithm::SmdpqTrs {
                let start = agent.started_at().unwrap_or(t);
                learner.reward(&mut agent, step_penalty(params.gamma, t - start), start)?;
            }
            if sim.labs() as usize >= goal {
                learner.reward(&mut agent, params.terminal_reward, t)?;
                learner.complete_terminal(&mut agent, t)?;
                finished = true;
                break;
            }
            learner.complete(&mut agent, count_state(&enc, sim.built, goal), t)?;
        }
        res.episode_time
            .push(if finished { sim.time() } else { f64::INFINITY });
        if eval_greedy {
            res.greedy_time
                .push(greedy_time(scenario, &enc, learner.table(), &mut sim));
        }
    }
    res.table = learner.into_table();
    Ok(res)
}

/// The SMDP time penalty of an action lasting `tau` time steps: −1 per step, discounted to the start of
/// the action, −(1 + γ + … + γ^(τ−1)) = −(1 − γ^τ)/(1 − γ) (continuous τ; −τ when γ = 1). With it the
/// discounted return of a whole episode depends on its length only, so SMDPQ + TRS keeps SMDPQ's
/// time-optimal policy.
pub fn step_penalty(gamma: f64, tau: f64) -> f64 {
    -braiin_learn::discounted_duration(gamma, tau)
}

/// Build time of the greedy policy of `table` (ties to the lowest action); infinite if it never
/// finishes.
pub fn greedy_time(
    scenario: &Scenario,
    enc: &ProductEncoder,
    table: &QTable,
    sim: &mut BaseSim,
) -> f64 {
    greedy_sequence(scenario, enc, table, sim).map_or(f64::INFINITY, |(t, _)| t)
}

/// The greedy policy's build order and time; `None` if it does not reach the goal.
pub fn greedy_sequence(
    scenario: &Scenario,
    enc: &ProductEncoder,
    table: &QTable,
    sim: &mut BaseSim,
) -> Option<(f64, Vec<Build>)> {
    sim.reset();
    let mut out = Vec::with_capacity(4);
    let mut seq = Vec::new();
    // A count-state policy visits each count state at most once unless it loops in a capped state.
    let limit = scenario.goal_labs + 2 * RESOURCE_LEVELS;
    while seq.len() <= limit {
        let s = count_state(enc, sim.built, scenario.goal_labs);
        let b = Build::from_index(table.greedy(s));
        sim.build_now(0, b, &mut out).ok()?;
        seq.push(b);
        if sim.labs() as usize >= scenario.goal_labs {
            return Some((sim.time(), seq));
        }
    }
    None
}

/// Episodes (1-based) until the greedy build time first equals the optimum, and until it equals it
/// from then on to the end of the run.
pub fn convergence(greedy: &[f64], optimum: f64) -> (Option<usize>, Option<usize>) {
    let hit = |t: f64| (t - optimum).abs() <= 1e-6 * optimum.max(1.0);
    let first = greedy.iter().position(|&t| hit(t)).map(|i| i + 1);
    let keep = match greedy.iter().rposition(|&t| !hit(t)) {
        None if !greedy.is_empty() => Some(1),
        None => None,
        Some(i) if i + 1 < greedy.len() => Some(i + 2),
        Some(_) => None,
    };
    (first, keep)
}

/// Summary of one algorithm over its seeds.
#[derive(Clone, Debug, Serialize)]
pub struct AlgorithmSummary {
    pub algorithm: Algorithm,
    pub label: &'static str,
    pub seeds: usize,
    /// Runs whose greedy policy reached the optimum at least once / kept it to the end.
    pub reached: usize,
    pub kept: usize,
    /// Episodes until the greedy policy first reached the optimum (runs that reached it).
    pub first_optimal: Option<Spread>,
    /// Episodes after which the greedy policy stayed optimal to the end (runs that kept it).
    pub keeps_optimal: Option<Spread>,
    /// Greedy build time at the end of the runs, game seconds.
    pub final_greedy_time: Option<Spread>,
    pub per_seed_first: Vec<Option<usize>>,
    pub per_seed_keep: Vec<Option<usize>>,
    pub decisions: u64,
}

/// The whole experiment's result.
#[derive(Clone, Debug, Serialize)]
pub struct Ch3Summary {
    pub optimal_time: f64,
    pub optimal_sequence: String,
    /// The optimum is over count-state policies (at most 19 of each resource building); see
    /// `sim/src/experiments/optimum.rs`.
    pub optimum_over: &'static str,
    pub episodes: usize,
    pub params: Ch3Params,
    pub algorithms: Vec<AlgorithmSummary>,
    /// Thesis (Fig. 3.3 and §3.4.2): episodes to converge.
    pub thesis_reference: ThesisCh3,
}

#[derive(Clone, Debug, Serialize)]
pub struct ThesisCh3 {
    pub q_trs_episodes: u32,
    pub smdpq_episodes: u32,
}

/// The optimum of a ch. 3 scenario over count-state policies.
pub fn optimum(scenario: &Scenario) -> Option<Optimum> {
    let cap = RESOURCE_LEVELS as u32 - 1;
    optimal_build(scenario, [cap, cap, scenario.goal_labs as u32])
}

/// All runs of the experiment, in (algorithm, seed) order, on `threads` threads.
pub fn run_all(
    scenario: &Scenario,
    params: &Ch3Params,
    algorithms: &[Algorithm],
    seeds: std::ops::Range<u64>,
    episodes: usize,
    threads: usize,
    bar: Option<&indicatif::ProgressBar>,
) -> Result<Vec<(Algorithm, u64, Ch3Run)>> {
    let jobs: Vec<(Algorithm, u64)> = algorithms
        .iter()
        .flat_map(|&a| seeds.clone().map(move |s| (a, s)))
        .collect();
    with_threads(threads, || {
        jobs.par_iter()
            .map(|&(alg, seed)| {
                let mut rng = run_rng(seed, alg as u64);
                let r = run_one(scenario, params, alg, episodes, &mut rng)?;
                if let Some(b) = bar {
                    b.inc(episodes as u64);
                }
                Ok((alg, seed, r))
            })
            .collect::<Result<Vec<_>>>()
    })?
}

pub fn run(args: &Ch3Options) -> Result<()> {
    let mut scenario = match &args.scenario {
        Some(p) => Scenario::load(p, &Scenario::ch3())?,
        None => Scenario::ch3(),
    };
    if let Some(t) = args.time_step {
        scenario.reward.time_step = t;
        scenario.validate()?;
    }
    if args.seeds == 0 || args.episodes == 0 {
        anyhow::bail!("--seeds and --episodes must be at least 1");
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let opt = optimum(&scenario).context("no build order reaches the goal in this scenario")?;
    let bar = progress(
        args.seeds * args.episodes as u64 * args.algorithms.len() as u64,
        "ch3",
    );
    let runs = run_all(
        &scenario,
        &args.params,
        &args.algorithms,
        args.seed..args.seed + args.seeds,
        args.episodes,
        args.run.threads,
        Some(&bar),
    )?;
    bar.finish_and_clear();
    let summary = summarise(&scenario, args, &opt, &runs);
    write_outputs(args, &opt, &runs, &summary)?;
    if args.run.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_table(&summary);
        eprintln!("wrote {}", args.out.display());
    }
    Ok(())
}

fn summarise(
    scenario: &Scenario,
    args: &Ch3Options,
    opt: &Optimum,
    runs: &[(Algorithm, u64, Ch3Run)],
) -> Ch3Summary {
    let _ = scenario;
    let algorithms = args
        .algorithms
        .iter()
        .map(|&alg| {
            let mine: Vec<&Ch3Run> = runs.iter().filter(|r| r.0 == alg).map(|r| &r.2).collect();
            let conv: Vec<(Option<usize>, Option<usize>)> = mine
                .iter()
                .map(|r| convergence(&r.greedy_time, opt.time))
                .collect();
            let firsts: Vec<f64> = conv.iter().filter_map(|c| c.0).map(|x| x as f64).collect();
            let keeps: Vec<f64> = conv.iter().filter_map(|c| c.1).map(|x| x as f64).collect();
            let finals: Vec<f64> = mine
                .iter()
                .filter_map(|r| r.greedy_time.last().copied())
                .collect();
            AlgorithmSummary {
                algorithm: alg,
                label: alg.label(),
                seeds: mine.len(),
                reached: firsts.len(),
                kept: keeps.len(),
                first_optimal: Spread::of(&firsts),
                keeps_optimal: Spread::of(&keeps),
                final_greedy_time: Spread::of(&finals),
                per_seed_first: conv.iter().map(|c| c.0).collect(),
                per_seed_keep: conv.iter().map(|c| c.1).collect(),
                decisions: mine.iter().map(|r| r.decisions).sum(),
            }
        })
        .collect();
    Ch3Summary {
        optimal_time: opt.time,
        optimal_sequence: opt.sequence.iter().map(|b| b.letter()).collect(),
        optimum_over: "count-state policies (labs 0-4, extractors and solars 0-19)",
        episodes: args.episodes,
        params: args.params,
        algorithms,
        thesis_reference: ThesisCh3 {
            q_trs_episodes: 700,
            smdpq_episodes: 22_000,
        },
    }
}

fn write_outputs(
    args: &Ch3Options,
    opt: &Optimum,
    runs: &[(Algorithm, u64, Ch3Run)],
    summary: &Ch3Summary,
) -> Result<()> {
    // Curves: per algorithm the mean over seeds of the episode reward (−build time), smoothed.
    let mut series = Vec::new();
    let mut columns: Vec<Vec<f64>> = Vec::new();
    let mut greedy_cols: Vec<Vec<f64>> = Vec::new();
    for &alg in &args.algorithms {
        let rewards: Vec<Vec<f64>> = runs
            .iter()
            .filter(|r| r.0 == alg)
            .map(|r| {
                r.2.episode_time
                    .iter()
                    .map(|&t| if t.is_finite() { -t } else { f64::NAN })
                    .collect()
            })
            .collect();
        let refs: Vec<&[f64]> = rewards.iter().map(|v| v.as_slice()).collect();
        let mean = mean_curve(&refs);
        let curve = smooth(&mean, args.run.smoothing);
        let greedy: Vec<Vec<f64>> = runs
            .iter()
            .filter(|r| r.0 == alg)
            .map(|r| r.2.greedy_time.clone())
            .collect();
        let grefs: Vec<&[f64]> = greedy.iter().map(|v| v.as_slice()).collect();
        let share: Vec<f64> = (0..args.episodes)
            .map(|i| {
                grefs
                    .iter()
                    .filter(|g| (g[i] - opt.time).abs() <= 1e-6 * opt.time)
                    .count() as f64
                    / grefs.len() as f64
            })
            .collect();
        series.push(Series {
            name: alg.label().into(),
            points: thin(&curve, 2000),
        });
        columns.push(curve);
        greedy_cols.push(share);
    }
    let mut header = vec!["episode".to_string()];
    for &a in &args.algorithms {
        header.push(format!("{}_reward_smoothed", a.key()));
        header.push(format!("{}_greedy_optimal_share", a.key()));
    }
    // At most 10,000 rows: every k-th episode of long runs.
    let every = args.episodes.div_ceil(10_000).max(1);
    let rows: Vec<Vec<String>> = (0..args.episodes)
        .filter(|e| e % every == every - 1 || every == 1)
        .map(|i| {
            let mut r = vec![(i + 1).to_string()];
            for (c, g) in columns.iter().zip(&greedy_cols) {
                r.push(format!("{:.3}", c[i]));
                r.push(format!("{:.2}", g[i]));
            }
            r
        })
        .collect();
    let hdr: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(&args.out.join("curves.csv"), &hdr, &rows)?;
    let srows: Vec<Vec<String>> = summary
        .algorithms
        .iter()
        .map(|a| {
            vec![
                a.algorithm.key().into(),
                a.seeds.to_string(),
                a.reached.to_string(),
                a.kept.to_string(),
                cell(a.first_optimal.map(|s| s.median)),
                cell(a.first_optimal.map(|s| s.min)),
                cell(a.first_optimal.map(|s| s.max)),
                cell(a.keeps_optimal.map(|s| s.median)),
                cell(a.keeps_optimal.map(|s| s.min)),
                cell(a.keeps_optimal.map(|s| s.max)),
                cell(a.final_greedy_time.map(|s| s.median)),
                format!("{}", summary.optimal_time),
            ]
        })
        .collect();
    write_csv(
        &args.out.join("summary.csv"),
        &[
            "algorithm",
            "seeds",
            "reached",
            "kept",
            "first_optimal_median",
            "first_optimal_min",
            "first_optimal_max",
            "keeps_optimal_median",
            "keeps_optimal_min",
            "keeps_optimal_max",
            "final_greedy_time_median",
            "optimal_time",
        ],
        &srows,
    )?;
    std::fs::write(
        args.out.join("summary.json"),
        serde_json::to_string_pretty(summary)?,
    )?;
    let lines = [RefLine {
        name: format!("optimum (-{:.1} s)", opt.time),
        y: -opt.time,
    }];
    line_chart(
        &args.out.join("ch3"),
        &Chart {
            title: "Ch. 3: one builder, 4 labs (mean over seeds, smoothed 0.02)",
            x_label: "episode",
            y_label: "reward = -build time (s)",
            series: &series,
            lines: &lines,
        },
    )?;
    Ok(())
}

fn print_table(s: &Ch3Summary) {
    println!(
        "optimal build time {:.2} s ({}), {} episodes per run",
        s.optimal_time, s.optimal_sequence, s.episodes
    );
    println!(
        "{:<18} {:>7} {:>7} {:>12} {:>12} {:>12}",
        "algorithm", "reached", "kept", "first (med)", "keeps (med)", "final time"
    );
    for a in &s.algorithms {
        let f = |x: Option<Spread>| x.map_or("-".to_string(), |s| format!("{:.0}", s.median));
        println!(
            "{:<18} {:>4}/{:<2} {:>4}/{:<2} {:>12} {:>12} {:>12}",
            a.label,
            a.reached,
            a.seeds,
            a.kept,
            a.seeds,
            f(a.first_optimal),
            f(a.keeps_optimal),
            a.final_greedy_time
                .map_or("-".to_string(), |s| format!("{:.2}", s.median))
        );
    }
    println!(
        "thesis: Q-learning+TRS ~{} episodes, SMDPQ ~{}",
        s.thesis_reference.q_trs_episodes, s.thesis_reference.smdpq_episodes
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convergence_finds_first_and_keep() {
        let g = [5.0, 1.0, 2.0, 1.0, 1.0];
        assert_eq!(convergence(&g, 1.0), (Some(2), Some(4)));
        assert_eq!(convergence(&[2.0, 2.0], 1.0), (None, None));
        assert_eq!(convergence(&[1.0, 1.0], 1.0), (Some(1), Some(1)));
        assert_eq!(convergence(&[1.0, 2.0], 1.0), (Some(1), None));
    }
}

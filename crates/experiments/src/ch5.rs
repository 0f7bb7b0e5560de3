//! `braiin experiment ch5`: train the attack selector on randomised layouts, then show what it
//! learned on the layouts of Fig. 5.7 and 5.8.
//!
//! Training runs in batches: the choices of a batch are made with the table as it stands before the
//! batch, the batch's attacks are fought in parallel, and the updates are applied in episode order.
//! Every episode draws from its own seeded stream, so results depend on the seed only, not on the
//! number of threads.

use anyhow::{Context, Result};
use braiin_ai::ai::attack::{AttackFeatures, AttackLearner, AttackStateConfig, AttackStateSpace};
use braiin_ai::ai::threat::ThreatLevel;
use braiin_sim::battle::fight::{run_attack, BattleConfig};
use braiin_sim::battle::layout::{figure_5_7, figure_5_8, random_layout, Layout};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;

/// Options of `braiin experiment ch5` (the command line's flags, in `braiin-cli`).
#[derive(Debug, Clone)]
pub struct Ch5Options {
    /// Training attacks (one episode each).
    pub episodes: usize,
    pub seed: u64,
    /// Learning rate of the state values.
    pub alpha: f64,
    /// Exploration rate while training.
    pub epsilon: f64,
    /// Attacks fought per candidate group of each figure layout to measure its actual mean reward.
    pub eval_runs: usize,
    /// Write the learned table here (`.json` or `.postcard`), in the AI's table format.
    pub save: Option<PathBuf>,
    /// Print the report as JSON on stdout.
    pub json: bool,
    /// Worker threads (0: all cores). Results do not depend on it.
    pub threads: usize,
}

impl Default for Ch5Options {
    fn default() -> Self {
        Ch5Options {
            episodes: 40_000,
            seed: 1,
            alpha: 0.05,
            epsilon: 0.3,
            eval_runs: 400,
            save: None,
            json: false,
            threads: 0,
        }
    }
}

/// Episodes whose choices share one table state.
const BATCH: usize = 64;

/// The report of the experiment.
#[derive(Clone, Debug, Serialize)]
pub struct Ch5Report {
    pub episodes: usize,
    pub seed: u64,
    pub alpha: f64,
    pub epsilon: f64,
    pub states: usize,
    /// States learned from at least once.
    pub states_visited: usize,
    /// Mean training reward of the first and the last 10% of the episodes.
    pub mean_reward_first_tenth: f64,
    pub mean_reward_last_tenth: f64,
    pub layouts: Vec<LayoutReport>,
}

#[derive(Clone, Debug, Serialize)]
pub struct LayoutReport {
    pub layout: String,
    pub candidates: Vec<CandidateReport>,
    /// The group the trained selector picks (greedy).
    pub choice: String,
    /// The group the thesis expects to be picked.
    pub expected: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct CandidateReport {
    pub group: String,
    pub buildings: usize,
    pub distance: f32,
    pub features: AttackFeatures,
    pub state: usize,
    /// The learned value of the candidate's state.
    pub learned_value: f64,
    /// Training updates of that state.
    pub visits: u64,
    /// Mean Algorithm-1 reward of actually attacking this group in this layout.
    pub measured_reward: f64,
    pub thesis_value: f64,
}

/// The stream of one episode: a function of the seed and the episode number only.
fn episode_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// Train a fresh selector; returns it, the visit count of each state and the training rewards.
pub fn train(args: &Ch5Options) -> Result<(AttackLearner, Vec<u64>, Vec<f64>)> {
    let space = AttackStateSpace::new(AttackStateConfig::default())?;
    let mut learner = AttackLearner::new(space, 0.0, args.alpha, args.epsilon)?;
    let mut visits = vec![0u64; learner.space().state_count()];
    let mut rewards = Vec::with_capacity(args.episodes);
    let config = BattleConfig::default();
    let bar = indicatif::ProgressBar::new(args.episodes as u64);
    let mut episode = 0usize;
    while episode < args.episodes {
        let batch = BATCH.min(args.episodes - episode);
        let mut jobs = Vec::with_capacity(batch);
        for e in episode..episode + batch {
            let mut rng = episode_rng(args.seed, e as u64);
            let layout = random_layout(&mut rng);
            let groups = layout.candidate_groups();
            let map = layout.threat_map();
            let choice = layout
                .with_attack_group(|g| learner.choose(&map, g, &groups, layout.start, &mut rng))?;
            let choice = choice.context("random layouts always hold building groups")?;
            jobs.push((layout, groups[choice.group].clone(), choice.state, rng));
        }
        let outcomes: Vec<(usize, f64)> = jobs
            .into_par_iter()
            .map(|(layout, group, state, mut rng)| {
                (state, run_attack(&layout, &group, &config, &mut rng).reward)
            })
            .collect();
        for (state, reward) in outcomes {
            learner.learn(state, reward)?;
            visits[state] += 1;
            rewards.push(reward);
        }
        episode += batch;
        bar.set_position(episode as u64);
    }
    bar.finish_and_clear();
    Ok((learner, visits, rewards))
}

/// Learned values, visits and measured rewards of every candidate of a layout.
pub fn evaluate(
    learner: &AttackLearner,
    visits: &[u64],
    layout: &Layout,
    thesis: &[(&str, f64)],
    expected: &str,
    runs: usize,
    seed: u64,
) -> Result<LayoutReport> {
    let map = layout.threat_map();
    let groups = layout.candidate_groups();
    let (_, group_pos, _) = layout.attack_group();
    let states = layout.with_attack_group(|g| {
        learner
            .space()
            .candidate_states(&map, g, &groups, layout.start)
    })?;
    let config = BattleConfig::default();
    let mut candidates = Vec::new();
    for (k, (group, (features, state))) in groups.iter().zip(states).enumerate() {
        let name = layout.group_name(group);
        let total: f64 = (0..runs)
            .into_par_iter()
            .map(|r| {
                let mut rng = episode_rng(seed ^ 0x5eed_f165, (k * runs + r) as u64);
                run_attack(layout, group, &config, &mut rng).reward
            })
            .sum();
        candidates.push(CandidateReport {
            thesis_value: thesis
                .iter()
                .find(|(n, _)| *n == name)
                .map_or(f64::NAN, |&(_, v)| v),
            group: name,
            buildings: group.len(),
            distance: group_pos.distance_2d(group.centre),
            features,
            state,
            learned_value: learner.value(state)?,
            visits: visits[state],
            measured_reward: total / runs.max(1) as f64,
        });
    }
    let best = candidates
        .iter()
        .max_by(|a, b| a.learned_value.total_cmp(&b.learned_value))
        .map(|c| c.group.clone())
        .unwrap_or_default();
    Ok(LayoutReport {
        layout: layout.name.clone(),
        candidates,
        choice: best,
        expected: expected.into(),
    })
}

/// Train, evaluate both figure layouts, and report.
pub fn experiment(args: &Ch5Options) -> Result<Ch5Report> {
    // A table that cannot be saved should fail now, not after the training.
    if let Some(path) = &args.save {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => std::path::Path::new("."),
        };
        anyhow::ensure!(
            dir.is_dir(),
            "cannot save the attack table to {}: {} is not a directory",
            path.display(),
            dir.display()
        );
    }
    let (learner, visits, rewards) = train(args)?;
    let tenth = (rewards.len() / 10).max(1);
    let mean = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len().max(1) as f64;
    let layouts = vec![
        evaluate(
            &learner,
            &visits,
            &figure_5_7(),
            &[
                ("top left", 33.0),
                ("top right", 25.0),
                ("bottom left", 11.0),
            ],
            "top left",
            args.eval_runs,
            args.seed,
        )?,
        evaluate(
            &learner,
            &visits,
            &figure_5_8(),
            &[
                ("top right", 33.0),
                ("top left", 80.0),
                ("bottom left", 100.0),
            ],
            "bottom left",
            args.eval_runs,
            args.seed,
        )?,
    ];
    if let Some(path) = &args.save {
        learner
            .save(path)
            .with_context(|| format!("saving the attack table to {}", path.display()))?;
    }
    Ok(Ch5Report {
        episodes: args.episodes,
        seed: args.seed,
        alpha: args.alpha,
        epsilon: args.epsilon,
        states: learner.space().state_count(),
        states_visited: visits.iter().filter(|&&v| v > 0).count(),
        mean_reward_first_tenth: mean(&rewards[..tenth.min(rewards.len())]),
        mean_reward_last_tenth: mean(&rewards[rewards.len().saturating_sub(tenth)..]),
        layouts,
    })
}

fn level(l: ThreatLevel) -> &'static str {
    match l {
        ThreatLevel::NoEnemyThreat => "none",
        ThreatLevel::Inferior => "inferior",
        ThreatLevel::Equal => "equal",
        ThreatLevel::Superior => "superior",
    }
}

/// The command: run and print (text or JSON).
pub fn run(args: &Ch5Options) -> Result<()> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .context("starting the thread pool")?;
    let report = pool.install(|| experiment(args))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "ch5: {} training attacks (seed {}, alpha {}, epsilon {}), {} of {} states visited; mean reward {:.1} in the first tenth, {:.1} in the last",
        report.episodes,
        report.seed,
        report.alpha,
        report.epsilon,
        report.states_visited,
        report.states,
        report.mean_reward_first_tenth,
        report.mean_reward_last_tenth
    );
    for l in &report.layouts {
        println!(
            "\n{}: picks {} (thesis: {})",
            l.layout, l.choice, l.expected
        );
        println!(
            "  {:<12} {:>5} {:>8} {:>9} {:>9} {:>6} {:>8} {:>8} {:>7}",
            "group",
            "size",
            "distance",
            "at group",
            "at start",
            "state",
            "learned",
            "measured",
            "thesis"
        );
        for c in &l.candidates {
            println!(
                "  {:<12} {:>5} {:>8.0} {:>9} {:>9} {:>6} {:>8.1} {:>8.1} {:>7.0}   ({} updates)",
                c.group,
                c.buildings,
                c.distance,
                level(c.features.influence_at_group),
                level(c.features.influence_at_start),
                c.state,
                c.learned_value,
                c.measured_reward,
                c.thesis_value,
                c.visits
            );
        }
    }
    Ok(())
}

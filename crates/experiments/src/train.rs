//! `braiin train`: learns a builders' table offline, in the event-driven simulator (ch. 4's economy
//! state with the thesis' economy reward, [`TrainModel`]). The simulator has no enemy, so its table
//! is not the in-game AI's: that one learns whole games (`braiin train-world`).
//!
//! Writes into the output directory: `builders.bin` (the table, `braiin_learn::persist` format),
//! `curves.csv`, `train.svg`/`train.png` (team reward per episode, smoothed), `policy.html` (one
//! greedy episode, each builder's actions over time) and `summary.json`.

use crate::ch4::{Episode, EpisodeRules, Termination};
use crate::report::plot::{line_chart, Chart, Series};
use crate::tables::TrainModel;
/// The most builders the AI's state counts (the default of `braiin train --builders`).
pub use crate::tables::MAX_COUNTED_BUILDERS;
use crate::{progress, smooth, thin, write_csv};
use anyhow::{Context, Result};
use braiin_learn::persist::{self, SavedTable};
use braiin_learn::{Hyperparameters, Learner};
use braiin_sim::scenario::Scenario;
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Learning episodes (each: the builders build the goal's labs).
    pub episodes: usize,
    /// Builders in the simulated team.
    pub builders: usize,
    pub seed: u64,
    /// Scenario file (TOML or JSON) overriding the built-in ch. 4 scenario.
    pub scenario: Option<PathBuf>,
    /// Exponential smoothing factor of the plotted curve.
    pub smoothing: f64,
}

#[derive(Debug, Serialize)]
pub struct TrainSummary {
    pub episodes: usize,
    pub builders: usize,
    pub states: usize,
    pub decisions: u64,
    pub seconds: f64,
    /// Mean team reward of the first and last 5% of episodes.
    pub first_reward: f64,
    pub final_reward: f64,
    /// The greedy policy at the end: time to the goal-th lab and its team reward.
    pub greedy_goal_time: f64,
    pub greedy_reward: f64,
    pub table: PathBuf,
}

pub fn run(args: &TrainOptions) -> Result<()> {
    let summary = train(args, true)?;
    println!(
        "trained {} episodes in {:.1} s; team reward {:.1} -> {:.1}; greedy: goal after {:.1} s",
        summary.episodes,
        summary.seconds,
        summary.first_reward,
        summary.final_reward,
        summary.greedy_goal_time
    );
    println!(
        "table {}, plots and policy page in {}",
        summary.table.display(),
        args.out.display()
    );
    Ok(())
}

/// Trains and writes everything; `show_progress` draws the progress bar.
pub fn train(args: &TrainOptions, show_progress: bool) -> Result<TrainSummary> {
    if args.episodes == 0 {
        anyhow::bail!("--episodes must be at least 1");
    }
    let base = Scenario::ch4(args.builders);
    let mut scenario = match &args.scenario {
        Some(p) => Scenario::load(p, &base)?,
        None => base,
    };
    scenario.builders = args.builders;
    scenario.validate()?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let model = TrainModel::standard();
    // The AI's settings, except that the time penalty (per game second) is paid step by step,
    // discounted like any SMDP reward: paid as one lump discounted by gamma^tau it would make long,
    // starved actions look cheaper than short ones (tau * gamma^tau falls beyond 1/ln(1/gamma) s).
    let ai_hp = TrainModel::hyperparameters();
    let hp = Hyperparameters {
        time_penalty: 0.0,
        ..ai_hp
    };
    let mut learner = Learner::new(model.empty_table(), hp)?;
    let rules = EpisodeRules {
        termination: Termination::Cont,
        goal: scenario.goal_labs,
        time_step: 1.0,
        time_factor: ai_hp.time_penalty,
        gamma: hp.gamma,
        step_penalty: true,
    };
    let mut rng = crate::run_rng(args.seed, 0);
    let mut ep = Episode::new(&scenario);
    let bar = if show_progress {
        progress(args.episodes as u64, "train")
    } else {
        indicatif::ProgressBar::hidden()
    };
    let started = std::time::Instant::now();
    let mut rewards = Vec::with_capacity(args.episodes);
    let mut times = Vec::with_capacity(args.episodes);
    let mut decisions = 0;
    for i in 0..args.episodes {
        let o = ep.run(&model, &mut learner, &rules, &mut rng, true, false)?;
        decisions += o.decisions;
        rewards.push(o.reward);
        times.push(o.goal_time);
        if i % 500 == 499 {
            bar.inc(500);
        }
    }
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    let greedy = ep.run(&model, &mut learner, &rules, &mut rng, false, true)?;
    let table_path = args.out.join("builders.bin");
    let mut saved = SavedTable::new(model.description(), hp, learner.table().clone());
    saved.episodes = args.episodes as u64;
    persist::save(&table_path, &saved)
        .with_context(|| format!("saving {}", table_path.display()))?;
    write_curves(&args.out, &rewards, &times, args.smoothing)?;
    let title = format!(
        "{} builders, greedy policy after {} episodes (tau_cont)",
        args.builders, args.episodes
    );
    crate::report::policy::write_page(
        &args.out.join("policy.html"),
        &title,
        &greedy,
        args.builders,
        scenario.goal_labs,
    )?;
    let tail = (args.episodes / 20).max(1);
    let mean = |v: &[f64]| {
        let f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        f.iter().sum::<f64>() / f.len().max(1) as f64
    };
    let summary = TrainSummary {
        episodes: args.episodes,
        builders: args.builders,
        states: model.description().state_count().unwrap_or(0),
        decisions,
        seconds,
        first_reward: mean(&rewards[..tail]),
        final_reward: mean(&rewards[rewards.len() - tail..]),
        greedy_goal_time: greedy.goal_time,
        greedy_reward: greedy.reward,
        table: table_path,
    };
    std::fs::write(
        args.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?,
    )?;
    Ok(summary)
}

fn write_curves(out: &Path, rewards: &[f64], times: &[f64], smoothing: f64) -> Result<()> {
    let fill = |v: &[f64]| {
        let mut last = v.iter().copied().find(|x| x.is_finite()).unwrap_or(0.0);
        v.iter()
            .map(|&x| {
                if x.is_finite() {
                    last = x
                }
                last
            })
            .collect::<Vec<f64>>()
    };
    let r = smooth(&fill(rewards), smoothing);
    let t = smooth(&fill(times), smoothing);
    let rows: Vec<Vec<String>> = (0..rewards.len())
        .map(|i| {
            vec![
                (i + 1).to_string(),
                format!("{:.3}", rewards[i]),
                format!("{:.3}", r[i]),
                format!("{:.3}", times[i]),
                format!("{:.3}", t[i]),
            ]
        })
        .collect();
    write_csv(
        &out.join("curves.csv"),
        &[
            "episode",
            "team_reward",
            "team_reward_smoothed",
            "goal_time",
            "goal_time_smoothed",
        ],
        &rows,
    )?;
    episode_chart(
        &out.join("train"),
        "braiin train: builders sharing one table (reward per episode)",
        "team reward",
        "team reward (smoothed 0.02)",
        &r,
    )?;
    episode_chart(
        &out.join("train_time"),
        "braiin train: time to finish the labs",
        "game seconds",
        "seconds to the last lab (smoothed 0.02)",
        &t,
    )?;
    Ok(())
}

/// A chart of one smoothed curve over the episodes (`stem`.svg and .png).
fn episode_chart(stem: &Path, title: &str, y_label: &str, name: &str, curve: &[f64]) -> Result<()> {
    let series = [Series {
        name: name.into(),
        points: thin(curve, 2000),
    }];
    line_chart(
        stem,
        &Chart {
            title,
            x_label: "episode",
            y_label,
            series: &series,
            lines: &[],
        },
    )?;
    Ok(())
}

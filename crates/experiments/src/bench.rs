//! `braiin bench`: learning speed in the event-driven simulator, measured on one core.
//!
//! - decisions per second for ch. 3 (Q-learning + TRS, one builder; learning only, no greedy replay);
//! - decisions per second for ch. 4 with 5 and 10 builders (approach 3, τ_all and τ_cont);
//! - the wall time of a 10-builder 5,000,000-episode ch. 4 run (approach 3, τ_all, as §4.5.6):
//!   estimated from a shorter run, or measured in full with `--full-run`.

use crate::ch3::{run_one_with, Algorithm, Ch3Params};
use crate::ch4::{run_setting, ApproachName, Ch4Params, Setting, Termination};
use crate::run_rng;
use anyhow::Result;
use braiin_sim::scenario::Scenario;
use serde::Serialize;
use std::time::Instant;

#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// Seconds to spend on each decision-rate measurement (at least).
    pub seconds: f64,
    /// Episodes of the 10-builder run the 5M-episode time is estimated from.
    pub sample_episodes: usize,
    /// Run the full 10-builder 5,000,000-episode ch. 4 run and time it (long).
    pub full_run: bool,
    /// Print JSON.
    pub json: bool,
}

#[derive(Debug, Serialize)]
pub struct Rate {
    pub what: String,
    pub decisions: u64,
    pub episodes: u64,
    pub seconds: f64,
    pub decisions_per_second: f64,
}

#[derive(Debug, Serialize)]
pub struct BenchReport {
    pub rates: Vec<Rate>,
    /// Wall time of a 10-builder 5M-episode ch. 4 run, seconds (measured or estimated).
    pub ten_builders_5m_episodes_seconds: f64,
    pub ten_builders_5m_measured: bool,
    pub ten_builders_episodes_timed: u64,
}

fn ch3_rate(seconds: f64) -> Result<Rate> {
    let sc = Scenario::ch3();
    let params = Ch3Params::default();
    let mut rng = run_rng(1, 0);
    let (mut decisions, mut episodes) = (0u64, 0u64);
    let t0 = Instant::now();
    while t0.elapsed().as_secs_f64() < seconds {
        let r = run_one_with(&sc, &params, Algorithm::QTrs, 20_000, false, &mut rng)?;
        decisions += r.decisions;
        episodes += 20_000;
    }
    let s = t0.elapsed().as_secs_f64();
    Ok(Rate {
        what: "ch3 Q-learning+TRS, 1 builder".into(),
        decisions,
        episodes,
        seconds: s,
        decisions_per_second: decisions as f64 / s,
    })
}

/// The benchmarks' ch. 4 setting: approach S3, time factor 1.
fn s3_setting(builders: usize, termination: Termination) -> Setting {
    Setting {
        builders,
        approach: ApproachName::S3,
        termination,
        time_factor: 1.0,
    }
}

fn ch4_rate(builders: usize, termination: Termination, seconds: f64) -> Result<Rate> {
    let sc = Scenario::ch4(builders);
    let setting = s3_setting(builders, termination);
    let params = Ch4Params::default();
    let mut rng = run_rng(1, 0);
    let (mut decisions, mut episodes) = (0u64, 0u64);
    let t0 = Instant::now();
    while t0.elapsed().as_secs_f64() < seconds {
        let r = run_setting(&sc, &setting, &params, 2_000, &mut rng, |_| {})?;
        decisions += r.decisions;
        episodes += 2_000;
    }
    let s = t0.elapsed().as_secs_f64();
    Ok(Rate {
        what: format!("ch4 S3 x{builders} tau_{}", termination.key()),
        decisions,
        episodes,
        seconds: s,
        decisions_per_second: decisions as f64 / s,
    })
}

pub fn run(args: &BenchOptions) -> Result<()> {
    let mut rates = vec![ch3_rate(args.seconds)?];
    for b in [5, 10] {
        for t in [Termination::All, Termination::Cont] {
            rates.push(ch4_rate(b, t, args.seconds)?);
        }
    }
    let episodes = if args.full_run {
        5_000_000
    } else {
        args.sample_episodes.max(1)
    };
    let sc = Scenario::ch4(10);
    let setting = s3_setting(10, Termination::All);
    let params = Ch4Params::default();
    let mut rng = run_rng(1, 0);
    let bar = crate::progress(episodes as u64, "10 builders");
    let t0 = Instant::now();
    run_setting(&sc, &setting, &params, episodes, &mut rng, |e| {
        if e % 1000 == 999 {
            bar.inc(1000);
        }
    })?;
    bar.finish_and_clear();
    let s = t0.elapsed().as_secs_f64();
    let report = BenchReport {
        rates,
        ten_builders_5m_episodes_seconds: s * 5_000_000.0 / episodes as f64,
        ten_builders_5m_measured: args.full_run,
        ten_builders_episodes_timed: episodes as u64,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("one core each:");
        for r in &report.rates {
            println!(
                "  {:<32} {:>12.0} decisions/s  ({} decisions, {} episodes, {:.1} s)",
                r.what, r.decisions_per_second, r.decisions, r.episodes, r.seconds
            );
        }
        println!(
            "10-builder 5,000,000-episode ch4 run (S3, tau_all): {:.0} s = {:.1} min ({}, from {} episodes)",
            report.ten_builders_5m_episodes_seconds,
            report.ten_builders_5m_episodes_seconds / 60.0,
            if args.full_run { "measured" } else { "estimated" },
            episodes
        );
    }
    Ok(())
}

//! The thesis' experiments and brAIIn's offline training, on the simulators of `braiin-sim`, with
//! their reports.
//!
//! - [`ch3`]: one builder, time-based reward shaping against SMDPQ, measured against the exact
//!   optimum of [`optimum`];
//! - [`ch4`]: identical builders sharing one table, concurrency state approaches, task termination;
//! - [`ch5`]: the attack selector trained on random battles;
//! - [`train`]: the builders' table for the AI (`braiin train`); [`train_world`]: the whole AI over
//!   many frame-stepped games (`braiin train-world`); [`bench`]: learning speed;
//! - [`report`]: CSV, plots, policy pages, Q-table views.

#![forbid(unsafe_code)]

pub mod bench;
pub mod ch3;
pub mod ch4;
pub mod ch5;
pub mod optimum;
pub mod report;
pub mod tables;
pub mod train;
pub mod train_world;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::io::Write;
use std::path::Path;

/// The rng of one run: a pure function of the user's seed and the run's place in the experiment, so a
/// run's result never depends on which thread ran it or in what order.
pub fn run_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// Exponential smoothing `s += factor * (x - s)`, starting at the first value (Fig. 3.3 uses 0.02).
pub fn smooth(xs: &[f64], factor: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(xs.len());
    let mut s = match xs.first() {
        Some(&x) => x,
        None => return out,
    };
    for &x in xs {
        s += factor * (x - s);
        out.push(s);
    }
    out
}

/// Element-wise mean of equally long curves.
pub fn mean_curve(curves: &[&[f64]]) -> Vec<f64> {
    let n = curves.iter().map(|c| c.len()).min().unwrap_or(0);
    (0..n)
        .map(|i| curves.iter().map(|c| c[i]).sum::<f64>() / curves.len() as f64)
        .collect()
}

/// At most `max` points of a curve for plotting: the means of equal buckets of episodes, at each
/// bucket's last episode (1-based); a mean, not a sample, so the plot does not alias.
pub fn thin(curve: &[f64], max: usize) -> Vec<(f64, f64)> {
    let step = curve.len().div_ceil(max.max(1)).max(1);
    curve
        .chunks(step)
        .enumerate()
        .map(|(k, c)| {
            (
                (k * step + c.len()) as f64,
                c.iter().sum::<f64>() / c.len() as f64,
            )
        })
        .collect()
}

/// Median and range of some numbers (`None` if there are none).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Spread {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(values: &[f64]) -> Option<Spread> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        };
        Some(Spread {
            median,
            min: v[0],
            max: v[n - 1],
        })
    }
}

/// A progress bar over `total` episodes (hidden when stderr is not a terminal).
pub fn progress(total: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} episodes ({eta})",
        )
        .expect("a valid template"),
    );
    bar.set_message(what.to_string());
    bar
}

/// Writes a CSV file: a header line and rows of already formatted cells.
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<String>]) -> Result<()> {
    let mut f = std::io::BufWriter::new(
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?,
    );
    writeln!(f, "{}", header.join(","))?;
    for r in rows {
        writeln!(f, "{}", r.join(","))?;
    }
    f.flush()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// Formats an optional number for a CSV cell (empty when missing).
pub fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| format!("{x}"))
}

/// How a learning experiment of ch. 3 or 4 runs and reports, beyond what it learns.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Print the summary as JSON on stdout.
    pub json: bool,
    /// Worker threads (0: all cores). Results do not depend on it.
    pub threads: usize,
    /// Exponential smoothing factor of the plotted curves.
    pub smoothing: f64,
}

/// Runs `f` on a thread pool of `threads` threads (0: all cores).
pub fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> Result<T> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the thread pool")?;
    Ok(pool.install(f))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothing_follows_a_step() {
        let s = smooth(&[0.0, 10.0, 10.0], 0.5);
        assert_eq!(s, vec![0.0, 5.0, 7.5]);
    }

    #[test]
    fn spread_is_median_and_range() {
        let s = Spread::of(&[3.0, 1.0, f64::INFINITY, 2.0, 10.0]).unwrap();
        assert_eq!((s.median, s.min, s.max), (2.5, 1.0, 10.0));
        assert!(Spread::of(&[]).is_none());
    }

    #[test]
    fn thinning_averages_buckets() {
        let c: Vec<f64> = (0..1000).map(f64::from).collect();
        let p = thin(&c, 100);
        assert_eq!(p.len(), 100);
        assert_eq!(p[0], (10.0, 4.5));
        assert_eq!(*p.last().unwrap(), (1000.0, 994.5));
        assert_eq!(thin(&c[..3], 100), vec![(1.0, 0.0), (2.0, 1.0), (3.0, 2.0)]);
    }
}

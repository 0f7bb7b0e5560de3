//! The ch. 4 experiment itself: its parameters, runs over settings and seeds, convergence, and the
//! CSV, JSON and plots it writes.

use super::*;

/// Hyperparameters of the ch. 4 learners.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Ch4Params {
    pub alpha: f64,
    pub epsilon: f64,
    /// Discount per time step (SMDP).
    pub gamma: f64,
}

impl Default for Ch4Params {
    /// The thesis' constants (the command line's defaults): alpha 0.1, epsilon 0.1, gamma 0.99.
    fn default() -> Self {
        Ch4Params {
            alpha: 0.1,
            epsilon: 0.1,
            gamma: 0.99,
        }
    }
}

impl Ch4Params {
    pub fn hyperparameters(&self) -> Hyperparameters {
        Hyperparameters {
            rule: UpdateRule::Smdpq,
            alpha: self.alpha,
            epsilon: self.epsilon,
            gamma: self.gamma,
            time_penalty: 0.0,
            ..Hyperparameters::default()
        }
    }
}

#[derive(Debug, Clone)]
pub struct Ch4Options {
    /// Builder counts (comma-separated).
    pub builders: Vec<usize>,
    /// Concurrency approaches (comma-separated).
    pub approaches: Vec<ApproachName>,
    /// Task termination strategies (comma-separated).
    pub terminations: Vec<Termination>,
    /// Time factors (comma-separated, e.g. 1,0.2,0.1).
    pub time_factors: Vec<f64>,
    /// Learning episodes per run.
    pub episodes: usize,
    /// Runs per setting (curves are averaged).
    pub seeds: u64,
    pub seed: u64,
    pub params: Ch4Params,
    /// Settings whose table would hold more values than this are skipped (memory).
    pub max_table: usize,
    /// Scenario file (TOML or JSON) overriding the built-in ch. 4 scenario.
    pub scenario: Option<PathBuf>,
    pub out: PathBuf,
    pub run: crate::RunOptions,
    /// Convergence band, as a share of the curve's rise.
    pub band: f64,
    /// Also save each setting's learnt table (first seed) under `<out>/tables/` for `braiin policy`
    /// and `braiin qtable`.
    pub save_tables: bool,
}

/// One run's curve and final table.
pub struct Ch4Run {
    pub rewards: Vec<f64>,
    pub goal_times: Vec<f64>,
    pub decisions: u64,
    pub table: QTable,
}

/// One learning run of a setting.
pub fn run_setting(
    base: &Scenario,
    setting: &Setting,
    params: &Ch4Params,
    episodes: usize,
    rng: &mut impl Rng,
    mut on_episode: impl FnMut(usize),
) -> Result<Ch4Run> {
    let scenario = Scenario {
        builders: setting.builders,
        ..base.clone()
    };
    let model = EconomyModel::new(&scenario, setting.approach, setting.builders)?;
    let table = QTable::new(model.state_count(), Build::ALL.len(), 0.0)?;
    let mut learner = Learner::new(table, params.hyperparameters())?;
    let rules = EpisodeRules {
        termination: setting.termination,
        goal: scenario.goal_labs,
        time_step: scenario.reward.time_step,
        time_factor: setting.time_factor,
        gamma: params.gamma,
        step_penalty: true,
    };
    let mut ep = Episode::new(&scenario);
    let mut rewards = Vec::with_capacity(episodes);
    let mut goal_times = Vec::with_capacity(episodes);
    let mut decisions = 0;
    for i in 0..episodes {
        let o = ep.run(&model, &mut learner, &rules, rng, true, false)?;
        decisions += o.decisions;
        rewards.push(o.reward);
        goal_times.push(o.goal_time);
        on_episode(i);
    }
    Ok(Ch4Run {
        rewards,
        goal_times,
        decisions,
        table: learner.into_table(),
    })
}

/// First episode (1-based) from which the trailing moving average of the rewards (over `window`
/// episodes) stays within `band` × its rise of its final level (the mean of the last 5% of episodes);
/// `None` if it never settles. Cut-off episodes (NaN) count as the previous episode.
pub fn converged_at(raw: &[f64], window: usize, band: f64) -> Option<usize> {
    let filled = fill_nan(raw);
    if filled.is_empty() {
        return None;
    }
    let tail = (filled.len() / 20).max(1);
    let fin = filled[filled.len() - tail..].iter().sum::<f64>() / tail as f64;
    let w = window.clamp(1, filled.len());
    let mut avg = Vec::with_capacity(filled.len());
    let mut sum = 0.0;
    for (i, &x) in filled.iter().enumerate() {
        sum += x;
        if i >= w {
            sum -= filled[i - w];
        }
        avg.push(sum / (i + 1).min(w) as f64);
    }
    let rise = (fin - avg[0]).abs().max(1e-9);
    let tol = band * rise;
    // The average only means something once its window is full.
    let last_out = avg
        .iter()
        .enumerate()
        .rposition(|(i, &a)| i + 1 < w || (a - fin).abs() > tol);
    match last_out {
        None => Some(1),
        Some(i) if i + 1 < avg.len() => Some(i + 2),
        Some(_) => None,
    }
}

/// The moving-average window of the convergence rule: 2% of the episodes, at least 50.
pub fn convergence_window(episodes: usize) -> usize {
    (episodes / 50).max(50)
}

/// Summary of one setting.
#[derive(Clone, Debug, Serialize)]
pub struct SettingSummary {
    pub setting: Setting,
    pub states: usize,
    /// Mean over runs of the runs-to-converge of each run (`None` if any run did not settle).
    pub runs_to_converge: Option<f64>,
    pub per_seed_converge: Vec<Option<usize>>,
    /// Mean team reward of the last 5% of episodes (mean over runs).
    pub final_reward: f64,
    /// Mean time to the goal-th lab over the last 5% of episodes, game seconds.
    pub final_goal_time: f64,
    pub decisions: u64,
    /// Why the setting was not run.
    pub skipped: Option<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Ch4Summary {
    pub episodes: usize,
    pub seeds: u64,
    pub params: Ch4Params,
    pub convergence_rule: String,
    pub settings: Vec<SettingSummary>,
    /// §4.5.6: approach 3 converges after 100,000 runs (2 agents) and 5,000,000 (10) with τ_all, and
    /// 20,000 and 600,000 with τ_cont.
    pub thesis_reference: Vec<(String, u64)>,
}

pub fn run(args: &Ch4Options) -> Result<()> {
    let base = match &args.scenario {
        Some(p) => Scenario::load(p, &Scenario::ch4(2))?,
        None => Scenario::ch4(2),
    };
    if args.episodes == 0 || args.seeds == 0 {
        anyhow::bail!("--episodes and --seeds must be at least 1");
    }
    for &b in &args.builders {
        if !(1..=16).contains(&b) {
            anyhow::bail!("--builders must be within 1..=16 (got {b})");
        }
    }
    for &f in &args.time_factors {
        if !(f.is_finite() && f >= 0.0) {
            anyhow::bail!("time factors must be finite and >= 0 (got {f})");
        }
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let mut settings = Vec::new();
    for &builders in &args.builders {
        for &approach in &args.approaches {
            for &termination in &args.terminations {
                for &time_factor in &args.time_factors {
                    settings.push(Setting {
                        builders,
                        approach,
                        termination,
                        time_factor,
                    });
                }
            }
        }
    }
    // Size check first, so too large settings are reported, not run.
    let sizes: Vec<Result<usize, String>> = settings
        .iter()
        .map(|s| {
            let sc = Scenario {
                builders: s.builders,
                ..base.clone()
            };
            match EconomyModel::new(&sc, s.approach, s.builders) {
                Ok(m) if m.state_count().saturating_mul(3) <= args.max_table => Ok(m.state_count()),
                Ok(m) => Err(format!(
                    "{} states x 3 actions exceed --max-table {}",
                    m.state_count(),
                    args.max_table
                )),
                Err(e) => Err(e.to_string()),
            }
        })
        .collect();
    let runnable: Vec<(usize, u64)> = settings
        .iter()
        .enumerate()
        .filter(|(i, _)| sizes[*i].is_ok())
        .flat_map(|(i, _)| (0..args.seeds).map(move |k| (i, k)))
        .collect();
    let bar = progress(runnable.len() as u64 * args.episodes as u64, "ch4");
    let results: Vec<((usize, u64), Ch4Run)> = with_threads(args.run.threads, || {
        runnable
            .par_iter()
            .map(|&(i, k)| {
                let mut rng = run_rng(args.seed + k, i as u64);
                let r = run_setting(
                    &base,
                    &settings[i],
                    &args.params,
                    args.episodes,
                    &mut rng,
                    |e| {
                        if e % 1000 == 999 {
                            bar.inc(1000);
                        }
                    },
                )?;
                Ok(((i, k), r))
            })
            .collect::<Result<Vec<_>>>()
    })??;
    bar.finish_and_clear();
    let mut summaries = Vec::new();
    let mut curves: Vec<Option<Vec<f64>>> = vec![None; settings.len()];
    for (i, s) in settings.iter().enumerate() {
        let mine: Vec<&Ch4Run> = results
            .iter()
            .filter(|r| r.0 .0 == i)
            .map(|r| &r.1)
            .collect();
        if let Err(why) = &sizes[i] {
            summaries.push(SettingSummary {
                setting: *s,
                states: 0,
                runs_to_converge: None,
                per_seed_converge: vec![],
                final_reward: f64::NAN,
                final_goal_time: f64::NAN,
                decisions: 0,
                skipped: Some(why.clone()),
            });
            continue;
        }
        let per_seed: Vec<Option<usize>> = mine
            .iter()
            .map(|r| converged_at(&r.rewards, convergence_window(args.episodes), args.band))
            .collect();
        let tail = (args.episodes / 20).max(1);
        let tail_mean = |v: &[f64]| {
            let t: Vec<f64> = v[v.len() - tail..]
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .collect();
            t.iter().sum::<f64>() / t.len().max(1) as f64
        };
        let rewards: Vec<Vec<f64>> = mine.iter().map(|r| fill_nan(&r.rewards)).collect();
        let refs: Vec<&[f64]> = rewards.iter().map(|v| v.as_slice()).collect();
        curves[i] = Some(smooth(&mean_curve(&refs), args.run.smoothing));
        summaries.push(SettingSummary {
            setting: *s,
            states: *sizes[i].as_ref().unwrap_or(&0),
            runs_to_converge: if per_seed.iter().all(Option::is_some) {
                Some(per_seed.iter().flatten().sum::<usize>() as f64 / per_seed.len() as f64)
            } else {
                None
            },
            per_seed_converge: per_seed,
            final_reward: mine.iter().map(|r| tail_mean(&r.rewards)).sum::<f64>()
                / mine.len() as f64,
            final_goal_time: mine.iter().map(|r| tail_mean(&r.goal_times)).sum::<f64>()
                / mine.len() as f64,
            decisions: mine.iter().map(|r| r.decisions).sum(),
            skipped: None,
        });
    }
    write_outputs(args, &settings, &curves, &summaries)?;
    if args.save_tables {
        let dir = args.out.join("tables");
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        for ((i, k), r) in &results {
            if *k != 0 {
                continue;
            }
            let s = &settings[*i];
            let sc = Scenario {
                builders: s.builders,
                ..base.clone()
            };
            let model = EconomyModel::new(&sc, s.approach, s.builders)?;
            let mut saved = braiin_learn::SavedTable::new(
                model.encoder.description(),
                args.params.hyperparameters(),
                r.table.clone(),
            );
            saved.episodes = args.episodes as u64;
            let path = dir.join(format!("{}.bin", s.file_stem()));
            braiin_learn::persist::save(&path, &saved)
                .with_context(|| format!("saving {}", path.display()))?;
        }
    }
    let summary = Ch4Summary {
        episodes: args.episodes,
        seeds: args.seeds,
        params: args.params,
        convergence_rule: format!(
            "first episode from which the moving average of the team reward over {} episodes stays within \
             {}% of its rise of its final level (mean reward of the last 5% of episodes)",
            convergence_window(args.episodes),
            args.band * 100.0
        ),
        settings: summaries,
        thesis_reference: vec![
            ("S3x2 all".into(), 100_000),
            ("S3x10 all".into(), 5_000_000),
            ("S3x2 cont".into(), 20_000),
            ("S3x10 cont".into(), 600_000),
        ],
    };
    std::fs::write(
        args.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?,
    )?;
    if args.run.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "{:<22} {:>9} {:>12} {:>12} {:>12}",
            "setting", "states", "converged", "final rew.", "goal time"
        );
        for s in &summary.settings {
            match &s.skipped {
                Some(why) => println!("{:<22} skipped: {why}", s.setting.name()),
                None => println!(
                    "{:<22} {:>9} {:>12} {:>12.1} {:>12.1}",
                    s.setting.name(),
                    s.states,
                    s.runs_to_converge.map_or("-".into(), |x| format!("{x:.0}")),
                    s.final_reward,
                    s.final_goal_time
                ),
            }
        }
        eprintln!("wrote {}", args.out.display());
    }
    Ok(())
}

/// NaN (cut-off episodes) replaced by the previous value, so averages and smoothing stay finite.
fn fill_nan(v: &[f64]) -> Vec<f64> {
    let mut last = v.iter().copied().find(|x| x.is_finite()).unwrap_or(0.0);
    v.iter()
        .map(|&x| {
            if x.is_finite() {
                last = x;
            }
            last
        })
        .collect()
}

fn write_outputs(
    args: &Ch4Options,
    settings: &[Setting],
    curves: &[Option<Vec<f64>>],
    summaries: &[SettingSummary],
) -> Result<()> {
    // Table of runs to converge.
    let rows: Vec<Vec<String>> = summaries
        .iter()
        .map(|s| {
            vec![
                s.setting.approach.key().into(),
                s.setting.builders.to_string(),
                s.setting.termination.key().into(),
                format!("{}", s.setting.time_factor),
                s.states.to_string(),
                s.runs_to_converge
                    .map_or(String::new(), |x| format!("{x:.0}")),
                format!("{:.2}", s.final_reward),
                format!("{:.2}", s.final_goal_time),
                s.skipped.clone().unwrap_or_default(),
            ]
        })
        .collect();
    write_csv(
        &args.out.join("convergence.csv"),
        &[
            "approach",
            "builders",
            "termination",
            "time_factor",
            "states",
            "runs_to_converge",
            "final_reward",
            "final_goal_time",
            "skipped",
        ],
        &rows,
    )?;
    // Curves: one CSV with a column per setting, and one figure per (builders, termination, factor).
    let with: Vec<usize> = (0..settings.len())
        .filter(|&i| curves[i].is_some())
        .collect();
    let mut header = vec!["episode".to_string()];
    header.extend(with.iter().map(|&i| settings[i].file_stem()));
    // At most 10,000 rows: every k-th episode of long runs.
    let every = args.episodes.div_ceil(10_000).max(1);
    let rows: Vec<Vec<String>> = (0..args.episodes)
        .filter(|e| e % every == every - 1 || every == 1)
        .map(|e| {
            let mut r = vec![(e + 1).to_string()];
            r.extend(
                with.iter()
                    .map(|&i| format!("{:.3}", curves[i].as_ref().map_or(f64::NAN, |c| c[e]))),
            );
            r
        })
        .collect();
    let hdr: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(&args.out.join("curves.csv"), &hdr, &rows)?;
    let mut groups: Vec<(usize, Termination, u64)> = Vec::new();
    for &i in &with {
        let s = &settings[i];
        let key = (s.builders, s.termination, s.time_factor.to_bits());
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    for (b, term, tf) in groups {
        let tf = f64::from_bits(tf);
        let series: Vec<Series> = with
            .iter()
            .filter(|&&i| {
                settings[i].builders == b
                    && settings[i].termination == term
                    && settings[i].time_factor == tf
            })
            .map(|&i| Series {
                name: format!("{}x{}", settings[i].approach.key(), b),
                points: thinned(&curves[i]),
            })
            .collect();
        let title = format!(
            "Ch. 4: {b} builders, {}, time factor {}",
            term.label(),
            fmt_factor(tf)
        );
        reward_chart(
            &args.out.join(format!(
                "ch4_x{b}_{}_tf{}",
                term.key(),
                fmt_factor(tf).replace('/', "-")
            )),
            &title,
            &series,
        )?;
    }
    // Approach 3 over the builder counts (Fig. 4.10 and 4.11).
    for term in [Termination::All, Termination::Cont] {
        let series: Vec<Series> = with
            .iter()
            .filter(|&&i| {
                settings[i].approach == ApproachName::S3 && settings[i].termination == term
            })
            .map(|&i| Series {
                name: format!(
                    "S3x{} tf{}",
                    settings[i].builders,
                    fmt_factor(settings[i].time_factor)
                ),
                points: thinned(&curves[i]),
            })
            .collect();
        if series.len() > 1 {
            let title = format!("Ch. 4: approach 3 by builder count, {}", term.label());
            reward_chart(
                &args.out.join(format!("ch4_S3_{}", term.key())),
                &title,
                &series,
            )?;
        }
    }
    Ok(())
}

/// A chart of smoothed team reward per episode (`stem`.svg and .png).
fn reward_chart(stem: &std::path::Path, title: &str, series: &[Series]) -> Result<()> {
    line_chart(
        stem,
        &Chart {
            title,
            x_label: "episode",
            y_label: "team reward (smoothed)",
            series,
            lines: &[],
        },
    )?;
    Ok(())
}

/// A curve (none for a skipped setting) thinned for plotting.
fn thinned(curve: &Option<Vec<f64>>) -> Vec<(f64, f64)> {
    thin(curve.as_ref().map_or(&[][..], |c| c.as_slice()), 2000)
}

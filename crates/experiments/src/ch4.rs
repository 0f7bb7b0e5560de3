//! Ch. 4: identical builders share one Q-table and build 10 labs (Fig. 4.1-4.11).
//!
//! State: the economy (stock and gain of metal and energy, each in equal intervals) times what the
//! other builders do, encoded by one of the concurrency approaches S0-S4 (section 4.3). Actions:
//! extractor, solar, lab. Learning: SMDP Q-learning; every lab gives all builders the economy reward
//! in [0, 200] (worst gain and lowest stock, each on [0, 100]); every action costs −1 per time step times
//! the time factor, paid step by step and discounted like any SMDP reward.
//!
//! Task termination (section 4.4.5):
//! - τ_all: a task ends with a lab; once a lab is finished nobody starts anything new, the others
//!   finish what they build, and every builder's last action of the task ends terminally (its value
//!   is the task's). The next task starts with all builders deciding together.
//! - τ_cont: builders never wait; a lab's reward reaches each builder when its own action ends; the
//!   episode ends (terminally for all) when the goal-th lab is finished.
//!
//! The curve of an episode is the team's reward: the economy rewards of the first `goal` labs minus
//! the time factor times the time steps until the goal-th lab.
//!
//! Convergence: with constant ε the learners never stop exploring, so convergence means the learning
//! curve reached its plateau: the first episode from which the moving average of the team reward
//! (window: 2% of the episodes, at least 50) stays within `--band` (default 5%) of the curve's rise
//! (start to final level) of its final level (the mean reward of the last 5% of episodes). A run
//! too short to reach its plateau therefore reports a late episode or none.

use crate::report::plot::{line_chart, Chart, Series};
use crate::{mean_curve, progress, run_rng, smooth, thin, with_threads, write_csv};
use anyhow::{Context, Result};
use braiin_learn::{
    Agent, Approach, ConcurrencyEncoder, Hyperparameters, Intervals, Learner, OtherAgent,
    ProductEncoder, QTable, UpdateRule,
};
use braiin_sim::base::{BaseSim, Finished};
use braiin_sim::economy::Res;
use braiin_sim::scenario::{Build, Scenario};
use rand::Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Concurrency approaches as the thesis' figures name them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize)]
pub enum ApproachName {
    /// No information about the other builders.
    S0,
    /// The action of each other builder.
    S1,
    /// The action of each other builder and its progress (3 intervals).
    S2,
    /// How many other builders run each action.
    S3,
    /// Whether any other builder runs each action.
    S4,
}

impl ApproachName {
    pub const ALL: [ApproachName; 5] = [
        ApproachName::S0,
        ApproachName::S1,
        ApproachName::S2,
        ApproachName::S3,
        ApproachName::S4,
    ];

    pub fn approach(self) -> Approach {
        match self {
            ApproachName::S0 => Approach::None,
            ApproachName::S1 => Approach::Actions,
            ApproachName::S2 => Approach::Progress { intervals: 3 },
            ApproachName::S3 => Approach::Counts,
            ApproachName::S4 => Approach::CappedCounts { cap: 2 },
        }
    }

    pub fn key(self) -> &'static str {
        match self {
            ApproachName::S0 => "S0",
            ApproachName::S1 => "S1",
            ApproachName::S2 => "S2",
            ApproachName::S3 => "S3",
            ApproachName::S4 => "S4",
        }
    }
}

impl std::fmt::Display for ApproachName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.key().to_lowercase())
    }
}

/// Task termination strategy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize)]
pub enum Termination {
    /// τ_all: builders wait for each other after every lab (non-interleaved tasks).
    All,
    /// τ_cont: builders go on with the next task at once (interleaved tasks).
    Cont,
}

impl Termination {
    pub fn key(self) -> &'static str {
        match self {
            Termination::All => "all",
            Termination::Cont => "cont",
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Termination::All => "tau_all (non-interleaved)",
            Termination::Cont => "tau_cont (interleaved)",
        }
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.key())
    }
}

/// One experimental setting.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    pub builders: usize,
    pub approach: ApproachName,
    pub termination: Termination,
    /// Weight of the time penalty (1, 1/5, 1/10 in the thesis).
    pub time_factor: f64,
}

impl Setting {
    pub fn name(&self) -> String {
        format!(
            "{}x{} {} tf{}",
            self.approach.key(),
            self.builders,
            self.termination.key(),
            fmt_factor(self.time_factor)
        )
    }

    pub fn file_stem(&self) -> String {
        format!(
            "{}_x{}_{}_tf{}",
            self.approach.key(),
            self.builders,
            self.termination.key(),
            fmt_factor(self.time_factor).replace('/', "-")
        )
    }
}

fn fmt_factor(f: f64) -> String {
    if f > 0.0 && f < 1.0 && ((1.0 / f) - (1.0 / f).round()).abs() < 1e-9 {
        format!("1/{}", (1.0 / f).round())
    } else {
        format!("{f}")
    }
}

/// How the learners see the world and what a lab is worth.
pub trait BuildModel: Sync {
    fn state_count(&self) -> usize;
    /// The state of `builder` now; `gain` is income − usage now.
    fn state(&self, sim: &BaseSim, builder: usize, stock: Res, gain: Res) -> usize;
    /// The economy reward of a finished lab.
    fn lab_reward(&self, sim: &BaseSim, stock: Res, gain: Res) -> f64;
}

/// The ch. 4 model: economy intervals of the scenario × a concurrency approach.
#[derive(Clone, Debug)]
pub struct EconomyModel {
    pub scenario: Scenario,
    pub intervals: [Intervals; 4],
    pub concurrency: ConcurrencyEncoder,
    pub encoder: ProductEncoder,
}

impl EconomyModel {
    pub fn new(scenario: &Scenario, approach: ApproachName, builders: usize) -> Result<Self> {
        let st = &scenario.state;
        let iv =
            |i: &braiin_sim::scenario::IntervalSpec| Intervals::new(i.low, i.high, i.intervals);
        let intervals = [
            iv(&st.metal_stock)?,
            iv(&st.metal_gain)?,
            iv(&st.energy_stock)?,
            iv(&st.energy_gain)?,
        ];
        let concurrency = ConcurrencyEncoder::new(approach.approach(), builders, Build::ALL.len())?;
        let names = ["metal stock", "metal gain", "energy stock", "energy gain"];
        let mut vars: Vec<_> = intervals
            .iter()
            .zip(names)
            .map(|(i, n)| i.variable(n))
            .collect();
        vars.push(concurrency.variable(format!("others ({})", approach.key())));
        let encoder = ProductEncoder::new(ch4_name(approach, builders), vars)?;
        Ok(EconomyModel {
            scenario: scenario.clone(),
            intervals,
            concurrency,
            encoder,
        })
    }
}

impl BuildModel for EconomyModel {
    fn state_count(&self) -> usize {
        self.encoder.state_count()
    }

    fn state(&self, sim: &BaseSim, builder: usize, stock: Res, gain: Res) -> usize {
        let others = (0..sim.builders())
            .filter(|&b| b != builder)
            .map(|b| match sim.job(b) {
                Some(j) => OtherAgent::running(j.build().index(), sim.progress(b).min(0.999_999)),
                None => OtherAgent::IDLE,
            });
        let c = self.concurrency.encode(others).unwrap_or(0);
        let v = [
            self.intervals[0].index(stock.metal),
            self.intervals[1].index(gain.metal),
            self.intervals[2].index(stock.energy),
            self.intervals[3].index(gain.energy),
            c,
        ];
        // Every value is in range by construction.
        self.encoder.encode(&v).unwrap_or(0)
    }

    fn lab_reward(&self, _sim: &BaseSim, stock: Res, gain: Res) -> f64 {
        self.scenario.reward.economy(stock, gain)
    }
}

/// Episode rules shared by learning and greedy play.
#[derive(Clone, Copy, Debug)]
pub struct EpisodeRules {
    pub termination: Termination,
    pub goal: usize,
    /// Game seconds per time step.
    pub time_step: f64,
    /// Weight of the −1-per-step time penalty.
    pub time_factor: f64,
    /// Discount per time step (for the step-by-step penalty).
    pub gamma: f64,
    /// Pay the time penalty here, step by step (`false`: the learner's own `time_penalty` does it).
    pub step_penalty: bool,
}

/// One action of one builder, for the policy page.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ActionSpan {
    pub builder: usize,
    pub build: Build,
    pub start: f64,
    pub end: f64,
}

/// What an episode gave.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct EpisodeOutcome {
    /// Team reward (see the module docs).
    pub reward: f64,
    /// Game seconds until the goal-th lab.
    pub goal_time: f64,
    pub labs: u32,
    pub decisions: u64,
    /// Every action, when recorded.
    pub actions: Vec<ActionSpan>,
}

/// Longest episode in decisions before it is cut off.
pub const MAX_DECISIONS: u64 = 100_000;

/// Reused buffers of an episode.
pub struct Episode<'s> {
    pub sim: BaseSim<'s>,
    pub agents: Vec<Agent>,
    finished: Vec<Finished>,
    waiting: Vec<Option<f64>>,
    time_step: f64,
}

impl<'s> Episode<'s> {
    pub fn new(scenario: &'s Scenario) -> Self {
        let n = scenario.builders;
        Episode {
            sim: BaseSim::new(scenario),
            agents: (0..n).map(|_| Agent::new()).collect(),
            finished: Vec::with_capacity(n),
            waiting: vec![None; n],
            time_step: 1.0,
        }
    }

    /// One episode. With `learn` the builders act ε-greedily and update the table; without, they play
    /// the greedy policy (ties to the lowest action) and nothing is learnt.
    pub fn run<M: BuildModel, R: Rng>(
        &mut self,
        model: &M,
        learner: &mut Learner,
        rules: &EpisodeRules,
        rng: &mut R,
        learn: bool,
        record: bool,
    ) -> Result<EpisodeOutcome> {
        let n = self.agents.len();
        self.sim.reset();
        for a in &mut self.agents {
            a.abandon();
        }
        self.waiting.iter_mut().for_each(|w| *w = None);
        let step = rules.time_step;
        self.time_step = step;
        let mut out = EpisodeOutcome::default();
        let mut lab_rewards = 0.0;
        let mut lab_in_task = false;
        // Everyone decides at the start, in builder order.
        for b in 0..n {
            self.next_action(model, learner, b, rng, learn, false, &mut out)?;
        }
        loop {
            if out.decisions > MAX_DECISIONS {
                break;
            }
            let mut finished = std::mem::take(&mut self.finished);
            if self.sim.run_to_completion(&mut finished).is_err() {
                self.finished = finished;
                // Nobody can finish anything: end the episode where it stands.
                out.goal_time = f64::INFINITY;
                break;
            }
            let now = self.sim.time();
            let t = now / step;
            let mut economy_now: Option<(Res, Res)> = None;
            for f in &finished {
                if record {
                    out.actions.push(ActionSpan {
                        builder: f.builder,
                        build: f.build,
                        start: f.started,
                        end: now,
                    });
                }
                if rules.step_penalty && learn {
                    let start = f.started / step;
                    let pen = rules.time_factor * crate::ch3::step_penalty(rules.gamma, t - start);
                    learner.reward(&mut self.agents[f.builder], pen, start)?;
                }
                if f.build == Build::Lab {
                    out.labs += 1;
                    let (stock, gain) =
                        *economy_now.get_or_insert_with(|| self.sim.stock_and_gain());
                    let r = model.lab_reward(&self.sim, stock, gain);
                    if out.labs as usize <= rules.goal {
                        lab_rewards += r;
                    }
                    if out.labs as usize == rules.goal {
                        out.goal_time = now;
                    }
                    if learn {
                        for (j, agent) in self.agents.iter_mut().enumerate() {
                            match rules.termination {
                                // Picked up at the end of each builder's own action.
                                Termination::Cont => learner.defer_reward(agent, r),
                                // Arrives now, inside the running (or just finished) action.
                                Termination::All => {
                                    if agent.pending().is_some() {
                                        let at = self.waiting[j].map_or(t, |w| w.min(t));
                                        learner.reward(agent, r, at)?;
                                    }
                                }
                            }
                        }
                    }
                    lab_in_task = true;
                }
            }
            let goal_reached = out.labs as usize >= rules.goal;
            match rules.termination {
                Termination::Cont => {
                    if goal_reached {
                        if learn {
                            for agent in &mut self.agents {
                                if agent.pending().is_some() {
                                    learner.complete_terminal(agent, t)?;
                                }
                            }
                        }
                        self.finished = finished;
                        break;
                    }
                    for f in &finished {
                        self.next_action(model, learner, f.builder, rng, learn, true, &mut out)?;
                    }
                }
                Termination::All if lab_in_task => {
                    // The task is over for these builders: they wait for the others.
                    for f in &finished {
                        self.waiting[f.builder] = Some(t);
                    }
                    if (0..n).all(|b| self.sim.job(b).is_none()) {
                        if learn {
                            for (j, agent) in self.agents.iter_mut().enumerate() {
                                if agent.pending().is_some() {
                                    learner
                                        .complete_terminal(agent, self.waiting[j].unwrap_or(t))?;
                                }
                            }
                        }
                        self.waiting.iter_mut().for_each(|w| *w = None);
                        lab_in_task = false;
                        if goal_reached {
                            self.finished = finished;
                            break;
                        }
                        for b in 0..n {
                            self.next_action(model, learner, b, rng, learn, false, &mut out)?;
                        }
                    }
                }
                Termination::All => {
                    for f in &finished {
                        self.next_action(model, learner, f.builder, rng, learn, true, &mut out)?;
                    }
                }
            }
            self.finished = finished;
        }
        if out.goal_time == 0.0 {
            out.goal_time = f64::INFINITY;
        }
        out.reward = if out.goal_time.is_finite() {
            lab_rewards - rules.time_factor * out.goal_time / step
        } else {
            f64::NAN
        };
        if learn {
            for a in &mut self.agents {
                a.abandon();
            }
        }
        Ok(out)
    }

    /// Builder `b` (idle now) sees the state, completes its finished action into it if `complete`,
    /// and starts its next one.
    #[allow(clippy::too_many_arguments)]
    fn next_action<M: BuildModel, R: Rng>(
        &mut self,
        model: &M,
        learner: &mut Learner,
        b: usize,
        rng: &mut R,
        learn: bool,
        complete: bool,
        out: &mut EpisodeOutcome,
    ) -> Result<()> {
        let (stock, gain) = self.sim.stock_and_gain();
        let s = model.state(&self.sim, b, stock, gain);
        let t = self.sim.time() / self.time_step;
        let a = if learn {
            if complete {
                learner.complete(&mut self.agents[b], s, t)?;
            }
            learner.act(&mut self.agents[b], s, t, rng)?
        } else {
            learner.table().greedy(s)
        };
        out.decisions += 1;
        self.sim.start(b, Build::from_index(a));
        Ok(())
    }
}

/// Hyperparameters of the ch. 4 learners.
#[derive(clap::Args, Debug, Clone, Copy, Serialize)]
pub struct Ch4Params {
    #[arg(long, default_value_t = 0.1)]
    pub alpha: f64,
    #[arg(long, default_value_t = 0.1)]
    pub epsilon: f64,
    /// Discount per time step (SMDP).
    #[arg(long, default_value_t = 0.99)]
    pub gamma: f64,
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

#[derive(clap::Args, Debug, Clone)]
pub struct Ch4Args {
    /// Builder counts (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = vec![2usize, 5, 10])]
    pub builders: Vec<usize>,
    /// Concurrency approaches (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = ApproachName::ALL.to_vec())]
    pub approaches: Vec<ApproachName>,
    /// Task termination strategies (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = vec![Termination::All, Termination::Cont])]
    pub terminations: Vec<Termination>,
    /// Time factors (comma-separated, e.g. 1,0.2,0.1).
    #[arg(long, value_delimiter = ',', default_values_t = vec![1.0])]
    pub time_factors: Vec<f64>,
    /// Learning episodes per run.
    #[arg(long, default_value_t = 30_000)]
    pub episodes: usize,
    /// Runs per setting (curves are averaged).
    #[arg(long, default_value_t = 1)]
    pub seeds: u64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub params: Ch4Params,
    /// Settings whose table would hold more values than this are skipped (memory).
    #[arg(long, default_value_t = 20_000_000)]
    pub max_table: usize,
    /// Scenario file (TOML or JSON) overriding the built-in ch. 4 scenario.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    #[arg(long, default_value = "out/ch4")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Worker threads (0: all cores). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    #[arg(long, default_value_t = 0.02)]
    pub smoothing: f64,
    /// Convergence band, as a share of the curve's rise.
    #[arg(long, default_value_t = 0.05)]
    pub band: f64,
    /// Also save each setting's learnt table (first seed) under `<out>/tables/` for `braiin policy`
    /// and `braiin qtable`.
    #[arg(long)]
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

pub fn run(args: &Ch4Args) -> Result<()> {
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
    let results: Vec<((usize, u64), Ch4Run)> = with_threads(args.threads, || {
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
        curves[i] = Some(smooth(&mean_curve(&refs), args.smoothing));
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
    if args.json {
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
    args: &Ch4Args,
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
                points: thin(curves[i].as_ref().map_or(&[][..], |c| c.as_slice()), 2000),
            })
            .collect();
        let title = format!(
            "Ch. 4: {b} builders, {}, time factor {}",
            term.label(),
            fmt_factor(tf)
        );
        line_chart(
            &args.out.join(format!(
                "ch4_x{b}_{}_tf{}",
                term.key(),
                fmt_factor(tf).replace('/', "-")
            )),
            &Chart {
                title: &title,
                x_label: "episode",
                y_label: "team reward (smoothed)",
                series: &series,
                lines: &[],
            },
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
                points: thin(curves[i].as_ref().map_or(&[][..], |c| c.as_slice()), 2000),
            })
            .collect();
        if series.len() > 1 {
            let title = format!("Ch. 4: approach 3 by builder count, {}", term.label());
            line_chart(
                &args.out.join(format!("ch4_S3_{}", term.key())),
                &Chart {
                    title: &title,
                    x_label: "episode",
                    y_label: "team reward (smoothed)",
                    series: &series,
                    lines: &[],
                },
            )?;
        }
    }
    Ok(())
}

/// The description name `braiin experiment ch4` gives its tables.
pub fn ch4_name(approach: ApproachName, builders: usize) -> String {
    format!("ch4 economy x {} ({builders} builders)", approach.key())
}

pub fn parse_ch4_name(name: &str) -> Option<(ApproachName, usize)> {
    let rest = name.strip_prefix("ch4 economy x ")?;
    let (a, rest) = rest.split_once(" (")?;
    let approach = ApproachName::ALL.into_iter().find(|x| x.key() == a)?;
    let n = rest.strip_suffix(" builders)")?.parse().ok()?;
    Some((approach, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ch4_names_round_trip() {
        assert_eq!(
            parse_ch4_name(&ch4_name(ApproachName::S3, 5)),
            Some((ApproachName::S3, 5))
        );
        assert_eq!(parse_ch4_name("something else"), None);
    }

    #[test]
    fn convergence_is_where_the_curve_settles() {
        // A ramp to 100 over 300 episodes, then flat: with a 20-episode average the curve is within
        // 5 of 100 from episode ~296 on.
        let raw: Vec<f64> = (0..1000)
            .map(|i| if i < 300 { i as f64 / 3.0 } else { 100.0 })
            .collect();
        let c = converged_at(&raw, 20, 0.05).unwrap();
        assert!((290..320).contains(&c), "{c}");
        let flat = vec![5.0; 100];
        assert_eq!(converged_at(&flat, 10, 0.05), Some(10));
        // Still rising at the end: never settles.
        let up: Vec<f64> = (0..1000).map(f64::from).collect();
        assert_eq!(converged_at(&up, 10, 0.01), None);
    }
}

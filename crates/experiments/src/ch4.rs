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

mod runs;
pub use runs::*;

/// Concurrency approaches as the thesis' figures name them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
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
        let (approach, builders, termination, factor) = self.name_parts();
        format!("{approach}x{builders} {termination} tf{factor}")
    }

    pub fn file_stem(&self) -> String {
        let (approach, builders, termination, factor) = self.name_parts();
        format!(
            "{approach}_x{builders}_{termination}_tf{}",
            factor.replace('/', "-")
        )
    }

    /// What the name and the file stem say, in their order.
    fn name_parts(&self) -> (&'static str, usize, &'static str, String) {
        (
            self.approach.key(),
            self.builders,
            self.termination.key(),
            fmt_factor(self.time_factor),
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

impl EpisodeRules {
    /// One-second steps, time factor 1 and the default discount of [`Ch4Params`], the penalty paid
    /// step by step: the rules of the benchmarks and of the tests of whole episodes.
    pub fn one_second_steps(termination: Termination, goal: usize) -> Self {
        EpisodeRules {
            termination,
            goal,
            time_step: 1.0,
            time_factor: 1.0,
            gamma: Ch4Params::default().gamma,
            step_penalty: true,
        }
    }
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

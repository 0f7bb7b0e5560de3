//! Q-learning, SMDPQ, TRS and Watkins' Q(lambda) over one Q-table shared by identical agents.
//!
//! Each [`Agent`] keeps its own pending decision (state, action, start time), the reward collected
//! while that action runs, and its own eligibility traces; the [`Learner`] holds the one table all
//! agents read and update (section 2.4.4). The decision loop of one agent is:
//!
//! ```text
//! a = learner.act(&mut agent, s, t, rng)          // epsilon-greedy, starts the action
//! learner.reward(&mut agent, r, t')               // any number of times while it runs
//! learner.complete(&mut agent, s', t'')           // applies the update; or complete_terminal
//! ```
//!
//! or, shorter, `learner.step(&mut agent, s, t, rng)` which completes the pending action into `s`
//! and starts the next one.
//!
//! ## Discounting convention
//! A reward is discounted from the moment it arrives back to the start of the action it belongs to:
//! under [`UpdateRule::Smdpq`] a reward arriving `e` time units after the start is worth `gamma^e`,
//! so a reward at the completion of an action of duration `tau` is worth `gamma^tau` (Eq. 3.3.3);
//! under [`UpdateRule::QLearning`] every action is one step, and its rewards are worth `gamma`.
//! This is the convention the thesis computes Fig. 3.1 and 3.2 with. It scales one-step Q-learning's
//! values by `gamma` against Eq. 2.4.1 read literally, which leaves every greedy policy unchanged.

use std::sync::Arc;

use rand::Rng;

use crate::{Hyperparameters, LearnError, QTable, TieBreak, UpdateRule};

/// The state potential of potential-based shaping (Eq. 2.4.3).
pub type Potential = Arc<dyn Fn(usize) -> f64 + Send + Sync>;

/// What a completed action's update bootstraps from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Bootstrap {
    /// The best value of the next state (Q-learning, off-policy; the thesis' rule).
    #[default]
    BestNext,
    /// The value of the action the agent takes next (SARSA(lambda), on-policy). A completed
    /// action's update then waits for the agent's next start, and traces are never cut: the
    /// values are those of the policy followed. A policy that overrules a fixed rule only where
    /// it is clearly better needs those: the best value of a state is biased upwards where the
    /// state leaves out what decides, and counts actions the situation does not offer.
    NextAction,
}

/// An action chosen by epsilon-greedy selection.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Choice {
    pub action: usize,
    /// The action's value is below the best in its state (it cuts Q(lambda)'s traces).
    pub exploratory: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Pending {
    state: usize,
    action: usize,
    start: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Trace {
    state: usize,
    action: usize,
    eligibility: f64,
    /// The error this visit of the pair has met so far: the sum of `td * eligibility` of every
    /// update since the visit, which adds up to the λ-return less the value (see
    /// [`Learner::track_spread`]).
    error: f64,
}

/// An action that completed under an on-policy learner, waiting for the agent's next action to
/// bootstrap from.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Completed {
    pending: Pending,
    /// Its rewards (and deferred ones), discounted to its start.
    reward: f64,
    deferred: f64,
    /// When it completed.
    time: f64,
}

/// One agent's own part of learning: its pending decision and eligibility traces.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Agent {
    pending: Option<Pending>,
    /// Rewards of the pending action, discounted to its start.
    reward: f64,
    /// Rewards picked up when the pending (or next) action completes.
    deferred: f64,
    traces: Vec<Trace>,
    /// On-policy only: the last action, completed, whose update waits for the next start.
    completed: Option<Completed>,
}

impl Agent {
    pub fn new() -> Self {
        Agent {
            traces: Vec::with_capacity(64),
            ..Default::default()
        }
    }

    /// The state and action of the running action, if any.
    pub fn pending(&self) -> Option<(usize, usize)> {
        self.pending.map(|p| (p.state, p.action))
    }

    /// When the running action started, if any.
    pub fn started_at(&self) -> Option<f64> {
        self.pending.map(|p| p.start)
    }

    /// Whether a completed action still waits for the next start to be learnt (on-policy only).
    pub fn awaiting_next(&self) -> bool {
        self.completed.is_some()
    }

    /// Whether anything of this agent is still to be learnt: a running action or a completed one
    /// waiting for the next.
    pub fn unlearnt(&self) -> bool {
        self.pending.is_some() || self.completed.is_some()
    }

    /// How many (state, action) pairs carry an eligibility trace.
    pub fn trace_len(&self) -> usize {
        self.traces.len()
    }

    /// Forgets the running action, its rewards and traces without learning from them (e.g. the unit
    /// the agent controlled died).
    pub fn abandon(&mut self) {
        self.pending = None;
        self.completed = None;
        self.reward = 0.0;
        self.deferred = 0.0;
        self.traces.clear();
    }
}

/// The learner shared by identical agents: one Q-table, the hyperparameters and the current epsilon.
/// Cloning copies the table (a potential, if set, is shared).
#[derive(Clone)]
pub struct Learner {
    table: QTable,
    hp: Hyperparameters,
    epsilon: f64,
    potential: Option<Potential>,
    bootstrap: Bootstrap,
    updates: u64,
    /// Per entry, the moving mean square of the error of its visits (see [`Learner::track_spread`]).
    spread: Option<QTable>,
}

impl std::fmt::Debug for Learner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Learner")
            .field("states", &self.table.state_count())
            .field("actions", &self.table.action_count())
            .field("hp", &self.hp)
            .field("epsilon", &self.epsilon)
            .field("shaping", &self.potential.is_some())
            .field("bootstrap", &self.bootstrap)
            .field("updates", &self.updates)
            .field("spread", &self.spread.is_some())
            .finish()
    }
}

impl Learner {
    pub fn new(table: QTable, hp: Hyperparameters) -> Result<Self, LearnError> {
        hp.validate()?;
        Ok(Learner {
            table,
            epsilon: hp.epsilon,
            hp,
            potential: None,
            bootstrap: Bootstrap::default(),
            updates: 0,
            spread: None,
        })
    }

    /// Records from now on how widely each entry's targets scatter: when a visit of an entry ends
    /// (its trace fades out, is replaced by a new visit, or the episode ends), the error it met,
    /// target less value, is squared and the entry of `spread` moves `alpha` of the way to it, as
    /// the value itself moves. Over many visits the entry is the mean square error of the value's
    /// targets, from which [`value_noise`] tells how far the value itself still wanders. Entries
    /// of `spread` start at 0 (nothing recorded); it must be the table's shape.
    pub fn track_spread(&mut self, spread: QTable) -> Result<(), LearnError> {
        if (spread.state_count(), spread.action_count())
            != (self.table.state_count(), self.table.action_count())
        {
            return Err(LearnError::SpreadShape {
                states: spread.state_count(),
                actions: spread.action_count(),
            });
        }
        self.spread = Some(spread);
        Ok(())
    }

    /// The recorded spread, if tracked.
    pub fn spread(&self) -> Option<&QTable> {
        self.spread.as_ref()
    }

    /// Ends the agent's traces: each visit's error is recorded (if the spread is tracked) and the
    /// traces are dropped. Learning already done is kept.
    pub fn end_traces(&mut self, agent: &mut Agent) {
        if let Some(spread) = self.spread.as_mut() {
            for t in &agent.traces {
                record_spread(spread, self.hp.alpha, t);
            }
        }
        agent.traces.clear();
    }

    /// What updates bootstrap from (Q-learning's best next value unless set).
    pub fn set_bootstrap(&mut self, bootstrap: Bootstrap) {
        self.bootstrap = bootstrap;
    }

    pub fn bootstrap(&self) -> Bootstrap {
        self.bootstrap
    }

    fn on_policy(&self) -> bool {
        self.bootstrap == Bootstrap::NextAction
    }

    pub fn table(&self) -> &QTable {
        &self.table
    }

    pub fn table_mut(&mut self) -> &mut QTable {
        &mut self.table
    }

    pub fn into_table(self) -> QTable {
        self.table
    }

    pub fn hyperparameters(&self) -> &Hyperparameters {
        &self.hp
    }

    /// The exploration rate in force now (after decay).
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// Overrides the current exploration rate (e.g. 0 to play greedily).
    pub fn set_epsilon(&mut self, epsilon: f64) {
        self.epsilon = epsilon.clamp(0.0, 1.0);
    }

    /// Multiplies epsilon by `epsilon_decay`, not below `epsilon_min`. Call once per episode.
    pub fn decay_epsilon(&mut self) {
        self.epsilon = (self.epsilon * self.hp.epsilon_decay).max(self.hp.epsilon_min);
    }

    /// Turns on potential-based shaping F = gamma^k * phi(s') - phi(s) (Eq. 2.4.3), with phi = 0 at
    /// terminal completion; it leaves the optimal policy unchanged.
    pub fn set_potential(&mut self, potential: impl Fn(usize) -> f64 + Send + Sync + 'static) {
        self.potential = Some(Arc::new(potential));
    }

    pub fn clear_potential(&mut self) {
        self.potential = None;
    }

    /// How many updates have been applied.
    pub fn update_count(&self) -> u64 {
        self.updates
    }

    /// Epsilon-greedy choice in `state`. Draws one number from `rng` always, and more to pick an
    /// exploratory action or to break a tie.
    #[inline]
    pub fn choose<R: Rng + ?Sized>(&self, state: usize, rng: &mut R) -> Result<Choice, LearnError> {
        self.table.check_state(state)?;
        let action = if rng.random::<f64>() < self.epsilon {
            rng.random_range(0..self.table.action_count())
        } else {
            match self.hp.tie_break {
                TieBreak::Lowest => self.table.greedy(state),
                TieBreak::Random => self.table.greedy_random_tie(state, rng),
            }
        };
        Ok(Choice {
            action,
            exploratory: self.is_exploratory(state, action),
        })
    }

    /// The greedy action in `state` (ties to the lowest index), without exploration.
    pub fn best_action(&self, state: usize) -> Result<usize, LearnError> {
        self.table.check_state(state)?;
        Ok(self.table.greedy(state))
    }

    /// Starts `action` in `state` at `time`. An action valued below the best cuts the agent's traces
    /// (Watkins' Q(lambda)).
    #[inline]
    pub fn start(
        &mut self,
        agent: &mut Agent,
        state: usize,
        action: usize,
        time: f64,
    ) -> Result<(), LearnError> {
        self.table.check_state(state)?;
        self.table.check_action(action)?;
        if agent.pending.is_some() {
            return Err(LearnError::ActionPending);
        }
        if let Some(done) = agent.completed.take() {
            let next = self.table.get(state, action);
            self.update(agent, done, Some((state, next)));
        }
        if !self.on_policy() && self.is_exploratory(state, action) {
            self.end_traces(agent);
        }
        agent.pending = Some(Pending {
            state,
            action,
            start: time,
        });
        agent.reward = 0.0;
        Ok(())
    }

    /// Chooses epsilon-greedily and starts the action. Returns it.
    #[inline]
    pub fn act<R: Rng + ?Sized>(
        &mut self,
        agent: &mut Agent,
        state: usize,
        time: f64,
        rng: &mut R,
    ) -> Result<usize, LearnError> {
        let choice = self.choose(state, rng)?;
        self.start(agent, state, choice.action, time)?;
        Ok(choice.action)
    }

    /// A reward arriving at `time` while the agent's action runs; discounted to the action's start.
    /// Under an on-policy learner, a reward arriving after the last action completed (and before
    /// the next started) belongs to that completed action.
    #[inline]
    pub fn reward(&self, agent: &mut Agent, reward: f64, time: f64) -> Result<(), LearnError> {
        if let Some(pending) = agent.pending {
            agent.reward += self.discount(time - pending.start) * reward;
        } else if let Some(done) = agent.completed.as_mut() {
            done.reward += self.discount(time - done.pending.start) * reward;
        } else {
            return Err(LearnError::NoPendingAction);
        }
        Ok(())
    }

    /// A reward the agent picks up only when its current action (or, if idle, its next one)
    /// completes: the tau_cont task termination of section 4.4.5, where a reward given to all agents
    /// reaches each agent at the end of its own action.
    #[inline]
    pub fn defer_reward(&self, agent: &mut Agent, reward: f64) {
        agent.deferred += reward;
    }

    /// Completes the agent's action at `time` in non-terminal `next_state` and applies the update.
    /// Returns the temporal-difference error.
    #[inline]
    pub fn complete(
        &mut self,
        agent: &mut Agent,
        next_state: usize,
        time: f64,
    ) -> Result<f64, LearnError> {
        self.table.check_state(next_state)?;
        self.apply(agent, Some(next_state), time)
    }

    /// Completes the agent's action at `time` in a terminal state: no bootstrap, traces end.
    ///
    /// Under an on-policy learner an agent whose last action completed (none running) reaches
    /// the terminal state from there: that action is learnt with no bootstrap.
    #[inline]
    pub fn complete_terminal(&mut self, agent: &mut Agent, time: f64) -> Result<f64, LearnError> {
        let td = match agent.completed.take() {
            Some(done) if agent.pending.is_none() => self.update(agent, done, None),
            _ => self.apply(agent, None, time)?,
        };
        self.end_traces(agent);
        Ok(td)
    }

    /// The episode stops undecided at `time` in non-terminal `state` (a time limit): the running
    /// action, if any, completes into it, and an action that completed and waits for the agent's
    /// next one (on-policy) bootstraps from the best value of `state`, as Q-learning would, since no
    /// next action follows. Returns the TD error of the last update; `None` if nothing was left.
    pub fn complete_undecided(
        &mut self,
        agent: &mut Agent,
        state: usize,
        time: f64,
    ) -> Result<Option<f64>, LearnError> {
        self.table.check_state(state)?;
        let mut td = None;
        if agent.pending.is_some() {
            td = Some(self.complete(agent, state, time)?);
        }
        if let Some(done) = agent.completed.take() {
            let best = self.table.max(state);
            td = Some(self.update(agent, done, Some((state, best))));
        }
        Ok(td)
    }

    /// Completes the pending action (if any) into `state`, then chooses and starts the next one.
    #[inline]
    pub fn step<R: Rng + ?Sized>(
        &mut self,
        agent: &mut Agent,
        state: usize,
        time: f64,
        rng: &mut R,
    ) -> Result<usize, LearnError> {
        if agent.pending.is_some() {
            self.complete(agent, state, time)?;
        }
        self.act(agent, state, time, rng)
    }

    /// Ends the agent's episode: a pending action completes terminally. Returns its TD error, if any.
    pub fn finish(&mut self, agent: &mut Agent, time: f64) -> Result<Option<f64>, LearnError> {
        let td = if agent.pending.is_some() {
            Some(self.complete_terminal(agent, time)?)
        } else {
            None
        };
        agent.abandon();
        Ok(td)
    }

    #[inline]
    fn apply(
        &mut self,
        agent: &mut Agent,
        next: Option<usize>,
        time: f64,
    ) -> Result<f64, LearnError> {
        let pending = agent.pending.take().ok_or(LearnError::NoPendingAction)?;
        let done = Completed {
            pending,
            reward: std::mem::take(&mut agent.reward),
            deferred: std::mem::take(&mut agent.deferred),
            time,
        };
        match next {
            // On-policy, the bootstrap is the value of the next action, not known yet.
            Some(_) if self.on_policy() => {
                agent.completed = Some(done);
                Ok(0.0)
            }
            Some(s) => {
                let best = self.table.max(s);
                Ok(self.update(agent, done, Some((s, best))))
            }
            None => Ok(self.update(agent, done, None)),
        }
    }

    /// The update of one completed action, bootstrapping from `next` (the next state and the value
    /// taken for it), or from nothing in a terminal state.
    fn update(&mut self, agent: &mut Agent, done: Completed, next: Option<(usize, f64)>) -> f64 {
        let pending = done.pending;
        let tau = (done.time - pending.start).max(0.0);
        let discount = self.discount(tau);
        let mut ret = done.reward + discount * done.deferred - self.time_cost(tau);
        if let Some(phi) = &self.potential {
            let next_potential = next.map_or(0.0, |(s, _)| discount * phi(s));
            ret += next_potential - phi(pending.state);
        }
        let target = match next {
            Some((_, value)) => ret + discount * value,
            None => ret,
        };
        let td = target - self.table.get(pending.state, pending.action);
        let alpha = self.hp.alpha;
        if self.hp.lambda == 0.0 {
            self.table.add(pending.state, pending.action, alpha * td);
            if let Some(spread) = self.spread.as_mut() {
                let visit = Trace {
                    state: pending.state,
                    action: pending.action,
                    eligibility: 1.0,
                    error: td,
                };
                record_spread(spread, alpha, &visit);
            }
        } else {
            self.update_traces(agent, pending, td, discount * self.hp.lambda);
        }
        self.updates += 1;
        td
    }

    /// Replacing traces: the completed pair gets eligibility 1, every traced pair moves by
    /// alpha * td * e, then all decay by gamma^k * lambda and the faint ones are dropped.
    fn update_traces(&mut self, agent: &mut Agent, pending: Pending, td: f64, decay: f64) {
        let alpha = self.hp.alpha;
        let mut spread = self.spread.as_mut();
        match agent
            .traces
            .iter_mut()
            .find(|t| t.state == pending.state && t.action == pending.action)
        {
            Some(t) => {
                // The pair's earlier visit ends here; a new one starts.
                if let Some(spread) = spread.as_deref_mut() {
                    record_spread(spread, alpha, t);
                }
                t.eligibility = 1.0;
                t.error = 0.0;
            }
            None => agent.traces.push(Trace {
                state: pending.state,
                action: pending.action,
                eligibility: 1.0,
                error: 0.0,
            }),
        }
        let step = alpha * td;
        let cutoff = self.hp.trace_cutoff;
        let table = &mut self.table;
        agent.traces.retain_mut(|t| {
            table.add(t.state, t.action, step * t.eligibility);
            t.error += td * t.eligibility;
            t.eligibility *= decay;
            let alive = t.eligibility >= cutoff;
            if !alive {
                if let Some(spread) = spread.as_deref_mut() {
                    record_spread(spread, alpha, t);
                }
            }
            alive
        });
    }

    #[inline]
    /// The TRS penalty of an action that lasted `tau`, discounted to the action's start. Under
    /// SMDPQ it is paid once per time unit while the action runs (`-time_penalty * sum of gamma^k`,
    /// k < tau); one lump `-time_penalty * tau * gamma^tau` at the end would make actions longer
    /// than 1/ln(1/gamma) look cheaper the longer they last. Under one-step Q-learning it is the
    /// thesis' lump `-time_penalty * tau`, discounted by gamma like every completion reward.
    fn time_cost(&self, tau: f64) -> f64 {
        if self.hp.time_penalty == 0.0 {
            return 0.0;
        }
        match self.hp.rule {
            UpdateRule::QLearning => self.hp.gamma * self.hp.time_penalty * tau,
            UpdateRule::Smdpq => self.hp.time_penalty * discounted_duration(self.hp.gamma, tau),
        }
    }

    fn discount(&self, elapsed: f64) -> f64 {
        match self.hp.rule {
            UpdateRule::QLearning => self.hp.gamma,
            UpdateRule::Smdpq => self.hp.gamma.powf(elapsed.max(0.0)),
        }
    }

    #[inline]
    fn is_exploratory(&self, state: usize, action: usize) -> bool {
        self.table.get(state, action) < self.table.max(state)
    }
}

/// One visit's error, squared, into its entry of `spread`.
fn record_spread(spread: &mut QTable, alpha: f64, visit: &Trace) {
    let square = visit.error * visit.error;
    let old = spread.get(visit.state, visit.action);
    spread.set(visit.state, visit.action, old + alpha * (square - old));
}

/// How far (one standard deviation) a value learnt with step `alpha` from `visits` visits still
/// wanders around what its targets average, given the `spread` recorded for it
/// ([`Learner::track_spread`]); `None` if nothing was recorded. The recorded spread started at 0
/// and moved `alpha` per visit, so it is divided by `1 − (1 − alpha)^n` to undo that start. A
/// value moved by `alpha` per target keeps a weighted mean of its last targets whose variance is
/// the targets' variance times `alpha (1 − (1 − alpha)^(2n)) / (2 − alpha)`: it does not shrink
/// below `alpha / (2 − alpha)` of it however many visits follow, since old targets are forgotten.
pub fn value_noise(spread: f64, visits: f64, alpha: f64) -> Option<f64> {
    if !(spread > 0.0 && spread.is_finite()) || visits < 1.0 || !(alpha > 0.0 && alpha <= 1.0) {
        return None;
    }
    let kept = 1.0 - alpha;
    let mean_square = spread / (1.0 - kept.powf(visits));
    let share = alpha * (1.0 - kept.powf(2.0 * visits)) / (2.0 - alpha);
    Some((mean_square * share).sqrt())
}

/// Sum of `gamma^k` over the time units `k < tau` of an action (`tau` itself when `gamma` is 1):
/// the discounted worth, at the action's start, of one unit of reward per unit of time while it
/// runs. Fractional `tau` continues the geometric sum smoothly.
pub fn discounted_duration(gamma: f64, tau: f64) -> f64 {
    if gamma >= 1.0 {
        tau
    } else {
        (1.0 - gamma.powf(tau)) / (1.0 - gamma)
    }
}

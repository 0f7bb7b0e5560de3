//! The builders (thesis ch. 4): every mobile builder, the commander included, is an agent; all
//! share one Q-table. The learning problem (state, actions, reward) is in `model.rs`: a state that
//! sees the game (phase, factories, threat at the base, army balance, economy) and the rule's
//! choice, actions extractor, energy, factory, defence tower and assist, a time penalty per
//! second, a loss penalty at the game's end and potential-based shaping. Decisions are taken per
//! agent when its own action ends (an assist ends when the builder decides again); the game's end
//! reaches every agent's last step (`finish_game`).
//!
//! Orders are asynchronous, so each agent tracks its own task: the order was sent at a frame; the
//! unit it started arrives as `UnitCreated` with this builder; the task ends when that unit is
//! finished or destroyed, when the builder reports idle well after the order, or on a timeout.
//!
//! The greedy (non-exploring) choice starts from the rule's (`rule_choice`); with
//! `BuilderPolicy::Learned`, the default, the table overrules it where it values another well-tried
//! action clearly higher, by more than its noise can account for (`choose`, `needed_lead`), and
//! with `BuilderPolicy::Rule` the rule decides everywhere.
//! The table learns from every game either way. Around
//! the choice, a few rules keep a game playable by narrowing what is offered:
//! - an action is offered only where it can build: a free metal spot that no superior enemy threat
//!   covers and where no order failed in the last two minutes; a site for energy or a factory that
//!   leaves every factory's exit lane free (and, for a factory, whose own lane is free);
//! - energy is not offered while the energy store is at least 80% full and still filling, unless
//!   metal is short and converters of ours stand with the store below 90% of the team's storage
//!   (they would turn more energy into metal: `rules::energy_becomes_metal`);
//! - another factory is not offered while the metal income is less than 1.25 times what one more
//!   factory draws making its best combat unit (the builders need metal too), unless the metal
//!   store is more than half full, and never while the energy store is empty; the first factory is
//!   always offered;
//! - a tower is offered once enemies were seen, up to four beyond what the rule wants (one for
//!   every three factories and extractors, and one more for every three enemy units known near the
//!   base, at most six more);
//! - energy converters (metal makers) are not an action: while the energy store is nearly full,
//!   metal is short and the spare energy income would keep 30% of one busy, an idle builder builds
//!   one (see `rules.rs`).

use super::build_choice::{self, Masks};
use super::catalog::{Catalog, Role};
pub use super::learning::{BuilderPolicy, LearningSettings};
use super::learning::{DEFAULT_EPSILON, EXPERIENCED};
use super::manager::{every, Context, Every, Manager};
use super::threat::{ThreatLevel, ThreatMap};
use super::world::{site_off_metal_spots, World};
use crate::game::{Game, Order, Pos, Resource, ResourceState, UnitDefId, UnitId};
use braiin_learn::encode::{EncoderDescription, ProductEncoder};
use braiin_learn::{Agent, Hyperparameters, Learner, QTable, UpdateRule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

mod model;
mod placement;
mod rules;
mod tasks;
#[cfg(test)]
mod tests;

pub use model::*;
use placement::*;
pub use tasks::*;

/// The commander builds extractors at most this far from the start position.
pub const COMMANDER_RANGE: f32 = 700.0;
/// A site where an order failed is not tried again for this many frames.
const FAILED_SITE_MEMORY: i32 = 30 * 120;
/// Energy is not offered while the store is at least this full (and not emptying).
const ENERGY_FULL: f64 = 0.8;
/// Enemy units known this close to the base ask for more towers...
const RAID_DEFENCE_RADIUS: f32 = 1000.0;
/// ...one per three of them, up to this many more.
const MAX_RAID_DEFENCES: usize = 6;
/// Towers this close to a factory or extractor cover it.
const DEFENDED_RADIUS: f32 = 350.0;
/// Frames between two rounds of decisions for idle builders.
const DECIDE_INTERVAL: i32 = 15;
/// When those rounds are.
const DECIDE: Every = every(DECIDE_INTERVAL, 0);
/// An idle report this many frames after the order can still be the old one.
const IDLE_GRACE: i32 = 30;
/// An energy store at least this full needs no energy building in place of the rule's choice.
const ENERGY_AT_HAND: f64 = 0.5;
/// How much higher the table must value an action than the rule's choice to take it instead.
const LEARNED_MARGIN: f64 = 50.0;
/// Where both values' spread is recorded, the difference must also exceed this many standard
/// deviations of the difference's noise (`value_noise`): about one overrule in 44 by chance alone
/// where both actions are worth the same.
const OVERRULE_DEVIATIONS: f64 = 2.0;

pub struct Builders {
    pub model: BuilderModel,
    pub learner: Learner,
    /// How often each action was started in each state (same layout as the table).
    pub visits: QTable,
    settings: LearningSettings,
    agents: BTreeMap<UnitId, BuilderAgent>,
    /// Steps of builders that died during their action: they end with the game, so a lost game
    /// reaches them too, and they pay for time until then as every living builder's steps do.
    /// Ended at the death instead, a builder's return stopped paying when it died: walking into
    /// the enemy looked cheap.
    fallen: Vec<Agent>,
    rng: ChaCha8Rng,
    /// Builders another manager holds (e.g. a retreating commander): no decisions for them.
    held: Vec<UnitId>,
    /// Sites where an order failed, and until which frame they are avoided.
    failed_sites: Vec<(Pos, i32)>,
    /// The game at the last round of decisions, and the rule's last choice: steps that end
    /// between decisions end in their state.
    situation_now: Option<Situation>,
    rule_now: BuildAction,
    pub factories_finished: u32,
    pub actions_started: [u32; 5],
    pub converters_started: u32,
    /// Times a builder was sent to help (assist, guard, patrol).
    pub assists: u32,
    /// Of those, times a builder was sent to reclaim wrecks.
    pub reclaims: u32,
    /// Types whose site search failed lately.
    masks: Masks,
    /// Builder-frames without a task and not helping (waiting after a failure, or nothing to do).
    pub idle_frames: u64,
    /// Builder-frames spent helping.
    pub helping_frames: u64,
    /// The last frame a construction unit (not the commander, whose reach is kept near the base)
    /// found nothing to build but defences: the factories make no more of them for a while.
    pub out_of_work_at: Option<i32>,
}

impl Builders {
    pub fn new(
        table: QTable,
        visits: QTable,
        spread: QTable,
        settings: LearningSettings,
        seed: u64,
    ) -> Self {
        let model = BuilderModel::standard();
        let mut learner = model.learner(table);
        learner.set_epsilon(settings.epsilon);
        let fresh = model.empty_counts();
        if let Err(e) = learner.track_spread(spread) {
            log::warn!("builders spread: {e}; recording it afresh");
            learner
                .track_spread(fresh)
                .expect("a fresh spread has the table's shape");
        }
        Builders {
            model,
            learner,
            visits,
            settings,
            agents: BTreeMap::new(),
            fallen: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            held: Vec::new(),
            failed_sites: Vec::new(),
            situation_now: None,
            rule_now: BuildAction::MetalExtractor,
            factories_finished: 0,
            actions_started: [0; 5],
            converters_started: 0,
            assists: 0,
            reclaims: 0,
            masks: Masks::default(),
            idle_frames: 0,
            helping_frames: 0,
            out_of_work_at: None,
        }
    }

    pub fn table(&self) -> &QTable {
        self.learner.table()
    }

    /// The spread recorded for each value (see `braiin_learn::Learner::track_spread`).
    pub fn spread(&self) -> &QTable {
        self.learner
            .spread()
            .expect("the builders' learner tracks the spread")
    }

    pub fn task(&self, builder: UnitId) -> Option<&Task> {
        self.agents.get(&builder).and_then(|a| a.task.as_ref())
    }

    pub fn agent_count(&self) -> usize {
        self.agents.len()
    }

    /// Take a builder away from building (its task ends as failed), or give it back.
    pub fn hold(&mut self, game: &mut dyn Game, world: &World, builder: UnitId, held: bool) {
        if held {
            if !self.held.contains(&builder) {
                self.held.push(builder);
                if self.task(builder).is_some() {
                    self.end_task(game, world, builder, TaskEnd::Failed);
                } else {
                    self.settle(builder, game.frame());
                }
            }
        } else {
            self.held.retain(|&b| b != builder);
        }
    }

    fn builder_of(&self, building: UnitId) -> Option<UnitId> {
        self.agents
            .iter()
            .find(|(_, a)| {
                a.task
                    .as_ref()
                    .is_some_and(|t| t.building == Some(building))
            })
            .map(|(&b, _)| b)
    }

    /// Every finished mobile builder has an agent; dead ones lose theirs.
    fn sync_agents(&mut self, _game: &dyn Game, world: &World) {
        for b in world.mobile_builders() {
            self.agents.entry(b).or_insert_with(|| BuilderAgent {
                agent: Agent::new(),
                ..Default::default()
            });
        }
        self.agents.retain(|id, _| world.own.contains_key(id));
    }

    fn check_timeouts(&mut self, game: &mut dyn Game, world: &World, frame: i32) {
        let late: Vec<UnitId> = self
            .agents
            .iter()
            .filter(|(_, a)| a.task.as_ref().is_some_and(|t| frame > t.deadline))
            .map(|(&b, _)| b)
            .collect();
        for b in late {
            if let (Some(me), Some(t)) = (game.unit(b), self.task(b)) {
                log::debug!(
                    "builder {b}: task timed out at ({:.0}, {:.0}), {:.0} from its site, construction {:?}",
                    me.pos.x,
                    me.pos.z,
                    me.pos.distance_2d(t.site),
                    t.building
                );
            }
            let _ = game.order(b, Order::Stop);
            self.end_task(game, world, b, TaskEnd::Failed);
        }
    }

    /// The game ended: every builder's running step, and those of the builders that died during
    /// theirs, end here. A lost game is a terminal state with the loss penalty, a won one a
    /// terminal state without it; a game stopped undecided (a time limit) is no terminal state:
    /// the steps end in the state the game was in, whose value still counts (the penalty for
    /// time goes on there), so a draw is not learnt as if it were a win. Returns the steps ended.
    pub fn finish_game(&mut self, frame: i32, end: GameEnd) -> usize {
        if !self.settings.learning {
            return 0;
        }
        let time = frame as f64 / 30.0;
        let state = self.state_now();
        let mut ended = 0;
        let running = self.agents.values_mut().map(|a| &mut a.agent);
        for agent in running.chain(self.fallen.iter_mut()) {
            if !agent.unlearnt() {
                continue;
            }
            let learnt = match end {
                GameEnd::Lost => self
                    .learner
                    .reward(agent, LOSS_PENALTY, time)
                    .and_then(|_| self.learner.complete_terminal(agent, time)),
                GameEnd::Won => self.learner.complete_terminal(agent, time),
                GameEnd::Undecided => self
                    .learner
                    .complete_undecided(agent, state, time)
                    .map(|td| td.unwrap_or(0.0)),
            };
            // A time limit leaves traces running: their visits end with the game.
            self.learner.end_traces(agent);
            match learnt {
                Ok(_) => ended += 1,
                Err(e) => log::warn!("builders: the game's end could not be learnt: {e}"),
            }
        }
        self.fallen.clear();
        ended
    }

    /// The state now: the game at the last round of decisions where the rule chooses as it last
    /// did.
    fn state_now(&self) -> usize {
        self.situation_now
            .map_or(0, |s| self.model.encode(&s, self.rule_now))
    }

    /// A helping builder's step (it ends when the builder decides again) ends now.
    fn settle(&mut self, builder: UnitId, frame: i32) {
        let state = self.state_now();
        let learning = self.settings.learning;
        let Some(a) = self.agents.get_mut(&builder) else {
            return;
        };
        if a.task.is_some() || a.agent.pending().is_none() {
            return;
        }
        if !learning {
            a.agent.abandon();
        } else if let Err(e) = self
            .learner
            .complete(&mut a.agent, state, frame as f64 / 30.0)
        {
            log::warn!("builder {builder}: learning update failed: {e}");
        }
    }

    fn end_task(&mut self, game: &mut dyn Game, world: &World, builder: UnitId, end: TaskEnd) {
        let Some(a) = self.agents.get_mut(&builder) else {
            return;
        };
        let Some(task) = a.task.take() else {
            return;
        };
        log::debug!("builder {builder}: {} {:?}", task.kind.name(), end);
        if end == TaskEnd::Failed {
            a.wait_until = game.frame() + 45;
            self.failed_sites
                .push((task.site, game.frame() + FAILED_SITE_MEMORY));
        }
        self.settle(builder, game.frame());
        let _ = world;
    }

    fn decide_all(&mut self, game: &mut dyn Game, world: &World, threat: &ThreatMap, frame: i32) {
        self.masks.expire(frame);
        for (b, a) in &self.agents {
            if a.task.is_some() || self.held.contains(b) {
                continue;
            }
            if frame < a.helping_until {
                self.helping_frames += DECIDE_INTERVAL as u64;
            } else {
                self.idle_frames += DECIDE_INTERVAL as u64;
            }
        }
        let mut idle: Vec<UnitId> = self
            .agents
            .iter()
            .filter(|(b, a)| a.task.is_none() && a.wait_until <= frame && !self.held.contains(b))
            .map(|(&b, _)| b)
            .collect();
        idle.sort_unstable();
        for b in idle {
            self.settle(b, frame);
            // A tower the rule wants comes before a converter, as the rule's choice has it first.
            let towers_short = self.defences_had(world) < self.defences_wanted(world);
            if towers_short || !self.convert(game, world, b, frame) {
                self.decide(game, world, threat, b, frame);
            }
        }
    }

    /// A builder helps for a while: it assists the nearest construction of ours, else guards
    /// (assists) the nearest factory, else patrols towards the base (which repairs and reclaims on
    /// the way). False if the order was refused.
    fn help(
        &mut self,
        game: &mut dyn Game,
        world: &World,
        builder: UnitId,
        def: UnitDefId,
        at: Pos,
        frame: i32,
    ) -> bool {
        let commander = world.catalog.role(def) == Role::Commander;
        let reach = |p: &Pos| !commander || p.distance_2d(world.base()) <= COMMANDER_RANGE;
        let nearest = |units: Vec<crate::game::UnitInfo>| {
            units
                .into_iter()
                .filter(|u| reach(&u.pos) && u.pos.distance_2d(at) <= HELP_RADIUS)
                .min_by(|a, b| a.pos.distance_2d(at).total_cmp(&b.pos.distance_2d(at)))
        };
        let constructions: Vec<_> = world
            .own
            .iter()
            .filter(|(&id, u)| {
                id != builder
                    && !u.finished
                    && world.catalog.def(u.def).is_some_and(|d| !d.can_move)
            })
            .filter_map(|(&id, _)| game.unit(id))
            .collect();
        let factories: Vec<_> = world
            .own
            .iter()
            .filter(|(_, u)| u.finished && world.catalog.role(u.def) == Role::Factory)
            .filter_map(|(&id, _)| game.unit(id))
            .collect();
        // While metal is what is short, wrecks near by are worth more than build power lent.
        let metal = game.economy(Resource::Metal).unwrap_or_default();
        let wrecks = if fullness(&metal) < RECLAIM_BELOW {
            placement::reclaim_site(game, world, at, reach)
        } else {
            None
        };
        let (order, what) = if let Some((pos, field)) = wrecks {
            (
                Order::Reclaim {
                    pos,
                    radius: placement::RECLAIM_RADIUS,
                },
                format!("reclaims {field:.0} metal at ({:.0}, {:.0})", pos.x, pos.z),
            )
        } else if let Some(c) = nearest(constructions) {
            (
                Order::Repair(c.id),
                format!("assists construction {}", c.id),
            )
        } else if let Some(f) = factories
            .into_iter()
            .filter(|u| reach(&u.pos))
            .min_by(|a, b| a.pos.distance_2d(at).total_cmp(&b.pos.distance_2d(at)))
        {
            (Order::Guard(f.id), format!("assists factory {}", f.id))
        } else {
            let to = step_towards(at, world.base(), 300.0);
            (Order::Patrol(to), "patrols towards the base".to_string())
        };
        let a = self.agents.get_mut(&builder).expect("agent");
        a.wait_until = frame + ASSIST_FRAMES;
        let reclaim = matches!(order, Order::Reclaim { .. });
        if game.order(builder, order).is_err() {
            return false;
        }
        self.assists += 1;
        self.reclaims += u32::from(reclaim);
        log::debug!("builder {builder}: {what}");
        let a = self.agents.get_mut(&builder).expect("agent");
        a.helping_since = frame;
        a.helping_until = frame + ASSIST_FRAMES;
        true
    }

    fn recently_failed(&self, site: Pos) -> bool {
        self.failed_sites
            .iter()
            .any(|(p, _)| p.distance_2d(site) < SITE_MATCH)
    }

    /// Whether a builder (other than `other_than`) is on its way to start a factory.
    fn starting_a_factory(&self, other_than: Option<UnitId>) -> bool {
        self.agents.iter().any(|(&b, a)| {
            Some(b) != other_than
                && a.task
                    .as_ref()
                    .is_some_and(|t| t.kind == TaskKind::Action(BuildAction::Factory))
        })
    }

    /// Where each action would build, if it can at all and it is worth it; else why not.
    #[allow(clippy::too_many_arguments)]
    fn plans(
        &mut self,
        game: &mut dyn Game,
        world: &World,
        threat: &ThreatMap,
        builder: UnitId,
        def: UnitDefId,
        at: Pos,
        (metal, energy): &(ResourceState, ResourceState),
        frame: i32,
    ) -> Vec<Result<(UnitDefId, Pos), String>> {
        let claimed: Vec<Pos> = self
            .agents
            .values()
            .filter_map(|a| a.task.as_ref())
            .filter(|t| t.kind == TaskKind::Action(BuildAction::MetalExtractor))
            .map(|t| t.site)
            .chain(self.failed_sites.iter().map(|&(p, _)| p))
            .collect();
        // One new factory at a time: builders sent to the same site would only get in each
        // other's way (the host makes the later ones assist, and their orders end unreported).
        let factory_underway = self.starting_a_factory(Some(builder));
        let mut plans = Vec::new();
        for &action in &BuildAction::ALL {
            let planned = match action {
                BuildAction::Assist => Ok((def, at)),
                BuildAction::Defence => self.defence_plan(game, world, builder),
                BuildAction::Factory if factory_underway => {
                    Err("another builder is starting one".into())
                }
                _ if !worth_it(world, def, action, metal, energy) => Err("not worth it now".into()),
                _ => {
                    let mut cx = PlanContext {
                        metal,
                        energy,
                        frame,
                        masks: &mut self.masks,
                        unplaceable: Vec::new(),
                    };
                    let planned = plan(game, world, threat, def, at, action, &claimed, &mut cx);
                    // Spots without a site count as failed orders: the next plans try others.
                    let until = frame + FAILED_SITE_MEMORY;
                    self.failed_sites
                        .extend(cx.unplaceable.into_iter().map(|s| (s, until)));
                    planned
                }
            };
            let planned = match planned {
                Ok((_, site)) if action.builds() && self.recently_failed(site) => Err(format!(
                    "an order at ({:.0}, {:.0}) failed lately",
                    site.x, site.z
                )),
                other => other,
            };
            plans.push(planned);
        }
        plans
    }

    /// Choose and start the next action of one builder.
    fn decide(
        &mut self,
        game: &mut dyn Game,
        world: &World,
        threat: &ThreatMap,
        builder: UnitId,
        frame: i32,
    ) {
        let Some(def) = world.own.get(&builder).map(|u| u.def) else {
            return;
        };
        let Some(me) = game.unit(builder) else {
            return;
        };
        // One reading of the economy for what is offered and for the rule's choice.
        let now = economy(game);
        let plans = self.plans(game, world, threat, builder, def, me.pos, &now, frame);
        let valid: Vec<usize> = (0..plans.len()).filter(|&i| plans[i].is_ok()).collect();
        let builds = valid
            .iter()
            .any(|&i| BuildAction::ALL[i].builds() && BuildAction::ALL[i] != BuildAction::Defence);
        if !builds {
            let why: Vec<String> = BuildAction::ALL
                .iter()
                .zip(&plans)
                .filter_map(|(a, p)| p.as_ref().err().map(|e| format!("{}: {e}", a.name())))
                .collect();
            log::debug!("builder {builder}: nothing to build ({})", why.join("; "));
            if world.commander != Some(builder) {
                self.out_of_work_at = Some(frame);
            }
        }
        let factory_target = plans[BuildAction::Factory.index()]
            .as_ref()
            .ok()
            .map(|&(target, _)| target);
        let wanted = self.rule_choice(world, &now, &valid, (def, factory_target));
        self.rule_now = BuildAction::ALL[wanted];
        let state = self.state_now();
        let action = BuildAction::ALL[self.choose(state, &valid, wanted)];
        let started = if action == BuildAction::Assist {
            self.help(game, world, builder, def, me.pos, frame)
        } else {
            let plan = plans[action.index()].clone().expect("valid plan");
            self.start_build(game, world, builder, TaskKind::Action(action), plan, frame)
        };
        if !started {
            return;
        }
        self.actions_started[action.index()] += 1;
        let a = self.agents.get_mut(&builder).expect("agent");
        a.agent.abandon_if_pending();
        match self
            .learner
            .start(&mut a.agent, state, action.index(), frame as f64 / 30.0)
        {
            Ok(()) if self.settings.learning => {
                let seen = self.visits.get(state, action.index());
                self.visits.set(state, action.index(), seen + 1.0);
            }
            Ok(()) => {}
            Err(e) => log::warn!("builder {builder}: cannot start learning step: {e}"),
        }
    }

    /// Order `builder` to build `target` at `site` as a task of `kind`; false if the order was
    /// refused (the builder then waits 3 seconds).
    fn start_build(
        &mut self,
        game: &mut dyn Game,
        world: &World,
        builder: UnitId,
        kind: TaskKind,
        (target, site): (UnitDefId, Pos),
        frame: i32,
    ) -> bool {
        let (Some(def), Some(me)) = (world.own.get(&builder).map(|u| u.def), game.unit(builder))
        else {
            return false;
        };
        let facing = facing_towards(site, world.map.width, world.map.height);
        if let Err(e) = game.order(
            builder,
            Order::Build {
                def: target,
                pos: site,
                facing,
            },
        ) {
            log::warn!("builder {builder}: {} order refused: {e}", kind.name());
            self.agents.get_mut(&builder).expect("agent").wait_until = frame + 90;
            return false;
        }
        let deadline =
            frame + deadline_frames(&world.catalog, def, target, me.pos.distance_2d(site));
        self.agents.get_mut(&builder).expect("agent").task = Some(Task {
            kind,
            def: target,
            site,
            sent_frame: frame,
            building: None,
            deadline,
        });
        log::debug!(
            "builder {builder}: {} at ({:.0}, {:.0})",
            kind.name(),
            site.x,
            site.z
        );
        true
    }

    /// The rule's choice among the valid actions: a tower while fewer stand than the rule wants;
    /// energy when energy runs down or is gone; the first factory when its metal is at hand, the
    /// metal income has begun and the energy store and income carry its build (else energy
    /// first); the first tech-2 factory once the economy carries it; an extractor
    /// when metal is short or its income still low; energy when the factories would drain it; else
    /// a factory. Where the choice cannot be built, the
    /// first of extractor, energy and factory that can, energy only while the store is less than
    /// [`ENERGY_AT_HAND`] full, no factory stands or our converters would turn it into metal;
    /// help when nothing can be built.
    fn rule_choice(
        &self,
        world: &World,
        (metal, energy): &(ResourceState, ResourceState),
        valid: &[usize],
        (builder, factory): (UnitDefId, Option<UnitDefId>),
    ) -> usize {
        if valid.contains(&BuildAction::Defence.index())
            && self.defences_had(world) < self.defences_wanted(world)
        {
            return BuildAction::Defence.index();
        }
        let factory_underway = self.starting_a_factory(None);
        let first_factory = build_choice::factories_owned(world).is_empty() && !factory_underway;
        let factories_energy_draw: f32 = world
            .own
            .values()
            .filter(|u| world.catalog.role(u.def) == Role::Factory)
            .map(|u| world.catalog.factory_energy_draw(u.def))
            .sum();
        // A store near empty means consumers are starved, whatever the gain reads.
        let wanted =
            if fullness(energy) < STARVED || (energy.gain() < 0.0 && fullness(energy) < 0.5) {
                BuildAction::EnergyBuilding
            } else if first_factory
                && fullness(metal) >= FIRST_FACTORY_METAL
                && metal.income >= FIRST_FACTORY_INCOME
            {
                // No factory yet and the metal for one at hand: an army and constructors sooner are
                // worth more than one more extractor first, once there is the energy to build it.
                // Begun on a store that cannot carry it, it ran the store dry, and everything after
                // it waited on the commander's own energy (BA in the world: the first energy
                // building came 40 s after the lab).
                if factory.map_or(true, |f| {
                    rules::energy_carries_build(world, builder, f, energy)
                }) {
                    BuildAction::Factory
                } else {
                    BuildAction::EnergyBuilding
                }
            } else if build_choice::advanced_due(world, metal, energy) && !factory_underway {
                // The economy carries tech 2: its factory before more of the same.
                BuildAction::Factory
            } else if fullness(metal) < 0.3 || metal.income < OPENING_METAL_INCOME {
                BuildAction::MetalExtractor
            } else if energy.income < factories_energy_draw {
                // The factories we have would drain the energy once they produce: energy before
                // another factory.
                BuildAction::EnergyBuilding
            } else {
                BuildAction::Factory
            };
        let economic = [
            BuildAction::MetalExtractor,
            BuildAction::EnergyBuilding,
            BuildAction::Factory,
        ];
        // Energy in stock and a factory to help: energy is no stand-in for what was wanted. In BA
        // the commander, its extractors out of reach, built wind into a full store for a minute
        // while the first lab made its constructors alone, far slower than with its help.
        // Unless our converters would turn it into the metal that was wanted.
        let energy_at_hand = fullness(energy) >= ENERGY_AT_HAND
            && !first_factory
            && !rules::energy_becomes_metal(world, metal, energy);
        if valid.contains(&wanted.index()) {
            wanted.index()
        } else {
            economic
                .iter()
                .filter(|&&a| !(energy_at_hand && a == BuildAction::EnergyBuilding))
                .map(|a| a.index())
                .find(|a| valid.contains(a))
                .unwrap_or(BuildAction::Assist.index())
        }
    }

    /// Epsilon-greedy over the valid actions. The greedy choice is the rule's (`wanted`) unless the
    /// learned policy is asked for; even then the table compares only actions started at least
    /// `EXPERIENCED` times in the state, the rule's among them. An entry moves a tenth of the way
    /// per update, so one started five times still holds 59% of its start value (−600) and looks
    /// worse than it is: the table then preferred whatever the rule chose most often in that
    /// state over what it chose this time. Exploration tries the other actions.
    fn choose(&mut self, state: usize, valid: &[usize], wanted: usize) -> usize {
        if self.rng.random::<f64>() < self.learner.epsilon() {
            return valid[self.rng.random_range(0..valid.len())];
        }
        let experienced = |a: usize| self.visits.get(state, a) >= EXPERIENCED;
        if self.settings.builder_policy == BuilderPolicy::Rule || !experienced(wanted) {
            return wanted;
        }
        let candidates: Vec<usize> = valid.iter().copied().filter(|&a| experienced(a)).collect();
        let row = self.learner.table().row(state);
        let best = candidates
            .iter()
            .map(|&a| row[a])
            .fold(f64::NEG_INFINITY, f64::max);
        // The table overrules the rule only where it values another action clearly higher (the
        // margin is checked first, so a table with no spread draws as it always did).
        if best <= row[wanted] + LEARNED_MARGIN {
            return wanted;
        }
        let ties: Vec<usize> = candidates.into_iter().filter(|&a| row[a] == best).collect();
        let chosen = ties[self.rng.random_range(0..ties.len())];
        let needed = self.needed_lead(state, chosen, wanted);
        if best <= row[wanted] + needed {
            return wanted;
        }
        log::debug!(
            "builders: the table overrules the rule in state {state}: {} ({:.0}) over {} ({:.0}, lead needed {needed:.0})",
            BuildAction::ALL[chosen].name(),
            row[chosen],
            BuildAction::ALL[wanted].name(),
            row[wanted]
        );
        chosen
    }

    /// How far `better`'s value must lead `rule`'s in `state` for the table to overrule the rule:
    /// [`LEARNED_MARGIN`], and where both values' spread is recorded also
    /// [`OVERRULE_DEVIATIONS`] times the noise of their difference, so that a lead the noise of
    /// a few games can make does not change the play. Tables trained before the spread was kept
    /// have the margin alone.
    pub fn needed_lead(&self, state: usize, better: usize, rule: usize) -> f64 {
        let noise = |a: usize| {
            braiin_learn::value_noise(
                self.spread().get(state, a),
                self.visits.get(state, a),
                LEARNING_RATE,
            )
        };
        match (noise(better), noise(rule)) {
            (Some(b), Some(r)) => LEARNED_MARGIN.max(OVERRULE_DEVIATIONS * b.hypot(r)),
            _ => LEARNED_MARGIN,
        }
    }
}

impl Manager for Builders {
    fn on_update(&mut self, ctx: &mut Context, frame: i32) {
        if !DECIDE.due(frame) {
            return;
        }
        let (game, world) = (&mut *ctx.game, ctx.world);
        let (metal, energy) = economy(game);
        self.situation_now = Some(Situation::of(world, ctx.threat, (metal, energy)));
        self.sync_agents(game, world);
        self.check_timeouts(game, world, frame);
        self.failed_sites.retain(|&(_, until)| until > frame);
        self.decide_all(game, world, ctx.threat, frame);
    }

    fn on_unit_created(&mut self, _ctx: &mut Context, unit: UnitId, builder: Option<UnitId>) {
        let task = builder
            .and_then(|b| self.agents.get_mut(&b))
            .and_then(|a| a.task.as_mut());
        if let Some(task) = task.filter(|t| t.building.is_none()) {
            task.building = Some(unit);
        }
    }

    fn on_unit_finished(&mut self, ctx: &mut Context, unit: UnitId) {
        if ctx.world.role_of(unit) == Some(Role::Factory) {
            self.factories_finished += 1;
        }
        if let Some(b) = self.builder_of(unit) {
            self.end_task(ctx.game, ctx.world, b, TaskEnd::Finished);
        }
    }

    fn on_unit_idle(&mut self, ctx: &mut Context, unit: UnitId) {
        let frame = ctx.frame();
        let stale = self
            .task(unit)
            .is_some_and(|t| frame - t.sent_frame > IDLE_GRACE);
        if stale {
            self.end_task(ctx.game, ctx.world, unit, TaskEnd::Failed);
        } else if let Some(a) = self.agents.get_mut(&unit) {
            // A helper whose help is over (the construction it assisted is done) decides again at
            // the next round instead of standing by.
            if a.task.is_none() && frame < a.helping_until && frame - a.helping_since > IDLE_GRACE {
                a.helping_until = frame;
                a.wait_until = frame;
            }
        }
    }

    fn on_unit_destroyed(&mut self, ctx: &mut Context, unit: UnitId, _attacker: Option<UnitId>) {
        if let Some(a) = self.agents.remove(&unit) {
            if a.agent.unlearnt() {
                self.fallen.push(a.agent);
            }
        }
        if let Some(b) = self.builder_of(unit) {
            self.end_task(ctx.game, ctx.world, b, TaskEnd::Failed);
        }
    }
}

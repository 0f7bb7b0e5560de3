//! The builders (thesis ch. 4): every mobile builder, the commander included, is an agent; all
//! share one Q-table. An agent's state is the team's economy in intervals and how many of the other
//! builders run each action (approach 3); its actions are metal extractor, energy building and
//! factory. Decisions are taken per agent when its own action ends (tau_cont), the economy reward
//! of a finished factory goes to every agent and is picked up at the end of each one's action, and
//! every action costs its duration (time-based reward).
//!
//! Orders are asynchronous, so each agent tracks its own task: the order was sent at a frame; the
//! unit it started arrives as `UnitCreated` with this builder; the task ends when that unit is
//! finished or destroyed, when the builder reports idle well after the order, or on a timeout.
//!
//! The greedy (non-exploring) choice is a rule by default (`BuilderPolicy::Rule`: learnt tables
//! played worse than it); with `BuilderPolicy::Learned` the table's values make it in states where
//! every offered action was started five times, the rule elsewhere (see `Builders::choose`). The
//! table learns from every game either way. Around the choice, a few rules keep a game playable by
//! narrowing what is offered:
//! - an action is offered only where it can build: a free metal spot that no superior enemy threat
//!   covers and where no order failed in the last two minutes; a site for energy or a factory that
//!   leaves every factory's exit lane free (and, for a factory, whose own lane is free);
//! - energy is not offered while the energy store is at least 80% full and still filling;
//! - another factory is not offered while the metal income is less than 1.25 times what one more
//!   factory draws making its best combat unit (the builders need metal too), unless the metal
//!   store is more than half full, and never while the energy store is empty; the first factory is
//!   always offered;
//! - a builder offered nothing assists the nearest factory for a while;
//! - defence towers are not a learned action: once enemies have been seen, an idle builder first
//!   builds a tower by the factory or extractor with the fewest towers, one for every three of
//!   them, and one more for every three enemy units known near the base (at most six more).

use super::build_choice::{self, Masks};
use super::catalog::{Catalog, Role};
pub use super::learning::{BuilderPolicy, LearningSettings};
use super::learning::{DEFAULT_EPSILON, EXPERIENCED};
use super::manager::{every, Context, Every, Manager};
use super::threat::{ThreatLevel, ThreatMap};
use super::world::World;
use crate::game::{Game, Order, Pos, Resource, ResourceState, UnitDefId, UnitId};
use braiin_learn::concurrency::{Approach, ConcurrencyEncoder};
use braiin_learn::encode::{EncoderDescription, Intervals, ProductEncoder};
use braiin_learn::{Agent, Hyperparameters, Learner, QTable, UpdateRule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

/// The builders' actions, in table order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BuildAction {
    MetalExtractor = 0,
    EnergyBuilding = 1,
    Factory = 2,
}

impl BuildAction {
    pub const ALL: [BuildAction; 3] = [
        BuildAction::MetalExtractor,
        BuildAction::EnergyBuilding,
        BuildAction::Factory,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            BuildAction::MetalExtractor => "metal extractor",
            BuildAction::EnergyBuilding => "energy building",
            BuildAction::Factory => "factory",
        }
    }
}

/// The builders' state space and reward, shared by the AI and by offline training (`braiin train`
/// uses this same type so its tables load here).
#[derive(Clone, Debug)]
pub struct BuilderModel {
    /// Metal stored, metal gain, energy stored, energy gain. Stored amounts are absolute: games give
    /// storage from 1000 to a million, and what matters for building is the amount at hand.
    pub metal_stored: Intervals,
    pub metal_gain: Intervals,
    pub energy_stored: Intervals,
    pub energy_gain: Intervals,
    pub concurrency: ConcurrencyEncoder,
    encoder: ProductEncoder,
}

/// Name of the builders' state space; part of the saved description, so a change refuses old tables.
pub const BUILDER_STATE_SPACE: &str = "builders: economy intervals x concurrency approach 3, v2";

/// The amount of a resource that counts as a full store for the state and the reward.
pub const FULL_STORE: f64 = 1000.0;

/// Builders counted in the concurrency state (the agent itself and this many minus one others).
pub const MAX_COUNTED_BUILDERS: usize = 4;

impl BuilderModel {
    /// The standard layout: 6 intervals per economy variable, approach 3 over up to 4 builders.
    pub fn standard() -> Self {
        let iv = |low, high| Intervals::new(low, high, 6).expect("constant intervals are valid");
        let metal_stored = iv(0.0, FULL_STORE);
        let metal_gain = iv(-10.0, 20.0);
        let energy_stored = iv(0.0, FULL_STORE);
        let energy_gain = iv(-100.0, 200.0);
        let concurrency = ConcurrencyEncoder::new(
            Approach::Counts,
            MAX_COUNTED_BUILDERS,
            BuildAction::ALL.len(),
        )
        .expect("constant concurrency encoder is valid");
        let encoder = ProductEncoder::new(
            BUILDER_STATE_SPACE,
            [
                metal_stored.variable("metal stored [0,1000]"),
                metal_gain.variable("metal gain [-10,20]/s"),
                energy_stored.variable("energy stored [0,1000]"),
                energy_gain.variable("energy gain [-100,200]/s"),
                concurrency.variable("other builders per action"),
            ],
        )
        .expect("constant encoder is valid");
        BuilderModel {
            metal_stored,
            metal_gain,
            energy_stored,
            energy_gain,
            concurrency,
            encoder,
        }
    }

    pub fn description(&self) -> EncoderDescription {
        self.encoder.description()
    }

    pub fn state_count(&self) -> usize {
        self.encoder.state_count()
    }

    pub fn action_count(&self) -> usize {
        BuildAction::ALL.len()
    }

    /// The state of an agent: the economy, and `others[a]` other builders running action `a`
    /// (more builders than counted are cut off, the first actions' counts kept).
    pub fn encode(
        &self,
        metal: &ResourceState,
        energy: &ResourceState,
        others: [usize; 3],
    ) -> usize {
        let mut counts = others;
        let mut room = MAX_COUNTED_BUILDERS - 1;
        for c in &mut counts {
            *c = (*c).min(room);
            room -= *c;
        }
        let values = [
            self.metal_stored.index(metal.current as f64),
            self.metal_gain.index(metal.gain() as f64),
            self.energy_stored.index(energy.current as f64),
            self.energy_gain.index(energy.gain() as f64),
            self.concurrency
                .encode_counts(&counts)
                .expect("counts are clamped to the encoder's agents"),
        ];
        self.encoder
            .encode(&values)
            .expect("interval indices are in range")
    }

    /// The economy reward of a finished factory, in [0, 200]: the worse resource's gain on the gain
    /// intervals' scale, [0, 100], plus the lower stored amount as a share of a full store, [0, 100].
    pub fn economy_reward(&self, metal: &ResourceState, energy: &ResourceState) -> f64 {
        let scale = |iv: &Intervals, x: f32| {
            ((x as f64 - iv.low()) / (iv.high() - iv.low())).clamp(0.0, 1.0) * 100.0
        };
        let gain =
            scale(&self.metal_gain, metal.gain()).min(scale(&self.energy_gain, energy.gain()));
        let stored = (fullness(metal).min(fullness(energy))).clamp(0.0, 1.0) * 100.0;
        gain + stored
    }

    /// The learning settings: SMDP Q-learning with time in game seconds, the thesis' alpha and
    /// epsilon, a discount per second, and a time penalty of 1/5 per second (ch. 4's time factor).
    pub fn hyperparameters() -> Hyperparameters {
        Hyperparameters {
            rule: UpdateRule::Smdpq,
            alpha: 0.1,
            gamma: 0.99,
            epsilon: DEFAULT_EPSILON,
            time_penalty: 0.2,
            ..Hyperparameters::default()
        }
    }

    pub fn empty_table(&self) -> QTable {
        QTable::new(self.state_count(), self.action_count(), 0.0).expect("non-empty table")
    }
}

/// The stored amount as a share of a full store (the team's storage, if smaller, counts as full).
fn fullness(r: &ResourceState) -> f64 {
    let full = (r.storage as f64).clamp(1.0, FULL_STORE);
    (r.current as f64 / full).clamp(0.0, 1.0)
}

/// What a task builds: a learned action, or a defence tower the rules asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskKind {
    Learned(BuildAction),
    Defence,
}

impl TaskKind {
    pub fn name(self) -> &'static str {
        match self {
            TaskKind::Learned(a) => a.name(),
            TaskKind::Defence => "defence",
        }
    }
}

/// A build order of one builder, sent and not yet done.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    pub kind: TaskKind,
    pub def: UnitDefId,
    pub site: Pos,
    pub sent_frame: i32,
    /// The construction it started, once the host reported it.
    pub building: Option<UnitId>,
    /// The frame after which the task is given up.
    pub deadline: i32,
}

#[derive(Default)]
struct BuilderAgent {
    agent: Agent,
    task: Option<Task>,
    /// Do not decide before this frame (after a failed order, or while held by another manager).
    wait_until: i32,
    /// Helping (assisting, guarding, patrolling) since and until these frames.
    helping_since: i32,
    helping_until: i32,
}

/// How a builder's action ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskEnd {
    Finished,
    Failed,
}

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

pub struct Builders {
    pub model: BuilderModel,
    pub learner: Learner,
    /// How often each action was started in each state (same layout as the table).
    pub visits: QTable,
    settings: LearningSettings,
    agents: BTreeMap<UnitId, BuilderAgent>,
    rng: ChaCha8Rng,
    /// Builders another manager holds (e.g. a retreating commander): no decisions for them.
    held: Vec<UnitId>,
    /// Sites where an order failed, and until which frame they are avoided.
    failed_sites: Vec<(Pos, i32)>,
    pub factories_finished: u32,
    pub actions_started: [u32; 3],
    pub defences_started: u32,
    /// Times a builder with nothing worth building was sent to help (assist, guard, patrol).
    pub assists: u32,
    /// Types whose site search failed lately.
    masks: Masks,
    /// Builder-frames without a task and not helping (waiting after a failure, or nothing to do).
    pub idle_frames: u64,
    /// Builder-frames spent helping for want of anything to build.
    pub helping_frames: u64,
}

impl Builders {
    pub fn new(table: QTable, visits: QTable, settings: LearningSettings, seed: u64) -> Self {
        let mut learner = Learner::new(table, BuilderModel::hyperparameters())
            .expect("the builders' hyperparameters are valid");
        learner.set_epsilon(settings.epsilon);
        Builders {
            model: BuilderModel::standard(),
            learner,
            visits,
            settings,
            agents: BTreeMap::new(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            held: Vec::new(),
            failed_sites: Vec::new(),
            factories_finished: 0,
            actions_started: [0; 3],
            defences_started: 0,
            assists: 0,
            masks: Masks::default(),
            idle_frames: 0,
            helping_frames: 0,
        }
    }

    pub fn table(&self) -> &QTable {
        self.learner.table()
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

    /// A factory was finished: every agent gets the economy reward, each at the end of its action.
    fn factory_finished(&mut self, game: &dyn Game) {
        self.factories_finished += 1;
        let (metal, energy) = economy(game);
        let reward = self.model.economy_reward(&metal, &energy);
        for a in self.agents.values_mut() {
            self.learner.defer_reward(&mut a.agent, reward);
        }
        log::info!(
            "factory {} finished, economy reward {reward:.1}",
            self.factories_finished
        );
    }

    /// The other builders' running actions, counted per action.
    fn others(&self, me: UnitId) -> [usize; 3] {
        let mut counts = [0; 3];
        let mut ids: Vec<&UnitId> = self.agents.keys().filter(|&&b| b != me).collect();
        ids.sort_unstable();
        for b in ids {
            if let Some(TaskKind::Learned(action)) = self.agents[b].task.as_ref().map(|t| t.kind) {
                counts[action.index()] += 1;
            }
        }
        counts
    }

    fn end_task(&mut self, game: &mut dyn Game, world: &World, builder: UnitId, end: TaskEnd) {
        let Some(a) = self.agents.get_mut(&builder) else {
            return;
        };
        let Some(task) = a.task.take() else {
            return;
        };
        log::debug!("builder {builder}: {} {:?}", task.kind.name(), end);
        let time = game.frame() as f64 / 30.0;
        if end == TaskEnd::Failed {
            a.wait_until = game.frame() + 45;
            self.failed_sites
                .push((task.site, game.frame() + FAILED_SITE_MEMORY));
        }
        if self.settings.learning && a.agent.pending().is_some() {
            let (metal, energy) = economy(game);
            let others = self.others(builder);
            let state = self.model.encode(&metal, &energy, others);
            let a = self.agents.get_mut(&builder).expect("agent exists");
            if let Err(e) = self.learner.complete(&mut a.agent, state, time) {
                log::warn!("builder {builder}: learning update failed: {e}");
            }
        } else {
            a.agent.abandon();
        }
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
            if !self.defend(game, world, b, frame) {
                self.decide(game, world, threat, b, frame);
            }
        }
    }

    /// Towers wanted now: none before enemies were seen, then one per three factories and
    /// extractors.
    fn defences_wanted(&self, world: &World) -> usize {
        if world.enemies_seen == 0 {
            return 0;
        }
        let base = world.base();
        let raiders = world
            .enemies
            .values()
            .filter(|e| e.pos.distance_2d(base) < RAID_DEFENCE_RADIUS && world.is_mobile(e))
            .count();
        (world.count_finished(Role::Factory) + world.count_finished(Role::MetalExtractor))
            .div_ceil(3)
            + (raiders / 3).min(MAX_RAID_DEFENCES)
    }

    /// Start a defence tower with `builder` if the rules want one; true if an order went out.
    fn defend(&mut self, game: &mut dyn Game, world: &World, builder: UnitId, frame: i32) -> bool {
        let planned = self
            .agents
            .values()
            .filter(|a| a.task.as_ref().is_some_and(|t| t.kind == TaskKind::Defence))
            .count();
        let have = world.count_finished(Role::Defence) + planned;
        if have >= self.defences_wanted(world) {
            return false;
        }
        let Some(def) = world.own.get(&builder).map(|u| u.def) else {
            return false;
        };
        // Once enemy aircraft were seen, every third tower shoots at them.
        let anti_air_towers = world
            .own
            .values()
            .filter(|u| {
                world.catalog.role(u.def) == Role::Defence
                    && world.catalog.def(u.def).is_some_and(|d| d.is_anti_air())
            })
            .count();
        let anti_air = world.enemy_aircraft_seen > 0 && anti_air_towers * 3 < have + 1;
        let (metal, _) = economy(game);
        let tower = [anti_air, false]
            .into_iter()
            .flat_map(|aa| world.catalog.defence_candidates(def, aa))
            .find(|&t| build_choice::affordable(world, t, &metal));
        let Some(tower) = tower else {
            return false;
        };
        let Some(me) = game.unit(builder) else {
            return false;
        };
        // The factory or extractor with the fewest towers by it, the nearest to this builder first.
        let towers: Vec<Pos> = world
            .own_positions(game, Role::Defence)
            .into_iter()
            .chain(
                self.agents
                    .values()
                    .filter_map(|a| a.task.as_ref())
                    .filter(|t| t.kind == TaskKind::Defence)
                    .map(|t| t.site),
            )
            .collect();
        let cover = |p: &Pos| {
            towers
                .iter()
                .filter(|t| t.distance_2d(*p) <= DEFENDED_RADIUS)
                .count()
        };
        let mut anchors: Vec<(usize, Pos)> = world
            .own_positions(game, Role::Factory)
            .into_iter()
            .chain(world.own_positions(game, Role::MetalExtractor))
            .filter(|p| {
                world.catalog.role(def) != Role::Commander
                    || p.distance_2d(world.base()) <= COMMANDER_RANGE
            })
            .map(|p| (cover(&p), p))
            .collect();
        anchors.sort_by(|a, b| {
            a.0.cmp(&b.0)
                .then(a.1.distance_2d(me.pos).total_cmp(&b.1.distance_2d(me.pos)))
        });
        let anchors = anchors.into_iter().map(|(_, p)| p);
        // In front of the anchor, towards where the enemy comes from.
        let site = anchors.into_iter().take(3).find_map(|anchor| {
            let near = step_towards(anchor, world.enemy_start_guess, 120.0);
            find_clear_site(game, world, tower, near, 200.0).filter(|p| !self.recently_failed(*p))
        });
        let Some(site) = site else {
            return false;
        };
        let facing = facing_towards(site, world.map.width, world.map.height);
        if let Err(e) = game.order(
            builder,
            Order::Build {
                def: tower,
                pos: site,
                facing,
            },
        ) {
            log::warn!("builder {builder}: defence order refused: {e}");
            return false;
        }
        self.defences_started += 1;
        let deadline =
            frame + deadline_frames(&world.catalog, def, tower, me.pos.distance_2d(site));
        let a = self.agents.get_mut(&builder).expect("agent");
        // A rule's task is no learning step; rewards meanwhile wait for the next one.
        a.agent.abandon_if_pending();
        a.task = Some(Task {
            kind: TaskKind::Defence,
            def: tower,
            site,
            sent_frame: frame,
            building: None,
            deadline,
        });
        log::debug!(
            "builder {builder}: defence at ({:.0}, {:.0})",
            site.x,
            site.z
        );
        true
    }

    /// A builder with nothing to build helps for a while: it assists the nearest construction of
    /// ours, else guards (assists) the nearest factory, else patrols towards the base (which
    /// repairs and reclaims on the way).
    fn help(
        &mut self,
        game: &mut dyn Game,
        world: &World,
        builder: UnitId,
        def: UnitDefId,
        at: Pos,
        frame: i32,
    ) {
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
        let (order, what) = if let Some(c) = nearest(constructions) {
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
        if game.order(builder, order).is_ok() {
            self.assists += 1;
            log::debug!("builder {builder}: {what}");
            let a = self.agents.get_mut(&builder).expect("agent");
            a.helping_since = frame;
            a.helping_until = frame + ASSIST_FRAMES;
        }
        self.agents.get_mut(&builder).expect("agent").wait_until = frame + ASSIST_FRAMES;
    }

    fn recently_failed(&self, site: Pos) -> bool {
        self.failed_sites
            .iter()
            .any(|(p, _)| p.distance_2d(site) < SITE_MATCH)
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
        let (metal, energy) = economy(game);
        let state = self.model.encode(&metal, &energy, self.others(builder));
        let claimed: Vec<Pos> = self
            .agents
            .values()
            .filter_map(|a| a.task.as_ref())
            .filter(|t| t.kind == TaskKind::Learned(BuildAction::MetalExtractor))
            .map(|t| t.site)
            .chain(self.failed_sites.iter().map(|&(p, _)| p))
            .collect();
        // Where each action would build, if it can at all and it is worth it; else why not.
        let mut cx = PlanContext {
            metal: &metal,
            energy: &energy,
            frame,
            masks: &mut self.masks,
        };
        let mut why = Vec::new();
        let mut plans: Vec<Option<(UnitDefId, Pos)>> = Vec::new();
        // One new factory at a time: builders sent to the same site would only get in each
        // other's way (the host makes the later ones assist, and their orders end unreported).
        let factory_underway = self.agents.iter().any(|(&b, a)| {
            b != builder
                && a.task
                    .as_ref()
                    .is_some_and(|t| t.kind == TaskKind::Learned(BuildAction::Factory))
        });
        for &action in &BuildAction::ALL {
            if action == BuildAction::Factory && factory_underway {
                why.push("factory: another builder is starting one".into());
                plans.push(None);
                continue;
            }
            if !worth_it(world, def, action, &metal, &energy) {
                why.push(format!("{}: not worth it now", action.name()));
                plans.push(None);
                continue;
            }
            let planned = plan(game, world, threat, def, me.pos, action, &claimed, &mut cx);
            let planned = match planned {
                Ok((_, site))
                    if self
                        .failed_sites
                        .iter()
                        .any(|(p, _)| p.distance_2d(site) < SITE_MATCH) =>
                {
                    Err(format!(
                        "an order at ({:.0}, {:.0}) failed lately",
                        site.x, site.z
                    ))
                }
                other => other,
            };
            match planned {
                Ok(p) => plans.push(Some(p)),
                Err(e) => {
                    why.push(format!("{}: {e}", action.name()));
                    plans.push(None);
                }
            }
        }
        let valid: Vec<usize> = (0..plans.len()).filter(|&i| plans[i].is_some()).collect();
        if valid.is_empty() {
            log::debug!("builder {builder}: nothing to build ({})", why.join("; "));
            self.help(game, world, builder, def, me.pos, frame);
            return;
        }
        let first_factory = build_choice::factories_owned(world).is_empty()
            && !self.agents.values().any(|a| {
                a.task
                    .as_ref()
                    .is_some_and(|t| t.kind == TaskKind::Learned(BuildAction::Factory))
            });
        let factories_energy_draw: f32 = world
            .own
            .values()
            .filter(|u| world.catalog.role(u.def) == Role::Factory)
            .map(|u| world.catalog.factory_energy_draw(u.def))
            .sum();
        let action = self.choose(
            state,
            &valid,
            &metal,
            &energy,
            first_factory,
            factories_energy_draw,
        );
        let (target, site) = plans[action].expect("valid plan");
        let facing = facing_towards(site, world.map.width, world.map.height);
        if let Err(e) = game.order(
            builder,
            Order::Build {
                def: target,
                pos: site,
                facing,
            },
        ) {
            log::warn!("builder {builder}: build order refused: {e}");
            self.agents.get_mut(&builder).expect("agent").wait_until = frame + 90;
            return;
        }
        let action = BuildAction::ALL[action];
        self.actions_started[action.index()] += 1;
        let deadline =
            frame + deadline_frames(&world.catalog, def, target, me.pos.distance_2d(site));
        let time = frame as f64 / 30.0;
        let a = self.agents.get_mut(&builder).expect("agent");
        a.agent.abandon_if_pending();
        match self
            .learner
            .start(&mut a.agent, state, action.index(), time)
        {
            Ok(()) if self.settings.learning => {
                let seen = self.visits.get(state, action.index());
                self.visits.set(state, action.index(), seen + 1.0);
            }
            Ok(()) => {}
            Err(e) => log::warn!("builder {builder}: cannot start learning step: {e}"),
        }
        a.task = Some(Task {
            kind: TaskKind::Learned(action),
            def: target,
            site,
            sent_frame: frame,
            building: None,
            deadline,
        });
        log::debug!(
            "builder {builder}: {} at ({:.0}, {:.0})",
            action.name(),
            site.x,
            site.z
        );
    }

    /// Epsilon-greedy over the valid actions. In a state where some valid action was started fewer
    /// than `EXPERIENCED` times, the greedy choice is a simple economic rule, so an untrained
    /// table still plays sensibly:
    /// energy when energy runs down or is gone, the first factory when its metal is at hand and the
    /// metal income has begun, an extractor when metal is short or its income still low, else a
    /// factory. Exploration tries the other actions; once all are experienced, the values decide.
    fn choose(
        &mut self,
        state: usize,
        valid: &[usize],
        metal: &ResourceState,
        energy: &ResourceState,
        first_factory: bool,
        factories_energy_draw: f32,
    ) -> usize {
        if self.rng.random::<f64>() < self.learner.epsilon() {
            return valid[self.rng.random_range(0..valid.len())];
        }
        let row = self.learner.table().row(state);
        // The rule decides unless the learned policy is asked for, and even then until every valid
        // action of the state was started often enough: values from one or two samples are noise,
        // and games carried over with them played worse.
        if self.settings.builder_policy == BuilderPolicy::Rule
            || valid
                .iter()
                .any(|&a| self.visits.get(state, a) < EXPERIENCED)
        {
            // A store near empty means consumers are starved, whatever the gain reads.
            let wanted =
                if fullness(energy) < STARVED || (energy.gain() < 0.0 && fullness(energy) < 0.5) {
                    BuildAction::EnergyBuilding
                } else if first_factory
                    && fullness(metal) >= FIRST_FACTORY_METAL
                    && metal.income >= FIRST_FACTORY_INCOME
                {
                    // No factory yet and the metal for one at hand: an army and constructors
                    // sooner are worth more than one more extractor first.
                    BuildAction::Factory
                } else if fullness(metal) < 0.3 || metal.income < OPENING_METAL_INCOME {
                    BuildAction::MetalExtractor
                } else if energy.income < factories_energy_draw {
                    // The factories we have would drain the energy once they produce: energy
                    // before another factory.
                    BuildAction::EnergyBuilding
                } else {
                    BuildAction::Factory
                };
            return if valid.contains(&wanted.index()) {
                wanted.index()
            } else {
                valid[0]
            };
        }
        let best = valid
            .iter()
            .map(|&a| row[a])
            .fold(f64::NEG_INFINITY, f64::max);
        let ties: Vec<usize> = valid.iter().copied().filter(|&a| row[a] == best).collect();
        ties[self.rng.random_range(0..ties.len())]
    }
}

impl Manager for Builders {
    fn on_update(&mut self, ctx: &mut Context, frame: i32) {
        if !DECIDE.due(frame) {
            return;
        }
        let (game, world) = (&mut *ctx.game, ctx.world);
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
            self.factory_finished(ctx.game);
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
        if let Some(mut a) = self.agents.remove(&unit) {
            a.agent.abandon();
        }
        if let Some(b) = self.builder_of(unit) {
            self.end_task(ctx.game, ctx.world, b, TaskEnd::Failed);
        }
    }
}

/// Metal and energy now (zeros if the host cannot tell).
pub fn economy(game: &dyn Game) -> (ResourceState, ResourceState) {
    (
        game.economy(Resource::Metal).unwrap_or_default(),
        game.economy(Resource::Energy).unwrap_or_default(),
    )
}

/// Whether `action` is worth offering to the learner now (the rules in the module docs).
fn worth_it(
    world: &World,
    def: UnitDefId,
    action: BuildAction,
    metal: &ResourceState,
    energy: &ResourceState,
) -> bool {
    match action {
        BuildAction::MetalExtractor => true,
        BuildAction::EnergyBuilding => fullness(energy) < ENERGY_FULL || energy.gain() < 0.0,
        BuildAction::Factory => {
            let factories = world.count_finished(Role::Factory);
            if factories == 0 || fullness(metal) > 0.5 {
                return true;
            }
            if fullness(energy) < STARVED {
                return false;
            }
            let draw = build_choice::factory_candidates(world, def, metal, energy)
                .first()
                .copied()
                .or_else(|| world.catalog.best_factory(def))
                .map_or(0.0, |f| world.catalog.factory_metal_draw(f));
            metal.income >= FACTORY_INCOME_MARGIN * draw * (factories + 1) as f32
        }
    }
}

/// With no factory yet, a metal store at least this full makes the rule build one first...
const FIRST_FACTORY_METAL: f64 = 0.5;
/// ...once the metal income is this much (per second; in BA: the commander and two extractors).
const FIRST_FACTORY_INCOME: f32 = 5.0;
/// A store below this share of full starves its consumers.
const STARVED: f64 = 0.05;
/// Below this metal income (per second) an untrained state prefers extractors.
const OPENING_METAL_INCOME: f32 = 8.0;
/// Metal income per metal a factory draws that an extra factory needs (the rest feeds builders).
const FACTORY_INCOME_MARGIN: f32 = 1.25;

/// A builder with nothing worth building helps this long before it decides again.
const ASSIST_FRAMES: i32 = 30 * 15;
/// Constructions farther than this from a builder are not its to assist.
const HELP_RADIUS: f32 = 1500.0;

/// Sites closer than this are the same site.
const SITE_MATCH: f32 = 48.0;

/// What `plan` needs besides the world: the economy, the frame and the types masked after a failed
/// site search (`plan` masks more when a search fails).
struct PlanContext<'a> {
    metal: &'a ResourceState,
    energy: &'a ResourceState,
    frame: i32,
    masks: &'a mut Masks,
}

/// What and where `builder` (of type `def`, at `at`) would build for `action`, or why it cannot:
/// the candidates in order of preference (see `build_choice`), the first with a site wins; one
/// whose site search fails is masked for a while.
#[allow(clippy::too_many_arguments)]
fn plan(
    game: &dyn Game,
    world: &World,
    threat: &ThreatMap,
    def: UnitDefId,
    at: Pos,
    action: BuildAction,
    claimed: &[Pos],
    cx: &mut PlanContext,
) -> Result<(UnitDefId, Pos), String> {
    let catalog = &world.catalog;
    let name = |d: UnitDefId| catalog.def(d).map_or(String::new(), |d| d.name.clone());
    match action {
        BuildAction::MetalExtractor => {
            let target = catalog
                .best_extractor(def)
                .ok_or_else(|| "builds no extractor".to_string())?;
            let mut spots = world.free_metal_spots(game, claimed);
            // An advanced extractor replaces a lesser one of ours on its spot.
            let upgrades = upgradable_spots(game, world, target, claimed);
            spots.extend(upgrades.iter().copied());
            // Builders sent under superior enemy fire only feed the enemy, and so are those sent
            // next to an armed enemy we saw lately (the threat map's cells are coarse).
            spots.retain(|s| threat.compare(*s) != ThreatLevel::Inferior);
            let armed: Vec<Pos> = world
                .enemies
                .values()
                .filter(|e| world.frame - e.seen_frame < ENEMY_MEMORY)
                .filter(|e| {
                    e.def
                        .and_then(|d| catalog.def(d))
                        .map_or(true, |d| d.ground_dps() > 0.0)
                })
                .map(|e| e.pos)
                .collect();
            spots.retain(|s| armed.iter().all(|e| e.distance_2d(*s) > ENEMY_CLEARANCE));
            // The commander, whose death loses the game, expands only near the base.
            if catalog.role(def) == Role::Commander {
                spots.retain(|s| s.distance_2d(world.base()) <= COMMANDER_RANGE);
            }
            if spots.is_empty() {
                return Err(format!(
                    "no free, unthreatened metal spot for {}",
                    name(target)
                ));
            }
            // The nearest first, a spot on the enemy's side of the map counting farther.
            let base = world.base();
            let enemy = world.enemy_start_guess;
            let key = |s: &Pos| {
                s.distance_2d(at)
                    + ENEMY_SIDE_PENALTY * (s.distance_2d(base) - s.distance_2d(enemy)).max(0.0)
            };
            spots.sort_by(|a, b| key(a).total_cmp(&key(b)));
            // The nearest few only: far spots belong to later expansion, and each query costs.
            spots
                .into_iter()
                .take(4)
                .find_map(|s| {
                    let site = game.find_build_site(target, s, 64.0)?;
                    let upgrade = upgrades.iter().any(|u| u.distance_2d(s) < 1.0);
                    (!upgrade || site.distance_2d(s) <= UPGRADE_MATCH).then_some(site)
                })
                .map(|p| (target, p))
                .ok_or_else(|| format!("no site for {} on the 4 nearest spots", name(target)))
        }
        BuildAction::EnergyBuilding => {
            let candidates = build_choice::energy_candidates(world, def, cx.metal);
            if candidates.is_empty() {
                return Err("builds no energy building this map powers".into());
            }
            let near = towards(world.base(), at, 0.5);
            let mut why = Vec::new();
            for target in candidates {
                if let Some(until) = cx.masks.masked(target, cx.frame) {
                    why.push(format!("{} masked until frame {until}", name(target)));
                    continue;
                }
                let needs_geo = catalog.def(target).is_some_and(|d| d.needs_geo);
                let centre = if needs_geo {
                    world
                        .map
                        .geo_vents
                        .iter()
                        .copied()
                        .min_by(|a, b| a.distance_2d(at).total_cmp(&b.distance_2d(at)))
                        .unwrap_or(near)
                } else {
                    build_choice::search_centre(world, target, near)
                };
                let radius = if needs_geo { 300.0 } else { 800.0 };
                match find_clear_site(game, world, target, centre, radius) {
                    Some(p) => return Ok((target, p)),
                    None => {
                        cx.masks.mask(target, cx.frame);
                        why.push(format!("no placeable site for {}", name(target)));
                    }
                }
            }
            Err(why.join(", "))
        }
        BuildAction::Factory => {
            let candidates = build_choice::factory_candidates(world, def, cx.metal, cx.energy);
            if candidates.is_empty() {
                return Err("builds no factory this map allows".into());
            }
            // Factories go between the base and the map centre, so their units come out forwards.
            let centre = Pos::new(world.map.width / 2.0, 0.0, world.map.height / 2.0);
            let near = towards(world.base(), centre, 0.15);
            let mut why = Vec::new();
            for target in candidates {
                if let Some(until) = cx.masks.masked(target, cx.frame) {
                    why.push(format!("{} masked until frame {until}", name(target)));
                    continue;
                }
                let at = build_choice::search_centre(world, target, near);
                match find_clear_site(game, world, target, at, 1200.0) {
                    Some(p) => return Ok((target, p)),
                    None => {
                        cx.masks.mask(target, cx.frame);
                        why.push(format!("no placeable site for {}", name(target)));
                    }
                }
            }
            Err(why.join(", "))
        }
    }
}

/// Metal spots this close to an armed enemy seen in the last [`ENEMY_MEMORY`] frames are avoided.
const ENEMY_CLEARANCE: f32 = 600.0;
const ENEMY_MEMORY: i32 = 30 * 60;
/// How much farther a spot counts per elmo it is nearer the enemy's start than ours.
const ENEMY_SIDE_PENALTY: f32 = 0.5;

/// A site for an upgraded extractor farther than this from the old one's spot is off the spot.
const UPGRADE_MATCH: f32 = 16.0;

/// Where our extractors extract less than `target` would (so `target` may replace them), unless
/// claimed.
fn upgradable_spots(
    game: &dyn Game,
    world: &World,
    target: UnitDefId,
    claimed: &[Pos],
) -> Vec<Pos> {
    let catalog = &world.catalog;
    let depth = catalog.def(target).map_or(0.0, |d| d.extracts_metal);
    game.own_units()
        .into_iter()
        .filter(|u| u.is_finished())
        .filter(|u| {
            u.def.is_some_and(|d| {
                catalog.role(d) == Role::MetalExtractor
                    && catalog.def(d).is_some_and(|d| d.extracts_metal < depth)
            })
        })
        .map(|u| u.pos)
        .filter(|p| claimed.iter().all(|c| c.distance_2d(*p) > SITE_MATCH))
        .collect()
}

fn towards(from: Pos, to: Pos, t: f32) -> Pos {
    Pos::new(
        from.x + (to.x - from.x) * t,
        from.y,
        from.z + (to.z - from.z) * t,
    )
}

/// A build site for `def` near `near` that leaves every factory's exit free: the host's site
/// search knows nothing of the lane units leave a factory by, and a building there traps them.
/// Tries `near`, then places around it.
fn find_clear_site(
    game: &dyn Game,
    world: &World,
    def: UnitDefId,
    near: Pos,
    radius: f32,
) -> Option<Pos> {
    let factories: Vec<Pos> = world
        .own
        .iter()
        .filter(|(_, u)| world.catalog.role(u.def) == Role::Factory)
        .filter_map(|(&id, _)| game.unit(id))
        .map(|u| u.pos)
        .collect();
    let size = world
        .catalog
        .def(def)
        .map_or(0.0, |d| d.footprint.0.max(d.footprint.1) as f32 * 8.0);
    let candidates = std::iter::once(near).chain((0..8).map(|i| {
        let angle = i as f32 * std::f32::consts::FRAC_PI_4;
        Pos::new(
            near.x + 250.0 * angle.cos(),
            near.y,
            near.z + 250.0 * angle.sin(),
        )
    }));
    // A new factory's own lane must be free of metal spots and of our buildings.
    let obstacles: Vec<Pos> = if world.catalog.role(def) == Role::Factory {
        world
            .own
            .iter()
            .filter(|(_, u)| world.catalog.def(u.def).is_some_and(|d| !d.can_move))
            .filter_map(|(&id, _)| game.unit(id))
            .map(|u| u.pos)
            .chain(world.map.metal_spots.iter().copied())
            .collect()
    } else {
        Vec::new()
    };
    for centre in candidates {
        if let Some(site) = game.find_build_site(def, centre, radius) {
            let blocks = factories
                .iter()
                .any(|&f| f.distance_2d(site) > 1.0 && in_exit_lane(world, f, site, size));
            let blocked = obstacles
                .iter()
                .any(|&o| in_exit_lane(world, site, o, OBSTACLE_HALF_SIZE));
            if !blocks && !blocked {
                return Some(site);
            }
        }
    }
    None
}

/// Half the size of a building or spot counted as an obstacle in a factory's lane.
const OBSTACLE_HALF_SIZE: f32 = 24.0;

/// Whether a building of half-size `half` at `site` stands in the exit lane of the factory at
/// `factory` (which faces the map centre, as all of ours are built).
fn in_exit_lane(world: &World, factory: Pos, site: Pos, half: f32) -> bool {
    let (dx, dz) = match facing_towards(factory, world.map.width, world.map.height) {
        0 => (0.0, 1.0),
        1 => (1.0, 0.0),
        2 => (0.0, -1.0),
        _ => (-1.0, 0.0),
    };
    let (rx, rz) = (site.x - factory.x, site.z - factory.z);
    let along = rx * dx + rz * dz;
    let across = (rx * dz - rz * dx).abs();
    along > -half && along < EXIT_LANE_LENGTH + half && across < EXIT_LANE_HALF_WIDTH + half
}

/// The lane kept free in front of a factory: this long from its centre...
const EXIT_LANE_LENGTH: f32 = 320.0;
/// ...and this wide on each side of its axis.
const EXIT_LANE_HALF_WIDTH: f32 = 64.0;

/// `distance` elmos from `from` on the way to `to` (or `to`, if nearer).
fn step_towards(from: Pos, to: Pos, distance: f32) -> Pos {
    let d = from.distance_2d(to);
    if d <= distance {
        return to;
    }
    towards(from, to, distance / d)
}

/// Face the map centre: 0 south (+z), 1 east (+x), 2 north, 3 west.
fn facing_towards(site: Pos, width: f32, height: f32) -> i32 {
    let dx = width / 2.0 - site.x;
    let dz = height / 2.0 - site.z;
    if dx.abs() > dz.abs() {
        if dx > 0.0 {
            1
        } else {
            3
        }
    } else if dz > 0.0 {
        0
    } else {
        2
    }
}

/// Frames a build order may take before it is given up: walking at half speed, building at a third of
/// the builder's rate (shortages slow construction), plus a minute.
fn deadline_frames(catalog: &Catalog, builder: UnitDefId, target: UnitDefId, distance: f32) -> i32 {
    let (speed, work) = catalog
        .def(builder)
        .map(|d| (d.speed.max(0.1), d.worker_time.max(1.0)))
        .unwrap_or((1.0, 1.0));
    let build_time = catalog.def(target).map(|d| d.build_time).unwrap_or(0.0);
    let secs = distance / (speed * 0.5) + build_time / work * 3.0 + 60.0;
    (secs * 30.0).min(30.0 * 60.0 * 10.0) as i32
}

trait AbandonIfPending {
    fn abandon_if_pending(&mut self);
}

impl AbandonIfPending for Agent {
    /// A still-pending step (its task vanished without an end) is dropped, not learned from.
    fn abandon_if_pending(&mut self) {
        if self.pending().is_some() {
            self.abandon();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ai::catalog;
    use crate::ai::fake::FakeGame;

    fn world() -> (FakeGame, World) {
        let game = FakeGame::new(catalog::tests::test_defs());
        let world = World::new(&game);
        (game, world)
    }

    #[test]
    fn the_lane_in_front_of_a_factory_is_kept_free() {
        let (_, world) = world();
        // A factory in the map's south-west quarter faces the centre: east or north.
        let factory = Pos::new(500.0, 0.0, 3500.0);
        let ahead = match facing_towards(factory, world.map.width, world.map.height) {
            1 => Pos::new(650.0, 0.0, 3500.0),
            2 => Pos::new(500.0, 0.0, 3350.0),
            f => panic!("a factory south-west of the centre faced {f}"),
        };
        assert!(in_exit_lane(&world, factory, ahead, 16.0));
        // Behind it, or well to the side, is fine.
        let behind = Pos::new(2.0 * factory.x - ahead.x, 0.0, 2.0 * factory.z - ahead.z);
        assert!(!in_exit_lane(&world, factory, behind, 16.0));
        let side = Pos::new(
            factory.x + (ahead.z - factory.z) * 2.0,
            0.0,
            factory.z + (ahead.x - factory.x) * 2.0,
        );
        assert!(!in_exit_lane(&world, factory, side, 16.0));
    }

    #[test]
    fn another_factory_needs_the_metal_income_to_feed_it() {
        let (mut game, mut world) = world();
        let cmd = game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
        let lab = game.spawn(3, Pos::new(700.0, 0.0, 700.0), 0);
        world.refresh_own(&game);
        let def = world.own[&cmd].def;
        assert_eq!(world.count_finished(Role::Factory), 1, "{lab}");
        let draw = world.catalog.factory_metal_draw(UnitDefId(3));
        assert!(draw > 3.0, "lab draw {draw}");
        let state = |current: f32, income: f32| ResourceState {
            current,
            income,
            usage: 0.0,
            storage: 1000.0,
        };
        let energy = state(500.0, 50.0);
        let needed = FACTORY_INCOME_MARGIN * draw * 2.0;
        let offered = |metal: ResourceState, energy: ResourceState| {
            worth_it(&world, def, BuildAction::Factory, &metal, &energy)
        };
        assert!(!offered(state(100.0, needed - 0.5), energy));
        assert!(offered(state(100.0, needed + 0.5), energy));
        // Metal piling up: a factory is worth it whatever the income.
        assert!(offered(state(600.0, 1.0), energy));
        // Never into an empty energy store.
        assert!(!offered(state(100.0, needed + 0.5), state(10.0, 50.0)));
        // Energy into a full store is not offered; into a draining one it is.
        let full = state(900.0, 50.0);
        assert!(!worth_it(
            &world,
            def,
            BuildAction::EnergyBuilding,
            &full,
            &full
        ));
        let draining = ResourceState {
            usage: 80.0,
            ..full
        };
        assert!(worth_it(
            &world,
            def,
            BuildAction::EnergyBuilding,
            &full,
            &draining
        ));
    }
}

//! The builders' learning problem: what a game's build decisions depend on (the state), what they
//! choose among (the actions), and what they are paid for (the reward) — so that the table's
//! optimum is the build order that wins, not the one with the best-looking economy.
//!
//! - **State**: the game phase, the factories we have, whether an enemy holds the base, how our
//!   army compares with the enemy army we know of, the metal income, whether metal is at hand, the
//!   energy situation, and the rule's choice: eight small variables, 12,960 states. The rule's
//!   choice sums up what the rule sees and the other seven do not (towers short, the factories'
//!   energy draw, what can be placed), so each value is the return of its action where the rule
//!   chose as it does now, and the table's comparison with the rule's action is one step of policy
//!   improvement over the rule. Without it an action's value was that of the situations the rule
//!   chose it in, and the table overruled the rule for situations it was not in.
//! - **Actions**: metal extractor, energy building, factory (a tech-2 one once the economy carries
//!   it), defence tower, and assisting a factory (the builder's build power goes into the army):
//!   what the rules decide where a game is won or lost.
//! - **Reward**: time-based reward shaping (a penalty per game second, ch. 4), so a quick win is
//!   worth more than a long game; a large penalty when the game is lost, paid to every builder at
//!   the end. A won game ends the penalty; a game stopped by a time limit does not end it (the
//!   last steps bootstrap from the state they reached), so drawing is worth less than winning; and
//!   potential-based shaping (Eq. 2.4.3) by the state's factories, income and army,
//!   which speeds learning without changing which policy is best. The thesis' economy reward of a
//!   finished factory is gone: it paid for labs soon and full stores, which lost games (results.md).

use super::*;
use crate::ai::threat::{compare_threat, ThreatConfig};
use braiin_learn::encode::Variable;
use braiin_learn::Bootstrap;

/// The builders' actions, in table order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BuildAction {
    MetalExtractor = 0,
    EnergyBuilding = 1,
    Factory = 2,
    Defence = 3,
    /// Help the factories (or a construction) for a while: build power into units.
    Assist = 4,
}

impl BuildAction {
    pub const ALL: [BuildAction; 5] = [
        BuildAction::MetalExtractor,
        BuildAction::EnergyBuilding,
        BuildAction::Factory,
        BuildAction::Defence,
        BuildAction::Assist,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            BuildAction::MetalExtractor => "metal extractor",
            BuildAction::EnergyBuilding => "energy building",
            BuildAction::Factory => "factory",
            BuildAction::Defence => "defence",
            BuildAction::Assist => "assist",
        }
    }

    /// Whether the action builds something (a task with a site), not only helps.
    pub fn builds(self) -> bool {
        self != BuildAction::Assist
    }
}

/// What a builder's decision sees of the game, before it is cut into intervals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Situation {
    pub seconds: f32,
    /// Our factories, finished or under construction.
    pub factories: usize,
    /// The enemy against us at the base (threat map, Appendix B).
    pub base: ThreatLevel,
    /// Our combat units' damage against the enemy's mobile units we know of.
    pub army: ThreatLevel,
    pub metal: ResourceState,
    pub energy: ResourceState,
}

impl Situation {
    /// The situation of the game now, as `world` and `threat` know it.
    pub fn of(
        world: &World,
        threat: &ThreatMap,
        (metal, energy): (ResourceState, ResourceState),
    ) -> Self {
        Situation {
            seconds: world.frame as f32 / 30.0,
            factories: build_choice::factories_owned(world).values().sum(),
            base: threat.compare(world.base()),
            army: army_balance(world),
            metal,
            energy,
        }
    }
}

/// Our combat units' ground damage per second against that of the enemy's mobile armed units known
/// (seen in the last minutes), compared as the threat map compares a cell.
pub fn army_balance(world: &World) -> ThreatLevel {
    let dps = |def: Option<UnitDefId>| {
        def.and_then(|d| world.catalog.def(d))
            .map_or(0.0, |d| d.ground_dps())
    };
    let ours: f32 = world
        .own
        .values()
        .filter(|u| u.finished && world.catalog.role(u.def) == Role::Combat)
        .map(|u| dps(Some(u.def)))
        .sum();
    let theirs: f32 = world
        .enemies
        .values()
        .filter(|e| world.is_mobile(e) && world.frame - e.seen_frame < ARMY_MEMORY)
        .map(|e| dps(e.def))
        .sum();
    compare_threat(ours, theirs, &ThreatConfig::default())
}

/// Enemy units seen longer ago than this (frames) no longer count in the army balance.
pub const ARMY_MEMORY: i32 = 30 * 180;

/// Name of the builders' state space; part of the saved description, so a change refuses old tables.
pub const BUILDER_STATE_SPACE: &str =
    "builders: game phase, factories, threat, economy, the rule's choice, v4";

/// The amount of a resource that counts as a full store.
pub const FULL_STORE: f64 = 1000.0;

/// Ends of the game phases, in seconds: opening, early, middle, late.
const PHASES: [f32; 3] = [180.0, 360.0, 600.0];
/// Ends of the metal income intervals (per second).
const METAL_INCOMES: [f32; 3] = [4.0, 8.0, 16.0];
/// Metal counts as at hand from this share of a full store.
const METAL_AT_HAND: f64 = 0.3;
/// Energy counts as full from this share of a full store.
const ENERGY_FULL_SHARE: f64 = 0.8;

/// How a game ended, for the builders' last steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GameEnd {
    Lost,
    Won,
    /// Stopped before either side won (a time limit, or a host that ends the game early).
    Undecided,
}

/// The value every entry of a fresh table starts at: below what any action is worth in a game
/// that is not lost (a 20-minute game costs about 140 in time penalty, the shaping potential is
/// at most 160). Values move by a tenth of the error per update and a batch of games moves them
/// once, so an action tried only a few times would keep most of its starting value: started at 0
/// it looked better than every well-tried action and the greedy policy chose it, which lost every
/// game after 512 training games. Started low, an action must earn its place by evidence, and
/// until then the greedy choice stays with the well-tried ones.
pub const INITIAL_VALUE: f64 = -600.0;

/// The builders' learning rate (the thesis' alpha).
pub const LEARNING_RATE: f64 = 0.1;

/// The penalty (reward) of a lost game, paid to every builder at the end.
pub const LOSS_PENALTY: f64 = -1000.0;

/// The builders' state space and reward, shared by the AI and by offline training (`braiin
/// train-world` plays the whole AI, so its tables load here).
#[derive(Clone, Debug)]
pub struct BuilderModel {
    pub(super) encoder: ProductEncoder,
}

/// Values of one state, variable by variable (see [`BuilderModel::variables`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateValues {
    pub phase: usize,
    pub factories: usize,
    pub base: usize,
    pub army: usize,
    pub metal_income: usize,
    pub metal_at_hand: usize,
    pub energy: usize,
    /// The rule's choice (a [`BuildAction`] index).
    pub rule: usize,
}

impl BuilderModel {
    pub fn standard() -> Self {
        let encoder = ProductEncoder::new(BUILDER_STATE_SPACE, Self::variables())
            .expect("constant encoder is valid");
        BuilderModel { encoder }
    }

    /// The state variables, in encoding order.
    pub fn variables() -> [Variable; 8] {
        [
            Variable::new("game phase: <3, <6, <10, 10+ min", 4),
            Variable::new("factories: 0, 1, 2+", 3),
            Variable::new("base: no enemy, held, enemy stronger", 3),
            Variable::new("army vs known enemy: none known, not weaker, weaker", 3),
            Variable::new("metal income: <4, <8, <16, 16+ /s", 4),
            Variable::new("metal at hand: no, yes", 2),
            Variable::new("energy: starved, ok, full", 3),
            Variable::new(
                "the rule's choice: extractor, energy, factory, defence, assist",
                BuildAction::ALL.len(),
            ),
        ]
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

    /// The state's values, variable by variable, where the rule chooses `rule`.
    pub fn values(&self, s: &Situation, rule: BuildAction) -> StateValues {
        let bucket = |x: f32, ends: &[f32]| ends.iter().filter(|&&e| x >= e).count();
        let threat = |t: ThreatLevel| match t {
            ThreatLevel::NoEnemyThreat => 0,
            ThreatLevel::Superior | ThreatLevel::Equal => 1,
            ThreatLevel::Inferior => 2,
        };
        let energy = if fullness(&s.energy) < STARVED
            || (s.energy.gain() < 0.0 && fullness(&s.energy) < 0.5)
        {
            0
        } else if fullness(&s.energy) >= ENERGY_FULL_SHARE {
            2
        } else {
            1
        };
        StateValues {
            phase: bucket(s.seconds, &PHASES),
            factories: s.factories.min(2),
            base: threat(s.base),
            army: threat(s.army),
            metal_income: bucket(s.metal.income, &METAL_INCOMES),
            metal_at_hand: usize::from(fullness(&s.metal) >= METAL_AT_HAND),
            energy,
            rule: rule.index(),
        }
    }

    /// The state of situation `s` where the rule chooses `rule`.
    pub fn encode(&self, s: &Situation, rule: BuildAction) -> usize {
        let v = self.values(s, rule);
        self.encoder
            .encode(&[
                v.phase,
                v.factories,
                v.base,
                v.army,
                v.metal_income,
                v.metal_at_hand,
                v.energy,
                v.rule,
            ])
            .expect("state values are in range")
    }

    /// The values of state `index`.
    pub fn decode(&self, index: usize) -> Option<StateValues> {
        let v = self.encoder.decode(index).ok()?;
        Some(StateValues {
            phase: v[0],
            factories: v[1],
            base: v[2],
            army: v[3],
            metal_income: v[4],
            metal_at_hand: v[5],
            energy: v[6],
            rule: v[7],
        })
    }

    /// The shaping potential of a state (Eq. 2.4.3): factories, income, an army not weaker than
    /// the enemy's and a base no enemy holds are each worth something towards a won game.
    pub fn potential(&self, index: usize) -> f64 {
        let Some(v) = self.decode(index) else {
            return 0.0;
        };
        30.0 * v.factories as f64
            + 20.0 * v.metal_income as f64
            + if v.army == 2 { 0.0 } else { 20.0 }
            + if v.base == 2 { 0.0 } else { 30.0 }
    }

    /// SMDP Q(λ) with time in game seconds: the thesis' alpha and epsilon, no discount, traces
    /// that carry the end of a game back along a builder's actions, and a time penalty of 1/5 per
    /// second. A game ends within its time limit, so nothing needs discounting; and with values
    /// below 0 a discount per second (0.999 before) paid for waiting: the longer an action, the
    /// more of the penalties after it were discounted away, and the learned builders drew games
    /// they had won under the rule.
    pub fn hyperparameters() -> Hyperparameters {
        Hyperparameters {
            rule: UpdateRule::Smdpq,
            alpha: LEARNING_RATE,
            gamma: 1.0,
            lambda: 0.8,
            epsilon: DEFAULT_EPSILON,
            time_penalty: 0.2,
            ..Hyperparameters::default()
        }
    }

    /// A learner of this model on `table`, shaping included, on-policy: the values are those of
    /// the policy followed (the rule, overruled where the table is clearly better), which is what
    /// the comparison in `Builders::choose` needs.
    pub fn learner(&self, table: QTable) -> Learner {
        let mut learner = Learner::new(table, Self::hyperparameters())
            .expect("the builders' hyperparameters are valid");
        let model = self.clone();
        learner.set_potential(move |s| model.potential(s));
        learner.set_bootstrap(Bootstrap::NextAction);
        learner
    }

    /// A table of counts per state and action (the visits), all 0.
    pub fn empty_counts(&self) -> QTable {
        QTable::new(self.state_count(), self.action_count(), 0.0).expect("non-empty table")
    }

    /// A fresh table: every value at [`INITIAL_VALUE`].
    pub fn empty_table(&self) -> QTable {
        QTable::new(self.state_count(), self.action_count(), INITIAL_VALUE)
            .expect("non-empty table")
    }
}

/// The stored amount as a share of a full store (the team's storage, if smaller, counts as full).
pub(super) fn fullness(r: &ResourceState) -> f64 {
    let full = (r.storage as f64).clamp(1.0, FULL_STORE);
    (r.current as f64 / full).clamp(0.0, 1.0)
}

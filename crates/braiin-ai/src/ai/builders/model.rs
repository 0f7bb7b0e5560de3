//! The builders' learning problem: the actions, the state (economy intervals × approach 3), the
//! factory's economy reward and the learning settings of the shared table.

use super::*;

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
    pub(super) encoder: ProductEncoder,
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
pub(super) fn fullness(r: &ResourceState) -> f64 {
    let full = (r.storage as f64).clamp(1.0, FULL_STORE);
    (r.current as f64 / full).clamp(0.0, 1.0)
}

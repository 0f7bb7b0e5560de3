//! The builders' table models a saved table can belong to (`braiin train`'s, or one of
//! `braiin experiment ch4`'s), and one greedy episode of a saved table, as `braiin train`, `braiin
//! policy` and `braiin qtable` need them.

use crate::ch4::{
    parse_ch4_name, BuildModel, EconomyModel, Episode, EpisodeOutcome, EpisodeRules, Termination,
};
use anyhow::Result;
use braiin_ai::game::ResourceState;
use braiin_learn::concurrency::{Approach, ConcurrencyEncoder};
use braiin_learn::encode::{Intervals, ProductEncoder};
use braiin_learn::persist::SavedTable;
use braiin_learn::{EncoderDescription, Hyperparameters, Learner, QTable, UpdateRule};
use braiin_sim::base::BaseSim;
use braiin_sim::economy::Res;
use braiin_sim::scenario::{Build, Scenario};

/// The builders' model `braiin train` learns in the event-driven simulator: the economy in
/// intervals × how many other builders run each action (approach 3, ch. 4), with the thesis'
/// economy reward of a finished factory. It was the in-game AI's model before the AI's state
/// learnt to see the game (`braiin_ai::ai::builders::BuilderModel`); the simulator has no enemy,
/// so this economy problem is what it can train.
#[derive(Clone, Debug)]
pub struct TrainModel {
    /// Metal stored, metal gain, energy stored, energy gain. Stored amounts are absolute: games give
    /// storage from 1000 to a million, and what matters for building is the amount at hand.
    pub metal_stored: Intervals,
    pub metal_gain: Intervals,
    pub energy_stored: Intervals,
    pub energy_gain: Intervals,
    pub concurrency: ConcurrencyEncoder,
    encoder: ProductEncoder,
}

/// Name of `braiin train`'s state space; part of the saved description.
pub const TRAIN_STATE_SPACE: &str = "builders: economy intervals x concurrency approach 3, v2";

/// The amount of a resource that counts as a full store for the state and the reward.
pub const FULL_STORE: f64 = 1000.0;

/// Builders counted in the concurrency state (the agent itself and this many minus one others).
pub const MAX_COUNTED_BUILDERS: usize = 4;

impl TrainModel {
    /// The standard layout: 6 intervals per economy variable, approach 3 over up to 4 builders.
    pub fn standard() -> Self {
        let iv = |low, high| Intervals::new(low, high, 6).expect("constant intervals are valid");
        let metal_stored = iv(0.0, FULL_STORE);
        let metal_gain = iv(-10.0, 20.0);
        let energy_stored = iv(0.0, FULL_STORE);
        let energy_gain = iv(-100.0, 200.0);
        let concurrency =
            ConcurrencyEncoder::new(Approach::Counts, MAX_COUNTED_BUILDERS, Build::ALL.len())
                .expect("constant concurrency encoder is valid");
        let encoder = ProductEncoder::new(
            TRAIN_STATE_SPACE,
            [
                metal_stored.variable("metal stored [0,1000]"),
                metal_gain.variable("metal gain [-10,20]/s"),
                energy_stored.variable("energy stored [0,1000]"),
                energy_gain.variable("energy gain [-100,200]/s"),
                concurrency.variable("other builders per action"),
            ],
        )
        .expect("constant encoder is valid");
        TrainModel {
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

    pub fn empty_table(&self) -> QTable {
        QTable::new(self.encoder.state_count(), Build::ALL.len(), 0.0).expect("non-empty table")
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
            epsilon: 0.1,
            time_penalty: 0.2,
            ..Hyperparameters::default()
        }
    }

    fn resources(sim: &BaseSim, stock: Res, gain: Res) -> (ResourceState, ResourceState) {
        let rs = |current: f64, gain: f64, storage: f64| ResourceState {
            current: current as f32,
            income: gain as f32,
            usage: 0.0,
            storage: storage as f32,
        };
        (
            rs(stock.metal, gain.metal, sim.economy.metal.storage),
            rs(stock.energy, gain.energy, sim.economy.energy.storage),
        )
    }
}

impl BuildModel for TrainModel {
    fn state_count(&self) -> usize {
        self.encoder.state_count()
    }

    fn state(&self, sim: &BaseSim, builder: usize, stock: Res, gain: Res) -> usize {
        // The AI's action order is the simulator's: 0 extractor, 1 energy, 2 factory.
        let mut counts = [0usize; 3];
        for b in (0..sim.builders()).filter(|&b| b != builder) {
            if let Some(j) = sim.job(b) {
                counts[j.build().index()] += 1;
            }
        }
        let (m, e) = Self::resources(sim, stock, gain);
        self.encode(&m, &e, counts)
    }

    fn lab_reward(&self, sim: &BaseSim, stock: Res, gain: Res) -> f64 {
        let (m, e) = Self::resources(sim, stock, gain);
        self.economy_reward(&m, &e)
    }
}

/// The stored amount as a share of a full store (the team's storage, if smaller, counts as full).
fn fullness(r: &ResourceState) -> f64 {
    let full = (r.storage as f64).clamp(1.0, FULL_STORE);
    (r.current as f64 / full).clamp(0.0, 1.0)
}

/// A table's model, found from its saved encoder description.
pub enum TableModel {
    Train(Box<TrainModel>),
    Economy(Box<EconomyModel>),
}

impl TableModel {
    /// The model that wrote `desc`: the in-game AI's, or a `braiin experiment ch4` one (whose
    /// description names its approach and builder count).
    pub fn from_description(
        desc: &EncoderDescription,
        scenario: &Scenario,
    ) -> Result<(TableModel, usize)> {
        let train = TrainModel::standard();
        if *desc == train.description() {
            return Ok((TableModel::Train(Box::new(train)), MAX_COUNTED_BUILDERS));
        }
        if let Some((approach, builders)) = parse_ch4_name(&desc.name) {
            let sc = Scenario {
                builders,
                ..scenario.clone()
            };
            let m = EconomyModel::new(&sc, approach, builders)?;
            if m.encoder.description() != *desc {
                anyhow::bail!(
                    "the table's state space '{}' does not match the scenario's intervals (pass the --scenario it was learnt with)",
                    desc.name
                );
            }
            return Ok((TableModel::Economy(Box::new(m)), builders));
        }
        anyhow::bail!("unknown state space '{}': not a builders table", desc.name)
    }

    pub fn as_model(&self) -> &dyn BuildModelDyn {
        match self {
            TableModel::Train(m) => m.as_ref(),
            TableModel::Economy(m) => m.as_ref(),
        }
    }
}

/// Object-safe view of a [`BuildModel`].
pub trait BuildModelDyn: Sync {
    fn state_count_dyn(&self) -> usize;
    fn state_dyn(&self, sim: &BaseSim, builder: usize, stock: Res, gain: Res) -> usize;
    fn lab_reward_dyn(&self, sim: &BaseSim, stock: Res, gain: Res) -> f64;
}

impl<T: BuildModel> BuildModelDyn for T {
    fn state_count_dyn(&self) -> usize {
        self.state_count()
    }
    fn state_dyn(&self, sim: &BaseSim, builder: usize, stock: Res, gain: Res) -> usize {
        self.state(sim, builder, stock, gain)
    }
    fn lab_reward_dyn(&self, sim: &BaseSim, stock: Res, gain: Res) -> f64 {
        self.lab_reward(sim, stock, gain)
    }
}

impl BuildModel for &dyn BuildModelDyn {
    // Explicit derefs: `self.state_dyn()` would resolve to this very impl again through the blanket
    // `BuildModelDyn` impl and recurse.
    fn state_count(&self) -> usize {
        (**self).state_count_dyn()
    }
    fn state(&self, sim: &BaseSim, builder: usize, stock: Res, gain: Res) -> usize {
        (**self).state_dyn(sim, builder, stock, gain)
    }
    fn lab_reward(&self, sim: &BaseSim, stock: Res, gain: Res) -> f64 {
        (**self).lab_reward_dyn(sim, stock, gain)
    }
}

/// One greedy episode of a saved builders table.
pub fn greedy_episode(
    saved: &SavedTable,
    scenario: &Scenario,
    builders: Option<usize>,
    termination: Termination,
) -> Result<(EpisodeOutcome, usize)> {
    let (model, default_builders) = TableModel::from_description(&saved.encoder, scenario)?;
    let n = builders.unwrap_or(default_builders);
    let scenario = Scenario {
        builders: n,
        ..scenario.clone()
    };
    scenario.validate()?;
    let m = model.as_model();
    if m.state_count_dyn() != saved.table.state_count()
        || saved.table.action_count() != Build::ALL.len()
    {
        anyhow::bail!("the table's size does not match its state space");
    }
    let mut learner = Learner::new(saved.table.clone(), saved.hyperparameters)?;
    let rules = EpisodeRules {
        termination,
        goal: scenario.goal_labs,
        time_step: scenario.reward.time_step,
        time_factor: if saved.hyperparameters.time_penalty > 0.0 {
            saved.hyperparameters.time_penalty
        } else {
            0.2
        },
        gamma: saved.hyperparameters.gamma,
        step_penalty: false,
    };
    let mut ep = Episode::new(&scenario);
    let mut rng = crate::run_rng(0, 0);
    let o = ep.run(&m, &mut learner, &rules, &mut rng, false, true)?;
    Ok((o, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn economy_reward_spans_zero_to_two_hundred() {
        let model = TrainModel::standard();
        let r = |current, storage, income, usage| ResourceState {
            current,
            storage,
            income,
            usage,
        };
        let best = model.economy_reward(
            &r(1000.0, 1000.0, 30.0, 0.0),
            &r(1000.0, 1000.0, 300.0, 0.0),
        );
        let worst = model.economy_reward(&r(0.0, 1000.0, 0.0, 30.0), &r(0.0, 1000.0, 0.0, 300.0));
        assert_eq!((best, worst), (200.0, 0.0));
        let half =
            model.economy_reward(&r(500.0, 1000.0, 5.0, 0.0), &r(1000.0, 1000.0, 300.0, 0.0));
        assert!((half - 100.0).abs() < 1e-3, "{half}");
    }
}

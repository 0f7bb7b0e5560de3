//! The builders' table models a saved table can belong to (the in-game AI's, or one of
//! `braiin experiment ch4`'s), and one greedy episode of a saved table, as `braiin train`, `braiin
//! policy` and `braiin qtable` need them.

use crate::ch4::{
    parse_ch4_name, BuildModel, EconomyModel, Episode, EpisodeOutcome, EpisodeRules, Termination,
};
use anyhow::Result;
use braiin_ai::ai::builders::{BuilderModel, MAX_COUNTED_BUILDERS};
use braiin_ai::game::ResourceState;
use braiin_learn::persist::SavedTable;
use braiin_learn::{EncoderDescription, Learner};
use braiin_sim::base::BaseSim;
use braiin_sim::economy::Res;
use braiin_sim::scenario::{Build, Scenario};

/// The in-game AI's model of the builders, seen from the simulator.
#[derive(Clone, Debug)]
pub struct AiModel(pub BuilderModel);

impl AiModel {
    pub fn standard() -> Self {
        AiModel(BuilderModel::standard())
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

impl BuildModel for AiModel {
    fn state_count(&self) -> usize {
        self.0.state_count()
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
        self.0.encode(&m, &e, counts)
    }

    fn lab_reward(&self, sim: &BaseSim, stock: Res, gain: Res) -> f64 {
        let (m, e) = Self::resources(sim, stock, gain);
        self.0.economy_reward(&m, &e)
    }
}

/// A table's model, found from its saved encoder description.
pub enum TableModel {
    Ai(Box<AiModel>),
    Economy(Box<EconomyModel>),
}

impl TableModel {
    /// The model that wrote `desc`: the in-game AI's, or a `braiin experiment ch4` one (whose
    /// description names its approach and builder count).
    pub fn from_description(
        desc: &EncoderDescription,
        scenario: &Scenario,
    ) -> Result<(TableModel, usize)> {
        let ai = AiModel::standard();
        if *desc == ai.0.description() {
            return Ok((TableModel::Ai(Box::new(ai)), MAX_COUNTED_BUILDERS));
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
            TableModel::Ai(m) => m.as_ref(),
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

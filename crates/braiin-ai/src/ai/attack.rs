//! What to attack (chapter 5): the attack hierarchy, and the learned choice among groups of enemy
//! resource buildings through a parametrised state space.
//!
//! Pure logic over plain data, so the in-game army code and the simulator's attack experiments use
//! the same code:
//! - [`cluster_buildings`] groups enemy buildings by proximity (single linkage).
//! - [`AttackStateSpace`] turns one candidate group into the state of section 5.5.2:
//!   SizeOfBuildingGroup {1, 2, 3+} × DistanceToGroup (5 bands) × ImaginaryInfluenceAtGroup (the
//!   threat comparison at the group were our attack group standing there, 4 levels) ×
//!   SpeedOfMilitaryGroup (slow / fast) × InfluenceAtStartLocation (the comparison at our start
//!   location once the attack group has left, 4 levels) = 480 states.
//! - [`AttackLearner`] holds one value per state (braiin-learn's [`StateSelector`]), picks among
//!   the candidates epsilon-greedily and learns from the chosen one only; tables persist with
//!   braiin-learn's table files.
//! - [`attack_reward`] is Algorithm 1.
//! - [`choose_target`] is the top of the hierarchy of section 5.5.1. Only the resource-buildings
//!   node learns; the commander, production and army nodes are rules (see there).

use crate::ai::threat::{ThreatError, ThreatLevel, ThreatMap};
use crate::game::{Pos, UnitId};
use braiin_learn::persist::{self, LoadOutcome, PersistError};
use braiin_learn::{
    EncodeError, Hyperparameters, LearnError, ProductEncoder, SavedTable, StateSelector, Variable,
};
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Errors of the attack decisions.
#[derive(Debug, thiserror::Error)]
pub enum AttackError {
    #[error(transparent)]
    Threat(#[from] ThreatError),
    #[error(transparent)]
    Learn(#[from] LearnError),
    #[error(transparent)]
    Encode(#[from] EncodeError),
    #[error(transparent)]
    Persist(#[from] PersistError),
    #[error("bad attack state configuration: {0}")]
    Config(String),
}

/// An enemy building (or unit) the attack code may target: its id and where it is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AttackTarget {
    pub id: UnitId,
    pub pos: Pos,
}

/// Enemy resource buildings close enough together to be attacked in one go.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BuildingGroup {
    pub members: Vec<AttackTarget>,
    /// The mean position of the members.
    pub centre: Pos,
}

impl BuildingGroup {
    pub fn new(members: Vec<AttackTarget>) -> Self {
        let n = members.len().max(1) as f32;
        let (x, z) = members
            .iter()
            .fold((0.0, 0.0), |(x, z), m| (x + m.pos.x, z + m.pos.z));
        BuildingGroup {
            centre: Pos::new(x / n, 0.0, z / n),
            members,
        }
    }

    pub fn len(&self) -> usize {
        self.members.len()
    }

    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    pub fn ids(&self) -> Vec<UnitId> {
        self.members.iter().map(|m| m.id).collect()
    }
}

/// Groups buildings by proximity: two buildings within `link_distance` elmos of each other are in
/// the same group, and so is everything linked through a chain of such neighbours. Groups come in
/// the order of their first member in `buildings`, members in input order.
pub fn cluster_buildings(buildings: &[AttackTarget], link_distance: f32) -> Vec<BuildingGroup> {
    let n = buildings.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            if buildings[i].pos.distance_2d(buildings[j].pos) <= link_distance {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                // The smaller index stays root, so groups keep their first member's order.
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut order: Vec<usize> = Vec::new();
    let mut members: Vec<Vec<AttackTarget>> = Vec::new();
    for (i, building) in buildings.iter().enumerate() {
        let r = root(&mut parent, i);
        match order.iter().position(|&o| o == r) {
            Some(k) => members[k].push(*building),
            None => {
                order.push(r);
                members.push(vec![*building]);
            }
        }
    }
    members.into_iter().map(BuildingGroup::new).collect()
}

/// Our attack group as the decisions see it.
#[derive(Clone, Copy, Debug)]
pub struct AttackGroup<'a> {
    /// The group's units; those not on the threat map (unarmed) are left out of what-if queries.
    pub units: &'a [UnitId],
    /// Where the group is (e.g. its centre).
    pub pos: Pos,
    /// Its speed in elmos per second: the slowest member's.
    pub speed: f32,
}

/// Bands of the state variables that come from continuous quantities.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AttackStateConfig {
    /// Upper edges (elmos) of the distance bands but the last: 4 edges make 5 bands.
    pub distance_edges: Vec<f32>,
    /// Upper edges (elmos per second) of the speed bands but the last: 1 edge makes slow / fast.
    pub speed_edges: Vec<f32>,
}

impl Default for AttackStateConfig {
    fn default() -> Self {
        AttackStateConfig {
            distance_edges: vec![1200.0, 2400.0, 3600.0, 5000.0],
            // Fast raiders move 2.5+ elmos a frame (75+ elmos/s), the commander and assault units less.
            speed_edges: vec![60.0],
        }
    }
}

/// The five state variables of one candidate group.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct AttackFeatures {
    /// 1, 2 or 3 (3 or more buildings).
    pub group_size: usize,
    /// Distance band, 0 = nearest.
    pub distance: usize,
    /// The comparison at the group were our attack group standing there.
    pub influence_at_group: ThreatLevel,
    /// Speed band, 0 = slowest.
    pub speed: usize,
    /// The comparison at our start location once the attack group stands at the target.
    pub influence_at_start: ThreatLevel,
}

/// The parametrised state space of section 5.5.2.
#[derive(Clone, Debug, PartialEq)]
pub struct AttackStateSpace {
    config: AttackStateConfig,
    encoder: ProductEncoder,
}

/// Names of the state variables, in encoding order (the first varies fastest).
pub const ATTACK_VARIABLES: [&str; 5] = [
    "SizeOfBuildingGroup",
    "DistanceToGroup",
    "ImaginaryInfluenceAtGroup",
    "SpeedOfMilitaryGroup",
    "InfluenceAtStartLocation",
];

impl AttackStateSpace {
    /// The description of its state encoder, as table files record it.
    pub fn description(&self) -> braiin_learn::EncoderDescription {
        self.encoder.description()
    }

    pub fn new(config: AttackStateConfig) -> Result<Self, AttackError> {
        for (name, edges) in [
            ("distance", &config.distance_edges),
            ("speed", &config.speed_edges),
        ] {
            let increasing = edges.windows(2).all(|w| w[0] < w[1]);
            if !increasing || edges.iter().any(|e| !e.is_finite()) {
                return Err(AttackError::Config(format!(
                    "{name} edges must be finite and increasing, got {edges:?}"
                )));
            }
        }
        let sizes = [
            3,
            config.distance_edges.len() + 1,
            ThreatLevel::ALL.len(),
            config.speed_edges.len() + 1,
            ThreatLevel::ALL.len(),
        ];
        let encoder = ProductEncoder::new(
            "attack resource buildings v1",
            ATTACK_VARIABLES
                .iter()
                .zip(sizes)
                .map(|(name, size)| Variable::new(*name, size)),
        )?;
        Ok(AttackStateSpace { config, encoder })
    }

    pub fn config(&self) -> &AttackStateConfig {
        &self.config
    }

    pub fn encoder(&self) -> &ProductEncoder {
        &self.encoder
    }

    pub fn state_count(&self) -> usize {
        self.encoder.state_count()
    }

    /// The features of attacking `target` with `group`, our start location being `start`.
    pub fn features(
        &self,
        map: &ThreatMap,
        group: &AttackGroup,
        target: &BuildingGroup,
        start: Pos,
    ) -> Result<AttackFeatures, ThreatError> {
        let on_map = units_on_map(group.units, map);
        let what_if = map.with_group_at(&on_map, target.centre)?;
        Ok(AttackFeatures {
            group_size: target.len().clamp(1, 3),
            distance: band(
                group.pos.distance_2d(target.centre),
                &self.config.distance_edges,
            ),
            influence_at_group: what_if.compare(target.centre),
            speed: band(group.speed, &self.config.speed_edges),
            influence_at_start: what_if.compare(start),
        })
    }

    /// The state index of a set of features.
    pub fn encode(&self, f: &AttackFeatures) -> Result<usize, EncodeError> {
        self.encoder.encode(&[
            f.group_size.clamp(1, 3) - 1,
            f.distance,
            f.influence_at_group.index(),
            f.speed,
            f.influence_at_start.index(),
        ])
    }

    /// The features a state index stands for.
    pub fn decode(&self, state: usize) -> Result<AttackFeatures, EncodeError> {
        let v = self.encoder.decode(state)?;
        Ok(AttackFeatures {
            group_size: v[0] + 1,
            distance: v[1],
            influence_at_group: ThreatLevel::ALL[v[2]],
            speed: v[3],
            influence_at_start: ThreatLevel::ALL[v[4]],
        })
    }

    /// One state per candidate group, in the candidates' order.
    pub fn candidate_states(
        &self,
        map: &ThreatMap,
        group: &AttackGroup,
        targets: &[BuildingGroup],
        start: Pos,
    ) -> Result<Vec<(AttackFeatures, usize)>, AttackError> {
        targets
            .iter()
            .map(|t| {
                let f = self.features(map, group, t, start)?;
                Ok((f, self.encode(&f)?))
            })
            .collect()
    }
}

/// The band `x` falls in: the number of edges at or below it.
/// The units of `units` the threat map knows (the others cannot be moved in a what-if).
fn units_on_map(units: &[UnitId], map: &ThreatMap) -> Vec<UnitId> {
    units.iter().copied().filter(|&u| map.contains(u)).collect()
}

fn band(x: f32, edges: &[f32]) -> usize {
    edges.iter().take_while(|&&e| x >= e).count()
}

/// Algorithm 1: the reward of an attack on a group of resource buildings. Kills and the group size
/// count up to 3; `damage_ratio` is 1 when our group took no damage and 0 when it was wiped out.
/// Destroying a whole group of 3 or more unharmed gives the maximum, 100; one lone building, 33.3.
pub fn attack_reward(killed: usize, group_size: usize, damage_ratio: f64) -> f64 {
    let total = group_size.min(3);
    if total == 0 {
        return 0.0;
    }
    let killed = killed.min(total) as f64;
    let ratio = damage_ratio.clamp(0.0, 1.0);
    (killed / total as f64) * 100.0 * (killed / 3.0) * ratio
}

/// The `unitDamageRatio` of Algorithm 1: the health our group kept, dead units counting 0.
pub fn damage_ratio(health_at_start: f32, health_now: f32) -> f64 {
    if health_at_start <= 0.0 {
        return 0.0;
    }
    (f64::from(health_now) / f64::from(health_at_start)).clamp(0.0, 1.0)
}

/// A chosen candidate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttackChoice {
    /// Position of the chosen group among the candidates.
    pub group: usize,
    pub state: usize,
    pub features: AttackFeatures,
    /// Its learned value at the time of the choice.
    pub value: f64,
    /// Chosen by exploration over a better valued candidate.
    pub exploratory: bool,
}

/// The learned selector for the resource-buildings node.
#[derive(Clone, Debug)]
pub struct AttackLearner {
    space: AttackStateSpace,
    selector: StateSelector,
    /// Episodes learnt from, over the table's whole life.
    pub episodes: u64,
}

impl AttackLearner {
    /// A fresh learner: all states valued `initial`.
    pub fn new(
        space: AttackStateSpace,
        initial: f64,
        alpha: f64,
        epsilon: f64,
    ) -> Result<Self, AttackError> {
        let selector = StateSelector::new(space.state_count(), initial, alpha, epsilon)?;
        Ok(AttackLearner {
            space,
            selector,
            episodes: 0,
        })
    }

    pub fn space(&self) -> &AttackStateSpace {
        &self.space
    }

    pub fn selector(&self) -> &StateSelector {
        &self.selector
    }

    pub fn set_epsilon(&mut self, epsilon: f64) {
        self.selector.set_epsilon(epsilon);
    }

    pub fn value(&self, state: usize) -> Result<f64, AttackError> {
        Ok(self.selector.value(state)?)
    }

    /// Pick one of `targets` for `group` (epsilon-greedy over the candidates' state values);
    /// `None` without targets.
    pub fn choose<R: Rng + ?Sized>(
        &self,
        map: &ThreatMap,
        group: &AttackGroup,
        targets: &[BuildingGroup],
        start: Pos,
        rng: &mut R,
    ) -> Result<Option<AttackChoice>, AttackError> {
        let candidates = self.space.candidate_states(map, group, targets, start)?;
        let states: Vec<usize> = candidates.iter().map(|&(_, s)| s).collect();
        Ok(self.selector.choose(&states, rng)?.map(|sel| AttackChoice {
            group: sel.candidate,
            state: sel.state,
            features: candidates[sel.candidate].0,
            value: sel.value,
            exploratory: sel.exploratory,
        }))
    }

    /// Learn from the outcome of an attack: only the chosen state's value moves towards `reward`.
    pub fn learn(&mut self, state: usize, reward: f64) -> Result<f64, AttackError> {
        self.episodes += 1;
        Ok(self.selector.update(state, reward)?)
    }

    /// The learner as a table file's content.
    pub fn to_saved(&self) -> SavedTable {
        let mut saved = SavedTable::new(
            self.space.encoder.description(),
            Hyperparameters {
                alpha: self.selector.alpha(),
                epsilon: self.selector.epsilon(),
                ..Hyperparameters::default()
            },
            self.selector.table().clone(),
        );
        saved.episodes = self.episodes;
        saved
    }

    /// Save atomically (JSON for a `.json` name, postcard otherwise).
    pub fn save(&self, path: &Path) -> Result<(), AttackError> {
        Ok(persist::save(path, &self.to_saved())?)
    }

    /// A learner from a table file's content, which must have been learnt for `space` (checked).
    pub fn from_saved(
        space: AttackStateSpace,
        saved: SavedTable,
        alpha: f64,
        epsilon: f64,
    ) -> Result<Self, AttackError> {
        persist::check_fits(
            &saved,
            Path::new("(table)"),
            &space.encoder.description(),
            1,
        )?;
        let selector = StateSelector::from_table(saved.table, alpha, epsilon)?;
        Ok(AttackLearner {
            space,
            selector,
            episodes: saved.episodes,
        })
    }

    /// Load the table at `path` learnt for `space`, or start fresh (values `initial`) when there is
    /// none or it is unusable (then it is kept aside; the outcome says why).
    pub fn load_or_fresh(
        path: &Path,
        space: AttackStateSpace,
        initial: f64,
        alpha: f64,
        epsilon: f64,
    ) -> Result<(Self, LoadOutcome), AttackError> {
        let fresh = AttackLearner::new(space.clone(), initial, alpha, epsilon)?;
        let (saved, outcome) =
            persist::load_or_fresh(path, &space.encoder.description(), 1, || fresh.to_saved())?;
        let selector = StateSelector::from_table(saved.table, alpha, epsilon)?;
        Ok((
            AttackLearner {
                space,
                selector,
                episodes: saved.episodes,
            },
            outcome,
        ))
    }
}

/// Bookkeeping of one running attack on a building group, for its reward at the end.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AttackRecord {
    pub state: usize,
    /// The buildings of the attacked group still standing.
    pub remaining: Vec<UnitId>,
    pub group_size: usize,
    pub killed: usize,
    /// Our group's total health when the attack started.
    pub health_at_start: f32,
}

impl AttackRecord {
    pub fn new(state: usize, target: &BuildingGroup, health_at_start: f32) -> Self {
        AttackRecord {
            state,
            remaining: target.ids(),
            group_size: target.len(),
            killed: 0,
            health_at_start,
        }
    }

    /// An enemy unit died; returns whether it was one of the targets.
    pub fn on_destroyed(&mut self, unit: UnitId) -> bool {
        match self.remaining.iter().position(|&u| u == unit) {
            Some(i) => {
                self.remaining.swap_remove(i);
                self.killed += 1;
                true
            }
            None => false,
        }
    }

    /// Every building of the group is destroyed.
    pub fn is_complete(&self) -> bool {
        self.remaining.is_empty()
    }

    /// Algorithm 1 with our group's health now (dead units count 0).
    pub fn reward(&self, health_now: f32) -> f64 {
        attack_reward(
            self.killed,
            self.group_size,
            damage_ratio(self.health_at_start, health_now),
        )
    }
}

/// What the top of the hierarchy sees.
#[derive(Clone, Copy, Debug)]
pub struct AttackSituation<'a> {
    pub group: AttackGroup<'a>,
    /// Our start location (the base the group leaves behind).
    pub start: Pos,
    /// Enemy resource buildings, grouped ([`cluster_buildings`]).
    pub resource_groups: &'a [BuildingGroup],
    /// Enemy unit-production buildings.
    pub production: &'a [AttackTarget],
    /// The enemy commander, if known.
    pub commander: Option<AttackTarget>,
    /// Enemy armed units known.
    pub army: &'a [AttackTarget],
}

/// The decision of the hierarchy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AttackDecision {
    /// Attack a group of resource buildings (the learned node).
    Resources(AttackChoice),
    Commander(AttackTarget),
    Production(AttackTarget),
    Army(AttackTarget),
}

/// The attack hierarchy of section 5.5.1: resource buildings / enemy units / commander / unit
/// production. Node by node, in order:
/// 1. Commander (rule): attack it when known and our group, standing at it, would be superior (or
///    meet no threat at all) — killing the commander ends the game.
/// 2. Resources (learned): when any enemy resource buildings are known, the learned selector picks
///    a group.
/// 3. Production (rule): the nearest production building where our group would not be inferior.
/// 4. Army (rule): the nearest known enemy unit where our group would not be inferior.
///
/// `None` when nothing is worth attacking; the caller then keeps the group home.
pub fn choose_target<R: Rng + ?Sized>(
    learner: &AttackLearner,
    map: &ThreatMap,
    situation: &AttackSituation,
    rng: &mut R,
) -> Result<Option<AttackDecision>, AttackError> {
    let group = &situation.group;
    let on_map = units_on_map(group.units, map);
    let level_at = |pos: Pos| -> Result<ThreatLevel, ThreatError> {
        Ok(map.with_group_at(&on_map, pos)?.compare(pos))
    };
    if let Some(commander) = situation.commander {
        let level = level_at(commander.pos)?;
        if matches!(level, ThreatLevel::Superior | ThreatLevel::NoEnemyThreat) {
            return Ok(Some(AttackDecision::Commander(commander)));
        }
    }
    if let Some(choice) =
        learner.choose(map, group, situation.resource_groups, situation.start, rng)?
    {
        return Ok(Some(AttackDecision::Resources(choice)));
    }
    let nearest_not_inferior =
        |targets: &[AttackTarget]| -> Result<Option<AttackTarget>, ThreatError> {
            let mut best: Option<(f32, AttackTarget)> = None;
            for t in targets {
                if level_at(t.pos)? == ThreatLevel::Inferior {
                    continue;
                }
                let d = group.pos.distance_2d(t.pos);
                if best.map_or(true, |(bd, _)| d < bd) {
                    best = Some((d, *t));
                }
            }
            Ok(best.map(|(_, t)| t))
        };
    if let Some(t) = nearest_not_inferior(situation.production)? {
        return Ok(Some(AttackDecision::Production(t)));
    }
    Ok(nearest_not_inferior(situation.army)?.map(AttackDecision::Army))
}

//! The base-building scenario: unit numbers, start economy, reward and state intervals.
//!
//! Built-in defaults are the Balanced Annihilation figures (shared design notes); a TOML or JSON file
//! may override any of them (missing fields keep their defaults), e.g.
//!
//! ```toml
//! builders = 5
//! [metal_extractor]
//! metal_make = 2.5
//! energy_upkeep = 0.0
//! ```

use crate::economy::{Economy, EconomyActivity, Res};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A building a builder can make.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BuildingSpec {
    pub name: String,
    pub metal_cost: f64,
    pub energy_cost: f64,
    /// Work units; seconds to build = build_time / builder workertime.
    pub build_time: f64,
    /// Unconditional output per second once finished (a solar collector's energy).
    pub metal_make: f64,
    pub energy_make: f64,
    /// Upkeep per second once finished; an extractor short of it makes proportionally less.
    pub metal_upkeep: f64,
    pub energy_upkeep: f64,
    /// Conditional metal output: made only while the upkeep is paid (metal extractors).
    pub metal_extract: f64,
    /// Storage added once finished.
    pub metal_storage: f64,
    pub energy_storage: f64,
    /// Build power of the finished building (a lab's workertime), used for its production.
    pub worker_time: f64,
}

impl Default for BuildingSpec {
    fn default() -> Self {
        BuildingSpec {
            name: String::new(),
            metal_cost: 0.0,
            energy_cost: 0.0,
            build_time: 1.0,
            metal_make: 0.0,
            energy_make: 0.0,
            metal_upkeep: 0.0,
            energy_upkeep: 0.0,
            metal_extract: 0.0,
            metal_storage: 0.0,
            energy_storage: 0.0,
            worker_time: 0.0,
        }
    }
}

impl BuildingSpec {
    pub fn cost(&self) -> Res {
        Res::new(self.metal_cost, self.energy_cost)
    }

    fn validate(&self, what: &str) -> Result<(), ScenarioError> {
        let all = [
            self.metal_cost,
            self.energy_cost,
            self.build_time,
            self.metal_make,
            self.energy_make,
            self.metal_upkeep,
            self.energy_upkeep,
            self.metal_extract,
            self.metal_storage,
            self.energy_storage,
            self.worker_time,
        ];
        if all.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return Err(ScenarioError::Invalid(format!(
                "{what}: every number must be finite and >= 0"
            )));
        }
        if self.build_time <= 0.0 {
            return Err(ScenarioError::Invalid(format!(
                "{what}: build_time must be > 0"
            )));
        }
        Ok(())
    }
}

/// The attack unit a finished lab produces over and over.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UnitSpec {
    pub name: String,
    pub metal_cost: f64,
    pub energy_cost: f64,
    pub build_time: f64,
}

impl Default for UnitSpec {
    fn default() -> Self {
        UnitSpec {
            name: "light kbot".into(),
            metal_cost: 47.0,
            energy_cost: 938.0,
            build_time: 1420.0,
        }
    }
}

/// A closed range split into `intervals` equal parts (values outside fall in the end parts).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntervalSpec {
    pub low: f64,
    pub high: f64,
    pub intervals: usize,
}

impl IntervalSpec {
    pub const fn new(low: f64, high: f64, intervals: usize) -> Self {
        IntervalSpec {
            low,
            high,
            intervals,
        }
    }

    /// Whether `high > low`, both finite.
    pub fn is_ordered(&self) -> bool {
        self.low.is_finite() && self.high.is_finite() && self.high > self.low
    }

    /// The interval index of `v` in `0..intervals`.
    pub fn index(&self, v: f64) -> usize {
        if self.intervals <= 1 || v.is_nan() {
            return 0;
        }
        let x = (v - self.low) / (self.high - self.low) * self.intervals as f64;
        (x.floor().max(0.0) as usize).min(self.intervals - 1)
    }

    /// The value range `[from, to)` of interval `i` (the end ones reach to ±infinity).
    pub fn bounds(&self, i: usize) -> (f64, f64) {
        let w = (self.high - self.low) / self.intervals as f64;
        let from = if i == 0 {
            f64::NEG_INFINITY
        } else {
            self.low + w * i as f64
        };
        let to = if i + 1 >= self.intervals {
            f64::INFINITY
        } else {
            self.low + w * (i + 1) as f64
        };
        (from, to)
    }

    /// Linear map of `v` onto [0, 1], clipped.
    pub fn fraction(&self, v: f64) -> f64 {
        ((v - self.low) / (self.high - self.low)).clamp(0.0, 1.0)
    }
}

/// The economy-interval state of ch. 4: storage (stock) and gain of metal and energy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EconomyStateSpec {
    pub metal_stock: IntervalSpec,
    pub metal_gain: IntervalSpec,
    pub energy_stock: IntervalSpec,
    pub energy_gain: IntervalSpec,
}

impl Default for EconomyStateSpec {
    /// The in-game AI's layout (`braiin_ai::ai::builders::BuilderModel::standard`): 6 intervals each.
    fn default() -> Self {
        EconomyStateSpec {
            metal_stock: IntervalSpec::new(0.0, 1000.0, 6),
            metal_gain: IntervalSpec::new(-10.0, 20.0, 6),
            energy_stock: IntervalSpec::new(0.0, 1000.0, 6),
            energy_gain: IntervalSpec::new(-100.0, 200.0, 6),
        }
    }
}

impl EconomyStateSpec {
    /// Number of economy states (product of the interval counts).
    pub fn size(&self) -> usize {
        self.metal_stock.intervals
            * self.metal_gain.intervals
            * self.energy_stock.intervals
            * self.energy_gain.intervals
    }

    /// The four interval indices for a stock and gain.
    pub fn indices(&self, stock: Res, gain: Res) -> [usize; 4] {
        [
            self.metal_stock.index(stock.metal),
            self.metal_gain.index(gain.metal),
            self.energy_stock.index(stock.energy),
            self.energy_gain.index(gain.energy),
        ]
    }

    /// Dense index of the four interval indices (metal stock varies slowest).
    pub fn encode(&self, idx: [usize; 4]) -> usize {
        let d = self.dims();
        ((idx[0] * d[1] + idx[1]) * d[2] + idx[2]) * d[3] + idx[3]
    }

    pub fn decode(&self, mut i: usize) -> [usize; 4] {
        let d = self.dims();
        let mut out = [0; 4];
        for k in (0..4).rev() {
            out[k] = i % d[k];
            i /= d[k];
        }
        out
    }

    pub fn dims(&self) -> [usize; 4] {
        [
            self.metal_stock.intervals,
            self.metal_gain.intervals,
            self.energy_stock.intervals,
            self.energy_gain.intervals,
        ]
    }

    pub fn names() -> [&'static str; 4] {
        ["metal_stock", "metal_gain", "energy_stock", "energy_gain"]
    }

    pub fn spec(&self, k: usize) -> &IntervalSpec {
        match k {
            0 => &self.metal_stock,
            1 => &self.metal_gain,
            2 => &self.energy_stock,
            _ => &self.energy_gain,
        }
    }
}

/// The ch. 4 reward at each finished lab: worst gain and lowest stock, each mapped onto [0, 100].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardSpec {
    /// Gain mapped onto [0, 100] (the worse of metal and energy counts).
    pub metal_gain: IntervalSpec,
    pub energy_gain: IntervalSpec,
    /// Stock mapped onto [0, 100] (the lower of metal and energy counts).
    pub metal_stock: IntervalSpec,
    pub energy_stock: IntervalSpec,
    /// Game seconds per time step of the time penalty (−1 × time factor per step) and of discounting.
    pub time_step: f64,
}

impl Default for RewardSpec {
    /// As the in-game AI rewards a finished factory: gain on the state's gain scale, stock as a share
    /// of a full store of 1000.
    fn default() -> Self {
        RewardSpec {
            metal_gain: IntervalSpec::new(-10.0, 20.0, 1),
            energy_gain: IntervalSpec::new(-100.0, 200.0, 1),
            metal_stock: IntervalSpec::new(0.0, 1000.0, 1),
            energy_stock: IntervalSpec::new(0.0, 1000.0, 1),
            time_step: 1.0,
        }
    }
}

impl RewardSpec {
    /// The [0, 200] economy reward for a stock and gain.
    pub fn economy(&self, stock: Res, gain: Res) -> f64 {
        let g = self
            .metal_gain
            .fraction(gain.metal)
            .min(self.energy_gain.fraction(gain.energy));
        let s = self
            .metal_stock
            .fraction(stock.metal)
            .min(self.energy_stock.fraction(stock.energy));
        100.0 * g + 100.0 * s
    }
}

/// Everything the event-driven and frame-stepped simulators need to know about a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Identical builders (ch. 3: 1; ch. 4: 2-10).
    pub builders: usize,
    /// Build power of each builder (a construction kbot: 80).
    pub builder_worker_time: f64,
    /// Seconds a builder travels before each construction starts (0: off, as the thesis' simulator).
    pub travel_time: f64,
    pub start_metal: f64,
    pub start_energy: f64,
    pub metal_storage: f64,
    pub energy_storage: f64,
    /// Unconditional income at start (the commander's).
    pub metal_income: f64,
    pub energy_income: f64,
    pub lab: BuildingSpec,
    pub metal_extractor: BuildingSpec,
    pub solar: BuildingSpec,
    /// Finished labs produce this unit continuously (ch. 4). Off: labs only count towards the goal.
    pub labs_produce: bool,
    pub attack_unit: UnitSpec,
    /// Labs to build in an episode.
    pub goal_labs: usize,
    pub state: EconomyStateSpec,
    pub reward: RewardSpec,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            builders: 1,
            builder_worker_time: 80.0,
            travel_time: 0.0,
            start_metal: 1000.0,
            start_energy: 1000.0,
            metal_storage: 1000.0,
            energy_storage: 1000.0,
            metal_income: 1.5,
            energy_income: 25.0,
            lab: BuildingSpec {
                name: "kbot lab".into(),
                metal_cost: 650.0,
                energy_cost: 1200.0,
                build_time: 6500.0,
                worker_time: 100.0,
                ..Default::default()
            },
            metal_extractor: BuildingSpec {
                name: "metal extractor".into(),
                metal_cost: 53.0,
                energy_cost: 560.0,
                build_time: 1800.0,
                metal_extract: 2.0,
                energy_upkeep: 3.0,
                ..Default::default()
            },
            solar: BuildingSpec {
                name: "solar collector".into(),
                metal_cost: 150.0,
                energy_cost: 0.0,
                build_time: 2800.0,
                energy_make: 20.0,
                ..Default::default()
            },
            labs_produce: false,
            attack_unit: UnitSpec::default(),
            goal_labs: 4,
            state: EconomyStateSpec::default(),
            reward: RewardSpec::default(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("cannot read scenario file {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("scenario file {path} is not valid TOML: {source}")]
    Toml {
        path: String,
        source: toml::de::Error,
    },
    #[error("scenario file {path} is not valid JSON: {source}")]
    Json {
        path: String,
        source: serde_json::Error,
    },
    #[error("scenario file {0} must end in .toml or .json")]
    Extension(String),
    #[error("invalid scenario: {0}")]
    Invalid(String),
}

/// The three build actions of ch. 3 and 4, in table order (the in-game AI's order: 0 metal extractor,
/// 1 energy building, 2 factory).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Build {
    MetalExtractor,
    Solar,
    Lab,
}

impl Build {
    pub const ALL: [Build; 3] = [Build::MetalExtractor, Build::Solar, Build::Lab];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn from_index(i: usize) -> Build {
        Build::ALL[i]
    }

    /// The thesis' one-letter label (Fig. 4.12-4.18): L lab, M metal, S solar.
    pub fn letter(self) -> char {
        match self {
            Build::Lab => 'L',
            Build::MetalExtractor => 'M',
            Build::Solar => 'S',
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Build::Lab => "lab",
            Build::MetalExtractor => "mex",
            Build::Solar => "solar",
        }
    }
}

impl Scenario {
    /// The ch. 3 scenario: one builder, goal 4 labs, labs idle.
    pub fn ch3() -> Self {
        Scenario::default()
    }

    /// The ch. 4 scenario: `builders` builders, goal 10 labs, labs produce attack units.
    pub fn ch4(builders: usize) -> Self {
        Scenario {
            builders,
            goal_labs: 10,
            labs_produce: true,
            ..Scenario::default()
        }
    }

    /// Read a scenario from a `.toml` or `.json` file; fields it lacks keep the values of `base`.
    pub fn load(path: &Path, base: &Scenario) -> Result<Scenario, ScenarioError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: p.clone(),
            source,
        })?;
        // Overlay the file on `base` by merging as JSON values, so partial files work for any base.
        let mut merged = serde_json::to_value(base).expect("a scenario serialises");
        let overlay: serde_json::Value = match path.extension().and_then(|e| e.to_str()) {
            Some("toml") => {
                let v: toml::Value =
                    toml::from_str(&text).map_err(|source| ScenarioError::Toml {
                        path: p.clone(),
                        source,
                    })?;
                serde_json::to_value(v).map_err(|e| ScenarioError::Invalid(e.to_string()))?
            }
            Some("json") => serde_json::from_str(&text).map_err(|source| ScenarioError::Json {
                path: p.clone(),
                source,
            })?,
            _ => return Err(ScenarioError::Extension(p)),
        };
        merge(&mut merged, overlay);
        let s: Scenario = serde_json::from_value(merged)
            .map_err(|e| ScenarioError::Invalid(format!("{p}: {e}")))?;
        s.validate()?;
        Ok(s)
    }

    pub fn validate(&self) -> Result<(), ScenarioError> {
        let inv = |m: &str| Err(ScenarioError::Invalid(m.to_string()));
        if self.builders == 0 || self.builders > 16 {
            return inv("builders must be 1..=16");
        }
        if self.goal_labs == 0 || self.goal_labs > 64 {
            return inv("goal_labs must be 1..=64");
        }
        let nums = [
            self.builder_worker_time,
            self.travel_time,
            self.start_metal,
            self.start_energy,
            self.metal_storage,
            self.energy_storage,
            self.metal_income,
            self.energy_income,
            self.attack_unit.metal_cost,
            self.attack_unit.energy_cost,
        ];
        if nums.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return inv("every number must be finite and >= 0");
        }
        if self.builder_worker_time <= 0.0 {
            return inv("builder_worker_time must be > 0");
        }
        if self.attack_unit.build_time <= 0.0 || !self.attack_unit.build_time.is_finite() {
            return inv("attack_unit.build_time must be > 0");
        }
        if self.labs_produce && self.lab.worker_time <= 0.0 {
            return inv("lab.worker_time must be > 0 when labs produce");
        }
        self.lab.validate("lab")?;
        self.metal_extractor.validate("metal_extractor")?;
        self.solar.validate("solar")?;
        for (name, iv) in [
            ("state.metal_stock", &self.state.metal_stock),
            ("state.metal_gain", &self.state.metal_gain),
            ("state.energy_stock", &self.state.energy_stock),
            ("state.energy_gain", &self.state.energy_gain),
        ] {
            if iv.intervals == 0 || iv.intervals > 64 || !iv.is_ordered() {
                return Err(ScenarioError::Invalid(format!(
                    "{name}: need 1..=64 intervals and high > low"
                )));
            }
        }
        for iv in [
            &self.reward.metal_gain,
            &self.reward.energy_gain,
            &self.reward.metal_stock,
            &self.reward.energy_stock,
        ] {
            if !iv.is_ordered() {
                return inv("reward ranges need high > low");
            }
        }
        if !(self.reward.time_step > 0.0 && self.reward.time_step.is_finite()) {
            return inv("reward.time_step must be > 0");
        }
        Ok(())
    }

    pub fn building(&self, b: Build) -> &BuildingSpec {
        match b {
            Build::Lab => &self.lab,
            Build::MetalExtractor => &self.metal_extractor,
            Build::Solar => &self.solar,
        }
    }

    /// The economy at the start of an episode.
    pub fn start_economy(&self) -> Economy {
        Economy::new(
            Res::new(self.start_metal, self.start_energy),
            Res::new(self.metal_storage, self.energy_storage),
            Res::new(self.metal_income, self.energy_income),
        )
    }

    /// The construction activity of one builder building `b`.
    pub fn construction(&self, b: Build) -> EconomyActivity {
        let spec = self.building(b);
        EconomyActivity::construction(spec.cost(), spec.build_time, self.builder_worker_time)
    }

    /// What a finished lab's production draws (per lab).
    pub fn lab_production(&self) -> EconomyActivity {
        let u = &self.attack_unit;
        EconomyActivity::production(
            Res::new(u.metal_cost, u.energy_cost),
            u.build_time,
            self.lab.worker_time,
        )
    }
}

fn merge(base: &mut serde_json::Value, overlay: serde_json::Value) {
    match (base, overlay) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_cover_everything() {
        let iv = IntervalSpec::new(-10.0, 10.0, 4);
        // (value, its interval)
        for (v, i) in [
            (-100.0, 0),
            (-10.0, 0),
            (-4.9, 1),
            (0.0, 2),
            (9.99, 3),
            (1e9, 3),
        ] {
            assert_eq!(iv.index(v), i, "{v}");
        }
        assert_eq!(iv.bounds(1), (-5.0, 0.0));
    }

    #[test]
    fn economy_state_encoding_round_trips() {
        let s = EconomyStateSpec::default();
        for i in [0, 1, 17, s.size() - 1] {
            assert_eq!(s.encode(s.decode(i)), i);
        }
    }

    #[test]
    fn partial_files_override_only_their_fields() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.toml");
        std::fs::write(&p, "builders = 3\n[metal_extractor]\nmetal_extract = 2.5\n").unwrap();
        let s = Scenario::load(&p, &Scenario::ch4(5)).unwrap();
        assert_eq!(s.builders, 3);
        assert_eq!(s.goal_labs, 10);
        assert_eq!(s.metal_extractor.metal_extract, 2.5);
        assert_eq!(s.metal_extractor.metal_cost, 53.0);
        let j = dir.path().join("s.json");
        std::fs::write(&j, r#"{"goal_labs": 2}"#).unwrap();
        assert_eq!(Scenario::load(&j, &Scenario::ch3()).unwrap().goal_labs, 2);
    }

    #[test]
    fn bad_files_get_clear_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.toml");
        std::fs::write(&p, "builderz = 3\n").unwrap();
        assert!(Scenario::load(&p, &Scenario::ch3())
            .unwrap_err()
            .to_string()
            .contains("builderz"));
        std::fs::write(&p, "builders = 0\n").unwrap();
        assert!(matches!(
            Scenario::load(&p, &Scenario::ch3()),
            Err(ScenarioError::Invalid(_))
        ));
        let q = dir.path().join("s.yaml");
        std::fs::write(&q, "").unwrap();
        assert!(matches!(
            Scenario::load(&q, &Scenario::ch3()),
            Err(ScenarioError::Extension(_))
        ));
    }
}

//! The narrow interface between the AI and whatever runs it.
//!
//! Two things implement [`Game`]: the real engine (a safe wrapper over the Spring callback table, in
//! `ffi`) and the frame-stepped simulator (`braiin-sim`). The AI sees nothing else of its host, so
//! everything it needs is here and nothing more. Positions use the engine's convention: `x` and `z`
//! span the map's ground plane in elmos (8 per map square), `y` is height.

use serde::{Deserialize, Serialize};

/// A unit's id, as the host hands it out. Unique per game, reused only after the unit died.
pub type UnitId = i32;

/// A unit type's id. Valid ids start at 1; the host never receives an id it did not hand out.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
pub struct UnitDefId(pub i32);

/// A position in the world, in elmos.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pos {
    pub x: f32,
    pub y: f32,
    pub z: f32,
}

impl Pos {
    pub const fn new(x: f32, y: f32, z: f32) -> Self {
        Pos { x, y, z }
    }

    /// Distance on the ground plane, ignoring height.
    pub fn distance_2d(self, other: Pos) -> f32 {
        ((self.x - other.x).powi(2) + (self.z - other.z).powi(2)).sqrt()
    }
}

/// The two resources of TA-like games.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Resource {
    Metal,
    Energy,
}

impl Resource {
    pub const ALL: [Resource; 2] = [Resource::Metal, Resource::Energy];
}

/// One resource of a team's economy. Rates are per game second.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ResourceState {
    pub current: f32,
    pub income: f32,
    pub usage: f32,
    pub storage: f32,
}

impl ResourceState {
    /// Income minus usage.
    pub fn gain(&self) -> f32 {
        self.income - self.usage
    }
}

/// A weapon of a unit type.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WeaponDef {
    pub name: String,
    /// Reach in elmos.
    pub range: f32,
    /// Damage of one salvo against ordinary armour.
    pub damage: f32,
    /// Seconds between salvos.
    pub reload_time: f32,
    /// Fired only on the player's command (a commander's special weapon, TA's `commandfire`): it
    /// is no part of the unit's sustained fire.
    #[serde(default)]
    pub manual_fire: bool,
    /// Can only aim at aircraft.
    #[serde(default)]
    pub air_only: bool,
    /// Shoots down missiles only (an anti-nuke): no fire at units at all.
    #[serde(default)]
    pub interceptor: bool,
    /// Its damage paralyses and destroys nothing.
    #[serde(default)]
    pub paralyzer: bool,
    /// Seconds to stockpile one round, for a weapon that fires only what it stockpiled (nukes,
    /// tactical missiles); 0 for one that does not.
    #[serde(default)]
    pub stockpile_time: f32,
    /// How far its shots stray: the sine of the aim error (the engine's `accuracy`) and of each
    /// projectile's spread (`sprayAngle`) combined; 0 for a weapon that hits where it aims.
    #[serde(default)]
    pub inaccuracy: f32,
}

/// Damage per second above this is not sustained fire (one-shot weapons declare huge damage with a
/// short reload); it is counted as this much.
pub const MAX_WEAPON_DPS: f32 = 2000.0;

impl WeaponDef {
    /// Damage per second against ordinary armour, in sustained fire: a manual-fire weapon, an
    /// interceptor or a paralyser counts nothing, a stockpiled one fires no faster than it
    /// stockpiles, and an absurd figure is capped at [`MAX_WEAPON_DPS`].
    pub fn dps(&self) -> f32 {
        if self.manual_fire || self.interceptor || self.paralyzer {
            return 0.0;
        }
        let period = self.reload_time.max(self.stockpile_time);
        let dps = if period > 0.0 {
            self.damage / period
        } else {
            self.damage
        };
        dps.clamp(0.0, MAX_WEAPON_DPS)
    }
}

/// What the AI knows of a unit type. Read once at start; every property the AI's classification and
/// economy model need, so no unit names are ever hard-coded.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UnitDef {
    pub id: UnitDefId,
    /// The internal name (e.g. `armcom`).
    pub name: String,
    /// The name shown to players.
    pub human_name: String,
    pub metal_cost: f32,
    pub energy_cost: f32,
    /// Build time in the engine's work units: seconds to build = build_time / builder's worker_time.
    pub build_time: f32,
    /// Build power; 0 for non-builders.
    pub worker_time: f32,
    pub max_health: f32,
    /// Maximum speed in elmos per second; 0 for buildings.
    pub speed: f32,
    /// Metal extraction depth (TA's `extractsmetal`); > 0 for metal extractors.
    pub extracts_metal: f32,
    /// Resources made per second without conditions (e.g. a solar collector's energy).
    pub metal_make: f32,
    pub energy_make: f32,
    /// Resources drawn per second while active.
    pub metal_upkeep: f32,
    pub energy_upkeep: f32,
    /// Storage this unit adds to its team.
    pub metal_storage: f32,
    pub energy_storage: f32,
    pub is_builder: bool,
    pub can_move: bool,
    /// The game's commander flag (TA-like games mark the start unit so).
    pub is_commander: bool,
    /// Unit types this one can build (empty for non-builders).
    pub build_options: Vec<UnitDefId>,
    pub weapons: Vec<WeaponDef>,
    /// Footprint in map squares (x, z).
    pub footprint: (i32, i32),
    /// Water depth the type needs where it is built or stands (> 0: only in water this deep).
    #[serde(default)]
    pub min_water_depth: f32,
    /// Deepest water it can be built or stand in; `None` for no limit.
    #[serde(default)]
    pub max_water_depth: Option<f32>,
    /// An aircraft.
    #[serde(default)]
    pub can_fly: bool,
    /// Energy made from the wind, at most this much per second (TA's `windgenerator`).
    #[serde(default)]
    pub wind_generator: f32,
    /// Energy made per unit of the map's tidal strength (TA's `tidalgenerator`).
    #[serde(default)]
    pub tidal_generator: f32,
    /// Can only be built on a geothermal vent.
    #[serde(default)]
    pub needs_geo: bool,
    /// An energy converter (metal maker) run by the game's rules: it turns up to this much energy
    /// per second into metal, at [`UnitDef::conversion_ratio`] metal per energy. 0 for others.
    #[serde(default)]
    pub converts_energy: f32,
    #[serde(default)]
    pub conversion_ratio: f32,
    /// Floats on water (ships, floating buildings) rather than standing on the sea floor.
    #[serde(default)]
    pub floats: bool,
    /// A hovercraft: moves over land and water alike.
    #[serde(default)]
    pub can_hover: bool,
    /// How far from a site a builder can build, in elmos.
    #[serde(default)]
    pub build_distance: f32,
    /// Sight radius in elmos.
    #[serde(default)]
    pub los_radius: f32,
    /// How fast it turns, in radians per second; 0: not told (a host may turn it at once).
    #[serde(default)]
    pub turn_rate: f32,
    /// How fast it gains and loses speed, in elmos per second squared; 0: not told.
    #[serde(default)]
    pub acceleration: f32,
    #[serde(default)]
    pub brake_rate: f32,
    /// How much an uphill slope slows it (its move type's `slopeMod`: the engine's ground units
    /// move at 1 / (1 + slope × slope_mod) of their speed uphill, slope being 1 − the ground
    /// normal's height, times the share of the way that goes uphill); 0: not told, or no ground
    /// unit.
    #[serde(default)]
    pub slope_mod: f32,
    /// The steepest ground it can climb (its move type's `maxSlope`, in the same measure as
    /// `slope_mod`'s slope: 1 − the ground normal's height); 0: not told, or no ground unit.
    #[serde(default)]
    pub max_slope: f32,
}

impl UnitDef {
    /// Sum of the weapons' damage per second.
    pub fn dps(&self) -> f32 {
        self.weapons.iter().map(WeaponDef::dps).sum()
    }

    /// Damage per second of the weapons that can hit ground targets.
    pub fn ground_dps(&self) -> f32 {
        self.weapons
            .iter()
            .filter(|w| !w.air_only)
            .map(WeaponDef::dps)
            .sum()
    }

    /// Whether some weapon of it (not a manual-fire one) shoots at aircraft only.
    pub fn is_anti_air(&self) -> bool {
        self.weapons.iter().any(|w| w.air_only && !w.manual_fire)
    }

    /// Whether water `depth` elmos deep (negative: land that high) suits this type.
    pub fn fits_depth(&self, depth: f32) -> bool {
        depth >= self.min_water_depth && self.max_water_depth.map_or(true, |max| depth <= max)
    }

    /// Metal per second it makes from energy when it runs at capacity.
    pub fn converted_metal(&self) -> f32 {
        self.converts_energy * self.conversion_ratio
    }

    /// Longest weapon range, 0 without weapons.
    pub fn max_range(&self) -> f32 {
        self.weapons.iter().map(|w| w.range).fold(0.0, f32::max)
    }
}

/// A feature on the map that reclaiming gives metal for (a wreck, a rock).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Feature {
    pub pos: Pos,
    /// The metal left in it.
    pub metal: f32,
}

/// A unit as seen now: one of ours, or an enemy in line of sight or radar.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnitInfo {
    pub id: UnitId,
    /// `None` for an enemy seen only on radar (its type is unknown).
    pub def: Option<UnitDefId>,
    pub pos: Pos,
    pub health: f32,
    pub max_health: f32,
    /// Construction progress in [0, 1]; 1 for finished units.
    pub build_progress: f32,
    pub team: i32,
}

impl UnitInfo {
    pub fn is_finished(&self) -> bool {
        self.build_progress >= 1.0
    }
}

/// The map the game is played on.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapInfo {
    /// Width (x) and height (z) in elmos.
    pub width: f32,
    pub height: f32,
    /// Centres of the metal spots, from the engine's resource-spot query.
    pub metal_spots: Vec<Pos>,
    /// Where our team starts (some games answer zeros before the game starts: then the
    /// commander's position is the base).
    pub start_pos: Pos,
    /// The wind's range, energy per second of a generator that takes all of it.
    #[serde(default)]
    pub min_wind: f32,
    #[serde(default)]
    pub max_wind: f32,
    /// Tidal strength: energy per second of a tidal generator of factor 1.
    #[serde(default)]
    pub tidal_strength: f32,
    /// Geothermal vents known at start.
    #[serde(default)]
    pub geo_vents: Vec<Pos>,
    /// Metal per second an extractor of extraction depth 1 makes on each of `metal_spots`, by the
    /// engine's own rule (the metal of every metal-map square whose centre lies within the
    /// map's extractor radius); empty when the host does not tell.
    #[serde(default)]
    pub spot_yields: Vec<f32>,
}

/// An order to one of our units. Orders are asynchronous: a successful [`Game::order`] means the host
/// queued it, not that it was carried out; completion arrives later as an event.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Order {
    /// Build a unit of the given type at a position (`facing`: 0 south, 1 east, 2 north, 3 west).
    Build {
        def: UnitDefId,
        pos: Pos,
        facing: i32,
    },
    Move(Pos),
    Attack(UnitId),
    /// Fire the unit's manual-fire weapon (a TA-like commander's disintegrator gun) at a unit.
    ManualFire(UnitId),
    /// Move, attacking what is met on the way.
    Fight(Pos),
    Patrol(Pos),
    Guard(UnitId),
    Repair(UnitId),
    /// Reclaim every feature (wreck, rock, tree) within `radius` of `pos`: a wreck gives back
    /// much of the metal its unit cost.
    Reclaim {
        pos: Pos,
        radius: f32,
    },
    Stop,
}

/// Why a call to the host failed. Never a panic: the AI logs these and carries on.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GameError {
    #[error("unit {0} is not ours or does not exist")]
    UnknownUnit(UnitId),
    #[error("unknown unit def {0:?}")]
    UnknownUnitDef(UnitDefId),
    #[error("the host refused the order ({0})")]
    OrderRefused(String),
    #[error("the host call failed: {0}")]
    CallFailed(String),
}

/// The events the AI reacts to, decoded from the host's raw events.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Event {
    /// The game starts for this AI.
    Init {
        team: i32,
    },
    /// The AI is being unloaded (`reason` as the host gives it).
    Release {
        reason: i32,
    },
    /// A game frame passed (30 frames per game second).
    Update {
        frame: i32,
    },
    UnitCreated {
        unit: UnitId,
        builder: Option<UnitId>,
    },
    UnitFinished {
        unit: UnitId,
    },
    UnitIdle {
        unit: UnitId,
    },
    UnitMoveFailed {
        unit: UnitId,
    },
    UnitDamaged {
        unit: UnitId,
        attacker: Option<UnitId>,
        damage: f32,
    },
    UnitDestroyed {
        unit: UnitId,
        attacker: Option<UnitId>,
    },
    /// A unit of ours changed team (given away or captured).
    UnitGiven {
        unit: UnitId,
        old_team: i32,
        new_team: i32,
    },
    EnemyEnterLos {
        enemy: UnitId,
    },
    EnemyLeaveLos {
        enemy: UnitId,
    },
    EnemyEnterRadar {
        enemy: UnitId,
    },
    EnemyLeaveRadar {
        enemy: UnitId,
    },
    EnemyDamaged {
        enemy: UnitId,
        attacker: Option<UnitId>,
        damage: f32,
    },
    EnemyDestroyed {
        enemy: UnitId,
        attacker: Option<UnitId>,
    },
    EnemyCreated {
        enemy: UnitId,
    },
    EnemyFinished {
        enemy: UnitId,
    },
    /// A command of a unit finished (`command_id` as the host numbers commands).
    CommandFinished {
        unit: UnitId,
        command_id: i32,
    },
    /// A text message from a player.
    Message {
        player: i32,
        text: String,
    },
}

/// What the AI may ask of and tell its host.
pub trait Game {
    /// Current game frame (30 per game second).
    fn frame(&self) -> i32;
    /// Our team's id.
    fn team(&self) -> i32;
    /// The game's name (e.g. "brAIIn Test Game").
    fn game_name(&self) -> String;
    /// The game's version (e.g. "V15.8.2"); empty when the host does not tell.
    fn game_version(&self) -> String {
        String::new()
    }
    /// The map's name; empty when the host does not tell.
    fn map_name(&self) -> String {
        String::new()
    }
    /// One resource of our team's economy.
    fn economy(&self, resource: Resource) -> Result<ResourceState, GameError>;
    /// Every unit type of the game, read once at start.
    fn unit_defs(&self) -> Vec<UnitDef>;
    /// The map: size, metal spots, our start position.
    fn map(&self) -> MapInfo;
    /// Our units, finished or under construction.
    fn own_units(&self) -> Vec<UnitInfo>;
    /// Enemy units in line of sight or radar.
    fn enemy_units(&self) -> Vec<UnitInfo>;
    /// One unit, ours or a visible enemy; `None` if unknown or out of sight.
    fn unit(&self, id: UnitId) -> Option<UnitInfo>;
    /// The ground's height at a position (negative: under water that deep); `None` if the host
    /// cannot tell.
    fn elevation(&self, _pos: Pos) -> Option<f32> {
        None
    }
    /// The wind's strength now (energy per second of a generator that takes all of it); `None` if
    /// the host cannot tell.
    fn current_wind(&self) -> Option<f32> {
        None
    }
    /// The reclaimable features holding metal within `radius` of `centre` (the wrecks of the
    /// units that died there, rocks); none where the host has no features (the simulator).
    fn metal_features(&self, _centre: Pos, _radius: f32) -> Vec<Feature> {
        Vec::new()
    }
    /// The closest position near `near` where a unit of type `def` can be built, within `radius`
    /// elmos; `None` if there is none.
    fn find_build_site(&self, def: UnitDefId, near: Pos, radius: f32) -> Option<Pos>;
    /// Give one of our units an order, replacing its queue.
    fn order(&mut self, unit: UnitId, order: Order) -> Result<(), GameError>;
    /// Places a finished unit of type `def` of ours at `at`: a scenario's set-up (the engine
    /// allows it as a cheat, with one player in the game), never used in play. Hosts that cannot
    /// refuse.
    fn spawn_unit(&mut self, def: UnitDefId, _at: Pos) -> Result<UnitId, GameError> {
        Err(GameError::CallFailed(format!(
            "this host cannot place a unit ({def:?})"
        )))
    }
    /// Tell other players something in the game's chat or console (for debugging aids).
    fn say(&mut self, text: &str);
    /// A directory where this AI may keep files across games (learned tables); `None` if none.
    fn data_dir(&self) -> Option<std::path::PathBuf>;
    /// The directory the AI was installed in (beside its library: the tables it ships with);
    /// `None` if the host does not tell.
    fn install_dir(&self) -> Option<std::path::PathBuf> {
        None
    }
    /// A lobby option (a key of AIOptions.lua) as text; `None` if unset.
    fn option(&self, key: &str) -> Option<String>;
}

//! The unit types of the simulated game, filled the way the engine fills [`UnitDef`]s, plus the few
//! numbers only the simulator needs (line of sight, build distance). Every number lives here, so the
//! world reads unit data from one place.

use braiin_ai::game::{UnitDef, UnitDefId, WeaponDef};

/// One unit type: what the AI sees of it and what the simulator needs beside.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitType {
    pub def: UnitDef,
    /// Line-of-sight radius in elmos.
    pub los_radius: f32,
    /// How far from a build site's centre a builder may stand while building, in elmos.
    pub build_distance: f32,
    /// Health regained per second.
    pub auto_heal: f32,
}

impl UnitType {
    /// Immobile (a lab may still "can move" to pass move orders on to its units).
    pub fn is_building(&self) -> bool {
        self.def.speed <= 0.0
    }

    pub fn is_factory(&self) -> bool {
        self.def.is_builder && self.is_building()
    }

    pub fn is_armed(&self) -> bool {
        !self.def.weapons.is_empty()
    }

    /// Half the footprint's extent along x and z, in elmos.
    pub fn half_extent(&self) -> (f32, f32) {
        (
            self.def.footprint.0 as f32 * 4.0,
            self.def.footprint.1 as f32 * 4.0,
        )
    }
}

/// Why unit defs cannot make a [`UnitTable`].
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum TableError {
    #[error("the game has no unit defs")]
    Empty,
    #[error("unit def {name:?} has id {found} where id {expected} belongs: the world takes the engine's dense unit def ids 1..N in order")]
    NotDense {
        name: String,
        found: i32,
        expected: i32,
    },
}

/// Every unit type of a game; ids are 1-based positions in `types`.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitTable {
    types: Vec<UnitType>,
}

impl UnitTable {
    /// Build a table; the defs' ids must be 1, 2, ... in order.
    ///
    /// # Panics
    /// If they are not (see [`UnitTable::try_new`]).
    pub fn new(types: Vec<UnitType>) -> Self {
        Self::try_new(types).unwrap_or_else(|e| panic!("{e}"))
    }

    /// Build a table, or say why the defs' ids are not 1, 2, ... in order.
    pub fn try_new(types: Vec<UnitType>) -> Result<Self, TableError> {
        if types.is_empty() {
            return Err(TableError::Empty);
        }
        for (i, t) in types.iter().enumerate() {
            let expected = i as i32 + 1;
            if t.def.id != UnitDefId(expected) {
                return Err(TableError::NotDense {
                    name: t.def.name.clone(),
                    found: t.def.id.0,
                    expected,
                });
            }
        }
        Ok(UnitTable { types })
    }

    /// The table of a game's unit defs as the engine reports them (a game file's): sight radius
    /// and build distance from the defs, no self-repair (the defs do not tell it). The defs are
    /// taken in id order; the ids must be the engine's dense 1..N.
    pub fn from_defs(defs: &[UnitDef]) -> Result<Self, TableError> {
        let mut defs = defs.to_vec();
        defs.sort_by_key(|d| d.id);
        Self::try_new(
            defs.into_iter()
                .map(|def| UnitType {
                    los_radius: def.los_radius.max(0.0),
                    build_distance: def.build_distance.max(0.0),
                    auto_heal: 0.0,
                    def,
                })
                .collect(),
        )
    }

    pub fn get(&self, id: UnitDefId) -> Option<&UnitType> {
        usize::try_from(id.0 - 1)
            .ok()
            .and_then(|i| self.types.get(i))
    }

    pub fn by_name(&self, name: &str) -> Option<&UnitType> {
        self.types.iter().find(|t| t.def.name == name)
    }

    pub fn iter(&self) -> impl Iterator<Item = &UnitType> {
        self.types.iter()
    }

    pub fn defs(&self) -> Vec<UnitDef> {
        self.types.iter().map(|t| t.def.clone()).collect()
    }

    /// The start unit: the first type with the commander flag.
    pub fn commander(&self) -> Option<&UnitType> {
        self.types.iter().find(|t| t.def.is_commander)
    }

    /// The sides' start units, in id order: the types with the commander flag that no type builds
    /// (a commander some builder makes, such as a decoy, starts no side); all flagged types if every
    /// one of them is buildable.
    pub fn start_commanders(&self) -> Vec<&UnitType> {
        let built: std::collections::BTreeSet<UnitDefId> = self
            .types
            .iter()
            .flat_map(|t| t.def.build_options.iter().copied())
            .collect();
        let flagged = || self.types.iter().filter(|t| t.def.is_commander);
        let start: Vec<&UnitType> = flagged().filter(|t| !built.contains(&t.def.id)).collect();
        if start.is_empty() {
            flagged().collect()
        } else {
            start
        }
    }

    /// The project's test game (`sim/content/game`, Balanced Annihilation-like numbers): a commander,
    /// a construction kbot, a light kbot, a kbot lab, a metal extractor, a solar collector and a
    /// light laser tower, with the same names, costs, health, speeds, sight and weapons.
    pub fn test_game() -> Self {
        // What the commander and the construction kbot build.
        const BASE_OPTIONS: &[&str] = &["kbotlab", "llt", "mex", "solar"];
        let weapon = |name: &str, range: f32, reload_time: f32, damage: f32| WeaponDef {
            name: name.to_string(),
            range,
            damage,
            reload_time,
            ..WeaponDef::default()
        };
        // What every type has: names, costs (metal, energy, build time; whole numbers in the unit
        // files), health and the side of its square footprint in map squares (the unit files'
        // footprint × 2).
        let unit = |name: &str, human: &str, cost: [u32; 3], max_health: f32, side: i32| UnitDef {
            name: name.to_string(),
            human_name: human.to_string(),
            metal_cost: cost[0] as f32,
            energy_cost: cost[1] as f32,
            build_time: cost[2] as f32,
            max_health,
            footprint: (side, side),
            ..UnitDef::default()
        };
        // Each type with the simulator's own numbers (sight radius, build distance, self-repair) and
        // the names of the types it builds. Speeds: the engine reports elmos per second (the unit
        // files' per-frame maxvelocity × 30).
        let mut types: Vec<(UnitDef, [f32; 3], &[&str])> = vec![
            (
                UnitDef {
                    worker_time: 300.0,
                    speed: 1.25 * 30.0,
                    metal_make: 1.5,
                    energy_make: 25.0,
                    is_builder: true,
                    can_move: true,
                    is_commander: true,
                    weapons: vec![weapon("commander_laser", 300.0, 0.9, 70.0)],
                    ..unit("commander", "Commander", [2667, 26667, 75000], 3000.0, 4)
                },
                [450.0, 120.0, 2.5],
                BASE_OPTIONS,
            ),
            (
                UnitDef {
                    worker_time: 80.0,
                    speed: 1.2 * 30.0,
                    is_builder: true,
                    can_move: true,
                    ..unit("conkbot", "Construction Kbot", [109, 1622, 3453], 290.0, 4)
                },
                [400.0, 90.0, 0.0],
                BASE_OPTIONS,
            ),
            (
                UnitDef {
                    worker_time: 100.0,
                    is_builder: true,
                    // As in the test game: "can move" so its units take the lab's move orders,
                    // speed 0.
                    can_move: true,
                    ..unit("kbotlab", "Kbot Lab", [650, 1200, 6500], 2900.0, 12)
                },
                [250.0, 100.0, 0.0],
                &["conkbot", "lightkbot"],
            ),
            (
                UnitDef {
                    speed: 2.8 * 30.0,
                    can_move: true,
                    weapons: vec![weapon("kbot_laser", 180.0, 0.6, 18.0)],
                    ..unit("lightkbot", "Light Kbot", [47, 938, 1420], 300.0, 4)
                },
                [400.0, 0.0, 0.0],
                &[],
            ),
            (
                UnitDef {
                    weapons: vec![weapon("tower_laser", 430.0, 1.2, 75.0)],
                    ..unit("llt", "Light Laser Tower", [86, 679, 2662], 560.0, 4)
                },
                [470.0, 0.0, 0.0],
                &[],
            ),
            (
                UnitDef {
                    extracts_metal: 0.001,
                    metal_storage: 50.0,
                    ..unit("mex", "Metal Extractor", [53, 560, 1800], 280.0, 6)
                },
                [250.0, 0.0, 0.0],
                &[],
            ),
            (
                UnitDef {
                    energy_make: 20.0,
                    energy_storage: 50.0,
                    ..unit("solar", "Solar Collector", [150, 0, 2800], 500.0, 8)
                },
                [250.0, 0.0, 0.0],
                &[],
            ),
        ];
        // Ids as the engine numbers them: the game's unit names in alphabetical order, from 1; build
        // options in id order, as the engine lists them.
        types.sort_by(|a, b| a.0.name.cmp(&b.0.name));
        let id_of = |name: &str| {
            let at = types.iter().position(|(def, ..)| def.name == name);
            UnitDefId(at.expect("a unit of the test game") as i32 + 1)
        };
        let types = types
            .iter()
            .enumerate()
            .map(|(i, (def, sim, builds))| {
                let [los_radius, build_distance, auto_heal] = *sim;
                let mut build_options: Vec<UnitDefId> = builds.iter().map(|n| id_of(n)).collect();
                build_options.sort();
                let id = UnitDefId(i as i32 + 1);
                // Every mobile unit of the test game turns 1100/65536 of a circle and gains 0.2
                // and loses 0.5 elmos per frame of speed each frame (the unit files' defaults).
                let mobile = def.speed > 0.0;
                let per_frame2 = |v: f32| if mobile { v * 900.0 } else { 0.0 };
                let def = UnitDef {
                    id,
                    build_options,
                    turn_rate: if mobile {
                        1100.0 * std::f32::consts::TAU / 65536.0 * 30.0
                    } else {
                        0.0
                    },
                    acceleration: per_frame2(0.2),
                    brake_rate: per_frame2(0.5),
                    ..def.clone()
                };
                UnitType {
                    def,
                    los_radius,
                    build_distance,
                    auto_heal,
                }
            })
            .collect();
        UnitTable::new(types)
    }
}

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
        // Ids as the engine numbers them: the game's unit names in alphabetical order.
        const COMMANDER: i32 = 1;
        const CONSTRUCTOR: i32 = 2;
        const LAB: i32 = 3;
        const LIGHT_KBOT: i32 = 4;
        const TOWER: i32 = 5;
        const EXTRACTOR: i32 = 6;
        const SOLAR: i32 = 7;
        // Build options in id order, as the engine lists them.
        let base_options = vec![
            UnitDefId(LAB),
            UnitDefId(TOWER),
            UnitDefId(EXTRACTOR),
            UnitDefId(SOLAR),
        ];
        let weapon = |name: &str, range: f32, reload_time: f32, damage: f32| WeaponDef {
            name: name.to_string(),
            range,
            damage,
            reload_time,
            ..WeaponDef::default()
        };
        let blank = |id: i32, name: &str, human: &str| UnitDef {
            id: UnitDefId(id),
            name: name.to_string(),
            human_name: human.to_string(),
            ..UnitDef::default()
        };
        // Speeds: the engine reports elmos per second (the unit files' per-frame maxvelocity × 30);
        // footprints in map squares (the unit files' footprint × 2).
        let types = vec![
            UnitType {
                def: UnitDef {
                    metal_cost: 2667.0,
                    energy_cost: 26667.0,
                    build_time: 75000.0,
                    worker_time: 300.0,
                    max_health: 3000.0,
                    speed: 1.25 * 30.0,
                    metal_make: 1.5,
                    energy_make: 25.0,
                    is_builder: true,
                    can_move: true,
                    is_commander: true,
                    build_options: base_options.clone(),
                    weapons: vec![weapon("commander_laser", 300.0, 0.9, 70.0)],
                    footprint: (4, 4),
                    ..blank(COMMANDER, "commander", "Commander")
                },
                los_radius: 450.0,
                build_distance: 120.0,
                auto_heal: 2.5,
            },
            UnitType {
                def: UnitDef {
                    metal_cost: 109.0,
                    energy_cost: 1622.0,
                    build_time: 3453.0,
                    worker_time: 80.0,
                    max_health: 290.0,
                    speed: 1.2 * 30.0,
                    is_builder: true,
                    can_move: true,
                    build_options: base_options,
                    footprint: (4, 4),
                    ..blank(CONSTRUCTOR, "conkbot", "Construction Kbot")
                },
                los_radius: 400.0,
                build_distance: 90.0,
                auto_heal: 0.0,
            },
            UnitType {
                def: UnitDef {
                    metal_cost: 650.0,
                    energy_cost: 1200.0,
                    build_time: 6500.0,
                    worker_time: 100.0,
                    max_health: 2900.0,
                    is_builder: true,
                    // As in the test game: "can move" so its units take the lab's move orders, speed 0.
                    can_move: true,
                    build_options: vec![UnitDefId(CONSTRUCTOR), UnitDefId(LIGHT_KBOT)],
                    footprint: (12, 12),
                    ..blank(LAB, "kbotlab", "Kbot Lab")
                },
                los_radius: 250.0,
                build_distance: 100.0,
                auto_heal: 0.0,
            },
            UnitType {
                def: UnitDef {
                    metal_cost: 47.0,
                    energy_cost: 938.0,
                    build_time: 1420.0,
                    max_health: 300.0,
                    speed: 2.8 * 30.0,
                    can_move: true,
                    weapons: vec![weapon("kbot_laser", 180.0, 0.6, 18.0)],
                    footprint: (4, 4),
                    ..blank(LIGHT_KBOT, "lightkbot", "Light Kbot")
                },
                los_radius: 400.0,
                build_distance: 0.0,
                auto_heal: 0.0,
            },
            UnitType {
                def: UnitDef {
                    metal_cost: 86.0,
                    energy_cost: 679.0,
                    build_time: 2662.0,
                    max_health: 560.0,
                    weapons: vec![weapon("tower_laser", 430.0, 1.2, 75.0)],
                    footprint: (4, 4),
                    ..blank(TOWER, "llt", "Light Laser Tower")
                },
                los_radius: 470.0,
                build_distance: 0.0,
                auto_heal: 0.0,
            },
            UnitType {
                def: UnitDef {
                    metal_cost: 53.0,
                    energy_cost: 560.0,
                    build_time: 1800.0,
                    max_health: 280.0,
                    extracts_metal: 0.001,
                    metal_storage: 50.0,
                    footprint: (6, 6),
                    ..blank(EXTRACTOR, "mex", "Metal Extractor")
                },
                los_radius: 250.0,
                build_distance: 0.0,
                auto_heal: 0.0,
            },
            UnitType {
                def: UnitDef {
                    metal_cost: 150.0,
                    energy_cost: 0.0,
                    build_time: 2800.0,
                    max_health: 500.0,
                    energy_make: 20.0,
                    energy_storage: 50.0,
                    footprint: (8, 8),
                    ..blank(SOLAR, "solar", "Solar Collector")
                },
                los_radius: 250.0,
                build_distance: 0.0,
                auto_heal: 0.0,
            },
        ];
        UnitTable::new(types)
    }
}

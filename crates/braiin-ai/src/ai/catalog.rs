//! Unit classification from unit-def properties alone (no unit names), so the AI plays any TA-like
//! game whose defs carry the usual flags: the project's test game, Balanced Annihilation and its kin.

use crate::game::{MapInfo, UnitDef, UnitDefId};
use std::collections::BTreeMap;

/// What a unit type is for, as far as the AI cares. One role per type; the first match in this
/// order wins: commander, mobile builder, factory, metal extractor, energy producer, defence, combat.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Role {
    Commander,
    MobileBuilder,
    Factory,
    MetalExtractor,
    EnergyProducer,
    Defence,
    Combat,
    /// Storage, walls, radar, transports and anything else the AI does not build on purpose.
    Other,
}

/// Energy a type produces per second without conditions: its `energy_make` plus a negative upkeep
/// (TA-like games often declare solar collectors as units that "use" negative energy).
pub fn energy_output(def: &UnitDef) -> f32 {
    def.energy_make + (-def.energy_upkeep).max(0.0)
}

/// Energy a type is expected to produce on `map`: its unconditional output, plus the wind it can
/// count on (capped by what the generator takes) and the tide times its factor. The wind blows
/// anywhere between the map's minimum and maximum; what counts is a quarter of the range below
/// the mean (the calm spells are when the energy is missed).
pub fn expected_energy(def: &UnitDef, map: &MapInfo) -> f32 {
    let wind = if def.wind_generator > 0.0 {
        let mean = (map.min_wind + map.max_wind) / 2.0;
        let reliable = mean - (map.max_wind - map.min_wind).abs() / 4.0;
        reliable.clamp(0.0, def.wind_generator)
    } else {
        0.0
    };
    energy_output(def) + wind + def.tidal_generator.max(0.0) * map.tidal_strength.max(0.0)
}

/// Whether a type makes energy at all, on some map.
fn makes_energy(def: &UnitDef) -> bool {
    energy_output(def) > 0.0 || def.wind_generator > 0.0 || def.tidal_generator > 0.0
}

/// Classify one unit type.
pub fn classify(def: &UnitDef) -> Role {
    let armed = !def.weapons.is_empty();
    let mobile = def.can_move && def.speed > 0.0;
    if def.is_commander {
        Role::Commander
    } else if def.is_builder && mobile && def.worker_time > 0.0 && !def.build_options.is_empty() {
        Role::MobileBuilder
    } else if def.is_builder && !mobile && !def.build_options.is_empty() {
        Role::Factory
    } else if def.extracts_metal > 0.0 && !mobile {
        Role::MetalExtractor
    } else if makes_energy(def) && !armed && !mobile && def.metal_make <= 0.0 {
        Role::EnergyProducer
    } else if armed && !mobile {
        Role::Defence
    } else if armed && mobile {
        Role::Combat
    } else {
        Role::Other
    }
}

/// Every unit type of the game, classified once at start.
#[derive(Clone, Debug, Default)]
pub struct Catalog {
    defs: BTreeMap<UnitDefId, UnitDef>,
    roles: BTreeMap<UnitDefId, Role>,
    /// For each type: how many factories must stand before one of it can be started (see
    /// [`Catalog::tech`]).
    tech: BTreeMap<UnitDefId, u8>,
}

/// Types that need this many factories before them (counted from the commander) are tech 2.
pub const ADVANCED: u8 = 2;

impl Catalog {
    pub fn new(defs: Vec<UnitDef>) -> Self {
        let roles: BTreeMap<UnitDefId, Role> = defs.iter().map(|d| (d.id, classify(d))).collect();
        let defs: BTreeMap<UnitDefId, UnitDef> = defs.into_iter().map(|d| (d.id, d)).collect();
        let tech = tech_levels(&defs, &roles);
        Catalog { defs, roles, tech }
    }

    /// How many factories stand before a type can be started, counted along the build tree from
    /// the commander: what the commander builds is 0, what a factory of level n makes is n + 1,
    /// what a mobile builder builds is its own level. Tech-1 factories are 0, their units 1; a
    /// factory only their constructors build is 1, and its units (advanced constructors) and what
    /// only those build are 2. Types no commander leads to count as 0.
    pub fn tech(&self, id: UnitDefId) -> u8 {
        self.tech.get(&id).copied().unwrap_or(0)
    }

    /// Whether a type needs an advanced (tech-2) builder or factory.
    pub fn is_advanced(&self, id: UnitDefId) -> bool {
        self.tech(id) >= ADVANCED
    }

    pub fn len(&self) -> usize {
        self.defs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.defs.is_empty()
    }

    /// Every unit type by id.
    pub fn defs(&self) -> &BTreeMap<UnitDefId, UnitDef> {
        &self.defs
    }

    pub fn def(&self, id: UnitDefId) -> Option<&UnitDef> {
        self.defs.get(&id)
    }

    pub fn role(&self, id: UnitDefId) -> Role {
        self.roles.get(&id).copied().unwrap_or(Role::Other)
    }

    /// A type that builds other units while walking around: the commander or a construction unit.
    pub fn is_mobile_builder(&self, id: UnitDefId) -> bool {
        matches!(self.role(id), Role::Commander | Role::MobileBuilder)
    }

    /// The types `builder` can build that have `role`.
    pub fn options_with_role(&self, builder: UnitDefId, role: Role) -> Vec<UnitDefId> {
        let Some(def) = self.def(builder) else {
            return Vec::new();
        };
        def.build_options
            .iter()
            .copied()
            .filter(|&o| self.role(o) == role)
            .collect()
    }

    /// The metal extractor `builder` should build: the deepest extraction, then the cheapest (an
    /// advanced constructor builds the advanced extractor).
    pub fn best_extractor(&self, builder: UnitDefId) -> Option<UnitDefId> {
        self.options_with_role(builder, Role::MetalExtractor)
            .into_iter()
            .filter_map(|o| self.def(o).map(|d| (o, d)))
            .filter(|(_, d)| d.min_water_depth <= 0.0)
            .max_by(|a, b| {
                a.1.extracts_metal
                    .total_cmp(&b.1.extracts_metal)
                    .then(cost(b.1).total_cmp(&cost(a.1)))
            })
            .map(|(o, _)| o)
            .or_else(|| {
                self.best_by(builder, Role::MetalExtractor, |d| {
                    d.extracts_metal / cost(d).max(1.0)
                })
            })
    }

    /// The energy buildings `builder` can build, best first by the energy they are expected to
    /// make on `map` per unit of cost. Geothermal plants are left out on a map without vents;
    /// types that need water are left out when `water_depth_near_base` is less than they need.
    pub fn energy_candidates(
        &self,
        builder: UnitDefId,
        map: &MapInfo,
        water_depth_near_base: f32,
    ) -> Vec<UnitDefId> {
        let mut scored: Vec<(UnitDefId, f32)> = self
            .options_with_role(builder, Role::EnergyProducer)
            .into_iter()
            .filter_map(|o| self.def(o).map(|d| (o, d)))
            .filter(|(_, d)| !d.needs_geo || !map.geo_vents.is_empty())
            .filter(|(_, d)| d.min_water_depth <= 0.0 || water_depth_near_base >= d.min_water_depth)
            .map(|(o, d)| (o, expected_energy(d, map) / cost(d).max(1.0)))
            .filter(|&(_, score)| score > 0.0)
            .collect();
        scored.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        scored.into_iter().map(|(o, _)| o).collect()
    }

    /// The energy building `builder` should build: the most energy per unit of cost.
    pub fn best_energy(&self, builder: UnitDefId) -> Option<UnitDefId> {
        self.best_by(builder, Role::EnergyProducer, |d| {
            energy_output(d) / cost(d).max(1.0)
        })
    }

    /// The cheapest factory `builder` can build that produces combat units (whether it can be
    /// placed on this map is for the builders' site search: see `builders::factory_candidates`).
    pub fn best_factory(&self, builder: UnitDefId) -> Option<UnitDefId> {
        self.factory_options(builder)
            .into_iter()
            .filter_map(|f| self.def(f).map(|d| (f, cost(d))))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(f, _)| f)
    }

    /// Every factory `builder` can build that makes combat units (all of them if none does).
    pub fn factory_options(&self, builder: UnitDefId) -> Vec<UnitDefId> {
        let factories = self.options_with_role(builder, Role::Factory);
        let producing: Vec<UnitDefId> = factories
            .iter()
            .copied()
            .filter(|&f| !self.options_with_role(f, Role::Combat).is_empty())
            .collect();
        if producing.is_empty() {
            factories
        } else {
            producing
        }
    }

    /// Whether every combat unit a factory makes flies.
    pub fn is_air_factory(&self, factory: UnitDefId) -> bool {
        let combat = self.options_with_role(factory, Role::Combat);
        !combat.is_empty()
            && combat
                .iter()
                .all(|&u| self.def(u).is_some_and(|d| d.can_fly))
    }

    /// The combat unit `factory` should build next: the best damage per unit of cost.
    pub fn best_combat(&self, factory: UnitDefId) -> Option<UnitDefId> {
        self.combat_mix(factory, false)
            .first()
            .map(|&(u, _)| u)
            .or_else(|| self.best_by(factory, Role::Combat, combat_score))
    }

    /// The combat units worth making in `factory`, best first, each with its share of the mix:
    /// every unit within half the best one's score of damage and health per cost, at most
    /// [`MIX_SIZE`], shares proportional to the score. Ground fighters are scored by their
    /// ground fire; with `anti_air`, the best anti-air unit joins with a quarter of the mix.
    pub fn combat_mix(&self, factory: UnitDefId, anti_air: bool) -> Vec<(UnitDefId, f32)> {
        let mut scored: Vec<(UnitDefId, f32)> = self
            .options_with_role(factory, Role::Combat)
            .into_iter()
            .filter_map(|o| self.def(o).map(|d| (o, combat_score(d))))
            .filter(|&(_, s)| s > 0.0)
            .collect();
        scored.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let best = scored.first().map_or(0.0, |&(_, s)| s);
        scored.retain(|&(_, s)| s >= best * MIX_SCORE_SHARE);
        scored.truncate(MIX_SIZE);
        let total: f32 = scored.iter().map(|&(_, s)| s).sum();
        let mut mix: Vec<(UnitDefId, f32)> =
            scored.into_iter().map(|(u, s)| (u, s / total)).collect();
        if anti_air {
            let aa = self
                .options_with_role(factory, Role::Combat)
                .into_iter()
                .filter_map(|o| self.def(o).map(|d| (o, d)))
                .filter(|(_, d)| d.is_anti_air())
                .max_by(|a, b| aa_score(a.1).total_cmp(&aa_score(b.1)).then(b.0.cmp(&a.0)))
                .map(|(o, _)| o);
            if let Some(aa) = aa {
                for m in &mut mix {
                    m.1 *= 1.0 - ANTI_AIR_SHARE;
                }
                match mix.iter_mut().find(|m| m.0 == aa) {
                    Some(m) => m.1 += ANTI_AIR_SHARE,
                    None => mix.push((aa, ANTI_AIR_SHARE)),
                }
            }
        }
        mix
    }

    /// The defence `builder` can build with the best damage, health and range per cost: a tower
    /// that shoots at ground units from a real range (no mines), or with `anti_air` the best
    /// anti-air tower.
    pub fn best_defence(&self, builder: UnitDefId) -> Option<UnitDefId> {
        self.defence_candidates(builder, false).first().copied()
    }

    /// The defences `builder` can build, best first (see [`Catalog::best_defence`]).
    pub fn defence_candidates(&self, builder: UnitDefId, anti_air: bool) -> Vec<UnitDefId> {
        let mut scored: Vec<(UnitDefId, f32)> = self
            .options_with_role(builder, Role::Defence)
            .into_iter()
            .filter_map(|o| self.def(o).map(|d| (o, d)))
            .filter(|(_, d)| d.max_range() >= MIN_TOWER_RANGE)
            .map(|(o, d)| {
                let dps = if anti_air {
                    aa_score(d)
                } else {
                    d.ground_dps()
                };
                let score = (dps * d.max_health.max(1.0)).sqrt() * d.max_range().max(1.0)
                    / cost(d).max(1.0);
                (o, score)
            })
            .filter(|&(_, s)| s > 0.0)
            .collect();
        scored.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        scored.into_iter().map(|(o, _)| o).collect()
    }

    /// Metal per second a factory of type `factory` draws while making its best combat unit.
    pub fn factory_metal_draw(&self, factory: UnitDefId) -> f32 {
        let Some(f) = self.def(factory) else {
            return 0.0;
        };
        self.best_combat(factory)
            .and_then(|u| self.def(u))
            .map_or(0.0, |u| {
                u.metal_cost * f.worker_time / u.build_time.max(1.0)
            })
    }

    /// Energy per second a factory of type `factory` draws while making its best combat unit.
    pub fn factory_energy_draw(&self, factory: UnitDefId) -> f32 {
        let Some(f) = self.def(factory) else {
            return 0.0;
        };
        self.best_combat(factory)
            .and_then(|u| self.def(u))
            .map_or(0.0, |u| {
                u.energy_cost * f.worker_time / u.build_time.max(1.0)
            })
    }

    /// The construction unit `factory` builds: of those that can build extractors or energy
    /// (a builder of mines or walls is no constructor), the most build power per cost, then the
    /// one with the most such options; the cheapest mobile builder if none can.
    pub fn best_constructor(&self, factory: UnitDefId) -> Option<UnitDefId> {
        let economic = |d: &UnitDef| {
            d.build_options
                .iter()
                .filter(|&&o| {
                    matches!(
                        self.role(o),
                        Role::MetalExtractor | Role::EnergyProducer | Role::Factory
                    )
                })
                .count()
        };
        self.options_with_role(factory, Role::MobileBuilder)
            .into_iter()
            .filter_map(|o| self.def(o).map(|d| (o, d)))
            .filter(|(_, d)| economic(d) > 0)
            .max_by(|a, b| {
                let power = |d: &UnitDef| d.worker_time / cost(d).max(1.0);
                power(a.1)
                    .total_cmp(&power(b.1))
                    .then(economic(a.1).cmp(&economic(b.1)))
                    .then(b.0.cmp(&a.0))
            })
            .map(|(o, _)| o)
            .or_else(|| self.best_by(factory, Role::MobileBuilder, |d| -cost(d)))
    }

    fn best_by(
        &self,
        builder: UnitDefId,
        role: Role,
        score: impl Fn(&UnitDef) -> f32,
    ) -> Option<UnitDefId> {
        self.options_with_role(builder, role)
            .into_iter()
            .filter_map(|o| self.def(o).map(|d| (o, score(d))))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(o, _)| o)
    }
}

/// Units within this share of the best one's score join a factory's mix...
const MIX_SCORE_SHARE: f32 = 0.5;
/// ...up to this many.
pub const MIX_SIZE: usize = 3;
/// The anti-air unit's share of the mix once enemy aircraft were seen.
pub const ANTI_AIR_SHARE: f32 = 0.25;
/// Armed buildings reaching less than this are mines, not towers.
const MIN_TOWER_RANGE: f32 = 150.0;

/// A combat unit's worth against ground targets: the geometric mean of its ground fire and health
/// per cost.
fn combat_score(d: &UnitDef) -> f32 {
    (d.ground_dps() * d.max_health.max(1.0)).sqrt() / cost(d).max(1.0)
}

/// Damage per second of the weapons that shoot at aircraft only.
fn aa_score(d: &UnitDef) -> f32 {
    d.weapons
        .iter()
        .filter(|w| w.air_only)
        .map(|w| w.dps())
        .sum()
}

/// The factories needed before each type (see [`Catalog::tech`]), by relaxing along build options
/// from every commander type.
fn tech_levels(
    defs: &BTreeMap<UnitDefId, UnitDef>,
    roles: &BTreeMap<UnitDefId, Role>,
) -> BTreeMap<UnitDefId, u8> {
    let mut level: BTreeMap<UnitDefId, u8> = defs
        .values()
        .filter(|d| d.is_commander)
        .map(|d| (d.id, 0))
        .collect();
    let mut changed = true;
    while changed {
        changed = false;
        let known: Vec<(UnitDefId, u8)> = level.iter().map(|(&k, &v)| (k, v)).collect();
        for (id, l) in known {
            let Some(d) = defs.get(&id) else { continue };
            let step = u8::from(roles.get(&id) == Some(&Role::Factory));
            let next = l.saturating_add(step).min(8);
            for &o in &d.build_options {
                if level.get(&o).map_or(true, |&have| next < have) {
                    level.insert(o, next);
                    changed = true;
                }
            }
        }
    }
    level
}

/// A type's cost in metal equivalents (energy counts a tenth, as the usual 1:10 exchange goes).
pub fn cost(def: &UnitDef) -> f32 {
    def.metal_cost + def.energy_cost / 10.0
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::game::WeaponDef;

    /// A small TA-like set of unit types, numbered as listed; used by the AI's unit tests.
    pub fn test_defs() -> Vec<UnitDef> {
        let weapon = |range: f32, damage: f32| WeaponDef {
            name: "gun".into(),
            range,
            damage,
            reload_time: 1.0,
            ..WeaponDef::default()
        };
        let base = |id: i32, name: &str| UnitDef {
            id: UnitDefId(id),
            name: name.into(),
            human_name: name.into(),
            max_health: 100.0,
            footprint: (2, 2),
            ..UnitDef::default()
        };
        vec![
            UnitDef {
                metal_cost: 2500.0,
                energy_cost: 25000.0,
                build_time: 75000.0,
                worker_time: 300.0,
                speed: 1.25,
                can_move: true,
                is_builder: true,
                is_commander: true,
                metal_make: 1.5,
                energy_make: 25.0,
                build_options: vec![UnitDefId(3), UnitDefId(4), UnitDefId(5), UnitDefId(7)],
                weapons: vec![weapon(300.0, 100.0)],
                max_health: 3000.0,
                ..base(1, "boss")
            },
            UnitDef {
                metal_cost: 110.0,
                energy_cost: 1600.0,
                build_time: 3450.0,
                worker_time: 80.0,
                speed: 1.2,
                can_move: true,
                is_builder: true,
                build_options: vec![UnitDefId(3), UnitDefId(4), UnitDefId(5), UnitDefId(7)],
                ..base(2, "worker")
            },
            UnitDef {
                metal_cost: 650.0,
                energy_cost: 1200.0,
                build_time: 6500.0,
                worker_time: 100.0,
                is_builder: true,
                build_options: vec![UnitDefId(2), UnitDefId(6)],
                footprint: (6, 6),
                ..base(3, "lab")
            },
            UnitDef {
                metal_cost: 50.0,
                energy_cost: 520.0,
                build_time: 1800.0,
                extracts_metal: 0.001,
                energy_upkeep: 3.0,
                ..base(4, "drill")
            },
            UnitDef {
                metal_cost: 150.0,
                build_time: 2800.0,
                energy_upkeep: -20.0,
                ..base(5, "sun")
            },
            UnitDef {
                metal_cost: 47.0,
                energy_cost: 900.0,
                build_time: 1420.0,
                speed: 2.8,
                can_move: true,
                weapons: vec![weapon(180.0, 12.0)],
                max_health: 300.0,
                ..base(6, "grunt")
            },
            UnitDef {
                metal_cost: 86.0,
                energy_cost: 680.0,
                build_time: 2660.0,
                weapons: vec![weapon(430.0, 40.0)],
                max_health: 560.0,
                ..base(7, "tower")
            },
        ]
    }

    /// Ids of [`ba_defs`], numbered as listed.
    pub mod ba {
        pub const COMMANDER: i32 = 1;
        pub const KBOT_LAB: i32 = 2;
        pub const VEHICLE_PLANT: i32 = 3;
        pub const SHIPYARD: i32 = 4;
        pub const AIR_PLANT: i32 = 5;
        pub const EXTRACTOR: i32 = 6;
        pub const SOLAR: i32 = 7;
        pub const WIND: i32 = 8;
        pub const TIDAL: i32 = 9;
        pub const GEO: i32 = 10;
        pub const TOWER: i32 = 11;
        pub const AA_TOWER: i32 = 12;
        pub const CON_KBOT: i32 = 13;
        pub const RAIDER: i32 = 14;
        pub const ASSAULT: i32 = 15;
        pub const AA_KBOT: i32 = 16;
        pub const MINELAYER: i32 = 17;
        pub const CON_VEHICLE: i32 = 18;
        pub const FAST_TANK: i32 = 19;
        pub const CON_SHIP: i32 = 20;
        pub const BOAT: i32 = 21;
        pub const AIR_CON: i32 = 22;
        pub const FIGHTER: i32 = 23;
        pub const ADV_KBOT_LAB: i32 = 24;
        pub const ADV_CON_KBOT: i32 = 25;
        pub const MINE: i32 = 26;
        pub const ADV_KBOT: i32 = 27;
        pub const MOHO: i32 = 28;
        pub const FUSION: i32 = 29;
    }

    /// A unit set shaped like Balanced Annihilation's (one faction, the figures of its defs
    /// rounded): a shipyard cheaper than the land factories but needing 30 elmos of water, wind
    /// and tidal generators whose output depends on the map, a geothermal plant, a minelayer
    /// cheaper than the construction vehicle, anti-air, a commander with a manual-fire weapon of
    /// 99,999 damage, and a tech-2 lab, constructor, extractor and fusion plant.
    pub fn ba_defs() -> Vec<UnitDef> {
        use ba::*;
        let gun = |range: f32, damage: f32, reload_time: f32| WeaponDef {
            name: "gun".into(),
            range,
            damage,
            reload_time,
            ..WeaponDef::default()
        };
        let aa = |range: f32, damage: f32| WeaponDef {
            air_only: true,
            ..gun(range, damage, 1.0)
        };
        let ids = |v: &[i32]| v.iter().map(|&i| UnitDefId(i)).collect::<Vec<_>>();
        let base = |id: i32, name: &str, metal: f32, energy: f32, build_time: f32| UnitDef {
            id: UnitDefId(id),
            name: name.into(),
            human_name: name.into(),
            metal_cost: metal,
            energy_cost: energy,
            build_time,
            max_health: 500.0,
            footprint: (4, 4),
            min_water_depth: -10e6,
            ..UnitDef::default()
        };
        let mobile = |d: UnitDef, speed: f32| UnitDef {
            speed,
            can_move: true,
            footprint: (2, 2),
            ..d
        };
        let builder = |d: UnitDef, worker: f32, options: &[i32]| UnitDef {
            is_builder: true,
            worker_time: worker,
            build_options: ids(options),
            ..d
        };
        let factory = |id, name, metal, options: &[i32]| UnitDef {
            footprint: (8, 8),
            ..builder(
                base(id, name, metal, metal * 2.0, metal * 10.0),
                100.0,
                options,
            )
        };
        let land_eco = [EXTRACTOR, SOLAR, WIND, TIDAL, GEO, TOWER, AA_TOWER];
        let mut con_kbot_options = vec![KBOT_LAB, VEHICLE_PLANT, ADV_KBOT_LAB];
        con_kbot_options.extend(land_eco);
        vec![
            UnitDef {
                is_commander: true,
                metal_make: 1.5,
                energy_make: 25.0,
                max_health: 3000.0,
                weapons: vec![
                    gun(300.0, 75.0, 1.0),
                    WeaponDef {
                        manual_fire: true,
                        ..gun(250.0, 99999.0, 1.0)
                    },
                ],
                ..builder(
                    mobile(base(COMMANDER, "com", 2500.0, 25000.0, 75000.0), 37.0),
                    300.0,
                    &[
                        KBOT_LAB,
                        VEHICLE_PLANT,
                        SHIPYARD,
                        AIR_PLANT,
                        EXTRACTOR,
                        SOLAR,
                        WIND,
                        TIDAL,
                        GEO,
                        TOWER,
                        AA_TOWER,
                    ],
                )
            },
            factory(
                KBOT_LAB,
                "klab",
                645.0,
                &[CON_KBOT, RAIDER, ASSAULT, AA_KBOT],
            ),
            factory(
                VEHICLE_PLANT,
                "vplant",
                793.0,
                &[MINELAYER, CON_VEHICLE, FAST_TANK],
            ),
            UnitDef {
                min_water_depth: 30.0,
                ..factory(SHIPYARD, "yard", 453.0, &[CON_SHIP, BOAT])
            },
            factory(AIR_PLANT, "aplant", 907.0, &[AIR_CON, FIGHTER]),
            UnitDef {
                extracts_metal: 0.001,
                energy_upkeep: 3.0,
                footprint: (3, 3),
                ..base(EXTRACTOR, "mex", 50.0, 520.0, 1800.0)
            },
            UnitDef {
                energy_upkeep: -20.0,
                ..base(SOLAR, "solar", 150.0, 0.0, 2800.0)
            },
            UnitDef {
                wind_generator: 25.0,
                ..base(WIND, "wind", 37.0, 175.0, 1600.0)
            },
            UnitDef {
                tidal_generator: 1.0,
                min_water_depth: 20.0,
                ..base(TIDAL, "tidal", 90.0, 700.0, 2100.0)
            },
            UnitDef {
                energy_make: 300.0,
                needs_geo: true,
                ..base(GEO, "geo", 560.0, 13000.0, 13000.0)
            },
            UnitDef {
                weapons: vec![gun(430.0, 75.0, 1.0)],
                ..base(TOWER, "llt", 85.0, 680.0, 2600.0)
            },
            UnitDef {
                weapons: vec![aa(800.0, 120.0)],
                ..base(AA_TOWER, "aatower", 75.0, 900.0, 2200.0)
            },
            builder(
                mobile(base(CON_KBOT, "ck", 120.0, 1600.0, 3500.0), 40.0),
                90.0,
                &con_kbot_options,
            ),
            UnitDef {
                weapons: vec![gun(180.0, 12.0, 0.2)],
                max_health: 300.0,
                ..mobile(base(RAIDER, "raider", 47.0, 900.0, 1400.0), 80.0)
            },
            UnitDef {
                weapons: vec![gun(300.0, 80.0, 1.2)],
                max_health: 900.0,
                ..mobile(base(ASSAULT, "assault", 130.0, 1300.0, 2600.0), 45.0)
            },
            UnitDef {
                weapons: vec![aa(700.0, 100.0)],
                ..mobile(base(AA_KBOT, "aakbot", 100.0, 1100.0, 2100.0), 50.0)
            },
            builder(
                mobile(base(MINELAYER, "minelayer", 60.0, 800.0, 2500.0), 60.0),
                50.0,
                &[MINE],
            ),
            builder(
                mobile(base(CON_VEHICLE, "cv", 145.0, 1800.0, 4000.0), 50.0),
                100.0,
                &[
                    VEHICLE_PLANT,
                    KBOT_LAB,
                    EXTRACTOR,
                    SOLAR,
                    WIND,
                    TIDAL,
                    GEO,
                    TOWER,
                ],
            ),
            UnitDef {
                weapons: vec![gun(200.0, 15.0, 0.3)],
                max_health: 600.0,
                ..mobile(base(FAST_TANK, "tank", 100.0, 1000.0, 1800.0), 110.0)
            },
            UnitDef {
                min_water_depth: 15.0,
                ..builder(
                    mobile(base(CON_SHIP, "cs", 250.0, 2000.0, 5000.0), 60.0),
                    120.0,
                    &[SHIPYARD, TIDAL, EXTRACTOR],
                )
            },
            UnitDef {
                min_water_depth: 15.0,
                weapons: vec![gun(400.0, 100.0, 1.0)],
                max_health: 1500.0,
                ..mobile(base(BOAT, "boat", 300.0, 2500.0, 4000.0), 60.0)
            },
            UnitDef {
                can_fly: true,
                ..builder(
                    mobile(base(AIR_CON, "ca", 110.0, 3000.0, 6000.0), 150.0),
                    60.0,
                    &[AIR_PLANT, EXTRACTOR, SOLAR, WIND],
                )
            },
            UnitDef {
                can_fly: true,
                weapons: vec![aa(500.0, 60.0)],
                ..mobile(base(FIGHTER, "fighter", 90.0, 2500.0, 3500.0), 300.0)
            },
            factory(ADV_KBOT_LAB, "alab", 2900.0, &[ADV_CON_KBOT, ADV_KBOT]),
            builder(
                mobile(base(ADV_CON_KBOT, "ack", 450.0, 6000.0, 10000.0), 35.0),
                200.0,
                &[ADV_KBOT_LAB, MOHO, FUSION, KBOT_LAB],
            ),
            UnitDef {
                weapons: vec![gun(64.0, 800.0, 1.0)],
                footprint: (1, 1),
                ..base(MINE, "mine", 10.0, 100.0, 300.0)
            },
            UnitDef {
                weapons: vec![gun(500.0, 300.0, 1.5)],
                max_health: 3000.0,
                ..mobile(base(ADV_KBOT, "advkbot", 600.0, 9000.0, 15000.0), 40.0)
            },
            UnitDef {
                extracts_metal: 0.004,
                energy_upkeep: 20.0,
                footprint: (3, 3),
                ..base(MOHO, "moho", 600.0, 7000.0, 14000.0)
            },
            UnitDef {
                energy_make: 1000.0,
                ..base(FUSION, "fusion", 3500.0, 17000.0, 60000.0)
            },
        ]
    }

    #[test]
    fn ba_like_roles_tech_and_constructors() {
        use ba::*;
        let c = Catalog::new(ba_defs());
        let role = |i| c.role(UnitDefId(i));
        assert_eq!(role(WIND), Role::EnergyProducer, "wind makes energy");
        assert_eq!(role(TIDAL), Role::EnergyProducer, "so does the tide");
        assert_eq!(role(MINE), Role::Defence);
        assert_eq!(role(MINELAYER), Role::MobileBuilder);
        assert_eq!(role(SHIPYARD), Role::Factory);
        // The construction vehicle, not the cheaper minelayer.
        assert_eq!(
            c.best_constructor(UnitDefId(VEHICLE_PLANT)),
            Some(UnitDefId(CON_VEHICLE))
        );
        assert_eq!(
            c.best_constructor(UnitDefId(KBOT_LAB)),
            Some(UnitDefId(CON_KBOT))
        );
        // Tech levels from the build tree.
        let tech = |i| c.tech(UnitDefId(i));
        assert_eq!(
            [
                tech(KBOT_LAB),
                tech(RAIDER),
                tech(ADV_KBOT_LAB),
                tech(ADV_CON_KBOT),
                tech(MOHO)
            ],
            [0, 1, 1, 2, 2]
        );
        assert!(c.is_advanced(UnitDefId(FUSION)) && !c.is_advanced(UnitDefId(SOLAR)));
        // An advanced constructor builds the advanced extractor; a basic one the basic.
        assert_eq!(
            c.best_extractor(UnitDefId(ADV_CON_KBOT)),
            Some(UnitDefId(MOHO))
        );
        assert_eq!(
            c.best_extractor(UnitDefId(CON_KBOT)),
            Some(UnitDefId(EXTRACTOR))
        );
        // Mines are no towers; the anti-air tower is for aircraft only.
        assert_eq!(c.best_defence(UnitDefId(COMMANDER)), Some(UnitDefId(TOWER)));
        assert_eq!(
            c.defence_candidates(UnitDefId(COMMANDER), true),
            vec![UnitDefId(AA_TOWER)]
        );
        assert!(c.is_air_factory(UnitDefId(AIR_PLANT)));
        assert!(!c.is_air_factory(UnitDefId(KBOT_LAB)));
    }

    #[test]
    fn the_manual_fire_weapon_does_not_count_and_absurd_damage_is_capped() {
        let c = Catalog::new(ba_defs());
        let com = c.def(UnitDefId(ba::COMMANDER)).unwrap();
        assert_eq!(com.dps(), 75.0, "the laser only");
        let one_shot = WeaponDef {
            damage: 99999.0,
            reload_time: 1.0,
            ..WeaponDef::default()
        };
        assert_eq!(one_shot.dps(), crate::game::MAX_WEAPON_DPS);
    }

    #[test]
    fn energy_is_chosen_by_what_the_map_gives() {
        use ba::*;
        let c = Catalog::new(ba_defs());
        let com = UnitDefId(COMMANDER);
        let windy = MapInfo {
            min_wind: 5.0,
            max_wind: 25.0,
            ..MapInfo::default()
        };
        let calm = MapInfo {
            max_wind: 3.0,
            ..MapInfo::default()
        };
        // No water by the base, no vents: wind on a windy map, solar on a calm one.
        assert_eq!(
            c.energy_candidates(com, &windy, -50.0),
            vec![UnitDefId(WIND), UnitDefId(SOLAR)]
        );
        assert_eq!(
            c.energy_candidates(com, &calm, -50.0),
            vec![UnitDefId(SOLAR), UnitDefId(WIND)]
        );
        // Vents and water bring the geothermal and tidal plants in.
        let rich = MapInfo {
            tidal_strength: 20.0,
            geo_vents: vec![crate::game::Pos::new(100.0, 0.0, 100.0)],
            ..calm
        };
        let options = c.energy_candidates(com, &rich, 40.0);
        assert!(options.contains(&UnitDefId(TIDAL)), "{options:?}");
        assert!(options.contains(&UnitDefId(GEO)), "{options:?}");
        assert_eq!(options[0], UnitDefId(GEO), "300 energy for 1860: the best");
        assert!(
            options.iter().position(|&o| o == UnitDefId(TIDAL))
                < options.iter().position(|&o| o == UnitDefId(WIND)),
            "a calm map's wind is worth less than the tide: {options:?}"
        );
    }

    #[test]
    fn a_factory_makes_a_mix_and_anti_air_once_aircraft_are_seen() {
        use ba::*;
        let c = Catalog::new(ba_defs());
        let lab = UnitDefId(KBOT_LAB);
        let mix = c.combat_mix(lab, false);
        let units: Vec<UnitDefId> = mix.iter().map(|m| m.0).collect();
        assert_eq!(
            units,
            vec![UnitDefId(RAIDER), UnitDefId(ASSAULT)],
            "{mix:?}"
        );
        let total: f32 = mix.iter().map(|m| m.1).sum();
        assert!((total - 1.0).abs() < 1e-4, "{mix:?}");
        let with_aa = c.combat_mix(lab, true);
        let aa = with_aa.iter().find(|m| m.0 == UnitDefId(AA_KBOT)).unwrap();
        assert!((aa.1 - ANTI_AIR_SHARE).abs() < 1e-4, "{with_aa:?}");
    }

    #[test]
    fn roles_come_from_properties() {
        let c = Catalog::new(test_defs());
        let roles: Vec<Role> = (1..=7).map(|i| c.role(UnitDefId(i))).collect();
        assert_eq!(
            roles,
            vec![
                Role::Commander,
                Role::MobileBuilder,
                Role::Factory,
                Role::MetalExtractor,
                Role::EnergyProducer,
                Role::Combat,
                Role::Defence
            ]
        );
    }

    #[test]
    fn picks_buildings_for_a_builder() {
        let c = Catalog::new(test_defs());
        assert_eq!(c.best_extractor(UnitDefId(1)), Some(UnitDefId(4)));
        assert_eq!(c.best_energy(UnitDefId(2)), Some(UnitDefId(5)));
        assert_eq!(c.best_factory(UnitDefId(1)), Some(UnitDefId(3)));
        assert_eq!(c.best_combat(UnitDefId(3)), Some(UnitDefId(6)));
        assert_eq!(c.best_constructor(UnitDefId(3)), Some(UnitDefId(2)));
        assert_eq!(c.best_factory(UnitDefId(6)), None);
    }

    #[test]
    fn names_do_not_matter() {
        let mut defs = test_defs();
        for d in &mut defs {
            d.name = "x".into();
            d.human_name = "x".into();
        }
        let c = Catalog::new(defs);
        assert_eq!(c.role(UnitDefId(4)), Role::MetalExtractor);
    }
}

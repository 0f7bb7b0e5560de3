//! Unit classification from unit-def properties alone (no unit names), so the AI plays any TA-like
//! game whose defs carry the usual flags: the project's test game, Balanced Annihilation and its kin.

use crate::game::{UnitDef, UnitDefId};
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
    } else if energy_output(def) > 0.0 && !armed && !mobile && def.metal_make <= 0.0 {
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
}

impl Catalog {
    pub fn new(defs: Vec<UnitDef>) -> Self {
        let roles = defs.iter().map(|d| (d.id, classify(d))).collect();
        let defs = defs.into_iter().map(|d| (d.id, d)).collect();
        Catalog { defs, roles }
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

    /// The metal extractor `builder` should build: the deepest extraction, then the cheapest.
    pub fn best_extractor(&self, builder: UnitDefId) -> Option<UnitDefId> {
        self.best_by(builder, Role::MetalExtractor, |d| {
            d.extracts_metal / cost(d).max(1.0)
        })
    }

    /// The energy building `builder` should build: the most energy per unit of cost.
    pub fn best_energy(&self, builder: UnitDefId) -> Option<UnitDefId> {
        self.best_by(builder, Role::EnergyProducer, |d| {
            energy_output(d) / cost(d).max(1.0)
        })
    }

    /// The factory `builder` should build: the cheapest one that produces combat units.
    pub fn best_factory(&self, builder: UnitDefId) -> Option<UnitDefId> {
        let factories = self.options_with_role(builder, Role::Factory);
        let producing: Vec<UnitDefId> = factories
            .iter()
            .copied()
            .filter(|&f| !self.options_with_role(f, Role::Combat).is_empty())
            .collect();
        let pool = if producing.is_empty() {
            factories
        } else {
            producing
        };
        pool.into_iter()
            .filter_map(|f| self.def(f).map(|d| (f, cost(d))))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(f, _)| f)
    }

    /// The combat unit `factory` should build next: the best damage per unit of cost.
    pub fn best_combat(&self, factory: UnitDefId) -> Option<UnitDefId> {
        self.best_by(factory, Role::Combat, |d| {
            (d.dps() * d.max_health.max(1.0)).sqrt() / cost(d).max(1.0)
        })
    }

    /// The defence `builder` can build with the best damage, health and range per cost.
    pub fn best_defence(&self, builder: UnitDefId) -> Option<UnitDefId> {
        self.best_by(builder, Role::Defence, |d| {
            (d.dps() * d.max_health.max(1.0)).sqrt() * d.max_range().max(1.0) / cost(d).max(1.0)
        })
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

    /// The construction unit `factory` builds, the cheapest if several.
    pub fn best_constructor(&self, factory: UnitDefId) -> Option<UnitDefId> {
        self.best_by(factory, Role::MobileBuilder, |d| -cost(d))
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

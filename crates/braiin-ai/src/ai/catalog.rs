//! Unit classification from unit-def properties alone (no unit names), so the AI plays any TA-like
//! game whose defs carry the usual flags: the project's test game, Balanced Annihilation and its kin.

use crate::game::{MapInfo, Pos, UnitDef, UnitDefId};
use std::collections::BTreeMap;

/// Elmos per map square: footprints are counted in them.
const SQUARE_SIZE: f32 = 8.0;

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
    /// An energy converter (metal maker) the game's rules run.
    Converter,
    /// Storage, walls, radar, transports and anything else the AI does not build on purpose.
    Other,
}

/// Whether a type can be built where the water is `depth` deep (land types anywhere).
fn fits_water_depth(def: &UnitDef, depth: f32) -> bool {
    def.min_water_depth <= 0.0 || depth >= def.min_water_depth
}

/// Scored options, the best first (ties: the lower id first).
fn sort_best_first(scored: &mut [(UnitDefId, f32)]) {
    scored.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
}

/// The ids of scored options, the best first.
fn best_first(mut scored: Vec<(UnitDefId, f32)>) -> Vec<UnitDefId> {
    sort_best_first(&mut scored);
    scored.into_iter().map(|(o, _)| o).collect()
}

/// Energy a type produces per second without conditions: its `energy_make` less its upkeep. TA-like
/// games often declare solar collectors as units that "use" negative energy; BA's advanced radar
/// makes 18 and uses 18, and makes nothing.
pub fn energy_output(def: &UnitDef) -> f32 {
    (def.energy_make - def.energy_upkeep).max(0.0)
}

/// Energy a type is expected to produce on `map`: its unconditional output, plus the wind it can
/// count on (capped by what the generator takes) and the tide times its factor. The wind blows
/// anywhere between the map's minimum and maximum; what counts is a quarter of the range below
/// the mean (the calm spells are when the energy is missed). The engine's wind does average the
/// middle of the range, but counting the mean made CORE on BA's lakes map (wind 5–15) build wind
/// generators instead of solar collectors and end the first 10 minutes with less metal: the
/// solars make more energy per second of a builder's time, and it fed more converters
/// (`docs/results.md`, "CORE on the lakes map, and wind at its mean").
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
    // An interceptor (anti-nuke) shoots missiles only: it defends nothing else and fights nothing.
    let armed = def.weapons.iter().any(|w| !w.interceptor);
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
    } else if def.converted_metal() > 0.0 && !armed && !mobile {
        Role::Converter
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
    /// Half the largest extractor footprint (x, z, elmos): the room a metal spot keeps free.
    extractor_half: (f32, f32),
}

/// Half a type's footprint (x, z), in elmos.
fn half_footprint(d: &UnitDef) -> (f32, f32) {
    (
        d.footprint.0 as f32 * SQUARE_SIZE / 2.0,
        d.footprint.1 as f32 * SQUARE_SIZE / 2.0,
    )
}

/// Types that need this many factories before them (counted from the commander) are tech 2.
pub const ADVANCED: u8 = 2;

impl Catalog {
    pub fn new(defs: Vec<UnitDef>) -> Self {
        let roles: BTreeMap<UnitDefId, Role> = defs.iter().map(|d| (d.id, classify(d))).collect();
        let defs: BTreeMap<UnitDefId, UnitDef> = defs.into_iter().map(|d| (d.id, d)).collect();
        let tech = tech_levels(&defs, &roles);
        let extractor_half = defs
            .values()
            .filter(|d| roles.get(&d.id) == Some(&Role::MetalExtractor))
            .map(half_footprint)
            .fold((0.0f32, 0.0f32), |(a, b), (x, z)| (a.max(x), b.max(z)));
        Catalog {
            defs,
            roles,
            tech,
            extractor_half,
        }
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

    /// Whether a factory opens tech 2: construction units it makes build types that need an
    /// advanced builder (BA's advanced labs, whose constructors build moho extractors and fusion
    /// plants; not its hovercraft platform, which needs a constructor but whose constructors build
    /// what the first ones do).
    pub fn opens_tech_two(&self, factory: UnitDefId) -> bool {
        self.tech(factory) > 0
            && self.def(factory).is_some_and(|f| {
                f.build_options.iter().any(|&unit| {
                    self.is_mobile_builder(unit)
                        && self
                            .def(unit)
                            .is_some_and(|u| self.builds_advanced_economy(u))
                })
            })
    }

    /// Whether a type is a mobile builder of the tech-2 economy (BA's advanced constructors).
    pub fn is_advanced_constructor(&self, id: UnitDefId) -> bool {
        self.is_mobile_builder(id)
            && self
                .def(id)
                .is_some_and(|d| self.builds_advanced_economy(d))
    }

    /// Whether a builder builds an extractor, converter or factory of tech 2. An advanced lab's
    /// fast assistant and combat engineer build other tech-2 types, and energy producers are no
    /// sign: BA's advanced radar makes energy too.
    fn builds_advanced_economy(&self, builder: &UnitDef) -> bool {
        builder.build_options.iter().any(|&o| {
            self.is_advanced(o)
                && matches!(
                    self.role(o),
                    Role::MetalExtractor | Role::Converter | Role::Factory
                )
        })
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

    /// Whether a building of type `def` at `site` would cover one of `spots`, leaving no room for
    /// the game's largest extractor there. The engine's site search does not keep metal spots
    /// free; the AI does, for every building but an extractor.
    pub fn covers_metal_spot(&self, def: UnitDefId, site: Pos, spots: &[Pos]) -> bool {
        if self.role(def) == Role::MetalExtractor {
            return false;
        }
        let Some((hx, hz)) = self.def(def).map(half_footprint) else {
            return false;
        };
        let (ex, ez) = self.extractor_half;
        spots
            .iter()
            .any(|s| (s.x - site.x).abs() < hx + ex && (s.z - site.z).abs() < hz + ez)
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

    /// The options of `role` that `builder` can build, with their types.
    fn defs_with_role(
        &self,
        builder: UnitDefId,
        role: Role,
    ) -> impl Iterator<Item = (UnitDefId, &UnitDef)> + '_ {
        self.options_with_role(builder, role)
            .into_iter()
            .filter_map(|o| self.def(o).map(|d| (o, d)))
    }

    /// The metal extractor `builder` should build: the deepest extraction, then the cheapest (an
    /// advanced constructor builds the advanced extractor).
    pub fn best_extractor(&self, builder: UnitDefId) -> Option<UnitDefId> {
        self.defs_with_role(builder, Role::MetalExtractor)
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
        let scored: Vec<(UnitDefId, f32)> = self
            .defs_with_role(builder, Role::EnergyProducer)
            .filter(|(_, d)| !d.needs_geo || !map.geo_vents.is_empty())
            .filter(|(_, d)| fits_water_depth(d, water_depth_near_base))
            .map(|(o, d)| (o, expected_energy(d, map) / cost(d).max(1.0)))
            .filter(|&(_, score)| score > 0.0)
            .collect();
        best_first(scored)
    }

    /// The energy converters `builder` can build where the water near the base is this deep, the
    /// most metal per unit of cost first.
    pub fn converter_candidates(
        &self,
        builder: UnitDefId,
        water_depth_near_base: f32,
    ) -> Vec<UnitDefId> {
        let scored: Vec<(UnitDefId, f32)> = self
            .defs_with_role(builder, Role::Converter)
            .filter(|(_, d)| fits_water_depth(d, water_depth_near_base))
            .map(|(o, d)| (o, d.converted_metal() / cost(d).max(1.0)))
            .collect();
        best_first(scored)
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
        sort_best_first(&mut scored);
        let best = scored.first().map_or(0.0, |&(_, s)| s);
        scored.retain(|&(_, s)| s >= best * MIX_SCORE_SHARE);
        scored.truncate(MIX_SIZE);
        let total: f32 = scored.iter().map(|&(_, s)| s).sum();
        let mut mix: Vec<(UnitDefId, f32)> =
            scored.into_iter().map(|(u, s)| (u, s / total)).collect();
        if anti_air {
            let aa = self
                .defs_with_role(factory, Role::Combat)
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
        let scored: Vec<(UnitDefId, f32)> = self
            .defs_with_role(builder, Role::Defence)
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
        best_first(scored)
    }

    /// Metal per second a factory of type `factory` draws while making its best combat unit.
    pub fn factory_metal_draw(&self, factory: UnitDefId) -> f32 {
        self.factory_draw(factory, |u| u.metal_cost)
    }

    /// Energy per second a factory of type `factory` draws while making its best combat unit.
    pub fn factory_energy_draw(&self, factory: UnitDefId) -> f32 {
        self.factory_draw(factory, |u| u.energy_cost)
    }

    /// One resource's draw per second (`cost` of the unit made) of a factory of type `factory`
    /// making its best combat unit.
    fn factory_draw(&self, factory: UnitDefId, cost: impl Fn(&UnitDef) -> f32) -> f32 {
        let Some(f) = self.def(factory) else {
            return 0.0;
        };
        self.best_combat(factory)
            .and_then(|u| self.def(u))
            .map_or(0.0, |u| cost(u) * f.worker_time / u.build_time.max(1.0))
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
        // One that builds the tech-2 economy first: an advanced lab's fast assistant has the
        // build power per cost, its advanced constructor the moho extractors and fusion plants.
        let opens = |d: &UnitDef| self.builds_advanced_economy(d);
        self.defs_with_role(factory, Role::MobileBuilder)
            .filter(|(_, d)| economic(d) > 0)
            .max_by(|a, b| {
                let power = |d: &UnitDef| d.worker_time / cost(d).max(1.0);
                opens(a.1)
                    .cmp(&opens(b.1))
                    .then(power(a.1).total_cmp(&power(b.1)))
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
/// How much fight a combat unit brings per cost: the square root of damage per second times
/// health (Lanchester's square law: an army's strength grows with its numbers squared, so per
/// cost it is this over the cost), times the square root of its range, since a unit that outranges
/// its enemy fires before it is hit. Without the range, the tiniest scouts scored best in BA.
fn combat_score(d: &UnitDef) -> f32 {
    (d.ground_dps() * d.max_health.max(1.0)).sqrt() * d.max_range().max(1.0).sqrt()
        / cost(d).max(1.0)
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
pub(crate) mod tests;

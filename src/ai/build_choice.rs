//! What the builders consider building, in order of preference, before the host's site search has
//! the final word: every candidate is one this map allows (water depth from the type and the map
//! around the base, geothermal vents, wind and tide), and a type whose site search failed is
//! masked for a while so the next best is tried and the failing one does not block the plan.

use super::catalog::{cost, Role};
use super::world::World;
use crate::game::{Pos, ResourceState, UnitDefId};
use std::collections::BTreeMap;

/// A type whose site search failed is not tried again for this many frames.
pub const MASK_FRAMES: i32 = 30 * 90;
/// A candidate costing more metal than what we hold plus this many seconds of income is skipped
/// while a cheaper one is possible.
pub const AFFORD_SECONDS: f32 = 60.0;
/// Metal income (per second) from which tech-2 factories are considered.
pub const ADVANCED_METAL_INCOME: f32 = 12.0;
/// Energy income (per second) needed with it.
pub const ADVANCED_ENERGY_INCOME: f32 = 200.0;
/// Factories of tech 1 we have before a tech-2 factory is considered.
pub const FACTORIES_BEFORE_ADVANCED: usize = 2;
/// A map with more than this share of water is a sea map: ships may be the first factory.
pub const SEA_MAP_WATER_SHARE: f32 = 0.5;

/// Types masked after a failed site search, and until which frame.
#[derive(Clone, Debug, Default)]
pub struct Masks {
    until: BTreeMap<UnitDefId, i32>,
}

impl Masks {
    pub fn mask(&mut self, def: UnitDefId, frame: i32) {
        self.until.insert(def, frame + MASK_FRAMES);
    }

    /// The frame until which `def` is masked, if it is.
    pub fn masked(&self, def: UnitDefId, frame: i32) -> Option<i32> {
        self.until.get(&def).copied().filter(|&u| u > frame)
    }

    pub fn expire(&mut self, frame: i32) {
        self.until.retain(|_, &mut u| u > frame);
    }
}

/// Whether a type's metal cost is within reach soon.
pub fn affordable(world: &World, def: UnitDefId, metal: &ResourceState) -> bool {
    world
        .catalog
        .def(def)
        .is_none_or(|d| d.metal_cost <= metal.current + metal.income.max(0.0) * AFFORD_SECONDS)
}

/// Keep the affordable candidates in their order; if none is, the cheapest one only.
fn within_reach(
    world: &World,
    candidates: Vec<UnitDefId>,
    metal: &ResourceState,
) -> Vec<UnitDefId> {
    let reachable: Vec<UnitDefId> = candidates
        .iter()
        .copied()
        .filter(|&c| affordable(world, c, metal))
        .collect();
    if !reachable.is_empty() {
        return reachable;
    }
    candidates
        .into_iter()
        .filter_map(|c| world.catalog.def(c).map(|d| (c, cost(d))))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(c, _)| c)
        .into_iter()
        .collect()
}

/// Whether the water near the base suits a type that needs water (unknown terrain: let the site
/// search decide).
fn water_fits(world: &World, def: UnitDefId) -> bool {
    world.catalog.def(def).is_none_or(|d| {
        d.min_water_depth <= 0.0 || world.terrain.has_water_near_base(d.min_water_depth)
    })
}

/// The energy buildings `builder` should consider, best first: expected output on this map per
/// cost, within reach.
pub fn energy_candidates(
    world: &World,
    builder: UnitDefId,
    metal: &ResourceState,
) -> Vec<UnitDefId> {
    let depth = if world.terrain.known {
        world.terrain.deepest_near_base
    } else {
        f32::INFINITY
    };
    let candidates = world.catalog.energy_candidates(builder, &world.map, depth);
    within_reach(world, candidates, metal)
}

/// Our factories (finished or not) per type.
pub fn factories_owned(world: &World) -> BTreeMap<UnitDefId, usize> {
    let mut owned = BTreeMap::new();
    for u in world.own.values() {
        if world.catalog.role(u.def) == Role::Factory {
            *owned.entry(u.def).or_insert(0) += 1;
        }
    }
    owned
}

/// Whether the economy carries a tech-2 factory now.
pub fn advanced_time(world: &World, metal: &ResourceState, energy: &ResourceState) -> bool {
    let basic = factories_owned(world)
        .iter()
        .filter(|(&f, _)| world.catalog.tech(f) == 0)
        .map(|(_, &n)| n)
        .sum::<usize>();
    basic >= FACTORIES_BEFORE_ADVANCED
        && metal.income >= ADVANCED_METAL_INCOME
        && energy.income >= ADVANCED_ENERGY_INCOME
}

/// The factories `builder` should consider, best first. A mix that fits the map: a type we do not
/// have yet before a second of one we have; land factories first, ships once there is water by the
/// base (first on a sea map), aircraft once two factories stand; tech-2 factories (those a
/// commander cannot build directly) only once the economy carries them, and then first; the
/// cheaper first among equals.
pub fn factory_candidates(
    world: &World,
    builder: UnitDefId,
    metal: &ResourceState,
    energy: &ResourceState,
) -> Vec<UnitDefId> {
    let catalog = &world.catalog;
    let owned = factories_owned(world);
    let total: usize = owned.values().sum();
    let advanced = advanced_time(world, metal, energy);
    let have_advanced = owned.keys().any(|&f| catalog.tech(f) > 0);
    let mut keyed: Vec<((u8, usize, u8), f32, UnitDefId)> = catalog
        .factory_options(builder)
        .into_iter()
        .filter(|&f| water_fits(world, f))
        .filter(|&f| catalog.tech(f) == 0 || advanced)
        .filter_map(|f| catalog.def(f).map(|d| (f, d)))
        .map(|(f, d)| {
            let tier = if catalog.tech(f) > 0 && !have_advanced {
                0
            } else {
                1
            };
            let kind = if catalog.is_air_factory(f) {
                if total >= 2 {
                    1
                } else {
                    3
                }
            } else if d.min_water_depth > 0.0 && total == 0 {
                if world.terrain.water_share > SEA_MAP_WATER_SHARE {
                    0
                } else {
                    2
                }
            } else {
                0
            };
            (
                (tier, owned.get(&f).copied().unwrap_or(0), kind),
                cost(d),
                f,
            )
        })
        .collect();
    keyed.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
    let candidates = keyed.into_iter().map(|(_, _, f)| f).collect();
    // The first factory is always worth saving up for.
    if total == 0 {
        candidates
    } else {
        within_reach(world, candidates, metal)
    }
}

/// Where to look for a site for `def`: for a type that needs water, the nearest sampled water deep
/// enough; else `default`.
pub fn search_centre(world: &World, def: UnitDefId, default: Pos) -> Pos {
    let Some(d) = world.catalog.def(def) else {
        return default;
    };
    if d.min_water_depth <= 0.0 {
        return default;
    }
    let base = world.base();
    world
        .terrain
        .water_near_base
        .iter()
        .filter(|(_, depth)| *depth >= d.min_water_depth)
        .map(|&(p, _)| p)
        .min_by(|a, b| a.distance_2d(base).total_cmp(&b.distance_2d(base)))
        .unwrap_or(default)
}

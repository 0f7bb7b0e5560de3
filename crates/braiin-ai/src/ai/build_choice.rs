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
/// Metal income (per second) from which tech-2 factories are considered. In BA against KAIK,
/// a tech-2 lab started from 12 metal/s (minutes 8–10) cost the army its fights: 14 / 8 / 1 and
/// 11 / 9 / 4 of the first 24 games where the tech-1 play won 24 / 7 / 1 of 32.
pub const ADVANCED_METAL_INCOME: f32 = 25.0;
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
    world.catalog.def(def).map_or(true, |d| {
        d.metal_cost <= metal.current + metal.income.max(0.0) * AFFORD_SECONDS
    })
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
    world.catalog.def(def).map_or(true, |d| {
        d.min_water_depth <= 0.0 || world.terrain.has_water_near_base(d.min_water_depth)
    })
}

/// Whether a factory's units can get at the enemy: one built in water makes ships, which fight
/// only where the water by the base reaches the enemy's (a sea, not a lake), unless its units
/// hover or fly. Unknown terrain rules nothing out.
fn reaches_enemy(world: &World, factory: UnitDefId) -> bool {
    let catalog = &world.catalog;
    let in_water = catalog
        .def(factory)
        .is_some_and(|d| d.min_water_depth > 0.0);
    !in_water
        || !world.terrain.known
        || world.terrain.sea_to_enemy
        || catalog
            .options_with_role(factory, Role::Combat)
            .into_iter()
            .filter_map(|u| catalog.def(u))
            .any(|d| d.can_hover || d.can_fly)
}

/// The energy buildings `builder` should consider, best first: expected output on this map per
/// cost, within reach.
pub fn energy_candidates(
    world: &World,
    builder: UnitDefId,
    metal: &ResourceState,
) -> Vec<UnitDefId> {
    let depth = world.terrain.usable_depth_near_base();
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

/// Whether the first tech-2 factory is due: the economy carries one and none stands or is being
/// built. It is then worth saving up for, as the first factory is: built as the metal comes, it
/// would never be within reach of a store that the factories keep spending.
pub fn advanced_due(world: &World, metal: &ResourceState, energy: &ResourceState) -> bool {
    advanced_time(world, metal, energy)
        && !factories_owned(world)
            .keys()
            .any(|&f| world.catalog.opens_tech_two(f))
}

/// Whether `builder` can build a tech-2 factory.
pub fn builds_advanced_factory(world: &World, builder: UnitDefId) -> bool {
    world
        .catalog
        .factory_options(builder)
        .into_iter()
        .any(|f| world.catalog.opens_tech_two(f))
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
    let have_advanced = owned.keys().any(|&f| catalog.opens_tech_two(f));
    let mut keyed: Vec<((u8, usize, u8), f32, UnitDefId)> = catalog
        .factory_options(builder)
        .into_iter()
        .filter(|&f| water_fits(world, f) && reaches_enemy(world, f))
        .filter(|&f| catalog.tech(f) == 0 || advanced)
        .filter_map(|f| catalog.def(f).map(|d| (f, d)))
        .map(|(f, d)| {
            let tier = if catalog.opens_tech_two(f) && !have_advanced {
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
    // The first factory is always worth saving up for, and so is the first tech-2 one.
    if total == 0 {
        candidates
    } else if !have_advanced && advanced {
        let (tech_two, tech_one): (Vec<_>, Vec<_>) = candidates
            .into_iter()
            .partition(|&f| catalog.opens_tech_two(f));
        tech_two
            .into_iter()
            .chain(within_reach(world, tech_one, metal))
            .collect()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ai::catalog::tests::{ba, ba_defs};
    use crate::ai::fake::FakeGame;
    use crate::ai::Ai;
    use crate::game::{Event, Order, UnitId};

    /// A BA-like game without exploration, the commander at (500, 500), on a map with the given
    /// heights; metal and energy stores full, no metal spots (so the first choice is a factory).
    fn ba_game(heights: fn(Pos) -> f32) -> (FakeGame, UnitId) {
        let mut game = FakeGame::new(ba_defs());
        game.options.insert("epsilon".into(), "0".into());
        game.heights = Some(heights);
        game.map.metal_spots.clear();
        let cmd = game.spawn(ba::COMMANDER, Pos::new(500.0, 0.0, 500.0), 0);
        (game, cmd)
    }

    fn start(game: &mut FakeGame) -> Ai {
        let mut ai = Ai::new();
        ai.handle_event(game, &Event::Init { team: 0 });
        ai
    }

    /// The AI started and run through the first 20 frames, where it gives its first orders.
    fn first_frames(game: &mut FakeGame) -> Ai {
        let mut ai = start(game);
        game.run_to(&mut ai, 20);
        ai
    }

    /// The build orders given to `unit`.
    fn orders_of(game: &FakeGame, unit: UnitId) -> Vec<(UnitId, UnitDefId, Pos)> {
        game.build_orders()
            .into_iter()
            .filter(|o| o.0 == unit)
            .collect()
    }

    fn first_build(game: &FakeGame) -> (UnitDefId, Pos) {
        let (_, def, pos) = game.build_orders()[0];
        (def, pos)
    }

    fn land(_: Pos) -> f32 {
        50.0
    }

    /// Water `depth` elmos deep where `wet`, else land 20 elmos high.
    fn water_if(wet: bool, depth: f32) -> f32 {
        if wet {
            -depth
        } else {
            20.0
        }
    }

    /// Land south of z = 1000, sea 60 elmos deep north of it (most of the map).
    fn sea_north(p: Pos) -> f32 {
        water_if(p.z > 1000.0, 60.0)
    }

    /// A construction kbot at `at` with 100 metal at hand and the metal spots `spots`; `meanwhile`
    /// runs once the AI has started, before its first frames. The game and the kbot's build orders.
    fn constructor_orders(
        at: Pos,
        spots: Vec<Pos>,
        meanwhile: impl FnOnce(&mut FakeGame, &mut Ai),
    ) -> (FakeGame, Vec<(UnitId, UnitDefId, Pos)>) {
        let (mut game, _) = ba_game(land);
        game.metal.current = 100.0;
        let con = game.spawn(ba::CON_KBOT, at, 0);
        game.map.metal_spots = spots;
        let mut ai = start(&mut game);
        meanwhile(&mut game, &mut ai);
        game.run_to(&mut ai, 20);
        let mine = orders_of(&game, con);
        (game, mine)
    }

    #[test]
    fn a_shipyard_is_not_chosen_on_land_and_the_kbot_lab_is() {
        let (mut game, cmd) = ba_game(land);
        let _ai = first_frames(&mut game);
        let orders = game.build_orders();
        assert_eq!(orders.len(), 1, "{orders:?}");
        assert_eq!((orders[0].0, orders[0].1), (cmd, UnitDefId(ba::KBOT_LAB)));
        assert_eq!(
            game.site_searches.borrow().get(&UnitDefId(ba::SHIPYARD)),
            None,
            "no water by the base: the shipyard is not even searched for"
        );
    }

    #[test]
    fn with_the_metal_at_hand_and_income_begun_the_first_factory_comes_before_more_extractors() {
        let (mut game, cmd) = ba_game(land);
        game.map.metal_spots = vec![Pos::new(600.0, 0.0, 500.0), Pos::new(900.0, 0.0, 900.0)];
        game.metal.income = 5.5;
        // The commander's own 25 energy a second and a full store carry the lab's build.
        game.energy.income = 25.0;
        let _ai = first_frames(&mut game);
        assert_eq!(
            (game.build_orders()[0].0, first_build(&game).0),
            (cmd, UnitDefId(ba::KBOT_LAB))
        );
        // A store of 300 does not (300 + 25 × 21.5 s < 1,290): energy first.
        let (mut game, cmd) = ba_game(land);
        game.map.metal_spots = vec![Pos::new(600.0, 0.0, 500.0), Pos::new(900.0, 0.0, 900.0)];
        game.metal.income = 5.5;
        game.energy.income = 25.0;
        game.energy.current = 300.0;
        let _ai = first_frames(&mut game);
        let (builder, def, _) = game.build_orders()[0];
        assert_eq!(builder, cmd);
        assert!(
            [UnitDefId(ba::WIND), UnitDefId(ba::SOLAR)].contains(&def),
            "{def:?}"
        );
        // Before any metal income, extractors first.
        let (mut game, _) = ba_game(land);
        game.map.metal_spots = vec![Pos::new(600.0, 0.0, 500.0)];
        let _ai = first_frames(&mut game);
        assert_eq!(first_build(&game).0, UnitDefId(ba::EXTRACTOR));
        // Short of metal, the extractor first (as before).
        let (mut game, _) = ba_game(land);
        game.map.metal_spots = vec![Pos::new(600.0, 0.0, 500.0)];
        game.metal.current = 200.0;
        let _ai = first_frames(&mut game);
        assert_eq!(first_build(&game).0, UnitDefId(ba::EXTRACTOR));
    }

    #[test]
    fn constructors_keep_away_from_armed_enemies_and_the_enemy_side() {
        // Two spots as near; a raider stands by one of them.
        let (game, mine) = constructor_orders(
            Pos::new(2000.0, 0.0, 2000.0),
            vec![Pos::new(2300.0, 0.0, 2000.0), Pos::new(1700.0, 0.0, 2000.0)],
            |game, ai| {
                let raider = game.spawn(ba::RAIDER, Pos::new(2450.0, 0.0, 2000.0), 1);
                ai.handle_event(game, &Event::EnemyEnterLos { enemy: raider });
            },
        );
        assert_eq!(mine.len(), 1, "{:?}", game.build_orders());
        assert_eq!(
            (mine[0].1, mine[0].2),
            (UnitDefId(ba::EXTRACTOR), Pos::new(1700.0, 0.0, 2000.0))
        );
        // Without the raider, of two spots as near the one on our side of the map comes first.
        let (_, mine) = constructor_orders(
            Pos::new(2048.0, 0.0, 2048.0),
            vec![Pos::new(2348.0, 0.0, 2348.0), Pos::new(1748.0, 0.0, 1748.0)],
            |_, _| {},
        );
        assert_eq!(mine[0].2, Pos::new(1748.0, 0.0, 1748.0));
    }

    /// What the commander orders with one kbot lab standing, metal at hand and an income of 9/s,
    /// the energy store 70% full and this energy income.
    fn order_beside_a_lab(energy_income: f32) -> UnitDefId {
        let (mut game, cmd) = ba_game(land);
        game.spawn(ba::KBOT_LAB, Pos::new(900.0, 0.0, 900.0), 0);
        game.metal.income = 9.0;
        game.energy.current = 700.0;
        game.energy.income = energy_income;
        let _ai = first_frames(&mut game);
        let orders = game.build_orders();
        assert_eq!(orders[0].0, cmd);
        orders[0].1
    }

    #[test]
    fn energy_for_the_factories_we_have_comes_before_another() {
        let c = crate::ai::catalog::Catalog::new(ba_defs());
        let draw = c.factory_energy_draw(UnitDefId(ba::KBOT_LAB));
        assert!(draw >= 40.0, "{draw}");
        // No wind on this map: solar.
        assert_eq!(order_beside_a_lab(draw - 10.0), UnitDefId(ba::SOLAR));
        assert_eq!(
            order_beside_a_lab(draw + 10.0),
            UnitDefId(ba::VEHICLE_PLANT)
        );
    }

    #[test]
    fn one_new_factory_at_a_time() {
        let (mut game, _) = ba_game(land);
        let con = game.spawn(ba::CON_KBOT, Pos::new(600.0, 0.0, 600.0), 0);
        let _ai = first_frames(&mut game);
        let factories: Vec<_> = game
            .build_orders()
            .into_iter()
            .filter(|o| o.1 == UnitDefId(ba::KBOT_LAB) || o.1 == UnitDefId(ba::VEHICLE_PLANT))
            .collect();
        assert_eq!(factories.len(), 1, "{factories:?}");
        // The other builder is not left standing.
        let other = if factories[0].0 == con { 1 } else { con };
        assert!(
            game.orders.iter().any(|(u, _)| *u == other),
            "{:?}",
            game.orders
        );
    }

    /// After the commander idles at frame 80 and the AI plays on to `until`, nothing searched for
    /// a site of `def` again.
    fn assert_no_more_searches(
        game: &mut FakeGame,
        ai: &mut Ai,
        cmd: UnitId,
        def: i32,
        until: i32,
    ) {
        let searched = game.site_searches.borrow()[&UnitDefId(def)];
        game.run_to(ai, 80);
        ai.handle_event(game, &Event::UnitIdle { unit: cmd });
        game.run_to(ai, until);
        assert_eq!(game.site_searches.borrow()[&UnitDefId(def)], searched);
    }

    #[test]
    fn a_factory_without_a_site_is_masked_and_the_next_best_is_built() {
        let (mut game, cmd) = ba_game(land);
        game.no_site.push(UnitDefId(ba::KBOT_LAB));
        let mut ai = first_frames(&mut game);
        assert_eq!(first_build(&game).0, UnitDefId(ba::VEHICLE_PLANT));
        // The order fails; later decisions do not search for the lab again while it is masked.
        assert_no_more_searches(&mut game, &mut ai, cmd, ba::KBOT_LAB, 400);
        // Meanwhile the commander was not left standing: it was given something to do.
        let after = game.orders.iter().filter(|(u, _)| *u == cmd).count();
        assert!(after >= 2, "{:?}", game.orders);
    }

    #[test]
    fn ships_come_first_on_a_sea_map_and_are_built_in_the_water() {
        let (mut game, _) = ba_game(sea_north);
        let _ai = first_frames(&mut game);
        let (def, pos) = first_build(&game);
        assert_eq!(def, UnitDefId(ba::SHIPYARD));
        assert!(-sea_north(pos) >= 30.0, "{pos:?}");
    }

    #[test]
    fn the_base_is_where_the_commander_is() {
        let mut game = FakeGame::new(ba_defs());
        game.map.start_pos = Pos::default();
        // No unit at init (the engine reports the commander later).
        let mut world = World::new(&game);
        assert_eq!(world.base(), Pos::default());
        let cmd = game.spawn(ba::COMMANDER, Pos::new(3500.0, 0.0, 3000.0), 0);
        world.handle(&game, &Event::UnitFinished { unit: cmd });
        assert_eq!(world.base(), Pos::new(3500.0, 0.0, 3000.0));
        assert_eq!(world.enemy_start_guess, Pos::new(596.0, 0.0, 1096.0));
        // It stays there when the commander walks off.
        game.own.get_mut(&cmd).unwrap().pos = Pos::new(100.0, 0.0, 100.0);
        world.handle(&game, &Event::Update { frame: 1 });
        assert_eq!(world.base(), Pos::new(3500.0, 0.0, 3000.0));
    }

    /// The first energy building the commander orders when energy runs out, on a map with `wind`
    /// (min, max).
    fn energy_on(wind: (f32, f32)) -> UnitDefId {
        let (mut game, _) = ba_game(land);
        game.map.min_wind = wind.0;
        game.map.max_wind = wind.1;
        game.energy.current = 10.0;
        let _ai = first_frames(&mut game);
        first_build(&game).0
    }

    #[test]
    fn wind_on_a_windy_map_solar_on_a_calm_one() {
        assert_eq!(energy_on((5.0, 25.0)), UnitDefId(ba::WIND));
        assert_eq!(energy_on((0.0, 3.0)), UnitDefId(ba::SOLAR));
    }

    #[test]
    fn a_geothermal_plant_whose_search_fails_is_masked() {
        let (mut game, cmd) = ba_game(land);
        game.map.geo_vents = vec![Pos::new(800.0, 0.0, 800.0)];
        game.no_site.push(UnitDefId(ba::GEO));
        game.energy.current = 10.0;
        let mut ai = first_frames(&mut game);
        assert_eq!(first_build(&game).0, UnitDefId(ba::SOLAR));
        assert_no_more_searches(&mut game, &mut ai, cmd, ba::GEO, 600);
    }

    #[test]
    fn with_no_spot_in_reach_and_energy_at_hand_the_commander_helps_the_factory() {
        // Metal short (an extractor wanted), no spot anywhere, a lab standing.
        let first_order = |fullness: f32, income: f32, usage: f32| {
            let (mut game, cmd) = ba_game(land);
            let lab = game.spawn(ba::KBOT_LAB, Pos::new(700.0, 0.0, 700.0), 0);
            game.metal.current = 400.0;
            game.metal.income = 5.0;
            game.energy.current = game.energy.storage * fullness;
            game.energy.income = income;
            game.energy.usage = usage;
            let _ai = first_frames(&mut game);
            let helped = game.orders.contains(&(cmd, Order::Guard(lab)));
            (game.build_orders().first().map(|o| o.1), helped)
        };
        // The energy store 90% full and not filling (so energy is offered): the commander helps
        // the lab rather than building energy in place of the extractor.
        assert_eq!(first_order(0.9, 40.0, 60.0), (None, true));
        // The store 40% full and filling: energy is still the stand-in.
        let (built, helped) = first_order(0.4, 60.0, 40.0);
        let energy = [ba::SOLAR, ba::WIND].map(|d| Some(UnitDefId(d)));
        assert!(energy.contains(&built) && !helped, "{built:?}");
    }

    #[test]
    fn with_converters_standing_and_metal_short_energy_is_built_for_them() {
        // Metal empty, no spot anywhere, a lab standing; the energy store held at 78% of a store
        // of 1,500 (where BA holds it while its converters turn the rest into metal).
        let first_order = |converter: bool| {
            let (mut game, cmd) = ba_game(land);
            let lab = game.spawn(ba::KBOT_LAB, Pos::new(700.0, 0.0, 700.0), 0);
            if converter {
                game.spawn(ba::CONVERTER, Pos::new(400.0, 0.0, 700.0), 0);
            }
            game.metal.current = 0.0;
            game.metal.income = 5.0;
            game.energy.storage = 1500.0;
            game.energy.current = game.energy.storage * 0.78;
            game.energy.income = 100.0;
            game.energy.usage = 100.0;
            let _ai = first_frames(&mut game);
            let helped = game.orders.contains(&(cmd, Order::Guard(lab)));
            (game.build_orders().first().map(|o| o.1), helped)
        };
        let (built, helped) = first_order(true);
        let energy = [ba::SOLAR, ba::WIND].map(|d| Some(UnitDefId(d)));
        assert!(energy.contains(&built) && !helped, "{built:?}");
        // With no converter the energy would only fill the store: the commander helps the lab.
        assert_eq!(first_order(false), (None, true));
    }

    #[test]
    fn a_builder_with_nothing_to_build_assists_a_construction() {
        let (mut game, cmd) = ba_game(land);
        for f in [ba::KBOT_LAB, ba::VEHICLE_PLANT, ba::SHIPYARD, ba::AIR_PLANT] {
            game.no_site.push(UnitDefId(f));
        }
        let site = game.spawn(ba::SOLAR, Pos::new(650.0, 0.0, 600.0), 0);
        game.own.get_mut(&site).unwrap().build_progress = 0.4;
        let mut ai = start(&mut game);
        game.run_to(&mut ai, 60);
        assert!(game.build_orders().is_empty(), "{:?}", game.build_orders());
        assert!(
            game.orders.contains(&(cmd, Order::Repair(site))),
            "{:?}",
            game.orders
        );
        // The construction is done and the builder reports idle: it is not left standing until
        // its help would have timed out.
        game.own.get_mut(&site).unwrap().build_progress = 1.0;
        ai.handle_event(&mut game, &Event::UnitFinished { unit: site });
        game.run_to(&mut ai, 120);
        let before = game.orders.len();
        ai.handle_event(&mut game, &Event::UnitIdle { unit: cmd });
        game.run_to(&mut ai, 140);
        assert!(
            game.orders[before..].iter().any(|(u, _)| *u == cmd),
            "{:?}",
            &game.orders[before..]
        );
    }

    #[test]
    fn a_lone_builder_with_nothing_to_do_patrols_rather_than_stands() {
        let (mut game, cmd) = ba_game(land);
        for f in [ba::KBOT_LAB, ba::VEHICLE_PLANT, ba::SHIPYARD, ba::AIR_PLANT] {
            game.no_site.push(UnitDefId(f));
        }
        let mut ai = start(&mut game);
        game.run_to(&mut ai, 60);
        assert!(
            game.orders
                .iter()
                .any(|(u, o)| *u == cmd && matches!(o, Order::Patrol(_))),
            "{:?}",
            game.orders
        );
    }

    #[test]
    fn tech_two_factories_once_the_economy_carries_them() {
        let mut game = FakeGame::new(ba_defs());
        game.spawn(ba::KBOT_LAB, Pos::new(700.0, 0.0, 700.0), 0);
        game.spawn(ba::VEHICLE_PLANT, Pos::new(900.0, 0.0, 700.0), 0);
        let world = World::new(&game);
        let builder = UnitDefId(ba::CON_KBOT);
        let rate = |income: f32| ResourceState {
            current: 2000.0,
            income,
            usage: 0.0,
            storage: 1000.0,
        };
        let poor = factory_candidates(&world, builder, &rate(5.0), &rate(300.0));
        assert!(!poor.contains(&UnitDefId(ba::ADV_KBOT_LAB)), "{poor:?}");
        // A factory we do not have comes before a second of one we have.
        assert_eq!(
            poor,
            vec![UnitDefId(ba::KBOT_LAB), UnitDefId(ba::VEHICLE_PLANT)],
            "one of each stands: the cheaper again"
        );
        let rich = factory_candidates(
            &world,
            builder,
            &rate(ADVANCED_METAL_INCOME + 1.0),
            &rate(300.0),
        );
        assert_eq!(rich[0], UnitDefId(ba::ADV_KBOT_LAB), "{rich:?}");
    }

    /// A lake 60 elmos deep round (1000, 1000), by a base at (500, 500) on a 4096-elmo map.
    fn lake_by_the_base(p: Pos) -> f32 {
        water_if(p.distance_2d(Pos::new(1000.0, 0.0, 1000.0)) < 500.0, 60.0)
    }

    /// The factories the commander would consider with a lab and a vehicle plant standing
    /// by the base at (500, 500), on a map of `heights`.
    fn later_factories(heights: fn(Pos) -> f32) -> Vec<UnitDefId> {
        let mut game = FakeGame::new(ba_defs());
        game.heights = Some(heights);
        game.spawn(ba::COMMANDER, Pos::new(500.0, 0.0, 500.0), 0);
        game.spawn(ba::KBOT_LAB, Pos::new(700.0, 0.0, 700.0), 0);
        game.spawn(ba::VEHICLE_PLANT, Pos::new(900.0, 0.0, 700.0), 0);
        let world = World::new(&game);
        assert!(world.base_known());
        let rate = ResourceState {
            current: 2000.0,
            income: 5.0,
            usage: 0.0,
            storage: 1000.0,
        };
        factory_candidates(&world, UnitDefId(ba::COMMANDER), &rate, &rate)
    }

    #[test]
    fn ships_only_where_the_water_reaches_the_enemy() {
        let shipyard = UnitDefId(ba::SHIPYARD);
        let on_a_lake = later_factories(lake_by_the_base);
        assert!(!on_a_lake.contains(&shipyard), "{on_a_lake:?}");
        let at_sea = later_factories(sea_north);
        assert!(at_sea.contains(&shipyard), "{at_sea:?}");
    }

    #[test]
    fn combat_units_come_early_and_in_a_mix_with_anti_air_against_aircraft() {
        let mut game = FakeGame::new(ba_defs());
        game.spawn(ba::COMMANDER, Pos::new(500.0, 0.0, 500.0), 0);
        let lab = game.spawn(ba::KBOT_LAB, Pos::new(700.0, 0.0, 700.0), 0);
        let mut ai = start(&mut game);
        ai.handle_event(&mut game, &Event::UnitFinished { unit: lab });
        let mut made = Vec::new();
        for i in 0..12 {
            if i == 8 {
                let plane = game.spawn(ba::FIGHTER, Pos::new(3000.0, 0.0, 3000.0), 1);
                ai.handle_event(&mut game, &Event::EnemyEnterLos { enemy: plane });
            }
            let def = game
                .build_orders()
                .into_iter()
                .rfind(|o| o.0 == lab)
                .expect("the lab produces")
                .1;
            made.push(def);
            let u = game.spawn(def.0, Pos::new(700.0, 0.0, 760.0), 0);
            ai.handle_event(
                &mut game,
                &Event::UnitCreated {
                    unit: u,
                    builder: Some(lab),
                },
            );
            ai.handle_event(&mut game, &Event::UnitFinished { unit: u });
        }
        let first_combat = made
            .iter()
            .position(|d| d.0 != ba::CON_KBOT)
            .expect("combat units");
        let free = crate::ai::factories::FREE_CONSTRUCTORS as usize;
        assert!(first_combat <= free, "{made:?}");
        for unit in [ba::RAIDER, ba::ASSAULT] {
            assert!(made[..8].contains(&UnitDefId(unit)), "{made:?}");
        }
        assert!(!made[..8].contains(&UnitDefId(ba::AA_KBOT)), "{made:?}");
        assert!(made[8..].contains(&UnitDefId(ba::AA_KBOT)), "{made:?}");
    }

    /// The first order of the commander with a kbot lab standing, the metal store empty, and the
    /// energy store this full with 50/s used and `income` coming in.
    fn order_with_energy_store(fullness: f32, income: f32) -> Option<UnitDefId> {
        let (mut game, _) = ba_game(land);
        game.spawn(ba::KBOT_LAB, Pos::new(700.0, 0.0, 700.0), 0);
        game.metal.current = 0.0;
        game.metal.income = 5.0;
        game.energy.current = game.energy.storage * fullness;
        game.energy.income = income;
        game.energy.usage = 50.0;
        let _ai = first_frames(&mut game);
        game.build_orders().first().map(|o| o.1)
    }

    #[test]
    fn spare_energy_with_metal_short_builds_an_energy_converter() {
        let converter = Some(UnitDefId(ba::CONVERTER));
        assert_eq!(order_with_energy_store(0.98, 200.0), converter);
        // 30/s to spare keeps 43% of one converter's 70/s busy: still more metal for next to none.
        assert_eq!(order_with_energy_store(0.98, 80.0), converter);
        // 15/s would keep a fifth of it busy.
        assert_ne!(order_with_energy_store(0.98, 65.0), converter);
        // With room left in the energy store, the energy is not going to waste (the commander,
        // with no spot in reach and energy at hand, helps the lab).
        assert_ne!(order_with_energy_store(0.5, 200.0), converter);
    }

    #[test]
    fn construction_units_keep_out_of_the_enemy_half_unless_our_army_holds_it() {
        // The base is at (500, 500): the enemy's is guessed at (3596, 3596). Of two spots, the
        // one next to the builder lies deep in the enemy's half.
        let (game, mine) = constructor_orders(
            Pos::new(2600.0, 0.0, 2600.0),
            vec![Pos::new(2800.0, 0.0, 2800.0), Pos::new(1500.0, 0.0, 1500.0)],
            |_, _| {},
        );
        assert_eq!(mine.len(), 1, "{:?}", game.build_orders());
        assert_eq!(mine[0].2, Pos::new(1500.0, 0.0, 1500.0));
    }

    /// Land within 1300 elmos of the commander at (500, 500), water 40 deep beyond.
    fn lake_far(p: Pos) -> f32 {
        water_if(p.distance_2d(Pos::new(500.0, 0.0, 500.0)) > 1300.0, 40.0)
    }

    /// Land within 900 elmos of the commander at (500, 500), water 40 deep beyond.
    fn lake_near(p: Pos) -> f32 {
        water_if(p.distance_2d(Pos::new(500.0, 0.0, 500.0)) > 900.0, 40.0)
    }

    #[test]
    fn the_walk_to_a_site_counts_against_the_energy_built_there() {
        // A tide that makes tidal generators the most energy per cost (45 per 160 against the
        // solar's 20 per 150), in water 900 elmos off: the walk there takes the commander 24 s,
        // the build 7, and the solar collector by the base is worth more.
        let wind_tide = |game: &mut FakeGame| {
            game.map.tidal_strength = 45.0;
            game.map.min_wind = 4.0;
            game.map.max_wind = 4.0;
            game.energy.current = 10.0;
        };
        let (mut game, _) = ba_game(lake_near);
        wind_tide(&mut game);
        let _ai = first_frames(&mut game);
        assert_eq!(first_build(&game).0, UnitDefId(ba::SOLAR));
        // Standing by the water, the commander builds the tidal generator.
        let (mut game, cmd) = ba_game(lake_near);
        wind_tide(&mut game);
        game.own.get_mut(&cmd).expect("commander").pos = Pos::new(1120.0, 0.0, 1120.0);
        let _ai = first_frames(&mut game);
        assert_eq!(
            first_build(&game).0,
            UnitDefId(ba::TIDAL),
            "{:?}",
            game.build_orders()
        );
    }

    #[test]
    fn the_commander_builds_no_energy_out_of_its_reach() {
        let (mut game, _) = ba_game(lake_far);
        // A strong tide and no wind: tidal generators are the best energy, but the water is far
        // (without the reach rule the first order was a tidal generator at 1336 elmos).
        game.map.tidal_strength = 40.0;
        game.map.min_wind = 0.0;
        game.map.max_wind = 0.0;
        game.energy.current = 10.0;
        let _ai = first_frames(&mut game);
        let (def, pos) = first_build(&game);
        assert_ne!(def, UnitDefId(ba::TIDAL), "built at {pos:?}");
        assert!(
            pos.distance_2d(Pos::new(500.0, 0.0, 500.0)) <= 1000.0,
            "{pos:?}"
        );
    }
}

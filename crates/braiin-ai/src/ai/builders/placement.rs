//! Where a builder builds: what an action means on this map (the site for an extractor, energy
//! or a factory), the site search with the factories' exit lanes kept free, and facing.

use super::*;
use crate::ai::catalog::{cost, expected_energy};
use crate::game::Feature;

/// Metal and energy now (zeros if the host cannot tell).
pub fn economy(game: &dyn Game) -> (ResourceState, ResourceState) {
    (
        game.economy(Resource::Metal).unwrap_or_default(),
        game.economy(Resource::Energy).unwrap_or_default(),
    )
}

/// Whether `action` is worth offering to the learner now (the rules in the module docs).
pub(super) fn worth_it(
    world: &World,
    def: UnitDefId,
    action: BuildAction,
    metal: &ResourceState,
    energy: &ResourceState,
) -> bool {
    match action {
        BuildAction::MetalExtractor => true,
        BuildAction::EnergyBuilding => {
            fullness(energy) < ENERGY_FULL
                || energy.gain() < 0.0
                || rules::energy_becomes_metal(world, metal, energy)
        }
        BuildAction::Factory => {
            let factories = world.count_finished(Role::Factory);
            if factories == 0 || fullness(metal) > 0.5 {
                return true;
            }
            // The tech-2 factory takes the place of one more of tech 1, and one factory is
            // started at a time: a builder that cannot build it leaves the start to one that can.
            if build_choice::advanced_due(world, metal, energy) {
                let can = |d: UnitDefId| build_choice::builds_advanced_factory(world, d);
                if can(def) {
                    return fullness(energy) >= STARVED;
                }
                if world
                    .own
                    .values()
                    .any(|u| world.catalog.is_mobile_builder(u.def) && can(u.def))
                {
                    return false;
                }
            }
            if fullness(energy) < STARVED {
                return false;
            }
            let draw = build_choice::factory_candidates(world, def, metal, energy)
                .first()
                .copied()
                .or_else(|| world.catalog.best_factory(def))
                .map_or(0.0, |f| world.catalog.factory_metal_draw(f));
            metal.income >= FACTORY_INCOME_MARGIN * draw * (factories + 1) as f32
        }
        BuildAction::Defence | BuildAction::Assist => true,
    }
}

/// With no factory yet, a metal store at least this full makes the rule build one first...
pub(super) const FIRST_FACTORY_METAL: f64 = 0.5;
/// ...once the metal income is this much (per second; in BA: the commander and two extractors).
pub(super) const FIRST_FACTORY_INCOME: f32 = 5.0;
/// A store below this share of full starves its consumers.
pub(super) const STARVED: f64 = 0.05;
/// Below this metal income (per second) an untrained state prefers extractors.
pub(super) const OPENING_METAL_INCOME: f32 = 8.0;
/// Metal income per metal a factory draws that an extra factory needs (the rest feeds builders).
pub(super) const FACTORY_INCOME_MARGIN: f32 = 1.25;

/// A builder with nothing worth building helps this long before it decides again.
pub(super) const ASSIST_FRAMES: i32 = 30 * 15;
/// Constructions farther than this from a builder are not its to assist.
pub(super) const HELP_RADIUS: f32 = 1500.0;

/// A builder helps by reclaiming only while the metal store is less full than this.
pub(super) const RECLAIM_BELOW: f64 = 0.8;

/// Sites closer than this are the same site.
pub(super) const SITE_MATCH: f32 = 48.0;

/// What `plan` needs besides the world: the economy, the frame and the types masked after a failed
/// site search (`plan` masks more when a search fails).
pub(super) struct PlanContext<'a> {
    pub(super) metal: &'a ResourceState,
    pub(super) energy: &'a ResourceState,
    pub(super) frame: i32,
    pub(super) masks: &'a mut Masks,
    /// Metal spots where the host's search found no site on the spot (taken by an extractor we
    /// have not seen, or blocked): the builders leave them alone for a while.
    pub(super) unplaceable: Vec<Pos>,
}

/// What and where `builder` (of type `def`, at `at`) would build for `action`, or why it cannot:
/// the candidates in order of preference (see `build_choice`), the first with a site wins; one
/// whose site search fails is masked for a while.
#[allow(clippy::too_many_arguments)]
pub(super) fn plan(
    game: &dyn Game,
    world: &World,
    threat: &ThreatMap,
    def: UnitDefId,
    at: Pos,
    action: BuildAction,
    claimed: &[Pos],
    cx: &mut PlanContext,
) -> Result<(UnitDefId, Pos), String> {
    let catalog = &world.catalog;
    let name = |d: UnitDefId| catalog.def(d).map_or(String::new(), |d| d.name.clone());
    match action {
        BuildAction::MetalExtractor => {
            let target = catalog
                .best_extractor(def)
                .ok_or_else(|| "builds no extractor".to_string())?;
            let mut spots = world.free_metal_spots(game, claimed);
            // An advanced extractor replaces a lesser one of ours on its spot.
            let upgrades = upgradable_spots(game, world, target, claimed);
            spots.extend(upgrades.iter().copied());
            // Builders sent under superior enemy fire only feed the enemy, and so are those sent
            // next to an armed enemy we saw lately (the threat map's cells are coarse).
            spots.retain(|s| threat.compare(*s) != ThreatLevel::Inferior);
            let armed = armed_enemies_seen_lately(world);
            spots.retain(|s| armed.iter().all(|e| e.distance_2d(*s) > ENEMY_CLEARANCE));
            // The commander, whose death loses the game, expands only near the base.
            if catalog.role(def) == Role::Commander {
                spots.retain(|s| s.distance_2d(world.base()) <= COMMANDER_RANGE);
            }
            // Construction units keep to our side of the map, unless our army holds the spot: in
            // the enemy's half its army and towers are near, and builders sent there were lost on
            // the way (in BA against KAIK, 15 of 32 extractor orders ended with the builder dead).
            let (base, enemy) = (world.base(), world.enemy_base_guess());
            spots.retain(|s| world.on_our_side(*s) || threat.compare(*s) == ThreatLevel::Superior);
            if spots.is_empty() {
                return Err(format!(
                    "no free, unthreatened metal spot for {}",
                    name(target)
                ));
            }
            // The nearest first, a spot on the enemy's side of the map counting farther.
            let key = |s: &Pos| {
                s.distance_2d(at)
                    + ENEMY_SIDE_PENALTY * (s.distance_2d(base) - s.distance_2d(enemy)).max(0.0)
            };
            spots.sort_by(|a, b| key(a).total_cmp(&key(b)));
            // The nearest few only: far spots belong to later expansion, and each query costs.
            spots
                .into_iter()
                .take(4)
                .find_map(|s| {
                    let upgrade = upgrades.iter().any(|u| u.distance_2d(s) < 1.0);
                    // The engine's search knows nothing of metal: a site it moved off the spot
                    // (the spot is blocked, e.g. by a factory's yard) extracts next to nothing.
                    let tolerance = if upgrade {
                        UPGRADE_MATCH
                    } else {
                        crate::ai::world::SPOT_SITE_TOLERANCE
                    };
                    let site = game
                        .find_build_site(target, s, 64.0)
                        .filter(|site| site.distance_2d(s) <= tolerance);
                    if site.is_none() && !upgrade {
                        cx.unplaceable.push(s);
                    }
                    site
                })
                .map(|p| (target, p))
                .ok_or_else(|| format!("no site for {} on the 4 nearest spots", name(target)))
        }
        BuildAction::EnergyBuilding => {
            let candidates = build_choice::energy_candidates(world, def, cx.metal);
            if candidates.is_empty() {
                return Err("builds no energy building this map powers".into());
            }
            let near = towards(world.base(), at, 0.5);
            let search = |target| {
                if catalog.def(target).is_some_and(|d| d.needs_geo) {
                    let vent = world
                        .map
                        .geo_vents
                        .iter()
                        .copied()
                        .min_by(|a, b| a.distance_2d(at).total_cmp(&b.distance_2d(at)));
                    (vent.unwrap_or(near), 300.0)
                } else {
                    (build_choice::search_centre(world, target, near), 800.0)
                }
            };
            // Of the best few with a site, the one that makes the most energy per cost, less for
            // a long walk there: a tidal generator in a lake 900 elmos off had the BA commander
            // walking three times as long as it built.
            let sites = placeable_sites(game, world, def, candidates, cx, search, ENERGY_SITES)?;
            let value = |&(target, site): &(UnitDefId, Pos)| {
                catalog.def(target).map_or(0.0, |d| {
                    expected_energy(d, &world.map) / cost(d).max(1.0)
                        * walk_worth(world, def, at, site)
                })
            };
            // On a tie the better ranked, as when only the first was searched.
            Ok(sites
                .into_iter()
                .reduce(|best, s| if value(&s) > value(&best) { s } else { best })
                .expect("placeable_sites returns at least one site"))
        }
        BuildAction::Factory => {
            let candidates = build_choice::factory_candidates(world, def, cx.metal, cx.energy);
            if candidates.is_empty() {
                return Err("builds no factory this map allows".into());
            }
            // Factories go between the base and the map centre, so their units come out forwards.
            let centre = Pos::new(world.map.width / 2.0, 0.0, world.map.height / 2.0);
            let near = towards(world.base(), centre, 0.15);
            let search = |target| (build_choice::search_centre(world, target, near), 1200.0);
            placeable_sites(game, world, def, candidates, cx, search, 1).map(|sites| sites[0])
        }
        BuildAction::Defence | BuildAction::Assist => {
            Err(format!("{} is planned by the builders", action.name()))
        }
    }
}

/// Where armed enemies (or ones of unknown type) were seen in the last [`ENEMY_MEMORY`] frames.
fn armed_enemies_seen_lately(world: &World) -> Vec<Pos> {
    world
        .enemies
        .values()
        .filter(|e| world.frame - e.seen_frame < ENEMY_MEMORY)
        .filter(|e| {
            e.def
                .and_then(|d| world.catalog.def(d))
                .map_or(true, |d| d.ground_dps() > 0.0)
        })
        .map(|e| e.pos)
        .collect()
}

/// Features this close to each other are reclaimed by one order.
pub(super) const RECLAIM_RADIUS: f32 = 250.0;
/// Less metal than this in reach of one order is not worth the walk.
pub(super) const RECLAIM_MIN_METAL: f32 = 60.0;
/// At most this many of the richest features are weighed (a map's rocks can be many).
const RECLAIM_CANDIDATES: usize = 200;

/// Where a builder at `at` reclaims best, and the metal there: of the features holding metal
/// within [`HELP_RADIUS`] that `reach` allows and no armed enemy was seen near lately, the one
/// with the most metal within [`RECLAIM_RADIUS`] per elmo of the way (plus a constant for the
/// time the reclaiming takes). `None` if no field holds [`RECLAIM_MIN_METAL`].
pub(super) fn reclaim_site(
    game: &dyn Game,
    world: &World,
    at: Pos,
    reach: impl Fn(&Pos) -> bool,
) -> Option<(Pos, f32)> {
    let armed = armed_enemies_seen_lately(world);
    let mut features: Vec<Feature> = game
        .metal_features(at, HELP_RADIUS)
        .into_iter()
        .filter(|f| f.metal.is_finite() && reach(&f.pos))
        .filter(|f| armed.iter().all(|e| e.distance_2d(f.pos) > ENEMY_CLEARANCE))
        .collect();
    features.sort_by(|a, b| b.metal.total_cmp(&a.metal));
    features.truncate(RECLAIM_CANDIDATES);
    features
        .iter()
        .map(|f| {
            let field: f32 = features
                .iter()
                .filter(|g| g.pos.distance_2d(f.pos) <= RECLAIM_RADIUS)
                .map(|g| g.metal)
                .sum();
            (f.pos, field)
        })
        .filter(|&(_, field)| field >= RECLAIM_MIN_METAL)
        .max_by(|a, b| {
            let score = |(p, m): (Pos, f32)| m / (p.distance_2d(at) + RECLAIM_RADIUS);
            score(*a).total_cmp(&score(*b))
        })
}

/// Energy buildings weighed against each other with their sites (each one more site search).
const ENERGY_SITES: usize = 3;

/// A walk of up to this many seconds costs a building nothing: the base is that close...
const WALK_FREE: f32 = 10.0;
/// ...and this many seconds more halve what a building there is worth.
const WALK_HALVES_WORTH: f32 = 10.0;

/// What a site is worth to `builder` at `at` for the walk there (to within build distance): 1 up
/// to [`WALK_FREE`] seconds away, half at [`WALK_HALVES_WORTH`] seconds more. Sites about the base
/// keep the types' own order: a discount for every second had BA's commander build solar
/// collectors (155 metal) instead of wind generators (37) whose site was a few seconds farther,
/// where metal was what ran short (its first lab came 5-8 s later; against KAIK it lost 10 of 32
/// games where the build before had lost 2).
fn walk_worth(world: &World, builder: UnitDefId, at: Pos, site: Pos) -> f32 {
    let Some(b) = world.catalog.def(builder) else {
        return 1.0;
    };
    let walk_distance = (at.distance_2d(site) - b.build_distance).max(0.0);
    if walk_distance == 0.0 {
        return 1.0;
    }
    if b.speed <= 0.0 {
        return 0.0;
    }
    let beyond = (walk_distance / b.speed - WALK_FREE).max(0.0);
    1.0 / (1.0 + beyond / WALK_HALVES_WORTH)
}

/// Up to `limit` of `candidates` (best first) with a site `builder` may build on, in their order:
/// each not masked is searched around the centre and within the radius `search` gives; a type with
/// no placeable site is masked (so the next best is tried for a while), one placeable only out of
/// the commander's reach is passed over. When none has a site, the error says why each was passed
/// over.
fn placeable_sites(
    game: &dyn Game,
    world: &World,
    builder: UnitDefId,
    candidates: Vec<UnitDefId>,
    cx: &mut PlanContext,
    search: impl Fn(UnitDefId) -> (Pos, f32),
    limit: usize,
) -> Result<Vec<(UnitDefId, Pos)>, String> {
    let mut found = Vec::new();
    let name = |d: UnitDefId| {
        world
            .catalog
            .def(d)
            .map_or(String::new(), |d| d.name.clone())
    };
    let mut why = Vec::new();
    for target in candidates {
        if let Some(until) = cx.masks.masked(target, cx.frame) {
            why.push(format!("{} masked until frame {until}", name(target)));
            continue;
        }
        let (centre, radius) = search(target);
        match find_clear_site(game, world, target, centre, radius) {
            Some(p) if !commander_reaches(world, builder, p) => {
                why.push(format!(
                    "{} only placeable out of the commander's reach",
                    name(target)
                ));
            }
            Some(p) => {
                found.push((target, p));
                if found.len() >= limit {
                    break;
                }
            }
            None => {
                cx.masks.mask(target, cx.frame);
                why.push(format!("no placeable site for {}", name(target)));
            }
        }
    }
    if found.is_empty() {
        Err(why.join(", "))
    } else {
        Ok(found)
    }
}

/// The commander builds energy and factories at most this far from the base: a tidal site in a
/// far lake had it walking 1200 elmos away and back (BA, lakes map) while its base stood still.
pub(super) const COMMANDER_BUILD_RANGE: f32 = 1000.0;

/// Whether `builder` may build at `site`: anyone but the commander anywhere, the commander only
/// within [`COMMANDER_BUILD_RANGE`] of the base.
fn commander_reaches(world: &World, builder: UnitDefId, site: Pos) -> bool {
    world.catalog.role(builder) != Role::Commander
        || site.distance_2d(world.base()) <= COMMANDER_BUILD_RANGE
}

/// Metal spots this close to an armed enemy seen in the last [`ENEMY_MEMORY`] frames are avoided.
pub(super) const ENEMY_CLEARANCE: f32 = 600.0;
pub(super) const ENEMY_MEMORY: i32 = 30 * 60;
/// How much farther a spot counts per elmo it is nearer the enemy's start than ours.
pub(super) const ENEMY_SIDE_PENALTY: f32 = 0.5;

/// A site for an upgraded extractor farther than this from the old one's spot is off the spot.
pub(super) const UPGRADE_MATCH: f32 = 16.0;

/// Where our extractors extract less than `target` would (so `target` may replace them), unless
/// claimed.
pub(super) fn upgradable_spots(
    game: &dyn Game,
    world: &World,
    target: UnitDefId,
    claimed: &[Pos],
) -> Vec<Pos> {
    let catalog = &world.catalog;
    let depth = catalog.def(target).map_or(0.0, |d| d.extracts_metal);
    game.own_units()
        .into_iter()
        .filter(|u| u.is_finished())
        .filter(|u| {
            u.def.is_some_and(|d| {
                catalog.role(d) == Role::MetalExtractor
                    && catalog.def(d).is_some_and(|d| d.extracts_metal < depth)
            })
        })
        .map(|u| u.pos)
        .filter(|p| claimed.iter().all(|c| c.distance_2d(*p) > SITE_MATCH))
        .collect()
}

pub(super) fn towards(from: Pos, to: Pos, t: f32) -> Pos {
    Pos::new(
        from.x + (to.x - from.x) * t,
        from.y,
        from.z + (to.z - from.z) * t,
    )
}

/// A build site for `def` near `near` that leaves every factory's exit free: the host's site
/// search knows nothing of the lane units leave a factory by, and a building there traps them.
/// Tries `near`, then places around it.
pub(super) fn find_clear_site(
    game: &dyn Game,
    world: &World,
    def: UnitDefId,
    near: Pos,
    radius: f32,
) -> Option<Pos> {
    let factories: Vec<Pos> = world
        .own
        .iter()
        .filter(|(_, u)| world.catalog.role(u.def) == Role::Factory)
        .filter_map(|(&id, _)| game.unit(id))
        .map(|u| u.pos)
        .collect();
    let size = world
        .catalog
        .def(def)
        .map_or(0.0, |d| d.footprint.0.max(d.footprint.1) as f32 * 8.0);
    let candidates = std::iter::once(near).chain((0..8).map(|i| {
        let angle = i as f32 * std::f32::consts::FRAC_PI_4;
        Pos::new(
            near.x + 250.0 * angle.cos(),
            near.y,
            near.z + 250.0 * angle.sin(),
        )
    }));
    // A new factory's own lane must be free of metal spots and of our buildings.
    let obstacles: Vec<Pos> = if world.catalog.role(def) == Role::Factory {
        world
            .own
            .iter()
            .filter(|(_, u)| world.catalog.def(u.def).is_some_and(|d| !d.can_move))
            .filter_map(|(&id, _)| game.unit(id))
            .map(|u| u.pos)
            .chain(world.map.metal_spots.iter().copied())
            .collect()
    } else {
        Vec::new()
    };
    for centre in candidates {
        let spots = &world.map.metal_spots;
        if let Some(site) = site_off_metal_spots(game, &world.catalog, spots, def, centre, radius) {
            let blocks = factories
                .iter()
                .any(|&f| f.distance_2d(site) > 1.0 && in_exit_lane(world, f, site, size));
            let blocked = obstacles
                .iter()
                .any(|&o| in_exit_lane(world, site, o, OBSTACLE_HALF_SIZE));
            if !blocks && !blocked {
                return Some(site);
            }
        }
    }
    None
}

/// Half the size of a building or spot counted as an obstacle in a factory's lane.
pub(super) const OBSTACLE_HALF_SIZE: f32 = 24.0;

/// Whether a building of half-size `half` at `site` stands in the exit lane of the factory at
/// `factory` (which faces the map centre, as all of ours are built).
pub(super) fn in_exit_lane(world: &World, factory: Pos, site: Pos, half: f32) -> bool {
    let (dx, dz) = match facing_towards(factory, world.map.width, world.map.height) {
        0 => (0.0, 1.0),
        1 => (1.0, 0.0),
        2 => (0.0, -1.0),
        _ => (-1.0, 0.0),
    };
    let (rx, rz) = (site.x - factory.x, site.z - factory.z);
    let along = rx * dx + rz * dz;
    let across = (rx * dz - rz * dx).abs();
    along > -half && along < EXIT_LANE_LENGTH + half && across < EXIT_LANE_HALF_WIDTH + half
}

/// The lane kept free in front of a factory: this long from its centre...
pub(super) const EXIT_LANE_LENGTH: f32 = 320.0;
/// ...and this wide on each side of its axis.
pub(super) const EXIT_LANE_HALF_WIDTH: f32 = 64.0;

/// `distance` elmos from `from` on the way to `to` (or `to`, if nearer).
pub(super) fn step_towards(from: Pos, to: Pos, distance: f32) -> Pos {
    let d = from.distance_2d(to);
    if d <= distance {
        return to;
    }
    towards(from, to, distance / d)
}

/// Face the map centre: 0 south (+z), 1 east (+x), 2 north, 3 west.
pub(super) fn facing_towards(site: Pos, width: f32, height: f32) -> i32 {
    let dx = width / 2.0 - site.x;
    let dz = height / 2.0 - site.z;
    if dx.abs() > dz.abs() {
        if dx > 0.0 {
            1
        } else {
            3
        }
    } else if dz > 0.0 {
        0
    } else {
        2
    }
}

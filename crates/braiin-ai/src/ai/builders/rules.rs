//! The builders' rules beside the choice: how many defence towers the rule wants and where a tower
//! goes (a tower is an action; the rule's choice builds one while fewer stand than it wants), and
//! energy converters, which are no action: they answer a condition the state does not see (energy
//! going to waste while metal is short).

use super::*;

/// A tower is offered at most this many beyond what the rule wants.
pub(super) const EXTRA_DEFENCES: usize = 4;
/// Energy converters are built only while the energy store is at least this full...
const CONVERT_ENERGY_FULL: f64 = 0.9;
/// ...the metal store at most this full...
const CONVERT_METAL_SHORT: f64 = 0.2;
/// ...and the spare energy income would keep this share of one more converter's capacity busy.
/// A converter costs next to no metal (BA's 1) and its energy comes from a store that is full
/// anyway: at 80% a BA store stood full for minutes with 50 a second to spare and the metal store
/// empty.
const CONVERT_SPARE_SHARE: f32 = 0.3;

/// Whether the economy has spare energy for one more converter of `capacity` energy per second:
/// the energy store nearly full, metal short, and the income beyond what is used (less what the
/// converters under construction will take) covering most of its capacity.
pub(super) fn spare_energy_for(
    metal: &ResourceState,
    energy: &ResourceState,
    capacity: f32,
    planned: f32,
) -> bool {
    let spare = energy.income - energy.usage - planned;
    fullness(energy) >= CONVERT_ENERGY_FULL
        && fullness(metal) <= CONVERT_METAL_SHORT
        && spare >= capacity * CONVERT_SPARE_SHARE
}

/// Whether more energy would be more metal: metal short, converters of ours standing, and the
/// energy store below the level at which they are all busy (from there another converter is
/// wanted, not energy). A game that runs its converters by the store's level (BA turns energy
/// above 75% of the store into metal) holds the store there, and with BA's stores of 1,400 and
/// more that reads as full (see [`fullness`]), so energy was not offered: the construction units
/// helped a lab that the empty metal store held back, while a wind generator (37 metal; wind 8–22
/// on our land map, 70 energy a metal) pays for itself in metal in about three minutes. The level
/// is the share of the team's own storage.
pub(super) fn energy_becomes_metal(
    world: &World,
    metal: &ResourceState,
    energy: &ResourceState,
) -> bool {
    let energy_share = f64::from(energy.current) / f64::from(energy.storage.max(1.0));
    world.count_finished(Role::Converter) > 0
        && fullness(metal) <= CONVERT_METAL_SHORT
        && energy_share < CONVERT_ENERGY_FULL
}

/// Whether the energy store and income carry `builder`'s build of `target` at full speed: what is
/// stored plus what comes in over the build time covers its energy cost. A build the store
/// cannot carry starves, and with it every other consumer, until it is done.
pub(super) fn energy_carries_build(
    world: &World,
    builder: UnitDefId,
    target: UnitDefId,
    energy: &ResourceState,
) -> bool {
    let (Some(b), Some(t)) = (world.catalog.def(builder), world.catalog.def(target)) else {
        return true;
    };
    if b.worker_time <= 0.0 {
        return true;
    }
    let seconds = t.build_time / b.worker_time;
    energy.current + energy.income.max(0.0) * seconds >= t.energy_cost
}

impl Builders {
    /// Towers wanted now: none before enemies were seen, then one per three factories and
    /// extractors.
    pub(super) fn defences_wanted(&self, world: &World) -> usize {
        if world.enemies_seen == 0 {
            return 0;
        }
        let base = world.base();
        let raiders = world
            .enemies
            .values()
            .filter(|e| e.pos.distance_2d(base) < RAID_DEFENCE_RADIUS && world.is_mobile(e))
            .count();
        (world.count_finished(Role::Factory) + world.count_finished(Role::MetalExtractor))
            .div_ceil(3)
            + (raiders / 3).min(MAX_RAID_DEFENCES)
    }

    /// Towers we have or have ordered.
    pub(super) fn defences_had(&self, world: &World) -> usize {
        let planned = self
            .agents
            .values()
            .filter(|a| {
                a.task
                    .as_ref()
                    .is_some_and(|t| t.kind == TaskKind::Action(BuildAction::Defence))
            })
            .count();
        world.count_finished(Role::Defence) + planned
    }

    /// Which tower `builder` would build and where, if a tower may be built at all: once enemies
    /// were seen, and never more than [`EXTRA_DEFENCES`] beyond what the rule wants.
    pub(super) fn defence_plan(
        &self,
        game: &dyn Game,
        world: &World,
        builder: UnitId,
    ) -> Result<(UnitDefId, Pos), String> {
        if world.enemies_seen == 0 {
            return Err("no enemy seen yet".into());
        }
        let have = self.defences_had(world);
        if have >= self.defences_wanted(world) + EXTRA_DEFENCES {
            return Err(format!("{have} towers are enough"));
        }
        let Some(def) = world.own.get(&builder).map(|u| u.def) else {
            return Err("not our unit".into());
        };
        // Once enemy aircraft were seen, every third tower shoots at them.
        let anti_air_towers = world
            .own
            .values()
            .filter(|u| {
                world.catalog.role(u.def) == Role::Defence
                    && world.catalog.def(u.def).is_some_and(|d| d.is_anti_air())
            })
            .count();
        let anti_air = world.enemy_aircraft_seen > 0 && anti_air_towers * 3 < have + 1;
        let (metal, _) = economy(game);
        let tower = [anti_air, false]
            .into_iter()
            .flat_map(|aa| world.catalog.defence_candidates(def, aa))
            .find(|&t| build_choice::affordable(world, t, &metal))
            .ok_or_else(|| "no affordable tower".to_string())?;
        let me = game.unit(builder).ok_or_else(|| "unit gone".to_string())?;
        // The factory or extractor with the fewest towers by it, the nearest to this builder first.
        let towers: Vec<Pos> = world
            .own_positions(game, Role::Defence)
            .into_iter()
            .chain(
                self.agents
                    .values()
                    .filter_map(|a| a.task.as_ref())
                    .filter(|t| t.kind == TaskKind::Action(BuildAction::Defence))
                    .map(|t| t.site),
            )
            .collect();
        let cover = |p: &Pos| {
            towers
                .iter()
                .filter(|t| t.distance_2d(*p) <= DEFENDED_RADIUS)
                .count()
        };
        let mut anchors: Vec<(usize, Pos)> = world
            .own_positions(game, Role::Factory)
            .into_iter()
            .chain(world.own_positions(game, Role::MetalExtractor))
            .filter(|p| {
                world.catalog.role(def) != Role::Commander
                    || p.distance_2d(world.base()) <= COMMANDER_RANGE
            })
            .map(|p| (cover(&p), p))
            .collect();
        anchors.sort_by(|a, b| {
            a.0.cmp(&b.0)
                .then(a.1.distance_2d(me.pos).total_cmp(&b.1.distance_2d(me.pos)))
        });
        // In front of the anchor, towards where the enemy comes from.
        anchors
            .into_iter()
            .take(3)
            .find_map(|(_, anchor)| {
                let near = step_towards(anchor, world.enemy_start_guess, 120.0);
                find_clear_site(game, world, tower, near, 200.0)
                    .filter(|p| !self.recently_failed(*p))
            })
            .map(|site| (tower, site))
            .ok_or_else(|| "no site for a tower".to_string())
    }

    /// Start an energy converter with `builder` when energy goes to waste while metal is short;
    /// true if an order went out.
    pub(super) fn convert(
        &mut self,
        game: &mut dyn Game,
        world: &World,
        builder: UnitId,
        frame: i32,
    ) -> bool {
        let Some(def) = world.own.get(&builder).map(|u| u.def) else {
            return false;
        };
        let depth = world.terrain.usable_depth_near_base();
        let Some(converter) = world
            .catalog
            .converter_candidates(def, depth)
            .into_iter()
            .next()
        else {
            return false;
        };
        let capacity = world
            .catalog
            .def(converter)
            .map_or(0.0, |d| d.converts_energy);
        let planned: f32 = self
            .agents
            .values()
            .filter_map(|a| a.task.as_ref())
            .filter(|t| t.kind == TaskKind::Converter)
            .filter_map(|t| world.catalog.def(t.def))
            .map(|d| d.converts_energy)
            .sum();
        let (metal, energy) = economy(game);
        if !spare_energy_for(&metal, &energy, capacity, planned) {
            return false;
        }
        let Some(me) = game.unit(builder) else {
            return false;
        };
        // Converters are fragile and explode: at the base, away from the factories' lanes.
        let near = towards(world.base(), me.pos, 0.3);
        let Some(site) = find_clear_site(game, world, converter, near, 600.0)
            .filter(|p| !self.recently_failed(*p))
        else {
            return false;
        };
        let task = (converter, site);
        if !self.start_build(game, world, builder, TaskKind::Converter, task, frame) {
            return false;
        }
        // A rule's task is no learning step.
        let a = self.agents.get_mut(&builder).expect("agent");
        a.agent.abandon_if_pending();
        self.converters_started += 1;
        true
    }
}

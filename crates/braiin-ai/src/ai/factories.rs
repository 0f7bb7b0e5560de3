//! Factories: keep every finished factory producing. The rule for construction units: a factory
//! builds one when we have fewer mobile builders than `4 + 2 × factories` (at most
//! [`MAX_BUILDERS`]) and the factories have made no more than [`FREE_CONSTRUCTORS`] construction
//! units beyond one for every [`COMBAT_PER_CONSTRUCTOR`] combat units (one for every combat unit
//! while no fewer metal spots on our side are open than we have builders); otherwise it builds the best
//! combat unit it can (damage and health per cost). Metal at hand does not gate it: when metal is
//! short, more builders (and their extractors) are what lifts the economy. The ratio keeps an army
//! coming when raiders kill builders as fast as they are replaced. While enemy units are in sight
//! near the base, factories make combat units only (unless fewer than three builders are left),
//! and so they do for [`OUT_OF_WORK_FRAMES`] after a construction unit found nothing to build.

use super::catalog::Role;
use super::manager::{every, Context, Every, Manager};
use super::world::World;
use crate::game::{Game, Order, UnitDefId, UnitId};
use std::collections::BTreeMap;

/// More mobile builders than this are never produced.
pub const MAX_BUILDERS: usize = 12;
/// Construction units the factories may make before any combat unit (few: an army early keeps
/// raiders off the builders).
pub const FREE_CONSTRUCTORS: u32 = 3;
/// Advanced (tech-2) constructors wanted from a factory that makes them, whatever the count of
/// builders.
pub const ADVANCED_CONSTRUCTORS: usize = 2;
/// Beyond the free ones, one construction unit per this many combat units.
pub const COMBAT_PER_CONSTRUCTOR: u32 = 2;
/// Enemy units this close to the base make the factories build combat units only.
const RAID_RADIUS: f32 = 1200.0;
/// Under a raid, construction units are still made while there are fewer builders than this.
const MIN_BUILDERS_UNDER_RAID: usize = 3;
/// After a construction unit found nothing to build, no more are made for this long (in BA
/// against KAIK, from minute 7 up to eight builders at a time found no free, unthreatened metal
/// spot, and the factories went on making one constructor per combat unit).
pub const OUT_OF_WORK_FRAMES: i32 = 30 * 60;
/// A production order with nothing started after this many frames is sent again.
const ORDER_TIMEOUT: i32 = 30 * 45;

/// What a factory is doing, as far as we know. Orders are asynchronous: an order counts from the
/// frame it was sent until the unit it started appears.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Production {
    Idle,
    Ordered { sent_frame: i32 },
    Building { unit: UnitId },
}

#[derive(Default)]
pub struct Factories {
    /// Our finished factories and what each was last told to build.
    busy: BTreeMap<UnitId, Production>,
    pub built: BTreeMap<UnitDefId, u32>,
    constructors_built: u32,
    combat_built: u32,
    /// Factory-seconds with nothing in production.
    pub idle_seconds: u64,
    /// The last frame a construction unit found nothing to build (from the builders).
    pub builders_out_of_work_at: Option<i32>,
}

impl Factories {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn count(&self) -> usize {
        self.busy.len()
    }

    /// What a factory should build next, by the rule in the module docs.
    pub fn next_unit(&self, game: &dyn Game, world: &World, factory: UnitId) -> Option<UnitDefId> {
        let def = world.own.get(&factory)?.def;
        let builders = world.mobile_builders().len();
        let wanted_builders = (4 + 2 * self.busy.len().max(1)).min(MAX_BUILDERS);
        let constructor = world.catalog.best_constructor(def);
        let raided = world.enemies.values().any(|e| {
            e.visible && e.pos.distance_2d(world.base()) < RAID_RADIUS && world.is_mobile(e)
        });
        // Open metal spots on our side are income waiting for a builder: while no fewer are open
        // than we have builders, one constructor per combat unit (in BA against KAIK, a base that
        // kept to one per two stayed at 4 builders and 5 extractors for 6 minutes while KAIK took
        // 16 spots; with no ratio at all while spots were open, the world's attacker won more).
        let expanding = world.open_spots_on_our_side(game) + 1 > builders;
        let per_constructor = if expanding { 1 } else { COMBAT_PER_CONSTRUCTOR };
        let constructors_allowed = FREE_CONSTRUCTORS + self.combat_built / per_constructor;
        let out_of_work = self
            .builders_out_of_work_at
            .is_some_and(|f| world.frame - f < OUT_OF_WORK_FRAMES);
        if builders < wanted_builders
            && (!(raided || out_of_work) || builders < MIN_BUILDERS_UNDER_RAID)
            && self.constructors_built < constructors_allowed
            && constructor.is_some()
        {
            return constructor;
        }
        if let Some(c) = constructor.filter(|&c| world.catalog.is_advanced_constructor(c)) {
            let advanced = world
                .own
                .values()
                .filter(|u| world.catalog.is_advanced_constructor(u.def))
                .count();
            if advanced < ADVANCED_CONSTRUCTORS && !raided {
                return Some(c);
            }
        }
        self.next_combat(world, def).or(constructor)
    }

    /// The combat unit a factory of type `def` makes next: its mix (see `Catalog::combat_mix`) in
    /// rotation, the unit furthest below its share of what was built so far.
    fn next_combat(&self, world: &World, def: UnitDefId) -> Option<UnitDefId> {
        let mix = world.catalog.combat_mix(def, world.enemy_aircraft_seen > 0);
        mix.iter()
            .map(|&(u, share)| {
                let built = self.built.get(&u).copied().unwrap_or(0) as f32;
                (u, (built + 1.0) / share.max(1e-3))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
            .map(|(u, _)| u)
            .or_else(|| world.catalog.best_combat(def))
    }

    fn produce(&mut self, game: &mut dyn Game, world: &World, factory: UnitId) {
        let Some(next) = self.next_unit(game, world, factory) else {
            log::debug!("factory {factory}: idle, it makes neither combat nor construction units");
            return;
        };
        let Some(me) = game.unit(factory) else {
            return;
        };
        match game.order(
            factory,
            Order::Build {
                def: next,
                pos: me.pos,
                facing: 0,
            },
        ) {
            Ok(()) => {
                log::debug!(
                    "factory {factory}: building {}",
                    world.catalog.def(next).map_or("?", |d| d.name.as_str())
                );
                self.busy.insert(
                    factory,
                    Production::Ordered {
                        sent_frame: game.frame(),
                    },
                );
            }
            Err(e) => log::warn!("factory {factory}: production order refused: {e}"),
        }
    }
}

/// Factories whose production may have stalled are checked once a second, on frame 20.
const STALL_CHECK: Every = every(30, 20);

impl Manager for Factories {
    fn on_unit_finished(&mut self, ctx: &mut Context, unit: UnitId) {
        let (game, world) = (&mut *ctx.game, ctx.world);
        if world.role_of(unit) == Some(Role::Factory) {
            self.busy.insert(unit, Production::Idle);
            self.produce(game, world, unit);
            return;
        }
        // A unit of ours came out of a factory: that factory is free for the next one.
        let from = world.own.get(&unit).and_then(|u| u.builder);
        if let Some(f) = from {
            if self.busy.get(&f) == Some(&Production::Building { unit }) {
                self.busy.insert(f, Production::Idle);
                self.produce(game, world, f);
            }
        }
    }

    fn on_unit_idle(&mut self, ctx: &mut Context, unit: UnitId) {
        let (game, world) = (&mut *ctx.game, ctx.world);
        let Some(&production) = self.busy.get(&unit) else {
            return;
        };
        let waiting = match production {
            Production::Ordered { sent_frame } => game.frame() - sent_frame < 15,
            Production::Building { unit: u } => world.own.contains_key(&u),
            Production::Idle => false,
        };
        if !waiting {
            self.produce(game, world, unit);
        }
    }

    fn on_unit_created(&mut self, ctx: &mut Context, unit: UnitId, builder: Option<UnitId>) {
        let Some(factory) = builder.filter(|f| self.busy.contains_key(f)) else {
            return;
        };
        let world = ctx.world;
        if let Some(def) = world.own.get(&unit).map(|u| u.def) {
            *self.built.entry(def).or_default() += 1;
            match world.catalog.role(def) {
                Role::MobileBuilder => self.constructors_built += 1,
                Role::Combat => self.combat_built += 1,
                _ => {}
            }
        }
        self.busy.insert(factory, Production::Building { unit });
    }

    fn on_unit_destroyed(&mut self, _ctx: &mut Context, unit: UnitId, _attacker: Option<UnitId>) {
        self.busy.remove(&unit);
    }

    fn on_update(&mut self, ctx: &mut Context, frame: i32) {
        if !STALL_CHECK.due(frame) {
            return;
        }
        let (game, world) = (&mut *ctx.game, ctx.world);
        let stuck: Vec<UnitId> = self
            .busy
            .iter()
            .filter(|(_, p)| match **p {
                Production::Idle => true,
                Production::Ordered { sent_frame } => frame - sent_frame > ORDER_TIMEOUT,
                // Finished (its event missed) or gone: the factory is free.
                Production::Building { unit } => world.own.get(&unit).map_or(true, |u| u.finished),
            })
            .map(|(&f, _)| f)
            .collect();
        self.idle_seconds += stuck.len() as u64;
        for f in stuck {
            self.produce(game, world, f);
        }
    }
}

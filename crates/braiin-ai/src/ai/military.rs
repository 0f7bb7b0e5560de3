//! The army: finished combat units gather at a rally point in front of the base; once the forming
//! group is big enough it becomes an attack group with a target. Targets come from the
//! [`TargetSelector`]: the AI uses the learned chapter-5 selector
//! ([`super::targeting::LearnedSelector`]); [`NearestValuable`] is the simple rule it falls back
//! on. A group whose position the threat map shows the enemy superior at retreats to the rally
//! point and rejoins the forming group. Enemies inside the base are fought by the forming group; the
//! commander is pulled back when the enemy is superior where it stands (or when it is hurt and
//! threatened) to the best covered tower of the base, the attack groups are called home when the
//! enemy is superior at the commander, and it helps defend when we are the stronger side there.

use super::catalog::Role;
use super::manager::{every, Context, Every, Manager};
use super::targeting::{group_level, Query, Target, TargetSelector};
use super::threat::{Side, ThreatLevel, ThreatMap};
use super::world::World;
use crate::game::{Event, Game, Order, Pos, UnitDefId, UnitId};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Attacking,
    Retreating,
}

struct Group {
    units: Vec<UnitId>,
    mode: Mode,
    target: Option<Target>,
    /// When the current target was chosen.
    target_frame: i32,
    last_order: i32,
}

/// The commander's manual-fire weapon is considered this often (it reloads in about a second).
const MANUAL_FIRE: Every = every(15, 5);
/// It is fired only while the energy store holds at least this much (a shot costs energy: 500 in
/// Balanced Annihilation), so the economy is not stalled for it.
const MANUAL_FIRE_ENERGY: f32 = 800.0;

/// Frames between two military rounds.
/// The military decides once a round, on frame 10 of it.
const ROUND: Every = every(60, 10);
/// More attack groups than this are not formed; new units reinforce the smallest.
const MAX_GROUPS: usize = 2;
/// Attack groups never wait for more units than this.
const MAX_ATTACK_SIZE: usize = 40;
/// When each attack group's size, place and target are written to the debug log.
const GROUP_REPORT: Every = every(900, 10);
/// An attack group gives up a place it was sent to after this many frames on its way.
const PLACE_TARGET_FRAMES: i32 = 30 * 150;
/// A group whose centre is this close to its target has reached it (elmos).
const TARGET_REACHED: f32 = 300.0;
/// Enemies this close to the base are defended against.
const BASE_RADIUS: f32 = 800.0;
/// The forming group goes out after an enemy on our side of the map with at least this many units.
const MIN_SORTIE: usize = 2;
/// An enemy building out of sight is still gone after until this long (frames) after it was last
/// seen.
const BUILDING_SIGHTING_FRAMES: i32 = 30 * 60;
/// Below this share of its health the commander leaves any fight and joins none.
const COMMANDER_HURT: f32 = 0.5;
/// A hit on the commander is looked at at once, but not more often than this (frames).
const COMMANDER_CHECK_FRAMES: i32 = 15;

pub struct Military {
    selector: Box<dyn TargetSelector>,
    forming: Vec<UnitId>,
    groups: Vec<Group>,
    /// Units a forming group needs before it attacks; grows when a group has to retreat.
    pub attack_size: usize,
    /// The commander is held back (retreating or defending) until this frame.
    commander_held_until: i32,
    /// The commander is retreating until this frame (no shot may stop it).
    commander_retreating_until: i32,
    /// When the commander's danger was last weighed.
    commander_checked: i32,
    pub attacks_started: u32,
    pub retreats: u32,
    /// Times the commander was sent back out of danger (not counting the orders that kept it
    /// going while it still was).
    pub commander_retreats: u32,
    /// Times the attack groups were called home to save the commander, and the last frame.
    pub recalls: u32,
    recalled_at: i32,
    /// Combat units lost: [forming, by units; forming, by buildings; in groups, by units; in
    /// groups, by buildings].
    pub losses: [u32; 4],
    /// The forming group was sent out of the base after an enemy on our side of the map.
    forming_away: bool,
    /// Times the forming group went out after an enemy on our side of the map.
    pub sorties: u32,
}

impl Military {
    pub fn new(selector: Box<dyn TargetSelector>) -> Self {
        Military {
            selector,
            forming: Vec::new(),
            groups: Vec::new(),
            attack_size: 6,
            commander_held_until: 0,
            commander_retreating_until: 0,
            commander_checked: 0,
            attacks_started: 0,
            retreats: 0,
            commander_retreats: 0,
            recalls: 0,
            recalled_at: -RECALL_INTERVAL,
            losses: [0; 4],
            forming_away: false,
            sorties: 0,
        }
    }

    /// Swap in another target selector (e.g. the learned one once loaded).
    pub fn set_selector(&mut self, selector: Box<dyn TargetSelector>) {
        self.selector = selector;
    }

    pub fn selector(&self) -> &dyn TargetSelector {
        self.selector.as_ref()
    }

    pub fn group_count(&self) -> usize {
        self.groups.len()
    }

    /// Units in attack groups (attacking or retreating).
    pub fn grouped(&self) -> usize {
        self.groups.iter().map(|g| g.units.len()).sum()
    }

    /// Where new units gather: a fifth of the way from the base to the map centre.
    pub fn rally_point(world: &World) -> Pos {
        let b = world.base();
        let c = Pos::new(world.map.width / 2.0, b.y, world.map.height / 2.0);
        Pos::new(b.x + (c.x - b.x) * 0.2, b.y, b.z + (c.z - b.z) * 0.2)
    }

    /// Whether the commander is held by the military this frame (the builders leave it alone).
    pub fn holds_commander(&self, frame: i32) -> bool {
        frame < self.commander_held_until
    }

    fn round(&mut self, game: &mut dyn Game, world: &World, threat: &ThreatMap, frame: i32) {
        self.forming.retain(|u| world.own.contains_key(u));
        self.defend_base(game, world, threat, frame);
        // A full forming group reinforces an attacking group that has shrunk below full size, or
        // the smallest one when there are already enough groups: fewer, bigger groups win fights.
        let attacking = self
            .groups
            .iter()
            .filter(|g| g.mode == Mode::Attacking && g.target.is_some())
            .count();
        let attack_size = self.attack_size;
        let weakest = self
            .groups
            .iter_mut()
            .filter(|g| g.mode == Mode::Attacking && g.target.is_some())
            .filter(|g| g.units.len() < attack_size || attacking >= MAX_GROUPS)
            .min_by_key(|g| g.units.len());
        if let (true, Some(g)) = (self.forming.len() >= self.attack_size, weakest) {
            g.units.append(&mut self.forming);
            g.last_order = 0;
        } else if self.forming.len() >= self.attack_size {
            self.groups.push(Group {
                units: std::mem::take(&mut self.forming),
                mode: Mode::Attacking,
                target: None,
                target_frame: 0,
                last_order: 0,
            });
            self.attacks_started += 1;
            log::info!("attack group {} formed", self.attacks_started);
        }
        let rally = Self::rally_point(world);
        let mut merged = Vec::new();
        for g in &mut self.groups {
            g.units.retain(|u| world.own.contains_key(u));
            let centre_now = centroid(game, &g.units);
            if GROUP_REPORT.due(frame) {
                log_group(world, g, centre_now);
            }
            let Some(centre) = centre_now else {
                if g.units.is_empty() {
                    // Wiped out: its attack is over, and the next one waits for more units.
                    if let Some(t) = g.target.take() {
                        self.selector.attack_ended(game, &t, false);
                    }
                    if g.mode == Mode::Attacking {
                        self.attack_size = grown(self.attack_size);
                    }
                }
                continue;
            };
            match g.mode {
                Mode::Attacking => {
                    if g.units.len() < (self.attack_size / 3).max(2) {
                        // Too few to fight on: back to the forming group. The attack was too
                        // small for what it met (groups fight on until they are ground down when
                        // the enemy is out of sight), so the next one waits for more units.
                        g.mode = Mode::Retreating;
                        self.attack_size = grown(self.attack_size);
                        if let Some(t) = g.target.take() {
                            self.selector.attack_ended(game, &t, false);
                        }
                        g.last_order = 0;
                        continue;
                    }
                    if group_level(world, threat, &g.units, centre) == ThreatLevel::Inferior {
                        g.mode = Mode::Retreating;
                        if let Some(t) = g.target.take() {
                            self.selector.attack_ended(game, &t, false);
                        }
                        self.retreats += 1;
                        self.attack_size = grown(self.attack_size);
                        for &u in &g.units {
                            let _ = game.order(u, Order::Move(rally));
                        }
                        continue;
                    }
                    // A place is done with once the group is there, or once it has been on its way
                    // too long (a unit that cannot get there keeps the group's centre away).
                    let gone = g.target.is_some_and(|t| match t.unit {
                        // An enemy the group stands at and does not see is not there (dead
                        // unseen, or moved on).
                        Some(id) => !world.enemies.get(&id).is_some_and(|e| {
                            e.visible || centre.distance_2d(e.pos) >= TARGET_REACHED
                        }),
                        None => {
                            centre.distance_2d(t.pos) < TARGET_REACHED
                                || frame - g.target_frame > PLACE_TARGET_FRAMES
                        }
                    });
                    if gone {
                        g.target = None;
                    }
                    if g.target.is_none() {
                        g.target = self
                            .selector
                            .select(&Query::new(game, world, threat, &g.units, centre));
                        g.target_frame = frame;
                        g.last_order = 0;
                        if g.target.is_none() {
                            // Too weak for anything known: regroup with the next units.
                            g.mode = Mode::Retreating;
                            self.attack_size = grown(self.attack_size);
                            continue;
                        }
                    }
                    if let Some(t) = g.target {
                        // The target may have moved; orders are refreshed every ten seconds.
                        let pos = t
                            .unit
                            .and_then(|id| world.enemies.get(&id))
                            .map(|e| e.pos)
                            .unwrap_or(t.pos);
                        if frame - g.last_order >= 300 {
                            for &u in &g.units {
                                let _ = game.order(u, Order::Fight(pos));
                            }
                            g.last_order = frame;
                        }
                    }
                }
                Mode::Retreating => {
                    if centre.distance_2d(rally) < 400.0 || frame - g.last_order > 30 * 60 {
                        merged.append(&mut g.units);
                    } else if frame - g.last_order >= 300 {
                        for &u in &g.units {
                            let _ = game.order(u, Order::Move(rally));
                        }
                        g.last_order = frame;
                    }
                }
            }
        }
        self.forming.extend(merged);
        self.groups.retain(|g| !g.units.is_empty());
    }

    /// Enemies near the base: the forming group fights them; the commander retreats if it is in
    /// danger and joins the fight where we are stronger.
    fn defend_base(&mut self, game: &mut dyn Game, world: &World, threat: &ThreatMap, frame: i32) {
        let base = world.base();
        // Mobile intruders only: a tower the enemy put up nearby is an attack target, and units
        // sent at it one by one as they come out of the factory would only feed it.
        let intruder = world
            .enemies
            .values()
            .filter(|e| e.visible && e.pos.distance_2d(base) < BASE_RADIUS && world.is_mobile(e))
            .min_by(|a, b| a.pos.distance_2d(base).total_cmp(&b.pos.distance_2d(base)))
            .map(|e| e.pos);
        if let Some(at) = intruder {
            if group_level(world, threat, &self.forming, at) != ThreatLevel::Inferior {
                for &u in &self.forming {
                    let _ = game.order(u, Order::Fight(at));
                }
            }
        } else {
            self.defend_territory(game, world, threat, frame);
        }
        self.guard_commander(game, world, threat, frame, intruder);
    }

    /// With no intruder in the base, the forming group goes after the enemy nearest our base on
    /// our side of the map, where it is the stronger side: a raider at our extractors, or an
    /// extractor or other building (not a tower) the enemy put on our spots. In BA against KAIK's
    /// vehicles the waiting group stood at the rally point while raiders took our extractors from
    /// 9 to 4 and KAIK's income grew to twice ours. Back to the rally point when there is none.
    fn defend_territory(
        &mut self,
        game: &mut dyn Game,
        world: &World,
        threat: &ThreatMap,
        frame: i32,
    ) {
        let base = world.base();
        let intruder = world
            .enemies
            .values()
            .filter(|e| world.on_our_side(e.pos))
            .filter(|e| {
                // Only what the group can walk up to and hit: not aircraft, not ships or anything
                // else in deep water, not an unknown radar blip (often an aircraft).
                let Some(def) = e.def.and_then(|d| world.catalog.def(d)) else {
                    return false;
                };
                if def.can_fly || def.min_water_depth > 0.0 {
                    false
                } else if def.can_move {
                    e.visible
                } else {
                    let tower = def.dps() > 0.0;
                    !tower && (e.visible || frame - e.seen_frame < BUILDING_SIGHTING_FRAMES)
                }
            })
            .map(|e| e.pos)
            .min_by(|a, b| a.distance_2d(base).total_cmp(&b.distance_2d(base)));
        let level = intruder.map(|at| group_level(world, threat, &self.forming, at));
        match (intruder, level) {
            (Some(at), Some(ThreatLevel::Superior | ThreatLevel::NoEnemyThreat))
                if self.forming.len() >= MIN_SORTIE =>
            {
                if !self.forming_away {
                    self.sorties += 1;
                    log::debug!(
                        "forming group of {} goes after an enemy on our side at ({:.0}, {:.0})",
                        self.forming.len(),
                        at.x,
                        at.z
                    );
                }
                self.forming_away = true;
                for &u in &self.forming {
                    let _ = game.order(u, Order::Fight(at));
                }
            }
            _ if self.forming_away => {
                self.forming_away = false;
                let rally = Self::rally_point(world);
                for &u in &self.forming {
                    let _ = game.order(u, Order::Move(rally));
                }
            }
            _ => {}
        }
    }

    /// The commander retreats when the enemy is superior where it stands, or when it is hurt and
    /// the enemy is there; it joins the defence where we are superior and it is not hurt. A hit
    /// on it is weighed at once (see `on_any`), not at the next round: a raid kills a commander in
    /// seconds. (Leaving out its own guns from the reading, so that it would also leave a raid
    /// only it could win once scratched, lost games in the simulator: 108 / 11 against the
    /// attacker on 128 seeds, against 118 / 4.)
    fn guard_commander(
        &mut self,
        game: &mut dyn Game,
        world: &World,
        threat: &ThreatMap,
        frame: i32,
        intruder: Option<Pos>,
    ) {
        let Some(cmd) = world.commander else {
            return;
        };
        let Some(me) = game.unit(cmd) else {
            return;
        };
        self.commander_checked = frame;
        let level = threat.compare(me.pos);
        let health = if me.max_health > 0.0 {
            me.health / me.max_health
        } else {
            1.0
        };
        let threatened = level != ThreatLevel::NoEnemyThreat;
        let in_danger = level == ThreatLevel::Inferior || (threatened && health < COMMANDER_HURT);
        if in_danger {
            // In danger: to the best defended tower of the base, or else away from the nearest
            // enemy through the base, for twenty seconds. Kbots outrun a commander, so cover
            // beats distance.
            let to = refuge(game, world, threat).unwrap_or_else(|| flee_point(world, me.pos));
            let _ = game.order(cmd, Order::Move(to));
            if frame >= self.commander_retreating_until {
                self.commander_retreats += 1;
                log::debug!(
                    "commander {cmd}: retreats to ({:.0}, {:.0}): health {:.0}/{:.0}, we are {level:?} here",
                    to.x,
                    to.z,
                    me.health,
                    me.max_health
                );
            }
            self.commander_held_until = frame + 600;
            self.commander_retreating_until = frame + 600;
            if level == ThreatLevel::Inferior && frame >= self.recalled_at + RECALL_INTERVAL {
                // Losing the commander loses the game: the attack groups come home.
                self.recalled_at = frame;
                self.recalls += 1;
                for g in &mut self.groups {
                    if g.mode == Mode::Attacking {
                        g.mode = Mode::Retreating;
                        g.last_order = 0;
                        if let Some(t) = g.target.take() {
                            self.selector.attack_ended(game, &t, false);
                        }
                    }
                }
            }
        } else if let Some(at) = intruder {
            if level == ThreatLevel::Superior
                && health >= COMMANDER_HURT
                && at.distance_2d(me.pos) < 800.0
            {
                let _ = game.order(cmd, Order::Fight(at));
                self.commander_held_until = frame + 300;
            }
        }
    }
}

/// The attack size after an attack too small for what it met: two units more, up to the cap.
fn grown(attack_size: usize) -> usize {
    (attack_size + 2).min(MAX_ATTACK_SIZE)
}

/// The tower of ours near the base where our threat most exceeds the enemy's (just behind it, on
/// the base side); `None` without such a tower.
fn refuge(game: &dyn Game, world: &World, threat: &ThreatMap) -> Option<Pos> {
    let base = world.base();
    world
        .own_positions(game, Role::Defence)
        .into_iter()
        .filter(|p| p.distance_2d(base) < BASE_RADIUS)
        .map(|p| (threat.read(Side::Own, p) - threat.read(Side::Enemy, p), p))
        .filter(|(margin, _)| *margin > 0.0)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, p)| {
            let d = p.distance_2d(base);
            if d < 1.0 {
                p
            } else {
                let t = (REFUGE_BEHIND / d).min(1.0);
                Pos::new(p.x + (base.x - p.x) * t, p.y, p.z + (base.z - p.z) * t)
            }
        })
}

/// How far behind its refuge tower the commander stands.
const REFUGE_BEHIND: f32 = 60.0;
/// Attack groups are called home at most this often (frames).
const RECALL_INTERVAL: i32 = 30 * 60;

/// Where the commander runs to: 600 elmos from the nearest visible enemy, on the far side of the
/// base, kept inside the map.
fn flee_point(world: &World, from: Pos) -> Pos {
    let base = world.base();
    let nearest = world
        .enemies
        .values()
        .filter(|e| e.visible)
        .min_by(|a, b| a.pos.distance_2d(from).total_cmp(&b.pos.distance_2d(from)));
    let Some(enemy) = nearest else {
        return base;
    };
    let (dx, dz) = (base.x - enemy.pos.x, base.z - enemy.pos.z);
    let len = (dx * dx + dz * dz).sqrt().max(1.0);
    let reach = (600.0 - enemy.pos.distance_2d(base)).max(0.0);
    let x = (base.x + dx / len * reach).clamp(64.0, (world.map.width - 64.0).max(64.0));
    let z = (base.z + dz / len * reach).clamp(64.0, (world.map.height - 64.0).max(64.0));
    Pos::new(x, base.y, z)
}

/// The commander fires its manual-fire weapon (if it has one) at the most valuable enemy ground
/// unit within its reach: one shot kills what a raid sends, and the commander is what a raid is
/// after. True if a shot was ordered.
fn manual_fire(game: &mut dyn Game, world: &World) -> bool {
    let Some(cmd) = world.commander else {
        return false;
    };
    let Some(me) = game.unit(cmd) else {
        return false;
    };
    let Some(reach) = me.def.and_then(|d| world.catalog.def(d)).and_then(|d| {
        d.weapons
            .iter()
            .filter(|w| w.manual_fire)
            .map(|w| w.range)
            .reduce(f32::max)
    }) else {
        return false;
    };
    if game
        .economy(crate::game::Resource::Energy)
        .map_or(true, |e| e.current < MANUAL_FIRE_ENERGY)
    {
        return false;
    }
    // Only where it surely reaches: the shot flies straight and the target moves.
    let reach = reach * 0.9;
    let target = world
        .enemies
        .iter()
        .filter(|(_, e)| e.visible && e.pos.distance_2d(me.pos) < reach + 300.0)
        .filter_map(|(&id, _)| game.unit(id))
        .filter(|u| u.pos.distance_2d(me.pos) <= reach)
        .filter_map(|u| {
            let def = world.catalog.def(u.def?)?;
            // Never an enemy commander: its death blast reaches further than the shot (BA's
            // 720-elmo blast of 50,000 damage against a 250-elmo gun), and under a commander-death
            // ending the two commanders gone is a lost game (seen against KAIK on lakes at 3.6 min).
            (def.can_move && !def.can_fly && !def.is_commander)
                .then_some((u.id, super::catalog::cost(def)))
        })
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
    let Some((target, _)) = target else {
        return false;
    };
    match game.order(cmd, Order::ManualFire(target)) {
        Ok(()) => {
            log::debug!("commander {cmd}: manual fire at {target}");
            true
        }
        Err(e) => {
            log::debug!("commander {cmd}: manual fire refused: {e}");
            false
        }
    }
}

/// The mean position of the units the host still shows.
fn centroid(game: &dyn Game, units: &[UnitId]) -> Option<Pos> {
    let positions: Vec<Pos> = units
        .iter()
        .filter_map(|&u| game.unit(u))
        .map(|u| u.pos)
        .collect();
    if positions.is_empty() {
        return None;
    }
    let n = positions.len() as f32;
    let (x, y, z) = positions
        .iter()
        .fold((0.0, 0.0, 0.0), |a, p| (a.0 + p.x, a.1 + p.y, a.2 + p.z));
    Some(Pos::new(x / n, y / n, z / n))
}

/// The cheapest combat type of the game, standing in for enemies seen only on radar.
pub fn radar_stand_in(world: &World) -> Option<UnitDefId> {
    world
        .catalog
        .defs()
        .values()
        .filter(|d| world.catalog.role(d.id) == Role::Combat)
        .min_by(|a, b| super::catalog::cost(a).total_cmp(&super::catalog::cost(b)))
        .map(|d| d.id)
}

impl Manager for Military {
    fn on_any(&mut self, ctx: &mut Context, event: &Event) {
        self.selector.on_event(ctx.game, event);
        // A raid kills a commander in seconds: a hit is weighed now, not at the next round.
        if let Event::UnitDamaged { unit, .. } = *event {
            let frame = ctx.game.frame();
            if Some(unit) == ctx.world.commander
                && frame >= self.commander_checked + COMMANDER_CHECK_FRAMES
            {
                self.guard_commander(ctx.game, ctx.world, ctx.threat, frame, None);
            }
        }
    }

    fn on_unit_finished(&mut self, ctx: &mut Context, unit: UnitId) {
        if ctx.world.role_of(unit) == Some(Role::Combat) {
            self.forming.push(unit);
            let _ = ctx
                .game
                .order(unit, Order::Move(Self::rally_point(ctx.world)));
        }
    }

    fn on_unit_destroyed(&mut self, ctx: &mut Context, unit: UnitId, attacker: Option<UnitId>) {
        let world = ctx.world;
        let by_building = attacker
            .and_then(|a| world.enemies.get(&a))
            .is_some_and(|e| world.is_building(e));
        let at_home = self.forming.contains(&unit);
        if at_home || self.groups.iter().any(|g| g.units.contains(&unit)) {
            self.losses[usize::from(!at_home) * 2 + usize::from(by_building)] += 1;
        }
        self.forming.retain(|&u| u != unit);
        for g in &mut self.groups {
            g.units.retain(|&u| u != unit);
        }
    }

    fn on_enemy_destroyed(&mut self, ctx: &mut Context, enemy: UnitId, _attacker: Option<UnitId>) {
        for g in &mut self.groups {
            if let Some(t) = g.target.filter(|t| t.unit == Some(enemy)) {
                self.selector.attack_ended(ctx.game, &t, true);
                g.target = None;
            }
        }
    }

    fn on_update(&mut self, ctx: &mut Context, frame: i32) {
        if ROUND.due(frame) {
            self.round(ctx.game, ctx.world, ctx.threat, frame);
        }
        if MANUAL_FIRE.due(frame) && frame >= self.commander_retreating_until {
            manual_fire(ctx.game, ctx.world);
        }
    }
}

/// Debug log: where a group is and what it goes for (the target's role, whether we see it now,
/// and how long ago we last did), so a game where the army stalls can be read from the log.
fn log_group(world: &World, g: &Group, centre: Option<Pos>) {
    if !log::log_enabled!(log::Level::Debug) {
        return;
    }
    let known = g
        .target
        .and_then(|t| t.unit)
        .and_then(|id| world.enemies.get(&id))
        .map(|e| {
            format!(
                "{:?}, {}, seen {} s ago",
                e.def.map(|d| world.catalog.role(d)),
                if e.visible {
                    "in sight"
                } else {
                    "out of sight"
                },
                (world.frame - e.seen_frame) / 30
            )
        });
    log::debug!(
        "attack group of {}: {:?} at {:?}, target {:?} ({})",
        g.units.len(),
        g.mode,
        centre.map(|c| (c.x.round(), c.z.round())),
        g.target.map(|t| (t.unit, t.pos.x.round(), t.pos.z.round())),
        known.unwrap_or_else(|| "a place, or no longer known".into())
    );
}

#[cfg(test)]
mod tests {
    use crate::ai::catalog::tests::{ba, ba_defs};
    use crate::ai::fake::FakeGame;
    use crate::ai::Ai;
    use crate::game::{Event, Order, Pos, UnitId};

    /// A BA-like game with no metal spots and our commander at (500, 500); the AI started (no
    /// exploration), no frame run yet. Returns the game, the AI and the commander.
    fn started_with_commander() -> (FakeGame, Ai, UnitId) {
        let mut game = FakeGame::new(ba_defs());
        game.options.insert("epsilon".into(), "0".into());
        game.map.metal_spots.clear();
        let cmd = game.spawn(ba::COMMANDER, Pos::new(500.0, 0.0, 500.0), 0);
        let mut ai = Ai::new();
        ai.handle_event(&mut game, &Event::Init { team: 0 });
        (game, ai, cmd)
    }

    /// `n` finished assault units of ours in a row from `at`, the AI told they are finished.
    fn finished_assault_units(game: &mut FakeGame, ai: &mut Ai, n: usize, at: Pos) -> Vec<UnitId> {
        let army: Vec<UnitId> = (0..n)
            .map(|i| game.spawn(ba::ASSAULT, Pos::new(at.x + 10.0 * i as f32, 0.0, at.z), 0))
            .collect();
        for &unit in &army {
            ai.handle_event(game, &Event::UnitFinished { unit });
        }
        army
    }

    /// A BA-like game: our commander at (500, 500) and an enemy raider `raider_at` elmos from it,
    /// in sight; the AI started, no frame run yet. Returns the game, the AI, the commander and the
    /// raider.
    fn commander_and_raider(raider_at: f32) -> (FakeGame, Ai, UnitId, UnitId) {
        let (mut game, mut ai, cmd) = started_with_commander();
        let raider: UnitId = game.spawn(ba::RAIDER, Pos::new(500.0 + raider_at, 0.0, 500.0), 1);
        ai.handle_event(&mut game, &Event::EnemyEnterLos { enemy: raider });
        (game, ai, cmd, raider)
    }

    /// The orders given to the commander in the first second, our energy store holding `energy`.
    fn commander_orders(raider_at: f32, energy: f32) -> Vec<Order> {
        let (mut game, mut ai, cmd, _) = commander_and_raider(raider_at);
        game.energy.current = energy;
        game.run_to(&mut ai, 30);
        game.orders
            .iter()
            .filter(|(u, _)| *u == cmd)
            .map(|(_, o)| o.clone())
            .collect()
    }

    #[test]
    fn a_hurt_commander_retreats_from_a_raider_and_it_is_counted() {
        let (mut game, mut ai, cmd, _) = commander_and_raider(200.0);
        game.run_to(&mut ai, 70);
        assert_eq!(
            ai.military().expect("started").commander_retreats,
            0,
            "unhurt, it stands"
        );
        let me = game.own.get_mut(&cmd).expect("the commander");
        me.health = 0.3 * me.max_health;
        game.run_to(&mut ai, 200);
        assert_eq!(
            ai.military().expect("started").commander_retreats,
            1,
            "one retreat, however many orders"
        );
        let fled = game.orders.iter().any(|(u, o)| {
            *u == cmd && matches!(o, Order::Move(to) if to.distance_2d(Pos::new(700.0, 0.0, 500.0)) > 200.0)
        });
        assert!(fled, "{:?}", game.orders);
    }

    #[test]
    fn a_hit_that_leaves_the_commander_hurt_sends_it_back_at_once() {
        let (mut game, mut ai, cmd, raider) = commander_and_raider(200.0);
        game.run_to(&mut ai, 90);
        let retreats = |ai: &Ai| ai.military().expect("started").commander_retreats;
        assert_eq!(retreats(&ai), 0, "unhurt, it fights the raider");
        // Frame 90: the next round is at frame 130; the hit is weighed now.
        let me = game.own.get_mut(&cmd).expect("the commander");
        me.health = 0.45 * me.max_health;
        ai.handle_event(
            &mut game,
            &Event::UnitDamaged {
                unit: cmd,
                attacker: Some(raider),
                damage: 100.0,
            },
        );
        assert_eq!(retreats(&ai), 1);
    }

    #[test]
    fn the_next_attack_waits_for_more_units_after_a_group_is_wiped_out() {
        let (mut game, mut ai, _) = started_with_commander();
        let size = |ai: &Ai| ai.military().expect("started").attack_size;
        let first = size(&ai);
        let army = finished_assault_units(&mut game, &mut ai, first, Pos::new(600.0, 0.0, 600.0));
        game.run_to(&mut ai, 75);
        assert_eq!(ai.military().expect("started").attacks_started, 1);
        assert_eq!(size(&ai), first, "formed, not yet lost");
        for &unit in &army {
            game.own.remove(&unit);
            ai.handle_event(
                &mut game,
                &Event::UnitDestroyed {
                    unit,
                    attacker: None,
                },
            );
        }
        game.run_to(&mut ai, 140);
        assert_eq!(size(&ai), first + 2);
    }

    /// Our commander at (500, 500), three finished assault units waiting near the rally point and
    /// an enemy `enemy` (a unit def of `ba`) seen at `at`; no frame run yet. Returns the game, the
    /// AI, our waiting units and the enemy.
    fn waiting_group_and_enemy(enemy: i32, at: Pos) -> (FakeGame, Ai, Vec<UnitId>, UnitId) {
        let (mut game, mut ai, _) = started_with_commander();
        let army = finished_assault_units(&mut game, &mut ai, 3, Pos::new(1000.0, 0.0, 1000.0));
        let enemy = game.spawn(enemy, at, 1);
        ai.handle_event(&mut game, &Event::EnemyEnterLos { enemy });
        (game, ai, army, enemy)
    }

    /// How many of `units` were told to fight at `at`.
    fn fight_orders_at(game: &FakeGame, units: &[UnitId], at: Pos) -> usize {
        units
            .iter()
            .filter(|&&unit| {
                game.orders.iter().any(|(u, o)| {
                    *u == unit && matches!(o, Order::Fight(p) if p.distance_2d(at) < 1.0)
                })
            })
            .count()
    }

    #[test]
    fn the_waiting_group_goes_after_raiders_and_buildings_on_our_side_of_the_map() {
        // 1,400 elmos from the base: beyond the base's radius, on our side of a 4096-elmo map.
        let ours = Pos::new(1500.0, 0.0, 1500.0);
        let (mut game, mut ai, army, raider) = waiting_group_and_enemy(ba::RAIDER, ours);
        game.run_to(&mut ai, 75);
        assert_eq!(fight_orders_at(&game, &army, ours), 3, "{:?}", game.orders);
        assert_eq!(ai.military().expect("started").sorties, 1);
        // Once it is gone, the group goes back to wait at the rally point.
        game.enemies.remove(&raider);
        ai.handle_event(
            &mut game,
            &Event::EnemyDestroyed {
                enemy: raider,
                attacker: None,
            },
        );
        game.orders.clear();
        game.run_to(&mut ai, 135);
        let back = game
            .orders
            .iter()
            .filter(|(u, o)| army.contains(u) && matches!(o, Order::Move(_)))
            .count();
        assert_eq!(back, 3, "{:?}", game.orders);
        // An extractor the enemy put on our side is gone after too.
        let (mut game, mut ai, army, _) = waiting_group_and_enemy(ba::EXTRACTOR, ours);
        game.run_to(&mut ai, 75);
        assert_eq!(fight_orders_at(&game, &army, ours), 3, "{:?}", game.orders);
    }

    #[test]
    fn the_waiting_group_leaves_the_enemy_side_towers_aircraft_and_ships_alone() {
        let theirs = Pos::new(2600.0, 0.0, 2600.0);
        let (mut game, mut ai, army, _) = waiting_group_and_enemy(ba::RAIDER, theirs);
        game.run_to(&mut ai, 75);
        assert_eq!(
            fight_orders_at(&game, &army, theirs),
            0,
            "{:?}",
            game.orders
        );
        // Nor a tower, an aircraft or a ship on our side: the group cannot walk up to those.
        let ours = Pos::new(1500.0, 0.0, 1500.0);
        for enemy in [ba::TOWER, ba::FIGHTER, ba::BOAT] {
            let (mut game, mut ai, army, _) = waiting_group_and_enemy(enemy, ours);
            game.run_to(&mut ai, 75);
            assert_eq!(fight_orders_at(&game, &army, ours), 0, "{:?}", game.orders);
            assert_eq!(ai.military().expect("started").sorties, 0);
        }
    }

    #[test]
    fn the_commander_fires_its_manual_weapon_at_a_raider_in_reach() {
        let fired = |orders: &[Order]| orders.iter().any(|o| matches!(o, Order::ManualFire(_)));
        // The weapon reaches 250 elmos; it is fired within 90% of that, with energy for a shot.
        assert!(fired(&commander_orders(200.0, 1000.0)));
        assert!(!fired(&commander_orders(400.0, 1000.0)), "out of reach");
        assert!(!fired(&commander_orders(200.0, 300.0)), "too little energy");
    }

    #[test]
    fn the_commander_never_fires_its_manual_weapon_at_the_enemy_commander() {
        let (mut game, mut ai, cmd, _) = commander_and_raider(400.0);
        let theirs = game.spawn(ba::COMMANDER, Pos::new(700.0, 0.0, 500.0), 1);
        ai.handle_event(&mut game, &Event::EnemyEnterLos { enemy: theirs });
        game.energy.current = 1000.0;
        game.run_to(&mut ai, 30);
        let shots: Vec<&Order> = game
            .orders
            .iter()
            .filter(|(u, o)| *u == cmd && matches!(o, Order::ManualFire(_)))
            .map(|(_, o)| o)
            .collect();
        assert!(shots.is_empty(), "{shots:?}");
        // A raider beside it is fired at.
        let raider = game.spawn(ba::RAIDER, Pos::new(650.0, 0.0, 520.0), 1);
        ai.handle_event(&mut game, &Event::EnemyEnterLos { enemy: raider });
        game.run_to(&mut ai, 60);
        assert!(
            game.orders
                .iter()
                .any(|(u, o)| *u == cmd && *o == Order::ManualFire(raider)),
            "{:?}",
            game.orders
        );
    }
}

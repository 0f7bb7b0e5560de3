//! One attack, fought out in continuous space with fixed time steps.
//!
//! Every step each unit picks what to do from the positions at the step's start, moves at its
//! speed, and fires when its weapon is reloaded and its target in range; damage of one step lands
//! at once, so the order of units does not matter. While no attacker is anywhere near an enemy the
//! steps are long (travel), otherwise short (combat); the switch keeps a safety margin, so no one
//! can close into sight range within a long step. Units at and near our base stand still and hold
//! fire: they only shape the start-location state variable.

use super::layout::{BattleRole, BattleSide, Layout};
use braiin_ai::ai::attack::{attack_reward, damage_ratio, BuildingGroup};
use braiin_ai::game::{Pos, UnitId};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// How a fight is run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BattleConfig {
    /// Seconds after which the attack is called off.
    pub time_limit: f32,
    /// Step length while anyone may be in a fight, in seconds.
    pub combat_step: f32,
    /// Step length while everyone is far apart.
    pub travel_step: f32,
    /// Follow the threat map's safe path to the target (else go straight).
    pub safe_path: bool,
}

impl Default for BattleConfig {
    fn default() -> Self {
        BattleConfig {
            time_limit: 300.0,
            combat_step: 0.1,
            travel_step: 1.0,
            safe_path: true,
        }
    }
}

/// What came of one attack.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AttackOutcome {
    /// Buildings of the target group destroyed.
    pub killed: usize,
    pub group_size: usize,
    /// Our attack group's total health at the start and at the end (dead units count 0).
    pub health_at_start: f32,
    pub health_at_end: f32,
    pub attackers_lost: usize,
    pub seconds: f32,
    /// A patrol joined the fight.
    pub met_patrol: bool,
    /// Algorithm 1.
    pub reward: f64,
}

/// A unit during the fight.
struct Fighter<'a> {
    team: BattleSide,
    role: &'a BattleRole,
    pos: Pos,
    health: f32,
    /// Seconds until the weapon can fire again.
    reload: f32,
    speed: f32,
    sight: f32,
    range: f32,
    damage: f32,
    reload_time: f32,
    /// Waypoints still to walk (attackers: the path; patrols: the loop, cycled).
    waypoints: Vec<Pos>,
    next: usize,
    /// Offset from the group's path (attackers keep their formation).
    offset: (f32, f32),
    is_target: bool,
    is_patrol: bool,
}

impl Fighter<'_> {
    fn alive(&self) -> bool {
        self.health > 0.0
    }
    fn armed(&self) -> bool {
        self.damage > 0.0
    }
}

/// A point `s` elmos along a closed route, and the index of the next waypoint.
fn along_loop(route: &[Pos], mut s: f32) -> (Pos, usize) {
    let n = route.len();
    if n < 2 {
        return (route.first().copied().unwrap_or_default(), 0);
    }
    loop {
        let mut advanced = false;
        for i in 0..n {
            let (a, b) = (route[i], route[(i + 1) % n]);
            let len = a.distance_2d(b);
            if s <= len && len > 0.0 {
                let t = s / len;
                let p = Pos::new(a.x + (b.x - a.x) * t, 0.0, a.z + (b.z - a.z) * t);
                return (p, (i + 1) % n);
            }
            if len > 0.0 {
                s -= len;
                advanced = true;
            }
        }
        if !advanced {
            return (route[0], 0);
        }
    }
}

fn loop_length(route: &[Pos]) -> f32 {
    (0..route.len())
        .map(|i| route[i].distance_2d(route[(i + 1) % route.len()]))
        .sum()
}

/// Move `pos` towards `goal` by at most `step`; returns the new position and whether it arrived.
fn step_towards(pos: Pos, goal: Pos, step: f32) -> (Pos, bool) {
    let d = pos.distance_2d(goal);
    if d <= step || d == 0.0 {
        return (goal, true);
    }
    let t = step / d;
    (
        Pos::new(
            pos.x + (goal.x - pos.x) * t,
            0.0,
            pos.z + (goal.z - pos.z) * t,
        ),
        false,
    )
}

/// Fight the attack of our group on `target`. Patrols start at a random point of their loops
/// (drawn from `rng`), so the same layout plays out differently from attack to attack.
pub fn run_attack<R: Rng + ?Sized>(
    layout: &Layout,
    target: &BuildingGroup,
    config: &BattleConfig,
    rng: &mut R,
) -> AttackOutcome {
    let (group_ids, group_pos, _) = layout.attack_group();
    let path: Vec<Pos> = if config.safe_path {
        layout
            .threat_map()
            .safe_path(&known_armed(layout, &group_ids), group_pos, target.centre)
            .ok()
            .flatten()
            .unwrap_or_else(|| vec![target.centre])
    } else {
        vec![target.centre]
    };
    let targets = target.ids();

    // Patrol squads share a route: one random phase per squad.
    let mut phases: Vec<(&Vec<Pos>, f32)> = Vec::new();
    let mut fighters: Vec<Fighter> = layout
        .units
        .iter()
        .map(|u| {
            let weapon = u.kind.weapon.as_ref();
            let mut f = Fighter {
                team: u.team,
                role: &u.role,
                pos: u.pos,
                health: u.kind.max_health,
                reload: 0.0,
                speed: u.kind.speed,
                sight: u.kind.sight,
                range: weapon.map_or(0.0, |w| w.range),
                damage: weapon.map_or(0.0, |w| w.damage),
                reload_time: weapon.map_or(1.0, |w| w.reload_time.max(0.01)),
                waypoints: Vec::new(),
                next: 0,
                offset: (0.0, 0.0),
                is_target: targets.contains(&u.id),
                is_patrol: false,
            };
            match &u.role {
                BattleRole::Attacker => {
                    f.offset = (u.pos.x - group_pos.x, u.pos.z - group_pos.z);
                    f.waypoints = path.clone();
                }
                BattleRole::Patrol { route } if !route.is_empty() => {
                    let phase = match phases.iter().find(|(r, _)| *r == route) {
                        Some(&(_, s)) => s,
                        None => {
                            let s = rng.random_range(0.0..loop_length(route).max(1.0));
                            phases.push((route, s));
                            s
                        }
                    };
                    let (p, next) = along_loop(route, phase);
                    let (dx, dz) = (u.pos.x - route[0].x, u.pos.z - route[0].z);
                    f.pos = Pos::new(p.x + dx, 0.0, p.z + dz);
                    f.offset = (dx, dz);
                    f.waypoints = route.clone();
                    f.next = next;
                    f.is_patrol = true;
                }
                _ => {}
            }
            f
        })
        .collect();

    let attackers: Vec<usize> = (0..fighters.len())
        .filter(|&i| matches!(fighters[i].role, BattleRole::Attacker))
        .collect();
    let health_at_start: f32 = attackers.iter().map(|&i| fighters[i].health).sum();
    let max_speed = fighters.iter().map(|f| f.speed).fold(0.0, f32::max);
    let mut time = 0.0f32;
    let mut met_patrol = false;
    let mut damage = vec![0.0f32; fighters.len()];
    let mut goals: Vec<Option<(Pos, f32)>> = vec![None; fighters.len()];

    while time < config.time_limit {
        let targets_left = fighters.iter().any(|f| f.is_target && f.alive());
        let attackers_left = attackers.iter().any(|&i| fighters[i].alive());
        if !targets_left || !attackers_left {
            break;
        }
        let fighting = near_anyone(&fighters, &attackers, 2.0 * max_speed * config.travel_step);
        let dt = if fighting {
            config.combat_step
        } else {
            config.travel_step
        };
        // The group travels at the speed of its slowest living member.
        let group_speed = attackers
            .iter()
            .filter(|&&i| fighters[i].alive())
            .map(|&i| fighters[i].speed)
            .fold(f32::INFINITY, f32::min);

        // Decide: a unit to fight (index) or a place to go, from positions at the step's start.
        let mut aims: Vec<Option<usize>> = vec![None; fighters.len()];
        for i in 0..fighters.len() {
            goals[i] = None;
            let f = &fighters[i];
            if !f.alive() || !(f.armed() || f.speed > 0.0) {
                continue;
            }
            // Far from everyone nobody has anything in sight: skip the search.
            let aim = if fighting {
                pick_target(&fighters, i)
            } else {
                None
            };
            aims[i] = aim;
            let f = &fighters[i];
            goals[i] = match (f.role, aim) {
                (BattleRole::Guard { home, leash }, Some(e)) => {
                    // Chase, but stay on the leash.
                    let want = fighters[e].pos;
                    if home.distance_2d(want) <= *leash + f.range {
                        Some((want, f.range * 0.9))
                    } else {
                        Some((*home, 0.0))
                    }
                }
                (BattleRole::Guard { home, .. }, None) => Some((*home, 0.0)),
                (_, Some(e)) => Some((fighters[e].pos, f.range * 0.9)),
                (BattleRole::Attacker, None) => f
                    .waypoints
                    .get(f.next)
                    .map(|w| (Pos::new(w.x + f.offset.0, 0.0, w.z + f.offset.1), 0.0)),
                (BattleRole::Patrol { .. }, None) => f
                    .waypoints
                    .get(f.next)
                    .map(|w| (Pos::new(w.x + f.offset.0, 0.0, w.z + f.offset.1), 0.0)),
                _ => None,
            };
        }

        // Move.
        for i in 0..fighters.len() {
            let Some((goal, keep)) = goals[i] else {
                continue;
            };
            let f = &mut fighters[i];
            let speed = if matches!(f.role, BattleRole::Attacker) && aims[i].is_none() {
                group_speed.min(f.speed)
            } else {
                f.speed
            };
            if speed <= 0.0 {
                continue;
            }
            let d = f.pos.distance_2d(goal);
            if d <= keep {
                continue;
            }
            let (pos, arrived) = step_towards(f.pos, goal, (speed * dt).min(d - keep));
            f.pos = pos;
            if arrived && aims[i].is_none() && !f.waypoints.is_empty() {
                match f.role {
                    BattleRole::Attacker => f.next = (f.next + 1).min(f.waypoints.len() - 1),
                    BattleRole::Patrol { .. } => f.next = (f.next + 1) % f.waypoints.len(),
                    _ => {}
                }
            }
        }

        // Fire: damage of this step lands together.
        damage.iter_mut().for_each(|d| *d = 0.0);
        for i in 0..fighters.len() {
            let f = &fighters[i];
            let passive = matches!(f.role, BattleRole::Defender | BattleRole::Besieger);
            if !f.alive() || !f.armed() || passive {
                continue;
            }
            let mut reload = f.reload - dt;
            let shot = if fighting {
                aims[i]
                    .filter(|&e| f.pos.distance_2d(fighters[e].pos) <= f.range)
                    .or_else(|| in_range(&fighters, i))
            } else {
                None
            };
            if let Some(e) = shot {
                // A hair of tolerance so float steps do not delay a shot by one step.
                while reload <= 1e-4 {
                    damage[e] += f.damage;
                    reload += f.reload_time;
                }
                met_patrol |= f.is_patrol || fighters[e].is_patrol;
            }
            fighters[i].reload = reload.max(0.0);
        }
        for (f, d) in fighters.iter_mut().zip(&damage) {
            if *d > 0.0 && f.alive() {
                f.health -= d;
            }
        }
        time += dt;
    }

    let killed = fighters
        .iter()
        .filter(|f| f.is_target && !f.alive())
        .count();
    let health_at_end: f32 = attackers.iter().map(|&i| fighters[i].health.max(0.0)).sum();
    let attackers_lost = attackers.iter().filter(|&&i| !fighters[i].alive()).count();
    AttackOutcome {
        killed,
        group_size: target.len(),
        health_at_start,
        health_at_end,
        attackers_lost,
        seconds: time,
        met_patrol,
        reward: attack_reward(
            killed,
            target.len(),
            damage_ratio(health_at_start, health_at_end),
        ),
    }
}

/// The attack group's members that are on the threat map (armed).
fn known_armed(layout: &Layout, ids: &[UnitId]) -> Vec<UnitId> {
    layout
        .units
        .iter()
        .filter(|u| ids.contains(&u.id) && u.kind.is_armed())
        .map(|u| u.id)
        .collect()
}

/// Could an attacker and an enemy meet within the next `closing` elmos of travel?
fn near_anyone(fighters: &[Fighter], attackers: &[usize], closing: f32) -> bool {
    attackers
        .iter()
        .filter(|&&a| fighters[a].alive())
        .any(|&a| {
            let f = &fighters[a];
            fighters
                .iter()
                .filter(|e| e.team == BattleSide::Them && e.alive() && (e.armed() || e.is_target))
                .filter(|e| !matches!(e.role, BattleRole::Besieger))
                .any(|e| {
                    let reach = f.sight.max(e.sight).max(e.range).max(f.range);
                    f.pos.distance_2d(e.pos) <= reach + closing
                })
        })
}

/// Whom unit `i` wants to fight: for attackers the nearest armed enemy in sight, else the nearest
/// target building in sight; for the enemy and our base units the nearest of our enemies in sight.
fn pick_target(fighters: &[Fighter], i: usize) -> Option<usize> {
    let f = &fighters[i];
    let nearest = |want: &dyn Fn(&Fighter) -> bool| {
        fighters
            .iter()
            .enumerate()
            .filter(|(_, e)| e.alive() && e.team != f.team && want(e))
            .map(|(k, e)| (k, f.pos.distance_2d(e.pos)))
            .filter(|&(_, d)| d <= f.sight.max(f.range))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    };
    match f.role {
        BattleRole::Attacker => nearest(&|e| e.armed()).or_else(|| nearest(&|e| e.is_target)),
        // Base units only shape the start-location feature; no fight at the base is simulated.
        BattleRole::Building { .. } | BattleRole::Defender | BattleRole::Besieger => None,
        BattleRole::Guard { .. } | BattleRole::Patrol { .. } => nearest(&|_| true),
    }
}

/// The nearest enemy unit `i` may shoot from where it stands (attackers shoot only armed units and
/// their targets).
fn in_range(fighters: &[Fighter], i: usize) -> Option<usize> {
    let f = &fighters[i];
    let attacker = matches!(f.role, BattleRole::Attacker);
    fighters
        .iter()
        .enumerate()
        .filter(|(_, e)| e.alive() && e.team != f.team && (!attacker || e.armed() || e.is_target))
        .map(|(k, e)| (k, f.pos.distance_2d(e.pos)))
        .filter(|&(_, d)| d <= f.range)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)
}

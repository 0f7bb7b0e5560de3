//! Combat, deaths, repair, line of sight, idle reports and defeats.

use super::*;

/// A target's half width for the shots that stray, per square of its footprint (the engine's
/// squares of 8 elmos): BA's light kbots stand on 4 and have hit boxes about 21 elmos wide.
const HIT_RADIUS_PER_SQUARE: f32 = 2.7;

/// The share of shots that hit a target of half width `radius` at `distance`, for a weapon whose
/// shots stray by up to `inaccuracy` (a sine) of their direction. The engine adds a random vector
/// from the unit ball, scaled by the error, to each shot's direction; its part across the line of
/// fire falls within a share `1 − (1 − a²)^1.5` of the target, a being the target's half width
/// over the largest stray at that distance.
pub(crate) fn hit_share(inaccuracy: f32, distance: f32, radius: f32) -> f32 {
    let stray = distance * inaccuracy;
    if stray <= radius || stray <= 0.0 {
        return 1.0;
    }
    let a = radius / stray;
    1.0 - (1.0 - a * a).powf(1.5)
}

impl State {
    /// Every armed unit fires the weapons that are loaded: at its attack target if in reach, else at
    /// the nearest enemy its team sees.
    pub(super) fn combat(&mut self) {
        let mut hits: Vec<(UnitId, UnitId, f32)> = Vec::new();
        for i in 0..self.live.len() {
            let id = self.live[i];
            let Some(u) = self.unit(id) else { continue };
            if !u.is_finished() || u.reloads.is_empty() {
                continue;
            }
            let def = u.def;
            let team = u.team;
            let explicit = match u.queue.front() {
                // The world fires a manual-fire weapon as it fires the others.
                Some(Order::Attack(t) | Order::ManualFire(t)) => Some(*t),
                _ => None,
            };
            let pos = u.pos;
            // The longest range at which no enemy was found this frame: a weapon of no more reach
            // finds none either (targets only lose health while the unit fires).
            let mut none_within = f32::NEG_INFINITY;
            for w in 0..u.reloads.len() {
                let weapon = &self.unit_type(def).def.weapons[w];
                // Interceptors shoot missiles only and paralysers destroy nothing: neither hurts
                // a unit. A stockpiled weapon fires no faster than it stockpiles.
                if weapon.interceptor || weapon.paralyzer {
                    continue;
                }
                let (range, damage) = (weapon.range, weapon.damage);
                let reload = weapon.reload_time.max(weapon.stockpile_time);
                let mut left = self.units[id as usize].as_ref().expect("live").reloads[w];
                // Ready when the reload has run down (a little slack for float steps of 1/30 s).
                if left <= 1e-4 {
                    let target = explicit
                        .filter(|&t| {
                            self.unit(t).is_some_and(|v| {
                                v.health > 0.0
                                    && v.seen_by & bit(team) != 0
                                    && v.pos.distance_2d(pos) <= range
                            })
                        })
                        .or_else(|| {
                            if range <= none_within {
                                return None;
                            }
                            let found = self.nearest_enemy(id, range).map(|(t, _)| t);
                            if found.is_none() {
                                none_within = range;
                            }
                            found
                        });
                    if let Some(t) = target {
                        left = left.max(0.0) + reload.max(DT);
                        // What of the salvo hits, on average: the world draws no misses.
                        let damage = match self.unit(t) {
                            Some(v) if weapon.inaccuracy > 0.0 => {
                                let size = self.unit_type(v.def).def.footprint;
                                let radius =
                                    size.0.max(size.1).max(1) as f32 * HIT_RADIUS_PER_SQUARE;
                                damage
                                    * hit_share(weapon.inaccuracy, v.pos.distance_2d(pos), radius)
                            }
                            _ => damage,
                        };
                        hits.push((id, t, damage));
                        // Damage lands now, so later shooters this frame see the wound.
                        if let Some(v) = self.unit_mut(t) {
                            v.health -= damage;
                        }
                    }
                }
                if let Some(u) = self.unit_mut(id) {
                    u.reloads[w] = (left - DT).max(0.0);
                }
            }
        }
        for (attacker, victim, damage) in hits {
            let Some(v) = self.unit(victim) else { continue };
            let victim_team = v.team;
            let attacker_team = self.unit(attacker).map_or(-1, |a| a.team);
            let seen = self.visible_to(victim_team, attacker);
            if let Some(v) = self.unit_mut(victim) {
                v.last_attacker = Some(attacker);
                v.last_attacker_team = (attacker_team >= 0).then_some(attacker_team);
            }
            // As the engine's statistics: the full damage of each hit.
            if attacker_team >= 0 {
                self.teams[attacker_team as usize].stats.damage_dealt += damage as f64;
            }
            self.teams[victim_team as usize].stats.damage_taken += damage as f64;
            self.push_event(
                victim_team,
                Event::UnitDamaged {
                    unit: victim,
                    attacker: seen.then_some(attacker),
                    damage,
                },
            );
            self.push_event(
                attacker_team,
                Event::EnemyDamaged {
                    enemy: victim,
                    attacker: Some(attacker),
                    damage,
                },
            );
        }
    }

    pub(super) fn remove_dead(&mut self) {
        let dead: Vec<UnitId> = self
            .live
            .iter()
            .copied()
            .filter(|&id| self.unit(id).is_some_and(|u| u.health <= 0.0))
            .collect();
        if dead.is_empty() {
            return;
        }
        for &id in &dead {
            let u = self.units[id as usize]
                .take()
                .expect("dead units were alive");
            let ty = self.unit_type(u.def);
            let name = ty.def.name.clone();
            let is_building = ty.is_building();
            if is_building {
                self.buildings.remove(id, u.pos);
                self.grids[2 * u.team as usize + 1].remove(id, u.pos);
            }
            if let Some(s) = u.spot {
                self.spot_owner[s] = None;
            }
            // A unit half-built inside a destroyed factory goes with it.
            if let Some(frame) = u.working_on.filter(|_| is_building) {
                if let Some(f) = self.unit_mut(frame) {
                    if f.progress < 1.0 {
                        f.health = 0.0;
                    }
                }
            }
            let team = u.team as usize;
            if let Some(a) = u.activity {
                self.teams[team].economy.remove_activity(a);
            }
            if let Some((output, activity)) = self.teams[team].income_by_unit.remove(&id) {
                let ty = self.unit_type(u.def);
                let storage = Res::new(
                    -(ty.def.metal_storage as f64),
                    -(ty.def.energy_storage as f64),
                );
                let economy = &mut self.teams[team].economy;
                match activity {
                    Some(a) => {
                        economy.remove_activity(a);
                    }
                    None => economy.add_income(output.scale(-1.0)),
                }
                economy.add_storage(storage);
            }
            if self.teams[team].commander == Some(id) {
                self.teams[team].commander_alive = false;
            }
            // Losses and kills count finished units only, as the test game's statistics do.
            let finished = u.is_finished();
            if finished {
                *self.teams[team].stats.lost.entry(name).or_default() += 1;
                if is_building {
                    self.teams[team].stats.buildings_lost += 1;
                }
            }
            let attacker = u.last_attacker;
            let killer_team = u.last_attacker_team;
            if let Some(killer_team) = killer_team.map(|t| t as usize).filter(|_| finished) {
                self.teams[killer_team].stats.kills += 1;
                if is_building {
                    self.teams[killer_team].stats.buildings_killed += 1;
                }
            }
            let seen = self.visible_to(u.team, attacker.unwrap_or(-1));
            self.push_event(
                u.team,
                Event::UnitDestroyed {
                    unit: id,
                    attacker: if seen { attacker } else { None },
                },
            );
            // Teams that saw it die hear of it; the killer's id only if it was theirs (as the engine).
            for t in 0..self.teams.len() as i32 {
                if t != u.team && u.seen_by & bit(t) != 0 {
                    self.push_event(
                        t,
                        Event::EnemyDestroyed {
                            enemy: id,
                            attacker: attacker.filter(|_| killer_team == Some(t)),
                        },
                    );
                }
            }
        }
        self.live.retain(|&id| self.units[id as usize].is_some());
    }

    /// Units that heal by themselves (the commander) do so.
    pub(super) fn heal(&mut self) {
        for i in 0..self.live.len() {
            let id = self.live[i];
            let Some(u) = self.unit(id) else { continue };
            let ty = self.unit_type(u.def);
            let (rate, max) = (ty.auto_heal, ty.def.max_health);
            if rate > 0.0 && u.is_finished() {
                if let Some(u) = self.unit_mut(id) {
                    u.health = (u.health + rate * DT).min(max);
                }
            }
        }
    }

    /// Recomputes which team sees which unit; `report` sends EnemyEnterLos/EnemyLeaveLos.
    pub(super) fn update_los(&mut self, report: bool) {
        let mut masks = std::mem::take(&mut self.los_masks);
        masks.clear();
        masks.resize(self.units.len(), 0);
        for &id in &self.live {
            let u = self.units[id as usize].as_ref().expect("live");
            masks[id as usize] |= bit(u.team);
        }
        // The grids hold every live unit where it is now (rebuilt just before). The units of a
        // cell are looked at together: when no enemy is in the cells around it within the cell's
        // widest sight, none of its units sees one.
        for (i, seers) in self.grids.iter().enumerate() {
            let team = (i / 2) as i32;
            let b = bit(team);
            seers.for_each_cell(|entries, centre, half| {
                let widest = entries.iter().map(|e| e.los).fold(0.0, f32::max);
                // One elmo of slack covers the rounding of the sums.
                let reach = half + widest + 1.0;
                if self.presence[team as usize].none_near(centre, reach) {
                    return;
                }
                for grid in self.enemy_grids(team) {
                    if !grid.any_near(centre, reach) {
                        continue;
                    }
                    for e in entries {
                        grid.for_each_within(e.pos, e.los, |v, _| masks[v.id as usize] |= b);
                    }
                }
            });
        }
        let teams = self.teams.len() as i32;
        for i in 0..self.live.len() {
            let id = self.live[i];
            let new = masks[id as usize];
            let Some(u) = self.unit_mut(id) else { continue };
            let old = u.seen_by;
            u.seen_by = new;
            if !report || old == new {
                continue;
            }
            for t in 0..teams {
                let b = bit(t);
                if new & b != 0 && old & b == 0 {
                    self.push_event(t, Event::EnemyEnterLos { enemy: id });
                } else if new & b == 0 && old & b != 0 {
                    self.push_event(t, Event::EnemyLeaveLos { enemy: id });
                }
            }
        }
        self.los_masks = masks;
    }

    pub(super) fn report_idle(&mut self) {
        for i in 0..self.live.len() {
            let id = self.live[i];
            let Some(u) = self.unit(id) else { continue };
            if !u.idle_due {
                continue;
            }
            let (team, idle) = (u.team, u.queue.is_empty());
            if let Some(u) = self.unit_mut(id) {
                u.idle_due = false;
            }
            if idle {
                self.push_event(team, Event::UnitIdle { unit: id });
            }
        }
    }

    /// Teams still in the game: commander alive (if it ever had one) and some unit left.
    pub fn update_defeats(&mut self) -> Vec<i32> {
        let mut newly = Vec::new();
        for t in 0..self.teams.len() {
            if self.teams[t].defeated {
                continue;
            }
            let has_units = self.live_units().any(|u| u.team == t as i32);
            let commander_lost =
                self.teams[t].commander.is_some() && !self.teams[t].commander_alive;
            if commander_lost || !has_units {
                newly.push(t as i32);
            }
        }
        newly
    }

    pub fn mark_defeated(&mut self, team: i32) {
        if let Some(t) = self.teams.get_mut(team as usize) {
            t.defeated = true;
            t.events.clear();
        }
    }
}

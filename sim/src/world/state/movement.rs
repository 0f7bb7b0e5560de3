//! One frame of each unit's own work: moving, fighting, building, reclaiming as ordered.

use super::*;

/// `a` in (-π, π].
fn wrap_angle(a: f32) -> f32 {
    let t = std::f32::consts::TAU;
    let r = a.rem_euclid(t);
    if r > std::f32::consts::PI {
        r - t
    } else {
        r
    }
}

/// Frames between two looks of a builder at its command (the engine's unit slow update).
pub const COMMAND_INTERVAL: i32 = 15;

/// Frames a mobile builder stands at a new site before its nanoframe appears: the engine's
/// builders turn to the site and take up their build stance first (measured with
/// `braiin fidelity`: about 1 s on the test game and BA, with the walk there).
pub const BUILD_STANCE_FRAMES: i32 = 30;

impl State {
    /// One frame of the world.
    pub fn step(&mut self) {
        self.frame += 1;
        if !self.map.wind_schedule.is_empty() {
            self.set_wind(self.map.wind_at(self.frame));
        }
        for (team, id, order) in std::mem::take(&mut self.pending) {
            if self.unit(id).is_some_and(|u| u.team == team) {
                self.apply_order(id, order);
            }
        }
        for i in 0..self.live.len() {
            let id = self.live[i];
            self.act(id);
        }
        self.construct();
        self.combat();
        self.remove_dead();
        self.heal();
        self.rebuild_grid();
        self.update_los(true);
        self.report_idle();
    }

    pub(super) fn rebuild_grid(&mut self) {
        for grid in self.grids.iter_mut().step_by(2) {
            grid.clear();
        }
        for &id in &self.live {
            if let Some(u) = self.units[id as usize].as_ref() {
                let Some(ty) = self.types.get(u.def) else {
                    continue;
                };
                // Buildings stay in their grid from the rebuild after their creation on.
                if !ty.is_building() {
                    self.grids[2 * u.team as usize].insert(Entry {
                        id,
                        pos: u.pos,
                        los: ty.los_radius,
                    });
                }
            }
        }
        for id in std::mem::take(&mut self.new_buildings) {
            // (One that died meanwhile never enters.)
            if let Some(u) = self.units[id as usize].as_ref() {
                let los = self.unit_type(u.def).los_radius;
                self.grids[2 * u.team as usize + 1].insert(Entry {
                    id,
                    pos: u.pos,
                    los,
                });
            }
        }
        for team in 0..self.presence.len() {
            let enemies = self
                .grids
                .iter()
                .enumerate()
                .filter(|&(i, _)| i / 2 != team)
                .map(|(_, g)| g);
            self.presence[team].rebuild(enemies, self.presence_reach);
        }
    }

    /// Moves `id` towards `goal` at its speed, stopping `keep` elmos short; true once there.
    ///
    /// A unit does not step where it cannot stand (a land unit into deep water, a ship onto land):
    /// it slides along the shore (moving along one axis only) or stops there.
    pub(super) fn move_towards(&mut self, id: UnitId, goal: Pos, keep: f32) -> bool {
        let Some(u) = self.unit(id) else {
            return false;
        };
        let def = &self.unit_type(u.def).def;
        let free = def.can_fly || def.can_hover || self.map.heights.is_none();
        let from = u.pos;
        let d = from.distance_2d(goal);
        let left = d - keep;
        if left <= 0.0 {
            return true;
        }
        // Round water, the unit heads for its route's next waypoint; the last leg is straight.
        let waypoint = if free { None } else { self.waypoint(id, goal) };
        let Some(u) = self.unit(id) else {
            return false;
        };
        let def = &self.unit_type(u.def).def;
        let (aim, aim_d, aim_left) = match waypoint {
            Some(w) => {
                let dw = from.distance_2d(w);
                (w, dw, dw + w.distance_2d(goal) - keep)
            }
            None => (goal, d, left),
        };
        let (heading, velocity) = self.drive(u, def, aim, aim_left);
        let step = velocity * DT;
        if step <= 0.0 {
            return false;
        }
        // A waypoint is passed, not stopped at.
        let stop_left = if waypoint.is_some() { aim_d } else { left };
        let (w, h) = (self.map.width, self.map.height);
        let to = |dx: f32, dz: f32| ((from.x + dx).clamp(0.0, w), (from.z + dz).clamp(0.0, h));
        let (dx, dz) = match heading {
            // The last step goes straight to where the unit stops.
            Some(a) if step < stop_left => (a.cos() * step, a.sin() * step),
            _ if aim_d <= 0.0 => (0.0, 0.0),
            _ => {
                let k = step.min(stop_left) / aim_d;
                ((aim.x - from.x) * k, (aim.z - from.z) * k)
            }
        };
        let next = if free {
            Some(to(dx, dz))
        } else {
            // Where it stands now may not suit it (a ship that left its yard on the shore): any
            // move is allowed from there.
            // `here` is looked up only for a step onto ground that does not suit the unit.
            let mut here = None;
            let ok = |p: &(f32, f32)| {
                self.map.suits(def, p.0, p.1)
                    || !*here.get_or_insert_with(|| self.map.suits(def, from.x, from.z))
            };
            let sign = |v: f32| if v >= 0.0 { 1.0 } else { -1.0 };
            [
                to(dx, dz),
                to(sign(dx) * step.min(dx.abs().max(step * 0.7)), 0.0),
                to(0.0, sign(dz) * step.min(dz.abs().max(step * 0.7))),
            ]
            .into_iter()
            .find(ok)
        };
        let Some(next) = next else {
            return false;
        };
        let now = self.frame;
        let Some(u) = self.unit_mut(id) else {
            return false;
        };
        u.pos.x = next.0;
        u.pos.z = next.1;
        if let Some(a) = heading {
            u.motion.heading = a;
        }
        u.motion.speed = velocity;
        u.motion.frame = now;
        waypoint.is_none()
            && step >= left
            && (next.0 - goal.x).hypot(next.1 - goal.z) <= keep + 0.01
    }

    /// The next waypoint of `id`'s route to `goal` (planned again when the goal moved), or `None`
    /// when the unit goes straight: it needs no routes, the line is clear, or only the last leg
    /// is left.
    fn waypoint(&mut self, id: UnitId, goal: Pos) -> Option<Pos> {
        let (planned, step) = {
            let u = self.unit(id)?;
            let pass = self.paths.of(usize::try_from(u.def.0 - 1).ok()?)?;
            let current = u
                .route
                .as_ref()
                .is_some_and(|r| r.serves(goal, pass.step()));
            let planned = (!current).then(|| Route {
                goal,
                waypoints: pass.route(u.pos, goal).unwrap_or_default(),
            });
            (planned, pass.step())
        };
        let u = self.unit_mut(id)?;
        if planned.is_some() {
            u.route = planned;
        }
        let from = u.pos;
        let route = u.route.as_mut()?;
        while route.waypoints.len() > 1
            && route
                .waypoints
                .front()
                .is_some_and(|w| w.distance_2d(from) < step / 2.0)
        {
            route.waypoints.pop_front();
        }
        if route.waypoints.len() <= 1 {
            return None;
        }
        route.waypoints.front().copied()
    }

    /// This frame's heading and speed of a unit driving towards `goal`, `left` elmos short of
    /// where it stops. Units whose defs tell how they turn and accelerate do as the engine's
    /// ground units: turn at their rate, slow down for sharp turns (to the share of the turn they
    /// can make this frame, at least a tenth of their speed) and near the end of the way, gain
    /// and lose speed at their rates; a unit that did not move last frame starts from rest.
    /// Others go straight at full speed (`None`: no heading).
    fn drive(
        &self,
        u: &Unit,
        def: &braiin_ai::game::UnitDef,
        goal: Pos,
        left: f32,
    ) -> (Option<f32>, f32) {
        let want = (goal.z - u.pos.z).atan2(goal.x - u.pos.x);
        if def.turn_rate <= 0.0 && def.acceleration <= 0.0 {
            return (None, def.speed * self.slope_speed(def, u.pos, want));
        }
        // The engine takes the slope under a unit in the direction it faces.
        let speed = def.speed * self.slope_speed(def, u.pos, u.motion.heading);
        let mut target = speed;
        let heading = if def.turn_rate > 0.0 {
            let turn = def.turn_rate * DT;
            let diff = wrap_angle(want - u.motion.heading);
            if diff.abs() > 0.0 {
                target *= (turn / diff.abs()).clamp(0.1, 1.0);
            }
            // Close to where it stops, a unit that still has to turn slows so as not to circle.
            if diff.abs() > turn {
                target = target.min(left * def.turn_rate / 2.0);
            }
            wrap_angle(u.motion.heading + diff.clamp(-turn, turn))
        } else {
            want
        };
        let was = if u.motion.frame >= self.frame - 1 {
            u.motion.speed
        } else {
            0.0
        };
        let velocity = if target > was {
            if def.acceleration > 0.0 {
                target.min(was + def.acceleration * DT)
            } else {
                target
            }
        } else if def.brake_rate > 0.0 {
            target.max(was - def.brake_rate * DT)
        } else {
            target
        };
        (Some(heading), velocity)
    }

    /// The share of its speed a ground unit of `def` keeps at `at` heading `heading`: the
    /// engine's 1 / (1 + max(0, slope × d) × slope_mod), d being how much of the heading goes
    /// uphill (downhill does not speed it up). 1 for aircraft, hovercraft, defs that do not tell
    /// their `slope_mod`, and maps without heights.
    fn slope_speed(&self, def: &braiin_ai::game::UnitDef, at: Pos, heading: f32) -> f32 {
        if def.slope_mod <= 0.0 || def.can_fly || def.can_hover {
            return 1.0;
        }
        let Some((slope, (ux, uz))) = self.map.heights.as_ref().and_then(|h| h.slope(at.x, at.z))
        else {
            return 1.0;
        };
        let uphill = heading.cos() * ux + heading.sin() * uz;
        1.0 / (1.0 + (slope * uphill).max(0.0) * def.slope_mod)
    }

    /// The nearest enemy `id`'s team sees within `radius`.
    pub(super) fn nearest_enemy(&self, id: UnitId, radius: f32) -> Option<(UnitId, f32)> {
        let u = self.unit(id)?;
        if self.presence[u.team as usize].none_near(u.pos, radius + 8.0) {
            return None;
        }
        let mask = bit(u.team);
        let mut best: Option<(UnitId, f32)> = None;
        for grid in self.enemy_grids(u.team) {
            grid.for_each_within(u.pos, radius + 8.0, |e, _| {
                if let Some(v) = self.unit(e.id) {
                    let d = v.pos.distance_2d(u.pos);
                    if v.health > 0.0
                        && v.seen_by & mask != 0
                        && d <= radius
                        && best.map_or(true, |(bid, bd)| d < bd || (d == bd && e.id < bid))
                    {
                        best = Some((e.id, d));
                    }
                }
            });
        }
        best
    }

    /// Ends `id`'s current command and reports it.
    pub(super) fn finish_command(&mut self, id: UnitId, command_id: i32) {
        let team = match self.unit_mut(id) {
            Some(u) => {
                u.queue.pop_front();
                u.working_on = None;
                u.stance = 0;
                u.idle_due = u.queue.is_empty();
                u.team
            }
            None => return,
        };
        self.push_event(
            team,
            Event::CommandFinished {
                unit: id,
                command_id,
            },
        );
    }

    /// One unit's behaviour for this frame.
    pub(super) fn act(&mut self, id: UnitId) {
        let Some(u) = self.unit(id) else { return };
        if !u.is_finished() {
            return;
        }
        let ty = self.unit_type(u.def);
        let range = self.max_ranges[(u.def.0 - 1) as usize];
        let mobile = ty.def.can_move && ty.def.speed > 0.0;
        let build_reach = ty.build_distance;
        let is_factory = ty.is_factory();
        let is_builder = ty.def.is_builder;
        let pos = u.pos;
        let team = u.team;
        let working_on = u.working_on;
        let front = u.queue.front().cloned();
        let patrol = matches!(front, Some(Order::Patrol(_)));
        match front {
            None => {
                // Idle armed units engage what comes near, but stay close to where they stopped
                // (the engine's default "manoeuvre" move state).
                if mobile && range > 0.0 {
                    let anchor = u.anchor.unwrap_or(pos);
                    if u.anchor.is_none() {
                        if let Some(me) = self.unit_mut(id) {
                            me.anchor = Some(pos);
                        }
                    }
                    let near = self.nearest_enemy(id, range + ENGAGE_MARGIN);
                    let chase = near.filter(|_| pos.distance_2d(anchor) < LEASH);
                    match chase {
                        Some((enemy, d)) if d > range * 0.9 => {
                            let goal = self.unit(enemy).map_or(pos, |e| e.pos);
                            self.move_towards(id, goal, range * 0.9);
                        }
                        Some(_) => {}
                        // Nothing within the wider reach means nothing within the weapon's.
                        None if near.is_none() || self.nearest_enemy(id, range).is_none() => {
                            self.move_towards(id, anchor, 0.0);
                        }
                        None => {}
                    }
                }
            }
            Some(Order::Stop) => self.finish_command(id, command_id::STOP),
            Some(Order::Move(goal)) => {
                if self.move_towards(id, goal, 0.0) {
                    self.finish_command(id, command_id::MOVE);
                }
            }
            Some(Order::Fight(goal)) | Some(Order::Patrol(goal)) => {
                if range > 0.0 {
                    if let Some((enemy, d)) = self.nearest_enemy(id, range + ENGAGE_MARGIN) {
                        if d > range * 0.9 {
                            let goal = self.unit(enemy).map_or(pos, |e| e.pos);
                            self.move_towards(id, goal, range * 0.9);
                        }
                        return;
                    }
                }
                if self.move_towards(id, goal, 0.0) {
                    if patrol {
                        let back = self.unit(id).and_then(|u| u.patrol_from).unwrap_or(goal);
                        if let Some(u) = self.unit_mut(id) {
                            u.patrol_from = Some(goal);
                            if let Some(front) = u.queue.front_mut() {
                                *front = Order::Patrol(back);
                            }
                        }
                    } else {
                        self.finish_command(id, command_id::FIGHT);
                    }
                }
            }
            Some(Order::Attack(target) | Order::ManualFire(target)) => match self.unit(target) {
                Some(t) if t.health > 0.0 => {
                    let goal = t.pos;
                    if mobile {
                        self.move_towards(id, goal, range * 0.9);
                    }
                }
                _ => self.finish_command(id, command_id::ATTACK),
            },
            Some(Order::Guard(target)) => match self.unit(target) {
                Some(t) => {
                    let goal = t.pos;
                    let assist = t.working_on;
                    let target_extent = self.unit_type(t.def).half_extent().0;
                    if is_builder {
                        if let Some(frame) = assist {
                            self.work_on(id, frame, build_reach);
                            return;
                        }
                    }
                    self.move_towards(id, goal, GUARD_DISTANCE + target_extent);
                }
                None => self.finish_command(id, command_id::GUARD),
            },
            // The world has no features: there is nothing to reclaim, and the order finishes at
            // once, as the engine's does where nothing lies.
            Some(Order::Reclaim { .. }) => self.finish_command(id, command_id::RECLAIM),
            Some(Order::Repair(target)) => {
                let done = match self.unit(target) {
                    None => true,
                    Some(t) => t.is_finished() && t.health >= self.unit_type(t.def).def.max_health,
                };
                if done {
                    self.finish_command(id, command_id::REPAIR);
                } else {
                    self.work_on(id, target, build_reach);
                }
            }
            Some(Order::Build {
                def,
                pos: site,
                facing: _,
            }) => {
                let cmd = -def.0;
                // The engine's builders look at their command twice a second: a finished
                // construction ends the order, and a builder in range starts one, on those frames.
                let command_tick = is_factory || (self.frame + id) % COMMAND_INTERVAL == 0;
                if let Some(frame) = working_on {
                    match self.unit(frame) {
                        Some(f) if !f.is_finished() => {
                            self.work_on(id, frame, build_reach);
                        }
                        // Finished frames complete their builders' orders; a vanished one ends it.
                        _ if command_tick => self.finish_command(id, cmd),
                        _ => {}
                    }
                    return;
                }
                if is_factory {
                    // The engine's factory takes its next order on a command tick and starts it
                    // once the unit it finished last has walked off the pad.
                    if (self.frame + id) % COMMAND_INTERVAL == 0 && self.pad_clear(id) {
                        self.start_nanoframe(team, id, def, pos, 0.0);
                    }
                    return;
                }
                let target_is_building = self.unit_type(def).is_building();
                // The engine's builder walks until the site's centre is within its build
                // distance (the new unit's size does not count), then stops there.
                if pos.distance_2d(site) > build_reach {
                    self.move_towards(id, site, build_reach - 1.0);
                    return;
                }
                let stance = self.unit(id).map_or(0, |u| u.stance);
                if stance < BUILD_STANCE_FRAMES || !command_tick {
                    if let Some(me) = self.unit_mut(id) {
                        me.stance = stance.saturating_add(1);
                    }
                    return;
                }
                let place = if target_is_building {
                    match self.check_site(def, site, 0.0) {
                        Ok(p) => Ok(p),
                        Err(SiteProblem::Occupied(other))
                            if self.unit(other).is_some_and(|o| {
                                o.def == def && !o.is_finished() && o.team == team
                            }) =>
                        {
                            Err(Some(other))
                        }
                        Err(_) => Err(None),
                    }
                } else {
                    Ok(self.map.clamp(site))
                };
                match place {
                    Ok(p) => {
                        self.start_nanoframe(team, id, def, p, build_reach);
                    }
                    Err(Some(existing)) => {
                        if let Some(me) = self.unit_mut(id) {
                            me.working_on = Some(existing);
                        }
                        self.work_on(id, existing, build_reach);
                    }
                    // The site was taken meanwhile: the engine drops the command.
                    Err(None) => self.finish_command(id, cmd),
                }
            }
        }
    }

    /// Whether factory `id`'s build pad (its centre) is free of the unit it finished last: that
    /// unit's footprint no longer covers it.
    fn pad_clear(&self, id: UnitId) -> bool {
        let Some(factory) = self.unit(id) else {
            return true;
        };
        let Some(last) = factory.on_pad.and_then(|u| self.unit(u)) else {
            return true;
        };
        let (hx, hz) = self.unit_type(last.def).half_extent();
        (last.pos.x - factory.pos.x).abs() >= hx || (last.pos.z - factory.pos.z).abs() >= hz
    }

    /// Builder `id` of `team` starts a nanoframe of `def` at `pos` and works on it from `reach`.
    fn start_nanoframe(&mut self, team: i32, id: UnitId, def: UnitDefId, pos: Pos, reach: f32) {
        let frame = self.spawn(team, def, pos, 0.0);
        if let Some(me) = self.unit_mut(id) {
            me.working_on = Some(frame);
            me.stance = 0;
        }
        self.push_event(
            team,
            Event::UnitCreated {
                unit: frame,
                builder: Some(id),
            },
        );
        self.work_on(id, frame, reach);
    }

    /// Builder `id` works on `target` (a nanoframe to build on, or a damaged unit to repair) once in
    /// reach, walking there first.
    pub(super) fn work_on(&mut self, id: UnitId, target: UnitId, reach: f32) {
        let Some(t) = self.unit(target) else { return };
        let goal = t.pos;
        let extent = {
            let (x, z) = self.unit_type(t.def).half_extent();
            x.max(z)
        };
        let finished = t.is_finished();
        let Some(me) = self.unit(id) else { return };
        let worker_time = self.unit_type(me.def).def.worker_time;
        let factory = self.unit_type(me.def).is_factory();
        if !factory && me.pos.distance_2d(goal) > reach + extent {
            self.move_towards(id, goal, reach + extent - 1.0);
            return;
        }
        if finished {
            // Repairs cost nothing here; they restore health at the unit's build speed.
            let ty = self.unit_type(self.unit(target).map_or(UnitDefId(1), |t| t.def));
            let heal = ty.def.max_health * worker_time / ty.def.build_time.max(1.0) * DT;
            let max = ty.def.max_health;
            if let Some(t) = self.unit_mut(target) {
                t.health = (t.health + heal).min(max);
            }
        } else if let Some(t) = self.unit_mut(target) {
            t.work_this_frame += worker_time;
        }
    }
}

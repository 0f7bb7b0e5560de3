//! Construction paid through the team economy, and what a finished unit changes.

use super::*;

impl State {
    /// Pays this frame's construction through each team's economy and finishes what is complete.
    pub(super) fn construct(&mut self) {
        let mut frames_by_team: Vec<Vec<UnitId>> = vec![Vec::new(); self.teams.len()];
        for &id in &self.live {
            let u = self.units[id as usize].as_ref().expect("live units exist");
            if !u.is_finished() && (u.work_this_frame > 0.0 || u.activity.is_some()) {
                frames_by_team[u.team as usize].push(id);
            }
        }
        let mut finished = Vec::new();
        let mut done = Vec::new();
        for (team, frames) in frames_by_team.iter().enumerate() {
            // Sync activities with who works on what this frame.
            for &id in frames {
                let (def, work, activity, progress) = {
                    let u = self.unit(id).expect("listed above");
                    (u.def, u.work_this_frame, u.activity, u.progress)
                };
                let ty = &self.unit_type(def).def;
                let cost = Res::new(ty.metal_cost as f64, ty.energy_cost as f64);
                let build_time = ty.build_time.max(1.0) as f64;
                let economy = &mut self.teams[team].economy;
                let activity = match (activity, work > 0.0) {
                    (Some(a), true) => {
                        if let Some(act) = economy.activity_mut(a) {
                            let rate = work as f64 / build_time;
                            act.work_rate = rate;
                            act.demand = cost.scale(rate);
                        }
                        Some(a)
                    }
                    (None, true) => {
                        let mut act = EconomyActivity::construction(cost, build_time, work as f64);
                        act.progress = progress as f64;
                        Some(economy.add_activity(act))
                    }
                    (Some(a), false) => {
                        economy.remove_activity(a);
                        None
                    }
                    (None, false) => None,
                };
                if let Some(u) = self.unit_mut(id) {
                    u.activity = activity;
                    u.work_this_frame = 0.0;
                }
            }
            done.clear();
            let income = self.teams[team].economy.advance_into(DT as f64, &mut done);
            self.teams[team].stats.produced += income.scale(DT as f64);
            for &id in frames {
                let Some(a) = self.unit(id).and_then(|u| u.activity) else {
                    continue;
                };
                let Some(act) = self.teams[team].economy.activity(a) else {
                    continue;
                };
                let new_progress = if act.is_done() {
                    1.0
                } else {
                    act.progress as f32
                };
                let max_health = self
                    .unit_type(self.unit(id).expect("listed").def)
                    .def
                    .max_health;
                if let Some(u) = self.unit_mut(id) {
                    let gained = (new_progress - u.progress).max(0.0);
                    u.health = (u.health + gained * max_health).min(max_health);
                    u.progress = new_progress;
                    if new_progress >= 1.0 {
                        finished.push((team, id, a));
                    }
                }
            }
        }
        for (team, id, a) in finished {
            self.teams[team].economy.remove_activity(a);
            if let Some(u) = self.unit_mut(id) {
                u.activity = None;
            }
            self.on_finished(id, true);
        }
    }

    /// The wind changes to `wind`: every finished wind generator's output follows it.
    pub(super) fn set_wind(&mut self, wind: f32) {
        if wind == self.wind {
            return;
        }
        let old = self.wind;
        self.wind = wind;
        for t in 0..self.teams.len() {
            let mut change = 0.0;
            let generators: Vec<UnitId> = self.teams[t].income_by_unit.keys().copied().collect();
            for id in generators {
                let Some(cap) = self
                    .unit(id)
                    .map(|u| self.unit_type(u.def).def.wind_generator)
                    .filter(|&c| c > 0.0)
                else {
                    continue;
                };
                let delta = (wind.clamp(0.0, cap) - old.clamp(0.0, cap)) as f64;
                let team = &mut self.teams[t];
                if let Some((output, None)) = team.income_by_unit.get_mut(&id) {
                    output.energy += delta;
                    change += delta;
                }
            }
            self.teams[t].economy.add_income(Res::new(0.0, change));
        }
    }

    /// A unit was completed: its income starts, its builders' orders end, factory units walk out.
    /// `built`: count it in the team's statistics (not for units placed by the scenario).
    pub(super) fn on_finished(&mut self, id: UnitId, built: bool) {
        let Some(u) = self.unit(id) else { return };
        let team = u.team;
        let ty = self.unit_type(u.def).clone();
        let spot_metal = u.spot.map(|s| self.map.metal_spots[s].metal as f64);
        let extracted = spot_metal.map_or(0.0, |m| {
            m * ty.def.extracts_metal as f64 / STANDARD_EXTRACTION as f64
        });
        // The tide is constant; the wind is what blows now (see `State::set_wind`).
        let wind = self.wind.clamp(0.0, ty.def.wind_generator.max(0.0));
        let tidal = ty.def.tidal_generator.max(0.0) * self.map.tidal_strength.max(0.0);
        // A converter turns energy into metal only from the spare energy above the team's
        // conversion floor, as the game's rules run it (`Economy::conversion_floor`).
        let converted = ty.def.converted_metal().max(0.0) as f64;
        let converts = if converted > 0.0 {
            ty.def.converts_energy.max(0.0) as f64
        } else {
            0.0
        };
        // A negative upkeep is output (TA-like games declare solar collectors so).
        let (metal_upkeep, energy_upkeep) =
            (ty.def.metal_upkeep as f64, ty.def.energy_upkeep as f64);
        let output = Res::new(
            ty.def.metal_make as f64 + extracted + converted + (-metal_upkeep).max(0.0),
            ty.def.energy_make as f64 + wind as f64 + tidal as f64 + (-energy_upkeep).max(0.0),
        );
        let upkeep = Res::new(metal_upkeep.max(0.0), energy_upkeep.max(0.0) + converts);
        {
            let t = &mut self.teams[team as usize];
            let economy = &mut t.economy;
            economy.add_storage(Res::new(
                ty.def.metal_storage as f64,
                ty.def.energy_storage as f64,
            ));
            let activity = if upkeep.metal > 0.0 || upkeep.energy > 0.0 {
                // Output that needs upkeep runs at the speed the team can pay for.
                let activity = if converts > 0.0 {
                    EconomyActivity::conversion(upkeep, output, 1)
                } else {
                    EconomyActivity::upkeep(upkeep, output, 1)
                };
                Some(economy.add_activity(activity))
            } else {
                economy.add_income(output);
                None
            };
            t.income_by_unit.insert(id, (output, activity));
        }
        if built {
            *self.teams[team as usize]
                .stats
                .built
                .entry(ty.def.name.clone())
                .or_default() += 1;
        }
        // Enemies that see it hear first, as the engine does (EnemyCreated never reaches an AI there:
        // a new unit's sight status is set only after its creation is announced).
        let seen_by = self.unit(id).map_or(0, |u| u.seen_by);
        for t in 0..self.teams.len() as i32 {
            if t != team && seen_by & bit(t) != 0 {
                self.push_event(t, Event::EnemyFinished { enemy: id });
            }
        }
        self.push_event(team, Event::UnitFinished { unit: id });
        // Whoever built it is done with that order.
        let builders: Vec<UnitId> = self
            .live
            .iter()
            .copied()
            .filter(|&b| {
                self.unit(b).is_some_and(|bu| {
                    bu.team == team
                        && (bu.working_on == Some(id)
                            || bu.queue.front() == Some(&Order::Repair(id)))
                })
            })
            .collect();
        let mut factory_rally = None;
        for b in builders {
            let Some(bu) = self.unit(b) else { continue };
            let cmd = match bu.queue.front() {
                Some(Order::Build { def, .. }) => -def.0,
                Some(Order::Repair(_)) => command_id::REPAIR,
                // A guard keeps guarding after helping.
                _ => {
                    if let Some(bu) = self.unit_mut(b) {
                        bu.working_on = None;
                    }
                    continue;
                }
            };
            let bty = self.unit_type(bu.def);
            if bty.is_factory() && !ty.is_building() {
                let (_, hz) = bty.half_extent();
                factory_rally = Some((b, bu.pos, hz, bu.rally.clone()));
            }
            self.finish_command(b, cmd);
        }
        if let Some((factory, factory_pos, hz, rally)) = factory_rally {
            // The new unit walks out of the factory's front first, as the engine sends it.
            let exit = self.map.clamp(Pos::new(
                factory_pos.x,
                factory_pos.y,
                factory_pos.z + hz + 24.0,
            ));
            if let Some(f) = self.unit_mut(factory) {
                f.on_pad = Some(id);
            }
            if let Some(u) = self.unit_mut(id) {
                let orders_given = !u.queue.is_empty();
                u.queue.push_front(Order::Move(exit));
                // Orders given while it was built come next, else the factory's rally point.
                if let (false, Some(order)) = (orders_given, rally) {
                    u.queue.push_back(order);
                }
            }
        }
    }
}

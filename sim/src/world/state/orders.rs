//! Orders: which a team may give, and what each sets its unit doing.

use super::*;

impl State {
    /// Checks an order as the engine would when it is given (the unit must be ours and able to do it).
    pub fn validate_order(&self, team: i32, id: UnitId, order: &Order) -> Result<(), GameError> {
        let unit = self
            .unit(id)
            .filter(|u| u.team == team)
            .ok_or(GameError::UnknownUnit(id))?;
        let ty = self.unit_type(unit.def);
        // Units under construction take orders too (as in the engine); they start once finished.
        let refuse = |why: String| Err(GameError::OrderRefused(why));
        match order {
            Order::Stop => Ok(()),
            Order::Build { def, pos, .. } => {
                let target = self
                    .types
                    .get(*def)
                    .ok_or(GameError::UnknownUnitDef(*def))?;
                if !ty.def.build_options.contains(def) {
                    return refuse(format!("{} cannot build {}", ty.def.name, target.def.name));
                }
                if ty.is_factory() {
                    return Ok(());
                }
                if !self.map.contains(*pos) {
                    return refuse(format!("build position {pos:?} is outside the map"));
                }
                if target.is_building() {
                    match self.check_site(*def, *pos, 0.0) {
                        Ok(_) => {}
                        Err(SiteProblem::Occupied(other))
                            if self.unit(other).is_some_and(|o| {
                                o.def == *def && !o.is_finished() && o.team == team
                            }) => {}
                        Err(problem) => return refuse(format!("cannot build there: {problem:?}")),
                    }
                }
                Ok(())
            }
            Order::Move(p) | Order::Fight(p) | Order::Patrol(p) => {
                if ty.is_building() && !ty.is_factory() {
                    return refuse(format!("{} cannot move", ty.def.name));
                }
                if !self.map.contains(*p) {
                    return refuse(format!("position {p:?} is outside the map"));
                }
                Ok(())
            }
            Order::Attack(target) | Order::ManualFire(target) => {
                if !ty.is_armed() {
                    return refuse(format!("{} has no weapon", ty.def.name));
                }
                if matches!(order, Order::ManualFire(_))
                    && !ty.def.weapons.iter().any(|w| w.manual_fire)
                {
                    return refuse(format!("{} has no manual-fire weapon", ty.def.name));
                }
                match self.unit(*target) {
                    Some(t) if t.team != team && t.seen_by & bit(team) != 0 => Ok(()),
                    Some(t) if t.team == team => refuse(format!("unit {target} is ours")),
                    _ => refuse(format!("unit {target} is not in sight")),
                }
            }
            Order::Guard(target) => {
                if ty.is_building() && !ty.is_factory() {
                    return refuse(format!("{} cannot move", ty.def.name));
                }
                match self.unit(*target) {
                    Some(t) if t.team == team && *target != id => Ok(()),
                    _ => refuse(format!("unit {target} cannot be guarded")),
                }
            }
            Order::Reclaim { pos, .. } => {
                if !ty.def.is_builder || ty.is_factory() {
                    return refuse(format!("{} cannot reclaim", ty.def.name));
                }
                if !self.map.contains(*pos) {
                    return refuse(format!("position {pos:?} is outside the map"));
                }
                Ok(())
            }
            Order::Repair(target) => {
                if !ty.def.is_builder || ty.is_factory() {
                    return refuse(format!("{} cannot repair", ty.def.name));
                }
                match self.unit(*target) {
                    Some(t) if t.team == team && *target != id => Ok(()),
                    _ => refuse(format!("unit {target} cannot be repaired")),
                }
            }
        }
    }

    /// Queues an order for the next frame, after checking it.
    pub fn give_order(&mut self, team: i32, id: UnitId, order: Order) -> Result<(), GameError> {
        self.validate_order(team, id, &order)?;
        self.pending.push((team, id, order));
        Ok(())
    }

    pub(super) fn apply_order(&mut self, id: UnitId, order: Order) {
        let factory = self
            .unit(id)
            .is_some_and(|u| self.unit_type(u.def).is_factory());
        let Some(u) = self.unit_mut(id) else { return };
        u.idle_due = false;
        u.anchor = None;
        match order {
            // Stop is a command of its own: it finishes at once (CommandFinished, then idle).
            Order::Stop => {
                u.queue.clear();
                u.queue.push_back(Order::Stop);
                u.working_on = None;
                u.patrol_from = None;
            }
            // A factory's build orders add to its queue, as in the engine.
            Order::Build { .. } if factory => u.queue.push_back(order),
            Order::Move(_) | Order::Fight(_) | Order::Patrol(_) | Order::Guard(_) if factory => {
                u.rally = Some(order);
            }
            _ => {
                u.patrol_from = match order {
                    Order::Patrol(_) => Some(u.pos),
                    _ => None,
                };
                u.queue.clear();
                u.queue.push_back(order);
                u.working_on = None;
            }
        }
    }
}

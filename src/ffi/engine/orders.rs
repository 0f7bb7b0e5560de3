//! Orders to units: each [`Order`] as the engine's command struct, sent through
//! `Engine_handleCommand`.

use super::*;

impl EngineGame {
    /// Send a unit order; the engine answers < 0 for a refused one.
    fn send<T>(
        &self,
        unit: UnitId,
        topic: CommandTopic,
        what: &str,
        command: &mut T,
    ) -> Result<(), GameError> {
        let data = (command as *mut T).cast::<c_void>();
        let topic = c_int::try_from(topic).expect("command topics are small");
        let answer = call!(
            self.cb,
            Engine_handleCommand(COMMAND_TO_ID_ENGINE, -1, topic, data)
        )?;
        if answer < 0 {
            return Err(GameError::OrderRefused(format!(
                "{what} for unit {unit}: engine answered {answer}"
            )));
        }
        Ok(())
    }

    /// Send one order (see [`Game::order`]).
    pub(super) fn give(&mut self, unit: UnitId, order: Order) -> Result<(), GameError> {
        if unit < 0 {
            return Err(GameError::UnknownUnit(unit));
        }
        match order {
            Order::Build { def, pos, facing } => {
                if !self.def_ok(def.0) {
                    return Err(GameError::UnknownUnitDef(def));
                }
                let mut at = [pos.x, pos.y, pos.z];
                let mut c = unit_order!(SBuildUnitCommand {
                    unit: unit,
                    toBuildUnitDefId: def.0,
                    buildPos_posF3: at.as_mut_ptr(),
                    facing: facing.clamp(0, 3),
                });
                self.send(unit, COMMAND_UNIT_BUILD, "build", &mut c)
            }
            Order::Move(pos) => {
                let mut to = [pos.x, pos.y, pos.z];
                let mut c = unit_order!(SMoveUnitCommand {
                    unit: unit,
                    toPos_posF3: to.as_mut_ptr()
                });
                self.send(unit, COMMAND_UNIT_MOVE, "move", &mut c)
            }
            Order::Fight(pos) => {
                let mut to = [pos.x, pos.y, pos.z];
                let mut c = unit_order!(SFightUnitCommand {
                    unit: unit,
                    toPos_posF3: to.as_mut_ptr()
                });
                self.send(unit, COMMAND_UNIT_FIGHT, "fight", &mut c)
            }
            Order::Patrol(pos) => {
                let mut to = [pos.x, pos.y, pos.z];
                let mut c = unit_order!(SPatrolUnitCommand {
                    unit: unit,
                    toPos_posF3: to.as_mut_ptr()
                });
                self.send(unit, COMMAND_UNIT_PATROL, "patrol", &mut c)
            }
            Order::Attack(target) => {
                let mut c = unit_order!(SAttackUnitCommand {
                    unit: unit,
                    toAttackUnitId: target
                });
                self.send(unit, COMMAND_UNIT_ATTACK, "attack", &mut c)
            }
            Order::ManualFire(target) => {
                let mut c = unit_order!(SDGunUnitCommand {
                    unit: unit,
                    toAttackUnitId: target
                });
                self.send(unit, COMMAND_UNIT_D_GUN, "manual fire", &mut c)
            }
            Order::Guard(target) => {
                let mut c = unit_order!(SGuardUnitCommand {
                    unit: unit,
                    toGuardUnitId: target
                });
                self.send(unit, COMMAND_UNIT_GUARD, "guard", &mut c)
            }
            Order::Repair(target) => {
                let mut c = unit_order!(SRepairUnitCommand {
                    unit: unit,
                    toRepairUnitId: target
                });
                self.send(unit, COMMAND_UNIT_REPAIR, "repair", &mut c)
            }
            Order::Stop => {
                let mut c = unit_order!(SStopUnitCommand { unit: unit });
                self.send(unit, COMMAND_UNIT_STOP, "stop", &mut c)
            }
        }
    }
}

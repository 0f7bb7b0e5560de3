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
        mut command: T,
    ) -> Result<(), GameError> {
        let data = (&mut command as *mut T).cast::<c_void>();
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

    /// Send an order whose command points at a position: `command` makes it around the three
    /// floats, which live until the engine has read them.
    fn send_at<T>(
        &self,
        unit: UnitId,
        pos: Pos,
        topic: CommandTopic,
        what: &str,
        command: impl FnOnce(*mut f32) -> T,
    ) -> Result<(), GameError> {
        let mut at = [pos.x, pos.y, pos.z];
        self.send(unit, topic, what, command(at.as_mut_ptr()))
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
                self.send_at(unit, pos, COMMAND_UNIT_BUILD, "build", |at| {
                    unit_order!(SBuildUnitCommand {
                        unit: unit,
                        toBuildUnitDefId: def.0,
                        buildPos_posF3: at,
                        facing: facing.clamp(0, 3),
                    })
                })
            }
            Order::Move(pos) => self.send_at(unit, pos, COMMAND_UNIT_MOVE, "move", |to| {
                unit_order!(SMoveUnitCommand {
                    unit: unit,
                    toPos_posF3: to
                })
            }),
            Order::Fight(pos) => self.send_at(unit, pos, COMMAND_UNIT_FIGHT, "fight", |to| {
                unit_order!(SFightUnitCommand {
                    unit: unit,
                    toPos_posF3: to
                })
            }),
            Order::Patrol(pos) => self.send_at(unit, pos, COMMAND_UNIT_PATROL, "patrol", |to| {
                unit_order!(SPatrolUnitCommand {
                    unit: unit,
                    toPos_posF3: to
                })
            }),
            Order::Attack(target) => self.send(
                unit,
                COMMAND_UNIT_ATTACK,
                "attack",
                unit_order!(SAttackUnitCommand {
                    unit: unit,
                    toAttackUnitId: target
                }),
            ),
            Order::ManualFire(target) => self.send(
                unit,
                COMMAND_UNIT_D_GUN,
                "manual fire",
                unit_order!(SDGunUnitCommand {
                    unit: unit,
                    toAttackUnitId: target
                }),
            ),
            Order::Guard(target) => self.send(
                unit,
                COMMAND_UNIT_GUARD,
                "guard",
                unit_order!(SGuardUnitCommand {
                    unit: unit,
                    toGuardUnitId: target
                }),
            ),
            Order::Repair(target) => self.send(
                unit,
                COMMAND_UNIT_REPAIR,
                "repair",
                unit_order!(SRepairUnitCommand {
                    unit: unit,
                    toRepairUnitId: target
                }),
            ),
            Order::Reclaim { pos, radius } => {
                self.send_at(unit, pos, COMMAND_UNIT_RECLAIM_AREA, "reclaim", |at| {
                    unit_order!(SReclaimAreaUnitCommand {
                        unit: unit,
                        pos_posF3: at,
                        radius: num(radius, false),
                    })
                })
            }
            Order::Stop => self.send(
                unit,
                COMMAND_UNIT_STOP,
                "stop",
                unit_order!(SStopUnitCommand { unit: unit }),
            ),
        }
    }
}

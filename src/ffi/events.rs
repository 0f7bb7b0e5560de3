//! The engine's raw events (a topic number and a pointer to its struct) decoded into [`Event`].

use super::bindings::*;
use crate::game::{Event, UnitId};
use std::ffi::{c_int, c_void, CStr};

/// What a raw event turned out to be.
#[derive(Debug, PartialEq)]
pub(super) enum Decoded {
    /// EVENT_INIT: the AI's team is known to the instance, not to the event.
    Init,
    Event(Event),
    /// A topic we know but do not pass on (name for the debug log).
    Ignored(&'static str),
    /// A topic number this engine version does not define.
    Unknown(c_int),
}

/// Unit ids in events: the engine sends -1 for "none" (e.g. no attacker seen).
fn some_unit(id: c_int) -> Option<UnitId> {
    (id >= 0).then_some(id)
}

/// Read the event struct `T` behind `data`.
///
/// # Safety
/// `data` must be null or point to a valid `T` (the struct of the event's topic).
unsafe fn read<T: Copy>(data: *const c_void) -> Result<T, String> {
    if data.is_null() {
        return Err(format!("null data for {}", std::any::type_name::<T>()));
    }
    Ok(*data.cast::<T>())
}

/// Decode one event.
///
/// # Safety
/// `data` must be what the engine passed to handleEvent with `topic`: null, or a pointer to the
/// topic's event struct, valid for the duration of the call.
pub(super) unsafe fn decode(topic: c_int, data: *const c_void) -> Result<Decoded, String> {
    let Ok(t) = EventTopic::try_from(topic) else {
        return Ok(Decoded::Unknown(topic));
    };
    let event = match t {
        EVENT_INIT => return Ok(Decoded::Init),
        EVENT_RELEASE => Event::Release {
            reason: read::<SReleaseEvent>(data)?.reason,
        },
        EVENT_UPDATE => Event::Update {
            frame: read::<SUpdateEvent>(data)?.frame,
        },
        EVENT_MESSAGE => {
            let e = read::<SMessageEvent>(data)?;
            let text = if e.message.is_null() {
                String::new()
            } else {
                CStr::from_ptr(e.message).to_string_lossy().into_owned()
            };
            Event::Message {
                player: e.player,
                text,
            }
        }
        EVENT_UNIT_CREATED => {
            let e = read::<SUnitCreatedEvent>(data)?;
            Event::UnitCreated {
                unit: e.unit,
                builder: some_unit(e.builder),
            }
        }
        EVENT_UNIT_FINISHED => Event::UnitFinished {
            unit: read::<SUnitFinishedEvent>(data)?.unit,
        },
        EVENT_UNIT_IDLE => Event::UnitIdle {
            unit: read::<SUnitIdleEvent>(data)?.unit,
        },
        EVENT_UNIT_MOVE_FAILED => Event::UnitMoveFailed {
            unit: read::<SUnitMoveFailedEvent>(data)?.unit,
        },
        EVENT_UNIT_DAMAGED => {
            let e = read::<SUnitDamagedEvent>(data)?;
            Event::UnitDamaged {
                unit: e.unit,
                attacker: some_unit(e.attacker),
                damage: e.damage,
            }
        }
        EVENT_UNIT_DESTROYED => {
            let e = read::<SUnitDestroyedEvent>(data)?;
            Event::UnitDestroyed {
                unit: e.unit,
                attacker: some_unit(e.attacker),
            }
        }
        EVENT_UNIT_GIVEN => {
            let e = read::<SUnitGivenEvent>(data)?;
            Event::UnitGiven {
                unit: e.unitId,
                old_team: e.oldTeamId,
                new_team: e.newTeamId,
            }
        }
        // For the AI a captured unit is a unit that changed team, like a given one.
        EVENT_UNIT_CAPTURED => {
            let e = read::<SUnitCapturedEvent>(data)?;
            Event::UnitGiven {
                unit: e.unitId,
                old_team: e.oldTeamId,
                new_team: e.newTeamId,
            }
        }
        EVENT_ENEMY_ENTER_LOS => Event::EnemyEnterLos {
            enemy: read::<SEnemyEnterLOSEvent>(data)?.enemy,
        },
        EVENT_ENEMY_LEAVE_LOS => Event::EnemyLeaveLos {
            enemy: read::<SEnemyLeaveLOSEvent>(data)?.enemy,
        },
        EVENT_ENEMY_ENTER_RADAR => Event::EnemyEnterRadar {
            enemy: read::<SEnemyEnterRadarEvent>(data)?.enemy,
        },
        EVENT_ENEMY_LEAVE_RADAR => Event::EnemyLeaveRadar {
            enemy: read::<SEnemyLeaveRadarEvent>(data)?.enemy,
        },
        EVENT_ENEMY_DAMAGED => {
            let e = read::<SEnemyDamagedEvent>(data)?;
            Event::EnemyDamaged {
                enemy: e.enemy,
                attacker: some_unit(e.attacker),
                damage: e.damage,
            }
        }
        EVENT_ENEMY_DESTROYED => {
            let e = read::<SEnemyDestroyedEvent>(data)?;
            Event::EnemyDestroyed {
                enemy: e.enemy,
                attacker: some_unit(e.attacker),
            }
        }
        EVENT_ENEMY_CREATED => Event::EnemyCreated {
            enemy: read::<SEnemyCreatedEvent>(data)?.enemy,
        },
        EVENT_ENEMY_FINISHED => Event::EnemyFinished {
            enemy: read::<SEnemyFinishedEvent>(data)?.enemy,
        },
        // command_id: the command's topic (e.g. COMMAND_UNIT_BUILD), what the AI can act on; the
        // event's own commandId only echoes the id we pass with orders (always -1).
        EVENT_COMMAND_FINISHED => {
            let e = read::<SCommandFinishedEvent>(data)?;
            Event::CommandFinished {
                unit: e.unitId,
                command_id: e.commandTopicId,
            }
        }
        EVENT_WEAPON_FIRED => return Ok(Decoded::Ignored("WEAPON_FIRED")),
        EVENT_PLAYER_COMMAND => return Ok(Decoded::Ignored("PLAYER_COMMAND")),
        EVENT_SEISMIC_PING => return Ok(Decoded::Ignored("SEISMIC_PING")),
        EVENT_LOAD => return Ok(Decoded::Ignored("LOAD")),
        EVENT_SAVE => return Ok(Decoded::Ignored("SAVE")),
        EVENT_LUA_MESSAGE => return Ok(Decoded::Ignored("LUA_MESSAGE")),
        EVENT_NULL => return Ok(Decoded::Ignored("NULL")),
        _ => return Ok(Decoded::Unknown(topic)),
    };
    Ok(Decoded::Event(event))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_unit_events_and_maps_minus_one_to_none() {
        let created = SUnitCreatedEvent {
            unit: 7,
            builder: -1,
        };
        let decoded = unsafe {
            decode(
                EVENT_UNIT_CREATED as c_int,
                (&created as *const SUnitCreatedEvent).cast(),
            )
        };
        assert_eq!(
            decoded,
            Ok(Decoded::Event(Event::UnitCreated {
                unit: 7,
                builder: None
            }))
        );
        let damaged = SUnitDamagedEvent {
            unit: 3,
            attacker: 9,
            damage: 12.5,
            ..Default::default()
        };
        let decoded = unsafe {
            decode(
                EVENT_UNIT_DAMAGED as c_int,
                (&damaged as *const SUnitDamagedEvent).cast(),
            )
        };
        assert_eq!(
            decoded,
            Ok(Decoded::Event(Event::UnitDamaged {
                unit: 3,
                attacker: Some(9),
                damage: 12.5
            }))
        );
    }

    #[test]
    fn unknown_topics_and_null_data_are_not_events() {
        assert_eq!(
            unsafe { decode(999, std::ptr::null()) },
            Ok(Decoded::Unknown(999))
        );
        assert_eq!(
            unsafe { decode(-4, std::ptr::null()) },
            Ok(Decoded::Unknown(-4))
        );
        assert!(unsafe { decode(EVENT_UPDATE as c_int, std::ptr::null()) }.is_err());
        assert_eq!(
            unsafe { decode(EVENT_INIT as c_int, std::ptr::null()) },
            Ok(Decoded::Init)
        );
    }
}

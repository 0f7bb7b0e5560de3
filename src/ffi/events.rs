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

/// The largest frame number the AI is given. Frames are clamped to `0..=MAX_FRAME` here, at the
/// boundary, so that the AI's frame arithmetic (a frame plus a delay, a frame minus another) can
/// never overflow an `i32`: 2^28 frames are over 100 days of game time at 30 frames a second.
pub(crate) const MAX_FRAME: i32 = 1 << 28;

/// The largest damage (of one hit) the AI is given; NaN reads as 0.
pub(crate) const MAX_DAMAGE: f32 = 1.0e7;

/// A frame number from the engine, clamped to `0..=MAX_FRAME`.
pub(crate) fn clamp_frame(frame: c_int) -> i32 {
    frame.clamp(0, MAX_FRAME)
}

/// A float from the engine as a finite number in `lo..=hi` (NaN reads as 0, or `lo` if 0 is out of
/// the range).
pub(crate) fn clamp_float(value: f32, lo: f32, hi: f32) -> f32 {
    if value.is_nan() {
        0.0f32.clamp(lo, hi)
    } else {
        value.clamp(lo, hi)
    }
}

/// Read one field of the event struct `$ty` behind the (non-null) pointer `$data`, as the field's
/// own type; only used for plain-number fields (ints, floats), every bit pattern of which is valid.
/// The struct is never copied as a whole, so fields with invalid bit patterns in Rust (C `bool`s,
/// whose bytes may hold anything) are never read at all, and the pointer need not be aligned.
macro_rules! field {
    ($data:expr, $ty:ty, $field:ident) => {{
        let p: *const $ty = $data.cast::<$ty>();
        // SAFETY: the caller of `decode` guarantees `$data` points to a `$ty` (checked non-null);
        // `addr_of!` makes no reference, and an unaligned read of a plain number is always valid.
        unsafe { std::ptr::read_unaligned(std::ptr::addr_of!((*p).$field)) }
    }};
}

/// Check `data` is not null before reading an event struct `T` from it.
fn need<T>(data: *const c_void) -> Result<*const c_void, String> {
    if data.is_null() {
        Err(format!("null data for {}", std::any::type_name::<T>()))
    } else {
        Ok(data)
    }
}

/// Decode one event. Plain-number fields are read one by one (see [`field!`]); frames and damage
/// are clamped (see [`MAX_FRAME`], [`MAX_DAMAGE`]).
///
/// # Safety
/// `data` must be what the engine passed to handleEvent with `topic`: null, or a pointer to the
/// topic's event struct (any alignment, any bytes in its `bool` fields), valid for the duration of
/// the call. For EVENT_MESSAGE, the struct's `message` must be null or a NUL-terminated string.
pub(super) unsafe fn decode(topic: c_int, data: *const c_void) -> Result<Decoded, String> {
    let Ok(t) = EventTopic::try_from(topic) else {
        return Ok(Decoded::Unknown(topic));
    };
    let event = match t {
        EVENT_INIT => return Ok(Decoded::Init),
        EVENT_RELEASE => Event::Release {
            reason: field!(need::<SReleaseEvent>(data)?, SReleaseEvent, reason),
        },
        EVENT_UPDATE => Event::Update {
            frame: clamp_frame(field!(need::<SUpdateEvent>(data)?, SUpdateEvent, frame)),
        },
        EVENT_MESSAGE => {
            let d = need::<SMessageEvent>(data)?;
            let message = field!(d, SMessageEvent, message);
            let text = if message.is_null() {
                String::new()
            } else {
                // SAFETY: the caller guarantees a non-null message is a NUL-terminated string.
                unsafe { CStr::from_ptr(message) }
                    .to_string_lossy()
                    .into_owned()
            };
            Event::Message {
                player: field!(d, SMessageEvent, player),
                text,
            }
        }
        EVENT_UNIT_CREATED => {
            let d = need::<SUnitCreatedEvent>(data)?;
            Event::UnitCreated {
                unit: field!(d, SUnitCreatedEvent, unit),
                builder: some_unit(field!(d, SUnitCreatedEvent, builder)),
            }
        }
        EVENT_UNIT_FINISHED => Event::UnitFinished {
            unit: field!(need::<SUnitFinishedEvent>(data)?, SUnitFinishedEvent, unit),
        },
        EVENT_UNIT_IDLE => Event::UnitIdle {
            unit: field!(need::<SUnitIdleEvent>(data)?, SUnitIdleEvent, unit),
        },
        EVENT_UNIT_MOVE_FAILED => Event::UnitMoveFailed {
            unit: field!(
                need::<SUnitMoveFailedEvent>(data)?,
                SUnitMoveFailedEvent,
                unit
            ),
        },
        // The `paralyzer` bool and the direction pointer are not read.
        EVENT_UNIT_DAMAGED => {
            let d = need::<SUnitDamagedEvent>(data)?;
            Event::UnitDamaged {
                unit: field!(d, SUnitDamagedEvent, unit),
                attacker: some_unit(field!(d, SUnitDamagedEvent, attacker)),
                damage: clamp_float(field!(d, SUnitDamagedEvent, damage), 0.0, MAX_DAMAGE),
            }
        }
        EVENT_UNIT_DESTROYED => {
            let d = need::<SUnitDestroyedEvent>(data)?;
            Event::UnitDestroyed {
                unit: field!(d, SUnitDestroyedEvent, unit),
                attacker: some_unit(field!(d, SUnitDestroyedEvent, attacker)),
            }
        }
        EVENT_UNIT_GIVEN => {
            let d = need::<SUnitGivenEvent>(data)?;
            Event::UnitGiven {
                unit: field!(d, SUnitGivenEvent, unitId),
                old_team: field!(d, SUnitGivenEvent, oldTeamId),
                new_team: field!(d, SUnitGivenEvent, newTeamId),
            }
        }
        // For the AI a captured unit is a unit that changed team, like a given one.
        EVENT_UNIT_CAPTURED => {
            let d = need::<SUnitCapturedEvent>(data)?;
            Event::UnitGiven {
                unit: field!(d, SUnitCapturedEvent, unitId),
                old_team: field!(d, SUnitCapturedEvent, oldTeamId),
                new_team: field!(d, SUnitCapturedEvent, newTeamId),
            }
        }
        EVENT_ENEMY_ENTER_LOS => Event::EnemyEnterLos {
            enemy: field!(
                need::<SEnemyEnterLOSEvent>(data)?,
                SEnemyEnterLOSEvent,
                enemy
            ),
        },
        EVENT_ENEMY_LEAVE_LOS => Event::EnemyLeaveLos {
            enemy: field!(
                need::<SEnemyLeaveLOSEvent>(data)?,
                SEnemyLeaveLOSEvent,
                enemy
            ),
        },
        EVENT_ENEMY_ENTER_RADAR => Event::EnemyEnterRadar {
            enemy: field!(
                need::<SEnemyEnterRadarEvent>(data)?,
                SEnemyEnterRadarEvent,
                enemy
            ),
        },
        EVENT_ENEMY_LEAVE_RADAR => Event::EnemyLeaveRadar {
            enemy: field!(
                need::<SEnemyLeaveRadarEvent>(data)?,
                SEnemyLeaveRadarEvent,
                enemy
            ),
        },
        // As for UNIT_DAMAGED: neither `paralyzer` nor the direction is read.
        EVENT_ENEMY_DAMAGED => {
            let d = need::<SEnemyDamagedEvent>(data)?;
            Event::EnemyDamaged {
                enemy: field!(d, SEnemyDamagedEvent, enemy),
                attacker: some_unit(field!(d, SEnemyDamagedEvent, attacker)),
                damage: clamp_float(field!(d, SEnemyDamagedEvent, damage), 0.0, MAX_DAMAGE),
            }
        }
        EVENT_ENEMY_DESTROYED => {
            let d = need::<SEnemyDestroyedEvent>(data)?;
            Event::EnemyDestroyed {
                enemy: field!(d, SEnemyDestroyedEvent, enemy),
                attacker: some_unit(field!(d, SEnemyDestroyedEvent, attacker)),
            }
        }
        EVENT_ENEMY_CREATED => Event::EnemyCreated {
            enemy: field!(need::<SEnemyCreatedEvent>(data)?, SEnemyCreatedEvent, enemy),
        },
        EVENT_ENEMY_FINISHED => Event::EnemyFinished {
            enemy: field!(
                need::<SEnemyFinishedEvent>(data)?,
                SEnemyFinishedEvent,
                enemy
            ),
        },
        // command_id: the command's topic (e.g. COMMAND_UNIT_BUILD), what the AI can act on; the
        // event's own commandId only echoes the id we pass with orders (always -1).
        EVENT_COMMAND_FINISHED => {
            let d = need::<SCommandFinishedEvent>(data)?;
            Event::CommandFinished {
                unit: field!(d, SCommandFinishedEvent, unitId),
                command_id: field!(d, SCommandFinishedEvent, commandTopicId),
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
        // SAFETY: the payload is a live struct of the topic's type.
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
        // SAFETY: the payload is a live struct of the topic's type.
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

    /// The bytes of an event struct `T` with `fill` applied, at an odd address (one byte into an
    /// over-long buffer), to be decoded as the engine's data pointer.
    fn odd_bytes<T>(fill: impl FnOnce(&mut [u8])) -> Vec<u8> {
        let mut bytes = vec![0u8; std::mem::size_of::<T>() + 1];
        fill(&mut bytes[1..]);
        bytes
    }

    fn put(bytes: &mut [u8], at: usize, value: &[u8]) {
        bytes[at..at + value.len()].copy_from_slice(value);
    }

    #[test]
    fn damage_events_with_any_paralyzer_byte_decode_without_reading_it() {
        use std::mem::offset_of;
        // A paralyzer byte the C side may hold (C bools are one byte; nothing stops 2 or 0xff),
        // with damage 0.0: both damage events decode to what they say.
        for paralyzer in [0u8, 1, 2, 0x7f, 0xff] {
            let unit = odd_bytes::<SUnitDamagedEvent>(|b| {
                put(b, offset_of!(SUnitDamagedEvent, unit), &5i32.to_ne_bytes());
                put(
                    b,
                    offset_of!(SUnitDamagedEvent, attacker),
                    &(-1i32).to_ne_bytes(),
                );
                put(
                    b,
                    offset_of!(SUnitDamagedEvent, damage),
                    &0.0f32.to_ne_bytes(),
                );
                b[offset_of!(SUnitDamagedEvent, paralyzer)] = paralyzer;
            });
            // SAFETY: the bytes hold a whole struct of the topic's size, read field by field unaligned.
            let decoded = unsafe { decode(EVENT_UNIT_DAMAGED as c_int, unit[1..].as_ptr().cast()) };
            assert_eq!(
                decoded,
                Ok(Decoded::Event(Event::UnitDamaged {
                    unit: 5,
                    attacker: None,
                    damage: 0.0
                })),
                "paralyzer byte {paralyzer}"
            );
            let enemy = odd_bytes::<SEnemyDamagedEvent>(|b| {
                put(
                    b,
                    offset_of!(SEnemyDamagedEvent, enemy),
                    &9i32.to_ne_bytes(),
                );
                put(
                    b,
                    offset_of!(SEnemyDamagedEvent, attacker),
                    &3i32.to_ne_bytes(),
                );
                put(
                    b,
                    offset_of!(SEnemyDamagedEvent, damage),
                    &1.0f32.to_ne_bytes(),
                );
                b[offset_of!(SEnemyDamagedEvent, paralyzer)] = paralyzer;
            });
            let decoded =
                // SAFETY: the bytes hold a whole struct of the topic's size, read field by field unaligned.
                unsafe { decode(EVENT_ENEMY_DAMAGED as c_int, enemy[1..].as_ptr().cast()) };
            assert_eq!(
                decoded,
                Ok(Decoded::Event(Event::EnemyDamaged {
                    enemy: 9,
                    attacker: Some(3),
                    damage: 1.0
                })),
                "paralyzer byte {paralyzer}"
            );
        }
    }

    #[test]
    fn frames_and_damage_are_clamped_at_the_boundary() {
        let update = |frame: i32| {
            let e = SUpdateEvent { frame };
            // SAFETY: the payload is a live struct of the topic's type.
            unsafe { decode(EVENT_UPDATE as c_int, (&e as *const SUpdateEvent).cast()) }
        };
        assert_eq!(
            update(i32::MAX),
            Ok(Decoded::Event(Event::Update { frame: MAX_FRAME }))
        );
        assert_eq!(
            update(i32::MIN),
            Ok(Decoded::Event(Event::Update { frame: 0 }))
        );
        assert_eq!(update(77), Ok(Decoded::Event(Event::Update { frame: 77 })));
        // The largest frame plus a day of frames still fits an i32.
        assert!(MAX_FRAME.checked_add(30 * 86_400).is_some());
        for (damage, expected) in [
            (f32::NAN, 0.0),
            (f32::INFINITY, MAX_DAMAGE),
            (f32::NEG_INFINITY, 0.0),
            (-5.0, 0.0),
            (f32::MAX, MAX_DAMAGE),
            (12.5, 12.5),
        ] {
            let e = SUnitDamagedEvent {
                unit: 1,
                attacker: 2,
                damage,
                ..Default::default()
            };
            // SAFETY: the payload is a live struct of the topic's type.
            let decoded = unsafe {
                decode(
                    EVENT_UNIT_DAMAGED as c_int,
                    (&e as *const SUnitDamagedEvent).cast(),
                )
            };
            assert_eq!(
                decoded,
                Ok(Decoded::Event(Event::UnitDamaged {
                    unit: 1,
                    attacker: Some(2),
                    damage: expected
                })),
                "{damage}"
            );
        }
    }

    #[test]
    fn unknown_topics_and_null_data_are_not_events() {
        assert_eq!(
            // SAFETY: an unknown topic's payload is never read.
            unsafe { decode(999, std::ptr::null()) },
            Ok(Decoded::Unknown(999))
        );
        assert_eq!(
            // SAFETY: an unknown topic's payload is never read.
            unsafe { decode(-4, std::ptr::null()) },
            Ok(Decoded::Unknown(-4))
        );
        // SAFETY: a null payload is refused before it is read.
        assert!(unsafe { decode(EVENT_UPDATE as c_int, std::ptr::null()) }.is_err());
        assert_eq!(
            // SAFETY: a null payload is refused before it is read.
            unsafe { decode(EVENT_INIT as c_int, std::ptr::null()) },
            Ok(Decoded::Init)
        );
    }
}

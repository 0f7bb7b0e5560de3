//! The event generator: one step of a run picks an AI id and sends it a life-cycle fault, a bad
//! event or an ordinary one.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use spring_ai_sys::*;
use std::collections::BTreeMap;
use std::ffi::{c_int, c_void, CString};
use std::path::PathBuf;

use crate::table::table_for;
use crate::world::*;
use crate::{entry, Report};

/// An event struct as 64-bit words (aligned for any of them; 64 bytes is more than the largest).
pub(crate) type Words = [u64; 8];

pub(crate) fn words_of<T: Copy>(value: T) -> Words {
    let mut words = [0u64; 8];
    assert!(std::mem::size_of::<T>() <= std::mem::size_of::<Words>());
    // SAFETY: `words` is large enough and aligned for `T` (align <= 8); `T` is plain data.
    unsafe { std::ptr::write(words.as_mut_ptr().cast::<T>(), value) };
    words
}

pub(crate) struct Run {
    pub(crate) rng: ChaCha8Rng,
    pub(crate) report: Report,
    pub(crate) work: PathBuf,
    pub(crate) user_files: Vec<(PathBuf, Vec<u8>)>,
    pub(crate) message: CString,
}

impl Run {
    fn send(&mut self, ai: c_int, topic: c_int, data: *const c_void) {
        self.report.events += 1;
        // SAFETY: `data` is null or points to a live struct of at least the topic's size, whose
        // pointer fields (only EVENT_MESSAGE's is read) are null or valid strings.
        let answer = unsafe { (entry().handle_event)(ai, topic, data) };
        if answer != 0 {
            self.report.nonzero_answers += 1;
        }
    }

    fn send_words(&mut self, ai: c_int, topic: EventTopic, words: Words) {
        self.send(ai, topic as c_int, words.as_ptr().cast());
    }

    fn init(&mut self, ai: c_int) {
        self.report.inits += 1;
        let was_live = state().as_ref().is_some_and(|s| s.live.contains(&ai));
        if was_live {
            self.report.second_inits += 1;
        }
        self.new_options(ai);
        // SAFETY: the table lives for the whole process.
        let answer = unsafe { (entry().init)(ai, table_for(ai)) };
        if answer != 0 {
            self.report.nonzero_answers += 1;
        }
        if let Some(s) = state().as_mut() {
            s.live.insert(ai);
        }
        let init = SInitEvent {
            skirmishAIId: ai,
            callback: table_for(ai),
        };
        self.send_words(ai, EVENT_INIT, words_of(init));
    }

    pub(crate) fn release(&mut self, ai: c_int, with_event: bool) {
        if with_event {
            self.send_words(ai, EVENT_RELEASE, words_of(SReleaseEvent { reason: 0 }));
        } else {
            self.report.releases_without_event += 1;
        }
        // SAFETY: releasing an id is valid whether or not it is live.
        let answer = unsafe { (entry().release)(ai) };
        if answer != 0 {
            self.report.nonzero_answers += 1;
        }
        if let Some(s) = state().as_mut() {
            s.live.remove(&ai);
        }
    }

    /// New lobby options for `ai` (id 0 gets hostile files and values).
    fn new_options(&mut self, ai: c_int) {
        let files: Vec<String> = self
            .user_files
            .iter()
            .map(|(p, _)| p.display().to_string())
            .collect();
        let fifo = self.work.join("fifo").display().to_string();
        let pick =
            |rng: &mut ChaCha8Rng, from: &[&str]| from[rng.random_range(0..from.len())].to_string();
        let mut options = BTreeMap::new();
        let epsilon = pick(&mut self.rng, &["0", "0.1", "1", "-3", "NaN", "x"]);
        options.insert("epsilon".to_string(), epsilon);
        let policy = pick(&mut self.rng, &["rule", "learned", "??"]);
        options.insert("builder_policy".to_string(), policy);
        if ai == 0 {
            let mut paths = vec![
                "/dev/zero".to_string(),
                fifo,
                String::new(),
                "/nonexistent".into(),
            ];
            paths.extend(files);
            for key in ["pretrained", "pretrained_attack"] {
                let p = paths[self.rng.random_range(0..paths.len())].clone();
                options.insert(key.to_string(), p);
            }
            let learning = pick(&mut self.rng, &["on", "off", "maybe"]);
            options.insert("learning".to_string(), learning);
            let level = pick(&mut self.rng, &["info", "trace", "bogus", "off"]);
            options.insert("log_level".to_string(), level);
        } else {
            options.insert("learning".to_string(), "on".to_string());
            options.insert("log_level".to_string(), "info".to_string());
        }
        with(ai, |w| {
            w.options = options
                .into_iter()
                .map(|(k, v)| (k, CString::new(v).unwrap_or_default()))
                .collect();
        });
    }

    /// A unit id: mostly one the world knows, sometimes anything.
    fn unit_id(&mut self, ai: c_int, enemy: bool) -> c_int {
        let known = with(ai, |w| {
            let pool = if enemy { &w.enemies } else { &w.own };
            if pool.is_empty() {
                None
            } else {
                let k = w.rng.random_range(0..pool.len());
                pool.keys().nth(k).copied()
            }
        });
        match (known, self.rng.random_range(0..10)) {
            (Some(id), 0..=7) => id,
            (_, 8) => [-1, 0, c_int::MAX, c_int::MIN][self.rng.random_range(0..4)],
            _ => self.rng.random_range(-5..500),
        }
    }

    pub(crate) fn step(&mut self) {
        let ai = IDS[self.rng.random_range(0..IDS.len())];
        let live = state().as_ref().is_some_and(|s| s.live.contains(&ai));
        if !live {
            if self.rng.random_bool(0.05) {
                // An event for an instance that does not exist.
                self.send_words(ai, EVENT_UPDATE, words_of(SUpdateEvent { frame: 1 }));
            } else {
                self.init(ai);
            }
            return;
        }
        let roll = self.rng.random_range(0..10_000);
        match roll {
            0..=4 => self.release(ai, true),
            5..=7 => self.release(ai, false),
            8..=10 => self.init(ai),
            11..=13 => {
                self.report.second_event_inits += 1;
                let init = SInitEvent {
                    skirmishAIId: ai,
                    callback: table_for(ai),
                };
                self.send_words(ai, EVENT_INIT, words_of(init));
            }
            14..=113 => {
                self.report.invalid_topics += 1;
                const ODD: [c_int; 6] = [-1, 28, 29, 1000, c_int::MAX, c_int::MIN];
                let topic = ODD[self.rng.random_range(0..ODD.len())];
                let words: Words = self.rng.random();
                self.send(ai, topic, words.as_ptr().cast());
            }
            114..=213 => {
                self.report.null_data_events += 1;
                let topic = self.rng.random_range(0..=27);
                self.send(ai, topic, std::ptr::null());
            }
            214..=513 => {
                self.report.random_byte_events += 1;
                // Any topic but INIT and RELEASE (those are the life cycle's).
                let topic = self.rng.random_range(3..=27);
                let mut words: Words = self.rng.random();
                if topic == EVENT_MESSAGE as c_int {
                    // The one pointer the library reads must be a string (or null).
                    let message = SMessageEvent {
                        player: words[0] as c_int,
                        message: if self.rng.random() {
                            self.message.as_ptr()
                        } else {
                            std::ptr::null()
                        },
                    };
                    words = words_of(message);
                }
                self.send(ai, topic, words.as_ptr().cast());
            }
            _ => self.ordinary_event(ai),
        }
    }

    /// An event as the engine sends them (with hostile ids and numbers now and then).
    fn ordinary_event(&mut self, ai: c_int) {
        let roll = self.rng.random_range(0..100);
        if roll < 45 {
            let frame = with(ai, |w| {
                w.frame = if w.chance(0.002) {
                    [c_int::MAX, c_int::MIN, -1, c_int::MAX - 5][w.rng.random_range(0..4)]
                } else {
                    w.frame.saturating_add(1).max(0)
                };
                w.frame
            });
            self.send_words(ai, EVENT_UPDATE, words_of(SUpdateEvent { frame }));
            return;
        }
        let unit = self.unit_id(ai, false);
        let enemy = self.unit_id(ai, true);
        let attacker = if self.rng.random() { enemy } else { -1 };
        let damage = with(ai, |w| w.float(25.0));
        let words = match roll {
            45..=54 => {
                let (id, def) = with(ai, |w| {
                    let id = w.new_unit();
                    let def = DEFS[w.rng.random_range(0..DEFS.len())];
                    let pos = w.pos([400.0, 10.0, 400.0]);
                    w.own.insert(id, (def, pos));
                    (id, def)
                });
                let _ = def;
                words_of(SUnitCreatedEvent {
                    unit: id,
                    builder: unit,
                })
                .map_topic(EVENT_UNIT_CREATED)
            }
            55..=62 => words_of(SUnitFinishedEvent { unit }).map_topic(EVENT_UNIT_FINISHED),
            63..=68 => words_of(SUnitIdleEvent { unit }).map_topic(EVENT_UNIT_IDLE),
            69..=70 => words_of(SUnitMoveFailedEvent { unit }).map_topic(EVENT_UNIT_MOVE_FAILED),
            71..=74 => {
                let e = SUnitDamagedEvent {
                    unit,
                    attacker,
                    damage,
                    weaponDefId: self.rng.random_range(-1..5),
                    ..Default::default()
                };
                (damage_words(e, self.rng.random()), EVENT_UNIT_DAMAGED)
            }
            75..=77 => {
                with(ai, |w| w.own.remove(&unit));
                words_of(SUnitDestroyedEvent { unit, attacker }).map_topic(EVENT_UNIT_DESTROYED)
            }
            78 => words_of(SUnitGivenEvent {
                unitId: unit,
                oldTeamId: self.rng.random_range(-1..4),
                newTeamId: self.rng.random_range(-1..4),
            })
            .map_topic(EVENT_UNIT_GIVEN),
            79 => words_of(SUnitCapturedEvent {
                unitId: unit,
                oldTeamId: self.rng.random_range(-1..4),
                newTeamId: self.rng.random_range(-1..4),
            })
            .map_topic(EVENT_UNIT_CAPTURED),
            80..=84 => {
                let id = with(ai, |w| {
                    let id = w.new_unit();
                    let def = DEFS[w.rng.random_range(0..DEFS.len())];
                    let pos = w.pos([1500.0, 10.0, 1500.0]);
                    w.enemies.insert(id, (def, pos));
                    id
                });
                words_of(SEnemyEnterLOSEvent { enemy: id }).map_topic(EVENT_ENEMY_ENTER_LOS)
            }
            85..=86 => words_of(SEnemyLeaveLOSEvent { enemy }).map_topic(EVENT_ENEMY_LEAVE_LOS),
            87 => words_of(SEnemyEnterRadarEvent { enemy }).map_topic(EVENT_ENEMY_ENTER_RADAR),
            88 => words_of(SEnemyLeaveRadarEvent { enemy }).map_topic(EVENT_ENEMY_LEAVE_RADAR),
            89..=91 => {
                let e = SEnemyDamagedEvent {
                    enemy,
                    attacker: unit,
                    damage,
                    ..Default::default()
                };
                (damage_words(e, self.rng.random()), EVENT_ENEMY_DAMAGED)
            }
            92..=93 => {
                with(ai, |w| w.enemies.remove(&enemy));
                words_of(SEnemyDestroyedEvent {
                    enemy,
                    attacker: unit,
                })
                .map_topic(EVENT_ENEMY_DESTROYED)
            }
            94 => words_of(SEnemyCreatedEvent { enemy }).map_topic(EVENT_ENEMY_CREATED),
            95 => words_of(SEnemyFinishedEvent { enemy }).map_topic(EVENT_ENEMY_FINISHED),
            96..=97 => words_of(SCommandFinishedEvent {
                unitId: unit,
                commandId: -1,
                commandTopicId: self.rng.random_range(-2..100),
            })
            .map_topic(EVENT_COMMAND_FINISHED),
            _ => {
                let message = SMessageEvent {
                    player: self.rng.random_range(-1..8),
                    message: self.message.as_ptr(),
                };
                words_of(message).map_topic(EVENT_MESSAGE)
            }
        };
        self.send_words(ai, words.1, words.0);
    }
}

fn set_byte(words: &mut Words, at: usize, value: u8) {
    let (word, byte) = (at / 8, at % 8);
    let mut bytes = words[word].to_ne_bytes();
    bytes[byte] = value;
    words[word] = u64::from_ne_bytes(bytes);
}

/// The damage events, whose C bool `paralyzer` the fuzzer fills with any byte.
pub(crate) trait DamageEvent: Copy {
    const PARALYZER_OFFSET: usize;
}

impl DamageEvent for SUnitDamagedEvent {
    const PARALYZER_OFFSET: usize = std::mem::offset_of!(SUnitDamagedEvent, paralyzer);
}

impl DamageEvent for SEnemyDamagedEvent {
    const PARALYZER_OFFSET: usize = std::mem::offset_of!(SEnemyDamagedEvent, paralyzer);
}

/// `event` as words, its `paralyzer` holding `paralyzer` (a byte C's `_Bool` may never hold).
pub(crate) fn damage_words<E: DamageEvent>(event: E, paralyzer: u8) -> Words {
    let mut words = words_of(event);
    set_byte(&mut words, E::PARALYZER_OFFSET, paralyzer);
    words
}

trait MapTopic {
    fn map_topic(self, topic: EventTopic) -> (Words, EventTopic);
}

impl MapTopic for Words {
    fn map_topic(self, topic: EventTopic) -> (Words, EventTopic) {
        (self, topic)
    }
}

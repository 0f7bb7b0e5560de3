//! The four functions the engine looks up in `libSkirmishAI.so`, and the per-instance state.
//!
//! Each engine AI instance (one per team running brAIIn) gets a [`Slot`] in the instance map:
//! its own [`Ai`] and [`EngineGame`]; two instances share nothing else. Every entry point runs
//! behind `catch_unwind`: a panic is written to the instance's engine log with its message and
//! location and becomes a non-zero answer, never an unwind into the engine. The engine acts only
//! on the answer to EVENT_INIT (non-zero disables the instance); after a panic in a later event
//! the instance carries on with the next one.

use super::bindings::{LOS_Working, LevelOfSupport, SSkirmishAICallback, SSkirmishAILibrary};
use super::engine::{Callback, EngineGame};
use super::events::{self, Decoded};
use super::logger;
use crate::ai::Ai;
use crate::game::{Event, Game};
use log::LevelFilter;
use std::cell::RefCell;
use std::collections::{BTreeMap, VecDeque};
use std::ffi::{c_char, c_int, c_void};
use std::panic::{self, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, Once, PoisonError, TryLockError};

/// Answers of the entry points (0: success).
const OK: c_int = 0;
const ERR_NO_CALLBACK: c_int = 1;
const ERR_UNKNOWN_INSTANCE: c_int = 2;
const ERR_BAD_EVENT: c_int = 3;
const ERR_SETUP: c_int = 4;
const ERR_PANIC: c_int = 10;

/// The lobby option naming the log level (see AIOptions.lua).
const LOG_LEVEL_OPTION: &str = "log_level";
/// Fault injection for testing the panic containment in a real host: the AI panics when it
/// handles the UPDATE of this frame (not in AIOptions.lua: not meant for players).
const PANIC_FRAME_OPTION: &str = "debug_panic_frame";

/// An AI and the engine it plays through.
struct Instance {
    ai: Ai,
    game: EngineGame,
    panic_frame: Option<i32>,
}

impl Instance {
    /// The instance ends without (or after) EVENT_RELEASE: save what it learnt, wait for its saves.
    fn end(&mut self) {
        self.ai.end(&mut self.game);
    }

    fn handle(&mut self, event: &Event) {
        if let (Event::Update { frame }, Some(at)) = (event, self.panic_frame) {
            if *frame == at {
                panic!("{PANIC_FRAME_OPTION}: panicking at frame {frame} as asked");
            }
        }
        self.ai.handle_event(&mut self.game, event);
    }
}

struct Slot {
    callback: Callback,
    team: i32,
    level: LevelFilter,
    instance: Mutex<Instance>,
    /// Events that arrived while the instance was busy: the engine can deliver an event from
    /// inside a call we make (e.g. a unit created by an order), and the AI is not re-entrant.
    pending: Mutex<VecDeque<Event>>,
    /// Set when the instance was released (or replaced by a second init) while it was busy
    /// further up this thread's stack: whoever holds it ends it once its events are done.
    ended: AtomicBool,
}

impl Slot {
    /// End the instance (its final save) unless it is busy further up the stack; then it ends as
    /// soon as the event it is handling (and any queued behind it) is done.
    fn end(&self) {
        self.ended.store(true, Ordering::SeqCst);
        match self.instance.try_lock() {
            Ok(mut instance) => instance.end(),
            Err(TryLockError::Poisoned(poisoned)) => poisoned.into_inner().end(),
            Err(TryLockError::WouldBlock) => {
                log::debug!("instance busy; it ends when its current event is done")
            }
        }
    }
}

static INSTANCES: Mutex<BTreeMap<c_int, Arc<Slot>>> = Mutex::new(BTreeMap::new());

fn instances() -> std::sync::MutexGuard<'static, BTreeMap<c_int, Arc<Slot>>> {
    // The map is only inserted into and removed from; a panic elsewhere cannot leave it half-done.
    INSTANCES.lock().unwrap_or_else(PoisonError::into_inner)
}

fn slot(ai: c_int) -> Option<Arc<Slot>> {
    instances().get(&ai).cloned()
}

thread_local! {
    /// Message and location of the last panic on this thread, kept by our panic hook.
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Keep each panic's message and location for [`guarded`] to log through the engine, then hand
/// the panic to the hook that was installed before ours (the host's, or the default one), so a
/// host's own hook keeps working for its panics and ours.
fn install_panic_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            let message = braiin_ai::panic_text(info.payload());
            let at = info
                .location()
                .map(|l| format!(" at {}:{}", l.file(), l.line()))
                .unwrap_or_default();
            LAST_PANIC.with(|p| *p.borrow_mut() = Some(format!("{message}{at}")));
            previous(info);
        }));
    });
}

/// Run `f`, turning a panic into a log line in `callback`'s engine log and [`ERR_PANIC`].
fn guarded(callback: Callback, what: &str, f: impl FnOnce() -> c_int) -> c_int {
    match panic::catch_unwind(AssertUnwindSafe(f)) {
        Ok(answer) => answer,
        Err(payload) => {
            let message = LAST_PANIC
                .with(|p| p.borrow_mut().take())
                .unwrap_or_else(|| braiin_ai::panic_text(payload.as_ref()));
            // Straight to the engine, whatever the log level: this must be seen.
            callback.log(&format!("[error] panic in {what}: {message}"));
            ERR_PANIC
        }
    }
}

/// The compiler checks that our exports have exactly the types of the engine's library table
/// (whose C declaration tests/abi.rs checks against the engine's).
const _: SSkirmishAILibrary = SSkirmishAILibrary {
    getLevelOfSupportFor: Some(getLevelOfSupportFor),
    init: Some(init),
    release: Some(release),
    handleEvent: Some(handleEvent),
};

/// The engine asks whether we support its version: we are made for 106.0 and interface C 0.1.
#[no_mangle]
pub extern "C" fn getLevelOfSupportFor(
    _ai_name: *const c_char,
    _ai_version: *const c_char,
    _engine_version: *const c_char,
    _engine_number: c_int,
    _interface_name: *const c_char,
    _interface_version: *const c_char,
) -> LevelOfSupport {
    LOS_Working
}

/// A new AI instance: set up its engine wrapper and AI.
#[no_mangle]
pub extern "C" fn init(ai: c_int, callback: *const SSkirmishAICallback) -> c_int {
    let Some(callback) = Callback::new(ai, callback) else {
        eprintln!("{}: init({ai}) without a callback table", crate::SHORT_NAME);
        return ERR_NO_CALLBACK;
    };
    install_panic_hook();
    logger::install();
    let _scope = logger::enter(callback, LevelFilter::Info);
    guarded(callback, "init", || {
        let game = match EngineGame::new(callback) {
            Ok(game) => game,
            Err(e) => {
                log::error!("cannot set up instance {ai}: {e}");
                return ERR_SETUP;
            }
        };
        let level = match game.option(LOG_LEVEL_OPTION) {
            None => LevelFilter::Info,
            Some(text) => logger::parse_level(&text).unwrap_or_else(|| {
                log::warn!("unknown {LOG_LEVEL_OPTION} '{text}'; using info");
                LevelFilter::Info
            }),
        };
        let panic_frame = game
            .option(PANIC_FRAME_OPTION)
            .and_then(|f| f.trim().parse().ok());
        let slot = Arc::new(Slot {
            callback,
            team: game.team(),
            level,
            instance: Mutex::new(Instance {
                ai: Ai::new(),
                game,
                panic_frame,
            }),
            pending: Mutex::new(VecDeque::new()),
            ended: AtomicBool::new(false),
        });
        let old = instances().insert(ai, slot);
        if let Some(old) = old {
            log::warn!("instance {ai} was initialised twice; the old one ends (and saves) first");
            let _old_scope = logger::enter(old.callback, old.level);
            old.end();
        }
        log::debug!("instance {ai} set up (version {})", crate::VERSION);
        OK
    })
}

/// The instance is unloaded (normally after its EVENT_RELEASE): it ends, saving what it learnt if
/// EVENT_RELEASE did not already, and its state is dropped.
#[no_mangle]
pub extern "C" fn release(ai: c_int) -> c_int {
    let Some(slot) = instances().remove(&ai) else {
        eprintln!(
            "{}: release({ai}) of an unknown instance",
            crate::SHORT_NAME
        );
        return ERR_UNKNOWN_INSTANCE;
    };
    let _scope = logger::enter(slot.callback, slot.level);
    guarded(slot.callback, "release", || {
        log::debug!("instance {ai} released");
        slot.end();
        drop(slot);
        OK
    })
}

/// One engine event for one instance.
#[no_mangle]
pub extern "C" fn handleEvent(ai: c_int, topic: c_int, data: *const c_void) -> c_int {
    let Some(slot) = slot(ai) else {
        eprintln!(
            "{}: event {topic} for unknown instance {ai}",
            crate::SHORT_NAME
        );
        return ERR_UNKNOWN_INSTANCE;
    };
    let _scope = logger::enter(slot.callback, slot.level);
    guarded(slot.callback, &format!("event {topic}"), || {
        // SAFETY: `data` is what the engine passed with `topic`.
        let event = match unsafe { events::decode(topic, data) } {
            Ok(Decoded::Event(event)) => event,
            Ok(Decoded::Init) => Event::Init { team: slot.team },
            Ok(Decoded::Ignored(name)) => {
                log::trace!("event {name} ignored");
                return OK;
            }
            Ok(Decoded::Unknown(topic)) => {
                log::debug!("unknown event topic {topic} ignored");
                return OK;
            }
            Err(e) => {
                log::error!("bad event {topic}: {e}");
                return ERR_BAD_EVENT;
            }
        };
        deliver(&slot, event);
        OK
    })
}

/// Hand an event to the AI, or queue it if the AI is busy with an event further up the stack.
fn deliver(slot: &Slot, event: Event) {
    let mut instance = match slot.instance.try_lock() {
        Ok(instance) => instance,
        // An earlier event panicked while the AI ran: it stays in play with what state it has.
        Err(TryLockError::Poisoned(poisoned)) => poisoned.into_inner(),
        Err(TryLockError::WouldBlock) => {
            slot.pending
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .push_back(event);
            return;
        }
    };
    if slot.ended.load(Ordering::SeqCst) {
        log::debug!("event after the instance ended ignored");
        return;
    }
    instance.handle(&event);
    loop {
        let next = slot
            .pending
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .pop_front();
        let Some(next) = next else { break };
        instance.handle(&next);
    }
    // Released (or replaced) from inside one of our calls into the engine: end it now.
    if slot.ended.load(Ordering::SeqCst) {
        instance.end();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;
    use std::sync::atomic::AtomicUsize;

    static HOST_HOOK_SAW: AtomicUsize = AtomicUsize::new(0);
    static LOGGED: Mutex<Vec<String>> = Mutex::new(Vec::new());

    unsafe extern "C" fn log_line(_ai: c_int, text: *const c_char) {
        // SAFETY: `Callback::log` passes a NUL-terminated string.
        let text = unsafe { CStr::from_ptr(text) }
            .to_string_lossy()
            .into_owned();
        LOGGED.lock().unwrap().push(text);
    }

    #[test]
    fn our_panic_hook_keeps_the_message_and_chains_to_the_hook_before_it() {
        // The host's hook, installed before the library's first init.
        let default = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if braiin_ai::panic_text(info.payload()).contains("chain marker") {
                HOST_HOOK_SAW.fetch_add(1, Ordering::SeqCst);
            } else {
                default(info);
            }
        }));
        install_panic_hook();
        // SAFETY: the table is plain data, all of it optional function pointers (None when zero).
        let mut table: SSkirmishAICallback = unsafe { std::mem::zeroed() };
        table.Log_log = Some(log_line);
        let callback = Callback::new(3, &table).unwrap();
        let answer = guarded(callback, "a test", || panic!("chain marker {}", 1));
        assert_eq!(answer, ERR_PANIC);
        assert_eq!(
            HOST_HOOK_SAW.load(Ordering::SeqCst),
            1,
            "the host's hook ran"
        );
        let logged = LOGGED.lock().unwrap().clone();
        assert!(
            logged.iter().any(
                |l| l.starts_with("[error] panic in a test: chain marker 1 at ")
                    && l.contains("exports.rs")
            ),
            "{logged:?}"
        );
    }
}

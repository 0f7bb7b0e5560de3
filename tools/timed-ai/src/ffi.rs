//! The engine's side (`init`, `release`, `handleEvent`, exported under the C interface's names)
//! and the wrapped library's. The only module with `unsafe`: calling the engine's callbacks and
//! the wrapped library's functions, reading event payloads.

use std::ffi::{c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use libloading::Library;

use crate::frames::{report_line, FrameTimes};
use spring_ai_sys::SSkirmishAICallback;

/// The wrapped AI's library, beside ours in the timed AI's directory.
pub const WRAPPED_LIB: &str = "wrapped-libSkirmishAI.so";

/// Event topics as the engine numbers them (`spring_ai_sys` declares them unsigned; the entry
/// point receives a C int).
const EVENT_RELEASE: c_int = spring_ai_sys::EVENT_RELEASE as c_int;
const EVENT_UPDATE: c_int = spring_ai_sys::EVENT_UPDATE as c_int;

type InitFn = unsafe extern "C" fn(ai: c_int, callback: *const c_void) -> c_int;
type ReleaseFn = unsafe extern "C" fn(ai: c_int) -> c_int;
type HandleEventFn = unsafe extern "C" fn(ai: c_int, topic: c_int, data: *const c_void) -> c_int;

/// The wrapped library and its entry points (an AI may leave out init and release, as the
/// engine allows).
struct Wrapped {
    _library: Library,
    init: Option<InitFn>,
    release: Option<ReleaseFn>,
    handle_event: HandleEventFn,
}

fn load(path: &Path) -> Result<Wrapped, String> {
    // SAFETY: loading a Skirmish AI library runs its initialisers, as the engine's own loading
    // would; the symbols are the C interface's, with the engine's signatures.
    unsafe {
        let library = Library::new(path)
            .map_err(|e| format!("cannot load the wrapped AI {}: {e}", path.display()))?;
        let handle_event = *library
            .get::<HandleEventFn>(b"handleEvent\0")
            .map_err(|e| format!("{} exports no handleEvent: {e}", path.display()))?;
        let init = library.get::<InitFn>(b"init\0").ok().map(|s| *s);
        let release = library.get::<ReleaseFn>(b"release\0").ok().map(|s| *s);
        Ok(Wrapped {
            _library: library,
            init,
            release,
            handle_event,
        })
    }
}

/// Loaded at the first init (the path comes from the engine), for the library's lifetime.
static WRAPPED: OnceLock<Result<Wrapped, String>> = OnceLock::new();

/// One AI instance (the engine runs one per team it plays, all from one library).
struct Instance {
    id: c_int,
    /// The engine's callback table, valid until this instance's release.
    callback: usize,
    short_name: String,
    version: String,
    team: i32,
    wall: FrameTimes,
    cpu: FrameTimes,
    init_call: Duration,
    release_event: Duration,
}

static INSTANCES: Mutex<Vec<Instance>> = Mutex::new(Vec::new());

fn with_instance(id: c_int, f: impl FnOnce(&mut Instance)) {
    let mut instances = INSTANCES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(instance) = instances.iter_mut().find(|i| i.id == id) {
        f(instance);
    }
}

fn callback_head(callback: usize) -> Option<&'static SSkirmishAICallback> {
    // SAFETY: the engine's callback table outlives the AI instance it was given to, and has the
    // layout spring_ai_sys declares (checked against the engine's header by tests/abi.rs).
    unsafe { (callback as *const SSkirmishAICallback).as_ref() }
}

fn info_value(callback: usize, id: c_int, key: &str) -> Option<String> {
    let get = callback_head(callback)?.SkirmishAI_Info_getValueByKey?;
    let key = CString::new(key).ok()?;
    // SAFETY: the engine returns a NUL-terminated string it owns, or null.
    let value = unsafe { get(id, key.as_ptr()) };
    if value.is_null() {
        return None;
    }
    // SAFETY: non-null, NUL-terminated, valid during this call.
    Some(
        unsafe { CStr::from_ptr(value) }
            .to_string_lossy()
            .into_owned(),
    )
}

fn team_of(callback: usize, id: c_int) -> i32 {
    match callback_head(callback).and_then(|h| h.SkirmishAI_getTeamId) {
        // SAFETY: the engine's function for this AI's id.
        Some(team_id) => unsafe { team_id(id) },
        None => -1,
    }
}

/// A line into the engine's infolog (stderr when the engine gave no log function).
fn log(callback: usize, id: c_int, text: &str) {
    let log = callback_head(callback).and_then(|h| h.Log_log);
    match (log, CString::new(text.replace('\0', " "))) {
        // SAFETY: the engine copies the NUL-terminated text during the call.
        (Some(log), Ok(text)) => unsafe { log(id, text.as_ptr()) },
        _ => eprintln!("{text}"),
    }
}

/// Finds and loads the wrapped library from the AI's data dir; registers the instance.
fn prepare(id: c_int, callback: usize) -> Result<&'static Wrapped, String> {
    let data_dir =
        info_value(callback, id, "dataDir").ok_or("the engine gave no dataDir for this AI")?;
    let wrapped = WRAPPED
        .get_or_init(|| load(&Path::new(&data_dir).join(WRAPPED_LIB)))
        .as_ref()
        .map_err(Clone::clone)?;
    let instance = Instance {
        id,
        callback,
        short_name: info_value(callback, id, "shortName").unwrap_or_else(|| "?".into()),
        version: info_value(callback, id, "version").unwrap_or_else(|| "?".into()),
        team: team_of(callback, id),
        wall: FrameTimes::default(),
        cpu: FrameTimes::default(),
        init_call: Duration::ZERO,
        release_event: Duration::ZERO,
    };
    let mut instances = INSTANCES.lock().unwrap_or_else(|e| e.into_inner());
    instances.retain(|i| i.id != id);
    instances.push(instance);
    Ok(wrapped)
}

/// CPU time of the calling thread (the engine's, which runs the AI), zero if unavailable. Unlike
/// the wall clock it does not run on while the thread waits for a core.
fn thread_cpu_time() -> Duration {
    let mut now = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `now` is a valid timespec to fill.
    if unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut now) } != 0 {
        return Duration::ZERO;
    }
    Duration::new(now.tv_sec as u64, now.tv_nsec as u32)
}

fn wrapped() -> Option<&'static Wrapped> {
    WRAPPED.get().and_then(|w| w.as_ref().ok())
}

/// # Safety
/// Called by the engine with a valid callback table for this AI id.
#[no_mangle]
pub unsafe extern "C" fn init(id: c_int, callback: *const c_void) -> c_int {
    let callback = callback as usize;
    let prepared = catch_unwind(|| prepare(id, callback))
        .unwrap_or_else(|_| Err("panic while preparing the timed AI".into()));
    let wrapped = match prepared {
        Ok(w) => w,
        Err(message) => {
            let _ = catch_unwind(|| log(callback, id, &format!("timed-ai: {message}")));
            return 1;
        }
    };
    let Some(wrapped_init) = wrapped.init else {
        return 0;
    };
    let started = Instant::now();
    // SAFETY: forwarding the engine's own arguments to the wrapped AI's init.
    let result = unsafe { wrapped_init(id, callback as *const c_void) };
    let spent = started.elapsed();
    let _ = catch_unwind(|| with_instance(id, |i| i.init_call = spent));
    result
}

/// # Safety
/// Called by the engine with the id of an AI it initialised.
#[no_mangle]
pub unsafe extern "C" fn release(id: c_int) -> c_int {
    let Some(wrapped) = wrapped() else {
        return 0;
    };
    // SAFETY: forwarding the engine's call to the wrapped AI.
    let result = wrapped.release.map_or(0, |r| unsafe { r(id) });
    let _ = catch_unwind(|| {
        let instance = {
            let mut instances = INSTANCES.lock().unwrap_or_else(|e| e.into_inner());
            let at = instances.iter().position(|i| i.id == id);
            at.map(|at| instances.remove(at))
        };
        if let Some(i) = instance {
            let line = report_line(
                &i.short_name,
                &i.version,
                i.team,
                &i.wall.report(),
                &i.cpu.report(),
                i.init_call,
                i.release_event,
            );
            log(i.callback, id, &line);
        }
    });
    result
}

/// # Safety
/// Called by the engine with an event payload of the topic's type.
#[no_mangle]
pub unsafe extern "C" fn handleEvent(id: c_int, topic: c_int, data: *const c_void) -> c_int {
    let Some(wrapped) = wrapped() else {
        return 1;
    };
    let frame = (topic == EVENT_UPDATE && !data.is_null())
        // SAFETY: an UPDATE's payload starts with its frame number (SUpdateEvent).
        .then(|| unsafe { *(data as *const c_int) });
    // the wall-clock window lies inside the CPU-time one, so it holds none of the clock_gettime calls
    let cpu_started = thread_cpu_time();
    let started = Instant::now();
    // SAFETY: forwarding the engine's own arguments to the wrapped AI.
    let result = unsafe { (wrapped.handle_event)(id, topic, data) };
    let spent = started.elapsed();
    let cpu_spent = thread_cpu_time().saturating_sub(cpu_started);
    let _ = catch_unwind(AssertUnwindSafe(|| {
        with_instance(id, |i| {
            if topic == EVENT_RELEASE {
                i.release_event += spent;
                return;
            }
            if let Some(frame) = frame {
                i.wall.start_frame(frame);
                i.cpu.start_frame(frame);
            }
            i.wall.add(spent);
            i.cpu.add(cpu_spent);
        })
    }));
    result
}

//! A `log` backend that writes into the engine's log (infolog.txt shows the lines as
//! `Skirmish AI <BrAIIn-version>: ...`).
//!
//! Several AI instances share one library, so a line must reach the log of the instance that is
//! running: every entry point opens a [`Scope`] naming its instance, and the logger writes through
//! the innermost open scope of the current thread. Outside any scope (no engine call in progress)
//! lines go to stderr.

use super::engine::Callback;
use log::{LevelFilter, Log, Metadata, Record};
use std::cell::RefCell;
use std::sync::Once;

thread_local! {
    static SCOPES: RefCell<Vec<(Callback, LevelFilter)>> = const { RefCell::new(Vec::new()) };
}

struct EngineLogger;

static LOGGER: EngineLogger = EngineLogger;

/// Install the logger (once per process; a logger installed earlier by a host program wins).
pub(super) fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        if log::set_logger(&LOGGER).is_ok() {
            // Filtering is per instance (in `enabled`), so the global filter lets everything by.
            log::set_max_level(LevelFilter::Trace);
        }
    });
}

/// While alive, log lines of this thread go to `callback`'s instance, filtered at `level`.
pub(super) struct Scope(());

pub(super) fn enter(callback: Callback, level: LevelFilter) -> Scope {
    SCOPES.with(|s| s.borrow_mut().push((callback, level)));
    Scope(())
}

impl Drop for Scope {
    fn drop(&mut self) {
        SCOPES.with(|s| s.borrow_mut().pop());
    }
}

fn current() -> Option<(Callback, LevelFilter)> {
    SCOPES.with(|s| s.borrow().last().copied())
}

impl Log for EngineLogger {
    fn enabled(&self, metadata: &Metadata) -> bool {
        let level = current().map_or(LevelFilter::Info, |(_, level)| level);
        metadata.level() <= level
    }

    fn log(&self, record: &Record) {
        if !self.enabled(record.metadata()) {
            return;
        }
        let text = format!(
            "[{}] {}",
            record.level().as_str().to_lowercase(),
            record.args()
        );
        match current() {
            Some((callback, _)) => callback.log(&text),
            None => eprintln!("{} {text}", crate::SHORT_NAME),
        }
    }

    fn flush(&self) {}
}

/// Parse a log level as AIOptions.lua spells it (`error`, `warn`, `info`, `debug`, `trace`, `off`).
pub(super) fn parse_level(text: &str) -> Option<LevelFilter> {
    text.trim().parse().ok()
}

//! `braiin-timed-ai`: a Skirmish AI library that plays by forwarding every call of the engine,
//! unchanged, to another AI's library, and measures the wall-clock time spent inside that AI's
//! `handleEvent` per game frame. It gives every AI (bundled C++ AIs and brAIIn alike) the same
//! yardstick.
//!
//! `braiin install-timed` (crate braiin-sim) installs it next to a mirror of the wrapped AI's
//! files, as `<data dir>/AI/Skirmish/<ShortName>/<version>-timed/`:
//!
//! ```text
//! libSkirmishAI.so          this library (a copy: every timed AI needs its own file)
//! wrapped-libSkirmishAI.so  -> the wrapped AI's library
//! AIInfo.lua                the wrapped AI's, with the version changed
//! ...                       -> every other file of the wrapped AI (configs, options)
//! ```
//!
//! The short name stays the wrapped AI's, so the engine's data-dir callbacks (which look under
//! `AI/Skirmish/<ShortName>/<version>/`) still find its files in the mirror.
//!
//! Events between the engine's UPDATE of frame f and the next UPDATE belong to frame f (the
//! engine sends UPDATE first in each frame); events before the first UPDATE belong to frame 0.
//! The RELEASE event is timed on its own, not in a frame. At `release` the AI writes one line
//! to the engine's infolog (see [`frames::Report::line`]), e.g.
//!
//! ```text
//! timed-ai KAIK 0.13 team 0: handleEvent time per frame: median 1.50 us, p99 49.10 us,
//! max 15321.00 us (frame 0), mean 4.20 us, total 75.600 ms over 18000 frames; init call 2.0 us,
//! release event 3.1 us
//! ```
//! (one line in the log).

mod ffi;
pub mod frames;

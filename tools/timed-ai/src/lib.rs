//! `braiin-timed-ai`: a Skirmish AI library that plays by forwarding every call of the engine,
//! unchanged, to another AI's library, and measures the time spent inside that AI's `handleEvent`
//! per game frame, by the wall clock and by the engine thread's CPU time (which does not run on
//! while the thread waits for a core on a busy machine). It gives every AI (bundled C++ AIs and
//! brAIIn alike) the same yardstick.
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
//! to the engine's infolog (see [`frames::report_line`]), e.g.
//!
//! ```text
//! timed-ai KAIK 0.13-timed team 0: handleEvent time per frame: median 0.90 us, p99 84.30 us,
//! max 41730.70 us (frame 0), later max 3580.00 us (frame 660), mean 6.50 us, total 104.200 ms
//! over 16118 frames; thread CPU time per frame: median 1.20 us, ... ; init call 3.1 us,
//! release event 957.1 us
//! ```
//! (one line in the log; "later max" is the slowest frame after the first). Each clock reading
//! costs a little: the CPU-time figures of NullAI, which does nothing, show that floor (about
//! 0.3 µs per event); the wall-clock window lies inside the CPU-time one and holds no system call.

#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

mod ffi;
pub mod frames;
pub mod report_format;

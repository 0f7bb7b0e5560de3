//! The starts of the log lines that other programs read (the match runner, `braiin cost`, the
//! engine tests). The AI writes each line with its tag and readers find it by the same constant, so
//! the two cannot drift apart.

/// `BrAIIn init: team T, game 'G', N unit defs`
pub const INIT_TAG: &str = "BrAIIn init: ";
/// `economy frame F: metal cur/storage +income -usage, energy …` every 300 frames.
pub const ECONOMY_TAG: &str = "economy frame ";
/// `status frame F: builders …` once a game minute.
pub const STATUS_TAG: &str = "status frame ";
/// `BrAIIn summary: …` at release.
pub const SUMMARY_TAG: &str = "BrAIIn summary: ";
/// `handle_event time per frame: median X us, p99 Y us, max Z us over N frames` at release.
pub const FRAME_COST_TAG: &str = "handle_event time per frame: ";
/// `BrAIIn release: reason R`
pub const RELEASE_TAG: &str = "BrAIIn release: ";
/// `BrAIIn game file: PATH (N unit defs, B bytes, frame F)` once the `dump_game` option's file is
/// written.
pub const GAME_FILE_TAG: &str = "BrAIIn game file: ";

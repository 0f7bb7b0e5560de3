//! The engine boundary in the real engine: spring-headless 106 loads BrAIIn from a private data
//! dir and plays the test game against NullAI. From infolog.txt the test wants BrAIIn's init line
//! (team, game name, a positive number of unit defs), its economy reports, a metal extractor it
//! built and saw finished, and a clean release; the engine must exit with 0. The AI is also told
//! (option `debug_panic_frame`) to panic in one UPDATE: the panic must show in the log, be the only
//! error, and the AI must play on after it (economy reports, orders, release).
//!
//! Needs the release library (`cargo xtask test` builds it first; or name one with
//! $BRAIIN_AI_LIB) and spring-headless (Debian's `spring`); without either it fails and says so.

use braiin_ai::log_lines::{ECONOMY_TAG, INIT_TAG};
use braiin_harness::install::{install_ai, release_ai_library};
use braiin_harness::{play, MatchConfig};

/// Game minutes to play: the commander needs about two to build its first extractor.
const MINUTES: f64 = 6.0;
/// The frame whose UPDATE panics inside the AI (fault injection).
const PANIC_FRAME: i32 = 450;

/// BrAIIn's own lines of the engine log, without the engine's prefix.
fn braiin_lines(infolog: &str) -> Vec<String> {
    let tag = format!("-{}>: ", braiin_ai::VERSION);
    infolog
        .lines()
        .filter(|l| l.contains("Skirmish AI <"))
        .filter_map(|l| l.split_once(&tag).map(|(_, msg)| msg.to_string()))
        .collect()
}

#[test]
fn spring_headless_loads_braiin_and_it_plays_and_releases_cleanly() {
    let lib = release_ai_library();
    let data = tempfile::tempdir().unwrap();
    let installed = install_ai(&lib, data.path()).unwrap();
    assert!(installed.join("libSkirmishAI.so").is_file());

    let mut config = MatchConfig::new(&["BrAIIn", "NullAI"], MINUTES, 2);
    config.data_dirs.push(data.path().to_path_buf());
    let options = &mut config.ais[0].options;
    options.push(("log_level".into(), "debug".into()));
    options.push(("debug_panic_frame".into(), PANIC_FRAME.to_string()));
    // play() fails unless the engine exited with 0.
    let summary = play(&config).unwrap_or_else(|e| panic!("the match failed: {e}"));
    let lines = braiin_lines(&summary.infolog);
    let report = || format!("BrAIIn's log lines:\n{}", lines.join("\n"));
    let logged = |prefix: &str| lines.iter().any(|l| l.starts_with(prefix));
    println!("{}", report());

    let init = lines
        .iter()
        .find_map(|l| l.strip_prefix(&format!("[info] {INIT_TAG}")))
        .unwrap_or_else(|| panic!("no init line; {}", report()));
    assert!(init.starts_with("team 0, game '"), "init line: {init}");
    let defs: u32 = init
        .rsplit_once(", ")
        .and_then(|(_, n)| n.strip_suffix(" unit defs"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("init line without a unit def count: {init}"));
    assert!(defs > 0, "init line: {init}");

    let economy = lines
        .iter()
        .filter(|l| l.starts_with(&format!("[info] {ECONOMY_TAG}")))
        .count();
    let expected = (MINUTES * 60.0 * 30.0 / 300.0) as usize;
    assert!(
        economy + 1 >= expected,
        "{economy} economy lines, {expected} expected; {}",
        report()
    );

    assert!(
        logged("[info] built metal extractor unit "),
        "no finished metal extractor reported; {}",
        report()
    );
    let mexes: u32 = summary.teams[0]
        .built
        .iter()
        .filter(|(name, _)| name.as_str() == "mex")
        .map(|(_, n)| *n)
        .sum();
    assert!(
        mexes >= 1,
        "the game counted no finished extractor of ours: {:?}",
        summary.teams[0].built
    );

    assert!(
        logged("[info] BrAIIn release: reason "),
        "no release line; {}",
        report()
    );
    // The injected panic, caught and logged, is the only error; reports go on after it.
    let trouble: Vec<&String> = lines
        .iter()
        .filter(|l| l.starts_with("[error]") || l.contains("panic"))
        .collect();
    let injected =
        format!("[error] panic in event 3: debug_panic_frame: panicking at frame {PANIC_FRAME}");
    assert!(
        trouble.len() == 1 && trouble[0].starts_with(&injected),
        "expected only the injected panic, got: {trouble:?}"
    );
    let after = lines
        .iter()
        .skip_while(|l| !l.starts_with(&injected))
        .filter(|l| l.starts_with(&format!("[info] {ECONOMY_TAG}")))
        .count();
    assert!(
        after >= 3,
        "only {after} economy reports after the panic; {}",
        report()
    );
}

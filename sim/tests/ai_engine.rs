//! BrAIIn in the real engine: spring-headless on the generated test game, against NullAI. Within 20
//! game minutes it must build labs, produce units from them and destroy the enemy commander.
//!
//! Needs the release library (`cargo xtask test` builds it first) and spring-headless (Debian's
//! `spring` package); without them the test fails and says what is missing.

use braiin_sim::engine::{play, MatchConfig, Outcome};
use std::path::{Path, PathBuf};

/// The release directory of the target dir these tests were built in.
fn release_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    // <target>/<profile>/deps/<test binary>
    let target = exe
        .parent()
        .and_then(Path::parent)
        .and_then(Path::parent)
        .expect("test binary lives in <target>/<profile>/deps");
    target.join("release")
}

/// Installs the release library as `AI/Skirmish/BrAIIn/<version>/` under `data_dir`.
fn install_braiin(data_dir: &Path) {
    let lib = release_dir().join("libbraiin.so");
    assert!(
        lib.is_file(),
        "{} is missing: build it with `cargo build --release -p braiin` (cargo xtask test does)",
        lib.display()
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root");
    let dir = data_dir
        .join("AI/Skirmish")
        .join(braiin::SHORT_NAME)
        .join(braiin::VERSION);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(&lib, dir.join("libSkirmishAI.so")).unwrap();
    let info = std::fs::read_to_string(root.join("AIInfo.lua")).unwrap();
    std::fs::write(
        dir.join("AIInfo.lua"),
        info.replace("@VERSION@", braiin::VERSION),
    )
    .unwrap();
    std::fs::copy(root.join("AIOptions.lua"), dir.join("AIOptions.lua")).unwrap();
}

#[test]
fn braiin_beats_nullai_in_spring_headless() {
    let data = tempfile::tempdir().unwrap();
    install_braiin(data.path());
    let mut config = MatchConfig::new(&["BrAIIn", "NullAI"], 20.0, 3);
    config.data_dirs.push(data.path().to_path_buf());
    let summary = play(&config).unwrap_or_else(|e| panic!("the match failed: {e}"));
    let ours = &summary.teams[0];
    println!(
        "{:?} after {:.0} game s, winner {:?}\n{:#?}",
        summary.outcome, summary.game_seconds, summary.winner, summary.teams
    );
    assert!(
        ours.built_of("kbotlab") >= 1,
        "no lab built: {:?}",
        ours.built
    );
    assert!(
        ours.built_of("lightkbot") >= 1,
        "no units produced: {:?}",
        ours.built
    );
    assert_eq!(
        summary.outcome,
        Outcome::Victory,
        "no victory in 20 game minutes"
    );
    assert_eq!(summary.winner, Some(0), "BrAIIn did not win");
    assert!(
        !summary.teams[1].commander_alive,
        "the enemy commander survived"
    );
}

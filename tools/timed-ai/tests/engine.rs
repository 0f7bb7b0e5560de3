//! The timing wrapper in the real engine: spring-headless plays bundled AIs behind it (installed
//! by `braiin_harness::timed::install_timed`), and each must play as without it and leave its report
//! in the infolog. Needs spring-headless (Debian's `spring`) and the release build of the wrapper
//! (`cargo xtask test` builds it first; or name one with $BRAIIN_TIMED_AI_LIB): cargo builds no
//! cdylib for a package's own tests.

use braiin_harness::install::release_artifact;
use braiin_harness::timed::{
    install_timed, search_dirs, CostLine, TimedAi, WRAPPER_ENV, WRAPPER_FILE,
};
use braiin_harness::{play, AiSpec, MatchConfig, Outcome};
use std::path::{Path, PathBuf};

/// The release wrapper of the target dir this test was built in, or $BRAIIN_TIMED_AI_LIB.
fn release_wrapper() -> PathBuf {
    let lib = release_artifact(WRAPPER_FILE, WRAPPER_ENV);
    assert!(
        lib.is_file(),
        "{} is missing: build it with `cargo build --release -p braiin-timed-ai` (cargo xtask test does) \
         or set {WRAPPER_ENV}",
        lib.display()
    );
    lib
}

fn timed(ai: &str, into: &Path) -> TimedAi {
    install_timed(
        &AiSpec::new(ai),
        &search_dirs(&[]),
        &release_wrapper(),
        into,
    )
    .expect("install")
}

/// NullAI against itself, both timed (one library, two instances): one report per team, a frame
/// for each of the 30 frames per game second.
#[test]
fn wrapped_null_ais_report_every_frame() {
    let dir = tempfile::tempdir().unwrap();
    let null = timed("NullAI", dir.path());
    let mut config = MatchConfig::new(&[], 1.0, 2);
    config.ais = vec![null.spec(), null.spec()];
    config.data_dirs = vec![dir.path().to_path_buf()];
    let summary = play(&config).expect("match");
    assert_eq!(summary.outcome, Outcome::TimeLimit, "{summary}");
    assert_eq!(summary.teams[0].ai, "NullAI 0.1-timed");
    let mut lines = CostLine::all_in(&summary.infolog);
    lines.sort_by_key(|l| l.team);
    assert_eq!(lines.len(), 2, "{}", summary.infolog);
    for (team, line) in lines.iter().enumerate() {
        assert_eq!(line.team, team as i32);
        assert_eq!(
            (line.short_name.as_str(), line.version.as_str()),
            ("NullAI", "0.1-timed")
        );
        // frames 0 to 1800, and those the engine runs before it stops after the time limit
        for figures in [line.wall, line.cpu] {
            assert!(figures.frames > 60 * 30, "{line:?}");
            assert!(figures.max_frame < figures.frames as i64, "{line:?}");
            assert!(
                figures.max_us >= figures.p99_us && figures.p99_us >= figures.median_us,
                "{line:?}"
            );
            // the total is printed to the microsecond
            assert!(
                figures.total_ms * 1000.0 >= figures.max_us - 0.5,
                "{line:?}"
            );
        }
    }
}

/// KAIK behind the wrapper still plays (its orders go straight to the engine through the
/// callbacks it was given): within 4 game minutes it builds extractors and a lab, and its
/// report counts every frame it played.
#[test]
fn wrapped_kaik_plays_and_reports() {
    let dir = tempfile::tempdir().unwrap();
    let kaik = timed("KAIK", dir.path());
    assert!(
        kaik.dir.join("AIOptions.lua").is_file(),
        "the mirror links KAIK's files"
    );
    let mut config = MatchConfig::new(&[], 4.0, 1);
    config.ais = vec![kaik.spec(), "NullAI:0.1".parse().unwrap()];
    config.data_dirs = vec![dir.path().to_path_buf()];
    let summary = play(&config).expect("match");
    let team = &summary.teams[0];
    assert_eq!(team.ai, "KAIK 0.13-timed");
    assert!(team.built_of("mex") >= 2, "{summary}");
    assert!(team.built_of("kbotlab") >= 1, "{summary}");
    let line = CostLine::all_in(&summary.infolog)
        .into_iter()
        .find(|l| l.team == 0)
        .expect("KAIK's report");
    assert_eq!(line.short_name, "KAIK");
    assert!(line.wall.frames > 4 * 60 * 30, "{line:?}");
    assert_eq!(line.cpu.frames, line.wall.frames);
    assert!(
        line.wall.total_ms > 0.0 && line.cpu.total_ms > 0.0,
        "{line:?}"
    );
}

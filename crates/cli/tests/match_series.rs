//! The `braiin` command as a user runs it.

use braiin_harness::engine_installed;

fn engine_present() {
    assert!(
        engine_installed(),
        "spring-headless is not installed: `cargo xtask setup` installs the Debian package `spring`"
    );
}

#[test]
fn a_series_goes_on_past_a_failed_match_and_reports_it() {
    engine_present();
    // Every match of this series fails (no such AI): each failure is its own JSON line, the
    // series still runs all three, and the command exits non-zero.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_braiin"))
        .args([
            "match",
            "--ai",
            "NullAI",
            "--ai",
            "NoSuchAI",
            "--minutes",
            "1",
        ])
        .args(["--seed", "4", "--repeat", "3", "--json"])
        .output()
        .expect("braiin runs");
    assert!(
        !out.status.success(),
        "failed matches make the command fail"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect();
    let seeds: Vec<u64> = lines.iter().filter_map(|l| l["seed"].as_u64()).collect();
    assert_eq!(seeds, vec![4, 5, 6], "{stdout}");
    assert!(lines
        .iter()
        .all(|l| l["error"].as_str().is_some_and(|e| e.contains("NoSuchAI"))));
    assert!(String::from_utf8_lossy(&out.stderr).contains("3 of 3 matches failed"));
}

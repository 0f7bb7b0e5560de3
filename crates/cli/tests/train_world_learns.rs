//! The builders' learning raises the greedy win rate: a small `braiin train-world` run, from empty
//! tables, on held-out seeds against both scripted opponents, and after it the learned builders
//! beat the rule playing with the same attack table. Simulated games replay exactly and the run's
//! result does not depend on the number of threads, so this is one fixed measurement of the code
//! as it is, not a sample that may come out either way. It is one training seed's: from other
//! first seeds the same run ends within a win of the rule (docs/results.md), so a pass says what
//! this run learns is unchanged, not that learning gains from any start.

use braiin_harness::install::release_artifact;

/// Training games of the run, and held-out games per opponent at each evaluation.
const GAMES: u32 = 2048;
const EVAL_GAMES: u32 = 32;

/// Wins and losses of the builders following `policy` after `after` games, over both opponents,
/// from `eval.csv`.
fn results(eval_csv: &str, after: u32, policy: &str) -> (u32, u32) {
    let header: Vec<&str> = eval_csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (at, builders, wins, losses) = (
        column("after_games"),
        column("builders"),
        column("wins"),
        column("losses"),
    );
    eval_csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|r| r[at] == after.to_string() && r[builders] == policy)
        .fold((0, 0), |(w, l), r| {
            (
                w + r[wins].parse::<u32>().unwrap(),
                l + r[losses].parse::<u32>().unwrap(),
            )
        })
}

#[test]
fn a_small_training_run_raises_the_greedy_win_rate() {
    let braiin = release_artifact("braiin", "BRAIIN_CLI");
    assert!(
        braiin.is_file(),
        "{} is missing: `cargo build --release -p braiin-cli` (cargo xtask test does)",
        braiin.display()
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tw");
    let status = std::process::Command::new(&braiin)
        .args(["train-world", "--games", &GAMES.to_string()])
        .args(["--eval-every", &GAMES.to_string()])
        .args(["--eval-games", &EVAL_GAMES.to_string()])
        .arg("--out")
        .arg(&out)
        .env("RUST_LOG", "error")
        .status()
        .expect("braiin runs");
    assert!(status.success(), "braiin train-world failed");
    let eval_csv = std::fs::read_to_string(out.join("eval.csv")).unwrap();
    let before = results(&eval_csv, 0, "learned");
    let after = results(&eval_csv, GAMES, "learned");
    let rule = results(&eval_csv, GAMES, "rule");
    println!(
        "learned builders: {before:?} (wins, losses) before training, {after:?} after; \
         the rule after: {rule:?}"
    );
    assert!(
        after.0 > before.0 && after.1 <= before.1,
        "{after:?} (wins, losses) after {GAMES} games, {before:?} before:\n{eval_csv}"
    );
    assert!(
        after.0 > rule.0 && after.1 <= rule.1,
        "the learned builders {after:?} against the rule's {rule:?}:\n{eval_csv}"
    );
}

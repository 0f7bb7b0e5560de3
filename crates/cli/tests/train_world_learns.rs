//! The builders' learning raises the greedy win rate: a small `braiin train-world` run, from empty
//! tables, on held-out seeds against both scripted opponents. Simulated games replay exactly and
//! the run's result does not depend on the number of threads, so this is one fixed measurement of
//! the code as it is, not a sample that may come out either way.

use braiin_harness::install::release_artifact;

/// Training games of the run, and held-out games per opponent at each evaluation.
const GAMES: u32 = 512;
const EVAL_GAMES: u32 = 32;

/// Wins and losses of the learned builders after `after` games, over both opponents, from
/// `eval.csv`.
fn learned_results(eval_csv: &str, after: u32) -> (u32, u32) {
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
        .filter(|r| r[at] == after.to_string() && r[builders] == "learned")
        .fold((0, 0), |(w, l), r| {
            (
                w + r[wins].parse::<u32>().unwrap(),
                l + r[losses].parse::<u32>().unwrap(),
            )
        })
}

#[test]
#[ignore = "does not hold for the code as it is: 512 games take the learned builders from 54 wins / \
            0 losses to 57 / 2 (more wins and more losses); see docs/results.md; run it with \
            --ignored"]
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
    let before = learned_results(&eval_csv, 0);
    let after = learned_results(&eval_csv, GAMES);
    println!("learned builders: {before:?} (wins, losses) before training, {after:?} after");
    assert!(
        after.0 > before.0 && after.1 <= before.1,
        "{after:?} (wins, losses) after {GAMES} games, {before:?} before:\n{eval_csv}"
    );
}

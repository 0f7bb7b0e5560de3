//! `braiin train-world`: the whole AI learns over many games in the frame-stepped world, against
//! the scripted opponents, with the tables the real-engine AI uses.
//!
//! Every game's start positions are moved a little by its seed (the test map has only four start
//! arrangements, and a simulated game replays exactly).
//!
//! Training games are played one after another with learning on; brAIIn keeps its builders' table,
//! its visit counts and its attack table in `<out>/learned/<game>/`, exactly as it does in a Spring
//! write dir. Before the first game and every `--eval-every` games, brAIIn plays held-out seeds
//! greedily (learning off, no exploration) against each opponent, twice: with the builders following
//! the learned table (`builder_policy=learned`) and following the rule (`builder_policy=rule`, so
//! only the attack table's learning shows). That learning curve is the measure, since the training
//! games themselves explore.
//!
//! Writes `games.csv` (every training game), `eval.csv` (every evaluation),
//! `eval_win_rate.svg/png`, `eval_win_minutes.svg/png`, and the tables. Start a real-engine game
//! from them with the `pretrained` and `pretrained_attack` options (the command prints them).

use crate::report::plot::{line_chart, Chart, Series};
use crate::{progress, write_csv};
use anyhow::{bail, Context, Result};
use braiin_ai::ai::store;
use braiin_ai::game::Pos;
use braiin_sim::world::{try_play, PlayerKind, Seat, SimMap, SimSummary, WorldConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Evaluation seeds start here, far from the training seeds.
pub const EVAL_SEED_BASE: u64 = 1_000_001;

/// Arguments of `braiin train-world`.
#[derive(clap::Args, Debug)]
pub struct TrainWorldArgs {
    /// Training games.
    #[arg(long, default_value_t = 200)]
    pub games: u32,
    /// Time limit of every game, in game minutes.
    #[arg(long, default_value_t = 20.0)]
    pub minutes: f64,
    /// Opponents, played in turn (repeatable).
    #[arg(long = "opponent", value_enum, default_values_t = [PlayerKind::Scripted, PlayerKind::Attacker])]
    pub opponents: Vec<PlayerKind>,
    /// Seed of the first training game; game k plays seed SEED + k (start positions and map).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Evaluate every this many training games (and always before the first and after the last).
    #[arg(long, default_value_t = 25)]
    pub eval_every: u32,
    /// Held-out games per opponent and builders' policy at each evaluation (seeds from 1000001).
    #[arg(long, default_value_t = 16)]
    pub eval_games: u32,
    /// Exploration while training (the AI's `epsilon` option).
    #[arg(long, default_value_t = 0.1)]
    pub epsilon: f64,
    /// Who decides for the builders in the training games (`learned` or `rule`; with the rule the
    /// builders' table learns off-policy).
    #[arg(long, default_value = "learned", value_parser = ["learned", "rule"])]
    pub builder_policy: String,
    /// Output directory; its `learned/` holds the tables.
    #[arg(long, default_value = "out/train-world")]
    pub out: PathBuf,
    /// Go on from the tables already in OUT instead of removing them first.
    #[arg(long)]
    pub resume: bool,
}

/// How one game went for brAIIn (team 0).
#[derive(Clone, Debug, PartialEq)]
pub struct GameRecord {
    pub seed: u64,
    pub opponent: PlayerKind,
    pub won: bool,
    pub lost: bool,
    pub game_seconds: f64,
    pub metal_produced: f64,
    pub enemy_buildings_destroyed: u32,
    pub units_lost: u32,
}

impl GameRecord {
    fn of(summary: &SimSummary, opponent: PlayerKind) -> Self {
        let us = &summary.teams[0];
        GameRecord {
            seed: summary.seed,
            opponent,
            won: summary.winner == Some(0),
            lost: summary.winner.is_some_and(|w| w != 0),
            game_seconds: summary.game_seconds,
            metal_produced: us.metal_produced,
            enemy_buildings_destroyed: us.enemy_buildings_destroyed,
            units_lost: us.units_lost,
        }
    }

    fn result(&self) -> &'static str {
        match (self.won, self.lost) {
            (true, _) => "win",
            (_, true) => "loss",
            _ => "time_limit",
        }
    }
}

/// Who decides for the builders in an evaluation (the AI's `builder_policy` option).
pub const EVAL_POLICIES: [&str; 2] = ["learned", "rule"];

/// One evaluation against one opponent.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub after_games: u32,
    pub opponent: PlayerKind,
    /// `learned` or `rule`: the builders' policy.
    pub builders: &'static str,
    pub games: usize,
    pub wins: usize,
    pub losses: usize,
    /// Mean game minutes of the wins (NaN without a win).
    pub mean_win_minutes: f64,
    pub mean_metal_per_minute: f64,
}

impl Evaluation {
    fn of(
        after_games: u32,
        opponent: PlayerKind,
        builders: &'static str,
        records: &[GameRecord],
    ) -> Self {
        let win_minutes: Vec<f64> = records
            .iter()
            .filter(|r| r.won)
            .map(|r| r.game_seconds / 60.0)
            .collect();
        let metal_per_minute: Vec<f64> = records
            .iter()
            .map(|r| r.metal_produced / (r.game_seconds / 60.0).max(1e-9))
            .collect();
        Evaluation {
            after_games,
            opponent,
            builders,
            games: records.len(),
            wins: win_minutes.len(),
            losses: records.iter().filter(|r| r.lost).count(),
            mean_win_minutes: mean(&win_minutes),
            mean_metal_per_minute: mean(&metal_per_minute),
        }
    }

    pub fn win_rate(&self) -> f64 {
        self.wins as f64 / self.games.max(1) as f64
    }
}

/// The mean (NaN for none).
fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// An opponent's name as the command line spells it.
fn name(kind: PlayerKind) -> String {
    format!("{kind:?}").to_lowercase()
}

/// The world of one game: brAIIn with the tables in `out` against `opponent`.
fn config(
    seed: u64,
    minutes: f64,
    opponent: PlayerKind,
    out: &Path,
    options: &[(&str, String)],
) -> WorldConfig {
    let mut braiin = Seat::from(PlayerKind::Braiin).with_data_dir(out);
    for (key, value) in options {
        braiin = braiin.with_option(key, value);
    }
    // The duel is on the test map with the seed's start arrangement.
    let mut config = WorldConfig::duel(seed, braiin, opponent).minutes(minutes);
    jitter_starts(&mut config.map, seed);
    config
}

/// Start positions move by up to this many elmos along each axis, chosen by the seed.
const START_JITTER: f32 = 96.0;

/// The test map has four start arrangements and a simulated game replays exactly, so without a
/// change of the starts every fourth seed would play the same game again.
fn jitter_starts(map: &mut SimMap, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x0057_a875);
    let moved: Vec<Pos> = map
        .start_positions
        .iter()
        .map(|p| {
            let dx = rng.random_range(-START_JITTER..=START_JITTER);
            let dz = rng.random_range(-START_JITTER..=START_JITTER);
            map.clamp(Pos::new(p.x + dx, p.y, p.z + dz))
        })
        .collect();
    map.start_positions = moved;
}

/// Greedy games on the held-out seeds against each opponent, with each builders' policy (in
/// parallel: they only read the tables).
pub fn evaluate(
    out: &Path,
    minutes: f64,
    opponents: &[PlayerKind],
    games: u32,
    after_games: u32,
) -> Result<Vec<Evaluation>> {
    let mut evaluations = Vec::new();
    for builders in EVAL_POLICIES {
        let greedy = [
            ("learning", "off".to_string()),
            ("epsilon", "0".to_string()),
            ("builder_policy", builders.to_string()),
        ];
        for &opponent in opponents {
            let records = (0..games as u64)
                .into_par_iter()
                .map(|k| {
                    let summary =
                        try_play(config(EVAL_SEED_BASE + k, minutes, opponent, out, &greedy))?;
                    Ok(GameRecord::of(&summary, opponent))
                })
                .collect::<Result<Vec<_>>>()?;
            evaluations.push(Evaluation::of(after_games, opponent, builders, &records));
        }
    }
    Ok(evaluations)
}

/// Trains and evaluates as `args` says; returns the training games and the evaluations.
pub fn train_world(args: &TrainWorldArgs) -> Result<(Vec<GameRecord>, Vec<Evaluation>)> {
    if !(args.minutes.is_finite() && args.minutes > 0.0 && args.minutes <= 600.0) {
        bail!("--minutes must be in (0, 600], got {}", args.minutes);
    }
    if !(0.0..=1.0).contains(&args.epsilon) {
        bail!("--epsilon must be in [0, 1], got {}", args.epsilon);
    }
    if args.opponents.contains(&PlayerKind::Braiin) {
        bail!("--opponent braiin: both players would save into the same tables");
    }
    let learned = args.out.join("learned");
    if !args.resume && learned.exists() {
        std::fs::remove_dir_all(&learned)
            .with_context(|| format!("removing old tables in {}", learned.display()))?;
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let training = [
        ("epsilon", args.epsilon.to_string()),
        ("builder_policy", args.builder_policy.clone()),
    ];
    let mut evaluations = evaluate(&args.out, args.minutes, &args.opponents, args.eval_games, 0)?;
    let mut records = Vec::with_capacity(args.games as usize);
    let bar = progress(args.games as u64, "training games");
    for k in 0..args.games {
        let opponent = args.opponents[k as usize % args.opponents.len()];
        let seed = args.seed + k as u64;
        let summary = try_play(config(seed, args.minutes, opponent, &args.out, &training))?;
        records.push(GameRecord::of(&summary, opponent));
        bar.inc(1);
        let played = k + 1;
        if played == args.games || (args.eval_every > 0 && played % args.eval_every == 0) {
            evaluations.extend(evaluate(
                &args.out,
                args.minutes,
                &args.opponents,
                args.eval_games,
                played,
            )?);
        }
    }
    bar.finish_and_clear();
    Ok((records, evaluations))
}

fn write_outputs(out: &Path, records: &[GameRecord], evaluations: &[Evaluation]) -> Result<()> {
    let rows: Vec<Vec<String>> = records
        .iter()
        .enumerate()
        .map(|(k, r)| {
            vec![
                (k + 1).to_string(),
                r.seed.to_string(),
                name(r.opponent),
                r.result().into(),
                format!("{:.1}", r.game_seconds),
                format!("{:.1}", r.metal_produced),
                r.enemy_buildings_destroyed.to_string(),
                r.units_lost.to_string(),
            ]
        })
        .collect();
    write_csv(
        &out.join("games.csv"),
        &[
            "game",
            "seed",
            "opponent",
            "result",
            "game_seconds",
            "metal_produced",
            "enemy_buildings_destroyed",
            "units_lost",
        ],
        &rows,
    )?;
    let rows: Vec<Vec<String>> = evaluations
        .iter()
        .map(|e| {
            vec![
                e.after_games.to_string(),
                name(e.opponent),
                e.builders.to_string(),
                e.games.to_string(),
                e.wins.to_string(),
                e.losses.to_string(),
                format!("{:.3}", e.win_rate()),
                format!("{:.2}", e.mean_win_minutes),
                format!("{:.1}", e.mean_metal_per_minute),
            ]
        })
        .collect();
    write_csv(
        &out.join("eval.csv"),
        &[
            "after_games",
            "opponent",
            "builders",
            "games",
            "wins",
            "losses",
            "win_rate",
            "mean_win_minutes",
            "metal_per_minute",
        ],
        &rows,
    )?;
    let mut kinds: Vec<(PlayerKind, &str)> = evaluations
        .iter()
        .map(|e| (e.opponent, e.builders))
        .collect();
    kinds.sort_by_key(|&(o, b)| (name(o), b));
    kinds.dedup();
    let curve = |value: &dyn Fn(&Evaluation) -> f64| -> Vec<Series> {
        kinds
            .iter()
            .map(|&(o, b)| Series {
                name: format!("vs {}, builders {b}", name(o)),
                points: evaluations
                    .iter()
                    .filter(|e| e.opponent == o && e.builders == b)
                    .map(|e| (e.after_games as f64, value(e)))
                    .collect(),
            })
            .collect()
    };
    line_chart(
        &out.join("eval_win_rate"),
        &Chart {
            title: "Greedy play on held-out seeds: share of games won",
            x_label: "training games",
            y_label: "win rate",
            series: &curve(&|e| e.win_rate()),
            lines: &[],
        },
    )?;
    line_chart(
        &out.join("eval_win_minutes"),
        &Chart {
            title: "Greedy play on held-out seeds: game minutes to a win",
            x_label: "training games",
            y_label: "mean minutes of the wins",
            series: &curve(&|e| e.mean_win_minutes),
            lines: &[],
        },
    )?;
    Ok(())
}

/// `braiin train-world`.
pub fn run(args: &TrainWorldArgs) -> Result<()> {
    let started = std::time::Instant::now();
    let (records, evaluations) = train_world(args)?;
    write_outputs(&args.out, &records, &evaluations)?;
    println!(
        "{} training games in {:.1} s; greedy evaluations on {} held-out seeds per opponent:",
        records.len(),
        started.elapsed().as_secs_f64(),
        args.eval_games
    );
    println!("after_games opponent  builders wins losses win_minutes metal/min");
    for e in &evaluations {
        println!(
            "{:>11} {:<9} {:<8} {:>4} {:>6} {:>11.2} {:>9.1}",
            e.after_games,
            name(e.opponent),
            e.builders,
            e.wins,
            e.losses,
            e.mean_win_minutes,
            e.mean_metal_per_minute
        );
    }
    let tables = args
        .out
        .join("learned")
        .join(store::game_dir_name(&braiin_sim::testgame::game_type()));
    println!(
        "wrote {}/games.csv, eval.csv, eval_win_rate.svg/png, eval_win_minutes.svg/png",
        args.out.display()
    );
    println!(
        "tables in {}; start a real-engine game from them with\n  --ai-option pretrained={} --ai-option pretrained_attack={}",
        tables.display(),
        tables.join("builders.bin").display(),
        tables.join("attack.json").display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(out: &Path, games: u32) -> TrainWorldArgs {
        TrainWorldArgs {
            games,
            minutes: 4.0,
            opponents: vec![PlayerKind::Scripted, PlayerKind::Attacker],
            seed: 1,
            eval_every: 1,
            eval_games: 2,
            epsilon: 0.1,
            builder_policy: "learned".into(),
            out: out.to_path_buf(),
            resume: false,
        }
    }

    fn tables(out: &Path) -> PathBuf {
        out.join("learned")
            .join(store::game_dir_name(&braiin_sim::testgame::game_type()))
    }

    #[test]
    fn training_games_keep_tables_and_evaluations_only_read_them() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("tw");
        let (records, evaluations) = train_world(&args(&out, 2)).unwrap();
        assert_eq!(records.len(), 2);
        assert_eq!(
            (records[0].opponent, records[1].opponent),
            (PlayerKind::Scripted, PlayerKind::Attacker),
            "opponents in turn"
        );
        // Before training, after game 1 and after game 2; each against both opponents with both
        // builders' policies.
        let after: Vec<u32> = evaluations.iter().map(|e| e.after_games).collect();
        assert_eq!(after, [0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2]);
        let policies: Vec<&str> = evaluations[..4].iter().map(|e| e.builders).collect();
        assert_eq!(policies, ["learned", "learned", "rule", "rule"]);
        assert!(evaluations.iter().all(|e| e.games == 2));
        let dir_of_tables = tables(&out);
        for file in ["builders.bin", "builders_visits.bin", "attack.json"] {
            assert!(dir_of_tables.join(file).is_file(), "{file} saved");
        }
        // Greedy evaluation games do not write: the tables stay as the last training game left them.
        let before = std::fs::read(dir_of_tables.join("builders.bin")).unwrap();
        evaluate(&out, 4.0, &[PlayerKind::Scripted], 2, 2).unwrap();
        assert_eq!(
            std::fs::read(dir_of_tables.join("builders.bin")).unwrap(),
            before
        );
        // The two games were learnt from.
        let saved =
            braiin_learn::persist::load_unchecked(&dir_of_tables.join("builders.bin")).unwrap();
        assert_eq!(saved.episodes, 2);
        write_outputs(&out, &records, &evaluations).unwrap();
        let games_csv = std::fs::read_to_string(out.join("games.csv")).unwrap();
        assert_eq!(games_csv.lines().count(), 3, "{games_csv}");
        let eval_csv = std::fs::read_to_string(out.join("eval.csv")).unwrap();
        assert_eq!(eval_csv.lines().count(), 13, "{eval_csv}");
        for plot in ["eval_win_rate.png", "eval_win_minutes.svg"] {
            assert!(out.join(plot).is_file(), "{plot}");
        }
    }

    #[test]
    fn a_new_run_starts_fresh_unless_resumed() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("tw");
        let mut a = args(&out, 1);
        a.eval_games = 1;
        a.eval_every = 0;
        train_world(&a).unwrap();
        let table = tables(&out).join("builders.bin");
        let games = || {
            braiin_learn::persist::load_unchecked(&table)
                .unwrap()
                .episodes
        };
        assert_eq!(games(), 1);
        a.resume = true;
        train_world(&a).unwrap();
        assert_eq!(games(), 2, "resumed from the saved tables");
        a.resume = false;
        train_world(&a).unwrap();
        assert_eq!(games(), 1, "old tables removed first");
    }

    #[test]
    fn every_seed_moves_the_starts_its_own_way() {
        let starts = |seed| {
            let mut map =
                SimMap::test_map(braiin_sim::world::DEFAULT_MAP_SQUARES, 2, seed).unwrap();
            let plain = map.start_positions.clone();
            jitter_starts(&mut map, seed);
            (plain, map.start_positions)
        };
        let (plain_1, moved_1) = starts(1);
        let (plain_5, moved_5) = starts(5);
        // Seeds 1 and 5 share the start arrangement, and no longer the positions.
        assert_eq!(plain_1, plain_5);
        assert_ne!(moved_1, moved_5);
        assert_eq!(starts(1).1, moved_1, "the same seed, the same starts");
        for (p, q) in plain_1.iter().zip(&moved_1) {
            assert!((p.x - q.x).abs() <= START_JITTER && (p.z - q.z).abs() <= START_JITTER);
        }
    }

    #[test]
    fn bad_arguments_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let mut a = args(dir.path(), 1);
        a.opponents = vec![PlayerKind::Braiin];
        assert!(train_world(&a).unwrap_err().to_string().contains("braiin"));
        let mut a = args(dir.path(), 1);
        a.minutes = 0.0;
        assert!(train_world(&a).is_err());
        let mut a = args(dir.path(), 1);
        a.epsilon = 2.0;
        assert!(train_world(&a).is_err());
    }

    #[test]
    fn evaluations_count_wins_and_average_their_minutes() {
        let record = |won: bool, lost: bool, secs: f64| GameRecord {
            seed: 1,
            opponent: PlayerKind::Scripted,
            won,
            lost,
            game_seconds: secs,
            metal_produced: secs * 2.0,
            enemy_buildings_destroyed: 0,
            units_lost: 0,
        };
        let e = Evaluation::of(
            3,
            PlayerKind::Scripted,
            "rule",
            &[
                record(true, false, 600.0),
                record(true, false, 720.0),
                record(false, true, 300.0),
                record(false, false, 1200.0),
            ],
        );
        assert_eq!((e.games, e.wins, e.losses), (4, 2, 1));
        assert!((e.mean_win_minutes - 11.0).abs() < 1e-9);
        assert!((e.mean_metal_per_minute - 120.0).abs() < 1e-9);
        assert_eq!(e.win_rate(), 0.5);
    }
}

//! `braiin train-world`: the whole AI learns over many games in the frame-stepped world, against
//! the scripted opponents, with the tables the real-engine AI uses.
//!
//! Every game's start positions are moved a little by its seed (the test map has only four start
//! arrangements, and a simulated game replays exactly).
//!
//! Training games are played in batches of `--batch`, the games of a batch in parallel: each game
//! starts from a copy of the tables as they were before the batch (in a data dir of its own, with
//! the games count its place in the run gives it, so its exploration is the same as if the games
//! were played one after another), and after the batch the games' changes are merged into the
//! shared tables in game order ([`merge`]: values by the mean change of the games that changed
//! them, visit counts and games summed). A game's result depends only on its seed and the tables it
//! starts from, so a run gives the same tables on any number of threads. brAIIn keeps its builders'
//! table, its visit counts and its attack table in `<out>/learned/<game>/`, exactly as it does in a
//! Spring write dir.
//!
//! The opponents are a league: the scripted ones in turn and, every `--snapshot-every` games, a
//! frozen copy of brAIIn's tables (in `<out>/league/games-<n>/`), which plays as brAIIn with
//! learning off and no exploration. Each game draws from its seed whether it plays one of the
//! frozen copies (with probability `--league-share`, when there is one) and which.
//!
//! Before the first game and every `--eval-every` games, brAIIn plays held-out seeds
//! greedily (learning off, no exploration) against each opponent, twice: with the builders following
//! the learned table (`builder_policy=learned`) and following the rule (`builder_policy=rule`, so
//! only the attack table's learning shows). That learning curve is the measure, since the training
//! games themselves explore.
//!
//! Batches end at evaluations and snapshots, so those see the tables after exactly that many games.
//!
//! Writes `games.csv` (every training game), `eval.csv` (every evaluation, with Wilson 95%
//! intervals of the win rate),
//! `eval_win_rate.svg/png`, `eval_win_minutes.svg/png`, and the tables. Start a real-engine game
//! from them with the `pretrained` and `pretrained_attack` options (the command prints them).

mod batches;
pub mod merge;
#[cfg(test)]
mod tests;

pub use batches::*;

use crate::report::plot::{line_chart, line_chart_with_bands, Band, Chart, Series};
use crate::write_csv;
use anyhow::{bail, Context, Result};
use braiin_ai::ai::store;
use braiin_ai::game::Pos;
use braiin_ai::game_file::GameFile;
use braiin_learn::persist::{self, SavedTable};
use braiin_sim::world::{try_play, PlayerKind, Seat, SimMap, SimSummary, WorldConfig};
use indicatif::{ProgressBar, ProgressStyle};
use merge::{merge_tables, GameTable, MergeRule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Evaluation seeds start here, far from the training seeds.
pub const EVAL_SEED_BASE: u64 = 1_000_001;

/// Options of `braiin train-world` (the command line's flags, in `braiin-cli`).
#[derive(Debug, Clone)]
pub struct TrainWorldOptions {
    /// Training games.
    pub games: u32,
    /// Time limit of every game, in game minutes.
    pub minutes: f64,
    /// Opponents, played in turn (repeatable).
    pub opponents: Vec<PlayerKind>,
    /// Seed of the first training game; game k plays seed SEED + k (start positions and map).
    pub seed: u64,
    /// Evaluate every this many training games (and always before the first and after the last).
    pub eval_every: u32,
    /// Held-out games per opponent and builders' policy at each evaluation (seeds from 1000001).
    pub eval_games: u32,
    /// Exploration while training (the AI's `epsilon` option).
    pub epsilon: f64,
    /// Who decides for the builders in the training games (`learned` or `rule`; with the rule the
    /// builders' table learns the rule's values).
    pub builder_policy: String,
    /// Training games played in parallel from the same tables, merged after the batch (a batch
    /// also ends at an evaluation or a snapshot).
    pub batch: u32,
    /// Freeze a copy of the tables as a league opponent every this many training games (0: no
    /// league).
    pub snapshot_every: u32,
    /// Share of the training games played against a frozen copy, once there is one.
    pub league_share: f64,
    /// Threads playing games (0: all cores); the results do not depend on it.
    pub threads: usize,
    /// Play the game of this game file (`braiin dump-game`) instead of the built-in test game.
    pub game: Option<PathBuf>,
    /// Output directory; its `learned/` holds the tables.
    pub out: PathBuf,
    /// Go on from the tables already in OUT instead of removing them first.
    pub resume: bool,
    /// Evaluate a third way too: the learned builders with the rule choosing the attack targets
    /// (the ablation of the attack learner).
    pub eval_attack_rule: bool,
    /// Evaluate against brAIIn itself too: the same tables with the rule's builders (see
    /// [`HEAD_TO_HEAD`]).
    pub eval_head_to_head: bool,
}

/// The opponent `eval.csv` names `braiin-rule`: brAIIn with the same tables, learning off and the
/// rule deciding for its builders. Against it the learned builders meet the rule head to head,
/// where there is room to be better: against the scripted opponents both win nine games in ten.
/// The two play from each other's starts on every second seed, so neither keeps the better one.
pub const HEAD_TO_HEAD: PlayerKind = PlayerKind::Braiin;

/// How one game went for brAIIn (team 0).
#[derive(Clone, Debug, PartialEq)]
pub struct GameRecord {
    pub seed: u64,
    pub opponent: PlayerKind,
    /// Against a frozen copy of brAIIn (`opponent` is then `Braiin`): the games it had learnt from.
    pub league: Option<u64>,
    pub won: bool,
    pub lost: bool,
    pub game_seconds: f64,
    pub metal_produced: f64,
    pub enemy_buildings_destroyed: u32,
    pub enemies_killed: u32,
    pub units_lost: u32,
}

impl GameRecord {
    fn of(summary: &SimSummary, opponent: PlayerKind) -> Self {
        let us = &summary.teams[0];
        GameRecord {
            seed: summary.seed,
            opponent,
            league: None,
            won: summary.winner == Some(0),
            lost: summary.winner.is_some_and(|w| w != 0),
            game_seconds: summary.game_seconds,
            metal_produced: us.metal_produced,
            enemy_buildings_destroyed: us.enemy_buildings_destroyed,
            enemies_killed: us.enemies_killed,
            units_lost: us.units_lost,
        }
    }

    /// The opponent as `games.csv` names it: `scripted`, `attacker`, `braiin@<games learnt>`.
    fn opponent_name(&self) -> String {
        match self.league {
            Some(games) => format!("braiin@{games}"),
            None => name(self.opponent),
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

/// One way brAIIn plays the evaluation games: who decides for the builders (the AI's
/// `builder_policy` option) and who chooses the attack targets (`attack_selector`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EvalArm {
    /// How `eval.csv` and the plots name it.
    pub label: &'static str,
    pub builder_policy: &'static str,
    pub attack_selector: &'static str,
}

/// The learned builders and the rule's, both with the learned attack selector; with
/// `attack_ablation`, also the learned builders with the rule choosing the attack targets.
pub fn eval_arms(attack_ablation: bool) -> Vec<EvalArm> {
    let arm = |label, builder_policy, attack_selector| EvalArm {
        label,
        builder_policy,
        attack_selector,
    };
    let mut arms = vec![
        arm("learned", "learned", "learned"),
        arm("rule", "rule", "learned"),
    ];
    if attack_ablation {
        arms.push(arm("learned+nearest-attack", "learned", "nearest"));
    }
    arms
}

/// One evaluation against one opponent.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub after_games: u32,
    pub opponent: PlayerKind,
    /// The arm's label ([`EvalArm::label`]): `learned` or `rule` (the builders' policy), or
    /// `learned+nearest-attack`.
    pub builders: &'static str,
    pub games: usize,
    pub wins: usize,
    pub losses: usize,
    /// Mean game minutes of the wins (NaN without a win).
    pub mean_win_minutes: f64,
    pub mean_metal_per_minute: f64,
    /// Finished enemy units destroyed per finished unit of ours lost, over all the games.
    pub kills_per_loss: f64,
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
            kills_per_loss: records.iter().map(|r| r.enemies_killed).sum::<u32>() as f64
                / records.iter().map(|r| r.units_lost).sum::<u32>().max(1) as f64,
        }
    }

    pub fn win_rate(&self) -> f64 {
        self.wins as f64 / self.games.max(1) as f64
    }

    /// The Wilson 95% interval of the win rate.
    pub fn win_rate_interval(&self) -> (f64, f64) {
        wilson_interval(self.wins, self.games)
    }
}

/// The Wilson score interval at 95% (z = 1.96) for `successes` of `trials`; (0, 1) without trials.
pub fn wilson_interval(successes: usize, trials: usize) -> (f64, f64) {
    if trials == 0 {
        return (0.0, 1.0);
    }
    const Z: f64 = 1.959_963_984_540_054;
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2 = Z * Z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The mean (NaN for none).
fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// An opponent's name as the command line spells it.
fn name(kind: PlayerKind) -> String {
    format!("{kind:?}").to_lowercase()
}

/// An evaluation opponent's name: as the command line spells it, or `braiin-rule` for
/// [`HEAD_TO_HEAD`].
fn eval_name(kind: PlayerKind) -> String {
    if kind == HEAD_TO_HEAD {
        "braiin-rule".into()
    } else {
        name(kind)
    }
}

/// The world of one game: brAIIn with the tables in `out` against `opponent`, in the game of
/// `game` (the built-in test game without one).
fn config(
    seed: u64,
    minutes: f64,
    opponent: impl Into<Seat>,
    out: &Path,
    options: &[(&str, String)],
    game: Option<&GameFile>,
) -> Result<WorldConfig> {
    let mut braiin = Seat::from(PlayerKind::Braiin).with_data_dir(out);
    for (key, value) in options {
        braiin = braiin.with_option(key, value);
    }
    // The duel is on the test map with the seed's start arrangement, or on the file's map with
    // the seed's choice of who starts where.
    let mut config = match game {
        Some(file) => WorldConfig::from_game_file(file, seed, vec![braiin, opponent.into()])?,
        None => WorldConfig::duel(seed, braiin, opponent),
    }
    .minutes(minutes);
    jitter_starts(&mut config.map, seed);
    Ok(config)
}

/// brAIIn as an opponent: playing from the tables in `dir` with learning off and no exploration,
/// its builders following `builder_policy` (a frozen copy of the league, or [`HEAD_TO_HEAD`]).
fn greedy_braiin(dir: &Path, builder_policy: &str) -> Seat {
    Seat::from(PlayerKind::Braiin)
        .with_data_dir(dir)
        .with_option("learning", "off")
        .with_option("epsilon", "0")
        .with_option("builder_policy", builder_policy)
}

/// The world of held-out game `k` against [`HEAD_TO_HEAD`]: brAIIn playing `arm` with the tables
/// in `out` (its `options`) against brAIIn with the same tables and the rule's builders. Games come
/// in pairs on one seed, the second from the other's start, so that neither side has the better
/// start more often on any map (a game file's map has one pair of starts, which its seeds' parity
/// swaps; swapping on odd games as well gave one side the same start in every game).
fn head_to_head(
    k: u64,
    minutes: f64,
    out: &Path,
    options: &[(&str, String)],
    arm: &EvalArm,
    game: Option<&GameFile>,
) -> Result<WorldConfig> {
    let rule = greedy_braiin(out, "rule").with_option("attack_selector", arm.attack_selector);
    let mut config = config(EVAL_SEED_BASE + k / 2, minutes, rule, out, options, game)?;
    if k % 2 == 1 {
        config.map.start_positions.swap(0, 1);
    }
    Ok(config)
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
/// parallel: they only read the tables). None with `games` 0.
pub fn evaluate(
    out: &Path,
    minutes: f64,
    opponents: &[PlayerKind],
    games: u32,
    after_games: u32,
    game: Option<&GameFile>,
    arms: &[EvalArm],
) -> Result<Vec<Evaluation>> {
    evaluate_counted(
        out,
        minutes,
        opponents,
        (games, after_games),
        game,
        arms,
        &ProgressBar::hidden(),
    )
}

/// [`evaluate`], counting every game on `bar`.
/// `games` held-out games per opponent and arm, after `after_games` training games.
fn evaluate_counted(
    out: &Path,
    minutes: f64,
    opponents: &[PlayerKind],
    (games, after_games): (u32, u32),
    game: Option<&GameFile>,
    arms: &[EvalArm],
    bar: &ProgressBar,
) -> Result<Vec<Evaluation>> {
    let mut evaluations = Vec::new();
    if games == 0 {
        return Ok(evaluations);
    }
    for arm in arms {
        let greedy = [
            ("learning", "off".to_string()),
            ("epsilon", "0".to_string()),
            ("builder_policy", arm.builder_policy.to_string()),
            ("attack_selector", arm.attack_selector.to_string()),
        ];
        for &opponent in opponents {
            let records = (0..games as u64)
                .into_par_iter()
                .map(|k| {
                    let seed = EVAL_SEED_BASE + k;
                    let summary = try_play(if opponent == HEAD_TO_HEAD {
                        head_to_head(k, minutes, out, &greedy, arm, game)?
                    } else {
                        config(seed, minutes, opponent, out, &greedy, game)?
                    })?;
                    bar.inc(1);
                    Ok(GameRecord::of(&summary, opponent))
                })
                .collect::<Result<Vec<_>>>()?;
            evaluations.push(Evaluation::of(after_games, opponent, arm.label, &records));
        }
    }
    Ok(evaluations)
}

/// How many evaluations a run makes (before the first game, every `eval_every`, after the last).
fn evaluation_count(games: u32, eval_every: u32) -> u64 {
    let periodic = games.checked_div(eval_every).unwrap_or(0);
    let last = u32::from(games > 0 && (eval_every == 0 || games % eval_every != 0));
    1 + u64::from(periodic) + u64::from(last)
}

fn progress_bar(total: u64) -> ProgressBar {
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} games ({per_sec}, {eta})",
        )
        .expect("a valid template"),
    );
    bar
}

/// Trains and evaluates as `args` says; returns the training games and the evaluations.
pub fn train_world(args: &TrainWorldOptions) -> Result<(Vec<GameRecord>, Vec<Evaluation>)> {
    train_world_timed(args).map(|(records, evaluations, _)| (records, evaluations))
}

/// Wall time of a run's parts.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timing {
    /// Playing the training games, merging and freezing (the batches).
    pub training: std::time::Duration,
    pub evaluation: std::time::Duration,
}

/// [`train_world`], and how long training and evaluation took.
pub fn train_world_timed(
    args: &TrainWorldOptions,
) -> Result<(Vec<GameRecord>, Vec<Evaluation>, Timing)> {
    let mut timing = Timing::default();
    if !(args.minutes.is_finite() && args.minutes > 0.0 && args.minutes <= 600.0) {
        bail!("--minutes must be in (0, 600], got {}", args.minutes);
    }
    if !(0.0..=1.0).contains(&args.epsilon) {
        bail!("--epsilon must be in [0, 1], got {}", args.epsilon);
    }
    if !(0.0..=1.0).contains(&args.league_share) {
        bail!(
            "--league-share must be in [0, 1], got {}",
            args.league_share
        );
    }
    if args.opponents.is_empty() {
        bail!("at least one --opponent is needed");
    }
    if args.opponents.contains(&PlayerKind::Braiin) {
        bail!("--opponent braiin: both players would save into the same tables (the league plays frozen copies)");
    }
    let game = args
        .game
        .as_deref()
        .map(GameFile::load)
        .transpose()
        .context("--game")?;
    let game = game.as_ref();
    let learned = args.out.join("learned");
    let league_dir = args.out.join("league");
    if !args.resume {
        for dir in [&learned, &league_dir] {
            if dir.exists() {
                std::fs::remove_dir_all(dir)
                    .with_context(|| format!("removing old tables in {}", dir.display()))?;
            }
        }
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let work = args.out.join("work");
    if work.exists() {
        std::fs::remove_dir_all(&work).with_context(|| format!("removing {}", work.display()))?;
    }
    let shared = game_tables_dir(&args.out, game);
    let mut frozen = league(&args.out)?;
    let arms = eval_arms(args.eval_attack_rule);
    let mut eval_opponents = args.opponents.clone();
    if args.eval_head_to_head {
        eval_opponents.push(HEAD_TO_HEAD);
    }
    let eval_games = u64::from(args.eval_games)
        * eval_opponents.len() as u64
        * arms.len() as u64
        * evaluation_count(args.games, args.eval_every);
    let bar = progress_bar(u64::from(args.games) + eval_games);
    bar.set_message("evaluating");
    let clock = std::time::Instant::now();
    let mut evaluations = evaluate_counted(
        &args.out,
        args.minutes,
        &eval_opponents,
        (args.eval_games, 0),
        game,
        &arms,
        &bar,
    )?;
    timing.evaluation += clock.elapsed();
    let mut records = Vec::with_capacity(args.games as usize);
    let mut played = 0;
    while played < args.games {
        let end = batch_end(
            played,
            args.games,
            args.batch,
            args.eval_every,
            args.snapshot_every,
        );
        bar.set_message("training");
        let clock = std::time::Instant::now();
        let snapshot = read_tables(&shared)?;
        let jobs: Vec<Job> = (played..end)
            .map(|k| {
                let seed = args.seed + u64::from(k);
                Job {
                    k,
                    seed,
                    opponent: choose_opponent(
                        seed,
                        k,
                        &args.opponents,
                        frozen.len(),
                        args.league_share,
                    ),
                }
            })
            .collect();
        let games = jobs
            .par_iter()
            .map(|job| {
                let offset = u64::from(job.k - played);
                let game = play_training_game(job, offset, &snapshot, &work, &frozen, args, game);
                bar.inc(1);
                game
            })
            .collect::<Result<Vec<Played>>>()?;
        write_tables(&shared, &merge_batch(&snapshot, &games)?)?;
        records.extend(games.into_iter().map(|g| g.record));
        played = end;
        if args.snapshot_every > 0 && played % args.snapshot_every == 0 {
            if let Some(copy) = freeze(&args.out, &frozen, game)? {
                frozen.push(copy);
            }
        }
        timing.training += clock.elapsed();
        if played == args.games || (args.eval_every > 0 && played % args.eval_every == 0) {
            bar.set_message("evaluating");
            let clock = std::time::Instant::now();
            evaluations.extend(evaluate_counted(
                &args.out,
                args.minutes,
                &eval_opponents,
                (args.eval_games, played),
                game,
                &arms,
                &bar,
            )?);
            timing.evaluation += clock.elapsed();
        }
    }
    if work.exists() {
        std::fs::remove_dir_all(&work).with_context(|| format!("removing {}", work.display()))?;
    }
    bar.finish_and_clear();
    Ok((records, evaluations, timing))
}

fn write_outputs(out: &Path, records: &[GameRecord], evaluations: &[Evaluation]) -> Result<()> {
    let rows: Vec<Vec<String>> = records
        .iter()
        .enumerate()
        .map(|(k, r)| {
            vec![
                (k + 1).to_string(),
                r.seed.to_string(),
                r.opponent_name(),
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
                eval_name(e.opponent),
                e.builders.to_string(),
                e.games.to_string(),
                e.wins.to_string(),
                e.losses.to_string(),
                format!("{:.3}", e.win_rate()),
                format!("{:.3}", e.win_rate_interval().0),
                format!("{:.3}", e.win_rate_interval().1),
                format!("{:.2}", e.mean_win_minutes),
                format!("{:.1}", e.mean_metal_per_minute),
                format!("{:.2}", e.kills_per_loss),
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
            "win_rate_low95",
            "win_rate_high95",
            "mean_win_minutes",
            "metal_per_minute",
            "kills_per_loss",
        ],
        &rows,
    )?;
    let mut kinds: Vec<(PlayerKind, &str)> = evaluations
        .iter()
        .map(|e| (e.opponent, e.builders))
        .collect();
    kinds.sort_by_key(|&(o, b)| (eval_name(o), b));
    kinds.dedup();
    let curve = |value: &dyn Fn(&Evaluation) -> f64| -> Vec<Series> {
        kinds
            .iter()
            .map(|&(o, b)| Series {
                name: format!("vs {}, builders {b}", eval_name(o)),
                points: evaluations
                    .iter()
                    .filter(|e| e.opponent == o && e.builders == b)
                    .map(|e| (e.after_games as f64, value(e)))
                    .collect(),
            })
            .collect()
    };
    let bands: Vec<Band> = kinds
        .iter()
        .enumerate()
        .map(|(i, &(o, b))| Band {
            series: i,
            points: evaluations
                .iter()
                .filter(|e| e.opponent == o && e.builders == b)
                .map(|e| {
                    let (low, high) = e.win_rate_interval();
                    (e.after_games as f64, low, high)
                })
                .collect(),
        })
        .collect();
    line_chart_with_bands(
        &out.join("eval_win_rate"),
        &Chart {
            title: "Greedy play on held-out seeds: share of games won (Wilson 95% intervals)",
            x_label: "training games",
            y_label: "win rate",
            series: &curve(&|e| e.win_rate()),
            lines: &[],
        },
        &bands,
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
pub fn run(args: &TrainWorldOptions) -> Result<()> {
    let started = std::time::Instant::now();
    let (result, threads) = crate::with_threads(args.threads, || {
        (train_world_timed(args), rayon::current_num_threads())
    })?;
    let (records, evaluations, timing) = result?;
    write_outputs(&args.out, &records, &evaluations)?;
    let per_second =
        |games: usize, time: std::time::Duration| games as f64 / time.as_secs_f64().max(1e-9);
    let eval_games: usize = evaluations.iter().map(|e| e.games).sum();
    let league_games = records.iter().filter(|r| r.league.is_some()).count();
    println!(
        "{} training games ({league_games} against frozen copies) in {:.1} s ({:.2} games/s, batches of up to {} on {} threads), {eval_games} evaluation games in {:.1} s ({:.2} games/s); {:.1} s in all",
        records.len(),
        timing.training.as_secs_f64(),
        per_second(records.len(), timing.training),
        args.batch,
        threads,
        timing.evaluation.as_secs_f64(),
        per_second(eval_games, timing.evaluation),
        started.elapsed().as_secs_f64(),
    );
    println!(
        "greedy evaluations on {} held-out seeds per opponent (win rate with its Wilson 95% interval):",
        args.eval_games
    );
    println!(
        "after_games opponent    builders                wins losses win_rate [95% interval] win_minutes metal/min kills/loss"
    );
    for e in &evaluations {
        let (low, high) = e.win_rate_interval();
        println!(
            "{:>11} {:<11} {:<23} {:>4} {:>6} {:>8.2} [{low:.2}, {high:.2}] {:>11.2} {:>9.1} {:>10.2}",
            e.after_games,
            eval_name(e.opponent),
            e.builders,
            e.wins,
            e.losses,
            e.win_rate(),
            e.mean_win_minutes,
            e.mean_metal_per_minute,
            e.kills_per_loss
        );
    }
    let game = args.game.as_deref().map(GameFile::load).transpose()?;
    let tables = game_tables_dir(&args.out, game.as_ref());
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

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

pub mod merge;

use crate::report::plot::{line_chart, line_chart_with_bands, Band, Chart, Series};
use crate::write_csv;
use anyhow::{bail, Context, Result};
use braiin_ai::ai::store;
use braiin_ai::game::Pos;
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

/// Arguments of `braiin train-world`.
#[derive(clap::Args, Debug)]
pub struct TrainWorldArgs {
    /// Training games.
    #[arg(long, default_value_t = 192)]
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
    #[arg(long, default_value_t = 32)]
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
    /// Training games played in parallel from the same tables, merged after the batch (a batch
    /// also ends at an evaluation or a snapshot).
    #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u32).range(1..))]
    pub batch: u32,
    /// Freeze a copy of the tables as a league opponent every this many training games (0: no
    /// league).
    #[arg(long, default_value_t = 64)]
    pub snapshot_every: u32,
    /// Share of the training games played against a frozen copy, once there is one.
    #[arg(long, default_value_t = 0.25)]
    pub league_share: f64,
    /// Threads playing games (0: all cores); the results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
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
    /// Against a frozen copy of brAIIn (`opponent` is then `Braiin`): the games it had learnt from.
    pub league: Option<u64>,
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
            league: None,
            won: summary.winner == Some(0),
            lost: summary.winner.is_some_and(|w| w != 0),
            game_seconds: summary.game_seconds,
            metal_produced: us.metal_produced,
            enemy_buildings_destroyed: us.enemy_buildings_destroyed,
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

/// The world of one game: brAIIn with the tables in `out` against `opponent`.
fn config(
    seed: u64,
    minutes: f64,
    opponent: impl Into<Seat>,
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
/// parallel: they only read the tables). None with `games` 0.
pub fn evaluate(
    out: &Path,
    minutes: f64,
    opponents: &[PlayerKind],
    games: u32,
    after_games: u32,
) -> Result<Vec<Evaluation>> {
    evaluate_counted(
        out,
        minutes,
        opponents,
        games,
        after_games,
        &ProgressBar::hidden(),
    )
}

/// [`evaluate`], counting every game on `bar`.
fn evaluate_counted(
    out: &Path,
    minutes: f64,
    opponents: &[PlayerKind],
    games: u32,
    after_games: u32,
    bar: &ProgressBar,
) -> Result<Vec<Evaluation>> {
    let mut evaluations = Vec::new();
    if games == 0 {
        return Ok(evaluations);
    }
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
                    bar.inc(1);
                    Ok(GameRecord::of(&summary, opponent))
                })
                .collect::<Result<Vec<_>>>()?;
            evaluations.push(Evaluation::of(after_games, opponent, builders, &records));
        }
    }
    Ok(evaluations)
}

/// The table files brAIIn keeps in `<data dir>/learned/<game>/`, how a batch's changes of each are
/// merged, and whether the file carries the builders' games count (which seeds the AI's choices).
const TABLE_FILES: [(&str, MergeRule, bool); 3] = [
    ("builders.bin", MergeRule::MeanChange, true),
    ("builders_visits.bin", MergeRule::SumChange, true),
    ("attack.json", MergeRule::MeanChange, false),
];

/// The tables of [`TABLE_FILES`] in one data dir (`None`: no such file).
type Tables = [Option<SavedTable>; 3];

/// Where the AI keeps its tables for the test game under the data dir `data_dir`.
pub fn tables_dir(data_dir: &Path) -> PathBuf {
    data_dir
        .join("learned")
        .join(store::game_dir_name(&braiin_sim::testgame::game_type()))
}

fn read_tables(dir: &Path) -> Result<Tables> {
    let read = |file: &str| -> Result<Option<SavedTable>> {
        let path = dir.join(file);
        if !path.exists() {
            return Ok(None);
        }
        let saved = persist::load_unchecked(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        Ok(Some(saved))
    };
    Ok([
        read(TABLE_FILES[0].0)?,
        read(TABLE_FILES[1].0)?,
        read(TABLE_FILES[2].0)?,
    ])
}

fn write_tables(dir: &Path, tables: &Tables) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    for ((file, _, _), table) in TABLE_FILES.iter().zip(tables) {
        if let Some(saved) = table {
            let path = dir.join(file);
            persist::save(&path, saved).with_context(|| format!("writing {}", path.display()))?;
        }
    }
    Ok(())
}

/// Who a training game is against.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Opponent {
    Scripted(PlayerKind),
    /// The frozen copy of that index in the league.
    Frozen(usize),
}

/// The opponent of training game `k` (0-based) on `seed`: with probability `league_share`, when
/// there are `frozen` > 0 frozen copies, one of them drawn from the seed; else the scripted
/// opponents in turn.
pub fn choose_opponent(
    seed: u64,
    k: u32,
    opponents: &[PlayerKind],
    frozen: usize,
    league_share: f64,
) -> Opponent {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x1ea9_0e5e_ed00_0000);
    if frozen > 0 && rng.random::<f64>() < league_share {
        Opponent::Frozen(rng.random_range(0..frozen))
    } else {
        Opponent::Scripted(opponents[k as usize % opponents.len()])
    }
}

/// Where the batch starting after `played` games ends: after `batch` games, at the last game, or at
/// the next evaluation or snapshot (multiples of `eval_every`, `snapshot_every`; 0 for none),
/// whichever comes first.
pub fn batch_end(played: u32, games: u32, batch: u32, eval_every: u32, snapshot_every: u32) -> u32 {
    let next = |every: u32| {
        played
            .checked_div(every)
            .map_or(u32::MAX, |n| (n + 1).saturating_mul(every))
    };
    played
        .saturating_add(batch.max(1))
        .min(games)
        .min(next(eval_every))
        .min(next(snapshot_every))
}

/// A frozen copy of brAIIn's tables: the games they had learnt from and their data dir.
#[derive(Clone, Debug)]
struct Frozen {
    games: u64,
    dir: PathBuf,
}

/// The league's frozen copies under `<out>/league/` (`games-<n>/`), oldest first.
fn league(out: &Path) -> Result<Vec<Frozen>> {
    let dir = out.join("league");
    let mut frozen = Vec::new();
    if !dir.exists() {
        return Ok(frozen);
    }
    for entry in std::fs::read_dir(&dir).with_context(|| format!("reading {}", dir.display()))? {
        let path = entry?.path();
        let games = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.strip_prefix("games-"))
            .and_then(|n| n.parse::<u64>().ok());
        if let Some(games) = games {
            frozen.push(Frozen { games, dir: path });
        }
    }
    frozen.sort_by_key(|f| f.games);
    Ok(frozen)
}

/// Freezes a copy of the tables in `out` into the league; `None` without tables (or when a copy of
/// that many games is already there).
fn freeze(out: &Path, league: &[Frozen]) -> Result<Option<Frozen>> {
    let tables = read_tables(&tables_dir(out))?;
    let Some(games) = tables[0].as_ref().map(|t| t.episodes) else {
        return Ok(None);
    };
    if league.iter().any(|f| f.games == games) {
        return Ok(None);
    }
    let dir = out.join("league").join(format!("games-{games}"));
    write_tables(&tables_dir(&dir), &tables)?;
    Ok(Some(Frozen { games, dir }))
}

/// One training game of a batch.
struct Job {
    /// Its place in the run (0-based).
    k: u32,
    seed: u64,
    opponent: Opponent,
}

/// What a training game left: its record, the games count each table's copy started from, and the
/// tables it ended with.
struct Played {
    record: GameRecord,
    start_episodes: [u64; 3],
    tables: Tables,
}

/// Plays `job` from copies of `snapshot` in a data dir of its own under `work`. The builders'
/// tables' copies count `offset` more games than the snapshot (the game's place in its batch).
fn play_training_game(
    job: &Job,
    offset: u64,
    snapshot: &Tables,
    work: &Path,
    league: &[Frozen],
    args: &TrainWorldArgs,
) -> Result<Played> {
    let data_dir = work.join(format!("game-{}", job.k));
    if data_dir.exists() {
        std::fs::remove_dir_all(&data_dir)?;
    }
    let mut start_episodes = [0; 3];
    let mut copies: Tables = [None, None, None];
    for (i, (&(_, _, counts_games), table)) in TABLE_FILES.iter().zip(snapshot).enumerate() {
        if let Some(saved) = table {
            let mut copy = saved.clone();
            if counts_games {
                copy.episodes += offset;
            }
            start_episodes[i] = copy.episodes;
            copies[i] = Some(copy);
        }
    }
    write_tables(&tables_dir(&data_dir), &copies)?;
    let training = [
        ("epsilon", args.epsilon.to_string()),
        ("builder_policy", args.builder_policy.clone()),
    ];
    let (seat, kind, frozen_games) = match job.opponent {
        Opponent::Scripted(kind) => (Seat::from(kind), kind, None),
        Opponent::Frozen(i) => {
            let frozen = &league[i];
            let seat = Seat::from(PlayerKind::Braiin)
                .with_data_dir(&frozen.dir)
                .with_option("learning", "off")
                .with_option("epsilon", "0")
                .with_option("builder_policy", &args.builder_policy);
            (seat, PlayerKind::Braiin, Some(frozen.games))
        }
    };
    let summary = try_play(config(job.seed, args.minutes, seat, &data_dir, &training))?;
    let mut record = GameRecord::of(&summary, kind);
    record.league = frozen_games;
    let tables = read_tables(&tables_dir(&data_dir))?;
    std::fs::remove_dir_all(&data_dir)
        .with_context(|| format!("removing {}", data_dir.display()))?;
    Ok(Played {
        record,
        start_episodes,
        tables,
    })
}

/// The shared tables after a batch: each file's snapshot merged with the games' copies, in game
/// order.
fn merge_batch(snapshot: &Tables, played: &[Played]) -> Result<Tables> {
    let mut merged: Tables = [None, None, None];
    for (i, &(file, rule, _)) in TABLE_FILES.iter().enumerate() {
        let games: Vec<GameTable> = played
            .iter()
            .filter_map(|p| {
                p.tables[i].as_ref().map(|table| GameTable {
                    start_episodes: p.start_episodes[i],
                    table,
                })
            })
            .collect();
        merged[i] = merge_tables(snapshot[i].as_ref(), &games, rule)
            .map_err(|e| anyhow::anyhow!("merging {file}: {e}"))?;
    }
    Ok(merged)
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
pub fn train_world(args: &TrainWorldArgs) -> Result<(Vec<GameRecord>, Vec<Evaluation>)> {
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
    args: &TrainWorldArgs,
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
    let shared = tables_dir(&args.out);
    let mut frozen = league(&args.out)?;
    let eval_games = u64::from(args.eval_games)
        * args.opponents.len() as u64
        * EVAL_POLICIES.len() as u64
        * evaluation_count(args.games, args.eval_every);
    let bar = progress_bar(u64::from(args.games) + eval_games);
    bar.set_message("evaluating");
    let clock = std::time::Instant::now();
    let mut evaluations = evaluate_counted(
        &args.out,
        args.minutes,
        &args.opponents,
        args.eval_games,
        0,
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
                let game = play_training_game(job, offset, &snapshot, &work, &frozen, args);
                bar.inc(1);
                game
            })
            .collect::<Result<Vec<Played>>>()?;
        write_tables(&shared, &merge_batch(&snapshot, &games)?)?;
        records.extend(games.into_iter().map(|g| g.record));
        played = end;
        if args.snapshot_every > 0 && played % args.snapshot_every == 0 {
            if let Some(copy) = freeze(&args.out, &frozen)? {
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
                &args.opponents,
                args.eval_games,
                played,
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
                name(e.opponent),
                e.builders.to_string(),
                e.games.to_string(),
                e.wins.to_string(),
                e.losses.to_string(),
                format!("{:.3}", e.win_rate()),
                format!("{:.3}", e.win_rate_interval().0),
                format!("{:.3}", e.win_rate_interval().1),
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
            "win_rate_low95",
            "win_rate_high95",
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
pub fn run(args: &TrainWorldArgs) -> Result<()> {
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
        "after_games opponent  builders wins losses win_rate [95% interval] win_minutes metal/min"
    );
    for e in &evaluations {
        let (low, high) = e.win_rate_interval();
        println!(
            "{:>11} {:<9} {:<8} {:>4} {:>6} {:>8.2} [{low:.2}, {high:.2}] {:>11.2} {:>9.1}",
            e.after_games,
            name(e.opponent),
            e.builders,
            e.wins,
            e.losses,
            e.win_rate(),
            e.mean_win_minutes,
            e.mean_metal_per_minute
        );
    }
    let tables = tables_dir(&args.out);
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
            batch: 32,
            snapshot_every: 0,
            league_share: 0.25,
            threads: 0,
            out: out.to_path_buf(),
            resume: false,
        }
    }

    fn tables(out: &Path) -> PathBuf {
        tables_dir(out)
    }

    /// A small run with a league: 4 games of 2 minutes in batches of 2, a frozen copy after 2
    /// games that plays the last two, no evaluation.
    fn small_league_run(out: &Path) -> TrainWorldArgs {
        let mut a = args(out, 4);
        a.minutes = 2.0;
        a.batch = 2;
        a.snapshot_every = 2;
        a.league_share = 1.0;
        a.eval_games = 0;
        a.eval_every = 0;
        a
    }

    fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
        crate::with_threads(threads, f).unwrap()
    }

    #[test]
    fn one_thread_and_two_give_the_same_games_and_tables() {
        let dir = tempfile::tempdir().unwrap();
        let run = |threads: usize| {
            let out = dir.path().join(format!("threads-{threads}"));
            let (records, _) =
                on_threads(threads, || train_world(&small_league_run(&out)).unwrap());
            let shared = read_tables(&tables(&out)).unwrap();
            let frozen = read_tables(&tables_dir(&out.join("league").join("games-2"))).unwrap();
            (records, shared, frozen)
        };
        let (records_1, shared_1, frozen_1) = run(1);
        let (records_2, shared_2, frozen_2) = run(2);
        assert_eq!(records_1, records_2);
        assert_eq!(shared_1, shared_2);
        assert_eq!(frozen_1, frozen_2);
        // Games 3 and 4 were played against the copy frozen after 2 games.
        let league: Vec<Option<u64>> = records_1.iter().map(|r| r.league).collect();
        assert_eq!(league, [None, None, Some(2), Some(2)]);
        assert_eq!(records_1[2].opponent, PlayerKind::Braiin);
        assert!(
            shared_1.iter().all(Option::is_some),
            "all three tables written"
        );
        assert_eq!(frozen_1[0].as_ref().unwrap().episodes, 2);
        assert!(
            !dir.path().join("threads-1").join("work").exists(),
            "game dirs removed"
        );
    }

    #[test]
    fn a_small_run_writes_tables_the_ai_accepts() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("tw");
        let a = small_league_run(&out);
        let (records, _) = train_world(&a).unwrap();
        assert_eq!(records.len(), 4);
        let model = braiin_ai::ai::builders::BuilderModel::standard();
        let path = |file: &str| tables(&out).join(file);
        let load = |file: &str| {
            persist::load(&path(file), &model.description(), model.action_count()).unwrap()
        };
        let (table, visits) = (load("builders.bin"), load("builders_visits.bin"));
        assert_eq!(
            (table.episodes, visits.episodes),
            (4, 4),
            "every game counted once"
        );
        let counts = visits.table.values();
        assert!(counts.iter().all(|&c| c >= 0.0 && c.fract() == 0.0));
        let started: f64 = counts.iter().sum();
        assert!(started > 0.0, "the builders started actions");
        // A value only moves where an action was started.
        let moved = table.table.values().iter().zip(counts);
        assert!(
            moved.clone().any(|(&q, _)| q != 0.0),
            "the games were learnt from"
        );
        assert!(moved.filter(|(&q, _)| q != 0.0).all(|(_, &c)| c > 0.0));
        let attack = persist::load_unchecked(&path("attack.json")).unwrap();
        assert_eq!(attack.table.action_count(), 1);
    }

    /// Wins and games of the evaluations after `after` games with builders `builders`, over all
    /// opponents.
    fn pooled(evaluations: &[Evaluation], after: u32, builders: &str) -> (usize, usize) {
        evaluations
            .iter()
            .filter(|e| e.after_games == after && e.builders == builders)
            .fold((0, 0), |(w, n), e| (w + e.wins, n + e.games))
    }

    /// The greedy win rate on held-out seeds after training, against both scripted opponents and
    /// with the builders following the rule (the AI's default), is at least the untrained one. Set
    /// `BRAIIN_TW_GAMES` for another number of training games.
    #[test]
    #[ignore = "about 100 s of CPU in release: cargo test --release -p braiin-experiments --lib -- --ignored greedy_win_rate"]
    fn greedy_win_rate_after_training_is_at_least_before() {
        let dir = tempfile::tempdir().unwrap();
        let games = std::env::var("BRAIIN_TW_GAMES")
            .ok()
            .and_then(|g| g.parse().ok())
            .unwrap_or(64);
        let mut a = args(&dir.path().join("tw"), games);
        a.minutes = 20.0;
        a.eval_every = 0;
        a.eval_games = 16;
        a.builder_policy = "rule".into();
        a.snapshot_every = 32;
        let started = std::time::Instant::now();
        let (records, evaluations) = train_world(&a).unwrap();
        println!(
            "{} training games and {} evaluation games in {:.1} s",
            records.len(),
            evaluations.iter().map(|e| e.games).sum::<usize>(),
            started.elapsed().as_secs_f64()
        );
        for e in &evaluations {
            let (low, high) = e.win_rate_interval();
            println!(
                "after {:>4} games vs {:<8} builders {:<7}: {:>2}/{} won, {:.2} [{low:.2}, {high:.2}]",
                e.after_games,
                name(e.opponent),
                e.builders,
                e.wins,
                e.games,
                e.win_rate()
            );
        }
        let before = pooled(&evaluations, 0, "rule");
        let after = pooled(&evaluations, games, "rule");
        println!("builders rule: {before:?} won before, {after:?} after");
        assert_eq!(before.1, after.1);
        assert!(
            after.0 >= before.0,
            "{after:?} won after training, {before:?} before"
        );
    }

    #[test]
    fn batches_end_at_evaluations_snapshots_and_the_last_game() {
        assert_eq!(batch_end(0, 192, 32, 32, 64), 32);
        assert_eq!(batch_end(0, 200, 32, 25, 0), 25);
        assert_eq!(batch_end(25, 200, 32, 25, 40), 40);
        assert_eq!(batch_end(40, 200, 32, 25, 40), 50);
        assert_eq!(batch_end(192, 200, 32, 32, 64), 200);
        assert_eq!(batch_end(0, 10, 4, 0, 0), 4);
        assert_eq!(batch_end(3, 10, 1, 0, 0), 4);
        // The loop's evaluations are as many as the count gives.
        for (games, every) in [(192, 32), (200, 32), (2, 1), (5, 0), (0, 3), (7, 3)] {
            let mut played = 0;
            let mut evaluations = 1;
            while played < games {
                played = batch_end(played, games, 8, every, 0);
                if played == games || (every > 0 && played % every == 0) {
                    evaluations += 1;
                }
            }
            assert_eq!(
                evaluation_count(games, every),
                evaluations,
                "{games} / {every}"
            );
        }
    }

    #[test]
    fn opponents_come_in_turn_and_from_the_league_by_the_seed() {
        let opponents = [PlayerKind::Scripted, PlayerKind::Attacker];
        for k in 0..20 {
            let expected = Opponent::Scripted(opponents[k as usize % 2]);
            assert_eq!(
                choose_opponent(1 + k as u64, k, &opponents, 0, 1.0),
                expected
            );
            assert_eq!(
                choose_opponent(1 + k as u64, k, &opponents, 3, 0.0),
                expected
            );
            assert!(matches!(
                choose_opponent(1 + k as u64, k, &opponents, 3, 1.0),
                Opponent::Frozen(i) if i < 3
            ));
        }
        let picks: Vec<Opponent> = (0..400)
            .map(|k| choose_opponent(7 + k as u64, k, &opponents, 4, 0.25))
            .collect();
        let again: Vec<Opponent> = (0..400)
            .map(|k| choose_opponent(7 + k as u64, k, &opponents, 4, 0.25))
            .collect();
        assert_eq!(picks, again, "the same seeds, the same opponents");
        let league = picks
            .iter()
            .filter(|o| matches!(o, Opponent::Frozen(_)))
            .count();
        assert!(
            (60..=140).contains(&league),
            "{league} of 400 league games at share 0.25"
        );
        for i in 0..4 {
            assert!(picks.contains(&Opponent::Frozen(i)), "copy {i} drawn");
        }
    }

    #[test]
    fn wilson_intervals_match_known_values() {
        let close = |(lo, hi): (f64, f64), (a, b): (f64, f64)| {
            assert!(
                (lo - a).abs() < 5e-4 && (hi - b).abs() < 5e-4,
                "({lo}, {hi})"
            );
        };
        close(wilson_interval(0, 10), (0.0, 0.2775));
        close(wilson_interval(5, 10), (0.2366, 0.7634));
        close(wilson_interval(10, 10), (0.7225, 1.0));
        close(wilson_interval(13, 16), (0.5699, 0.9341));
        assert_eq!(wilson_interval(0, 0), (0.0, 1.0));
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
        assert!(eval_csv.starts_with(
            "after_games,opponent,builders,games,wins,losses,win_rate,win_rate_low95,win_rate_high95,"
        ));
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
            league: None,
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

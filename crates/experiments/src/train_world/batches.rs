//! Training in batches: the tables a game starts from and the merge after a batch, the league of
//! frozen copies, and one training game.

use super::*;

/// The table files brAIIn keeps in `<data dir>/learned/<game>/`, how a batch's changes of each are
/// merged, whether the file carries the builders' games count (which seeds the AI's choices), and
/// the value a fresh table of it starts at.
pub(super) const TABLE_FILES: [(&str, MergeRule, bool, f64); 4] = [
    (
        "builders.bin",
        MergeRule::Sequential(braiin_ai::ai::builders::LEARNING_RATE),
        true,
        braiin_ai::ai::builders::INITIAL_VALUE,
    ),
    ("builders_visits.bin", MergeRule::SumChange, true, 0.0),
    // The spread moves by the learning rate once per visit, as the values do.
    (
        "builders_spread.bin",
        MergeRule::Sequential(braiin_ai::ai::builders::LEARNING_RATE),
        true,
        0.0,
    ),
    ("attack.json", MergeRule::MeanChange, false, 0.0),
];

/// Index of the builders' visit counts in [`TABLE_FILES`].
const VISITS: usize = 1;

/// The tables of [`TABLE_FILES`] in one data dir (`None`: no such file).
type Tables = [Option<SavedTable>; 4];

/// Where the AI keeps its tables for the test game under the data dir `data_dir`.
pub fn tables_dir(data_dir: &Path) -> PathBuf {
    game_tables_dir(data_dir, None)
}

/// Where the AI keeps its tables for the game of `game` (the test game without one) under the
/// data dir `data_dir`: the directory it names after the game's name, as in a Spring write dir.
pub fn game_tables_dir(data_dir: &Path, game: Option<&GameFile>) -> PathBuf {
    let name = game.map_or_else(braiin_sim::testgame::game_type, |f| f.game.name.clone());
    data_dir.join("learned").join(store::game_dir_name(&name))
}

pub(super) fn read_tables(dir: &Path) -> Result<Tables> {
    let read = |file: &str| -> Result<Option<SavedTable>> {
        let path = dir.join(file);
        if !path.exists() {
            return Ok(None);
        }
        let saved = persist::load_unchecked(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        Ok(Some(saved))
    };
    let mut tables: Tables = Default::default();
    for (table, (file, _, _, _)) in tables.iter_mut().zip(&TABLE_FILES) {
        *table = read(file)?;
    }
    Ok(tables)
}

pub(super) fn write_tables(dir: &Path, tables: &Tables) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    for ((file, _, _, _), table) in TABLE_FILES.iter().zip(tables) {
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
pub(super) struct Frozen {
    pub(super) games: u64,
    pub(super) dir: PathBuf,
}

/// The league's frozen copies under `<out>/league/` (`games-<n>/`), oldest first.
pub(super) fn league(out: &Path) -> Result<Vec<Frozen>> {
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
pub(super) fn freeze(
    out: &Path,
    league: &[Frozen],
    game: Option<&GameFile>,
) -> Result<Option<Frozen>> {
    let tables = read_tables(&game_tables_dir(out, game))?;
    let Some(games) = tables[0].as_ref().map(|t| t.episodes) else {
        return Ok(None);
    };
    if league.iter().any(|f| f.games == games) {
        return Ok(None);
    }
    let dir = out.join("league").join(format!("games-{games}"));
    write_tables(&game_tables_dir(&dir, game), &tables)?;
    Ok(Some(Frozen { games, dir }))
}

/// One training game of a batch.
pub(super) struct Job {
    /// Its place in the run (0-based).
    pub(super) k: u32,
    pub(super) seed: u64,
    pub(super) opponent: Opponent,
}

/// What a training game left: its record, the games count each table's copy started from, and the
/// tables it ended with.
pub(super) struct Played {
    pub(super) record: GameRecord,
    pub(super) start_episodes: [u64; TABLE_FILES.len()],
    pub(super) tables: Tables,
}

/// Plays `job` from copies of `snapshot` in a data dir of its own under `work`. The builders'
/// tables' copies count `offset` more games than the snapshot (the game's place in its batch).
pub(super) fn play_training_game(
    job: &Job,
    offset: u64,
    snapshot: &Tables,
    work: &Path,
    league: &[Frozen],
    args: &TrainWorldOptions,
    game: Option<&GameFile>,
) -> Result<Played> {
    let data_dir = work.join(format!("game-{}", job.k));
    if data_dir.exists() {
        std::fs::remove_dir_all(&data_dir)?;
    }
    let mut start_episodes = [0; TABLE_FILES.len()];
    let mut copies: Tables = Default::default();
    for (i, (&(_, _, counts_games, _), table)) in TABLE_FILES.iter().zip(snapshot).enumerate() {
        if let Some(saved) = table {
            let mut copy = saved.clone();
            if counts_games {
                copy.episodes += offset;
            }
            start_episodes[i] = copy.episodes;
            copies[i] = Some(copy);
        }
    }
    write_tables(&game_tables_dir(&data_dir, game), &copies)?;
    let training = [
        ("epsilon", args.epsilon.to_string()),
        ("builder_policy", args.builder_policy.clone()),
    ];
    let (seat, kind, frozen_games) = match job.opponent {
        Opponent::Scripted(kind) => (Seat::from(kind), kind, None),
        Opponent::Frozen(i) => {
            let frozen = &league[i];
            let seat = greedy_braiin(&frozen.dir, &args.builder_policy);
            (seat, PlayerKind::Braiin, Some(frozen.games))
        }
    };
    let summary = try_play(config(
        job.seed,
        args.minutes,
        seat,
        &data_dir,
        &training,
        game,
    )?)?;
    let mut record = GameRecord::of(&summary, kind);
    record.league = frozen_games;
    let tables = read_tables(&game_tables_dir(&data_dir, game))?;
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
pub(super) fn merge_batch(snapshot: &Tables, played: &[Played]) -> Result<Tables> {
    let mut merged: Tables = Default::default();
    // How often each game visited each builders' entry: its visit counts less the snapshot's.
    let visits: Vec<Option<Vec<f64>>> = played
        .iter()
        .map(|p| {
            let mine = p.tables[VISITS].as_ref()?.table.values();
            Some(match snapshot[VISITS].as_ref() {
                Some(s) => mine
                    .iter()
                    .zip(s.table.values())
                    .map(|(m, s)| m - s)
                    .collect(),
                None => mine.to_vec(),
            })
        })
        .collect();
    for (i, &(file, rule, _, fresh)) in TABLE_FILES.iter().enumerate() {
        let games: Vec<GameTable> = played
            .iter()
            .zip(&visits)
            .filter_map(|(p, v)| {
                p.tables[i].as_ref().map(|table| GameTable {
                    start_episodes: p.start_episodes[i],
                    table,
                    visits: v
                        .as_deref()
                        .filter(|v| v.len() == table.table.values().len()),
                })
            })
            .collect();
        merged[i] = merge_tables(snapshot[i].as_ref(), &games, rule, fresh)
            .map_err(|e| anyhow::anyhow!("merging {file}: {e}"))?;
    }
    Ok(merged)
}

//! Learning across games: the AI options that steer learning, and the builders' table on disk.
//!
//! The table lives at `<data dir>/learned/<game name>/builders.bin` (postcard, see
//! `braiin_learn::persist`), one per game because unit costs differ between games. At init it is
//! loaded from there; if there is none, from the pre-trained table the `pretrained` option names;
//! else the AI starts fresh. A bad or mismatched file of our own is moved aside (as
//! `<name>.corrupt-<time>`) and the AI starts fresh; a file an option names is only ever read (at
//! most [`MAX_OPTION_FILE`] bytes of a regular file), never moved or changed. The table is saved
//! atomically every few game minutes and whenever the instance ends. The army's attack table
//! (chapter 5) sits beside it as `attack.json` (in the checksummed postcard form, whatever its
//! name says; JSON tables are still read), with the `pretrained_attack` option, and is saved at
//! the same moments.
//!
//! **Several instances, one directory.** Two brAIIn instances (two teams of one game, or two
//! games at once) can share `learned/<game>/`. Every save takes an exclusive lock on
//! `learned/<game>/.lock` (`flock`), re-reads the tables on disk and writes them merged; loading
//! takes the shared lock. The merge rule, per value of each table: *on disk now + what this
//! instance changed since it last loaded or saved* (a value nobody else changed is written exactly
//! as this instance has it). Visit counts and the game and attack counters therefore add up over
//! all instances; a learnt value changed by two instances moves by both changes. After the three
//! files, `tables.manifest` is written with a generation number and the checksum of each file, so
//! a load can tell whether the three files are one save's (a crash between two renames leaves them
//! mixed: each file is whole, and the load says which one is from another save).

use super::attack::{AttackLearner, AttackStateConfig, AttackStateSpace};
use super::builders::BuilderModel;
use super::learning::{BuilderPolicy, LearningSettings};
use crate::game::Game;
use braiin_learn::persist::{self, LoadOutcome, SavedTable};
use braiin_learn::QTable;
use std::path::{Path, PathBuf};

/// AIOptions keys (AIOptions.lua declares them; values arrive as text).
pub const OPTION_LEARNING: &str = "learning";
pub const OPTION_EPSILON: &str = "epsilon";
pub const OPTION_PRETRAINED: &str = "pretrained";
pub const OPTION_BUILDER_POLICY: &str = "builder_policy";

/// Frames between two saves during play (three game minutes).
pub const SAVE_INTERVAL: i32 = 30 * 60 * 3;

/// The learning settings the options ask for; unreadable values are logged and ignored.
pub fn settings_from_options(game: &dyn Game) -> LearningSettings {
    let mut s = LearningSettings::default();
    if let Some(v) = game.option(OPTION_LEARNING) {
        match v.trim().to_ascii_lowercase().as_str() {
            "1" | "true" | "on" | "yes" => s.learning = true,
            "0" | "false" | "off" | "no" => s.learning = false,
            other => {
                log::warn!("option {OPTION_LEARNING}: '{other}' is not on/off; learning stays on")
            }
        }
    }
    if let Some(v) = game.option(OPTION_EPSILON) {
        match v.trim().parse::<f64>() {
            Ok(e) if (0.0..=1.0).contains(&e) => s.epsilon = e,
            _ => log::warn!(
                "option {OPTION_EPSILON}: '{v}' is not in [0, 1]; keeping {}",
                s.epsilon
            ),
        }
    }
    if let Some(v) = game.option(OPTION_BUILDER_POLICY) {
        match v.trim().to_ascii_lowercase().as_str() {
            "learned" => s.builder_policy = BuilderPolicy::Learned,
            "rule" => s.builder_policy = BuilderPolicy::Rule,
            other => log::warn!(
                "option {OPTION_BUILDER_POLICY}: '{other}' is not learned or rule; keeping {:?}",
                s.builder_policy
            ),
        }
    }
    s
}

/// A file-system-safe form of the game's name: letters, digits, `-`, `_` and `.` (anything else,
/// control characters and path separators included, becomes `_`), at most 100 characters, never
/// starting with a dot (so never `.` or `..`), never empty.
pub fn game_dir_name(game_name: &str) -> String {
    let mut cleaned: String = game_name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .take(100)
        .collect();
    if cleaned.starts_with('.') {
        cleaned.replace_range(0..1, "_");
    }
    if cleaned.is_empty() {
        "unnamed".into()
    } else {
        cleaned
    }
}

/// This game's own directory of learnt tables, if the host gives us a data dir.
pub fn learned_dir(game: &dyn Game) -> Option<PathBuf> {
    game.data_dir()
        .map(|d| d.join("learned").join(game_dir_name(&game.game_name())))
}

/// Where this game's builders table is kept, if the host gives us a data dir.
pub fn table_path(game: &dyn Game) -> Option<PathBuf> {
    learned_dir(game).map(|d| d.join(BUILDERS_FILE))
}

/// The builders' table at start, and how many games it learnt from.
pub fn load_table(game: &dyn Game, model: &BuilderModel) -> (QTable, u64) {
    let (table, games, _) = load_table_and_source(game, model);
    (table, games)
}

/// The builders' table and its visit counts at start, and how many games the table learnt from.
/// The counts are the ones saved beside whichever table was loaded: this game's own, or the
/// pre-trained one (`braiin train-world` writes both). Our own visits file is checked even when
/// the table starts fresh (a bad one is kept aside).
pub fn load_learned(game: &dyn Game, model: &BuilderModel) -> (QTable, QTable, u64) {
    let _lock = learned_dir(game).and_then(|d| DirLock::shared(&d));
    load_learned_unlocked(game, model)
}

fn load_learned_unlocked(game: &dyn Game, model: &BuilderModel) -> (QTable, QTable, u64) {
    let (table, games, source) = load_table_and_source(game, model);
    let own_visits = visits_path(game);
    let source_visits = source.as_ref().map(|(p, _)| p.with_file_name(VISITS_FILE));
    if source_visits != own_visits {
        // Not used (the table is fresh or pre-trained), but a bad one of ours is set aside now.
        if let Some(own) = own_visits.filter(|p| p.exists()) {
            let _ = load_from(&own, model, "builders visits", Origin::Own);
        }
    }
    let origin = source.map_or(Origin::Own, |(_, o)| o);
    let visits = load_visits_at(source_visits, model, &table, origin);
    (table, visits, games)
}

/// Whose a file is: ours (in our own `learned/` dir: a bad one is kept aside) or one an option
/// names (only ever read).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Origin {
    Own,
    Option,
}

/// The largest file an option may name (a table of the builders' layout is well under 1 MB).
pub const MAX_OPTION_FILE: u64 = 64 << 20;

/// The file an option names (`None` if unset or empty).
fn option_path(game: &dyn Game, key: &str) -> Option<PathBuf> {
    game.option(key)
        .map(|p| PathBuf::from(p.trim()))
        .filter(|p| !p.as_os_str().is_empty())
}

/// [`load_table`], and the file it came from (`None`: fresh).
fn load_table_and_source(
    game: &dyn Game,
    model: &BuilderModel,
) -> (QTable, u64, Option<(PathBuf, Origin)>) {
    let own = table_path(game)
        .filter(|p| p.exists())
        .map(|p| (p, Origin::Own));
    let pre = option_path(game, OPTION_PRETRAINED).map(|p| (p, Origin::Option));
    for (path, origin) in own.into_iter().chain(pre) {
        if let Some((table, games)) = load_from(&path, model, "builders table", origin) {
            return (table, games, Some((path, origin)));
        }
    }
    log::info!(
        "builders table: starting fresh ({} states)",
        model.state_count()
    );
    (model.empty_table(), 0, None)
}

/// A table of the builders' layout from `path`, and the games it learnt from; `None` (logged)
/// if there is none to use. A bad file of our own is kept aside; an option's file is left alone.
/// `what` names it in the log.
fn load_from(
    path: &Path,
    model: &BuilderModel,
    what: &str,
    origin: Origin,
) -> Option<(QTable, u64)> {
    if origin == Origin::Option {
        let desc = model.description();
        return match persist::load_bounded(path, &desc, model.action_count(), MAX_OPTION_FILE) {
            Ok(saved) => {
                log::info!(
                    "{what}: loaded {} ({} games learnt)",
                    path.display(),
                    saved.episodes
                );
                Some((saved.table, saved.episodes))
            }
            Err(e) => {
                log::warn!("{what}: cannot use {e}; the file is left as it is");
                None
            }
        };
    }
    let fresh = || saved_table(model, &model.empty_table(), 0);
    match persist::load_or_fresh(path, &model.description(), model.action_count(), fresh) {
        Ok((saved, LoadOutcome::Loaded)) => {
            log::info!(
                "{what}: loaded {} ({} games learnt)",
                path.display(),
                saved.episodes
            );
            Some((saved.table, saved.episodes))
        }
        Ok((_, LoadOutcome::Missing)) => None,
        Ok((_, LoadOutcome::Replaced { reason, kept_at })) => {
            log::warn!(
                "{what}: {} unusable ({reason}); kept aside as {}, starting fresh",
                path.display(),
                kept_at.display()
            );
            None
        }
        Err(e) => {
            log::warn!("{what}: cannot read {} ({e})", path.display());
            None
        }
    }
}

/// Save the table atomically as it is, replacing what is on disk (under the directory's lock; for
/// tools and tests: the AI itself saves through [`TableStore`], which merges); failures are
/// logged, never fatal.
pub fn save_table(game: &dyn Game, model: &BuilderModel, table: &QTable, games: u64) {
    save_single(game, BUILDERS_FILE, model, table, games, "builders table");
}

/// Save one table of the builders' layout as the only change: what is on disk is replaced (under
/// the directory's lock), for tests and tools that write a table outright.
fn save_single(
    game: &dyn Game,
    file: &str,
    model: &BuilderModel,
    table: &QTable,
    games: u64,
    what: &str,
) {
    let Some(dir) = learned_dir(game) else { return };
    let (level, message) = match create_dir_synced(&dir) {
        Err(e) => (
            log::Level::Warn,
            format!("{what}: cannot create {} ({e})", dir.display()),
        ),
        Ok(()) => {
            let _lock = DirLock::exclusive(&dir);
            write_table(&dir.join(file), &saved_table(model, table, games), what)
        }
    };
    log::log!(level, "{message}");
}

/// The file names in `learned/<game>/`.
const BUILDERS_FILE: &str = "builders.bin";
const ATTACK_FILE: &str = "attack.json";
const MANIFEST_FILE: &str = "tables.manifest";
const LOCK_FILE: &str = ".lock";

/// The visit counts' file name, beside the builders' table.
const VISITS_FILE: &str = "builders_visits.bin";

/// Where this game's visit counts are kept: beside the builders' table, in the same layout.
pub fn visits_path(game: &dyn Game) -> Option<PathBuf> {
    learned_dir(game).map(|d| d.join(VISITS_FILE))
}

pub use super::learning::EXPERIENCED;

/// How often each builder action was started in each state, saved with the table. Without a
/// usable record (a table trained offline, or kept from before counts were saved) every learnt
/// value of `table` counts as experienced.
pub fn load_visits(game: &dyn Game, model: &BuilderModel, table: &QTable) -> QTable {
    load_visits_at(visits_path(game), model, table, Origin::Own)
}

/// [`load_visits`] from `path`.
fn load_visits_at(
    path: Option<PathBuf>,
    model: &BuilderModel,
    table: &QTable,
    origin: Origin,
) -> QTable {
    let saved = path
        .filter(|p| p.exists())
        .and_then(|path| load_from(&path, model, "builders visits", origin));
    if let Some((visits, _)) = saved {
        return visits;
    }
    let mut visits = model.empty_table();
    for state in 0..table.state_count() {
        for action in 0..table.action_count() {
            if table.get(state, action) != 0.0 {
                visits.set(state, action, EXPERIENCED);
            }
        }
    }
    visits
}

/// Save the visit counts atomically; failures are logged, never fatal.
pub fn save_visits(game: &dyn Game, model: &BuilderModel, visits: &QTable, games: u64) {
    save_single(game, VISITS_FILE, model, visits, games, "builders visits");
}

fn saved_table(model: &BuilderModel, table: &QTable, games: u64) -> SavedTable {
    let mut saved = SavedTable::new(
        model.description(),
        BuilderModel::hyperparameters(),
        table.clone(),
    );
    saved.episodes = games;
    saved
}

/// Write a table atomically; the line to log (starting with `what`) says how it went.
fn write_table(path: &Path, saved: &SavedTable, what: &str) -> (log::Level, String) {
    write_with(path, what, |p| persist::save(p, saved))
}

/// Save through `save`; the line to log says how it went. The directory exists.
fn write_with<E: std::fmt::Display>(
    path: &Path,
    what: &str,
    save: impl FnOnce(&Path) -> Result<(), E>,
) -> (log::Level, String) {
    match save(path) {
        Ok(()) => (
            log::Level::Info,
            format!("{what}: saved {}", path.display()),
        ),
        Err(e) => (
            log::Level::Warn,
            format!("{what}: cannot save {} ({e})", path.display()),
        ),
    }
}

/// Create `dir` and its missing parents, syncing each new directory's parent so the new entry
/// survives a crash (and the new directory itself, so its first file's entry has a home).
fn create_dir_synced(dir: &Path) -> std::io::Result<()> {
    let mut missing = Vec::new();
    let mut at = Some(dir);
    while let Some(d) = at {
        if d.as_os_str().is_empty() || d.is_dir() {
            break;
        }
        missing.push(d.to_path_buf());
        at = d.parent();
    }
    std::fs::create_dir_all(dir)?;
    for d in missing.iter().rev() {
        sync_dir(d)?;
        if let Some(parent) = d.parent().filter(|p| !p.as_os_str().is_empty()) {
            sync_dir(parent)?;
        }
    }
    Ok(())
}

#[cfg(unix)]
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    std::fs::File::open(dir)?.sync_all()
}

#[cfg(not(unix))]
fn sync_dir(_dir: &Path) -> std::io::Result<()> {
    Ok(())
}

/// The lock on a `learned/<game>/` directory (its `.lock` file), released when dropped. `None`
/// where locking is impossible (no such directory, a read-only one): loading goes on unlocked,
/// saving too, logged.
struct DirLock(std::fs::File);

impl DirLock {
    fn open(dir: &Path) -> Option<std::fs::File> {
        std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(dir.join(LOCK_FILE))
            .map_err(|e| log::debug!("tables: no lock in {} ({e})", dir.display()))
            .ok()
    }

    /// For loading: other instances may read at the same time, none writes.
    fn shared(dir: &Path) -> Option<DirLock> {
        let file = Self::open(dir)?;
        fs4::fs_std::FileExt::lock_shared(&file)
            .map_err(|e| log::warn!("tables: cannot lock {} ({e})", dir.display()))
            .ok()?;
        Some(DirLock(file))
    }

    /// For saving: no other instance reads or writes meanwhile.
    fn exclusive(dir: &Path) -> Option<DirLock> {
        let file = Self::open(dir)?;
        fs4::fs_std::FileExt::lock_exclusive(&file)
            .map_err(|e| log::warn!("tables: cannot lock {} ({e})", dir.display()))
            .ok()?;
        Some(DirLock(file))
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        let _ = fs4::fs_std::FileExt::unlock(&self.0);
    }
}

/// AIOptions key: an attack table to start from when this game has none yet (written by
/// `braiin experiment ch5 --save`).
pub const OPTION_PRETRAINED_ATTACK: &str = "pretrained_attack";

/// Step size of the attack values in play (the ch5 experiment's default).
pub const ATTACK_ALPHA: f64 = 0.05;

/// Where this game's attack table is kept. The name is kept from when it was JSON; it is now
/// written in the checksummed postcard form (loading recognises either by its first bytes).
pub fn attack_table_path(game: &dyn Game) -> Option<PathBuf> {
    learned_dir(game).map(|d| d.join(ATTACK_FILE))
}

/// The attack learner at start: this game's table, else the pre-trained one the option names,
/// else fresh. Unusable files are kept aside by `AttackLearner::load_or_fresh`.
pub fn load_attack(game: &dyn Game, settings: &LearningSettings) -> AttackLearner {
    let _lock = learned_dir(game).and_then(|d| DirLock::shared(&d));
    load_attack_unlocked(game, settings)
}

fn attack_space() -> AttackStateSpace {
    AttackStateSpace::new(AttackStateConfig::default())
        .expect("the default attack state space is valid")
}

fn load_attack_unlocked(game: &dyn Game, settings: &LearningSettings) -> AttackLearner {
    let own = attack_table_path(game).map(|p| (p, Origin::Own));
    let pre = option_path(game, OPTION_PRETRAINED_ATTACK).map(|p| (p, Origin::Option));
    for (path, origin) in own.into_iter().chain(pre) {
        if origin == Origin::Option {
            let space = attack_space();
            let loaded = persist::load_bounded(&path, &space.description(), 1, MAX_OPTION_FILE)
                .map_err(|e| e.to_string())
                .and_then(|saved| {
                    AttackLearner::from_saved(space, saved, ATTACK_ALPHA, settings.epsilon)
                        .map_err(|e| format!("{}: {e}", path.display()))
                });
            match loaded {
                Ok(learner) => {
                    log::info!(
                        "attack table: loaded {} ({} attacks learnt)",
                        path.display(),
                        learner.episodes
                    );
                    return learner;
                }
                Err(e) => log::warn!("attack table: cannot use {e}; the file is left as it is"),
            }
            continue;
        }
        let loaded = AttackLearner::load_or_fresh(
            &path,
            attack_space(),
            0.0,
            ATTACK_ALPHA,
            settings.epsilon,
        );
        match loaded {
            Ok((learner, LoadOutcome::Loaded)) => {
                log::info!(
                    "attack table: loaded {} ({} attacks learnt)",
                    path.display(),
                    learner.episodes
                );
                return learner;
            }
            Ok((_, LoadOutcome::Missing)) => {}
            Ok((_, LoadOutcome::Replaced { reason, kept_at })) => log::warn!(
                "attack table: {} unusable ({reason}); kept aside as {}, starting fresh",
                path.display(),
                kept_at.display()
            ),
            Err(e) => log::warn!("attack table: cannot read {} ({e})", path.display()),
        }
    }
    log::info!("attack table: starting fresh");
    AttackLearner::new(attack_space(), 0.0, ATTACK_ALPHA, settings.epsilon)
        .expect("the default attack state space and constant hyperparameters are valid")
}

/// Save the attack table atomically next to the builders' table, replacing what is there (under
/// the directory's lock); failures are logged.
pub fn save_attack(game: &dyn Game, learner: &AttackLearner) {
    let Some(dir) = learned_dir(game) else { return };
    let (level, message) = match create_dir_synced(&dir) {
        Err(e) => (
            log::Level::Warn,
            format!("attack table: cannot create {} ({e})", dir.display()),
        ),
        Ok(()) => {
            let _lock = DirLock::exclusive(&dir);
            write_attack(&dir.join(ATTACK_FILE), &learner.to_saved())
        }
    };
    log::log!(level, "{message}");
}

fn write_attack(path: &Path, saved: &SavedTable) -> (log::Level, String) {
    write_with(path, "attack table", |p| {
        persist::save_as(p, saved, persist::Format::Postcard)
    })
}

/// Everything learnt that is kept across games, as this instance holds it at one moment.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub builders: QTable,
    pub visits: QTable,
    /// Games the builders' table (and the counts) learnt from.
    pub games: u64,
    /// The attack table, if the army learns one.
    pub attack: Option<SavedTable>,
}

impl Snapshot {
    pub fn of(
        table: &QTable,
        visits: &QTable,
        games: u64,
        attack: Option<&AttackLearner>,
    ) -> Snapshot {
        Snapshot {
            builders: table.clone(),
            visits: visits.clone(),
            games,
            attack: attack.map(AttackLearner::to_saved),
        }
    }
}

/// The learnt tables at start, from this game's directory (or the pre-trained files, or fresh),
/// read under the directory's shared lock, the snapshot checked against the manifest.
pub fn load_game(
    game: &dyn Game,
    model: &BuilderModel,
    settings: &LearningSettings,
) -> (QTable, QTable, u64, AttackLearner) {
    let dir = learned_dir(game);
    let _lock = dir.as_deref().and_then(DirLock::shared);
    let (table, visits, games) = load_learned_unlocked(game, model);
    let attack = load_attack_unlocked(game, settings);
    if let Some(dir) = &dir {
        check_manifest(dir);
    }
    (table, visits, games, attack)
}

/// One line per file of `dir` that is not the last complete save's (see the module notes).
fn check_manifest(dir: &Path) {
    let Ok(bytes) = persist::read_bounded(&dir.join(MANIFEST_FILE), 1 << 16) else {
        return;
    };
    let Ok(manifest) = serde_json::from_slice::<Manifest>(&bytes) else {
        log::warn!(
            "tables: {} is unreadable",
            dir.join(MANIFEST_FILE).display()
        );
        return;
    };
    for (name, sum) in &manifest.files {
        let now = persist::read_bounded(&dir.join(name), persist::MAX_FILE_BYTES)
            .ok()
            .map(|b| persist::checksum(&b));
        if now != Some(*sum) {
            log::warn!(
                "tables: {name} is not the one of save {} (a save was cut short); each file is whole and is used as it is",
                manifest.generation
            );
        }
    }
}

/// `tables.manifest`: which save the three files are from.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default)]
struct Manifest {
    generation: u64,
    /// File name and the checksum of its bytes.
    files: Vec<(String, u64)>,
}

/// Merge one table: per value, on disk now + what `mine` changed since `base` (a value that did
/// not change on disk is taken from `mine` as it is). Tables of another shape are not merged.
fn merge(disk: &QTable, base: &QTable, mine: &QTable) -> QTable {
    let shape = |t: &QTable| (t.state_count(), t.action_count());
    if shape(disk) != shape(mine) || shape(base) != shape(mine) {
        return mine.clone();
    }
    let mut out = mine.clone();
    for s in 0..mine.state_count() {
        for a in 0..mine.action_count() {
            let (d, b, m) = (disk.get(s, a), base.get(s, a), mine.get(s, a));
            if d != b {
                let merged = d + (m - b);
                out.set(s, a, if merged.is_finite() { merged } else { m });
            }
        }
    }
    out
}

/// Save `mine` into `dir`: lock, read what is on disk, merge (see [`merge`]; counters: on disk +
/// ours since `base`), write the three files atomically and the manifest, unlock. Returns the
/// lines to log and, if everything was written, `mine` (the new base of later saves).
fn save_merged(
    dir: &Path,
    model: &BuilderModel,
    mine: &Snapshot,
    base: &Snapshot,
) -> (Vec<(log::Level, String)>, bool) {
    let mut lines = Vec::new();
    if let Err(e) = create_dir_synced(dir) {
        lines.push((
            log::Level::Warn,
            format!("tables: cannot create {} ({e})", dir.display()),
        ));
        return (lines, false);
    }
    let lock = DirLock::exclusive(dir);
    if lock.is_none() {
        lines.push((
            log::Level::Warn,
            format!("tables: saving {} without a lock", dir.display()),
        ));
    }
    let desc = model.description();
    let on_disk = |file: &str, actions: usize, encoder: &braiin_learn::EncoderDescription| {
        persist::load(&dir.join(file), encoder, actions).ok()
    };
    let counter = |disk: Option<u64>, base: u64, mine: u64| {
        disk.unwrap_or(base)
            .saturating_add(mine.saturating_sub(base))
    };
    let mut ok = true;
    let mut files = Vec::new();
    let mut write = |file: &str, saved: SavedTable, what: &str, ok: &mut bool| {
        let path = dir.join(file);
        let line = if file == ATTACK_FILE {
            write_attack(&path, &saved)
        } else {
            write_table(&path, &saved, what)
        };
        *ok &= line.0 == log::Level::Info;
        lines.push(line);
        if let Ok(bytes) = persist::read_bounded(&path, persist::MAX_FILE_BYTES) {
            files.push((file.to_string(), persist::checksum(&bytes)));
        }
    };
    for (file, what, mine_t, base_t) in [
        (
            BUILDERS_FILE,
            "builders table",
            &mine.builders,
            &base.builders,
        ),
        (VISITS_FILE, "builders visits", &mine.visits, &base.visits),
    ] {
        let disk = on_disk(file, model.action_count(), &desc);
        let table = match &disk {
            Some(d) => merge(&d.table, base_t, mine_t),
            None => mine_t.clone(),
        };
        let games = counter(disk.map(|d| d.episodes), base.games, mine.games);
        write(file, saved_table(model, &table, games), what, &mut ok);
    }
    if let Some(attack) = &mine.attack {
        let disk = on_disk(ATTACK_FILE, 1, &attack.encoder);
        let base_attack = base.attack.as_ref();
        let mut saved = attack.clone();
        if let (Some(d), Some(b)) = (&disk, base_attack) {
            saved.table = merge(&d.table, &b.table, &attack.table);
        }
        saved.episodes = counter(
            disk.map(|d| d.episodes),
            base_attack.map_or(0, |b| b.episodes),
            attack.episodes,
        );
        write(ATTACK_FILE, saved, "attack table", &mut ok);
    }
    let manifest_path = dir.join(MANIFEST_FILE);
    let generation = persist::read_bounded(&manifest_path, 1 << 16)
        .ok()
        .and_then(|b| serde_json::from_slice::<Manifest>(&b).ok())
        .map_or(0, |m| m.generation)
        + 1;
    let manifest = Manifest { generation, files };
    let written = serde_json::to_vec(&manifest)
        .map_err(std::io::Error::other)
        .and_then(|bytes| {
            persist::write_atomically(&manifest_path, &bytes, |f, b| {
                std::io::Write::write_all(f, b)
            })
        });
    if let Err(e) = written {
        lines.push((
            log::Level::Warn,
            format!("tables: cannot write {} ({e})", manifest_path.display()),
        ));
    }
    drop(lock);
    (lines, ok)
}

/// This instance's learnt tables on disk: where they are, what it last loaded or saved (the base
/// of the merge), and the saves running on a thread of their own (an atomic save waits for the
/// disk, which would stall the engine's frame). Copies of the tables are taken on the calling
/// thread; the lines to log come back to it (only the engine thread may write to the engine's
/// log). The saving thread is always joined: by [`TableStore::finish`], by the final save, or
/// when the store is dropped.
pub struct TableStore {
    /// `learned/<game>/`, fixed at init (the final save needs no call into the host).
    dir: Option<PathBuf>,
    model: BuilderModel,
    base: Snapshot,
    running: Option<std::thread::JoinHandle<SaveResult>>,
}

/// The lines to log and the snapshot written, if all of it was.
type SaveResult = (Vec<(log::Level, String)>, Option<Snapshot>);

impl TableStore {
    /// The store of `game`'s tables; `loaded` is what was loaded at start.
    pub fn new(game: &dyn Game, model: &BuilderModel, loaded: Snapshot) -> TableStore {
        TableStore {
            dir: learned_dir(game),
            model: model.clone(),
            base: loaded,
            running: None,
        }
    }

    /// Start saving `mine` on the saving thread, unless a save is still running (then false).
    pub fn start(&mut self, mine: Snapshot) -> bool {
        self.poll();
        if self.running.is_some() {
            return false;
        }
        let Some(dir) = self.dir.clone() else {
            return true;
        };
        let (model, base) = (self.model.clone(), self.base.clone());
        let spawned = std::thread::Builder::new()
            .name("braiin-save".into())
            .spawn(move || {
                let (lines, ok) = save_merged(&dir, &model, &mine, &base);
                (lines, ok.then_some(mine))
            });
        match spawned {
            Ok(handle) => {
                self.running = Some(handle);
                true
            }
            Err(e) => {
                log::warn!("tables: cannot start the saving thread ({e})");
                false
            }
        }
    }

    /// Log the lines of a save that has finished; never waits.
    pub fn poll(&mut self) {
        if self.running.as_ref().is_some_and(|h| h.is_finished()) {
            self.finish();
        }
    }

    /// Wait for a running save and log its lines (a panic on the saving thread with its message).
    pub fn finish(&mut self) {
        if let Some(handle) = self.running.take() {
            match handle.join() {
                Ok((lines, written)) => {
                    for (level, message) in lines {
                        log::log!(level, "{message}");
                    }
                    if let Some(written) = written {
                        self.base = written;
                    }
                }
                Err(payload) => log::error!(
                    "tables: the saving thread panicked: {}; its save is lost, the next one keeps what it had",
                    panic_text(payload.as_ref())
                ),
            }
        }
    }

    /// Save `mine` now, on this thread, after any running save (the final save).
    pub fn save_now(&mut self, mine: Snapshot) {
        self.finish();
        let Some(dir) = self.dir.clone() else { return };
        let (lines, ok) = save_merged(&dir, &self.model, &mine, &self.base);
        for (level, message) in lines {
            log::log!(level, "{message}");
        }
        if ok {
            self.base = mine;
        }
    }
}

impl Drop for TableStore {
    fn drop(&mut self) {
        self.finish();
    }
}

/// The text of a panic payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ai::catalog;
    use crate::ai::fake::FakeGame;

    fn game_in(dir: &Path) -> FakeGame {
        let mut game = FakeGame::new(catalog::tests::test_defs());
        game.data_dir = Some(dir.to_path_buf());
        game
    }

    fn files_in(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn files_an_option_names_are_never_moved_or_changed() {
        let data = tempfile::tempdir().unwrap();
        let user = tempfile::tempdir().unwrap();
        let model = BuilderModel::standard();
        // A text file, and a table of another layout (a valid table file, wrong state space).
        let notes = user.path().join("my_notes.txt");
        std::fs::write(&notes, b"not a table at all").unwrap();
        let other = user.path().join("other_layout.bin");
        let table = QTable::new(6000, 3, 0.5).unwrap();
        let encoder = braiin_learn::ProductEncoder::new(
            "something else",
            [
                braiin_learn::Variable::new("a", 60),
                braiin_learn::Variable::new("b", 100),
            ],
        )
        .unwrap()
        .description();
        let foreign = SavedTable::new(encoder, BuilderModel::hyperparameters(), table);
        persist::save(&other, &foreign).unwrap();
        let other_bytes = std::fs::read(&other).unwrap();
        for (builders, attack) in [(&notes, &other), (&other, &notes)] {
            let mut game = game_in(data.path());
            game.options
                .insert(OPTION_PRETRAINED.into(), builders.display().to_string());
            game.options.insert(
                OPTION_PRETRAINED_ATTACK.into(),
                attack.display().to_string(),
            );
            let settings = LearningSettings::default();
            let (table, _, games, learner) = load_game(&game, &model, &settings);
            assert_eq!((table, games), (model.empty_table(), 0), "fresh");
            assert_eq!(learner.episodes, 0);
            assert_eq!(
                files_in(user.path()),
                ["my_notes.txt", "other_layout.bin"],
                "nothing moved, nothing added"
            );
            assert_eq!(std::fs::read(&notes).unwrap(), b"not a table at all");
            assert_eq!(std::fs::read(&other).unwrap(), other_bytes);
        }
    }

    #[test]
    fn a_fifo_or_a_device_named_by_an_option_is_refused_at_once() {
        let data = tempfile::tempdir().unwrap();
        let user = tempfile::tempdir().unwrap();
        let fifo = user.path().join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        let model = BuilderModel::standard();
        let mut names = vec!["/dev/zero".to_string()];
        if made.is_ok_and(|s| s.success()) {
            names.push(fifo.display().to_string());
        }
        for name in names {
            let mut game = game_in(data.path());
            game.options.insert(OPTION_PRETRAINED.into(), name.clone());
            game.options
                .insert(OPTION_PRETRAINED_ATTACK.into(), name.clone());
            let started = std::time::Instant::now();
            let (table, _, games, _) = load_game(&game, &model, &LearningSettings::default());
            assert_eq!((table, games), (model.empty_table(), 0), "{name}");
            assert!(started.elapsed().as_secs() < 5, "{name} took long");
        }
    }

    #[test]
    fn a_game_name_cannot_leave_the_learned_dir() {
        for (name, dir) in [
            ("..", "_."),
            (".", "_"),
            ("../../etc", "_._.._etc"),
            ("a/b\\c", "a_b_c"),
            ("line\nbreak\0", "line_break_"),
            ("", "unnamed"),
            ("Braiin BA 1.0", "Braiin_BA_1.0"),
        ] {
            assert_eq!(game_dir_name(name), dir, "{name:?}");
        }
        assert_eq!(game_dir_name(&"x".repeat(500)).len(), 100);
        let data = tempfile::tempdir().unwrap();
        let mut game = game_in(data.path());
        game.name = "..".into();
        let path = table_path(&game).unwrap();
        assert!(path.starts_with(data.path().join("learned")), "{path:?}");
        assert_eq!(path.parent().unwrap().file_name().unwrap(), "_.");
    }

    #[test]
    fn the_visits_file_is_checked_even_when_the_table_starts_fresh() {
        let data = tempfile::tempdir().unwrap();
        let game = game_in(data.path());
        let model = BuilderModel::standard();
        let visits = visits_path(&game).unwrap();
        std::fs::create_dir_all(visits.parent().unwrap()).unwrap();
        std::fs::write(&visits, b"garbage").unwrap();
        let (table, counts, games) = load_learned(&game, &model);
        assert_eq!(
            (table, counts, games),
            (model.empty_table(), model.empty_table(), 0)
        );
        assert!(!visits.exists(), "the bad visits file was kept aside");
        let names = files_in(visits.parent().unwrap());
        assert!(
            names
                .iter()
                .any(|n| n.starts_with("builders_visits.bin.corrupt-")),
            "{names:?}"
        );
    }

    #[test]
    fn flipped_bits_in_the_attack_table_are_caught() {
        let data = tempfile::tempdir().unwrap();
        let game = game_in(data.path());
        let settings = LearningSettings::default();
        let mut learner = load_attack(&game, &settings);
        for s in 0..20 {
            learner.learn(s * 7 % 480, 50.0 + s as f64).unwrap();
        }
        save_attack(&game, &learner);
        let path = attack_table_path(&game).unwrap();
        let good = std::fs::read(&path).unwrap();
        assert_eq!(load_attack(&game, &settings).episodes, 20);
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..40 {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            let bit = (rng % (good.len() as u64 * 8)) as usize;
            let mut bad = good.clone();
            bad[bit / 8] ^= 1 << (bit % 8);
            std::fs::write(&path, &bad).unwrap();
            let loaded = load_attack(&game, &settings);
            assert_eq!(loaded.episodes, 0, "bit {bit} flipped and accepted");
            assert!(!path.exists(), "the damaged file is kept aside");
        }
    }

    /// Two instances that loaded the same tables, each with its own learning, both saved.
    #[test]
    fn two_instances_sharing_a_dir_both_count() {
        let data = tempfile::tempdir().unwrap();
        let game = game_in(data.path());
        let model = BuilderModel::standard();
        let settings = LearningSettings::default();
        let mut stores = Vec::new();
        let mut mine = Vec::new();
        for _ in 0..2 {
            let (table, visits, games, attack) = load_game(&game, &model, &settings);
            let loaded = Snapshot::of(&table, &visits, games, Some(&attack));
            stores.push(TableStore::new(&game, &model, loaded));
            mine.push((table, visits, attack));
        }
        // Each starts actions in its own states and one in a shared one; each learns an attack.
        for (k, (table, visits, attack)) in mine.iter_mut().enumerate() {
            visits.set(10 + k, 0, 1.0);
            visits.set(99, 2, 1.0);
            table.set(10 + k, 0, 5.0 + k as f64);
            attack.learn(3 + k, 40.0).unwrap();
        }
        // A periodic save of the first, then both end.
        let (t, v, a) = &mine[0];
        assert!(stores[0].start(Snapshot::of(t, v, 0, Some(a))));
        stores[0].finish();
        for (store, (t, v, a)) in stores.iter_mut().zip(&mine) {
            store.save_now(Snapshot::of(t, v, 1, Some(a)));
        }
        let (table, visits, games, attack) = load_game(&game, &model, &settings);
        assert_eq!(games, 2, "both games count");
        assert_eq!(
            (visits.get(10, 0), visits.get(11, 0), visits.get(99, 2)),
            (1.0, 1.0, 2.0)
        );
        assert_eq!((table.get(10, 0), table.get(11, 0)), (5.0, 6.0));
        assert_eq!(attack.episodes, 2);
        assert!(attack.value(3).unwrap() > 0.0 && attack.value(4).unwrap() > 0.0);
        // The manifest names the last save and the three files as they are.
        let dir = learned_dir(&game).unwrap();
        let manifest: Manifest =
            serde_json::from_slice(&std::fs::read(dir.join(MANIFEST_FILE)).unwrap()).unwrap();
        assert_eq!(manifest.generation, 3);
        assert_eq!(manifest.files.len(), 3);
        for (name, sum) in &manifest.files {
            assert_eq!(
                persist::checksum(&std::fs::read(dir.join(name)).unwrap()),
                *sum
            );
        }
    }

    /// Writers in parallel (each its own open of the lock file, as two processes have): no save
    /// is lost.
    #[test]
    fn parallel_saves_lose_no_update() {
        let data = tempfile::tempdir().unwrap();
        let model = BuilderModel::standard();
        let (writers, saves) = (4, 8);
        std::thread::scope(|scope| {
            for w in 0..writers {
                let (path, model) = (data.path(), &model);
                scope.spawn(move || {
                    let game = game_in(path);
                    let loaded = Snapshot::of(&model.empty_table(), &model.empty_table(), 0, None);
                    let mut store = TableStore::new(&game, model, loaded);
                    let mut visits = model.empty_table();
                    for k in 0..saves {
                        visits.add(w, 1, 1.0);
                        visits.add(500, 0, 1.0);
                        let last = k + 1 == saves;
                        let mine = Snapshot::of(&visits, &visits, u64::from(last), None);
                        store.save_now(mine);
                    }
                });
            }
        });
        let game = game_in(data.path());
        let (_, visits, games) = load_learned(&game, &model);
        assert_eq!(games, writers as u64);
        assert_eq!(visits.get(500, 0), (writers * saves) as f64);
        for w in 0..writers {
            assert_eq!(visits.get(w, 1), saves as f64);
        }
    }
}

//! Learning across games: the AI options that steer learning, and the builders' table on disk.
//!
//! The table lives at `<data dir>/learned/<game name>/builders.bin` (postcard, see
//! `braiin_learn::persist`), one per game because unit costs differ between games. At init it is
//! loaded from there; if there is none, from the pre-trained table the `pretrained` option names;
//! else from the table shipped beside the library (`<install dir>/pretrained/<game>/`, written by
//! `braiin install`); else the AI starts fresh. A bad or mismatched file of our own is moved aside (as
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
//! all instances; a learnt value changed by two instances moves by both changes. After the four
//! files, `tables.manifest` is written with a generation number and the checksum of each file, so
//! a load can tell whether the four files are one save's (a crash between two renames leaves them
//! mixed: each file is whole, and the load says which one is from another save).

use super::attack::{AttackLearner, AttackStateConfig, AttackStateSpace};
use super::builders::{BuilderModel, INITIAL_VALUE};
use super::learning::{BuilderPolicy, LearningSettings};
use crate::game::Game;
use braiin_learn::persist::{self, LoadOutcome, SavedTable};
use braiin_learn::QTable;
use std::path::{Path, PathBuf};

mod shared;

pub use shared::*;

/// AIOptions keys (AIOptions.lua declares them; values arrive as text).
pub const OPTION_LEARNING: &str = "learning";
pub const OPTION_EPSILON: &str = "epsilon";
pub const OPTION_PRETRAINED: &str = "pretrained";
pub const OPTION_BUILDER_POLICY: &str = "builder_policy";
/// Who chooses the attack groups' targets: `learned` (the parametrised state selector, ch. 5; the
/// default) or `nearest` (the most valuable known enemy per distance, a rule).
pub const OPTION_ATTACK_SELECTOR: &str = "attack_selector";

/// Frames between two saves during play (three game minutes).
pub const SAVE_INTERVAL: i32 = 30 * 60 * 3;

/// The learning settings the options ask for; unreadable values are logged and ignored. With
/// learning off nothing explores (epsilon 0, whatever the `epsilon` option says).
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
    // Exploring is for learning: a game that learns nothing plays its best choices only, as the
    // attack selector does (see `targeting`).
    if !s.learning {
        s.epsilon = 0.0;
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

/// Where the tables brAIIn ships with for this game would be:
/// `<install dir>/pretrained/<game>/<file>` (`braiin install` puts them there).
pub fn shipped_path(game: &dyn Game, file: &str) -> Option<PathBuf> {
    game.install_dir().map(|d| {
        d.join(PRETRAINED_DIR)
            .join(game_dir_name(&game.game_name()))
            .join(file)
    })
}

/// The folder of shipped tables beside the installed library.
pub const PRETRAINED_DIR: &str = "pretrained";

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
    let (table, visits, _, games) = load_learned_with_spread(game, model);
    (table, visits, games)
}

/// [`load_learned_unlocked`], and the spread saved beside the table (all 0 where none was
/// recorded: tables trained before the spread was kept).
fn load_learned_with_spread(
    game: &dyn Game,
    model: &BuilderModel,
) -> (QTable, QTable, QTable, u64) {
    let (table, games, source) = load_table_and_source(game, model);
    let beside = |file: &str| source.as_ref().map(|(p, _)| p.with_file_name(file));
    let (source_visits, source_spread) = (beside(VISITS_FILE), beside(SPREAD_FILE));
    let own = |file: &str| learned_dir(game).map(|d| d.join(file));
    for (file, source_file, what) in [
        (VISITS_FILE, &source_visits, "builders visits"),
        (SPREAD_FILE, &source_spread, "builders spread"),
    ] {
        let own = own(file);
        if *source_file != own {
            // Not used (the table is fresh or pre-trained), but a bad one of ours is set aside now.
            if let Some(own) = own.filter(|p| p.exists()) {
                let _ = load_from(&own, model, what, Origin::Own);
            }
        }
    }
    let origin = source.as_ref().map_or(Origin::Own, |(_, o)| *o);
    let visits = load_visits_at(source_visits, model, &table, origin);
    let spread = source_spread
        .filter(|p| p.exists())
        .and_then(|path| load_from(&path, model, "builders spread", origin))
        .map_or_else(|| model.empty_counts(), |(spread, _)| spread);
    (table, visits, spread, games)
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
    let shipped = shipped_path(game, BUILDERS_FILE)
        .filter(|p| p.exists())
        .map(|p| (p, Origin::Option));
    for (path, origin) in own.into_iter().chain(pre).chain(shipped) {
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
    save_locked(game, what, |dir| {
        write_table(&dir.join(file), &saved_table(model, table, games), what)
    });
}

/// Write into this game's learned directory (made if missing) under its exclusive lock; `write`
/// says how it went, which is logged.
fn save_locked(game: &dyn Game, what: &str, write: impl FnOnce(&Path) -> (log::Level, String)) {
    let Some(dir) = learned_dir(game) else { return };
    let (level, message) = match create_dir_synced(&dir) {
        Err(e) => (
            log::Level::Warn,
            format!("{what}: cannot create {} ({e})", dir.display()),
        ),
        Ok(()) => {
            let _lock = DirLock::exclusive(&dir);
            write(&dir)
        }
    };
    log::log!(level, "{message}");
}

/// The file names in `learned/<game>/`.
pub const BUILDERS_FILE: &str = "builders.bin";
pub const ATTACK_FILE: &str = "attack.json";
const MANIFEST_FILE: &str = "tables.manifest";
const LOCK_FILE: &str = ".lock";

/// The visit counts' file name, beside the builders' table.
pub const VISITS_FILE: &str = "builders_visits.bin";

/// The spread's file name, beside the builders' table: per entry, the moving mean square of the
/// errors its visits met (`Learner::track_spread`), which tells how far a value can be trusted.
pub const SPREAD_FILE: &str = "builders_spread.bin";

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
    let mut visits = model.empty_counts();
    for state in 0..table.state_count() {
        for action in 0..table.action_count() {
            if table.get(state, action) != INITIAL_VALUE {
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

/// Save the spread atomically as it is (for tools and tests); failures are logged, never fatal.
pub fn save_spread(game: &dyn Game, model: &BuilderModel, spread: &QTable, games: u64) {
    save_single(game, SPREAD_FILE, model, spread, games, "builders spread");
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
        Self::take(dir, fs4::fs_std::FileExt::lock_shared)
    }

    /// For saving: no other instance reads or writes meanwhile.
    fn exclusive(dir: &Path) -> Option<DirLock> {
        Self::take(dir, fs4::fs_std::FileExt::lock_exclusive)
    }

    fn take(dir: &Path, lock: fn(&std::fs::File) -> std::io::Result<()>) -> Option<DirLock> {
        let file = Self::open(dir)?;
        lock(&file)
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
    let shipped = shipped_path(game, ATTACK_FILE)
        .filter(|p| p.exists())
        .map(|p| (p, Origin::Option));
    for (path, origin) in own.into_iter().chain(pre).chain(shipped) {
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
    save_locked(game, "attack table", |dir| {
        write_attack(&dir.join(ATTACK_FILE), &learner.to_saved())
    });
}

fn write_attack(path: &Path, saved: &SavedTable) -> (log::Level, String) {
    write_with(path, "attack table", |p| {
        persist::save_as(p, saved, persist::Format::Postcard)
    })
}

#[cfg(test)]
mod tests;

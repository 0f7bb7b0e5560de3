//! Learning across games: the AI options that steer learning, and the builders' table on disk.
//!
//! The table lives at `<data dir>/learned/<game name>/builders.bin` (postcard, see
//! `braiin_learn::persist`), one per game because unit costs differ between games. At init it is
//! loaded from there; if there is none, from the pre-trained table the `pretrained` option names;
//! else the AI starts fresh. A bad or mismatched file is moved aside by the learning crate and the
//! AI starts fresh. The table is saved atomically every few game minutes and at release.
//! The army's attack table (chapter 5) sits beside it as `attack.json`, with the
//! `pretrained_attack` option, and is saved at the same moments.

use super::attack::{AttackLearner, AttackStateConfig, AttackStateSpace};
use super::builders::{BuilderModel, BuilderPolicy, LearningSettings};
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

/// A file-system-safe form of the game's name.
pub fn game_dir_name(game_name: &str) -> String {
    let cleaned: String = game_name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if cleaned.is_empty() {
        "unnamed".into()
    } else {
        cleaned
    }
}

/// Where this game's builders table is kept, if the host gives us a data dir.
pub fn table_path(game: &dyn Game) -> Option<PathBuf> {
    game.data_dir().map(|d| {
        d.join("learned")
            .join(game_dir_name(&game.game_name()))
            .join("builders.bin")
    })
}

/// The builders' table at start, and how many games it learnt from.
pub fn load_table(game: &dyn Game, model: &BuilderModel) -> (QTable, u64) {
    let (table, games, _) = load_table_and_source(game, model);
    (table, games)
}

/// The builders' table and its visit counts at start, and how many games the table learnt from.
/// The counts are the ones saved beside whichever table was loaded: this game's own, or the
/// pre-trained one (`braiin train-world` writes both).
pub fn load_learned(game: &dyn Game, model: &BuilderModel) -> (QTable, QTable, u64) {
    let (table, games, source) = load_table_and_source(game, model);
    let visits = load_visits_at(source.map(|p| p.with_file_name(VISITS_FILE)), model, &table);
    (table, visits, games)
}

/// The file an option names (`None` if unset or empty).
fn option_path(game: &dyn Game, key: &str) -> Option<PathBuf> {
    game.option(key)
        .map(|p| PathBuf::from(p.trim()))
        .filter(|p| !p.as_os_str().is_empty())
}

/// [`load_table`], and the file it came from (`None`: fresh).
fn load_table_and_source(game: &dyn Game, model: &BuilderModel) -> (QTable, u64, Option<PathBuf>) {
    let own = table_path(game).filter(|p| p.exists());
    for path in own.into_iter().chain(option_path(game, OPTION_PRETRAINED)) {
        if let Some((table, games)) = load_from(&path, model, "builders table") {
            return (table, games, Some(path));
        }
    }
    log::info!(
        "builders table: starting fresh ({} states)",
        model.state_count()
    );
    (model.empty_table(), 0, None)
}

/// A table of the builders' layout from `path`, and the games it learnt from; `None` (logged,
/// with a bad file kept aside) if there is none to use. `what` names it in the log.
fn load_from(path: &Path, model: &BuilderModel, what: &str) -> Option<(QTable, u64)> {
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

/// Save the table atomically; failures are logged, never fatal.
pub fn save_table(game: &dyn Game, model: &BuilderModel, table: &QTable, games: u64) {
    save_at(table_path(game), model, table, games, "builders table");
}

fn save_at(path: Option<PathBuf>, model: &BuilderModel, table: &QTable, games: u64, what: &str) {
    if let Some(path) = path {
        let (level, message) = write_table(&path, &saved_table(model, table, games), what);
        log::log!(level, "{message}");
    }
}

/// The visit counts' file name, beside the builders' table.
const VISITS_FILE: &str = "builders_visits.bin";

/// Where this game's visit counts are kept: beside the builders' table, in the same layout.
pub fn visits_path(game: &dyn Game) -> Option<PathBuf> {
    table_path(game).map(|p| p.with_file_name(VISITS_FILE))
}

/// A state-action counts as experienced from this many starts on (see `Builders::choose`).
pub const EXPERIENCED: f64 = 5.0;

/// How often each builder action was started in each state, saved with the table. Without a
/// usable record (a table trained offline, or kept from before counts were saved) every learnt
/// value of `table` counts as experienced.
pub fn load_visits(game: &dyn Game, model: &BuilderModel, table: &QTable) -> QTable {
    load_visits_at(visits_path(game), model, table)
}

/// [`load_visits`] from `path`.
fn load_visits_at(path: Option<PathBuf>, model: &BuilderModel, table: &QTable) -> QTable {
    let saved = path
        .filter(|p| p.exists())
        .and_then(|path| load_from(&path, model, "builders visits"));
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
    save_at(visits_path(game), model, visits, games, "builders visits");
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

/// Create the file's directory and save through `save`; the line to log says how it went.
fn write_with<E: std::fmt::Display>(
    path: &Path,
    what: &str,
    save: impl FnOnce(&Path) -> Result<(), E>,
) -> (log::Level, String) {
    if let Some(dir) = path.parent() {
        if let Err(e) = std::fs::create_dir_all(dir) {
            return (
                log::Level::Warn,
                format!("{what}: cannot create {} ({e})", dir.display()),
            );
        }
    }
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

/// AIOptions key: an attack table to start from when this game has none yet (written by
/// `braiin experiment ch5 --save`).
pub const OPTION_PRETRAINED_ATTACK: &str = "pretrained_attack";

/// Step size of the attack values in play (the ch5 experiment's default).
pub const ATTACK_ALPHA: f64 = 0.05;

/// Where this game's attack table is kept (JSON, the format `braiin experiment ch5 --save` writes).
pub fn attack_table_path(game: &dyn Game) -> Option<PathBuf> {
    table_path(game).map(|p| p.with_file_name("attack.json"))
}

/// The attack learner at start: this game's table, else the pre-trained one the option names,
/// else fresh. Unusable files are kept aside by `AttackLearner::load_or_fresh`.
pub fn load_attack(game: &dyn Game, settings: &LearningSettings) -> AttackLearner {
    let space = || AttackStateSpace::new(AttackStateConfig::default());
    let own = attack_table_path(game);
    let pre = option_path(game, OPTION_PRETRAINED_ATTACK);
    for path in own.iter().chain(pre.iter()) {
        let loaded = space().and_then(|s| {
            AttackLearner::load_or_fresh(path, s, 0.0, ATTACK_ALPHA, settings.epsilon)
        });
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
    space()
        .and_then(|s| AttackLearner::new(s, 0.0, ATTACK_ALPHA, settings.epsilon))
        .expect("the default attack state space and constant hyperparameters are valid")
}

/// Save the attack table atomically next to the builders' table; failures are logged.
pub fn save_attack(game: &dyn Game, learner: &AttackLearner) {
    if let Some(path) = attack_table_path(game) {
        let (level, message) = write_attack(&path, learner);
        log::log!(level, "{message}");
    }
}

fn write_attack(path: &Path, learner: &AttackLearner) -> (log::Level, String) {
    write_with(path, "attack table", |p| learner.save(p))
}

/// The periodic saves, written on a thread of their own: an atomic save waits for the disk (the
/// file and its directory are synced), which would stall the engine's frame. Copies of the tables
/// are taken on the calling thread; the lines to log come back to it (only the engine thread may
/// write to the engine's log).
#[derive(Default)]
pub struct BackgroundSave {
    running: Option<std::thread::JoinHandle<Vec<(log::Level, String)>>>,
}

impl BackgroundSave {
    /// Start saving copies of both tables, unless a save is still running (then false).
    pub fn start(
        &mut self,
        game: &dyn Game,
        model: &BuilderModel,
        table: &QTable,
        visits: &QTable,
        games: u64,
        attack: Option<&AttackLearner>,
    ) -> bool {
        self.poll();
        if self.running.is_some() {
            return false;
        }
        let builders = table_path(game).map(|p| (p, saved_table(model, table, games)));
        let visits = visits_path(game).map(|p| (p, saved_table(model, visits, games)));
        let attack = attack_table_path(game).zip(attack.cloned());
        let spawned = std::thread::Builder::new()
            .name("braiin-save".into())
            .spawn(move || {
                let mut lines = Vec::new();
                if let Some((path, saved)) = builders {
                    lines.push(write_table(&path, &saved, "builders table"));
                }
                if let Some((path, saved)) = visits {
                    lines.push(write_table(&path, &saved, "builders visits"));
                }
                if let Some((path, learner)) = attack {
                    lines.push(write_attack(&path, &learner));
                }
                lines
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

    /// Wait for a running save and log its lines.
    pub fn finish(&mut self) {
        if let Some(handle) = self.running.take() {
            match handle.join() {
                Ok(lines) => {
                    for (level, message) in lines {
                        log::log!(level, "{message}");
                    }
                }
                Err(_) => log::warn!("tables: the saving thread failed"),
            }
        }
    }
}

//! Tables shared across instances and games: a snapshot of what was loaded, the merge of what this
//! instance learnt into what is on disk under the directory lock, and the background save.

use super::*;

/// Everything learnt that is kept across games, as this instance holds it at one moment.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub builders: QTable,
    pub visits: QTable,
    /// How widely each value's targets scattered (see [`SPREAD_FILE`]).
    pub spread: QTable,
    /// Games the builders' table (and the counts) learnt from.
    pub games: u64,
    /// The attack table, if the army learns one.
    pub attack: Option<SavedTable>,
}

impl Snapshot {
    /// The snapshot, with no spread recorded (see [`Snapshot::with_spread`]).
    pub fn of(
        table: &QTable,
        visits: &QTable,
        games: u64,
        attack: Option<&AttackLearner>,
    ) -> Snapshot {
        let unrecorded = QTable::new(table.state_count(), table.action_count(), 0.0)
            .expect("a table's shape is a valid table's");
        Snapshot {
            builders: table.clone(),
            visits: visits.clone(),
            spread: unrecorded,
            games,
            attack: attack.map(AttackLearner::to_saved),
        }
    }

    /// The snapshot with `spread` as the values' recorded spread.
    pub fn with_spread(mut self, spread: &QTable) -> Snapshot {
        self.spread = spread.clone();
        self
    }
}

/// The learnt tables at start, from this game's directory (or the pre-trained files, or fresh),
/// read under the directory's shared lock, the snapshot checked against the manifest.
pub fn load_game(game: &dyn Game, model: &BuilderModel, settings: &LearningSettings) -> Learnt {
    let dir = learned_dir(game);
    let _lock = dir.as_deref().and_then(DirLock::shared);
    let (table, visits, spread, games) = load_learned_with_spread(game, model);
    let attack = load_attack_unlocked(game, settings);
    if let Some(dir) = &dir {
        check_manifest(dir);
    }
    Learnt {
        table,
        visits,
        spread,
        games,
        attack,
    }
}

/// What [`load_game`] found.
pub struct Learnt {
    pub table: QTable,
    pub visits: QTable,
    pub spread: QTable,
    pub games: u64,
    pub attack: AttackLearner,
}

/// One line per file of `dir` that is not the last complete save's (see the module notes).
pub(super) fn check_manifest(dir: &Path) {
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

/// `tables.manifest`: which save the four files are from.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default)]
pub(super) struct Manifest {
    pub(super) generation: u64,
    /// File name and the checksum of its bytes.
    pub(super) files: Vec<(String, u64)>,
}

/// Merge one table: per value, on disk now + what `mine` changed since `base` (a value that did
/// not change on disk is taken from `mine` as it is). Tables of another shape are not merged.
pub(super) fn merge(disk: &QTable, base: &QTable, mine: &QTable) -> QTable {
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
/// ours since `base`), write the four files atomically and the manifest, unlock. Returns the
/// lines to log and, if everything was written, `mine` (the new base of later saves).
pub(super) fn save_merged(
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
        (SPREAD_FILE, "builders spread", &mine.spread, &base.spread),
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
    pub(super) dir: Option<PathBuf>,
    pub(super) model: BuilderModel,
    pub(super) base: Snapshot,
    pub(super) running: Option<std::thread::JoinHandle<SaveResult>>,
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
                    crate::panic_text(payload.as_ref())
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

//! The game file: what the AI read of a game through its host, in one versioned JSON file.
//!
//! With the AI option [`OPTION_DUMP_GAME`] set to a path, the AI writes a [`GameFile`] there at
//! the first game frame: every unit def exactly as the [`Catalog`] is built from it, the map (size,
//! a coarse height field, metal spots, wind, tide, geothermal vents, our start position) and the
//! resources our team starts with. `braiin dump-game` runs the engine for a few frames to make one;
//! the simulator reads it back with [`GameFile::load`], which checks the format and its version and
//! never panics on a bad file.

use crate::ai::catalog::Catalog;
use crate::game::{Event, Game, MapInfo, Pos, Resource, ResourceState, UnitDef};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The AIOptions key whose value (a path) asks for a game file.
pub const OPTION_DUMP_GAME: &str = "dump_game";

/// What every game file says it is (its `format` field).
pub const GAME_FILE_FORMAT: &str = "braiin-game";

/// The version of the layout this code writes and reads; a file of another version is refused.
pub const GAME_FILE_VERSION: u32 = 1;

/// Elmos between two samples of the height field (8 map squares).
pub const HEIGHT_STEP: f32 = 64.0;

/// At most this many samples along each side of the map; a larger map is sampled more coarsely.
pub const MAX_HEIGHT_SAMPLES: usize = 512;

/// The largest game file [`GameFile::load`] reads.
pub const MAX_GAME_FILE_BYTES: u64 = 256 << 20;

/// One game as the AI saw it. The unit defs are the ones its [`Catalog`] is built from
/// ([`GameFile::catalog`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GameFile {
    /// Always [`GAME_FILE_FORMAT`].
    pub format: String,
    /// The layout's version, [`GAME_FILE_VERSION`] when written by this code.
    pub version: u32,
    /// The game's human name and version, as the host reports them (e.g. "Balanced Annihilation",
    /// "V15.8.2"; the version is empty when the host does not tell).
    pub game: GameId,
    pub map: MapData,
    /// What our team had at the first frame.
    pub start: StartResources,
    /// The team the file was read by.
    pub team: i32,
    /// Every unit type of the game, by ascending id.
    pub unit_defs: Vec<UnitDef>,
}

/// Which game a file describes.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct GameId {
    pub name: String,
    pub version: String,
}

/// The map of a game file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapData {
    /// The map's name as the host reports it (empty when it does not tell).
    pub name: String,
    /// Size, metal spots, wind, tide, geothermal vents and our start position, as the AI reads
    /// them at start.
    pub info: MapInfo,
    pub heights: HeightField,
}

/// The ground's height (negative under water) sampled on a regular grid.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HeightField {
    /// Elmos between two samples; sample (i, j) is at x = (i + 0.5) * step, z = (j + 0.5) * step.
    pub step: f32,
    /// Samples along x and along z.
    pub columns: usize,
    pub rows: usize,
    /// `rows` rows of `columns` samples, the row of z = 0.5 step first.
    pub heights: Vec<f32>,
}

impl HeightField {
    /// Samples `map` with `elevation` every [`HEIGHT_STEP`] elmos (coarser on maps of more than
    /// [`MAX_HEIGHT_SAMPLES`] steps a side). A sample the host cannot tell is 0 and is counted in
    /// the second value.
    pub fn sample(map: &MapInfo, elevation: impl Fn(Pos) -> Option<f32>) -> (Self, usize) {
        let longest = map.width.max(map.height).max(0.0);
        let step = HEIGHT_STEP.max((longest / MAX_HEIGHT_SAMPLES as f32 / 8.0).ceil() * 8.0);
        let count = |side: f32| ((side.max(0.0) / step).ceil() as usize).min(MAX_HEIGHT_SAMPLES);
        let (columns, rows) = (count(map.width), count(map.height));
        let mut heights = Vec::with_capacity(columns * rows);
        let mut missing = 0;
        for j in 0..rows {
            for i in 0..columns {
                let x = (i as f32 + 0.5) * step;
                let z = (j as f32 + 0.5) * step;
                match elevation(Pos::new(x, 0.0, z)).filter(|h| h.is_finite()) {
                    Some(h) => heights.push(h),
                    None => {
                        missing += 1;
                        heights.push(0.0);
                    }
                }
            }
        }
        let field = HeightField {
            step,
            columns,
            rows,
            heights,
        };
        (field, missing)
    }

    /// The height of the sample nearest to (x, z); `None` without samples.
    pub fn at(&self, x: f32, z: f32) -> Option<f32> {
        if self.columns == 0 || self.rows == 0 || self.step <= 0.0 {
            return None;
        }
        // The cast truncates, which is the floor for the non-negative; negatives and NaN give 0
        // (as `floor().max(0.0)` would), without a call to `floorf`.
        let index = |v: f32, n: usize| ((v / self.step) as usize).min(n - 1);
        let (i, j) = (index(x, self.columns), index(z, self.rows));
        self.heights.get(j * self.columns + i).copied()
    }

    /// The height at (x, z) interpolated between the four nearest samples (bilinear; clamped to
    /// the outer samples at the edges); `None` without samples.
    pub fn interpolated(&self, x: f32, z: f32) -> Option<f32> {
        if self.columns == 0 || self.rows == 0 || self.step <= 0.0 {
            return None;
        }
        // Sample (i, j) stands at ((i + 0.5) step, (j + 0.5) step).
        let cell = |v: f32, n: usize| {
            let f = (v / self.step - 0.5).clamp(0.0, (n - 1) as f32);
            let i = (f as usize).min(n.saturating_sub(2));
            (i, (f - i as f32).clamp(0.0, 1.0))
        };
        let ((i, fx), (j, fz)) = (cell(x, self.columns), cell(z, self.rows));
        let get = |i: usize, j: usize| {
            let (i, j) = (i.min(self.columns - 1), j.min(self.rows - 1));
            self.heights.get(j * self.columns + i).copied()
        };
        let (h00, h10) = (get(i, j)?, get(i + 1, j)?);
        let (h01, h11) = (get(i, j + 1)?, get(i + 1, j + 1)?);
        let top = h00 + (h10 - h00) * fx;
        let bottom = h01 + (h11 - h01) * fx;
        Some(top + (bottom - top) * fz)
    }

    /// The ground's slope at (x, z) as the engine measures it (1 − the height of the surface
    /// normal: 0 flat, 1 a wall) and the uphill direction in the x-z plane (a unit vector, or
    /// zero on flat ground); from the interpolated heights half a sample step either side.
    pub fn slope(&self, x: f32, z: f32) -> Option<(f32, (f32, f32))> {
        let e = self.step / 2.0;
        let h = |x: f32, z: f32| self.interpolated(x, z);
        let gx = (h(x + e, z)? - h(x - e, z)?) / (2.0 * e);
        let gz = (h(x, z + e)? - h(x, z - e)?) / (2.0 * e);
        let slope = 1.0 - 1.0 / (1.0 + gx * gx + gz * gz).sqrt();
        let g = gx.hypot(gz);
        let uphill = if g > 0.0 {
            (gx / g, gz / g)
        } else {
            (0.0, 0.0)
        };
        Some((slope, uphill))
    }

    /// The lowest and the highest sample; `None` without samples.
    pub fn range(&self) -> Option<(f32, f32)> {
        let first = *self.heights.first()?;
        Some(
            self.heights
                .iter()
                .fold((first, first), |(lo, hi), &h| (lo.min(h), hi.max(h))),
        )
    }
}

/// Our team's resources at the first frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StartResources {
    pub metal: ResourceState,
    pub energy: ResourceState,
}

/// Why a game file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum GameFileError {
    #[error("cannot read the game file {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("the game file {path} is {bytes} bytes, more than the {MAX_GAME_FILE_BYTES} a game file may have")]
    TooLarge { path: PathBuf, bytes: u64 },
    #[error("not a game file: malformed JSON ({0})")]
    Malformed(String),
    #[error("not a game file: its format is {found:?}, not \"{GAME_FILE_FORMAT}\"")]
    WrongFormat { found: String },
    #[error("game file version {found} is not supported (this brAIIn reads version {GAME_FILE_VERSION}; dump the game again)")]
    WrongVersion { found: String },
    #[error("the game file is inconsistent: {0}")]
    Invalid(String),
}

impl GameFile {
    /// Everything `game` tells of the game now.
    pub fn read(game: &dyn Game) -> Self {
        let info = game.map();
        let (heights, missing) = HeightField::sample(&info, |p| game.elevation(p));
        if missing > 0 {
            log::warn!(
                "game file: the host told no height at {missing} of {} samples (written as 0)",
                heights.heights.len()
            );
        }
        let resource = |r: Resource| {
            game.economy(r).unwrap_or_else(|e| {
                log::warn!("game file: no {r:?} at start ({e}); written as 0");
                ResourceState::default()
            })
        };
        let mut unit_defs = game.unit_defs();
        unit_defs.sort_by_key(|d| d.id);
        GameFile {
            format: GAME_FILE_FORMAT.into(),
            version: GAME_FILE_VERSION,
            game: GameId {
                name: game.game_name(),
                version: game.game_version(),
            },
            map: MapData {
                name: game.map_name(),
                info,
                heights,
            },
            start: StartResources {
                metal: resource(Resource::Metal),
                energy: resource(Resource::Energy),
            },
            team: game.team(),
            unit_defs,
        }
    }

    /// The AI's catalog of this game's unit types, as the AI builds it in the game.
    pub fn catalog(&self) -> Catalog {
        Catalog::new(self.unit_defs.clone())
    }

    /// One unit def by its internal name.
    pub fn def_named(&self, name: &str) -> Option<&UnitDef> {
        self.unit_defs.iter().find(|d| d.name == name)
    }

    /// The file's text (compact JSON).
    pub fn to_json(&self) -> Result<String, GameFileError> {
        serde_json::to_string(self).map_err(|e| GameFileError::Invalid(e.to_string()))
    }

    /// Reads a file's text: the format and the version are checked before anything else, then the
    /// layout, then [`GameFile::validate`].
    pub fn from_json(text: &str) -> Result<Self, GameFileError> {
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| GameFileError::Malformed(e.to_string()))?;
        let Some(object) = value.as_object() else {
            return Err(GameFileError::Malformed("not a JSON object".into()));
        };
        match object.get("format") {
            Some(serde_json::Value::String(f)) if f == GAME_FILE_FORMAT => {}
            other => {
                return Err(GameFileError::WrongFormat {
                    found: other.map_or_else(|| "missing".into(), |v| v.to_string()),
                })
            }
        }
        match object.get("version") {
            Some(v) if v.as_u64() == Some(u64::from(GAME_FILE_VERSION)) => {}
            other => {
                return Err(GameFileError::WrongVersion {
                    found: other.map_or_else(|| "missing".into(), |v| v.to_string()),
                })
            }
        }
        let file: GameFile =
            serde_json::from_value(value).map_err(|e| GameFileError::Malformed(e.to_string()))?;
        file.validate()?;
        Ok(file)
    }

    /// Reads a game file from disk (at most [`MAX_GAME_FILE_BYTES`]).
    pub fn load(path: &Path) -> Result<Self, GameFileError> {
        let io = |source| GameFileError::Io {
            path: path.to_owned(),
            source,
        };
        let bytes = std::fs::metadata(path).map_err(io)?.len();
        if bytes > MAX_GAME_FILE_BYTES {
            return Err(GameFileError::TooLarge {
                path: path.to_owned(),
                bytes,
            });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        Self::from_json(&text)
    }

    /// Writes the file atomically (a temporary file beside `path`, then a rename).
    pub fn save(&self, path: &Path) -> Result<usize, GameFileError> {
        let text = self.to_json()?;
        braiin_learn::persist::write_atomically(path, text.as_bytes(), |f, b| f.write_all(b))
            .map_err(|source| GameFileError::Io {
                path: path.to_owned(),
                source,
            })?;
        Ok(text.len())
    }

    /// Checks what the layout cannot: unit def ids unique and positive, build options naming
    /// known defs, a height field of `columns × rows` samples, finite map size.
    pub fn validate(&self) -> Result<(), GameFileError> {
        let bad = |m: String| Err(GameFileError::Invalid(m));
        let mut ids = BTreeSet::new();
        for def in &self.unit_defs {
            if def.id.0 < 1 {
                return bad(format!("unit def {:?} has id {}", def.name, def.id.0));
            }
            if !ids.insert(def.id) {
                return bad(format!("unit def id {} appears twice", def.id.0));
            }
        }
        for def in &self.unit_defs {
            if let Some(o) = def.build_options.iter().find(|o| !ids.contains(*o)) {
                return bad(format!(
                    "unit def {:?} builds unknown def {}",
                    def.name, o.0
                ));
            }
        }
        let h = &self.map.heights;
        if h.columns.checked_mul(h.rows) != Some(h.heights.len()) {
            return bad(format!(
                "the height field has {} samples, not {} × {}",
                h.heights.len(),
                h.columns,
                h.rows
            ));
        }
        if !h.heights.is_empty() && (h.step.is_nan() || h.step <= 0.0) {
            return bad(format!("the height field's step is {}", h.step));
        }
        let (w, d) = (self.map.info.width, self.map.info.height);
        if !(w.is_finite() && d.is_finite() && w >= 0.0 && d >= 0.0) {
            return bad(format!("the map is {w} × {d} elmos"));
        }
        Ok(())
    }
}

/// The AI's side of [`OPTION_DUMP_GAME`]: the path the option names, until the file is written
/// at the first game frame. A failed write is logged; the game goes on.
#[derive(Debug, Default)]
pub struct PendingDump {
    path: Option<PathBuf>,
}

impl PendingDump {
    /// The dump the options ask for (none when the option is unset or empty).
    pub fn from_options(game: &dyn Game) -> Self {
        let path = game
            .option(OPTION_DUMP_GAME)
            .map(|p| PathBuf::from(p.trim()))
            .filter(|p| !p.as_os_str().is_empty());
        PendingDump { path }
    }

    /// Writes the file at the first `Update`; does nothing afterwards.
    pub fn on_event(&mut self, game: &dyn Game, event: &Event) {
        if !matches!(event, Event::Update { .. }) {
            return;
        }
        let Some(path) = self.path.take() else {
            return;
        };
        let file = GameFile::read(game);
        match file.save(&path) {
            Ok(bytes) => log::info!(
                "{}{} ({} unit defs, {bytes} bytes, frame {})",
                crate::log_lines::GAME_FILE_TAG,
                path.display(),
                file.unit_defs.len(),
                game.frame()
            ),
            Err(e) => log::error!("the game file was not written: {e}"),
        }
    }
}

#[cfg(test)]
mod tests;

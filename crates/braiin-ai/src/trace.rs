//! A record of one team's economy and of what it finished, second by second: with the AI option
//! [`OPTION_TRACE`] set to a path, the AI writes it there as JSON. The engine and the simulator
//! both run the same AI, so their traces of the same script can be laid side by side
//! (`braiin fidelity`).

use crate::game::{Event, Game, Resource, ResourceState, UnitDefId};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The AIOptions key whose value (a path) asks for a trace.
pub const OPTION_TRACE: &str = "trace";

/// What every trace says it is (its `format` field).
pub const TRACE_FORMAT: &str = "braiin-trace";

/// The layout this code writes and reads.
pub const TRACE_VERSION: u32 = 1;

/// Frames between two samples of the economy: the engine updates a team's income once a second.
pub const SAMPLE_INTERVAL: i32 = 30;

/// Frames between two writes of the file, so a run that ends without a release still leaves one.
pub const WRITE_INTERVAL: i32 = 1800;

/// One team's run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    pub format: String,
    pub version: u32,
    pub game: String,
    pub map: String,
    pub team: i32,
    /// Our units at the first sample, by def name (the start commander).
    pub start_units: Vec<String>,
    pub samples: Vec<Sample>,
    /// Our units in the order they were finished.
    pub finished: Vec<Finished>,
    /// Our units in the order they were destroyed (those we saw finished).
    #[serde(default)]
    pub lost: Vec<Lost>,
}

/// The economy at one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub frame: i32,
    pub metal: ResourceState,
    pub energy: ResourceState,
    /// Income summed over the samples so far (income is per second; one sample a second).
    pub metal_produced: f64,
    pub energy_produced: f64,
    /// Where the start unit stood (x, z), while it lives: how it walked between builds.
    #[serde(default)]
    pub commander: Option<(f32, f32)>,
    /// The wind's strength, where the host tells it.
    #[serde(default)]
    pub wind: Option<f32>,
}

/// One of our units finished.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Finished {
    pub frame: i32,
    pub def: String,
    /// When its construction began (its nanoframe appeared); 0 if that was not seen.
    #[serde(default)]
    pub started: i32,
    /// Where it stands.
    #[serde(default)]
    pub x: f32,
    #[serde(default)]
    pub z: f32,
}

/// One of our units destroyed.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Lost {
    pub frame: i32,
    pub def: String,
}

/// Why a trace could not be read.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is not a trace: {source}")]
    Json {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("{path} is a '{format}' file of version {version}, not a {TRACE_FORMAT} of version {TRACE_VERSION}")]
    Format {
        path: PathBuf,
        format: String,
        version: u32,
    },
}

impl Trace {
    /// Reads a trace, checking its format and version.
    pub fn load(path: &Path) -> Result<Self, TraceError> {
        let text = std::fs::read_to_string(path).map_err(|source| TraceError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let trace: Trace = serde_json::from_str(&text).map_err(|source| TraceError::Json {
            path: path.to_path_buf(),
            source,
        })?;
        if trace.format != TRACE_FORMAT || trace.version != TRACE_VERSION {
            return Err(TraceError::Format {
                path: path.to_path_buf(),
                format: trace.format,
                version: trace.version,
            });
        }
        Ok(trace)
    }

    /// The last sample at or before `frame`.
    pub fn sample_at(&self, frame: i32) -> Option<&Sample> {
        self.samples.iter().take_while(|s| s.frame <= frame).last()
    }

    /// The frame the `nth` (from 0) unit of type `def` was finished.
    pub fn finished_frame(&self, def: &str, nth: usize) -> Option<i32> {
        self.finished
            .iter()
            .filter(|f| f.def == def)
            .nth(nth)
            .map(|f| f.frame)
    }
}

/// Keeps a trace while the game runs and writes it.
#[derive(Debug)]
pub struct Recorder {
    path: PathBuf,
    trace: Trace,
    names: BTreeMap<UnitDefId, String>,
    /// When each unit under construction was started.
    started: BTreeMap<crate::game::UnitId, i32>,
    /// The type of each finished unit of ours, to name it when it is destroyed.
    alive: BTreeMap<crate::game::UnitId, String>,
    /// The start unit, once the first sample saw it.
    commander: Option<crate::game::UnitId>,
    /// Whether a write failed (said once, then quiet).
    failed: bool,
}

impl Recorder {
    /// A recorder if the option asks for one.
    pub fn from_options(game: &dyn Game) -> Option<Self> {
        let path = game
            .option(OPTION_TRACE)
            .map(|p| p.trim().to_string())
            .filter(|p| !p.is_empty())?;
        let names = game
            .unit_defs()
            .into_iter()
            .map(|d| (d.id, d.name))
            .collect();
        log::info!("recording a trace to {path}");
        Some(Recorder {
            path: PathBuf::from(path),
            trace: Trace {
                format: TRACE_FORMAT.to_string(),
                version: TRACE_VERSION,
                game: game.game_name(),
                map: game.map_name(),
                team: game.team(),
                ..Trace::default()
            },
            names,
            started: BTreeMap::new(),
            alive: BTreeMap::new(),
            commander: None,
            failed: false,
        })
    }

    fn name(&self, def: Option<UnitDefId>) -> String {
        def.and_then(|d| self.names.get(&d).cloned())
            .unwrap_or_else(|| "unknown".to_string())
    }

    pub fn on_event(&mut self, game: &dyn Game, event: &Event) {
        match *event {
            Event::Update { frame } if frame % SAMPLE_INTERVAL == 0 => {
                self.sample(game, frame);
                if frame > 0 && frame % WRITE_INTERVAL == 0 {
                    self.write();
                }
            }
            Event::UnitCreated { unit, .. } => {
                self.started.insert(unit, game.frame());
            }
            Event::UnitFinished { unit } => {
                let started = self.started.remove(&unit).unwrap_or(0);
                let info = game.unit(unit);
                let def = self.name(info.as_ref().and_then(|u| u.def));
                let pos = info.map(|u| u.pos).unwrap_or_default();
                self.alive.insert(unit, def.clone());
                self.trace.finished.push(Finished {
                    frame: game.frame(),
                    def,
                    started,
                    x: pos.x,
                    z: pos.z,
                });
            }
            Event::UnitDestroyed { unit, .. } => {
                self.started.remove(&unit);
                if let Some(def) = self.alive.remove(&unit) {
                    self.trace.lost.push(Lost {
                        frame: game.frame(),
                        def,
                    });
                }
            }
            _ => {}
        }
    }

    fn sample(&mut self, game: &dyn Game, frame: i32) {
        if self.trace.samples.is_empty() {
            let units = game.own_units();
            self.commander = units.first().map(|u| u.id);
            self.trace.start_units = units.into_iter().map(|u| self.name(u.def)).collect();
        }
        let commander = self
            .commander
            .and_then(|id| game.unit(id))
            .map(|u| (u.pos.x, u.pos.z));
        let read = |r| game.economy(r).unwrap_or_default();
        let (metal, energy) = (read(Resource::Metal), read(Resource::Energy));
        let (m0, e0) = self
            .trace
            .samples
            .last()
            .map_or((0.0, 0.0), |s| (s.metal_produced, s.energy_produced));
        self.trace.samples.push(Sample {
            frame,
            metal,
            energy,
            metal_produced: m0 + f64::from(metal.income),
            energy_produced: e0 + f64::from(energy.income),
            commander,
            wind: game.current_wind(),
        });
    }

    /// Writes the trace (whole, replacing the last write).
    pub fn write(&mut self) {
        let written = serde_json::to_string(&self.trace)
            .map_err(|e| e.to_string())
            .and_then(|text| std::fs::write(&self.path, text).map_err(|e| e.to_string()));
        match written {
            Ok(()) => self.failed = false,
            Err(e) if !self.failed => {
                log::warn!("cannot write the trace {}: {e}", self.path.display());
                self.failed = true;
            }
            Err(_) => {}
        }
    }
}

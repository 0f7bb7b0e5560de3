//! `braiin fidelity`: the same scripted opening played by the real engine and by the simulator's
//! world, laid side by side.
//!
//! BrAIIn plays team 0 with its `script` option (the simulator's scripted base: extractors,
//! energy, a factory and its first units, towers) and its `trace` option (the economy once a
//! second, every unit finished); NullAI holds team 1. The engine run also writes the game file
//! (`dump_game`), so the world plays exactly that game, map and start. Then the world plays the same
//! script for the same time, and the two traces are compared: when each building was finished, and
//! the metal and energy at each game minute.

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use braiin_ai::ai::catalog::Role;
use braiin_ai::game_file::{GameFile, OPTION_DUMP_GAME};
use braiin_ai::scripted::OPTION_SCRIPT;
use braiin_ai::trace::{Trace, OPTION_TRACE};
use braiin_sim::world::{try_play, PlayerKind, Seat, WorldConfig};
use serde::Serialize;

use crate::game::{GameChoice, MapChoice, Side};
use crate::runner::{play, relevant_lines, AiSpec, MatchConfig};

/// The bar: finish times and resources within this share of the engine's.
pub const TOLERANCE: f64 = 0.10;

/// Game seconds the engine plays past the compared window, so the last minute's sample is in.
const WINDOW_MARGIN_SECONDS: f64 = 6.0;

const FRAMES_PER_SECOND: f64 = braiin_sim::world::FRAMES_PER_SECOND as f64;

/// The scripted opening both hosts play.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Opening {
    /// The simulator's scripted base, energy built as it is needed.
    #[default]
    Scripted,
    /// The same base built extractors and factory first: energy is short for minutes, so the
    /// comparison shows how each host shares energy it does not have.
    MetalFirst,
}

impl Opening {
    /// The AI's `script` option value that plays it.
    pub fn script(self) -> &'static str {
        match self {
            Opening::Scripted => "scripted",
            Opening::MetalFirst => "metal-first",
        }
    }
}

impl std::str::FromStr for Opening {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "scripted" => Ok(Opening::Scripted),
            "metal-first" => Ok(Opening::MetalFirst),
            other => Err(format!(
                "unknown opening '{other}': scripted or metal-first"
            )),
        }
    }
}

/// What to compare.
#[derive(Debug, Clone)]
pub struct FidelityOptions {
    pub opening: Opening,
    pub game: GameChoice,
    pub map: MapChoice,
    /// Game minutes compared (the first `minutes` of the game).
    pub minutes: u32,
    /// The engine match's seed (its start positions).
    pub seed: u64,
    /// Team 0's side (BA: ARM or CORE).
    pub side: Side,
    /// More data dirs for the engine, e.g. one BrAIIn is installed in.
    pub data_dirs: Vec<PathBuf>,
    pub engine: Option<PathBuf>,
    pub timeout: Option<Duration>,
    /// Where the game file, both traces and the engine's write dir go (kept).
    pub out_dir: PathBuf,
}

impl FidelityOptions {
    pub fn new(game: GameChoice, map: MapChoice, out_dir: &Path) -> Self {
        FidelityOptions {
            opening: Opening::default(),
            game,
            map,
            minutes: 5,
            seed: 1,
            side: Side::default(),
            data_dirs: Vec::new(),
            engine: None,
            timeout: None,
            out_dir: out_dir.to_path_buf(),
        }
    }
}

/// One value in both runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Compared {
    pub engine: f64,
    pub world: f64,
    /// (world − engine) / scale, where the scale is the engine's value (or, for stored resources,
    /// the storage).
    pub off: f64,
}

impl Compared {
    fn new(engine: f64, world: f64, scale: f64) -> Self {
        let off = if scale.abs() > f64::EPSILON {
            (world - engine) / scale
        } else if (world - engine).abs() <= f64::EPSILON {
            0.0
        } else {
            f64::INFINITY
        };
        Compared { engine, world, off }
    }

    pub fn within(&self) -> bool {
        self.off.abs() <= TOLERANCE
    }
}

/// When one building was finished.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BuildingRow {
    pub def: String,
    /// Which one of its type (from 0).
    pub nth: usize,
    /// Game seconds; `None` in the world: not finished within the window.
    pub engine_seconds: f64,
    pub world_seconds: Option<f64>,
}

impl BuildingRow {
    pub fn off(&self) -> Option<f64> {
        self.world_seconds
            .map(|w| (w - self.engine_seconds) / self.engine_seconds.max(1.0))
    }

    pub fn within(&self) -> bool {
        self.off().is_some_and(|o| o.abs() <= TOLERANCE)
    }
}

/// The resources at one game minute.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MinuteRow {
    pub minute: u32,
    pub metal_produced: Compared,
    pub energy_produced: Compared,
    /// Stored, compared as a share of the storage.
    pub metal_stored: Compared,
    pub energy_stored: Compared,
}

impl MinuteRow {
    /// The bar's part of a minute: the metal and energy produced so far. What is stored is shown
    /// but not held to it: it swings by hundreds with the second a construction starts.
    pub fn within(&self) -> bool {
        self.metal_produced.within() && self.energy_produced.within()
    }
}

/// The comparison of one game.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FidelityReport {
    pub game: String,
    pub map: String,
    pub side: String,
    /// The opening's `script` value (`scripted`, `metal-first`).
    pub opening: String,
    pub minutes: u32,
    pub buildings: Vec<BuildingRow>,
    /// Units the world finished within the window that the engine did not.
    pub world_only: Vec<String>,
    pub resources: Vec<MinuteRow>,
    pub engine_wall_seconds: f64,
    pub world_wall_seconds: f64,
}

impl FidelityReport {
    /// Compares two traces over the first `minutes`; `commander` (its def name) is left out of the
    /// buildings, being there from the start.
    pub fn compare(engine: &Trace, world: &Trace, minutes: u32) -> Self {
        let window = (f64::from(minutes) * 60.0 * FRAMES_PER_SECOND) as i32;
        let in_window = |t: &Trace| -> Vec<(String, usize, i32)> {
            let mut seen: std::collections::BTreeMap<&str, usize> = Default::default();
            t.finished
                .iter()
                .filter(|f| f.frame > 0 && f.frame <= window)
                .map(|f| {
                    let n = seen.entry(f.def.as_str()).or_default();
                    *n += 1;
                    (f.def.clone(), *n - 1, f.frame)
                })
                .collect()
        };
        let (engine_done, world_done) = (in_window(engine), in_window(world));
        let seconds = |frame: i32| f64::from(frame) / FRAMES_PER_SECOND;
        let buildings = engine_done
            .iter()
            .map(|(def, nth, frame)| BuildingRow {
                def: def.clone(),
                nth: *nth,
                engine_seconds: seconds(*frame),
                world_seconds: world.finished_frame(def, *nth).map(seconds),
            })
            .collect();
        let world_only = world_done
            .iter()
            .filter(|(def, nth, _)| engine.finished_frame(def, *nth).is_none())
            .map(|(def, nth, frame)| format!("{def} #{} at {:.0} s", nth + 1, seconds(*frame)))
            .collect();
        let resources = (1..=minutes)
            .filter_map(|minute| {
                let frame = (minute * 60 * FRAMES_PER_SECOND as u32) as i32;
                let (e, w) = (engine.sample_at(frame)?, world.sample_at(frame)?);
                let stored = |a: f32, b: f32, storage: f32| {
                    Compared::new(f64::from(a), f64::from(b), f64::from(storage))
                };
                Some(MinuteRow {
                    minute,
                    metal_produced: Compared::new(
                        e.metal_produced,
                        w.metal_produced,
                        e.metal_produced,
                    ),
                    energy_produced: Compared::new(
                        e.energy_produced,
                        w.energy_produced,
                        e.energy_produced,
                    ),
                    metal_stored: stored(e.metal.current, w.metal.current, e.metal.storage),
                    energy_stored: stored(e.energy.current, w.energy.current, e.energy.storage),
                })
            })
            .collect();
        FidelityReport {
            game: engine.game.clone(),
            map: engine.map.clone(),
            side: engine.start_units.first().cloned().unwrap_or_default(),
            opening: Opening::default().script().to_string(),
            minutes,
            buildings,
            world_only,
            resources,
            engine_wall_seconds: 0.0,
            world_wall_seconds: 0.0,
        }
    }

    /// The report as pretty JSON (what `fidelity.json` holds).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report of numbers and strings serializes")
    }

    /// Whether every building and every minute's production is within [`TOLERANCE`], and the
    /// engine finished something to compare.
    pub fn within(&self) -> bool {
        !self.buildings.is_empty()
            && self.resources.len() == self.minutes as usize
            && self.buildings.iter().all(BuildingRow::within)
            && self.resources.iter().all(MinuteRow::within)
    }
}

fn percent(off: f64) -> String {
    if off.is_finite() {
        format!("{:+.1}%", off * 100.0)
    } else {
        "n/a".to_string()
    }
}

fn mark(within: bool) -> &'static str {
    if within {
        ""
    } else {
        " *"
    }
}

impl fmt::Display for FidelityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "fidelity: '{}' on '{}', {} playing the {} opening, first {} game minutes \
             (engine {:.0} s, world {:.2} s wall); * = off by more than {:.0}%",
            self.game,
            self.map,
            self.side,
            self.opening,
            self.minutes,
            self.engine_wall_seconds,
            self.world_wall_seconds,
            TOLERANCE * 100.0
        )?;
        writeln!(f)?;
        writeln!(f, "| finished | engine s | world s | off |")?;
        writeln!(f, "|---|---:|---:|---:|")?;
        for b in &self.buildings {
            let world = b
                .world_seconds
                .map_or("not finished".to_string(), |w| format!("{w:.1}"));
            writeln!(
                f,
                "| {} #{} | {:.1} | {world} | {}{} |",
                b.def,
                b.nth + 1,
                b.engine_seconds,
                b.off().map_or("n/a".to_string(), percent),
                mark(b.within())
            )?;
        }
        if !self.world_only.is_empty() {
            writeln!(f)?;
            writeln!(
                f,
                "finished in the world only: {}",
                self.world_only.join(", ")
            )?;
        }
        writeln!(f)?;
        writeln!(
            f,
            "| minute | metal produced (engine / world / off) | energy produced | metal stored (off of storage) | energy stored |"
        )?;
        writeln!(f, "|---:|---:|---:|---:|---:|")?;
        // only the production is held to the bar (see `MinuteRow::within`)
        let cell = |c: &Compared, held: bool| {
            format!(
                "{:.0} / {:.0} / {}{}",
                c.engine,
                c.world,
                percent(c.off),
                mark(!held || c.within())
            )
        };
        for r in &self.resources {
            writeln!(
                f,
                "| {} | {} | {} | {} | {} |",
                r.minute,
                cell(&r.metal_produced, true),
                cell(&r.energy_produced, true),
                cell(&r.metal_stored, false),
                cell(&r.energy_stored, false)
            )?;
        }
        writeln!(f)?;
        let verdict = if self.within() {
            "within the bar"
        } else {
            "NOT within the bar"
        };
        write!(
            f,
            "{verdict}: every finish time and every minute's metal and energy produced within {:.0}% \
             (stored resources are shown, not held to it)",
            TOLERANCE * 100.0
        )
    }
}

/// Both runs and their comparison.
#[derive(Debug, Clone)]
pub struct Fidelity {
    pub report: FidelityReport,
    pub engine: Trace,
    pub world: Trace,
    pub game_file: GameFile,
}

/// `dir` made absolute and created, without the `files` an earlier run left there.
pub(crate) fn fresh_out_dir(dir: &Path, files: &[&str]) -> anyhow::Result<PathBuf> {
    let out = std::path::absolute(dir)
        .map_err(|e| anyhow::anyhow!("bad out dir {}: {e}", dir.display()))?;
    std::fs::create_dir_all(&out)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", out.display()))?;
    for file in files {
        let _ = std::fs::remove_file(out.join(file));
    }
    Ok(out)
}

/// The trace BrAIIn wrote in the engine; if there is none, the error shows the infolog's telling
/// lines.
pub(crate) fn load_engine_trace(path: &Path, infolog: &str) -> anyhow::Result<Trace> {
    Trace::load(path).map_err(|e| {
        anyhow::anyhow!(
            "BrAIIn wrote no trace in the engine ({e}):\n{}",
            relevant_lines(infolog)
        )
    })
}

/// Plays the scripted opening in the engine, then in the world, and compares them.
pub fn run_fidelity(options: &FidelityOptions) -> anyhow::Result<Fidelity> {
    if options.minutes == 0 || options.minutes > 30 {
        anyhow::bail!("--minutes must be 1 to 30, got {}", options.minutes);
    }
    let out = fresh_out_dir(
        &options.out_dir,
        &["game.json", "engine-trace.json", "world-trace.json"],
    )?;
    let game_path = out.join("game.json");
    let engine_trace = out.join("engine-trace.json");
    let world_trace = out.join("world-trace.json");

    let mut braiin = AiSpec::new(braiin_ai::SHORT_NAME);
    braiin.options = vec![
        (
            OPTION_SCRIPT.to_string(),
            options.opening.script().to_string(),
        ),
        (OPTION_TRACE.to_string(), engine_trace.display().to_string()),
        (
            OPTION_DUMP_GAME.to_string(),
            game_path.display().to_string(),
        ),
        ("learning".to_string(), "false".to_string()),
    ];
    let minutes = f64::from(options.minutes) + WINDOW_MARGIN_SECONDS / 60.0;
    let mut config = MatchConfig::new(&[], minutes, options.seed);
    config.ais = vec![braiin, AiSpec::new("NullAI")];
    config.game = options.game.clone();
    config.map = options.map.clone();
    config.sides = vec![options.side, Side::default()];
    config.data_dirs = options.data_dirs.clone();
    config.engine = options.engine.clone();
    config.timeout = options.timeout;
    config.write_dir = Some(out.join("engine"));
    config.keep_write_dir = true;
    let summary =
        play(&config).map_err(|e| anyhow::anyhow!("the engine run of the opening failed: {e}"))?;
    let engine = load_engine_trace(&engine_trace, &summary.infolog)?;
    let file = GameFile::load(&game_path)?;

    let catalog = file.catalog();
    let commander = engine
        .start_units
        .iter()
        .find(|name| {
            file.def_named(name)
                .is_some_and(|d| catalog.role(d.id) == Role::Commander)
        })
        .cloned()
        .ok_or_else(|| {
            anyhow::anyhow!(
                "the engine trace shows no start commander (start units {:?})",
                engine.start_units
            )
        })?;
    let braiin_seat = Seat::new(Box::new(braiin_ai::ai::Ai::new()))
        .with_option(OPTION_SCRIPT, options.opening.script())
        .with_option(OPTION_TRACE, &world_trace.display().to_string())
        .with_option("learning", "false")
        .with_side(&commander);
    // an even seed: team 0 starts where the game file's team started
    let mut world_config =
        WorldConfig::from_game_file(&file, 0, vec![braiin_seat, Seat::from(PlayerKind::Idle)])?
            .minutes(minutes);
    // The engine's wind wanders at random: the world replays this run's, so that the comparison
    // is of what the two do with the same wind.
    world_config.map.wind_schedule = engine
        .samples
        .iter()
        .filter_map(|s| s.wind.map(|w| (s.frame, w)))
        .collect();
    let started = Instant::now();
    try_play(world_config)?;
    let world_wall_seconds = started.elapsed().as_secs_f64();
    let world = Trace::load(&world_trace)?;

    let mut report = FidelityReport::compare(&engine, &world, options.minutes);
    report.opening = options.opening.script().to_string();
    report.engine_wall_seconds = summary.wall_seconds;
    report.world_wall_seconds = world_wall_seconds;
    std::fs::write(out.join("fidelity.json"), report.to_json()).map_err(|e| {
        anyhow::anyhow!("cannot write {}: {e}", out.join("fidelity.json").display())
    })?;
    Ok(Fidelity {
        report,
        engine,
        world,
        game_file: file,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use braiin_ai::game::ResourceState;
    use braiin_ai::trace::{Finished, Sample};

    fn trace(finished: &[(&str, i32)], income: f32) -> Trace {
        let samples = (0..=300)
            .map(|s| Sample {
                frame: s * 30,
                metal: ResourceState {
                    current: 500.0,
                    income,
                    usage: 0.0,
                    storage: 1000.0,
                },
                energy: ResourceState {
                    current: 900.0,
                    income: 20.0,
                    usage: 0.0,
                    storage: 1000.0,
                },
                metal_produced: f64::from(income) * f64::from(s + 1),
                energy_produced: 20.0 * f64::from(s + 1),
                ..Sample::default()
            })
            .collect();
        Trace {
            start_units: vec!["commander".into()],
            finished: finished
                .iter()
                .map(|&(def, frame)| Finished {
                    frame,
                    def: def.to_string(),
                    ..Finished::default()
                })
                .collect(),
            samples,
            ..Trace::default()
        }
    }

    #[test]
    fn close_runs_are_within_the_bar_and_a_late_building_is_not() {
        let engine = trace(&[("mex", 600), ("mex", 1200), ("lab", 3000)], 2.0);
        let close = trace(&[("mex", 630), ("mex", 1150), ("lab", 3100)], 2.1);
        let report = FidelityReport::compare(&engine, &close, 5);
        assert_eq!(report.buildings.len(), 3);
        assert_eq!(report.resources.len(), 5);
        assert!(report.within(), "{report}");

        let late = trace(&[("mex", 630), ("mex", 1150), ("lab", 3600)], 2.1);
        let report = FidelityReport::compare(&engine, &late, 5);
        assert!(!report.buildings[2].within());
        assert!(!report.within(), "{report}");
        assert!(report.to_string().contains("NOT within the bar"));
    }

    #[test]
    fn a_building_the_world_never_finished_and_a_poorer_economy_fail() {
        let engine = trace(&[("mex", 600), ("lab", 3000)], 2.0);
        let missing = trace(&[("mex", 600)], 2.0);
        let report = FidelityReport::compare(&engine, &missing, 5);
        assert_eq!(report.buildings[1].world_seconds, None);
        assert!(!report.within());

        let poor = trace(&[("mex", 600), ("lab", 3000)], 1.5);
        let report = FidelityReport::compare(&engine, &poor, 5);
        assert!(report.buildings.iter().all(BuildingRow::within));
        assert!(!report.resources[0].metal_produced.within());
        assert!(!report.within());

        let extra = trace(&[("mex", 600), ("lab", 3000), ("tank", 4000)], 2.0);
        let report = FidelityReport::compare(&engine, &extra, 5);
        assert_eq!(report.world_only, vec!["tank #1 at 133 s".to_string()]);
    }
}

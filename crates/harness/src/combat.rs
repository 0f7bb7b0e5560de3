//! `braiin fidelity --combat`: the same fight in the real engine and in the simulator's world.
//!
//! Both teams are BrAIIn playing the combat scenario ([`braiin_ai::combat`]): each places its
//! units (team 0's list, team 1's list) facing the other group across the map's centre and
//! fights. The engine places them with the AI cheat that creates a unit (allowed in a game with
//! one player, the runner's spectator host); the world places them as a scenario's set-up. Both
//! record every unit lost in their traces, and the two fights are compared: how many each side
//! lost and when, and when one side was gone.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use braiin_ai::combat::{OPTION_COMBAT_UNITS, PLACE_FRAME};
use braiin_ai::game_file::{GameFile, OPTION_DUMP_GAME};
use braiin_ai::scripted::OPTION_SCRIPT;
use braiin_ai::trace::{Trace, OPTION_TRACE};
use braiin_sim::world::{try_play, Seat, WorldConfig};
use serde::Serialize;

use crate::fidelity::{fresh_out_dir, load_engine_trace};
use crate::game::{GameChoice, MapChoice};
use crate::runner::{play, AiSpec, MatchConfig};

const FRAMES_PER_SECOND: f64 = braiin_sim::world::FRAMES_PER_SECOND as f64;

/// Seconds between two rows of the losses-over-time table.
pub const STEP_SECONDS: u32 = 10;

/// What to fight.
#[derive(Debug, Clone)]
pub struct CombatOptions {
    pub game: GameChoice,
    pub map: MapChoice,
    /// Each team's units, `DEF:COUNT[,DEF:COUNT...]`.
    pub units: [String; 2],
    /// Game seconds played (the fight is usually over well before).
    pub seconds: u32,
    pub data_dirs: Vec<PathBuf>,
    pub engine: Option<PathBuf>,
    pub timeout: Option<Duration>,
    /// Where the game file, both teams' traces of both hosts and the engine's write dir go.
    pub out_dir: PathBuf,
}

impl CombatOptions {
    pub fn new(game: GameChoice, map: MapChoice, units: [String; 2], out_dir: &Path) -> Self {
        CombatOptions {
            game,
            map,
            units,
            seconds: 120,
            data_dirs: Vec::new(),
            engine: None,
            timeout: None,
            out_dir: out_dir.to_path_buf(),
        }
    }
}

/// One side of one fight.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SideResult {
    /// Units placed (finished at the scenario's start).
    pub placed: usize,
    /// Placed units lost by the end.
    pub lost: usize,
    /// Their metal cost (from the game file).
    pub metal_lost: f64,
    /// Game seconds of the first loss.
    pub first_loss: Option<f64>,
    /// Game seconds at which the last placed unit died, if all did.
    pub gone_at: Option<f64>,
    /// Placed units lost by each [`STEP_SECONDS`] from the start.
    pub lost_by: Vec<usize>,
}

impl SideResult {
    /// The side's result from its trace; `metal` gives a def's metal cost by name.
    fn of(trace: &Trace, metal: &BTreeMap<String, f64>, seconds: u32) -> Self {
        let place_frame = PLACE_FRAME;
        let placed: Vec<&str> = trace
            .finished
            .iter()
            .filter(|f| f.frame >= place_frame)
            .map(|f| f.def.as_str())
            .collect();
        let lost: Vec<(i32, &str)> = trace
            .lost
            .iter()
            .filter(|l| l.frame >= place_frame && placed.contains(&l.def.as_str()))
            .map(|l| (l.frame, l.def.as_str()))
            .collect();
        let at = |frame: i32| f64::from(frame - place_frame) / FRAMES_PER_SECOND;
        let metal_lost = lost.iter().filter_map(|(_, def)| metal.get(*def)).sum();
        let lost_by = (1..=seconds / STEP_SECONDS)
            .map(|step| {
                let frame = place_frame + (step * STEP_SECONDS) as i32 * FRAMES_PER_SECOND as i32;
                lost.iter().filter(|(f, _)| *f <= frame).count()
            })
            .collect();
        SideResult {
            placed: placed.len(),
            lost: lost.len(),
            metal_lost,
            first_loss: lost.first().map(|(f, _)| at(*f)),
            gone_at: (!placed.is_empty() && lost.len() == placed.len())
                .then(|| lost.last().map(|(f, _)| at(*f)))
                .flatten(),
            lost_by,
        }
    }

    pub fn survivors(&self) -> usize {
        self.placed - self.lost.min(self.placed)
    }
}

/// One host's fight: both sides.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FightResult {
    pub sides: [SideResult; 2],
    pub wall_seconds: f64,
}

impl FightResult {
    /// The team whose group is left when the other's is gone.
    pub fn winner(&self) -> Option<usize> {
        match (self.sides[0].gone_at, self.sides[1].gone_at) {
            (None, Some(_)) => Some(0),
            (Some(_), None) => Some(1),
            _ => None,
        }
    }

    /// When the fight ended (one side gone), in game seconds.
    pub fn over_at(&self) -> Option<f64> {
        match (self.sides[0].gone_at, self.sides[1].gone_at) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        }
    }
}

/// The comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CombatReport {
    pub game: String,
    pub map: String,
    pub units: [String; 2],
    pub seconds: u32,
    pub engine: FightResult,
    pub world: FightResult,
}

impl CombatReport {
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report of numbers and strings serializes")
    }
}

fn opt_seconds(s: Option<f64>) -> String {
    s.map_or("-".to_string(), |s| format!("{s:.1}"))
}

impl fmt::Display for CombatReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "combat: '{}' on '{}', team 0 {} against team 1 {}, {} game seconds (engine {:.0} s, world {:.2} s wall)",
            self.game,
            self.map,
            self.units[0],
            self.units[1],
            self.seconds,
            self.engine.wall_seconds,
            self.world.wall_seconds
        )?;
        writeln!(f)?;
        writeln!(
            f,
            "| team | placed | lost, engine / world | metal lost, engine / world | first loss s | all gone at s |"
        )?;
        writeln!(f, "|---:|---:|---:|---:|---:|---:|")?;
        for team in 0..2 {
            let (e, w) = (&self.engine.sides[team], &self.world.sides[team]);
            writeln!(
                f,
                "| {team} | {} / {} | {} / {} | {:.0} / {:.0} | {} / {} | {} / {} |",
                e.placed,
                w.placed,
                e.lost,
                w.lost,
                e.metal_lost.abs(),
                w.metal_lost.abs(),
                opt_seconds(e.first_loss),
                opt_seconds(w.first_loss),
                opt_seconds(e.gone_at),
                opt_seconds(w.gone_at)
            )?;
        }
        writeln!(f)?;
        writeln!(
            f,
            "| seconds | team 0 lost, engine / world | team 1 lost, engine / world |"
        )?;
        writeln!(f, "|---:|---:|---:|")?;
        let steps = self.engine.sides[0].lost_by.len();
        for step in 0..steps {
            let cell = |team: usize| {
                format!(
                    "{} / {}",
                    self.engine.sides[team].lost_by[step], self.world.sides[team].lost_by[step]
                )
            };
            writeln!(
                f,
                "| {} | {} | {} |",
                (step as u32 + 1) * STEP_SECONDS,
                cell(0),
                cell(1)
            )?;
            let done = |r: &FightResult| {
                r.over_at()
                    .is_some_and(|t| t < f64::from((step as u32 + 1) * STEP_SECONDS))
            };
            if done(&self.engine) && done(&self.world) {
                break;
            }
        }
        writeln!(f)?;
        let name = |w: Option<usize>| w.map_or("neither".to_string(), |t| format!("team {t}"));
        write!(
            f,
            "winner: engine {}, world {}",
            name(self.engine.winner()),
            name(self.world.winner())
        )
    }
}

/// Both fights and their comparison.
#[derive(Debug, Clone)]
pub struct Combat {
    pub report: CombatReport,
    pub engine: [Trace; 2],
    pub world: [Trace; 2],
}

fn seat_options(units: &str, trace: &Path) -> Vec<(String, String)> {
    vec![
        (OPTION_SCRIPT.to_string(), "combat".to_string()),
        (OPTION_COMBAT_UNITS.to_string(), units.to_string()),
        (OPTION_TRACE.to_string(), trace.display().to_string()),
        ("learning".to_string(), "false".to_string()),
    ]
}

/// Fights in the engine, then in the world, and compares them.
pub fn run_combat(options: &CombatOptions) -> anyhow::Result<Combat> {
    if !(10..=1800).contains(&options.seconds) {
        anyhow::bail!("--seconds must be 10 to 1800, got {}", options.seconds);
    }
    for units in &options.units {
        braiin_ai::combat::parse_units(units).map_err(|e| anyhow::anyhow!("--combat: {e}"))?;
    }
    let trace_file = |host: &str, team: usize| format!("{host}-trace-{team}.json");
    let files = [
        "game.json".to_string(),
        trace_file("engine", 0),
        trace_file("engine", 1),
        trace_file("world", 0),
        trace_file("world", 1),
    ];
    let out = fresh_out_dir(&options.out_dir, &files.each_ref().map(String::as_str))?;
    let game_path = out.join("game.json");
    let trace = |host: &str, team: usize| out.join(trace_file(host, team));

    let ais = (0..2)
        .map(|team| {
            let mut ai = AiSpec::new(braiin_ai::SHORT_NAME);
            ai.options = seat_options(&options.units[team], &trace("engine", team));
            if team == 0 {
                ai.options.push((
                    OPTION_DUMP_GAME.to_string(),
                    game_path.display().to_string(),
                ));
            }
            ai
        })
        .collect();
    // a margin past the window, so the last step's losses are in
    let minutes =
        (f64::from(options.seconds) + 2.0 + f64::from(PLACE_FRAME) / FRAMES_PER_SECOND) / 60.0;
    let mut config = MatchConfig::new(&[], minutes, 1);
    config.ais = ais;
    config.game = options.game.clone();
    config.map = options.map.clone();
    config.data_dirs = options.data_dirs.clone();
    config.engine = options.engine.clone();
    config.timeout = options.timeout;
    config.write_dir = Some(out.join("engine"));
    config.keep_write_dir = true;
    let summary =
        play(&config).map_err(|e| anyhow::anyhow!("the engine run of the fight failed: {e}"))?;
    let engine = [
        load_engine_trace(&trace("engine", 0), &summary.infolog)?,
        load_engine_trace(&trace("engine", 1), &summary.infolog)?,
    ];
    let file = GameFile::load(&game_path)?;

    let seats = (0..2)
        .map(|team| {
            seat_options(&options.units[team], &trace("world", team))
                .into_iter()
                .fold(
                    Seat::new(Box::new(braiin_ai::ai::Ai::new())),
                    |seat, (k, v)| seat.with_option(&k, &v),
                )
        })
        .collect();
    let world_config = WorldConfig::from_game_file(&file, 0, seats)?.minutes(minutes);
    let started = Instant::now();
    try_play(world_config)?;
    let world_wall_seconds = started.elapsed().as_secs_f64();
    let world = [
        Trace::load(&trace("world", 0))?,
        Trace::load(&trace("world", 1))?,
    ];

    let metal: BTreeMap<String, f64> = file
        .unit_defs
        .iter()
        .map(|d| (d.name.clone(), f64::from(d.metal_cost)))
        .collect();
    let fight = |traces: &[Trace; 2], wall_seconds: f64| FightResult {
        sides: [
            SideResult::of(&traces[0], &metal, options.seconds),
            SideResult::of(&traces[1], &metal, options.seconds),
        ],
        wall_seconds,
    };
    let report = CombatReport {
        game: file.game.name.clone(),
        map: engine[0].map.clone(),
        units: options.units.clone(),
        seconds: options.seconds,
        engine: fight(&engine, summary.wall_seconds),
        world: fight(&world, world_wall_seconds),
    };
    std::fs::write(out.join("combat.json"), report.to_json())
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.join("combat.json").display()))?;
    Ok(Combat {
        report,
        engine,
        world,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use braiin_ai::trace::{Finished, Lost};

    fn trace(placed: &[&str], lost: &[(&str, i32)]) -> Trace {
        Trace {
            finished: std::iter::once(Finished {
                frame: 0,
                def: "commander".into(),
                ..Finished::default()
            })
            .chain(placed.iter().map(|d| Finished {
                frame: PLACE_FRAME,
                def: d.to_string(),
                ..Finished::default()
            }))
            .collect(),
            lost: lost
                .iter()
                .map(|&(def, frame)| Lost {
                    frame,
                    def: def.to_string(),
                })
                .collect(),
            ..Trace::default()
        }
    }

    #[test]
    fn a_side_counts_its_placed_units_lost_and_when_it_was_gone() {
        let file: BTreeMap<String, f64> = [("kbot".to_string(), 50.0)].into();
        let beaten = trace(&["kbot", "kbot"], &[("kbot", 330), ("kbot", 630)]);
        let side = SideResult::of(&beaten, &file, 30);
        assert_eq!((side.placed, side.lost, side.survivors()), (2, 2, 0));
        assert_eq!(side.first_loss, Some(10.0));
        assert_eq!(side.gone_at, Some(20.0));
        assert_eq!(side.lost_by, vec![1, 2, 2]);
        assert_eq!(side.metal_lost, 100.0);

        // the commander's death is not the group's
        let holding = trace(&["kbot", "kbot"], &[("commander", 400), ("kbot", 630)]);
        let side = SideResult::of(&holding, &file, 30);
        assert_eq!((side.lost, side.gone_at), (1, None));

        let fight = FightResult {
            sides: [SideResult::of(&beaten, &file, 30), side],
            wall_seconds: 0.0,
        };
        assert_eq!(fight.winner(), Some(1));
        assert_eq!(fight.over_at(), Some(20.0));
    }
}

//! The frame-stepped world: a small Spring that runs whole AIs through the
//! [`Game`](braiin_ai::game::Game) interface.
//!
//! A [`Simulation`] holds a map, the unit types, each team's economy (the shared model of
//! [`crate::economy`]) and units, and one [`Player`] per team. Every frame (30 per game second)
//! it applies the orders given during the previous frame, moves units, builds (paid through the
//! economy, slowed by shortage), fires weapons, removes the dead, updates each team's line of sight,
//! and then delivers the frame's events to each player the way the engine delivers them to an
//! AI: `Init` and the start units first; then each frame `Update`, followed by the unit and enemy
//! events of that frame in the order they happened. A team
//! loses when its commander dies or it has no units left; the game ends when one team is left or at
//! the time limit. Everything is deterministic for a seed.
//!
//! ```
//! use braiin_sim::world::{play, PlayerKind, WorldConfig};
//! let summary = play(WorldConfig::duel(1, PlayerKind::Idle, PlayerKind::Idle).minutes(0.1));
//! assert_eq!(summary.winner, None);
//! ```

pub mod defs;
mod game;
mod grid;
pub mod map;
pub mod path;
mod state;
mod view;

pub use braiin_ai::scripted::{IdleOpponent, ScriptedOpponent};
pub use braiin_ai::Player;
pub use defs::{TableError, UnitTable, UnitType};
pub use game::GameSetupError;
pub use map::{MapError, MetalSpot, SimMap};
pub use state::{command_id, BUILD_STANCE_FRAMES, COMMAND_INTERVAL, FRAMES_PER_SECOND};
pub use view::TeamView;

use crate::ai_options::{options_for_team, AiOption};
use crate::economy::Res;
use braiin_ai::game::{Event, GameError, Order, Pos, UnitDefId, UnitId, UnitInfo};
use serde::Serialize;
use state::State;
use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Side of the default map in map squares: the real-engine test map's.
pub const DEFAULT_MAP_SQUARES: u32 = 256;

/// Why a world cannot be set up.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    #[error("a game needs 1 to 32 players, not {0}")]
    Players(usize),
    #[error("{players} players but the map has {starts} start positions")]
    StartPositions { players: usize, starts: usize },
    #[error("the unit types have no commander (start unit)")]
    NoCommander,
    #[error("team {team}'s side {side:?} is no start commander of the game (its sides: {sides})")]
    UnknownSide {
        team: usize,
        side: String,
        sides: String,
    },
    #[error("the time limit must be at least one frame, not {0}")]
    TimeLimit(i32),
}

/// Who plays a team, for configurations built from the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PlayerKind {
    /// brAIIn itself (`braiin_ai::ai::Ai`).
    Braiin,
    /// The scripted opponent: a small defended base.
    Scripted,
    /// The scripted opponent that also attacks the enemy start in waves of eight light kbots.
    Attacker,
    /// Does nothing (like NullAI).
    Idle,
}

impl PlayerKind {
    pub fn player(self) -> Box<dyn Player> {
        match self {
            PlayerKind::Braiin => Box::new(braiin_ai::ai::Ai::new()),
            PlayerKind::Scripted => Box::new(ScriptedOpponent::new()),
            PlayerKind::Attacker => Box::new(ScriptedOpponent::attacking(
                braiin_ai::scripted::ATTACK_WAVE,
            )),
            PlayerKind::Idle => Box::new(IdleOpponent),
        }
    }
}

/// One team's player: its player, and what the host offers that AI.
pub struct Seat {
    pub player: Box<dyn Player>,
    /// What [`Game::data_dir`] answers (where an AI keeps learned tables); `None` by default.
    pub data_dir: Option<PathBuf>,
    /// What [`Game::install_dir`] answers (where shipped tables are); `None` by default.
    pub install_dir: Option<PathBuf>,
    /// What [`Game::option`] answers (lobby options).
    pub options: BTreeMap<String, String>,
    /// The side the team plays: the name of its start commander's def (e.g. `corcom`) or its
    /// index among the game's start commanders; `None`: team i takes the i-th start commander
    /// (see [`UnitTable::start_commanders`]), round the list.
    pub side: Option<String>,
}

impl Seat {
    pub fn new(player: Box<dyn Player>) -> Self {
        Seat {
            player,
            data_dir: None,
            install_dir: None,
            options: BTreeMap::new(),
            side: None,
        }
    }

    /// Plays the side of this start commander (def name or index, see [`Seat::side`]).
    pub fn with_side(mut self, side: &str) -> Self {
        self.side = Some(side.to_string());
        self
    }

    pub fn with_install_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.install_dir = Some(dir.into());
        self
    }

    pub fn with_data_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.data_dir = Some(dir.into());
        self
    }

    pub fn with_option(mut self, key: &str, value: &str) -> Self {
        self.options.insert(key.to_string(), value.to_string());
        self
    }
}

impl From<PlayerKind> for Seat {
    fn from(kind: PlayerKind) -> Self {
        Seat::new(kind.player())
    }
}

/// Everything a game needs.
pub struct WorldConfig {
    /// Recorded in the summary; [`WorldConfig::duel`] chooses the start positions by it. The same
    /// configuration gives the same game.
    pub seed: u64,
    /// The map, with a start position for each player.
    pub map: SimMap,
    pub units: UnitTable,
    /// The game ends in a draw after this many frames.
    pub max_frames: i32,
    pub game_name: String,
    /// Each team's resources at the start.
    pub start: Res,
    /// Each team's storage before any storage building (the test game sets 1000 of each).
    pub storage: Res,
    /// One per team, team ids in order.
    pub players: Vec<Seat>,
}

impl WorldConfig {
    /// A 1v1 on the real-engine test map (256 squares, 2048 elmos) with the test game's units,
    /// 20 game minutes; the seed picks the start positions.
    pub fn duel(seed: u64, first: impl Into<Seat>, second: impl Into<Seat>) -> Self {
        WorldConfig {
            seed,
            map: SimMap::test_map(DEFAULT_MAP_SQUARES, 2, seed)
                .expect("the default test map has four start positions"),
            units: UnitTable::test_game(),
            max_frames: 20 * 60 * FRAMES_PER_SECOND,
            // The engine's name of the test game, so an AI keys what it learns here as it does there.
            game_name: crate::testgame::game_type(),
            start: Res::new(1000.0, 1000.0),
            // The test game sets 1000 of each with room for exactly that (LuaRules at GameStart).
            storage: Res::new(1000.0, 1000.0),
            players: vec![first.into(), second.into()],
        }
    }

    /// Sets the time limit in game minutes.
    pub fn minutes(mut self, minutes: f64) -> Self {
        self.max_frames = (minutes * 60.0 * FRAMES_PER_SECOND as f64).round().max(1.0) as i32;
        self
    }
}

/// How a game ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Every team but the winner lost its commander or all its units.
    Victory,
    /// The time limit came first.
    TimeLimit,
    /// All teams lost in the same frame.
    Draw,
}

/// One team's part of a [`SimSummary`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimTeamSummary {
    pub team: i32,
    pub player: String,
    /// Units completed during the game by type name (the start commander not counted).
    pub units_built: BTreeMap<String, u32>,
    /// Finished units alive at the end.
    pub units_alive: u32,
    pub alive_by_kind: BTreeMap<String, u32>,
    /// Finished units destroyed (nanoframes destroyed before completion are not counted, as in
    /// the test game's statistics).
    pub units_lost: u32,
    pub lost_by_kind: BTreeMap<String, u32>,
    pub buildings_lost: u32,
    /// Finished enemy units destroyed.
    pub enemies_killed: u32,
    pub enemy_buildings_destroyed: u32,
    /// Damage of every hit on enemy units (unfinished ones included).
    pub damage_dealt: f64,
    pub damage_taken: f64,
    pub metal_produced: f64,
    pub energy_produced: f64,
    pub commander_alive: bool,
}

impl SimTeamSummary {
    /// How many units of the named type were built.
    pub fn built(&self, name: &str) -> u32 {
        self.units_built.get(name).copied().unwrap_or(0)
    }
}

/// The outcome of a simulated game, shaped like the real-engine match summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimSummary {
    pub seed: u64,
    pub teams: Vec<SimTeamSummary>,
    pub winner: Option<i32>,
    pub end: EndReason,
    pub frames: i32,
    pub game_seconds: f64,
    pub wall_seconds: f64,
}

impl fmt::Display for SimSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<String> = self
            .teams
            .iter()
            .map(|t| format!("{} (team {})", t.player, t.team))
            .collect();
        writeln!(
            f,
            "simulated game, seed {}: {}",
            self.seed,
            names.join(" vs ")
        )?;
        match (self.end, self.winner) {
            (EndReason::Victory, Some(w)) => {
                let name = self
                    .teams
                    .get(w as usize)
                    .map_or("?", |t| t.player.as_str());
                writeln!(f, "winner: team {w} ({name})")?
            }
            (EndReason::Draw, _) => writeln!(f, "draw: every team lost")?,
            _ => writeln!(f, "time limit reached, no winner")?,
        }
        let speed = if self.wall_seconds > 0.0 {
            self.game_seconds / self.wall_seconds
        } else {
            f64::INFINITY
        };
        writeln!(
            f,
            "game time {:.1} s ({} frames), wall time {:.2} s ({:.0}x real time)",
            self.game_seconds, self.frames, self.wall_seconds, speed
        )?;
        for t in &self.teams {
            let built: Vec<String> = t
                .units_built
                .iter()
                .map(|(k, v)| format!("{k} {v}"))
                .collect();
            writeln!(f, "team {} {}:", t.team, t.player)?;
            writeln!(
                f,
                "  built: {}",
                if built.is_empty() {
                    "nothing".to_string()
                } else {
                    built.join(", ")
                }
            )?;
            writeln!(
                f,
                "  alive {}, lost {} ({} buildings), killed {} ({} buildings), damage dealt {:.0}, taken {:.0}",
                t.units_alive,
                t.units_lost,
                t.buildings_lost,
                t.enemies_killed,
                t.enemy_buildings_destroyed,
                t.damage_dealt,
                t.damage_taken
            )?;
            writeln!(
                f,
                "  metal produced {:.0}, energy produced {:.0}, commander {}",
                t.metal_produced,
                t.energy_produced,
                if t.commander_alive { "alive" } else { "dead" }
            )?;
        }
        Ok(())
    }
}

/// A game in progress.
pub struct Simulation {
    state: State,
    players: Vec<Seat>,
    released: Vec<bool>,
    seed: u64,
    max_frames: i32,
    game_name: String,
    started: bool,
    end: Option<(EndReason, Option<i32>)>,
    wall: Duration,
}

impl Simulation {
    /// Sets up the map, the unit types and one commander per player on its start position.
    pub fn new(config: WorldConfig) -> Result<Self, WorldError> {
        let players = config.players.len();
        if players == 0 || players > 32 {
            return Err(WorldError::Players(players));
        }
        let starts = config.map.start_positions.len();
        if starts < players {
            return Err(WorldError::StartPositions { players, starts });
        }
        let commanders = game::side_commanders(&config.units, &config.players)?;
        if config.max_frames <= 0 {
            return Err(WorldError::TimeLimit(config.max_frames));
        }
        let mut map = config.map;
        map.start_positions.truncate(players);
        let mut state = State::new(config.units, map, config.start, config.storage, &commanders);
        // The commanders' creation is delivered after Init, as the engine does.
        for team in &mut state.teams {
            team.events.clear();
        }
        let released = vec![false; config.players.len()];
        Ok(Simulation {
            state,
            players: config.players,
            released,
            seed: config.seed,
            max_frames: config.max_frames,
            game_name: config.game_name,
            started: false,
            end: None,
            wall: Duration::ZERO,
        })
    }

    pub fn frame(&self) -> i32 {
        self.state.frame
    }

    pub fn is_over(&self) -> bool {
        self.end.is_some()
    }

    pub fn map(&self) -> &SimMap {
        &self.state.map
    }

    pub fn unit_types(&self) -> &UnitTable {
        &self.state.types
    }

    /// Every living unit, of all teams (the world's own view, not a team's).
    pub fn units(&self) -> Vec<UnitInfo> {
        self.state
            .live_units()
            .map(|u| self.state.info(u))
            .collect()
    }

    /// One living unit, whatever its team.
    pub fn unit(&self, id: UnitId) -> Option<UnitInfo> {
        self.state.unit(id).map(|u| self.state.info(u))
    }

    /// The orders a unit holds now, the current one first.
    pub fn unit_orders(&self, id: UnitId) -> Vec<Order> {
        self.state
            .unit(id)
            .map_or_else(Vec::new, |u| u.queue.iter().cloned().collect())
    }

    /// The start commander of a team.
    pub fn commander(&self, team: i32) -> Option<UnitId> {
        self.state
            .teams
            .get(team as usize)
            .and_then(|t| t.commander)
    }

    /// Places a finished unit of `team` (setting up a scenario); the team receives UnitCreated
    /// (without builder) and UnitFinished with the next frame's events.
    pub fn place_unit(&mut self, team: i32, def: UnitDefId, pos: Pos) -> Result<UnitId, GameError> {
        self.state.place(team, def, pos)
    }

    /// A team's window on the world, as its AI sees it (tests and tools act through it).
    ///
    /// # Panics
    /// If `team` is not a team of this world.
    pub fn view(&mut self, team: i32) -> TeamView<'_> {
        let player = &self.players[team as usize];
        TeamView {
            state: &mut self.state,
            team,
            game_name: &self.game_name,
            data_dir: player.data_dir.as_deref(),
            install_dir: player.install_dir.as_deref(),
            options: &player.options,
        }
    }

    fn deliver(&mut self, team: usize, event: &Event) {
        if self.released[team] {
            return;
        }
        let Seat {
            player,
            data_dir,
            install_dir,
            options,
            ..
        } = &mut self.players[team];
        let mut view = TeamView {
            state: &mut self.state,
            team: team as i32,
            game_name: &self.game_name,
            data_dir: data_dir.as_deref(),
            install_dir: install_dir.as_deref(),
            options,
        };
        player.handle_event(&mut view, event);
    }

    fn release(&mut self, team: usize, reason: i32) {
        if !self.released[team] {
            self.deliver(team, &Event::Release { reason });
            self.released[team] = true;
        }
    }

    /// Delivers the frame's events; `update_first`: `Update` opens the frame's events, as the
    /// engine sends it before its units' events (the first frame ends with it, after the start).
    fn deliver_pending(&mut self, update_first: bool) {
        let update = Event::Update {
            frame: self.state.frame,
        };
        for team in 0..self.players.len() {
            let events = std::mem::take(&mut self.state.teams[team].events);
            if update_first {
                self.deliver(team, &update);
            }
            for event in &events {
                self.deliver(team, event);
            }
            if !update_first {
                self.deliver(team, &update);
            }
        }
    }

    /// Plays one frame (the first call starts the game: Init and the commanders). Returns whether
    /// the game goes on.
    pub fn step(&mut self) -> bool {
        if self.end.is_some() {
            return false;
        }
        let started = Instant::now();
        if !self.started {
            self.started = true;
            for team in 0..self.players.len() {
                let mut events = vec![Event::Init { team: team as i32 }];
                if let Some(c) = self.state.teams[team].commander {
                    events.push(Event::UnitCreated {
                        unit: c,
                        builder: None,
                    });
                    events.push(Event::UnitFinished { unit: c });
                }
                // Units placed before the start follow.
                events.append(&mut self.state.teams[team].events);
                self.state.teams[team].events = events;
            }
            self.deliver_pending(false);
        } else {
            self.state.step();
            let defeated = self.state.update_defeats();
            self.deliver_pending(true);
            for &team in &defeated {
                self.state.mark_defeated(team);
                // The engine's release reason 2: the AI's team died.
                self.release(team as usize, 2);
            }
            let left: Vec<i32> = (0..self.players.len() as i32)
                .filter(|&t| !self.state.teams[t as usize].defeated)
                .collect();
            if self.players.len() >= 2 && left.len() <= 1 {
                self.end = Some(match left.first() {
                    Some(&w) => (EndReason::Victory, Some(w)),
                    None => (EndReason::Draw, None),
                });
            } else if self.state.frame >= self.max_frames {
                self.end = Some((EndReason::TimeLimit, None));
            }
            if self.end.is_some() {
                for team in 0..self.players.len() {
                    // Release reason 1: the game ended.
                    self.release(team, 1);
                }
            }
        }
        self.wall += started.elapsed();
        self.end.is_none()
    }

    /// Plays until the game ends.
    pub fn run(&mut self) {
        while self.step() {}
    }

    /// Plays until `frame` (or the end of the game).
    pub fn run_until(&mut self, frame: i32) {
        while self.state.frame < frame && self.step() {}
    }

    pub fn summary(&self) -> SimSummary {
        let (end, winner) = self.end.unwrap_or((EndReason::TimeLimit, None));
        let teams = self
            .state
            .teams
            .iter()
            .zip(&self.players)
            .map(|(t, p)| {
                let mut alive_by_kind = BTreeMap::new();
                for u in self.state.live_units() {
                    if u.team == t.id && u.is_finished() {
                        let name = self.state.unit_type(u.def).def.name.clone();
                        *alive_by_kind.entry(name).or_insert(0u32) += 1;
                    }
                }
                SimTeamSummary {
                    team: t.id,
                    player: p.player.name(),
                    units_built: t.stats.built.clone(),
                    units_alive: alive_by_kind.values().sum(),
                    alive_by_kind,
                    units_lost: t.stats.lost.values().sum(),
                    lost_by_kind: t.stats.lost.clone(),
                    buildings_lost: t.stats.buildings_lost,
                    enemies_killed: t.stats.kills,
                    enemy_buildings_destroyed: t.stats.buildings_killed,
                    damage_dealt: t.stats.damage_dealt,
                    damage_taken: t.stats.damage_taken,
                    metal_produced: t.stats.produced.metal,
                    energy_produced: t.stats.produced.energy,
                    commander_alive: t.commander_alive,
                }
            })
            .collect();
        SimSummary {
            seed: self.seed,
            teams,
            winner,
            end,
            frames: self.state.frame,
            game_seconds: self.state.frame as f64 / FRAMES_PER_SECOND as f64,
            wall_seconds: self.wall.as_secs_f64(),
        }
    }
}

/// Plays a whole game and summarises it.
pub fn try_play(config: WorldConfig) -> Result<SimSummary, WorldError> {
    let mut world = Simulation::new(config)?;
    world.run();
    Ok(world.summary())
}

/// [`try_play`] for configurations known to be valid ([`WorldConfig::duel`] and its builders).
///
/// # Panics
/// If the configuration is invalid (see [`Simulation::new`]).
pub fn play(config: WorldConfig) -> SimSummary {
    try_play(config).unwrap_or_else(|e| panic!("invalid world configuration: {e}"))
}

/// Options of `braiin simulate` (the command line's flags, in `braiin-cli`).
#[derive(Debug, Clone)]
pub struct SimulateOptions {
    /// Time limit in game minutes.
    pub minutes: f64,
    /// Chooses the start positions (as `braiin match --seed`); the same seed plays the same game.
    pub seed: u64,
    /// Who plays team 0.
    pub player: PlayerKind,
    /// Who plays team 1.
    pub opponent: PlayerKind,
    /// Map side in map squares (8 elmos each; a multiple of 128, the real-engine test map is 256);
    /// the test game's map only.
    pub map_size: u32,
    /// Play the game of this game file (`braiin dump-game`) instead of the built-in test game.
    pub game: Option<PathBuf>,
    /// Each team's side, `TEAM:COMMANDER` (the start commander's def name, e.g. `1:corcom`, or its
    /// index among the game's commanders). Default: team i plays the i-th commander.
    pub sides: Vec<String>,
    /// The writable data dir brAIIn players get (`Game::data_dir`: their learned tables live
    /// there across games); none by default.
    pub data_dir: Option<PathBuf>,
    /// A lobby option for brAIIn players, `[TEAM:]KEY=VALUE` (e.g. `learning=off`,
    /// `1:builder_policy=rule`); without a team for both; repeatable.
    pub ai_options: Vec<AiOption>,
    /// Print the summary as JSON.
    pub json: bool,
}

/// `--ai-option` values as each team's brAIIn options (see [`options_for_team`]).
fn team_options(given: &[AiOption]) -> anyhow::Result<[BTreeMap<String, String>; 2]> {
    if let Some(o) = given.iter().find(|o| o.team.is_some_and(|t| t > 1)) {
        anyhow::bail!("--ai-option {}={}: the team must be 0 or 1", o.key, o.value);
    }
    Ok([0, 1].map(|team| options_for_team(given, team).into_iter().collect()))
}

/// `braiin simulate`: one game in the simulator, summarised.
pub fn run_simulate(args: &SimulateOptions) -> anyhow::Result<()> {
    if !(args.minutes.is_finite() && args.minutes > 0.0 && args.minutes <= 600.0) {
        anyhow::bail!("--minutes must be in (0, 600], got {}", args.minutes);
    }
    let options = team_options(&args.ai_options)?;
    if let Some(dir) = &args.data_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("cannot create data dir {}: {e}", dir.display()))?;
    }
    let player = |kind: PlayerKind, team: usize| {
        let mut p = Seat::from(kind);
        if kind == PlayerKind::Braiin {
            p.data_dir = args.data_dir.clone();
            p.options = options[team].clone();
        }
        p
    };
    let mut seats = [player(args.player, 0), player(args.opponent, 1)];
    for side in &args.sides {
        let (team, commander) = side
            .split_once(':')
            .and_then(|(t, c)| Some((t.trim().parse::<usize>().ok()?, c.trim())))
            .filter(|(t, c)| *t < seats.len() && !c.is_empty())
            .ok_or_else(|| {
                anyhow::anyhow!("--side must be TEAM:COMMANDER with TEAM 0 or 1, got {side:?}")
            })?;
        seats[team].side = Some(commander.to_string());
    }
    let [first, second] = seats;
    let config = match &args.game {
        Some(path) => {
            let file = braiin_ai::game_file::GameFile::load(path)?;
            WorldConfig::from_game_file(&file, args.seed, vec![first, second])?
        }
        None => {
            let mut config = WorldConfig::duel(args.seed, first, second);
            config.map = SimMap::test_map(args.map_size, 2, args.seed)?;
            config
        }
    }
    .minutes(args.minutes);
    let summary = try_play(config)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print!("{summary}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::team_options;
    use crate::ai_options::{parse_ai_option, AiOption};

    fn given(options: &[&str]) -> Vec<AiOption> {
        options
            .iter()
            .map(|o| parse_ai_option(o).unwrap())
            .collect()
    }

    #[test]
    fn an_ai_option_goes_to_both_teams_or_to_the_one_it_names() {
        let [first, second] = team_options(&given(&[
            "1:builder_policy=rule",
            "builder_policy=learned",
            "learning=off",
            "pretrained=/tables/a:b.bin",
        ]))
        .unwrap();
        assert_eq!(first["builder_policy"], "learned");
        assert_eq!(second["builder_policy"], "rule", "a team's own value wins");
        assert_eq!(first["learning"], "off");
        assert_eq!(second["learning"], "off");
        assert_eq!(second["pretrained"], "/tables/a:b.bin");
        assert!(team_options(&given(&["2:learning=off"])).is_err());
        assert!(parse_ai_option("0:learning").is_err());
        assert!(parse_ai_option("=off").is_err());
    }
}

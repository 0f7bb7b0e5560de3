//! What a match produced: the per-team statistics the game's LuaRules (our test game) or our stats
//! widget (other games, see [`super::game`]) write to the infolog (`BRAIIN_MATCH_RESULT {json}` at
//! the end, `BRAIIN_MATCH_PROGRESS {json}` every game minute from the widget), turned into a
//! [`MatchSummary`].

use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// The marker of the result line in infolog.txt.
pub const RESULT_TAG: &str = "BRAIIN_MATCH_RESULT ";
/// The marker of a progress line in infolog.txt (running totals of every team).
pub const PROGRESS_TAG: &str = "BRAIIN_MATCH_PROGRESS ";
/// The marker of the line saying what the engine made of the map.
pub const MAP_TAG: &str = "BRAIIN_MATCH_MAP ";

/// How the match ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// One team was left with its commander.
    Victory,
    /// The game-time limit was reached.
    TimeLimit,
    /// Every team lost its commander at the same time.
    Draw,
}

/// One team's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeamSummary {
    pub team: u32,
    /// The team's ally team (teams of one ally team win or lose together).
    #[serde(default)]
    pub ally_team: u32,
    /// The AI's short name (and version) that played the team.
    pub ai: String,
    /// The team's side (faction) in games that have several; empty in the test game.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub side: String,
    /// Start position (x, z) in elmos.
    pub start: (f32, f32),
    /// Finished units by unit def name (the start commander not included).
    pub built: BTreeMap<String, u32>,
    /// Finished units alive at the end, by unit def name.
    pub alive: BTreeMap<String, u32>,
    /// Finished units lost.
    pub lost: u32,
    /// Enemy units destroyed.
    pub kills: u32,
    /// Damage dealt to enemy units.
    pub damage_dealt: f64,
    pub damage_taken: f64,
    pub metal_produced: f64,
    pub energy_produced: f64,
    /// Metal and energy in store at the end, and the storage capacity.
    pub metal_at_end: f64,
    pub energy_at_end: f64,
    pub metal_storage: f64,
    pub energy_storage: f64,
    pub commander_alive: bool,
}

impl TeamSummary {
    pub fn built_of(&self, unit: &str) -> u32 {
        self.built.get(unit).copied().unwrap_or(0)
    }
    pub fn alive_total(&self) -> u32 {
        self.alive.values().sum()
    }
}

/// The result of one match.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MatchSummary {
    pub game: String,
    pub map: String,
    pub seed: u64,
    pub minutes_limit: f64,
    pub outcome: Outcome,
    /// Index into `teams` of the winning team (victory only).
    pub winner: Option<usize>,
    pub teams: Vec<TeamSummary>,
    pub game_seconds: f64,
    pub wall_seconds: f64,
    /// Each team's running totals every game minute (games other than the test game).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub progress: Vec<Progress>,
    /// The map as the engine loaded it (games other than the test game).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map_facts: Option<MapFacts>,
    /// The match's write dir, when it was kept.
    pub write_dir: Option<PathBuf>,
    /// The full infolog.txt of the match.
    #[serde(skip)]
    pub infolog: String,
}

/// Every team's running totals at one moment of the game.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    pub game_seconds: f64,
    pub teams: Vec<TeamProgress>,
}

/// One team's running totals (from the engine's team statistics).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeamProgress {
    pub team: u32,
    pub metal_produced: f64,
    /// Of that, what the team's mobile builders reclaimed (wrecks, rocks), sampled once a game
    /// second by the stats widget.
    #[serde(default)]
    pub metal_reclaimed: f64,
    pub energy_produced: f64,
    /// Units finished so far (the engine's count: the start commander included).
    pub units_produced: u32,
    pub units_killed: u32,
    pub units_died: u32,
    /// Finished units alive.
    pub alive_total: u32,
    pub commander_alive: bool,
}

/// The map as the engine loaded it, from the stats widget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapFacts {
    /// Size in elmos.
    pub size_x: f64,
    pub size_z: f64,
    /// Geothermal features (vents).
    pub geovents: u32,
    /// Ground height range in elmos (water where below 0).
    pub min_height: f64,
    pub max_height: f64,
    pub wind_min: f64,
    pub wind_max: f64,
    pub tidal: f64,
}

/// The map line of `infolog`, if there is one.
pub fn parse_map_facts(infolog: &str) -> Result<Option<MapFacts>, String> {
    let Some(line) = infolog.lines().find(|l| l.contains(MAP_TAG)) else {
        return Ok(None);
    };
    let json = &line[line.find(MAP_TAG).unwrap_or(0) + MAP_TAG.len()..];
    serde_json::from_str(json.trim())
        .map(Some)
        .map_err(|e| format!("bad map line ({e}): {line}"))
}

/// The progress lines of `infolog`, in game order.
pub fn parse_progress(infolog: &str) -> Result<Vec<Progress>, String> {
    infolog
        .lines()
        .filter_map(|l| {
            l.find(PROGRESS_TAG)
                .map(|at| (l, &l[at + PROGRESS_TAG.len()..]))
        })
        .map(|(line, json)| {
            serde_json::from_str(json.trim())
                .map_err(|e| format!("bad progress line ({e}): {line}"))
        })
        .collect()
}

impl MatchSummary {
    /// The last progress sample at or before `game_seconds` (the engine's totals then).
    pub fn progress_at(&self, game_seconds: f64) -> Option<&Progress> {
        self.progress
            .iter()
            .rev()
            .find(|p| p.game_seconds <= game_seconds + 0.5)
    }

    /// Wall-clock seconds per simulated game minute.
    pub fn wall_seconds_per_game_minute(&self) -> f64 {
        if self.game_seconds > 0.0 {
            self.wall_seconds / (self.game_seconds / 60.0)
        } else {
            f64::NAN
        }
    }

    /// The winner's description: "team 1 (KAIK)" or "time limit" / "draw".
    pub fn result_text(&self) -> String {
        match (self.outcome, self.winner) {
            (Outcome::Victory, Some(i)) => {
                format!("team {} ({})", self.teams[i].team, self.teams[i].ai)
            }
            (Outcome::Victory, None) => "victory (unknown team)".into(),
            (Outcome::TimeLimit, _) => "time limit".into(),
            (Outcome::Draw, _) => "draw".into(),
        }
    }
}

#[derive(Debug, Deserialize)]
struct RawResult {
    reason: String,
    game_seconds: f64,
    winner_ally_team: i64,
    teams: Vec<RawTeam>,
}

#[derive(Debug, Deserialize)]
struct RawTeam {
    team: u32,
    ally_team: i64,
    built: BTreeMap<String, u32>,
    alive: BTreeMap<String, u32>,
    lost: u32,
    kills: u32,
    damage_dealt: f64,
    damage_taken: f64,
    metal_produced: f64,
    energy_produced: f64,
    metal: f64,
    energy: f64,
    metal_storage: f64,
    energy_storage: f64,
    commander_alive: bool,
    start_x: f32,
    start_z: f32,
}

/// The parsed result line of an infolog, without the match's own data (AIs, names, timing).
#[derive(Debug, Clone, PartialEq)]
pub struct GameResult {
    pub outcome: Outcome,
    /// Index into `teams` of the winning team.
    pub winner: Option<usize>,
    pub teams: Vec<TeamSummary>,
    pub game_seconds: f64,
}

/// Finds and parses the result line of `infolog`. `ais[i]` names team i's AI.
pub fn parse_result(infolog: &str, ais: &[String]) -> Result<Option<GameResult>, String> {
    let Some(line) = infolog.lines().rev().find(|l| l.contains(RESULT_TAG)) else {
        return Ok(None);
    };
    let json = &line[line.find(RESULT_TAG).unwrap_or(0) + RESULT_TAG.len()..];
    let raw: RawResult =
        serde_json::from_str(json.trim()).map_err(|e| format!("bad result line ({e}): {line}"))?;
    let outcome = match raw.reason.as_str() {
        "victory" => Outcome::Victory,
        "time_limit" => Outcome::TimeLimit,
        "draw" => Outcome::Draw,
        other => return Err(format!("unknown end reason {other:?} in {line}")),
    };
    let mut teams: Vec<TeamSummary> = raw
        .teams
        .iter()
        .map(|t| TeamSummary {
            team: t.team,
            ally_team: u32::try_from(t.ally_team).unwrap_or(0),
            ai: ais
                .get(t.team as usize)
                .cloned()
                .unwrap_or_else(|| "?".into()),
            side: String::new(),
            start: (t.start_x, t.start_z),
            built: t.built.clone(),
            alive: t.alive.clone(),
            lost: t.lost,
            kills: t.kills,
            damage_dealt: t.damage_dealt,
            damage_taken: t.damage_taken,
            metal_produced: t.metal_produced,
            energy_produced: t.energy_produced,
            metal_at_end: t.metal,
            energy_at_end: t.energy,
            metal_storage: t.metal_storage,
            energy_storage: t.energy_storage,
            commander_alive: t.commander_alive,
        })
        .collect();
    teams.sort_by_key(|t| t.team);
    let winner = if outcome == Outcome::Victory {
        let team = raw
            .teams
            .iter()
            .find(|t| t.ally_team == raw.winner_ally_team)
            .map(|t| t.team);
        team.and_then(|id| teams.iter().position(|t| t.team == id))
    } else {
        None
    };
    Ok(Some(GameResult {
        outcome,
        winner,
        teams,
        game_seconds: raw.game_seconds,
    }))
}

impl fmt::Display for MatchSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "game {}  map {}  seed {}  limit {} min",
            self.game, self.map, self.seed, self.minutes_limit
        )?;
        writeln!(
            f,
            "result: {}  after {:.0} game s ({:.1} game min) in {:.1} wall s",
            self.result_text(),
            self.game_seconds,
            self.game_seconds / 60.0,
            self.wall_seconds
        )?;
        writeln!(
            f,
            "{:<5} {:<14} {:>9} {:>6} {:>5} {:>5} {:>9} {:>9} {:>10}  built",
            "team", "ai", "commander", "alive", "lost", "kills", "damage", "metal", "energy"
        )?;
        for t in &self.teams {
            let built: Vec<String> = t.built.iter().map(|(k, v)| format!("{v} {k}")).collect();
            writeln!(
                f,
                "{:<5} {:<14} {:>9} {:>6} {:>5} {:>5} {:>9.0} {:>9.0} {:>10.0}  {}",
                t.team,
                t.ai,
                if t.commander_alive { "alive" } else { "dead" },
                t.alive_total(),
                t.lost,
                t.kills,
                t.damage_dealt,
                t.metal_produced,
                t.energy_produced,
                if built.is_empty() {
                    "-".to_string()
                } else {
                    built.join(", ")
                }
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINE: &str = r#"[t=00:00:09.1][f=0003600] BRAIIN_MATCH_RESULT {"frame":3600,"game_seconds":120,"reason":"victory","teams":[{"alive":{"commander":1,"mex":2},"alive_total":3,"ally_team":0,"built":{"mex":2},"commander_alive":true,"commander_spawned":true,"damage_dealt":3000.5,"damage_taken":0,"energy":900,"energy_produced":3000,"kills":1,"lost":0,"metal":100,"metal_produced":200.25,"metal_storage":1000,"energy_storage":1000,"start_x":300,"start_z":300,"team":0},{"alive":{},"alive_total":0,"ally_team":1,"built":{},"commander_alive":false,"commander_spawned":true,"damage_dealt":0,"damage_taken":3000.5,"energy":0,"energy_produced":10,"kills":0,"lost":1,"metal":0,"metal_produced":5,"metal_storage":1000,"energy_storage":1000,"start_x":1700,"start_z":1700,"team":1}],"winner_ally_team":0}"#;

    #[test]
    fn parses_the_result_line() {
        let log = format!("[f=0000000] hello\n{LINE}\n[f=0003601] bye\n");
        let r = parse_result(&log, &["KAIK".into(), "NullAI".into()])
            .unwrap()
            .unwrap();
        assert_eq!(r.outcome, Outcome::Victory);
        assert_eq!(r.winner, Some(0));
        assert_eq!(r.teams[0].ai, "KAIK");
        assert_eq!(r.teams[0].built_of("mex"), 2);
        assert_eq!(r.teams[0].alive_total(), 3);
        assert!(!r.teams[1].commander_alive);
        assert_eq!(r.game_seconds, 120.0);
    }

    #[test]
    fn progress_lines_parse_in_order() {
        let log = format!(
            "[f=0001800] {PROGRESS_TAG}{{\"frame\":1800,\"game_seconds\":60,\"teams\":[{{\"team\":0,\
             \"metal_produced\":120.5,\"metal_reclaimed\":20.25,\"energy_produced\":900,\"units_produced\":2,\"units_killed\":0,\
             \"units_died\":0,\"alive_total\":3,\"commander_alive\":true}}]}}\n\
             [f=0003600] {PROGRESS_TAG}{{\"game_seconds\":120,\"teams\":[]}}\n{LINE}\n"
        );
        let progress = parse_progress(&log).unwrap();
        assert_eq!(progress.len(), 2);
        assert_eq!(progress[0].teams[0].units_produced, 2);
        assert_eq!(progress[0].teams[0].metal_reclaimed, 20.25);
        assert_eq!(progress[1].game_seconds, 120.0);
        assert!(parse_progress(&format!("{PROGRESS_TAG}{{")).is_err());
        // the result line is not a progress line
        assert!(parse_progress(LINE).unwrap().is_empty());
    }

    #[test]
    fn the_map_line_parses() {
        let log = format!(
            "[f=0000001] {MAP_TAG}{{\"geovents\":5,\"max_height\":220,\"min_height\":-100.5,\"name\":\"M\",\
             \"size_x\":4096,\"size_z\":4096,\"tidal\":20,\"wind_max\":25,\"wind_min\":12}}\n"
        );
        let facts = parse_map_facts(&log).unwrap().unwrap();
        assert_eq!(facts.geovents, 5);
        assert_eq!(facts.min_height, -100.5);
        assert_eq!(parse_map_facts(LINE).unwrap(), None);
    }

    #[test]
    fn no_line_is_none_and_a_broken_line_an_error() {
        assert_eq!(parse_result("[f=0] nothing\n", &[]).unwrap(), None);
        assert!(parse_result("BRAIIN_MATCH_RESULT {\"reason\":", &[]).is_err());
    }
}

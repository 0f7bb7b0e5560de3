//! Start scripts (`script.txt`) for headless matches: one spectating host, one AI per team.

use std::fmt::Write as _;

/// One team of the start script.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptTeam {
    pub ai_short_name: String,
    pub ai_version: String,
    /// Start position in elmos (x, z); `None` for all teams: the map's own, in team order.
    pub start: Option<(f32, f32)>,
    /// AI options ([AIn] [Options] section), key = value.
    pub options: Vec<(String, String)>,
    /// The team's side (faction) as the game's side data names it.
    pub side: String,
}

/// Everything the start script says.
#[derive(Debug, Clone, PartialEq)]
pub struct StartScript {
    pub game_type: String,
    pub map_name: String,
    pub teams: Vec<ScriptTeam>,
    pub max_game_seconds: u32,
    /// The game speed the engine holds (1: real time); `None`: as fast as it can.
    pub speed: Option<f64>,
    pub seed: u64,
    /// More modoptions, key = value (the game's own rules settings).
    pub modoptions: Vec<(String, String)>,
    /// The ally team of each team, by team (numbered from 0 without gaps); empty: each team is its
    /// own ally team (free for all).
    pub ally_teams: Vec<usize>,
}

/// Ally teams as [`StartScript::ally_teams`] takes them: none (free for all), or one per team of
/// `teams`, numbered from 0 without gaps, at least two.
pub fn check_ally_teams(allies: &[usize], teams: usize) -> Result<(), String> {
    let count = allies.iter().max().map_or(0, |m| m + 1);
    let gapless = (0..count).all(|a| allies.contains(&a));
    if allies.is_empty() || (allies.len() == teams && gapless && count >= 2) {
        Ok(())
    } else {
        Err(format!(
            "ally teams {allies:?}: one per team ({teams} teams), numbered from 0 without gaps, at least two"
        ))
    }
}

const COLOURS: [&str; 4] = ["0.9 0.1 0.1", "0.1 0.3 0.9", "0.1 0.8 0.2", "0.9 0.8 0.1"];

impl StartScript {
    /// The ally team of team `i`.
    fn ally_team(&self, i: usize) -> usize {
        if self.ally_teams.is_empty() {
            i
        } else {
            self.ally_teams[i]
        }
    }

    /// The script text. Teams are allied as `ally_teams` says; the host only watches.
    pub fn render(&self) -> String {
        let mut s = String::new();
        let n = self.teams.len();
        let allies = (0..n).map(|i| self.ally_team(i) + 1).max().unwrap_or(0);
        // `let _ =`: writing to a String cannot fail
        let _ = writeln!(s, "[GAME]\n{{");
        let _ = writeln!(s, "\tGameType={};", self.game_type);
        let _ = writeln!(s, "\tMapName={};", self.map_name);
        let _ = writeln!(
            s,
            "\tIsHost=1;\n\tOnlyLocal=1;\n\tHostIP=127.0.0.1;\n\tHostPort=0;"
        );
        let _ = writeln!(
            s,
            "\tMyPlayerName=Host;\n\tNumPlayers=1;\n\tNumUsers={};",
            n + 1
        );
        let _ = writeln!(
            s,
            "\tNumTeams={n};\n\tNumAllyTeams={allies};\n\tNumRestrictions=0;"
        );
        // 3: start positions chosen before the game (StartPosX/Z below); 0: the map's, fixed
        let chosen = self.teams.iter().all(|t| t.start.is_some());
        let _ = writeln!(
            s,
            "\tStartPosType={};\n\tGameStartDelay=0;",
            if chosen { 3 } else { 0 }
        );
        let _ = writeln!(s, "\t[MODOPTIONS]\n\t{{");
        // without a speed, headless runs as fast as it can instead of in real time
        let speed = self.speed.unwrap_or(1000.0);
        let _ = writeln!(s, "\t\tMinSpeed={speed};\n\t\tMaxSpeed={speed};");
        let _ = writeln!(s, "\t\tmaxgameseconds={};", self.max_game_seconds);
        let _ = writeln!(s, "\t\tbraiin_seed={};", self.seed);
        for (k, v) in &self.modoptions {
            let _ = writeln!(s, "\t\t{k}={v};");
        }
        let _ = writeln!(s, "\t}}");
        let _ = writeln!(s, "\t[PLAYER0]\n\t{{\n\t\tName=Host;\n\t\tSpectator=1;\n\t\tTeam=0;\n\t\tIsFromDemo=0;\n\t}}");
        for (i, team) in self.teams.iter().enumerate() {
            let _ = writeln!(s, "\t[AI{i}]\n\t{{");
            let _ = writeln!(s, "\t\tName={}_{i};", team.ai_short_name);
            let _ = writeln!(
                s,
                "\t\tShortName={};\n\t\tVersion={};",
                team.ai_short_name, team.ai_version
            );
            let _ = writeln!(s, "\t\tTeam={i};\n\t\tHost=0;\n\t\tIsFromDemo=0;");
            let _ = writeln!(s, "\t\t[Options]\n\t\t{{");
            for (k, v) in &team.options {
                let _ = writeln!(s, "\t\t\t{k}={v};");
            }
            let _ = writeln!(s, "\t\t}}\n\t}}");
            let _ = writeln!(s, "\t[TEAM{i}]\n\t{{");
            let _ = writeln!(
                s,
                "\t\tTeamLeader=0;\n\t\tAllyTeam={};\n\t\tSide={};\n\t\tHandicap=0;",
                self.ally_team(i),
                team.side
            );
            let _ = writeln!(s, "\t\tRGBColor={};", COLOURS[i % COLOURS.len()]);
            if let (true, Some((x, z))) = (chosen, team.start) {
                let _ = writeln!(s, "\t\tStartPosX={x:.0};\n\t\tStartPosZ={z:.0};");
            }
            let _ = writeln!(s, "\t}}");
        }
        for i in 0..allies {
            let _ = writeln!(s, "\t[ALLYTEAM{i}]\n\t{{\n\t\tNumAllies=0;\n\t}}");
        }
        let _ = writeln!(s, "}}");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_names_every_team_and_ai() {
        let script = StartScript {
            game_type: "BraiinBA 1".into(),
            map_name: "BraiinMap_256".into(),
            teams: vec![
                ScriptTeam {
                    ai_short_name: "NullAI".into(),
                    ai_version: "0.1".into(),
                    start: Some((300.0, 300.0)),
                    options: vec![],
                    side: "Arm".into(),
                },
                ScriptTeam {
                    ai_short_name: "KAIK".into(),
                    ai_version: "0.13".into(),
                    start: Some((1700.0, 1700.0)),
                    options: vec![("difficulty".into(), "3".into())],
                    side: "CORE".into(),
                },
            ],
            max_game_seconds: 120,
            speed: None,
            seed: 7,
            modoptions: vec![("deathmode".into(), "com".into())],
            ally_teams: vec![],
        };
        let text = script.render();
        for needle in [
            "GameType=BraiinBA 1;",
            "MapName=BraiinMap_256;",
            "NumTeams=2;",
            "ShortName=KAIK;",
            "Version=0.13;",
            "StartPosX=1700;",
            "maxgameseconds=120;",
            "difficulty=3;",
            "[ALLYTEAM1]",
            "Side=Arm;",
            "Side=CORE;",
            "deathmode=com;",
        ] {
            assert!(text.contains(needle), "missing {needle} in\n{text}");
        }
        assert_eq!(text.matches('{').count(), text.matches('}').count());
        assert!(text.contains("NumAllyTeams=2;"), "{text}");
    }

    #[test]
    fn a_held_speed_is_both_the_least_and_the_most() {
        let script = |speed| {
            StartScript {
                game_type: "BraiinBA 1".into(),
                map_name: "BraiinMap_256".into(),
                teams: vec![],
                max_game_seconds: 60,
                speed,
                seed: 1,
                modoptions: vec![],
                ally_teams: vec![],
            }
            .render()
        };
        let held = script(Some(4.0));
        assert!(
            held.contains("MinSpeed=4;") && held.contains("MaxSpeed=4;"),
            "{held}"
        );
        let fast = script(None);
        assert!(
            fast.contains("MinSpeed=1000;") && fast.contains("MaxSpeed=1000;"),
            "{fast}"
        );
    }

    #[test]
    fn ally_teams_are_one_per_team_without_gaps() {
        assert!(check_ally_teams(&[], 3).is_ok());
        assert!(check_ally_teams(&[0, 0, 1], 3).is_ok());
        assert!(check_ally_teams(&[0, 0, 2], 3).is_err());
        assert!(check_ally_teams(&[0, 0], 3).is_err());
        assert!(check_ally_teams(&[0, 0, 0], 3).is_err());
    }

    #[test]
    fn allied_teams_share_an_ally_team() {
        let team = |name: &str| ScriptTeam {
            ai_short_name: name.into(),
            ai_version: "0.1".into(),
            start: None,
            options: vec![],
            side: "Arm".into(),
        };
        let script = StartScript {
            game_type: "BraiinBA 1".into(),
            map_name: "BraiinMap_256".into(),
            teams: vec![team("BrAIIn"), team("BrAIIn"), team("NullAI")],
            max_game_seconds: 120,
            speed: None,
            seed: 7,
            modoptions: vec![],
            ally_teams: vec![0, 0, 1],
        };
        let text = script.render();
        assert!(text.contains("NumTeams=3;"), "{text}");
        assert!(text.contains("NumAllyTeams=2;"), "{text}");
        assert_eq!(text.matches("AllyTeam=0;").count(), 2, "{text}");
        assert_eq!(text.matches("AllyTeam=1;").count(), 1, "{text}");
        assert!(
            text.contains("[ALLYTEAM1]") && !text.contains("[ALLYTEAM2]"),
            "{text}"
        );
    }
}

//! `braiin cost`: the matches behind the timing wrapper, the wrapper's report lines (and brAIIn's
//! own) read back from the infolog, and the tables; apart from installing, which needs none of it.

use std::fmt::Write as _;
use std::fs;
use std::path::PathBuf;

use anyhow::{bail, Context};
use serde::Serialize;

use super::{default_wrapper, install_timed, search_dirs, untimed_version, TimedAi};
use crate::game::{self, generated_map, SideOption};
use crate::runner::{play, AiSpec, MatchConfig};
use crate::summary::Outcome;
use braiin_ai::log_lines::FRAME_COST_TAG;
use braiin_sim::testgame::MapKind;

/// The timing wrapper's report format, the same file the wrapper writes it with.
#[path = "../../../../tools/timed-ai/src/report_format.rs"]
mod report;

/// One series of the wrapper's per-frame figures (braiin-timed-ai's `Report::figures`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Figures {
    pub median_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
    pub max_frame: i64,
    /// The slowest frame after the first (the AI's start-up), and which it was.
    pub later_max_us: f64,
    pub later_max_frame: i64,
    pub mean_us: f64,
    pub total_ms: f64,
    pub frames: u64,
}

impl Figures {
    fn parse(text: &str) -> Option<Figures> {
        Some(Figures {
            median_us: number_after(text, "median ")?,
            p99_us: number_after(text, "p99 ")?,
            max_us: number_after(text, "max ")?,
            max_frame: number_after(text, "(frame ")?,
            later_max_us: number_after(text, "later max ")?,
            later_max_frame: number_after(text.split_once("later max ")?.1, "(frame ")?,
            mean_us: number_after(text, "mean ")?,
            total_ms: number_after(text, "total ")?,
            frames: number_after(text, "over ")?,
        })
    }
}

/// The wrapper's report line of one AI (braiin-timed-ai's `report_line`): wall-clock and thread
/// CPU time spent in its handleEvent per frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CostLine {
    pub short_name: String,
    pub version: String,
    pub team: i32,
    pub wall: Figures,
    pub cpu: Figures,
}

/// The number right after `key` in `text` (up to the next space, comma or parenthesis).
fn number_after<T: std::str::FromStr>(text: &str, key: &str) -> Option<T> {
    let at = text.find(key)? + key.len();
    let end = text[at..]
        .find([' ', ',', ')', ';'])
        .map_or(text.len(), |e| at + e);
    text[at..end].parse().ok()
}

impl CostLine {
    /// Every timed AI's report in an infolog.
    pub fn all_in(infolog: &str) -> Vec<CostLine> {
        infolog.lines().filter_map(CostLine::parse).collect()
    }

    pub fn parse(line: &str) -> Option<CostLine> {
        let at = line.find(report::LINE_TAG)?;
        let line = &line[at + report::LINE_TAG.len()..];
        let (who, figures) = line.split_once(&format!(": {}", report::WALL_MARKER))?;
        let (wall, rest) = figures.split_once(&format!("; {}", report::CPU_MARKER))?;
        let (cpu, _) = rest.split_once(&format!("; {}", report::INIT_MARKER))?;
        let mut who = who.split(' ');
        let short_name = who.next()?.to_string();
        let version = who.next()?.to_string();
        let team = (who.next()? == "team").then(|| who.next()?.parse().ok())??;
        Some(CostLine {
            short_name,
            version,
            team,
            wall: Figures::parse(wall)?,
            cpu: Figures::parse(cpu)?,
        })
    }
}

/// brAIIn's own release line: `handle_event time per frame: median X us, p99 Y us, max Z us over N frames`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OwnCost {
    pub median_us: u64,
    pub p99_us: u64,
    pub max_us: u64,
    pub frames: u64,
}

impl OwnCost {
    pub fn find(infolog: &str) -> Option<OwnCost> {
        let line = infolog
            .lines()
            .find(|l| l.contains(&format!("{FRAME_COST_TAG}median")))?;
        Some(OwnCost {
            median_us: number_after(line, "median ")?,
            p99_us: number_after(line, "p99 ")?,
            max_us: number_after(line, "max ")?,
            frames: number_after(line, "over ")?,
        })
    }
}

/// Options of `braiin cost` (the command line's flags, in `braiin-cli`).
#[derive(Debug, Clone)]
pub struct CostOptions {
    /// The AIs to measure, each as team 0 against the opponent (repeatable).
    pub ais: Vec<AiSpec>,
    /// The opponent, team 1 (not timed).
    pub opponent: AiSpec,
    /// Game-time limit per match in minutes.
    pub minutes: f64,
    /// The first seed (start positions); matches use seed, seed + 1, ...
    pub seed: u64,
    /// Matches per AI.
    pub repeat: u32,
    /// Data dirs holding AIs to measure (e.g. where `braiin install` put BrAIIn); repeatable.
    pub data_dirs: Vec<PathBuf>,
    /// Where to install the timed AIs (kept); default: a temporary dir, removed at the end.
    pub timed_dir: Option<PathBuf>,
    /// The timing wrapper (default: $BRAIIN_TIMED_AI_LIB, else libbraiin_timed_ai.so next to this program).
    pub wrapper: Option<PathBuf>,
    /// Print one JSON object per match instead of the tables.
    pub json: bool,
    /// The game, as for `braiin match --game` (`test` by default, `ba`, a name or an .sdz path).
    pub game: Option<String>,
    /// A team's side, as for `braiin match --side` (team 0 is the measured AI, 1 the opponent).
    pub sides: Vec<SideOption>,
    /// The kind of generated map, as for `braiin match --map-kind`.
    pub map_kind: Option<MapKind>,
    /// Side length of the generated map in squares, as for `braiin match --map-size`.
    pub map_size: Option<u32>,
}

/// One measured match.
#[derive(Debug, Clone, Serialize)]
pub struct CostMatch {
    pub ai: String,
    pub game: String,
    pub map: String,
    pub seed: u64,
    pub outcome: Outcome,
    pub game_seconds: f64,
    pub wall_seconds: f64,
    pub timed: CostLine,
    /// brAIIn's own figures, when the AI was brAIIn.
    pub own: Option<OwnCost>,
}

/// Plays one match of `timed` against `opponent` (`base` gives the rest: game, map, time limit,
/// seed, sides, data dirs) and reads the wrapper's report for team 0.
pub fn measure(
    timed: &TimedAi,
    opponent: &AiSpec,
    base: &MatchConfig,
) -> anyhow::Result<CostMatch> {
    let mut config = base.clone();
    config.ais = vec![timed.spec(), opponent.clone()];
    let seed = config.seed;
    let summary = play(&config)?;
    let timed_line = CostLine::all_in(&summary.infolog)
        .into_iter()
        .find(|l| l.team == 0)
        .context("the match's infolog has no timed-ai report for team 0")?;
    Ok(CostMatch {
        ai: format!("{} {}", timed.short_name, timed.wrapped_version),
        game: summary.game.clone(),
        map: summary.map.clone(),
        seed,
        outcome: summary.outcome,
        game_seconds: summary.game_seconds,
        wall_seconds: summary.wall_seconds,
        timed: timed_line,
        own: OwnCost::find(&summary.infolog),
    })
}

fn range(values: impl Iterator<Item = f64>, digits: usize) -> String {
    let v: Vec<f64> = values.collect();
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = (format!("{lo:.digits$}"), format!("{hi:.digits$}"));
    if lo == hi {
        lo
    } else {
        format!("{lo}–{hi}")
    }
}

/// The range of a per-match slowest frame in ms and which frames they were:
/// `38.6–53.6 (frame 0)`, `3.2–4.1 (frames 5417, 10817)`, `1.2–1.9 (6 different frames)`.
fn with_frames(figures: &[Figures], pick: impl Fn(&Figures) -> (f64, i64)) -> String {
    let mut frames: Vec<i64> = Vec::new();
    for f in figures {
        let frame = pick(f).1;
        if !frames.contains(&frame) {
            frames.push(frame);
        }
    }
    let which = match frames.as_slice() {
        [one] => format!("frame {one}"),
        few if few.len() <= 3 => format!(
            "frames {}",
            few.iter()
                .map(|f| f.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        many => format!("{} different frames", many.len()),
    };
    format!(
        "{} ({which})",
        range(figures.iter().map(|f| pick(f).0 / 1000.0), 1)
    )
}

/// Which of the wrapper's series a table shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    Wall,
    ThreadCpu,
}

/// The per-AI table (Markdown) of one clock: ranges over the matches of each AI; the wall-clock
/// table also has brAIIn's own figures (which it measures with the wall clock).
pub fn summary_table(matches: &[CostMatch], clock: Clock) -> String {
    let mut out = String::from(
        "| AI (team 0) | matches | median µs | p99 µs | max ms (frame) | max after frame 0, ms (frame) | mean µs | total ms |",
    );
    out.push_str(match clock {
        Clock::Wall => " own log: median / p99 / max µs |\n|---|---|---|---|---|---|---|---|---|\n",
        Clock::ThreadCpu => "\n|---|---|---|---|---|---|---|---|\n",
    });
    let mut names: Vec<&str> = Vec::new();
    for m in matches {
        if !names.contains(&m.ai.as_str()) {
            names.push(&m.ai);
        }
    }
    for name in names {
        let of: Vec<&CostMatch> = matches.iter().filter(|m| m.ai == name).collect();
        let figures: Vec<Figures> = of
            .iter()
            .map(|m| match clock {
                Clock::Wall => m.timed.wall,
                Clock::ThreadCpu => m.timed.cpu,
            })
            .collect();
        let _ = write!(
            out,
            "| {name} | {} | {} | {} | {} | {} | {} | {} |",
            of.len(),
            range(figures.iter().map(|f| f.median_us), 1),
            range(figures.iter().map(|f| f.p99_us), 1),
            with_frames(&figures, |f| (f.max_us, f.max_frame)),
            with_frames(&figures, |f| (f.later_max_us, f.later_max_frame)),
            range(figures.iter().map(|f| f.mean_us), 1),
            range(figures.iter().map(|f| f.total_ms), 0),
        );
        if clock == Clock::Wall {
            let own: Vec<String> = of
                .iter()
                .filter_map(|m| m.own)
                .map(|o| format!("{} / {} / {}", o.median_us, o.p99_us, o.max_us))
                .collect();
            let own = if own.is_empty() {
                "–".to_string()
            } else {
                own.join("; ")
            };
            let _ = write!(out, " {own} |");
        }
        out.push('\n');
    }
    out
}

fn figures_text(f: &Figures) -> String {
    format!(
        "median {:.1} us, p99 {:.1} us, max {:.1} us (frame {}), later max {:.1} us (frame {}), mean {:.1} us, \
         total {:.1} ms",
        f.median_us, f.p99_us, f.max_us, f.max_frame, f.later_max_us, f.later_max_frame, f.mean_us, f.total_ms
    )
}

/// `braiin cost`.
pub fn run_cost(args: &CostOptions) -> anyhow::Result<()> {
    let wrapper = match &args.wrapper {
        Some(w) => w.clone(),
        None => default_wrapper()?,
    };
    let (timed_dir, temporary) = match &args.timed_dir {
        Some(d) => (d.clone(), false),
        None => (
            std::env::temp_dir().join(format!("braiin-timed-{}", std::process::id())),
            true,
        ),
    };
    let dirs = search_dirs(&args.data_dirs);
    let game = match &args.game {
        Some(name) => game::resolve_game(name).map_err(anyhow::Error::msg)?,
        None => game::GameChoice::Test,
    };
    let mut base = MatchConfig::new(&[], args.minutes, args.seed);
    base.map = generated_map(&game, args.map_kind, args.map_size, 0);
    base.sides = game::sides_for(&args.sides, 2);
    base.game = game;
    let result = (|| {
        // the match runner would pick a timed install of the opponent as its highest version
        let opponent = match &args.opponent.version {
            Some(_) => args.opponent.clone(),
            None => AiSpec {
                version: Some(untimed_version(&args.opponent.short_name, &dirs)?),
                ..args.opponent.clone()
            },
        };
        let timed: Vec<TimedAi> = args
            .ais
            .iter()
            .map(|ai| install_timed(ai, &dirs, &wrapper, &timed_dir))
            .collect::<anyhow::Result<_>>()?;
        base.data_dirs = vec![timed_dir.clone()];
        base.data_dirs.extend(args.data_dirs.iter().cloned());
        let mut matches = Vec::new();
        let mut failures = Vec::new();
        for ai in &timed {
            for seed in args.seed..args.seed + u64::from(args.repeat.max(1)) {
                let config = MatchConfig {
                    seed,
                    ..base.clone()
                };
                match measure(ai, &opponent, &config) {
                    Ok(m) => {
                        if args.json {
                            println!("{}", serde_json::to_string(&m)?);
                        } else {
                            println!(
                                "{} seed {seed}: {:?} at {:.0} game s ({:.0} wall s), {} frames; wall: {}; \
                                 thread CPU: {}{}",
                                m.ai,
                                m.outcome,
                                m.game_seconds,
                                m.wall_seconds,
                                m.timed.wall.frames,
                                figures_text(&m.timed.wall),
                                figures_text(&m.timed.cpu),
                                m.own.map_or(String::new(), |o| format!(
                                    "; own log: median {} us, p99 {} us, max {} us over {} frames",
                                    o.median_us, o.p99_us, o.max_us, o.frames
                                )),
                            );
                        }
                        matches.push(m);
                    }
                    Err(e) => {
                        eprintln!("{}:{} seed {seed}: {e:#}", ai.short_name, ai.version());
                        failures.push(format!("{}:{} seed {seed}", ai.short_name, ai.version()));
                    }
                }
            }
        }
        if !args.json && !matches.is_empty() {
            let last = args.seed + u64::from(args.repeat.max(1)) - 1;
            for (clock, title) in [
                (Clock::Wall, "wall-clock"),
                (Clock::ThreadCpu, "thread CPU"),
            ] {
                println!(
                    "\nTime in handleEvent per game frame ({title}), {} game minutes against {} in {}, seeds \
                     {}-{last} (ranges over the matches):\n",
                    args.minutes,
                    opponent.short_name,
                    base.game.game_type(),
                    args.seed,
                );
                print!("{}", summary_table(&matches, clock));
            }
        }
        if !failures.is_empty() {
            bail!(
                "{} match(es) failed: {}",
                failures.len(),
                failures.join(", ")
            );
        }
        Ok(())
    })();
    if temporary {
        let _ = fs::remove_dir_all(&timed_dir);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_lines_parse() {
        let line = "[f=0018001] Skirmish AI <Kloots Skirmish AI (KAIK)-0.13-timed>: timed-ai KAIK 0.13-timed team 0: \
                    handleEvent time per frame: median 1.50 us, p99 49.10 us, max 15321.00 us (frame 0), later max \
                    812.00 us (frame 5417), mean 4.20 us, total 75.600 ms over 18000 frames; thread CPU time per \
                    frame: median 1.90 us, p99 50.00 us, max 15000.00 us (frame 0), later max 700.00 us (frame 900), \
                    mean 4.50 us, total 81.000 ms over 18000 frames; init call 2.0 us, release event 3.1 us";
        let parsed = CostLine::parse(line).unwrap();
        assert_eq!(
            parsed,
            CostLine {
                short_name: "KAIK".into(),
                version: "0.13-timed".into(),
                team: 0,
                wall: Figures {
                    median_us: 1.5,
                    p99_us: 49.1,
                    max_us: 15321.0,
                    max_frame: 0,
                    later_max_us: 812.0,
                    later_max_frame: 5417,
                    mean_us: 4.2,
                    total_ms: 75.6,
                    frames: 18000,
                },
                cpu: Figures {
                    median_us: 1.9,
                    p99_us: 50.0,
                    max_us: 15000.0,
                    max_frame: 0,
                    later_max_us: 700.0,
                    later_max_frame: 900,
                    mean_us: 4.5,
                    total_ms: 81.0,
                    frames: 18000,
                },
            }
        );
        assert!(CostLine::parse(
            "timed-ai KAIK 0.13 team x: handleEvent time per frame: median 1 us"
        )
        .is_none());
        let own = "[f=0018000] Skirmish AI <brAIIn-0.1.0>: [info] handle_event time per frame: median 0 us, p99 12 us, max 40000 us over 17999 frames";
        assert_eq!(
            OwnCost::find(own),
            Some(OwnCost {
                median_us: 0,
                p99_us: 12,
                max_us: 40000,
                frames: 17999
            })
        );
    }

    #[test]
    fn tables_give_ranges_over_matches_and_the_slowest_frames() {
        let figures = |median_us: f64, max_frame: i64| Figures {
            median_us,
            p99_us: 40.0,
            max_us: 50_000.0,
            max_frame,
            later_max_us: 2_000.0,
            later_max_frame: 660,
            mean_us: 6.0,
            total_ms: 100.0,
            frames: 18_000,
        };
        let game = |median_us: f64, own: Option<OwnCost>| CostMatch {
            ai: "KAIK 0.13".into(),
            game: "BraiinBA 1".into(),
            map: "BraiinMap_256".into(),
            seed: 1,
            outcome: Outcome::Victory,
            game_seconds: 500.0,
            wall_seconds: 6.0,
            timed: CostLine {
                short_name: "KAIK".into(),
                version: "0.13-timed".into(),
                team: 0,
                wall: figures(median_us, 0),
                cpu: figures(median_us + 0.3, 5),
            },
            own,
        };
        let own = OwnCost {
            median_us: 0,
            p99_us: 30,
            max_us: 5_000,
            frames: 18_000,
        };
        let matches = [game(0.6, None), game(0.84, Some(own))];
        let wall = summary_table(&matches, Clock::Wall);
        assert!(
            wall.contains("| KAIK 0.13 | 2 | 0.6–0.8 | 40.0 | 50.0 (frame 0) | 2.0 (frame 660) | 6.0 | 100 | 0 / 30 / 5000 |"),
            "{wall}"
        );
        let cpu = summary_table(&matches, Clock::ThreadCpu);
        assert!(
            cpu.contains("| KAIK 0.13 | 2 | 0.9–1.1 | 40.0 | 50.0 (frame 5) | 2.0 (frame 660) | 6.0 | 100 |\n"),
            "{cpu}"
        );
    }
}

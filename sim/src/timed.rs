//! Measuring any Skirmish AI's time per game frame in the real engine, the same way for all:
//! `braiin install-timed` installs an AI behind the timing wrapper (crate braiin-timed-ai) as
//! `<ShortName>:<version>-timed`, and `braiin cost` plays each AI against NullAI behind it and
//! tabulates the figures the wrapper writes to the infolog at release.
//!
//! The timed AI's directory mirrors the original's (symlinks to its files from every data dir
//! that has some, the first one found winning), with the wrapper as `libSkirmishAI.so`, the
//! original library as `wrapped-libSkirmishAI.so` and `AIInfo.lua` carrying the new version.
//! The short name stays the original's, so the AI finds its own files through the engine's
//! data-dir callbacks (`AI/Skirmish/<ShortName>/<version>/...`), and the match runner writes AAI's
//! game config for it as for AAI itself.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use serde::Serialize;

use crate::engine::{
    game, generated_map, play, AiSpec, MapKind, MatchConfig, Outcome, SideOption, SYSTEM_DATA_DIRS,
};

/// Appended to the wrapped AI's version.
pub const TIMED_SUFFIX: &str = "-timed";
/// The wrapper library cargo builds for braiin-timed-ai.
pub const WRAPPER_FILE: &str = "libbraiin_timed_ai.so";
/// Environment variable naming the wrapper library to install.
pub const WRAPPER_ENV: &str = "BRAIIN_TIMED_AI_LIB";
/// Where the wrapper looks for the wrapped library (braiin-timed-ai's `WRAPPED_LIB`).
pub const WRAPPED_LIB: &str = "wrapped-libSkirmishAI.so";
const LIB: &str = "libSkirmishAI.so";
const INFO: &str = "AIInfo.lua";

/// An installed timed AI.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedAi {
    pub short_name: String,
    /// The wrapped AI's version.
    pub wrapped_version: String,
    /// The directory `AI/Skirmish/<short name>/<version>-timed/`.
    pub dir: PathBuf,
}

impl TimedAi {
    pub fn version(&self) -> String {
        format!("{}{TIMED_SUFFIX}", self.wrapped_version)
    }

    /// The AI to name in a match: `ShortName:<version>-timed`.
    pub fn spec(&self) -> AiSpec {
        AiSpec {
            short_name: self.short_name.clone(),
            version: Some(self.version()),
            options: Vec::new(),
        }
    }
}

/// Data dirs searched for the AI to wrap: the given ones, ~/.spring, the engine's own.
pub fn search_dirs(data_dirs: &[PathBuf]) -> Vec<PathBuf> {
    let mut dirs = data_dirs.to_vec();
    if let Some(home) = std::env::var_os("HOME") {
        dirs.push(PathBuf::from(home).join(".spring"));
    }
    dirs.extend(SYSTEM_DATA_DIRS.iter().map(PathBuf::from));
    dirs
}

/// The wrapper library when none is named: $BRAIIN_TIMED_AI_LIB, else the one cargo built next to
/// the running program (target/<profile>/, also from target/<profile>/deps/).
pub fn default_wrapper() -> anyhow::Result<PathBuf> {
    if let Some(lib) = std::env::var_os(WRAPPER_ENV) {
        return Ok(PathBuf::from(lib));
    }
    let exe = std::env::current_exe().context("cannot tell where this program is")?;
    let dir = exe.parent().context("the program has no directory")?;
    let candidates = [
        dir.join(WRAPPER_FILE),
        dir.parent()
            .map(|p| p.join(WRAPPER_FILE))
            .unwrap_or_default(),
    ];
    candidates.iter().find(|p| p.is_file()).cloned().with_context(|| {
        format!(
            "no timing wrapper found (looked for {}); build it with `cargo build --release -p braiin-timed-ai` \
             or name it with --wrapper or ${WRAPPER_ENV}",
            candidates.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
        )
    })
}

/// `AIInfo.lua` with the value of its `version` entry replaced.
pub fn with_version(info: &str, version: &str) -> anyhow::Result<String> {
    let key = ["'version'", "\"version\""]
        .iter()
        .filter_map(|k| info.find(k).map(|at| at + k.len()))
        .min()
        .context("AIInfo.lua has no 'version' entry")?;
    let rest = &info[key..];
    let value = rest
        .find("value")
        .context("AIInfo.lua: the 'version' entry has no value")?;
    let after_value = &rest[value + "value".len()..];
    let eq = after_value
        .find('=')
        .filter(|&at| after_value[..at].trim().is_empty())
        .context("AIInfo.lua: no '=' after the version's value")?;
    let quoted = after_value[eq + 1..].trim_start();
    let quote = quoted
        .chars()
        .next()
        .filter(|c| *c == '\'' || *c == '"')
        .context("AIInfo.lua: the version is not a quoted string")?;
    let start = info.len() - quoted.len() + 1;
    let len = quoted[1..]
        .find(quote)
        .context("AIInfo.lua: the version's string does not end")?;
    Ok(format!(
        "{}{version}{}",
        &info[..start],
        &info[start + len..]
    ))
}

/// Versions of `short_name` installed in `dirs` (timed ones left out), sorted.
fn installed_versions(short_name: &str, dirs: &[PathBuf]) -> Vec<String> {
    let mut versions: Vec<String> = dirs
        .iter()
        .filter_map(|d| fs::read_dir(d.join("AI/Skirmish").join(short_name)).ok())
        .flat_map(|entries| entries.flatten())
        .filter(|e| e.path().join(INFO).is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|v| !v.ends_with(TIMED_SUFFIX))
        .collect();
    versions.sort();
    versions.dedup();
    versions
}

/// The one installed version of `short_name` that is not timed.
pub fn untimed_version(short_name: &str, dirs: &[PathBuf]) -> anyhow::Result<String> {
    match installed_versions(short_name, dirs).as_slice() {
        [only] => Ok(only.clone()),
        [] => bail!("Skirmish AI {short_name} is not installed"),
        several => {
            bail!("Skirmish AI {short_name} has several versions ({several:?}): name one as {short_name}:VERSION")
        }
    }
}

/// Installs `ai` (short name, optional version) from `dirs` behind `wrapper` into the data dir
/// `into`. An existing timed install of the same AI there is replaced.
pub fn install_timed(
    ai: &AiSpec,
    dirs: &[PathBuf],
    wrapper: &Path,
    into: &Path,
) -> anyhow::Result<TimedAi> {
    let versions = installed_versions(&ai.short_name, dirs);
    let searched = || {
        dirs.iter()
            .map(|d| d.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let version = match &ai.version {
        Some(v) if versions.contains(v) => v.clone(),
        Some(v) => bail!(
            "Skirmish AI {} {v} is not installed in {} (found versions: {versions:?})",
            ai.short_name,
            searched()
        ),
        None => match versions.as_slice() {
            [only] => only.clone(),
            [] => bail!(
                "Skirmish AI {} is not installed in {} (an AI lives in <data dir>/AI/Skirmish/<name>/<version>/)",
                ai.short_name,
                searched()
            ),
            several => bail!(
                "Skirmish AI {} has several versions ({several:?}): name one as {}:VERSION",
                ai.short_name,
                ai.short_name
            ),
        },
    };
    let sources: Vec<PathBuf> = dirs
        .iter()
        .map(|d| d.join("AI/Skirmish").join(&ai.short_name).join(&version))
        .filter(|d| d.is_dir())
        .collect();
    let library = sources
        .iter()
        .map(|d| d.join(LIB))
        .find(|p| p.is_file())
        .with_context(|| format!("{} {version} has no {LIB}", ai.short_name))?;
    let info_path = sources
        .iter()
        .map(|d| d.join(INFO))
        .find(|p| p.is_file())
        .context("an AIInfo.lua")?;
    let info = fs::read_to_string(&info_path)
        .with_context(|| format!("cannot read {}", info_path.display()))?;
    let timed = TimedAi {
        short_name: ai.short_name.clone(),
        wrapped_version: version.clone(),
        dir: into
            .join("AI/Skirmish")
            .join(&ai.short_name)
            .join(format!("{version}{TIMED_SUFFIX}")),
    };
    let info = with_version(&info, &timed.version())?;
    let wrapper_bytes = fs::read(wrapper)
        .with_context(|| format!("cannot read the timing wrapper {}", wrapper.display()))?;
    if !wrapper_bytes.starts_with(b"\x7fELF") {
        bail!(
            "{} is not a shared library (no ELF header)",
            wrapper.display()
        );
    }

    let dir = &timed.dir;
    if dir.exists() {
        // only ever remove a directory this function made (remove_dir_all leaves symlink targets alone)
        if dir.join(WRAPPED_LIB).symlink_metadata().is_err() {
            bail!(
                "{} exists and is not a timed AI; not replacing it",
                dir.display()
            );
        }
        fs::remove_dir_all(dir).with_context(|| format!("cannot remove {}", dir.display()))?;
    }
    fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let in_dir = |name: &str| dir.join(name);
    // a copy, not a link: the dynamic loader would share one loaded file between two timed AIs
    fs::write(in_dir(LIB), &wrapper_bytes).context("cannot write the wrapper")?;
    fs::write(in_dir(INFO), info).context("cannot write AIInfo.lua")?;
    link(&fs::canonicalize(&library)?, &in_dir(WRAPPED_LIB))?;
    for source in &sources {
        let entries =
            fs::read_dir(source).with_context(|| format!("cannot list {}", source.display()))?;
        for entry in entries.flatten() {
            let name = entry.file_name();
            let target = in_dir(&name.to_string_lossy());
            if name == LIB || name == INFO || target.symlink_metadata().is_ok() {
                continue;
            }
            link(&fs::canonicalize(entry.path())?, &target)?;
        }
    }
    Ok(timed)
}

fn link(original: &Path, link: &Path) -> anyhow::Result<()> {
    std::os::unix::fs::symlink(original, link)
        .with_context(|| format!("cannot link {} to {}", link.display(), original.display()))
}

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
        let at = line.find("timed-ai ")?;
        let line = &line[at + "timed-ai ".len()..];
        let (who, figures) = line.split_once(": handleEvent time per frame:")?;
        let (wall, rest) = figures.split_once("; thread CPU time per frame:")?;
        let (cpu, _) = rest.split_once("; init call")?;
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
            .find(|l| l.contains("handle_event time per frame: median"))?;
        Some(OwnCost {
            median_us: number_after(line, "median ")?,
            p99_us: number_after(line, "p99 ")?,
            max_us: number_after(line, "max ")?,
            frames: number_after(line, "over ")?,
        })
    }
}

/// Arguments of `braiin install-timed`.
#[derive(clap::Args, Debug)]
pub struct InstallTimedArgs {
    /// The AI to wrap, `ShortName` or `ShortName:version` (e.g. KAIK, AAI:0.9, BrAIIn); repeatable.
    #[arg(long = "ai", required = true)]
    pub ais: Vec<AiSpec>,
    /// The data dir to install into (pass it to `braiin match --data-dir`).
    #[arg(long)]
    pub into: PathBuf,
    /// More data dirs to find the AIs in (searched before ~/.spring and the engine's dirs).
    #[arg(long = "data-dir")]
    pub data_dirs: Vec<PathBuf>,
    /// The timing wrapper (default: $BRAIIN_TIMED_AI_LIB, else libbraiin_timed_ai.so next to this program).
    #[arg(long)]
    pub wrapper: Option<PathBuf>,
}

/// `braiin install-timed`.
pub fn run_install(args: &InstallTimedArgs) -> anyhow::Result<()> {
    let wrapper = match &args.wrapper {
        Some(w) => w.clone(),
        None => default_wrapper()?,
    };
    let dirs = search_dirs(&args.data_dirs);
    for ai in &args.ais {
        let timed = install_timed(ai, &dirs, &wrapper, &args.into)?;
        println!(
            "installed {}:{} into {} (play it with --ai {}:{} --data-dir {})",
            timed.short_name,
            timed.version(),
            timed.dir.display(),
            timed.short_name,
            timed.version(),
            args.into.display()
        );
    }
    Ok(())
}

/// Arguments of `braiin cost`.
#[derive(clap::Args, Debug)]
pub struct CostArgs {
    /// The AIs to measure, each as team 0 against the opponent (repeatable).
    #[arg(long = "ai", default_values = ["NullAI", "KAIK", "AAI", "BrAIIn"])]
    pub ais: Vec<AiSpec>,
    /// The opponent, team 1 (not timed).
    #[arg(long, default_value = "NullAI")]
    pub opponent: AiSpec,
    /// Game-time limit per match in minutes.
    #[arg(long, default_value_t = 10.0)]
    pub minutes: f64,
    /// The first seed (start positions); matches use seed, seed + 1, ...
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Matches per AI.
    #[arg(long, default_value_t = 3)]
    pub repeat: u32,
    /// Data dirs holding AIs to measure (e.g. where `braiin install` put BrAIIn); repeatable.
    #[arg(long = "data-dir")]
    pub data_dirs: Vec<PathBuf>,
    /// Where to install the timed AIs (kept); default: a temporary dir, removed at the end.
    #[arg(long)]
    pub timed_dir: Option<PathBuf>,
    /// The timing wrapper (default: $BRAIIN_TIMED_AI_LIB, else libbraiin_timed_ai.so next to this program).
    #[arg(long)]
    pub wrapper: Option<PathBuf>,
    /// Print one JSON object per match instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// The game, as for `braiin match --game` (`test` by default, `ba`, a name or an .sdz path).
    #[arg(long)]
    pub game: Option<String>,
    /// A team's side, as for `braiin match --side` (team 0 is the measured AI, 1 the opponent).
    #[arg(long = "side")]
    pub sides: Vec<SideOption>,
    /// The kind of generated map, as for `braiin match --map-kind`.
    #[arg(long)]
    pub map_kind: Option<MapKind>,
    /// Side length of the generated map in squares, as for `braiin match --map-size`.
    #[arg(long)]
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
pub fn run_cost(args: &CostArgs) -> anyhow::Result<()> {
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

    const KAIK_STYLE: &str = "local infos = {\n\t{\n\t\tkey    = 'shortName',\n\t\tvalue  = 'KAIK',\n\t},\n\t{\n\t\tkey    = 'version',\n\t\tvalue  = '0.13', -- AI version - !This comment is used for parsing!\n\t},\n\t{\n\t\tkey    = 'interfaceVersion',\n\t\tvalue  = '0.1',\n\t},\n}\nreturn infos\n";

    #[test]
    fn the_version_entry_and_only_it_changes() {
        let out = with_version(KAIK_STYLE, "0.13-timed").unwrap();
        assert_eq!(out, KAIK_STYLE.replace("'0.13'", "'0.13-timed'"));
        let ours = braiin::AI_INFO_LUA;
        let out = with_version(ours, "0.1.0-timed").unwrap();
        assert_eq!(out, ours.replace("'@VERSION@'", "'0.1.0-timed'"));
        let double = "{ key = \"version\", value = \"dev\" }";
        assert_eq!(
            with_version(double, "dev-timed").unwrap(),
            "{ key = \"version\", value = \"dev-timed\" }"
        );
    }

    #[test]
    fn an_info_without_a_version_is_refused() {
        assert!(with_version("{ key = 'interfaceVersion', value = '0.1' }", "x").is_err());
        assert!(with_version("{ key = 'version', value = x }", "x").is_err());
        assert!(with_version("{ key = 'version', value = 'open", "x").is_err());
    }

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

    #[test]
    fn a_missing_ai_or_version_is_a_clear_error() {
        let empty = std::env::temp_dir().join("braiin-timed-no-such-dir");
        let wrapper = Path::new("/nonexistent");
        let err = install_timed(
            &AiSpec::new("NoSuchAI"),
            std::slice::from_ref(&empty),
            wrapper,
            &empty,
        )
        .unwrap_err();
        assert!(
            err.to_string().contains("NoSuchAI is not installed"),
            "{err}"
        );
    }
}

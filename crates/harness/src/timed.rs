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

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

use crate::runner::{AiSpec, SYSTEM_DATA_DIRS, TIMED_SUFFIX};

mod cost;

pub use cost::{
    measure, run_cost, summary_table, Clock, CostLine, CostMatch, CostOptions, Figures, OwnCost,
};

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
    crate::install::built_beside_program(
        WRAPPER_FILE,
        WRAPPER_ENV,
        "timing wrapper",
        "braiin-timed-ai",
        "--wrapper",
    )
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

/// Options of `braiin install-timed` (the command line's flags, in `braiin-cli`).
#[derive(Debug, Clone)]
pub struct InstallTimedOptions {
    /// The AI to wrap, `ShortName` or `ShortName:version` (e.g. KAIK, AAI:0.9, BrAIIn); repeatable.
    pub ais: Vec<AiSpec>,
    /// The data dir to install into (pass it to `braiin match --data-dir`).
    pub into: PathBuf,
    /// More data dirs to find the AIs in (searched before ~/.spring and the engine's dirs).
    pub data_dirs: Vec<PathBuf>,
    /// The timing wrapper (default: $BRAIIN_TIMED_AI_LIB, else libbraiin_timed_ai.so next to this program).
    pub wrapper: Option<PathBuf>,
}

/// `braiin install-timed`.
pub fn run_install(args: &InstallTimedOptions) -> anyhow::Result<()> {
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

#[cfg(test)]
mod tests {
    use super::*;

    const KAIK_STYLE: &str = "local infos = {\n\t{\n\t\tkey    = 'shortName',\n\t\tvalue  = 'KAIK',\n\t},\n\t{\n\t\tkey    = 'version',\n\t\tvalue  = '0.13', -- AI version - !This comment is used for parsing!\n\t},\n\t{\n\t\tkey    = 'interfaceVersion',\n\t\tvalue  = '0.1',\n\t},\n}\nreturn infos\n";

    #[test]
    fn the_version_entry_and_only_it_changes() {
        let out = with_version(KAIK_STYLE, "0.13-timed").unwrap();
        assert_eq!(out, KAIK_STYLE.replace("'0.13'", "'0.13-timed'"));
        let ours = braiin_ai::AI_INFO_LUA;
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

//! `braiin install`: put the built AI library into a Spring data dir, where the engine finds it as
//! the Skirmish AI `BrAIIn`:
//!
//! ```text
//! <data dir>/AI/Skirmish/BrAIIn/<version>/libSkirmishAI.so
//!                                         AIInfo.lua      (version from Cargo.toml)
//!                                         AIOptions.lua
//!                                         pretrained/<game>/builders.bin, builders_visits.bin,
//!                                                           attack.json
//! ```
//!
//! The pretrained tables are the ones `braiin train-world` learnt for each game (checked in under
//! `crates/harness/pretrained/`, built into this program); a game that has no learnt tables of its
//! own yet starts from them.

use anyhow::{bail, Context};
use braiin_ai::ai::store::PRETRAINED_DIR;
use std::path::{Path, PathBuf};

/// One shipped table file, from `crates/harness/pretrained/<game>/<file>`.
macro_rules! shipped {
    ($game:literal, $file:literal) => {
        (
            $game,
            $file,
            include_bytes!(concat!("../pretrained/", $game, "/", $file)),
        )
    };
}

/// The library file cargo builds for the `braiin` package.
pub const LIB_FILE: &str = "libbraiin.so";
/// Environment variable naming the library to install instead of the default one.
pub const LIB_ENV: &str = "BRAIIN_AI_LIB";

/// Options of `braiin install` (the command line's flags, in `braiin-cli`).
#[derive(Debug, Clone)]
pub struct InstallOptions {
    /// The Spring data dir to install into (default: ~/.spring).
    pub data_dir: Option<PathBuf>,
    /// The built AI library (default: $BRAIIN_AI_LIB, else libbraiin.so next to this program).
    pub lib: Option<PathBuf>,
}

/// The tables brAIIn ships with: game directory (as the AI names it), file, contents.
pub const SHIPPED_TABLES: &[(&str, &str, &[u8])] = &[
    shipped!("BraiinBA_1", "builders.bin"),
    shipped!("BraiinBA_1", "builders_visits.bin"),
    shipped!("BraiinBA_1", "builders_spread.bin"),
    shipped!("BraiinBA_1", "attack.json"),
];

/// Where the AI of this version goes in `data_dir`.
pub fn ai_dir(data_dir: &Path) -> PathBuf {
    data_dir
        .join("AI")
        .join("Skirmish")
        .join(braiin_ai::SHORT_NAME)
        .join(braiin_ai::VERSION)
}

/// The user's default Spring data dir, ~/.spring.
pub fn default_data_dir() -> anyhow::Result<PathBuf> {
    let home =
        std::env::var_os("HOME").context("HOME is not set; give the data dir with --data-dir")?;
    Ok(PathBuf::from(home).join(".spring"))
}

/// The library to install when none is named: $BRAIIN_AI_LIB, else the one cargo built next to
/// the running program (target/<profile>/, also from a test binary in target/<profile>/deps/).
pub fn default_lib() -> anyhow::Result<PathBuf> {
    built_beside_program(LIB_FILE, LIB_ENV, "built AI library", "braiin", "--lib")
}

/// `$env` if set, else `file` as cargo built it next to the running program (target/<profile>/,
/// also from a binary in target/<profile>/deps/). The error names `what` is missing, the cargo
/// `package` that builds it and the command line's `flag` that names it.
pub(crate) fn built_beside_program(
    file: &str,
    env: &str,
    what: &str,
    package: &str,
    flag: &str,
) -> anyhow::Result<PathBuf> {
    if let Some(lib) = std::env::var_os(env) {
        return Ok(PathBuf::from(lib));
    }
    let exe = std::env::current_exe().context("cannot tell where this program is")?;
    let dir = exe.parent().context("the program has no directory")?;
    let candidates = [
        dir.join(file),
        dir.parent().map(|p| p.join(file)).unwrap_or_default(),
    ];
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .with_context(|| {
            format!(
            "no {what} found (looked for {}); build it with `cargo build --release -p {package}` \
             or name it with {flag} or ${env}",
            candidates.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
        )
        })
}

/// For tests of the workspace: `$env` if set, else `file` in the release dir of the target dir the
/// running test binary (`<target>/<profile>/deps/<binary>`) was built in. cargo builds no cdylib
/// for a package's tests, so the engine tests load the release build (`cargo xtask test` makes it).
pub fn release_artifact(file: &str, env: &str) -> PathBuf {
    if let Some(path) = std::env::var_os(env) {
        return PathBuf::from(path);
    }
    let exe = std::env::current_exe().expect("the test binary's path");
    exe.parent()
        .and_then(Path::parent)
        .and_then(Path::parent)
        .expect("a test binary lives in <target>/<profile>/deps")
        .join("release")
        .join(file)
}

/// For the engine tests of the workspace: the release library ([`release_artifact`], or
/// `$BRAIIN_AI_LIB`).
///
/// # Panics
/// If the library is not built, saying how to build it.
pub fn release_ai_library() -> PathBuf {
    let lib = release_artifact(LIB_FILE, LIB_ENV);
    assert!(
        lib.is_file(),
        "{} is missing: build it with `cargo build --release -p braiin` (cargo xtask test does) or set {LIB_ENV}",
        lib.display()
    );
    lib
}

/// For the engine tests of the workspace: installs the release library ([`release_ai_library`])
/// as BrAIIn under `data_dir`.
///
/// # Panics
/// If the library is not built or cannot be installed, saying what to do.
pub fn install_release_ai(data_dir: &Path) {
    let lib = release_ai_library();
    install_ai(&lib, data_dir).unwrap_or_else(|e| panic!("cannot install BrAIIn: {e:#}"));
}

/// Install `lib` as BrAIIn into `data_dir`; returns the AI's directory.
///
/// The library is copied under a temporary name and renamed into place, so an engine that still
/// has an older copy loaded keeps a consistent file.
pub fn install_ai(lib: &Path, data_dir: &Path) -> anyhow::Result<PathBuf> {
    let bytes = std::fs::read(lib)
        .with_context(|| format!("cannot read the AI library {}", lib.display()))?;
    if !bytes.starts_with(b"\x7fELF") {
        bail!("{} is not a shared library (no ELF header)", lib.display());
    }
    let dir = ai_dir(data_dir);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_atomically(&dir.join("libSkirmishAI.so"), &bytes)?;
    let info = braiin_ai::AI_INFO_LUA.replace("@VERSION@", braiin_ai::VERSION);
    write_atomically(&dir.join("AIInfo.lua"), info.as_bytes())?;
    write_atomically(
        &dir.join("AIOptions.lua"),
        braiin_ai::AI_OPTIONS_LUA.as_bytes(),
    )?;
    for (game, file, bytes) in SHIPPED_TABLES {
        let tables = dir.join(PRETRAINED_DIR).join(game);
        std::fs::create_dir_all(&tables)
            .with_context(|| format!("cannot create {}", tables.display()))?;
        write_atomically(&tables.join(file), bytes)?;
    }
    Ok(dir)
}

fn write_atomically(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let name = path.file_name().context("a file name")?.to_string_lossy();
    let partial = path.with_file_name(format!(".{name}.partial"));
    std::fs::write(&partial, bytes)
        .with_context(|| format!("cannot write {}", partial.display()))?;
    std::fs::rename(&partial, path)
        .with_context(|| format!("cannot move {} into place", path.display()))?;
    Ok(())
}

/// `braiin install`.
pub fn run(args: &InstallOptions) -> anyhow::Result<()> {
    let lib = match &args.lib {
        Some(lib) => lib.clone(),
        None => default_lib()?,
    };
    let data_dir = match &args.data_dir {
        Some(dir) => dir.clone(),
        None => default_data_dir()?,
    };
    let dir = install_ai(&lib, &data_dir)?;
    println!(
        "installed {} {} into {}",
        braiin_ai::SHORT_NAME,
        braiin_ai::VERSION,
        dir.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A temporary dir holding a file `name` with `bytes`, and the data dir to install into.
    fn library_file(name: &str, bytes: &[u8]) -> (tempfile::TempDir, PathBuf, PathBuf) {
        let tmp = tempfile::tempdir().unwrap();
        let lib = tmp.path().join(name);
        std::fs::write(&lib, bytes).unwrap();
        let data = tmp.path().join("data");
        (tmp, lib, data)
    }

    #[test]
    fn installs_the_three_files_with_the_crate_version() {
        let (_tmp, lib, data) = library_file("libfake.so", b"\x7fELF and the rest");
        let dir = install_ai(&lib, &data).unwrap();
        assert_eq!(
            dir,
            data.join("AI/Skirmish/BrAIIn").join(braiin_ai::VERSION)
        );
        assert_eq!(
            std::fs::read(dir.join("libSkirmishAI.so")).unwrap(),
            b"\x7fELF and the rest"
        );
        let info = std::fs::read_to_string(dir.join("AIInfo.lua")).unwrap();
        assert!(
            info.contains(&format!("value = '{}'", braiin_ai::VERSION)),
            "{info}"
        );
        assert!(!info.contains("@VERSION@"));
        assert!(info.contains("'BrAIIn'"));
        let options = std::fs::read_to_string(dir.join("AIOptions.lua")).unwrap();
        for key in [
            "learning",
            "epsilon",
            "builder_policy",
            "attack_selector",
            "pretrained",
            "pretrained_attack",
            "dump_game",
            "script",
            "trace",
            "log_level",
        ] {
            // Each option is declared as `option('key', ...` or `list('key', ...`.
            assert!(
                options.contains(&format!("('{key}', ")),
                "option {key} missing"
            );
        }
        // Installing again replaces the files in place.
        std::fs::write(&lib, b"\x7fELF newer").unwrap();
        install_ai(&lib, &data).unwrap();
        assert_eq!(
            std::fs::read(dir.join("libSkirmishAI.so")).unwrap(),
            b"\x7fELF newer"
        );
    }

    /// Every shipped table is installed, is of the AI's current layout (a change of the state space
    /// without new tables fails here), and is what a game without tables of its own starts from.
    #[test]
    fn the_shipped_tables_are_installed_and_a_new_game_starts_from_them() {
        use braiin_ai::ai::builders::BuilderModel;
        use braiin_ai::ai::store;
        let (_tmp, lib, data) = library_file("libfake.so", b"\x7fELF");
        let dir = install_ai(&lib, &data).unwrap();
        let model = BuilderModel::standard();
        for (game, file, bytes) in SHIPPED_TABLES {
            let path = dir.join(PRETRAINED_DIR).join(game).join(file);
            assert_eq!(&std::fs::read(&path).unwrap(), bytes, "{}", path.display());
            if *file != store::ATTACK_FILE {
                braiin_learn::persist::load(&path, &model.description(), model.action_count())
                    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            }
        }
        let games: std::collections::BTreeSet<&str> =
            SHIPPED_TABLES.iter().map(|(g, _, _)| *g).collect();
        for game in games {
            use braiin_ai::game::Game;
            use braiin_sim::world::{PlayerKind, Seat, Simulation, WorldConfig};
            let player = Seat::new(Box::new(braiin_ai::ai::Ai::new()))
                .with_data_dir(data.join("write"))
                .with_install_dir(&dir);
            let mut world =
                Simulation::new(WorldConfig::duel(1, player, PlayerKind::Idle)).unwrap();
            let fake = world.view(0);
            assert_eq!(
                store::game_dir_name(&fake.game_name()),
                game,
                "the world plays {game}"
            );
            let store::Learnt {
                table,
                visits,
                spread,
                games: played,
                attack,
            } = store::load_game(&fake, &model, &Default::default());
            assert!(played > 0, "{game}: the shipped table counts its games");
            let learnt = |v: &f64| *v != braiin_ai::ai::builders::INITIAL_VALUE;
            assert!(table.values().iter().any(learnt), "{game}");
            assert!(visits.values().iter().any(|&v| v > 0.0), "{game}");
            // the overrule gate reads it beside the shipped table
            assert!(
                spread.values().iter().any(|&v| v > 0.0),
                "{game}: its spread"
            );
            assert!(attack.episodes > 0, "{game}: the shipped attack table");
        }
    }

    #[test]
    fn refuses_what_is_not_a_library_and_loses_nothing() {
        let (tmp, lib, data) = library_file("notes.txt", b"hello");
        let e = install_ai(&lib, &data).unwrap_err();
        assert!(e.to_string().contains("not a shared library"), "{e}");
        assert!(!data.exists());
        let e = install_ai(&tmp.path().join("missing.so"), &data).unwrap_err();
        assert!(e.to_string().contains("cannot read"), "{e}");
    }
}

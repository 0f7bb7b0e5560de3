//! `cargo xtask <task>`: the project's tasks, runnable on a fresh Debian 12 machine with only the Rust
//! toolchain. Each task first installs the Debian packages it needs (as root, or through sudo).
//!
//! - `setup [--engine]`: libclang (the ABI tests read C headers with it); with `--engine` also the
//!   Spring engine and its source package's AI interface headers (for the ABI test).
//! - `train [ARGS…]`: the main job: offline learning in the simulators, `braiin train ARGS…` (the
//!   thesis' builders in the event-driven base) then `braiin train-world` (the whole AI in the
//!   frame-stepped world, its tables the game's).
//! - `test [ARGS…]`: the whole test suite, real-engine tests included (`cargo test` ARGS…), then
//!   `memcheck`.
//! - `lint`: `cargo fmt --check` and `cargo clippy -D warnings`.
//! - `install [--data-dir DIR]`: build the release library and install it as a Spring Skirmish AI.
//! - `fuzz [--events N] [--seed S] [--chunk C] [--release-only]`: the boundary fuzzer
//!   (`tools/fuzz-boundary`) against the release library, then against the debug library
//!   (overflow checks and debug assertions on) with the same events.
//! - `memcheck [--events N]`: the decode layer under valgrind memcheck (invalid reads and writes,
//!   uses of uninitialised memory, leaks): the fake-engine tests (`tests/fake_engine*.rs`) and the
//!   boundary fuzzer's fixed seed for N events (default 2,000), both against the debug library.

#![forbid(unsafe_code)]

use std::env;
use std::path::{Path, PathBuf};
use std::process::{exit, Command};

/// Debian packages the tests need beyond a plain build: libclang, which the ABI test and the
/// bindings check (bindgen) load at run time. A plain build needs none: the bindings are checked in.
const TEST_PACKAGES: &[&str] = &["libclang-dev"];
/// Debian packages the real-engine tests need: the engine, and dpkg-dev for `apt-get source`.
const ENGINE_PACKAGES: &[&str] = &["spring", "dpkg-dev", "xz-utils"];
/// Debian packages of `memcheck`.
const MEMCHECK_PACKAGES: &[&str] = &["valgrind"];
/// What valgrind is run with: any memory error or leak fails the run.
const VALGRIND: &[&str] = &[
    "valgrind",
    "--error-exitcode=1",
    "--leak-check=full",
    "--errors-for-leak-kinds=definite,indirect",
    "--show-leak-kinds=definite,indirect",
    "-q",
];
/// The fuzzer's seed under memcheck (the CI seed of `tools/fuzz-boundary/tests/boundary.rs`).
const MEMCHECK_SEED: &str = "20261216";

fn main() {
    let mut args = env::args().skip(1);
    let task = args.next().unwrap_or_default();
    let rest: Vec<String> = args.collect();
    let result = match task.as_str() {
        "setup" => setup(rest.iter().any(|a| a == "--engine")).map(|_| ()),
        // The thesis' offline training, then the whole AI's (its tables are the game's).
        "train" => cargo(
            &["run", "--release", "-p", "braiin-cli", "--", "train"],
            &rest,
            &[],
        )
        .and_then(|_| {
            cargo(
                &["run", "--release", "-p", "braiin-cli", "--", "train-world"],
                &[],
                &[],
            )
        }),
        "test" => setup(true).and_then(|source| {
            let source = source.expect("setup(true) yields the engine source");
            let env = [("SPRING_SOURCE_DIR", source.display().to_string())];
            // the real-engine tests load these release libraries
            build_release(&["braiin", "braiin-cli", "braiin-timed-ai"], &env)?;
            cargo(
                &[
                    "test",
                    "--workspace",
                    "--all-targets",
                    "--no-fail-fast",
                    "--features",
                    "spring-ai-sys/bindgen",
                ],
                &rest,
                &env,
            )?;
            memcheck(&[])
        }),
        "lint" => cargo(&["fmt", "--all", "--", "--check"], &[], &[]).and_then(|_| {
            cargo(
                &[
                    "clippy",
                    "--workspace",
                    "--all-targets",
                    "--features",
                    "spring-ai-sys/bindgen",
                    "--",
                    "-D",
                    "warnings",
                ],
                &[],
                &[],
            )
        }),
        "install" => build_release(&["braiin", "braiin-cli"], &[]).and_then(|_| {
            let braiin = target_dir().join("release").join("braiin");
            run(Command::new(braiin).arg("install").args(&rest))
        }),
        "fuzz" => setup(false).and_then(|_| fuzz(&rest)),
        "memcheck" => install(MEMCHECK_PACKAGES).and_then(|_| memcheck(&rest)),
        _ => {
            eprintln!("usage: cargo xtask <setup [--engine] | train [ARGS…] | test [ARGS…] | lint | install [--data-dir DIR] | fuzz [--events N] [--seed S] [--chunk C] [--release-only] | memcheck [--events N]>");
            exit(2)
        }
    };
    if let Err(message) = result {
        eprintln!("xtask {task}: {message}");
        exit(1);
    }
}

/// Build the fuzzer and both libraries, run the fuzzer against the release one and (unless
/// `--release-only`) the debug one; any other argument goes to the fuzzer.
fn fuzz(args: &[String]) -> Result<(), String> {
    let release_only = args.iter().any(|a| a == "--release-only");
    let pass: Vec<String> = args
        .iter()
        .filter(|a| *a != "--release-only")
        .cloned()
        .collect();
    build_release(&["braiin", "braiin-fuzz-boundary"], &[])?;
    let fuzzer = target_dir().join("release").join("braiin-fuzz-boundary");
    let mut profiles = vec!["release"];
    if !release_only {
        cargo(&["build", "-p", "braiin"], &[], &[])?;
        profiles.push("debug");
    }
    for profile in profiles {
        let lib = target_dir().join(profile).join("libbraiin.so");
        eprintln!("xtask fuzz: the {profile} library {}", lib.display());
        run(Command::new(&fuzzer).args(&pass).arg("--lib").arg(&lib))?;
    }
    Ok(())
}

/// The fake-engine tests and `events` fuzzer events under valgrind memcheck, against the debug
/// library; valgrind's reports of the fuzzer go to `target/memcheck/`.
fn memcheck(args: &[String]) -> Result<(), String> {
    let events = match args {
        [] => "2000".to_string(),
        [flag, n] if flag == "--events" && n.parse::<u64>().is_ok() => n.clone(),
        _ => return Err(format!("memcheck [--events N], not {args:?}")),
    };
    cargo(&["build", "-p", "braiin"], &[], &[])?;
    build_release(&["braiin-fuzz-boundary"], &[])?;
    // Cargo runs the test binaries through the target's runner.
    let runner = format!(
        "CARGO_TARGET_{}_RUNNER",
        host_triple()?.to_uppercase().replace(['-', '.'], "_")
    );
    eprintln!("xtask memcheck: the fake-engine tests under valgrind");
    cargo(
        &[
            "test",
            "-p",
            "braiin",
            "--test",
            "fake_engine",
            "--test",
            "fake_engine_faults",
        ],
        &[],
        &[(runner.as_str(), VALGRIND.join(" "))],
    )?;
    let logs = target_dir().join("memcheck");
    std::fs::create_dir_all(&logs).map_err(|e| format!("cannot create {}: {e}", logs.display()))?;
    eprintln!(
        "xtask memcheck: {events} fuzzer events under valgrind (reports in {})",
        logs.display()
    );
    let fuzzer = target_dir().join("release").join("braiin-fuzz-boundary");
    let lib = target_dir().join("debug").join("libbraiin.so");
    // The fuzzer runs its events in a child process; a memory error there makes the child exit 1,
    // which the fuzzer counts as an abort and fails on.
    let result = run(Command::new(VALGRIND[0])
        .args(&VALGRIND[1..])
        .arg("--trace-children=yes")
        .arg(format!("--log-file={}/fuzz.%p.log", logs.display()))
        .arg(&fuzzer)
        .args([
            "--events",
            &events,
            "--chunk",
            &events,
            "--seed",
            MEMCHECK_SEED,
        ])
        .args(["--timeout", "7200", "--lib"])
        .arg(&lib));
    if result.is_err() {
        for log in std::fs::read_dir(&logs).into_iter().flatten().flatten() {
            let text = std::fs::read_to_string(log.path()).unwrap_or_default();
            if !text.trim().is_empty() {
                eprintln!("{}:\n{text}", log.path().display());
            }
        }
    }
    result
}

fn host_triple() -> Result<String, String> {
    let rustc = env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(&rustc)
        .arg("-vV")
        .output()
        .map_err(|e| format!("cannot run {rustc} -vV: {e}"))?;
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: "))
        .map(str::to_string)
        .ok_or_else(|| format!("{rustc} -vV names no host"))
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

fn target_dir() -> PathBuf {
    env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

/// Install what is missing; with `engine` (what `test` needs), also the engine and valgrind, and
/// return the unpacked engine source directory.
fn setup(engine: bool) -> Result<Option<PathBuf>, String> {
    let mut wanted: Vec<&str> = TEST_PACKAGES.to_vec();
    if engine {
        wanted.extend_from_slice(ENGINE_PACKAGES);
        wanted.extend_from_slice(MEMCHECK_PACKAGES);
    }
    install(&wanted)?;
    if engine {
        engine_source().map(Some)
    } else {
        Ok(None)
    }
}

/// Install those of `packages` that are missing.
fn install(packages: &[&str]) -> Result<(), String> {
    let missing: Vec<&str> = packages
        .iter()
        .copied()
        .filter(|p| !is_installed(p))
        .collect();
    if !missing.is_empty() {
        eprintln!("xtask: installing Debian packages {missing:?}");
        apt(&["update"])?;
        let mut install = vec!["install", "-y", "--no-install-recommends"];
        install.extend(&missing);
        apt(&install)?;
    }
    Ok(())
}

fn is_installed(package: &str) -> bool {
    Command::new("dpkg-query")
        .args(["-W", "-f=${Status}", package])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).contains("install ok installed"))
        .unwrap_or(false)
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .map(|o| o.stdout.starts_with(b"0"))
        .unwrap_or(false)
}

fn apt(args: &[&str]) -> Result<(), String> {
    let mut command = if is_root() {
        Command::new("apt-get")
    } else {
        let mut sudo = Command::new("sudo");
        sudo.arg("apt-get");
        sudo
    };
    command.env("DEBIAN_FRONTEND", "noninteractive").args(args);
    run(&mut command)
}

/// The engine's own source (Debian's source package of the installed spring), unpacked once under
/// the target directory. Its AI interface headers are what the ABI test compares ours with.
fn engine_source() -> Result<PathBuf, String> {
    let dir = target_dir().join("spring-source");
    let unpacked = dir.join("spring-106.0+dfsg");
    if unpacked
        .join("rts/ExternalAI/Interface/SSkirmishAICallback.h")
        .is_file()
    {
        return Ok(unpacked);
    }
    let sources = Path::new("/etc/apt/sources.list.d/braiin-deb-src.sources");
    if !has_deb_src() {
        eprintln!(
            "xtask: adding a deb-src line for bookworm main ({})",
            sources.display()
        );
        let text = "Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: bookworm\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n";
        write_root_file(sources, text)?;
        apt(&["update"])?;
    }
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    run(Command::new("apt-get")
        .current_dir(&dir)
        .args(["source", "spring=106.0+dfsg-1"]))?;
    if unpacked
        .join("rts/ExternalAI/Interface/SSkirmishAICallback.h")
        .is_file()
    {
        Ok(unpacked)
    } else {
        Err(format!(
            "apt-get source spring did not unpack {}",
            unpacked.display()
        ))
    }
}

fn has_deb_src() -> bool {
    let mut files = vec![PathBuf::from("/etc/apt/sources.list")];
    if let Ok(dir) = std::fs::read_dir("/etc/apt/sources.list.d") {
        files.extend(dir.flatten().map(|e| e.path()));
    }
    files
        .iter()
        .filter_map(|f| std::fs::read_to_string(f).ok())
        .any(|text| {
            text.lines().any(|l| {
                let l = l.trim();
                (l.starts_with("deb-src ") || (l.starts_with("Types:") && l.contains("deb-src")))
                    && !l.starts_with('#')
            })
        })
}

fn write_root_file(path: &Path, text: &str) -> Result<(), String> {
    if is_root() {
        std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
    } else {
        let mut tee = Command::new("sudo");
        tee.args(["sh", "-c", &format!("cat > '{}'", path.display())]);
        tee.stdin(std::process::Stdio::piped());
        let mut child = tee.spawn().map_err(|e| format!("cannot run sudo: {e}"))?;
        use std::io::Write;
        child
            .stdin
            .take()
            .expect("piped")
            .write_all(text.as_bytes())
            .map_err(|e| e.to_string())?;
        let status = child.wait().map_err(|e| e.to_string())?;
        status
            .success()
            .then_some(())
            .ok_or_else(|| format!("cannot write {}", path.display()))
    }
}

/// `cargo build --release` of `packages`.
fn build_release(packages: &[&str], env: &[(&str, String)]) -> Result<(), String> {
    let mut args = vec!["build", "--release"];
    for package in packages {
        args.extend(["-p", package]);
    }
    cargo(&args, &[], env)
}

fn cargo(args: &[&str], extra: &[String], env: &[(&str, String)]) -> Result<(), String> {
    let cargo = env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut command = Command::new(cargo);
    command.current_dir(workspace_root()).args(args).args(extra);
    for (key, value) in env {
        command.env(key, value);
    }
    run(&mut command)
}

fn run(command: &mut Command) -> Result<(), String> {
    let status = command
        .status()
        .map_err(|e| format!("cannot start {command:?}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{command:?} failed with {status}"))
    }
}

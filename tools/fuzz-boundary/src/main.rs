//! `braiin-fuzz-boundary`: run the boundary fuzzer against a built `libbraiin.so`.
//!
//! ```text
//! braiin-fuzz-boundary [--events N] [--seed S] [--lib PATH] [--chunk C] [--timeout SECS] [--json]
//! ```
//!
//! The events are sent in chunks of `C` (default 200,000), each in a child process of its own
//! with seed `S + k`, so an abort or a crash of the library is counted (and its seed printed)
//! instead of ending the run; a chunk that takes longer than `--timeout` seconds (default 1800) is
//! killed and counted as a hang. Exit status 0 only for a clean run: no abort, no panic, no call the
//! engine would crash on, no game lost from the shared table, no user file touched.

use braiin_fuzz_boundary::{default_library, load, run, Config, Report};
use std::io::Read;
use std::path::PathBuf;
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

struct Args {
    events: u64,
    seed: u64,
    lib: PathBuf,
    chunk: u64,
    timeout: u64,
    json: bool,
    worker: bool,
}

fn parse() -> Result<Args, String> {
    let mut args = Args {
        events: 100_000,
        seed: 1,
        lib: default_library(),
        chunk: 200_000,
        timeout: 1800,
        json: false,
        worker: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
        let number = |text: String, name: &str| {
            text.replace('_', "")
                .parse::<f64>()
                .ok()
                .filter(|v| *v >= 0.0)
                .map(|v| v as u64)
                .ok_or(format!("{name}: '{text}' is not a number"))
        };
        match arg.as_str() {
            "--events" => args.events = number(value("--events")?, "--events")?,
            "--seed" => args.seed = number(value("--seed")?, "--seed")?,
            "--chunk" => args.chunk = number(value("--chunk")?, "--chunk")?.max(1),
            "--lib" => args.lib = PathBuf::from(value("--lib")?),
            "--timeout" => args.timeout = number(value("--timeout")?, "--timeout")?.max(1),
            "--json" => args.json = true,
            "--worker" => args.worker = true,
            "--help" | "-h" => {
                println!(
                    "braiin-fuzz-boundary [--events N] [--seed S] [--lib PATH] [--chunk C] [--timeout SECS] [--json]"
                );
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument '{other}'")),
        }
    }
    Ok(args)
}

/// Run one chunk in a child process, killed after `args.timeout` seconds.
fn run_chunk(
    exe: &std::path::Path,
    args: &Args,
    events: u64,
    seed: u64,
) -> std::io::Result<std::process::Output> {
    let mut child = Command::new(exe)
        .args(["--worker", "--events", &events.to_string()])
        .args(["--seed", &seed.to_string(), "--lib"])
        .arg(&args.lib)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()?;
    // The pipes are drained on threads of their own, so a chatty child cannot block on them.
    let mut stdout = child.stdout.take().expect("piped");
    let mut stderr = child.stderr.take().expect("piped");
    let out = std::thread::spawn(move || {
        let mut buf = Vec::new();
        let _ = stdout.read_to_end(&mut buf);
        buf
    });
    let err = std::thread::spawn(move || {
        let mut buf = Vec::new();
        let _ = stderr.read_to_end(&mut buf);
        buf
    });
    let deadline = Instant::now() + Duration::from_secs(args.timeout);
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            return Err(std::io::Error::new(
                std::io::ErrorKind::TimedOut,
                format!("hang: killed after {} s", args.timeout),
            ));
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    Ok(std::process::Output {
        status,
        stdout: out.join().unwrap_or_default(),
        stderr: err.join().unwrap_or_default(),
    })
}

fn main() -> ExitCode {
    let args = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("braiin-fuzz-boundary: {e}");
            return ExitCode::from(2);
        }
    };
    if args.worker {
        if let Err(e) = load(&args.lib) {
            eprintln!("braiin-fuzz-boundary: {e}");
            return ExitCode::from(2);
        }
        let report = run(&Config {
            seed: args.seed,
            events: args.events,
            work_dir: None,
        });
        println!(
            "{}",
            serde_json::to_string(&report).expect("a report serialises")
        );
        return ExitCode::SUCCESS;
    }
    let exe = std::env::current_exe().expect("own path");
    let started = Instant::now();
    let mut total = Report {
        seed: args.seed,
        ..Report::default()
    };
    let mut aborts = Vec::new();
    let mut left = args.events;
    let mut k = 0u64;
    while left > 0 {
        let events = left.min(args.chunk);
        let seed = args.seed.wrapping_add(k);
        let output = run_chunk(&exe, &args, events, seed);
        let report = output.as_ref().ok().and_then(|o| {
            let text = String::from_utf8_lossy(&o.stdout);
            let line = text.lines().last()?.to_string();
            serde_json::from_str::<Report>(&line).ok()
        });
        match (output, report) {
            (Ok(o), Some(r)) if o.status.success() => {
                if !args.json {
                    eprintln!(
                        "chunk {k} (seed {seed}): {} events in {:.1} s, {} panics, clean {}",
                        r.events,
                        r.seconds,
                        r.panics,
                        r.clean()
                    );
                }
                total.add(&r);
            }
            (o, _) => {
                let how = match &o {
                    Ok(o) => format!(
                        "{} ({})",
                        o.status,
                        String::from_utf8_lossy(&o.stderr)
                            .lines()
                            .last()
                            .unwrap_or("")
                    ),
                    Err(e) => e.to_string(),
                };
                eprintln!("chunk {k} (seed {seed}, {events} events): ABORT {how}");
                aborts.push(seed);
                total.events += events;
            }
        }
        left -= events;
        k += 1;
    }
    let wall = started.elapsed().as_secs_f64();
    let per_second = total.events as f64 / wall.max(1e-9);
    if args.json {
        let mut value = serde_json::to_value(&total).expect("a report serialises");
        value["aborts"] = serde_json::json!(aborts);
        value["wall_seconds"] = serde_json::json!(wall);
        value["events_per_second"] = serde_json::json!(per_second);
        println!("{value}");
    } else {
        println!(
            "{} events (seed {}, library {}) in {wall:.1} s: {per_second:.0} events/s, {} callbacks answered",
            total.events,
            args.seed,
            args.lib.display(),
            total.callbacks
        );
        println!(
            "aborts {}{}, panics {}, violations {}, non-zero answers {}",
            aborts.len(),
            if aborts.is_empty() {
                String::new()
            } else {
                format!(" (seeds {aborts:?})")
            },
            total.panics,
            total.violations.len(),
            total.nonzero_answers
        );
        println!(
            "faults: {} inits ({} second inits), {} releases without EVENT_RELEASE, {} second EVENT_INITs, {} calls from inside callbacks, {} random-byte events, {} null-data events, {} invalid topics, {} C bool answers other than 0 and 1",
            total.inits,
            total.second_inits,
            total.releases_without_event,
            total.second_event_inits,
            total.reentrant_calls,
            total.random_byte_events,
            total.null_data_events,
            total.invalid_topics,
            total.odd_bool_answers
        );
        println!(
            "shared data dir: {} games played, {} on disk; user files changed: {:?}",
            total.shared_games_played, total.shared_games_on_disk, total.user_files_changed
        );
        for line in total.panic_lines.iter().chain(&total.violations).take(10) {
            println!("  {line}");
        }
    }
    if aborts.is_empty() && total.clean() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

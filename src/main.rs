//! The `auger` command line: parse, call the library, report errors and exit codes.

use std::process::ExitCode;
use std::sync::atomic::{AtomicI32, Ordering};

use clap::Parser;

mod cli;

/// Raised by the first SIGINT or SIGTERM; the CLI's observers report it, so every stage stops
/// at its next batch boundary and unwinds.
pub static INTERRUPTED: auger::progress::Cancel = auger::progress::Cancel::new();
/// The signal that raised it.
static SIGNAL: AtomicI32 = AtomicI32::new(0);
/// How long a stage may take to reach its next batch boundary before the process stops
/// without it (a long batch, or a command that never asks).
const GRACE: std::time::Duration = std::time::Duration::from_secs(5);

fn main() -> ExitCode {
    give_mesa_a_runtime_dir();
    stop_cleanly_on_signals();
    let args = match cli::Cli::try_parse() {
        Ok(args) => args,
        Err(e) => return flag_error(e),
    };
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        // `auger ... | head`: the reader left; nothing is wrong with the run.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) if is_cancelled(&e) => stop(SIGNAL.load(Ordering::SeqCst), "at a batch boundary"),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Mesa's drivers print `error: XDG_RUNTIME_DIR is invalid or not set` on every adapter probe
/// when the variable is missing (a batch job, a container, `sudo`), which reads as a failure of
/// the run. They only need a private folder, so give them one. Set here, before any thread
/// starts, because changing the environment is only safe while the process is single-threaded.
fn give_mesa_a_runtime_dir() {
    use std::os::unix::fs::DirBuilderExt;
    let usable =
        std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_dir());
    if usable {
        return;
    }
    // Per user (uid from the owner of /proc/self), mode 0700 as the XDG spec asks.
    let uid = std::fs::metadata("/proc/self")
        .map(|m| std::os::unix::fs::MetadataExt::uid(&m))
        .unwrap_or(0);
    let dir = std::env::temp_dir().join(format!("auger-runtime-{uid}"));
    let made = std::fs::DirBuilder::new().mode(0o700).create(&dir);
    if made.is_ok() || dir.is_dir() {
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}

/// A flag's value that does not parse (`--backend tpu`, `--threads x`) in one line naming the
/// flag and the value, exit 1, as every other bad input; clap's own output for the rest
/// (help, version, unknown flags with their usage).
fn flag_error(e: clap::Error) -> ExitCode {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let text = |kind| match e.get(kind) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        _ => None,
    };
    if e.kind() == ErrorKind::ValueValidation {
        if let (Some(arg), Some(value)) = (
            text(ContextKind::InvalidArg),
            text(ContextKind::InvalidValue),
        ) {
            // "--backend <BACKEND>" names the flag by its first word.
            let flag = arg.split_whitespace().next().unwrap_or(&arg);
            let why = std::error::Error::source(&e)
                .map(|s| s.to_string())
                .unwrap_or_else(|| "not a valid value".into());
            eprintln!("error: invalid {flag} = {value}: {why}");
            return ExitCode::FAILURE;
        }
    }
    e.exit()
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn is_cancelled(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<auger::Error>()
            .is_some_and(|a| matches!(a, auger::Error::Cancelled))
    })
}

/// SIGINT and SIGTERM (Ctrl-C, `kill`, a Slurm timeout) cancel the run through its observer:
/// it stops at the next batch boundary and unwinds (a streamed sweep keeps the chunks done in
/// its checkpoint), then `stop` ends the process. A second signal, or a stage still running
/// after `GRACE`, stops it at once instead.
fn stop_cleanly_on_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        for sig in signals.forever() {
            if INTERRUPTED.is_raised() {
                stop(sig, "at once");
            }
            SIGNAL.store(sig, Ordering::SeqCst);
            INTERRUPTED.raise();
            std::thread::spawn(move || {
                std::thread::sleep(GRACE);
                stop(sig, "at once")
            });
        }
    });
}

/// The files being written are removed, and since every run removed its folder's earlier
/// outputs when it started and writes its completion marker (results.json, summary.json)
/// last, nothing left looks complete. Exit code 128 + the signal, as a shell reports it;
/// `how` says whether the run reached a batch boundary (and unwound) or was stopped at once.
fn stop(sig: i32, how: &str) -> ! {
    auger::output::atomic::remove_in_flight();
    let name = if sig == signal_hook::consts::SIGINT {
        "SIGINT"
    } else {
        "SIGTERM"
    };
    eprintln!("interrupted by {name}: stopped {how}, no result written");
    std::process::exit(128 + sig);
}

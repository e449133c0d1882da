//! The `auger` command line: parse, call the library, report errors and exit codes.

use std::process::ExitCode;

use clap::Parser;

mod cli;

fn main() -> ExitCode {
    stop_cleanly_on_signals();
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        // `auger ... | head`: the reader left; nothing is wrong with the run.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// SIGINT and SIGTERM (Ctrl-C, `kill`, a Slurm timeout) stop the run at once: the files being
/// written are removed, and since every run removed its folder's earlier outputs when it
/// started and writes its completion marker (results.json, summary.json) last, nothing left
/// looks complete. Exit code 128 + the signal, as a shell reports it.
fn stop_cleanly_on_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            auger::report::atomic::remove_in_flight();
            let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
            eprintln!("interrupted by {name}: stopped, no result written");
            std::process::exit(128 + sig);
        }
    });
}

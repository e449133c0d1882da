//! Progress for a person or a program: an indicatif bar on a terminal (rods, rods/s, elapsed,
//! ETA, diverged so far, the checkpointed chunk), `key=value` lines every 10 s in logs, or JSON
//! lines on stderr (`--progress json`: what the Python package's tqdm bar reads).

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::Instant;

use auger::progress::{Observer, Tick};

/// `--progress`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// A bar on a terminal, log lines otherwise.
    Auto,
    Bar,
    Log,
    Json,
    None,
}

#[derive(clap::Args, Debug, Clone)]
pub struct ProgressArgs {
    /// Progress on stderr (auto: a bar on a terminal, else log lines).
    #[arg(long, value_enum, default_value = "auto", hide_possible_values = true)]
    pub progress: Mode,
}

struct Stage {
    name: String,
    start: Instant,
    last_line: f64,
    /// The last line's (done, chunk), so that a repeat is not printed twice.
    last_shown: Option<(u64, Option<[u64; 2]>)>,
    bar: Option<indicatif::ProgressBar>,
}

/// Renders `Tick`s in one mode.
pub struct Renderer {
    mode: Mode,
    /// The run's warnings, as said: report.html lists them.
    warned: Mutex<Vec<String>>,
    stage: Mutex<Option<Stage>>,
    /// When the last tick came (or the renderer was made): a stage's work began then, since
    /// its first tick reports work already done.
    last_tick: Mutex<Instant>,
}

/// The fields every mode shows, computed once.
#[derive(serde::Serialize)]
struct Line<'a> {
    stage: &'a str,
    done: u64,
    total: u64,
    elapsed_s: f64,
    rods_per_s: f64,
    eta_s: Option<f64>,
    diverged: u64,
    chunk: Option<String>,
}

impl Renderer {
    pub fn new(args: &ProgressArgs) -> Self {
        let mode = match args.progress {
            Mode::Auto if std::io::stderr().is_terminal() => Mode::Bar,
            Mode::Auto => Mode::Log,
            m => m,
        };
        Renderer {
            mode,
            warned: Mutex::new(vec![]),
            stage: Mutex::new(None),
            last_tick: Mutex::new(Instant::now()),
        }
    }

    /// Shows `t`: a new stage starts a new bar (and clock); lines are at most every 10 s
    /// (log) or 0.2 s (json), and always at a stage's end.
    pub fn tick(&self, t: &Tick) {
        if self.mode == Mode::None {
            return;
        }
        let mut guard = self.stage.lock().expect("progress state");
        let began = std::mem::replace(
            &mut *self.last_tick.lock().expect("progress clock"),
            Instant::now(),
        );
        if guard.as_ref().is_none_or(|s| s.name != t.stage) {
            if let Some(old) = guard.take() {
                if let Some(b) = old.bar {
                    b.finish_and_clear();
                }
            }
            *guard = Some(Stage {
                name: t.stage.to_string(),
                start: began,
                last_line: f64::NEG_INFINITY,
                last_shown: None,
                bar: (self.mode == Mode::Bar).then(|| new_bar(t)),
            });
        }
        let stage = guard.as_mut().expect("a stage");
        let elapsed = stage.start.elapsed().as_secs_f64();
        let rate = if elapsed > 0.0 {
            t.done as f64 / elapsed
        } else {
            0.0
        };
        let line = Line {
            stage: t.stage,
            done: t.done,
            total: t.total,
            elapsed_s: elapsed,
            rods_per_s: rate,
            eta_s: (rate > 0.0).then(|| t.total.saturating_sub(t.done) as f64 / rate),
            diverged: t.diverged,
            chunk: t.chunk.map(|[k, n]| format!("{k}/{n}")),
        };
        let end = t.done >= t.total;
        let repeat = stage.last_shown == Some((t.done, t.chunk));
        match self.mode {
            Mode::Bar => {
                if let Some(b) = &stage.bar {
                    b.set_length(t.total);
                    b.set_position(t.done);
                    let chunk = line
                        .chunk
                        .as_ref()
                        .map_or(String::new(), |c| format!(" · chunk {c}"));
                    b.set_message(format!(
                        "{} rods/s · diverged {}{chunk}",
                        rate_text(line.rods_per_s),
                        t.diverged
                    ));
                }
            }
            Mode::Json => {
                if !repeat && (end || elapsed - stage.last_line >= 0.2) {
                    stage.last_line = elapsed;
                    stage.last_shown = Some((t.done, t.chunk));
                    eprintln!("{}", serde_json::to_string(&line).expect("a progress line"));
                }
            }
            Mode::Log => {
                if !repeat && (end || elapsed - stage.last_line >= 10.0) {
                    stage.last_line = elapsed;
                    stage.last_shown = Some((t.done, t.chunk));
                    eprintln!(
                        "progress stage=\"{}\" done={} total={} elapsed_s={:.1} rods_per_s={:.1} eta_s={} diverged={} chunk={}",
                        line.stage,
                        line.done,
                        line.total,
                        line.elapsed_s,
                        line.rods_per_s,
                        line.eta_s.map_or("n/a".into(), |e| format!("{e:.0}")),
                        line.diverged,
                        line.chunk.as_deref().unwrap_or("n/a")
                    );
                }
            }
            Mode::Auto | Mode::None => {}
        }
    }

    /// Clears a bar left on the terminal.
    pub fn finish(&self) {
        if let Some(stage) = self.stage.lock().expect("progress state").take() {
            if let Some(b) = stage.bar {
                b.finish_and_clear();
            }
        }
    }

    /// A warning: said on stderr as `warning: ...`, and kept for the run's report.
    pub fn warn(&self, text: &str) {
        self.say(&format!("warning: {text}"));
        self.warned.lock().expect("warnings").push(text.to_string());
    }

    /// Every warning said so far.
    pub fn warnings(&self) -> Vec<String> {
        self.warned.lock().expect("warnings").clone()
    }

    /// A line for stderr that does not tear the bar.
    pub fn say(&self, text: &str) {
        match self
            .stage
            .lock()
            .expect("progress state")
            .as_ref()
            .and_then(|s| s.bar.as_ref())
        {
            Some(b) => b.println(text),
            None => eprintln!("{text}"),
        }
    }
}

fn new_bar(t: &Tick) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::new(t.total);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} {bar:30} {human_pos}/{human_len} rods {elapsed}<{eta} {msg}",
        )
        .expect("template"),
    );
    b.set_prefix(t.stage.to_string());
    b
}

/// A rate to three significant figures.
fn rate_text(rate: f64) -> String {
    match rate {
        r if r >= 100.0 => format!("{r:.0}"),
        r if r >= 10.0 => format!("{r:.1}"),
        r => format!("{r:.2}"),
    }
}

/// The renderer is the run's observer: what it is told it shows, and it stops the run once
/// SIGINT or SIGTERM has arrived.
impl Observer for Renderer {
    fn tick(&self, t: &Tick) {
        Renderer::tick(self, t)
    }
    fn say(&self, line: &str) {
        Renderer::say(self, line)
    }
    fn warn(&self, line: &str) {
        Renderer::warn(self, line)
    }
    fn cancelled(&self) -> bool {
        crate::INTERRUPTED.is_raised()
    }
}

/// An observer for commands without a progress mode: lines to stderr, stopped by a signal.
pub struct Stderr;

impl Observer for Stderr {
    fn say(&self, line: &str) {
        eprintln!("{line}")
    }
    fn warn(&self, line: &str) {
        eprintln!("warning: {line}")
    }
    fn cancelled(&self) -> bool {
        crate::INTERRUPTED.is_raised()
    }
}

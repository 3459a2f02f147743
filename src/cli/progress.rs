//! Progress of long runs on stderr: a bar with rate and ETA on a terminal, plain lines at
//! every tenth otherwise, nothing with `--quiet`; and the display of a capture run as it goes.

use overturn::ensemble::durable::sweep::{Point, SweepObserver};
use overturn::ensemble::{Agreement, CaptureSummary};
use std::sync::{Arc, RwLock};

/// A program that runs the commands inside itself (the Python module, which builds this
/// module too): it receives every bar's progress and the text a command prints, and can stop
/// a run. The binary sets none.
pub(crate) trait Front: Send + Sync {
    /// `done` of `total` (the bar of the moment; `total` 0 while an engine has not yet said).
    fn progress(&self, done: u64, total: u64);
    /// Whether the run is to stop (a Ctrl-C in the front's program).
    fn stopping(&self) -> bool;
    /// Text the command prints.
    fn print(&self, text: &str);
}

/// The payload of the unwinding that stops a run for its front: every progress update is a
/// place where the run may stop, and its files are left as a killed process leaves them
/// (durable files resumable, no lock held).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stopped;

/// The front of this process (none in the binary).
static FRONT: RwLock<Option<Arc<dyn Front>>> = RwLock::new(None);

/// Sets (or, with none, removes) the front that receives progress and printed text.
#[allow(dead_code)] // the Python module's: the binary sets no front
pub(crate) fn set_front(front: Option<Arc<dyn Front>>) {
    *FRONT.write().unwrap_or_else(|e| e.into_inner()) = front;
}

/// The front of this process.
pub(crate) fn front() -> Option<Arc<dyn Front>> {
    FRONT.read().unwrap_or_else(|e| e.into_inner()).clone()
}

/// Tells the front (if any) the bar's position, and unwinds with [`Stopped`] if it stops
/// the run.
fn tell_front(done: u64, total: u64) {
    if let Some(f) = front() {
        if f.stopping() {
            std::panic::panic_any(Stopped);
        }
        f.progress(done, total);
    }
}

/// Progress of a long run: a bar with rate and ETA when stderr is a terminal, a plain line at
/// every tenth when it is not (logs, CI), nothing with `--quiet`. Usable from several threads.
pub(crate) struct Progress {
    bar: indicatif::ProgressBar,
    plain: bool,
    /// Plain lines at every tenth (off where the caller logs its own lines).
    tenths: bool,
    unit: &'static str,
    /// The last tenth printed as a plain line.
    tenth: std::sync::atomic::AtomicU64,
    /// Done before this process started (a resumed run): not counted in the rate.
    start: std::sync::atomic::AtomicU64,
}

impl Progress {
    pub(crate) fn new(n: u64, quiet: bool, unit: &'static str, message: &str) -> Self {
        let bar = if quiet {
            // Hidden, but counting to `n`: a front is told the total.
            let bar = indicatif::ProgressBar::hidden();
            bar.set_length(n);
            bar
        } else {
            indicatif::ProgressBar::new(n)
        };
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} {per_sec:1} ETA {eta}",
        ) {
            bar.set_style(style);
        }
        bar.set_message(message.to_owned());
        Progress {
            plain: !quiet && bar.is_hidden(),
            tenths: true,
            bar,
            unit,
            tenth: std::sync::atomic::AtomicU64::new(0),
            start: std::sync::atomic::AtomicU64::new(0),
        }
    }

    /// Starts from `done` units finished by an earlier run: shown as done, but not counted in
    /// the rate and the ETA.
    pub(crate) fn resume_from(&self, done: u64) {
        self.bar.set_position(done);
        self.bar.reset_elapsed();
        self.bar.reset_eta();
        self.start.store(done, std::sync::atomic::Ordering::Relaxed);
        let n = self.bar.length().unwrap_or(0).max(1);
        self.tenth
            .store(done * 10 / n, std::sync::atomic::Ordering::Relaxed);
    }

    /// Sets the number done.
    pub(crate) fn set(&self, done: u64) {
        self.bar.set_position(done);
        self.plain_line(done);
        tell_front(done, self.bar.length().unwrap_or(0));
    }

    /// Adds `k` done and `more` to the total (see [`overturn::full::StepProgress`]).
    pub(crate) fn add(&self, k: u64, more: u64) {
        if more > 0 {
            // A later run announcing its steps: count tenths of the new total from here.
            self.bar.inc_length(more);
            let n = self.bar.length().unwrap_or(0).max(1);
            self.tenth.store(
                self.bar.position() * 10 / n,
                std::sync::atomic::Ordering::Relaxed,
            );
        }
        if k > 0 {
            self.bar.inc(k);
            self.plain_line(self.bar.position());
        }
        tell_front(self.bar.position(), self.bar.length().unwrap_or(0));
    }

    fn plain_line(&self, done: u64) {
        let n = self.bar.length().unwrap_or(0);
        if !(self.plain && self.tenths) || n == 0 {
            return;
        }
        let tenth = (done.min(n) * 10) / n;
        let before = self
            .tenth
            .fetch_max(tenth, std::sync::atomic::Ordering::Relaxed);
        if tenth > before {
            let secs = self.bar.elapsed().as_secs_f64();
            let start = self.start.load(std::sync::atomic::Ordering::Relaxed);
            let rate = done.saturating_sub(start) as f64 / secs.max(1e-9);
            eprintln!(
                "  {}: {done}/{n} {} in {secs:.0} s ({rate:.3e}/s, ETA {:.0} s)",
                self.bar.message(),
                self.unit,
                (n - done.min(n)) as f64 / rate.max(1e-300)
            );
        }
    }

    /// A log line that does not break the bar.
    pub(crate) fn log(&self, line: &str) {
        if self.plain {
            eprintln!("{line}");
        } else if !self.bar.is_hidden() {
            self.bar.suspend(|| eprintln!("{line}"));
        }
    }

    /// No plain lines at tenths: the caller logs a line per unit of work.
    pub(crate) fn without_tenths(mut self) -> Self {
        self.tenths = false;
        self
    }

    pub(crate) fn message(&self, m: String) {
        self.bar.set_message(m);
    }

    pub(crate) fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// What a run shows while it goes: a bar of an engine's steps; for an ensemble a bar per
/// point, its summary line when it ends, and the paired comparison.
pub(crate) struct Display {
    quiet: bool,
    /// The run's points are values of ε alone (an overturn-time or itinerary run): no spin in
    /// the bar.
    eps_only: bool,
    bar: std::sync::Mutex<Option<(Progress, std::time::Instant)>>,
}

impl Display {
    /// The display of a run (silent with `quiet`).
    pub(crate) fn new(quiet: bool) -> Self {
        Display {
            quiet,
            eps_only: false,
            bar: std::sync::Mutex::new(None),
        }
    }

    /// The display of an overturn-time or itinerary run: a bar of starts per ε.
    pub(crate) fn overturn(quiet: bool) -> Self {
        Display {
            eps_only: true,
            ..Display::new(quiet)
        }
    }

    /// Ends the current bar; the seconds since it started.
    pub(crate) fn end_bar(&self) -> f64 {
        let mut secs = 0.0;
        self.with_bar(|b| {
            if let Some((bar, clock)) = b.take() {
                bar.finish();
                secs = clock.elapsed().as_secs_f64();
            }
        });
        secs
    }

    fn with_bar(&self, f: impl FnOnce(&mut Option<(Progress, std::time::Instant)>)) {
        let mut g = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        f(&mut g)
    }
}

impl SweepObserver for Display {
    fn point_started(&self, point: Point, n: usize, done_before: usize) {
        let bar = if self.eps_only {
            Progress::new(
                n as u64,
                self.quiet,
                "starts",
                &format!("ε = {:e}", point.eps),
            )
        } else {
            Progress::new(
                n as u64,
                self.quiet,
                "samples",
                &format!("ε = {:e}, spin ×{}", point.eps, point.spin_scale),
            )
        };
        if done_before > 0 {
            bar.resume_from(done_before as u64);
        }
        self.with_bar(|b| *b = Some((bar, std::time::Instant::now())));
    }

    fn samples_done(&self, done: usize) {
        self.with_bar(|b| {
            if let Some((bar, _)) = b {
                bar.set(done as u64)
            }
        });
    }

    fn point_finished(&self, _point: Point, summary: &CaptureSummary) {
        let secs = self.end_bar();
        if !crate::cli::speaks(self.quiet) {
            return;
        }
        outln!("{summary}; {secs:.1} s");
        if summary.n_failed > 0 {
            outln!(
                "  {} samples stopped by a guard (see the failure column)",
                summary.n_failed
            );
        }
    }

    fn paired(&self, ag: &Agreement, red: &CaptureSummary) {
        if !crate::cli::speaks(self.quiet) {
            return;
        }
        outln!("{}", ag.describe(red));
    }

    fn overturn_finished(&self, stats: &overturn::ensemble::OverturnStats, samples: usize) {
        let secs = self.end_bar();
        if crate::cli::speaks(self.quiet) {
            outln!("{}; {secs:.1} s", stats.describe(samples));
        }
    }

    fn itinerary_finished(
        &self,
        eps: f64,
        rows: &[overturn::ensemble::per_start::itinerary::ItineraryRow],
        offsets: &[overturn::ensemble::per_start::itinerary::OffsetRow],
    ) {
        let secs = self.end_bar();
        if !crate::cli::speaks(self.quiet) {
            return;
        }
        let n = rows.first().map_or(0, |r| r.n);
        outln!("ε = {eps:e}: {n} starts counted; {secs:.1} s");
        for r in rows {
            outln!("{r}");
        }
        for o in offsets {
            outln!("{o}");
        }
    }
}

impl overturn::runs::Observer for Display {
    fn steps_started(&self, unit: &'static str, message: &str) {
        let bar = Progress::new(0, self.quiet, unit, message);
        self.with_bar(|b| *b = Some((bar, std::time::Instant::now())));
    }

    fn steps(&self, k: u64, n: u64) {
        self.with_bar(|b| {
            if let Some((bar, _)) = b {
                bar.add(k, n)
            }
        });
    }

    fn steps_finished(&self) {
        self.end_bar();
    }
}

impl overturn::studies::paper::PaperObserver for Progress {
    fn step_started(&self, i: usize, n: usize, _line: &str) {
        self.message(format!("step {}/{}", i + 1, n));
    }

    fn step_finished(&self, i: usize, n: usize, line: &str, seconds: f64) {
        self.set(i as u64 + 1);
        self.log(&format!("[{}/{n}] {seconds:.1} s  {line}", i + 1));
    }
}

/// The progress of `overturn sampling-study`: one bar per ensemble of a cell.
pub(crate) struct StudyDisplay {
    quiet: bool,
    bar: std::sync::Mutex<Option<Progress>>,
}

impl StudyDisplay {
    pub(crate) fn new(quiet: bool) -> Self {
        StudyDisplay {
            quiet,
            bar: std::sync::Mutex::new(None),
        }
    }

    /// Ends the last bar.
    pub(crate) fn finish(&self) {
        if let Some(b) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).take() {
            b.finish();
        }
    }
}

impl overturn::studies::CellObserver for StudyDisplay {
    fn start(&self, cell: &str, samples: usize) {
        self.finish();
        let bar = Progress::new(samples as u64, self.quiet, "samples", cell);
        *self.bar.lock().unwrap_or_else(|e| e.into_inner()) = Some(bar);
    }

    fn progress(&self, done: usize) {
        if let Some(b) = &*self.bar.lock().unwrap_or_else(|e| e.into_inner()) {
            b.set(done as u64);
        }
    }

    fn kept(&self, cell: &str) {
        if crate::cli::speaks(self.quiet) {
            outln!("{cell}: kept from the table");
        }
    }
}

/// The steps of a study, a line each on standard error: its number, the time so far, its
/// state and its command line.
pub(crate) struct StepLines {
    quiet: bool,
    clock: std::time::Instant,
}

impl StepLines {
    /// The lines (none with `quiet`).
    pub(crate) fn new(quiet: bool) -> Self {
        StepLines {
            quiet,
            clock: std::time::Instant::now(),
        }
    }
}

impl overturn::studies::StepObserver for StepLines {
    fn step(&self, i: usize, n: usize, line: &str, st: overturn::studies::State) {
        use overturn::studies::State;
        if crate::cli::speaks(self.quiet) {
            eprintln!(
                "[{}/{n}, {:.0} s] {}: {line}",
                i + 1,
                self.clock.elapsed().as_secs_f64(),
                match st {
                    State::Done => "done",
                    State::Interrupted => "resuming",
                    State::Fresh => "running",
                }
            );
        }
    }
}

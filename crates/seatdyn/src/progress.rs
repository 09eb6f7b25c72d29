//! One progress display for every long job, on stderr: on a terminal an indicatif bar
//! with the stage, the count and the estimated time left, shown once the stage has run
//! for a second; otherwise (a log file, a pipe, CI) a plain line at most every five
//! seconds and at the end. `--quiet` ([`set_quiet`]) silences both.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

static QUIET: AtomicBool = AtomicBool::new(false);

/// Silences every progress display of this process (`--quiet`).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// Whether progress is silenced.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// Seconds as a person reads them: `42 s`, `3 min 20 s`, `1 h 05 min`.
pub fn human(secs: f64) -> String {
    let s = secs.max(0.0).round() as u64;
    match s {
        0..=59 => format!("{s} s"),
        60..=3599 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, s / 60 % 60),
    }
}

/// The progress of one stage of a job: `total` steps of `unit` (`cases`, `generations`,
/// `s simulated`).
pub struct Stage {
    name: String,
    unit: String,
    total: u64,
    started: Instant,
    bar: Option<ProgressBar>,
    /// Plain lines: when the last was printed, and the count then.
    plain: Option<Mutex<(Instant, u64)>>,
    shown: AtomicBool,
}

impl Stage {
    /// Starts a stage. Nothing is drawn in its first second.
    pub fn new(name: &str, total: u64, unit: &str) -> Stage {
        let (bar, plain) = if quiet() {
            (None, None)
        } else if std::io::stderr().is_terminal() {
            let b = ProgressBar::with_draw_target(Some(total.max(1)), ProgressDrawTarget::hidden());
            let style = ProgressStyle::with_template(&format!(
                "{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, about {{eta}} left {{msg}}"
            ))
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            b.set_style(style.progress_chars("=> "));
            b.set_prefix(name.to_string());
            (Some(b), None)
        } else {
            (None, Some(Mutex::new((Instant::now(), 0))))
        };
        Stage {
            name: name.to_string(),
            unit: unit.to_string(),
            total: total.max(1),
            started: Instant::now(),
            bar,
            plain,
            shown: AtomicBool::new(false),
        }
    }

    /// Sets the count done (and a note: the best objective, the case).
    pub fn set(&self, done: u64, note: &str) {
        let elapsed = self.started.elapsed();
        if let Some(b) = &self.bar {
            if !self.shown.load(Ordering::Relaxed) && elapsed > Duration::from_secs(1) {
                b.set_draw_target(ProgressDrawTarget::stderr_with_hz(4));
                self.shown.store(true, Ordering::Relaxed);
            }
            b.set_position(done);
            b.set_message(note.to_string());
        }
        if let Some(p) = &self.plain {
            let mut last = p.lock().unwrap_or_else(|e| e.into_inner());
            if last.0.elapsed() >= Duration::from_secs(5) && done > last.1 {
                *last = (Instant::now(), done);
                eprintln!("{}", self.line(done, note));
            }
        }
    }

    /// Prints a line of the job's log above the bar (plain when not a terminal;
    /// nothing with `--quiet`).
    pub fn println(&self, line: &str) {
        match &self.bar {
            Some(b) => b.println(line),
            None if !quiet() => eprintln!("{line}"),
            None => {}
        }
    }

    /// The plain line for `done` steps.
    fn line(&self, done: u64, note: &str) -> String {
        let t = self.started.elapsed().as_secs_f64();
        let left = if done > 0 && done < self.total {
            format!(", about {} left", human(t * (self.total - done) as f64 / done as f64))
        } else {
            String::new()
        };
        let note = if note.is_empty() { String::new() } else { format!(" ({note})") };
        format!("{}: {done}/{} {}, {}{left}{note}", self.name, self.total, self.unit, human(t))
    }

    /// Ends the stage: clears the bar; a plain line says it finished when the stage
    /// took longer than a second.
    pub fn finish(&self, note: &str) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
        if self.plain.is_some() && self.started.elapsed() > Duration::from_secs(1) {
            eprintln!("{}", self.line(self.total, note));
        }
    }
}

impl Drop for Stage {
    fn drop(&mut self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// A system whose integration reports its progress to a [`Stage`] counting forcing
/// periods: `base` periods done before this integration began, plus the simulated time
/// over `period`. Everything else is the wrapped system's (the integrators see the same
/// equations, events and switches).
pub struct Clocked<'a, S> {
    pub sys: &'a mut S,
    stage: &'a Stage,
    base: u64,
    period: f64,
    /// The last whole period reported (rhs is evaluated many times per step).
    reported: std::cell::Cell<u64>,
}

impl<'a, S> Clocked<'a, S> {
    pub fn new(sys: &'a mut S, stage: &'a Stage, base: u64, period: f64) -> Self {
        Clocked { sys, stage, base, period, reported: std::cell::Cell::new(base) }
    }
}

impl<S: seatdyn_solve::OdeSystem> seatdyn_solve::OdeSystem for Clocked<'_, S> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let done = self.base + (t / self.period).max(0.0) as u64;
        if done > self.reported.get() {
            self.reported.set(done);
            self.stage.set(done, &format!("t = {t:.1} s"));
        }
        self.sys.rhs(t, y, dydt)
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) {
        self.sys.jacobian(t, y, jac)
    }
    fn n_events(&self) -> usize {
        self.sys.n_events()
    }
    fn events(&self, t: f64, y: &[f64], g: &mut [f64]) {
        self.sys.events(t, y, g)
    }
    fn event_direction(&self, i: usize) -> seatdyn_solve::Direction {
        self.sys.event_direction(i)
    }
}

impl<S: seatdyn_solve::Switching> seatdyn_solve::Switching for Clocked<'_, S> {
    fn on_event(&mut self, index: usize, t: f64, y: &mut [f64]) {
        self.sys.on_event(index, t, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_as_people_say_them() {
        assert_eq!(human(0.4), "0 s");
        assert_eq!(human(42.0), "42 s");
        assert_eq!(human(200.0), "3 min 20 s");
        assert_eq!(human(3900.0), "1 h 05 min");
    }

    /// The time left is the elapsed time scaled by the steps left over the steps done.
    #[test]
    fn plain_lines_estimate_the_time_left() {
        let s = Stage::new("identify", 10, "generations");
        let line = s.line(5, "best 1e-3");
        assert!(line.starts_with("identify: 5/10 generations, 0 s"), "{line}");
        assert!(line.ends_with("(best 1e-3)"), "{line}");
        assert!(!s.line(10, "").contains("left"));
    }

    /// A damped oscillator, x'' + 0.2 x' + x = cos t, with an event at x = 0.
    struct Oscillator;
    impl seatdyn_solve::OdeSystem for Oscillator {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = y[1];
            d[1] = t.cos() - 0.2 * y[1] - y[0];
        }
        fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) {
            j.copy_from_slice(&[0.0, 1.0, -1.0, -0.2]);
        }
        fn n_events(&self) -> usize {
            1
        }
        fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
            g[0] = y[0];
        }
    }
    impl seatdyn_solve::Switching for Oscillator {}

    /// Reference: the same integration without the wrapper. Reporting progress changes
    /// nothing the integrator computes: the end state and the step counts are bit for
    /// bit the same.
    #[test]
    fn a_clocked_system_integrates_as_the_system() {
        use seatdyn_solve::{integrate_switching, Method, Options, Stats, Switching};
        fn run<S: Switching>(sys: &mut S) -> (Vec<f64>, u64, u64) {
            let (mut t, mut y, mut h, mut stats) = (0.0, vec![1.0, 0.0], 0.0, Stats::default());
            let end = 20.0 * std::f64::consts::TAU;
            integrate_switching(
                sys,
                Method::Dopri5,
                &mut t,
                &mut y,
                end,
                &Options::default(),
                &mut h,
                &mut stats,
                |_, _| {},
            )
            .unwrap();
            (y, stats.steps_accepted, stats.rhs_evals)
        }
        let stage = Stage::new("test", 20, "periods");
        let period = std::f64::consts::TAU;
        assert_eq!(run(&mut Clocked::new(&mut Oscillator, &stage, 0, period)), run(&mut Oscillator));
    }
}

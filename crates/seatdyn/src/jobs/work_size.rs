//! The size of a long dynamics job, checked before it starts: a count of forcing
//! periods to integrate and of values to keep in memory. An absurd size (a typing
//! slip such as a hundred million parameter values) is refused with its estimate
//! instead of starting days of work or exhausting memory; a large but sane one runs,
//! announced with its estimate (a note before it starts), and its progress shows the
//! count.

use super::{bad, Failure};
use seatdyn_dynamics::poincare::{stroboscopic, Integration};
use seatdyn_model::System;

/// The most forcing periods one command integrates: 1e8, about a day at the
/// 1 ms a period that a stiff seat model under radau5 takes (a Lyapunov run of
/// 1e7 periods takes about a quarter of an hour on a seat model).
pub const MAX_FORCING_PERIODS: f64 = 1e8;

/// The most section or time-history values one command keeps: 2.5e8 values, 2 GB
/// of f64.
pub const MAX_STORED_VALUES: f64 = 2.5e8;

/// Work from this many forcing periods on is announced with its estimate before it
/// starts (a million periods: a quarter of an hour at 1 ms a period).
pub const ANNOUNCED_PERIODS: f64 = 1e6;

/// What a dynamics job is about to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkSize {
    /// Forcing periods integrated, all runs together.
    pub periods: f64,
    /// Values kept in memory (sections and time histories).
    pub stored: f64,
}

impl WorkSize {
    /// Whether the work is within [`MAX_FORCING_PERIODS`] and [`MAX_STORED_VALUES`].
    pub fn is_sane(&self) -> bool {
        self.periods.is_finite()
            && self.stored.is_finite()
            && self.periods <= MAX_FORCING_PERIODS
            && self.stored <= MAX_STORED_VALUES
    }

    /// Refuses an absurd size, naming `what` (the job and its counts) and the
    /// estimate: the forcing periods, the time they would take at the seconds per
    /// period that `measure` gives (`None`: not measured) and the memory. A sane size
    /// of [`ANNOUNCED_PERIODS`] or more is announced with the same estimate (a
    /// [`crate::progress::note`]); `measure` is called only to refuse or to announce.
    pub fn check(&self, what: &str, measure: impl FnOnce() -> Option<f64>) -> Result<(), Failure> {
        if self.is_sane() {
            if self.periods >= ANNOUNCED_PERIODS {
                crate::progress::note(&format!("{what}: {}", self.estimate(measure())));
            }
            return Ok(());
        }
        Err(bad(format!(
            "{what}: {}; the limits are {:.0e} periods and {:.1e} values kept: ask for fewer",
            self.estimate(measure()),
            MAX_FORCING_PERIODS,
            MAX_STORED_VALUES,
        )))
    }

    /// The forcing periods, the time they take at `seconds_per_period` (s, as
    /// measured on the model) and the memory the values kept take.
    pub fn estimate(&self, seconds_per_period: Option<f64>) -> String {
        let time = match seconds_per_period {
            Some(s) if s > 0.0 => format!(
                ", about {} at the {:.3} ms a forcing period measured on this model",
                duration_words(s * self.periods),
                s * 1e3
            ),
            _ => String::new(),
        };
        let memory = if self.stored >= 1e6 {
            format!(", keeping {:.3e} values ({})", self.stored, bytes_words(self.stored * 8.0))
        } else {
            String::new()
        };
        format!("{:.3e} forcing periods to integrate{time}{memory}", self.periods)
    }
}

/// The wall time of one forcing period of `sys` from `y0`, s: two periods integrated
/// once, with the job's integration settings, on a copy of the system.
pub fn seconds_per_period(sys: &System, y0: &[f64], period: f64, int: &Integration) -> Option<f64> {
    let mut probe = sys.clone();
    let started = std::time::Instant::now();
    stroboscopic(&mut probe, 0.0, y0, period, 0, 3, 0.0, int).ok()?;
    Some(started.elapsed().as_secs_f64() / 2.0)
}

/// A duration in the largest unit that keeps it above 1 (s, min, h, days, years).
fn duration_words(s: f64) -> String {
    const UNITS: [(f64, &str); 5] =
        [(365.25 * 86400.0, "years"), (86400.0, "days"), (3600.0, "h"), (60.0, "min"), (1.0, "s")];
    UNITS
        .iter()
        .find(|(u, _)| s >= *u)
        .map(|(u, name)| format!("{:.3} {name}", s / u))
        .unwrap_or_else(|| format!("{s:.3} s"))
}

/// A size in bytes in GB or TB.
fn bytes_words(b: f64) -> String {
    if b >= 1e12 {
        format!("{:.3} TB", b / 1e12)
    } else {
        format!("{:.3} GB", b / 1e9)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The limits themselves pass; one period or value more is refused, and so is a
    /// count that overflowed to infinity.
    #[test]
    fn limits_are_inclusive_and_infinity_is_refused() {
        assert!(WorkSize { periods: MAX_FORCING_PERIODS, stored: MAX_STORED_VALUES }.is_sane());
        assert!(!WorkSize { periods: MAX_FORCING_PERIODS * 1.000001, stored: 0.0 }.is_sane());
        assert!(!WorkSize { periods: 1.0, stored: MAX_STORED_VALUES * 1.000001 }.is_sane());
        assert!(!WorkSize { periods: f64::INFINITY, stored: 0.0 }.is_sane());
        let e = WorkSize { periods: 4e10, stored: 1e10 }.check("bifurcation", || Some(1e-4)).unwrap_err();
        // 4e10 periods at 0.1 ms = 4e6 s = 46.3 days; 1e10 values of 8 bytes = 80 GB.
        assert!(e.message.contains("46.296 days"), "{}", e.message);
        assert!(e.message.contains("80.000 GB"), "{}", e.message);
        assert!(!e.message.contains("--"), "no command-line flag: {}", e.message);
    }

    /// A large but sane size runs, with the estimate its announcement gives:
    /// 2e6 periods at 1 ms = 2000 s = 33.3 min; 3e6 values of 8 bytes = 24 MB (0.024 GB).
    #[test]
    fn a_large_sane_size_runs_with_its_estimate() {
        let w = WorkSize { periods: 2e6, stored: 3e6 };
        assert!(w.periods >= ANNOUNCED_PERIODS && w.is_sane());
        let mut measured = false;
        assert!(w
            .check("lyapunov", || {
                measured = true;
                Some(1e-3)
            })
            .is_ok());
        assert!(measured, "a large size is measured for its announcement");
        let e = w.estimate(Some(1e-3));
        assert!(e.contains("2.000e6 forcing periods") && e.contains("33.333 min") && e.contains("0.024 GB"), "{e}");
        // A small one is neither measured nor announced.
        let small = WorkSize { periods: 1e3, stored: 10.0 };
        assert!(small.check("poincare", || panic!("measured a small job")).is_ok());
    }

    #[test]
    fn durations_pick_the_largest_unit_above_one() {
        assert_eq!(duration_words(90.0), "1.500 min");
        assert_eq!(duration_words(7200.0), "2.000 h");
        assert_eq!(duration_words(0.5), "0.500 s");
    }
}

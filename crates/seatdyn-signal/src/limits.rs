//! Resource limits: how much memory a single run may plan to use before it is refused
//! with a message, instead of being killed by the operating system half way.
//!
//! The budget is 4 GB unless the environment variable `SEATDYN_MAX_MEMORY_GB` gives
//! another (a positive number of gigabytes, 1e9 bytes).

/// The default memory budget, bytes.
pub const DEFAULT_BYTES: f64 = 4e9;

/// The memory budget, bytes.
pub fn memory_budget() -> f64 {
    std::env::var("SEATDYN_MAX_MEMORY_GB")
        .ok()
        .and_then(|s| s.trim().parse::<f64>().ok())
        .filter(|g| g.is_finite() && *g > 0.0)
        .map_or(DEFAULT_BYTES, |g| g * 1e9)
}

/// `Err(message)` when `bytes` exceed the budget; `what` says what would need them.
pub fn check_memory(bytes: f64, what: &str) -> Result<(), String> {
    let budget = memory_budget();
    if bytes.is_nan() || bytes > budget {
        return Err(format!(
            "{what} would need {:.3e} GB of memory, over the {:.3e} GB limit (set SEATDYN_MAX_MEMORY_GB to raise it)",
            bytes / 1e9,
            budget / 1e9
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_what_exceeds_the_budget() {
        assert!(check_memory(1e6, "a small run").is_ok());
        let e = check_memory(1e12, "a sweep of 1e7 s").unwrap_err();
        assert!(e.contains("a sweep of 1e7 s") && e.contains("SEATDYN_MAX_MEMORY_GB"), "{e}");
        assert!(check_memory(f64::INFINITY, "x").is_err() && check_memory(f64::NAN, "x").is_err());
    }
}

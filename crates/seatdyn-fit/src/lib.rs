//! Model parameters fitted to measured records, built on the `seatdyn` library:
//! [`records`] (the `[[records]]` of an identification or validation file, from CSV
//! files or tables in memory), [`objective`] (time-domain, PSD and transmissibility
//! misfits), [`identify`] (the fit with any of `seatdyn-identify`'s optimizers, its
//! checkpoint and resume, and the identifiability report) and [`validate`] (fitted
//! parameters run on held-out records).

mod identifiability_report;
pub mod identify;
pub mod objective;
pub mod records;
pub mod validate;

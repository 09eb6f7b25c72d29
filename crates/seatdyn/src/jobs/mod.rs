//! Jobs: what each command of the `seatdyn` binary does, one module each, as library
//! functions that the command line and the Python module both call. A job reads its
//! inputs, computes through the library, writes its result folder and returns the text
//! the command prints on stdout; it prints nothing itself (progress goes to stderr). The
//! option structs are plain data; the command line's flags, help texts and parsing live
//! in `seatdyn-cli`, which mirrors each struct.

pub mod comfort;
pub mod continuation;
pub mod cosim;
pub mod cushion;
pub mod dynamics;
pub mod fmu;
pub mod frf;
pub mod inspect;
pub mod simulate;
pub mod spectrum;
pub mod work_size;

pub use crate::failure::{bad, bad_argument, failed, Failure};
pub use crate::findings::Findings;
pub use crate::inputs::{apply_params, apply_set, load, parse_set, read_source};

/// A sampling rate for a message: at ten significant digits, so that the rate of a time
/// column written with rounded times (1 / 0.01 = 100.00000000000001) reads as 100.
pub fn rate(fs: f64) -> String {
    format!("{:.9e}", fs).parse::<f64>().map_or_else(|_| fs.to_string(), |v| v.to_string())
}

//! Result files: written to a temporary file in the destination folder and renamed
//! into place, so an interrupted run never leaves a half-written result.

use seatdyn_model::simulate::Output;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically (temp file + rename in the same folder).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp: PathBuf = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// The time series as CSV: `t`, then every channel.
pub fn timeseries_csv(out: &Output) -> String {
    let w = out.names.len();
    let mut s = String::with_capacity(out.data.len() * 24);
    s.push('t');
    for n in &out.names {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    // ryu: shortest round-trip formatting, several times faster than `{}` for floats.
    let mut buf = ryu::Buffer::new();
    for k in 0..out.n_samples() {
        s.push_str(buf.format(k as f64 / out.fs));
        for c in 0..w {
            s.push(',');
            s.push_str(buf.format(out.data[k * w + c]));
        }
        s.push('\n');
    }
    s
}

/// r.m.s., peak (largest absolute value) and crest factor of a channel.
pub fn channel_stats(x: &[f64]) -> (f64, f64, f64) {
    if x.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    let peak = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let crest = if rms > 0.0 { peak / rms } else { 0.0 };
    (rms, peak, crest)
}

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

/// The time series as CSV: `t`, then every channel. The header is written by the
/// `csv` crate, so a channel name with a comma or a quote is quoted as RFC 4180 says
/// (and read back by `records::load_raw`); the numbers are shortest round-trip floats.
pub fn timeseries_csv(out: &Output) -> String {
    let w = out.names.len();
    let mut s = String::with_capacity(out.data.len() * 24);
    let mut header = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(vec![]);
    header.write_record(std::iter::once("t").chain(out.names.iter().map(String::as_str))).expect("an in-memory write");
    s.push_str(&String::from_utf8_lossy(&header.into_inner().expect("an in-memory write")));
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

#[cfg(test)]
mod tests {
    use super::*;
    use seatdyn_model::records::load_raw;

    /// Reference: RFC 4180 quoting, read back by the record reader: channel names with
    /// a comma and a quote survive the round trip, and so do the values.
    #[test]
    fn names_with_commas_and_quotes_round_trip() {
        let out = Output {
            names: vec!["seat, left.a".into(), "say \"hi\".x".into()],
            data: vec![1.5, -2.0, 0.25, 3.0],
            fs: 4.0,
            stats: Default::default(),
            method: seatdyn_solve::Method::Dopri5,
        };
        let text = timeseries_csv(&out);
        assert!(text.starts_with("t,\"seat, left.a\",\"say \"\"hi\"\".x\"\n"), "{text}");
        let p = std::env::temp_dir().join(format!("seatdyn-ts-{}.csv", std::process::id()));
        std::fs::write(&p, &text).unwrap();
        let cols = load_raw(&p, &["t", "seat, left.a", "say \"hi\".x"]).unwrap();
        assert_eq!(cols, vec![vec![0.0, 0.25], vec![1.5, 0.25], vec![-2.0, 3.0]]);
    }
}

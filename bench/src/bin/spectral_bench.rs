//! Timings of the signal kernels, printed as `name seconds`: Welch on 2^24 samples with
//! nperseg 4096 (compared with scipy.signal.welch by bench/run.sh), and Wk weighting plus
//! VDV of one hour at 1 kHz (FFT and filter methods). Best of three runs each.

use seatdyn_signal::comfort::figures;
use seatdyn_signal::spectral::{welch, WelchConfig};
use seatdyn_signal::weighting::Weighting;
use std::time::Instant;

/// Deterministic test signal: two sines and a 64-bit LCG noise (as the scipy script).
fn signal(n: usize, fs: f64) -> Vec<f64> {
    let mut s: u64 = 12345;
    (0..n)
        .map(|k| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let e = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let t = k as f64 / fs;
            (2.0 * std::f64::consts::PI * 3.0 * t).sin() + 0.3 * (2.0 * std::f64::consts::PI * 17.5 * t).sin() + e
        })
        .collect()
}

fn best_of<T>(f: impl Fn() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..3 {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(r);
    }
    (best, out.expect("ran"))
}

fn main() {
    let x = signal(1 << 24, 1000.0);
    let cfg = WelchConfig { nperseg: Some(4096), ..WelchConfig::new(1000.0) };
    let (t, s) = best_of(|| welch(&x, &cfg).expect("welch"));
    println!("welch_2^24_nperseg4096 {t:.4}  (segments {}, checksum {:.6e})", s.segments, s.p.iter().sum::<f64>());

    let hour = signal(3_600_000, 1000.0);
    let (t, g) = best_of(|| figures(&Weighting::Wk.apply_fft(&hour, 1000.0), 1000.0, 1.0));
    println!("wk_fft_plus_vdv_1h_1kHz {t:.4}  (a_w {:.6}, VDV {:.6})", g.aw, g.vdv);
    let filt = Weighting::Wk.filter(1000.0).expect("filter");
    let (t, g) = best_of(|| figures(&filt.apply(&hour), 1000.0, 1.0));
    println!("wk_filter_plus_vdv_1h_1kHz {t:.4}  (a_w {:.6}, VDV {:.6})", g.aw, g.vdv);
}

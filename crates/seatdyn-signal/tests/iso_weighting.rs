//! Frequency weightings against the published tables, and the time-domain filters
//! against the exact weighting.

use seatdyn_signal::weighting::{filter_error, Weighting};

/// ISO 2631-1:1997 Tables 3 and 4: |W| x 1000 at the nominal one-third-octave
/// frequencies (the convention used here: the frequency evaluated is the nominal label,
/// e.g. 1.25 Hz, not the exact centre 10^(1/10)). Values as transcribed in public code;
/// two evident transcription slips of that copy are corrected, each breaking the
/// smooth run of its column: Wd at 10 Hz printed as 212 (the run is 253, 202, 161) and
/// Wj at 4 Hz printed as 528 (the run is 524, 628, 793).
const F: [f64; 30] = [
    0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0,
    12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0,
];
const WK: [f64; 30] = [
    31.2, 48.6, 79.0, 121.0, 182.0, 263.0, 352.0, 418.0, 459.0, 477.0, 482.0, 484.0, 494.0, 531.0, 631.0, 804.0, 967.0,
    1039.0, 1054.0, 1036.0, 988.0, 902.0, 768.0, 636.0, 513.0, 405.0, 314.0, 246.0, 186.0, 132.0,
];
const WD: [f64; 30] = [
    62.4, 97.3, 158.0, 243.0, 365.0, 530.0, 713.0, 853.0, 944.0, 992.0, 1011.0, 1008.0, 968.0, 890.0, 776.0, 642.0,
    512.0, 409.0, 323.0, 253.0, 202.0, 161.0, 125.0, 100.0, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1,
];
const WC: [f64; 30] = [
    62.4, 97.2, 158.0, 243.0, 364.0, 527.0, 708.0, 843.0, 929.0, 972.0, 991.0, 1000.0, 1007.0, 1012.0, 1017.0, 1022.0,
    1024.0, 1013.0, 974.0, 891.0, 776.0, 647.0, 512.0, 409.0, 325.0, 256.0, 199.0, 156.0, 118.0, 84.4,
];
const WE: [f64; 30] = [
    62.5, 97.5, 159.0, 245.0, 368.0, 536.0, 723.0, 862.0, 939.0, 941.0, 880.0, 772.0, 632.0, 512.0, 409.0, 323.0,
    253.0, 202.0, 160.0, 125.0, 100.0, 80.1, 62.5, 50.0, 39.9, 31.6, 24.7, 19.4, 14.8, 10.5,
];
const WJ: [f64; 30] = [
    31.0, 48.3, 78.5, 120.0, 181.0, 262.0, 351.0, 417.0, 458.0, 478.0, 484.0, 485.0, 483.0, 482.0, 489.0, 524.0, 628.0,
    793.0, 946.0, 1017.0, 1030.0, 1026.0, 1018.0, 1012.0, 1007.0, 1001.0, 991.0, 972.0, 931.0, 843.0,
];
const FF: [f64; 24] = [
    0.02, 0.025, 0.0315, 0.04, 0.05, 0.063, 0.08, 0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25,
    1.6, 2.0, 2.5, 3.15, 4.0,
];
const WF: [f64; 24] = [
    24.2, 37.7, 59.7, 97.1, 157.0, 267.0, 461.0, 695.0, 895.0, 1006.0, 992.0, 854.0, 619.0, 384.0, 224.0, 116.0, 53.0,
    23.5, 9.98, 3.77, 1.55, 0.64, 0.25, 0.097,
];

/// The last printed digit of a table value (three significant figures, or two for the
/// smallest Wf entries).
fn unit(v: f64, sig: i32) -> f64 {
    10f64.powf(v.abs().log10().floor() - (sig - 1) as f64)
}

/// Agreement to the tables' precision: within one unit of the last printed digit (the
/// 1997 table's own rounding sits up to 0.7 units off at two Wk entries, 1.25 and 16 Hz).
#[test]
fn weightings_match_iso_2631_tables() {
    let cases: [(Weighting, &[f64], &[f64]); 6] = [
        (Weighting::Wk, &F, &WK),
        (Weighting::Wd, &F, &WD),
        (Weighting::Wc, &F, &WC),
        (Weighting::We, &F, &WE),
        (Weighting::Wj, &F, &WJ),
        (Weighting::Wf, &FF, &WF),
    ];
    for (w, freqs, table) in cases {
        for (f, v) in freqs.iter().zip(table) {
            let sig = if *v < 1.0 { 2 } else { 3 };
            let ours = 1000.0 * w.magnitude(*f);
            assert!((ours - v).abs() <= unit(*v, sig), "{} at {f} Hz: {ours:.4} vs table {v}", w.name());
        }
    }
}

/// The pre-warped bilinear filters against the analog weighting. The remaining
/// magnitude error over 0.5-80 Hz (0.02-4 Hz for Wf) is what `comfort --method filter`
/// states; it falls as (f / fs)^2, as a bilinear design must, and is below 1.4 % at
/// 1 kHz, 0.35 % at 2 kHz. Over the 0.5-20 Hz band that carries seat vibration it stays
/// below 1 % at 400 Hz sampling.
#[test]
fn time_domain_filters_track_the_exact_weighting() {
    for w in Weighting::ALL {
        let (lo, hi) = if w == Weighting::Wf { (0.02, 4.0) } else { (0.5, 80.0) };
        let e1 = filter_error(w, 1000.0, lo, hi).unwrap();
        let e2 = filter_error(w, 2000.0, lo, hi).unwrap();
        assert!(e1 < 0.014 && e2 < 0.0035, "{}: {:.3} % at 1 kHz, {:.3} % at 2 kHz", w.name(), 100.0 * e1, 100.0 * e2);
        // Second-order convergence: doubling fs divides the error by about 4.
        let ratio = e1 / e2;
        assert!(ratio > 3.5 && ratio < 4.5, "{}: error ratio {ratio}", w.name());
        let low = filter_error(w, 400.0, lo, hi.min(20.0)).unwrap();
        assert!(low < 0.01, "{} at 400 Hz over {lo}-20 Hz: {:.3} %", w.name(), 100.0 * low);
    }
    // A corner at or above Nyquist gives no filter rather than a wrong one.
    assert!(Weighting::Wk.filter(150.0).is_none());
}

/// The filter applied to a sinusoid gives the amplitude its own response predicts.
#[test]
fn filter_response_matches_its_action() {
    let fs = 1000.0;
    let filt = Weighting::Wk.filter(fs).unwrap();
    for f in [1.0, 5.0, 31.5] {
        let n = (fs * 30.0) as usize;
        let x: Vec<f64> = (0..n).map(|k| (2.0 * std::f64::consts::PI * f * k as f64 / fs).sin()).collect();
        let y = filt.apply(&x);
        let tail = &y[n / 2..];
        let rms = (tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64).sqrt();
        let want = filt.response(f).norm() / 2f64.sqrt();
        assert!((rms - want).abs() < 2e-3 * want, "{f} Hz: {rms} vs {want}");
    }
}

/// Reference: a sinusoid of amplitude A at f weighted in the frequency domain has the
/// r.m.s. |W(f)| A / sqrt 2 (whole number of cycles, steady part).
#[test]
fn frequency_domain_weighting_of_a_sine() {
    let fs = 1000.0;
    for f in [0.5, 2.0, 6.3, 16.0, 40.0] {
        let n = (fs * 40.0) as usize;
        let x: Vec<f64> = (0..n).map(|k| 2.0 * (2.0 * std::f64::consts::PI * f * k as f64 / fs).sin()).collect();
        let y = Weighting::Wk.apply_fft(&x, fs);
        let mid = &y[n / 4..3 * n / 4];
        let rms = (mid.iter().map(|v| v * v).sum::<f64>() / mid.len() as f64).sqrt();
        let want = Weighting::Wk.magnitude(f) * 2.0 / 2f64.sqrt();
        assert!((rms - want).abs() < 2e-3 * want, "{f} Hz: {rms} vs {want}");
    }
}

//! welch, csd and coherence against scipy.signal (fixtures written by
//! tests/fixtures/scipy_spectral.py, which `.ci/run` re-checks against the installed
//! scipy). Agreement is measured as max |ours - scipy| / max |scipy| per array.

use seatdyn_signal::spectral::{coherence, csd, welch, Detrend, Scaling, WelchConfig, Window};
use serde_json::Value;

/// The fixture's deterministic signals, rebuilt exactly as the script builds them.
fn lcg_noise(seed: u64, n: usize) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

fn signals(c: &Value) -> (Vec<f64>, Vec<f64>) {
    let n = c["n"].as_u64().unwrap() as usize;
    let fs = c["fs"].as_f64().unwrap();
    let (f1, f2) = (c["f1"].as_f64().unwrap(), c["f2"].as_f64().unwrap());
    let seed = c["seed"].as_u64().unwrap();
    let (e1, e2) = (lcg_noise(seed, n), lcg_noise(seed + 1, n));
    let pi = std::f64::consts::PI;
    let x: Vec<f64> = (0..n)
        .map(|k| (2.0 * pi * f1 * k as f64 / fs).sin() + 0.3 * (2.0 * pi * f2 * k as f64 / fs + 0.7).sin() + e1[k])
        .collect();
    let y = (0..n)
        .map(|k| {
            let mut v = 0.8 * x[k];
            if k >= 1 {
                v += -0.5 * x[k - 1];
            }
            if k >= 3 {
                v += 0.2 * x[k - 3];
            }
            v + 0.1 * e2[k]
        })
        .collect();
    (x, y)
}

fn config(c: &Value) -> WelchConfig {
    let opt = |k: &str| c[k].as_u64().map(|v| v as usize);
    WelchConfig {
        fs: c["fs"].as_f64().unwrap(),
        window: Window::from_name(c["window"].as_str().unwrap()).unwrap(),
        nperseg: opt("nperseg"),
        noverlap: opt("noverlap"),
        nfft: opt("nfft"),
        detrend: match c["detrend"].as_str().unwrap() {
            "constant" => Detrend::Constant,
            "linear" => Detrend::Linear,
            _ => Detrend::None,
        },
        scaling: if c["scaling"] == "spectrum" { Scaling::Spectrum } else { Scaling::Density },
    }
}

fn rel(ours: &[f64], theirs: &Value) -> f64 {
    let t: Vec<f64> = theirs.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert_eq!(ours.len(), t.len(), "length");
    let scale = t.iter().fold(1e-300f64, |a, v| a.max(v.abs()));
    ours.iter().zip(&t).fold(0.0f64, |a, (o, s)| a.max((o - s).abs())) / scale
}

#[test]
fn welch_csd_coherence_match_scipy() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/scipy_spectral.json");
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    assert!(cases.len() >= 5);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let (x, y) = signals(c);
        let cfg = config(c);
        let pxx = welch(&x, &cfg).unwrap();
        let pyy = welch(&y, &cfg).unwrap();
        let pxy = csd(&x, &y, &cfg).unwrap();
        // scipy's coherence always uses density scaling (it cancels).
        let coh = coherence(&x, &y, &WelchConfig { scaling: Scaling::Density, ..cfg.clone() }).unwrap();
        let re: Vec<f64> = pxy.p.iter().map(|c| c.re).collect();
        let im: Vec<f64> = pxy.p.iter().map(|c| c.im).collect();
        for (what, err) in [
            ("f", rel(&pxx.f, &c["f"])),
            ("welch(x)", rel(&pxx.p, &c["pxx"])),
            ("welch(y)", rel(&pyy.p, &c["pyy"])),
            ("csd re", rel(&re, &c["pxy_re"])),
            ("csd im", rel(&im, &c["pxy_im"])),
            ("coherence", rel(&coh.p, &c["coh"])),
        ] {
            assert!(err < 1e-10, "{name}: {what} differs from scipy by {err:e}");
        }
    }
}

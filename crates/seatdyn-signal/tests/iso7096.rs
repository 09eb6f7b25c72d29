//! The ISO 7096 EM1-EM9 generator: each class's target r.m.s. within 2 % and the Welch
//! PSD of the generated signal (Hann, one 20.48 s period per segment, 50 % overlap,
//! 0.049 Hz resolution) inside the +-10 % tolerance band (10 % of the target PSD's
//! maximum, ISO 7096) at every frequency from 0.5 to 20 Hz.

use seatdyn_signal::spectral::{welch, WelchConfig};
use seatdyn_signal::standard::{shaped_multisine, Iso7096};

#[test]
fn em_classes_hit_rms_and_stay_in_the_tolerance_band() {
    let (fs, duration, period) = (100.0, 204.8, 20.48);
    for n in 1..=9 {
        let class = Iso7096(n);
        let (gen_psd, lambda) = class.generation_psd(0.1, 40.0);
        assert!(lambda.abs() < 0.9, "{}: adjustment {lambda}", class.name());
        let x = shaped_multisine(&gen_psd, 0.1, 40.0, Some(class.target_rms()), period, duration, fs, 7 + n as u64);
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        assert!((rms - class.target_rms()).abs() < 0.02 * class.target_rms(), "{}: r.m.s. {rms}", class.name());
        let s = welch(&x, &WelchConfig { nperseg: Some(2048), ..WelchConfig::new(fs) }).unwrap();
        let peak = s.f.iter().map(|&f| class.psd(f)).fold(0.0, f64::max);
        for (f, p) in s.f.iter().zip(&s.p) {
            if (0.5..=20.0).contains(f) {
                let dev = (p - class.psd(*f)).abs();
                assert!(
                    dev <= 0.1 * peak,
                    "{} at {f:.3} Hz: PSD {p:.4} vs target {:.4} (band {:.4})",
                    class.name(),
                    class.psd(*f),
                    0.1 * peak
                );
            }
        }
    }
}

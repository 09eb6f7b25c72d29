//! `seatdyn study full-seat` on a coarse cushion and a short run (the bundled file runs
//! 60 s on the 4 608-element cushion; this test keeps its structure). The suspension
//! goes out as an FMU and back through the importer, so the FMU binary of this build
//! is needed: cargo builds it beside this test. Reference for the numbers: below its
//! resonance (about 3 Hz) the seat follows the floor, |T| = 1 / |1 - (f/f_n)^2| of a
//! single degree of freedom, 1.0-1.3 at 1 Hz, for the FE cushion and for study 1's
//! lumped seat alike; the resonance lies in 2-5 Hz; and the coupling error stays below
//! the study's own limit.

use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The study files in a folder of their own, shortened.
fn short_study(dir: &Path) -> PathBuf {
    let models = std::path::absolute(repo().join("models")).unwrap();
    let study = std::fs::read_to_string(repo().join("studies/full-seat.toml"))
        .unwrap()
        .replace("\"../models/", &format!("\"{}/", models.display()))
        .replace("magnitudes = [1.0, 1.5, 2.0]", "magnitudes = [1.0, 2.0]")
        .replace("duration = 60.0", "duration = 8.0")
        .replace("resolution = 0.25", "resolution = 1.0");
    let cushion = std::fs::read_to_string(repo().join("studies/cushion-dynamic-stiffness.toml"))
        .unwrap()
        .replace("element_size = 0.025", "element_size = 0.1")
        .replace("preload_steps = 8", "preload_steps = 3");
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("cushion-dynamic-stiffness.toml"), cushion).unwrap();
    let file = dir.join("full-seat.toml");
    std::fs::write(&file, study).unwrap();
    file
}

#[test]
fn the_full_seat_study_runs_and_its_seat_follows_the_floor_at_low_frequency() {
    let dir = std::env::temp_dir().join(format!("seatdyn-full-seat-{}", std::process::id()));
    let file = short_study(&dir);
    let out = dir.join("out");
    let found = seatdyn_studies::run(file.to_str().unwrap(), &out, false).unwrap();
    for f in ["report.html", "summary.json", "transmissibility.csv", "suspension.fmu"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let seatdyn_studies::StudyFigures::FullSeat(s) = &found.figures else { panic!("{:?}", found.figures) };
    assert!(s.largest_relative_coupling_error < s.coupling_limit);
    for c in &s.cases {
        let f = &c.frequencies_hz;
        assert!((f[0] - 1.0).abs() < 1e-9);
        for (key, t) in
            [("transmissibility_fe", &c.transmissibility_fe), ("transmissibility_lumped", &c.transmissibility_lumped)]
        {
            assert!((1.0..1.3).contains(&t[0]), "{key} at 1 Hz: {}", t[0]);
            let peak = (0..t.len()).max_by(|&a, &b| t[a].total_cmp(&t[b])).unwrap();
            let fp = f[peak];
            assert!((2.0..=5.0).contains(&fp), "{key}: resonance at {fp} Hz");
        }
        assert!(c.coupling_error_max_n > 0.0);
    }
    assert!(found.text.contains("below the"), "{}", found.text);
    std::fs::remove_dir_all(&dir).ok();
}

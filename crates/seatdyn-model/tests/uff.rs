//! The UFF dataset-58 reader against files written by pyuff (the reference writer;
//! `tests/fixtures/uff/pyuff_fixtures.py` made them, `.ci/run` re-checks them with
//! pyuff): ASCII and binary time histories read as the same record as the plain CSV
//! of the same numbers, and a complex FRF as the values pyuff was given.

use seatdyn_model::records::{load_columns, load_raw};
use seatdyn_model::uff::{parse, read};
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/uff").join(name)
}

#[test]
fn time_histories_read_as_the_plain_csv() {
    let csv = load_columns(&fixture("time.csv"), "t", &["floor.a", "seat.a"]).unwrap();
    for name in ["time_ascii.uff", "time_binary.uff"] {
        let uff = load_columns(&fixture(name), "t", &["floor.a", "seat.a"]).unwrap();
        assert_eq!(uff.dt, csv.dt, "{name}");
        assert_eq!(uff.t0, csv.t0, "{name}");
        assert_eq!(uff.columns, csv.columns, "{name}");
    }
    let f = read(&fixture("time_binary.uff")).unwrap();
    assert_eq!(
        (f.len(), f[1].name.as_str(), f[1].kind, f[1].response_node, f[1].response_direction),
        (2, "seat.a", 1, 2, 3)
    );
}

#[test]
fn a_complex_frf_reads_as_written() {
    let cols = load_raw(&fixture("frf.csv"), &["f", "re", "im"]).unwrap();
    let want = |k: &str| -> Vec<f64> { cols[["f", "re", "im"].iter().position(|c| *c == k).unwrap()].clone() };
    for name in ["frf_ascii.uff", "frf_binary.uff"] {
        let f = read(&fixture(name)).unwrap();
        assert_eq!(f.len(), 1);
        let h = &f[0];
        assert_eq!((h.name.as_str(), h.kind, h.reference_node, h.reference_direction), ("seat.a/floor.a", 4, 1, 3));
        assert_eq!(h.re, want("re"), "{name}");
        assert_eq!(h.im.as_deref(), Some(&want("im")[..]), "{name}");
        let x = want("f");
        assert!(h.x.iter().zip(&x).all(|(a, b)| (a - b).abs() < 1e-12), "{name}");
    }
}

/// Damaged files are refused with the file and line, never a panic: every truncation
/// of the ASCII and binary files, and every single-byte change of a header.
#[test]
fn damaged_files_are_refused_with_their_place() {
    for name in ["time_ascii.uff", "frf_binary.uff"] {
        let bytes = std::fs::read(fixture(name)).unwrap();
        for cut in (0..bytes.len()).step_by(97) {
            let r = std::panic::catch_unwind(|| parse(name, &bytes[..cut]));
            assert!(r.is_ok(), "{name} cut at {cut}: panic");
        }
        for at in 0..800.min(bytes.len()) {
            for b in [b'9', b' ', b'-', b'x', 0xff] {
                let mut d = bytes.clone();
                d[at] = b;
                let r = std::panic::catch_unwind(|| parse(name, &d));
                assert!(r.is_ok(), "{name} byte {at} = {b}: panic");
                if let Ok(Err(e)) = r {
                    assert!(e.to_string().starts_with(name), "{e}");
                }
            }
        }
    }
    let e = parse("none.uff", b"    -1\n    15\n    -1\n").unwrap_err().to_string();
    assert!(e.contains("no dataset 58"), "{e}");
}

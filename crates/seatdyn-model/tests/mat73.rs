//! MATLAB 7.3 (HDF5) MAT-files, against files written by an independent writer:
//! `hdf5storage` (PyPI), which writes MATLAB-compatible v7.3 files (the fixtures and
//! their generator are in tests/fixtures/mat73). The Bouc-Wen benchmark's level-5
//! files and their v7.3 copies must give the same numbers, bit for bit.

use seatdyn_model::mat::load_vector;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mat73").join(name)
}

/// Reference: the benchmark's own level-5 MAT-files (Noel and Schoukens 2016), read
/// by the v5 reader; hdf5storage stored the same arrays chunked and gzip-compressed.
#[test]
fn v73_copies_of_the_benchmark_read_as_the_level_5_originals() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/boucwen");
    for name in ["uval_multisine", "yval_multisine"] {
        let v5 = load_vector(&data.join(format!("{name}.mat")), Some(name)).unwrap();
        let v73 = load_vector(&fixture("boucwen_v73.mat"), Some(name)).unwrap();
        assert_eq!(v5.len(), 8192);
        assert_eq!(v73, v5, "{name}");
    }
    let e = load_vector(&fixture("boucwen_v73.mat"), None).unwrap_err().to_string();
    assert!(e.contains("name the variable") && e.contains("uval_multisine (1x8192)"), "{e}");
}

/// Reference: the values the generator wrote (mat73_fixtures.py): a double column,
/// int16 and single rows converted exactly; a matrix, a complex array, text and an
/// empty array refused with their reason.
#[test]
fn v73_variables_of_every_kind_are_read_or_refused() {
    let f = fixture("kinds_v73.mat");
    let col = load_vector(&f, Some("col")).unwrap();
    assert_eq!(col, (0..16).map(|k| 0.5 * k as f64 - 2.0).collect::<Vec<_>>());
    let i16 = load_vector(&f, Some("i16")).unwrap();
    assert_eq!(i16, (-4..4).map(|k| (k * 1000) as f64).collect::<Vec<_>>());
    let s32 = load_vector(&f, Some("s32")).unwrap();
    assert_eq!(s32, (0..16).map(|k| (k as f32 / 3.0) as f64).collect::<Vec<_>>());
    for (var, expected) in [
        ("m", "expected a vector, found a 2x3 array"),
        ("c", "complex values"),
        ("txt", "no numeric variable `txt`"),
        ("e", "no numeric variable `e`"),
    ] {
        let e = load_vector(&f, Some(var)).unwrap_err().to_string();
        assert!(e.contains(expected) && e.contains("kinds_v73.mat"), "{var}: {e}");
    }
}

/// Damaged v7.3 files (bytes flipped, cut and inserted at random in both fixtures)
/// give a value or an error naming the file, never a panic.
#[test]
fn damaged_v73_files_never_panic() {
    use rand::{Rng, SeedableRng};
    let originals =
        [std::fs::read(fixture("kinds_v73.mat")).unwrap(), std::fs::read(fixture("boucwen_v73.mat")).unwrap()];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(73);
    let dir = std::env::temp_dir().join(format!("seatdyn-mat73-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (mut ok, mut refused) = (0, 0);
    for case in 0..300 {
        let mut b = originals[case % 2].clone();
        for _ in 0..rng.random_range(1..6) {
            // Past the 512-byte user block, where the HDF5 structure is.
            let i = rng.random_range(512..b.len());
            match rng.random_range(0..4) {
                0 | 1 => b[i] = rng.random(),
                2 => b.truncate(i),
                _ => b.insert(i, rng.random()),
            }
        }
        let p = dir.join(format!("fuzz{case}.mat"));
        std::fs::write(&p, &b).unwrap();
        let var = if case % 2 == 0 { "col" } else { "uval_multisine" };
        match std::panic::catch_unwind(|| load_vector(&p, Some(var))) {
            Ok(Ok(_)) => ok += 1,
            Ok(Err(e)) => {
                assert!(e.to_string().contains(&p.display().to_string()), "{e}");
                refused += 1
            }
            Err(_) => panic!("case {case} panicked"),
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(ok + refused, 300);
    assert!(refused > 0 && ok > 0, "ok {ok}, refused {refused}");
}

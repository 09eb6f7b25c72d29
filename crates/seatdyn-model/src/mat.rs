//! MATLAB `.mat` records (level 5 MAT-files, compressed or not, as MATLAB writes with
//! `save` by default since R14): one numeric vector per variable. Read with the
//! `matfile` crate (parsing and zlib decompression); what this module adds is choosing
//! the variable, the shape and value checks, and errors that name the file and the
//! variable. MAT-files hold no time axis: the caller gives the sampling rate.
//! Version 7.3 files (HDF5) are recognised and refused with that reason.

use crate::error::ModelError;
use crate::records::Record;
use matfile::{MatFile, NumericData};
use std::path::Path;

/// The header text of an HDF5-based (v7.3) MAT-file.
const V73: &[u8] = b"MATLAB 7.3 MAT-file";

/// The numeric variables of a MAT-file with their sizes, for messages.
fn listing(mat: &MatFile) -> String {
    let v: Vec<String> = mat.arrays().iter().map(|a| format!("{} ({})", a.name(), listing_size(a.size()))).collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

/// Real values of a numeric array as f64 (integer and single arrays converted), or
/// None for a complex array.
fn real_values(d: &NumericData) -> Option<Vec<f64>> {
    macro_rules! conv {
        ($real:expr, $imag:expr) => {
            if $imag.is_some() {
                None
            } else {
                Some($real.iter().map(|&x| x as f64).collect())
            }
        };
    }
    match d {
        NumericData::Double { real, imag } => conv!(real, imag),
        NumericData::Single { real, imag } => conv!(real, imag),
        NumericData::Int8 { real, imag } => conv!(real, imag),
        NumericData::UInt8 { real, imag } => conv!(real, imag),
        NumericData::Int16 { real, imag } => conv!(real, imag),
        NumericData::UInt16 { real, imag } => conv!(real, imag),
        NumericData::Int32 { real, imag } => conv!(real, imag),
        NumericData::UInt32 { real, imag } => conv!(real, imag),
        NumericData::Int64 { real, imag } => conv!(real, imag),
        NumericData::UInt64 { real, imag } => conv!(real, imag),
    }
}

/// The vector `variable` of the MAT-file at `path` (the file's only numeric variable
/// when `None`): a real 1 x n or n x 1 array of finite numbers.
pub fn load_vector(path: &Path, variable: Option<&str>) -> Result<Vec<f64>, ModelError> {
    let file = path.display().to_string();
    let err = |field: Option<&str>, m: String| ModelError::new(&file, None, field, m);
    let bytes = std::fs::read(path).map_err(|e| err(None, format!("cannot read the MAT-file: {e}")))?;
    if bytes.starts_with(V73) {
        return Err(err(None, "a MATLAB 7.3 (HDF5) MAT-file: save it with `save(..., '-v7')` or export CSV".into()));
    }
    // The parser is third-party code fed with untrusted bytes: a panic inside it is a
    // refusal of the file, not a crash.
    let parsed = std::panic::catch_unwind(|| MatFile::parse(bytes.as_slice()))
        .map_err(|_| err(None, "not a readable MAT-file (its structure is damaged)".into()))?;
    let mat = parsed.map_err(|e| err(None, format!("not a readable MAT-file: {e:?}")))?;
    let array = match variable {
        Some(v) => mat
            .find_by_name(v)
            .ok_or_else(|| err(Some(v), format!("no numeric variable `{v}` (variables: {})", listing(&mat))))?,
        None => match mat.arrays().as_slice() {
            [one] => one,
            [] => {
                return Err(err(
                    None,
                    "holds no numeric variable (truncated, or only cells, structures or text)".into(),
                ))
            }
            _ => return Err(err(None, format!("name the variable to read (variables: {})", listing(&mat)))),
        },
    };
    let name = array.name();
    let size = array.size();
    if size.iter().filter(|&&s| s > 1).count() > 1 {
        return Err(err(Some(name), format!("expected a vector, found a {} array", listing_size(size))));
    }
    let values =
        real_values(array.data()).ok_or_else(|| err(Some(name), "complex values: expected a real vector".into()))?;
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(err(Some(name), format!("element {} is {}, not a finite number", k + 1, values[k])));
    }
    Ok(values)
}

fn listing_size(size: &[usize]) -> String {
    size.iter().map(|s| s.to_string()).collect::<Vec<_>>().join("x")
}

/// A record from the MAT-file vector `variable`, sampled at `fs` Hz from t = 0.
pub fn load_record(path: &Path, variable: Option<&str>, fs: f64) -> Result<Record, ModelError> {
    let values = load_vector(path, variable)?;
    Record::at_rate(&path.display().to_string(), fs, &values)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A test variable: name, dimensions, real part, imaginary part.
    type Var<'a> = (&'a str, &'a [i32], &'a [f64], Option<&'a [f64]>);

    /// An uncompressed level-5 MAT-file of double arrays (name, dims, real, imag), as
    /// the format document lays it out: 128-byte header, then one miMATRIX element per
    /// variable with its flags, dimensions, name and data, each padded to 8 bytes.
    fn v5(vars: &[Var]) -> Vec<u8> {
        fn element(out: &mut Vec<u8>, kind: u32, bytes: &[u8]) {
            out.extend(kind.to_le_bytes());
            out.extend((bytes.len() as u32).to_le_bytes());
            out.extend(bytes);
            out.resize(out.len().div_ceil(8) * 8, 0);
        }
        let mut f = vec![b' '; 116];
        f[..19].copy_from_slice(b"MATLAB 5.0 MAT-file");
        f.extend([0u8; 8]);
        f.extend(0x0100u16.to_le_bytes());
        f.extend(b"IM");
        for (name, dims, re, im) in vars {
            let mut m = vec![];
            let flags: u32 = 6 | if im.is_some() { 0x0800 } else { 0 };
            element(&mut m, 6, &[flags.to_le_bytes(), 0u32.to_le_bytes()].concat());
            element(&mut m, 5, &dims.iter().flat_map(|d| d.to_le_bytes()).collect::<Vec<_>>());
            element(&mut m, 1, name.as_bytes());
            element(&mut m, 9, &re.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<_>>());
            if let Some(im) = im {
                element(&mut m, 9, &im.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<_>>());
            }
            element(&mut f, 14, &m);
        }
        f
    }

    fn write(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let p = std::env::temp_dir().join(format!("seatdyn-mat-{}-{name}.mat", std::process::id()));
        std::fs::write(&p, bytes).unwrap();
        p
    }

    #[test]
    fn reads_row_and_column_vectors_by_name_or_alone() {
        let p =
            write("ok", &v5(&[("u", &[1, 4], &[1.0, 2.0, 3.0, 4.5], None), ("y", &[3, 1], &[-1.0, 0.0, 1.0], None)]));
        assert_eq!(load_vector(&p, Some("u")).unwrap(), vec![1.0, 2.0, 3.0, 4.5]);
        assert_eq!(load_vector(&p, Some("y")).unwrap(), vec![-1.0, 0.0, 1.0]);
        let e = load_vector(&p, None).unwrap_err().to_string();
        assert!(e.contains("name the variable") && e.contains("u (1x4)") && e.contains("y (3x1)"), "{e}");
        let e = load_vector(&p, Some("z")).unwrap_err().to_string();
        assert!(e.contains("no numeric variable `z`"), "{e}");
        let one = write("one", &v5(&[("x", &[1, 4], &[0.5; 4], None)]));
        let r = load_record(&one, None, 100.0).unwrap();
        assert_eq!((r.dt, r.values.len()), (0.01, 4));
    }

    #[test]
    fn refuses_matrices_complex_values_nan_and_other_files() {
        let cases: Vec<(&str, Vec<u8>, &str)> = vec![
            ("matrix", v5(&[("m", &[2, 2], &[1.0; 4], None)]), "expected a vector, found a 2x2"),
            ("complex", v5(&[("c", &[1, 2], &[1.0, 2.0], Some(&[0.0, 1.0]))]), "complex"),
            ("nan", v5(&[("n", &[1, 3], &[1.0, f64::NAN, 2.0], None)]), "element 2 is NaN"),
            ("v73", [b"MATLAB 7.3 MAT-file".as_slice(), &[b' '; 200]].concat(), "7.3 (HDF5)"),
            ("garbage", b"t,u\n0,1\n".to_vec(), "not a readable MAT-file"),
            ("truncated", v5(&[("u", &[1, 64], &[1.0; 64], None)])[..300].to_vec(), "no numeric variable"),
            ("header", v5(&[])[..100].to_vec(), "not a readable MAT-file"),
            ("empty", v5(&[]), "no numeric variable"),
        ];
        for (name, bytes, expected) in cases {
            let p = write(name, &bytes);
            let e = load_vector(&p, None).unwrap_err().to_string();
            assert!(e.contains(expected) && e.contains(&p.display().to_string()), "{name}: {e}");
        }
        let e = load_vector(Path::new("/nonexistent/x.mat"), None).unwrap_err().to_string();
        assert!(e.contains("cannot read"), "{e}");
    }

    /// A corpus of damaged files (bytes flipped, cut and inserted at random in a valid
    /// uncompressed file and in the benchmark's zlib-compressed one): every one gives a
    /// value or an error, never a panic.
    #[test]
    fn damaged_files_never_panic() {
        use rand::{Rng, SeedableRng};
        let compressed =
            std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/boucwen/uval_multisine.mat")).unwrap();
        let plain = v5(&[("u", &[1, 32], &[0.25; 32], None), ("y", &[32, 1], &[1.0; 32], None)]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let (mut ok, mut refused) = (0, 0);
        for case in 0..600 {
            let mut b = if case % 2 == 0 { plain.clone() } else { compressed[..4096.min(compressed.len())].to_vec() };
            for _ in 0..rng.random_range(1..8) {
                let i = rng.random_range(0..b.len());
                match rng.random_range(0..3) {
                    0 => b[i] = rng.random(),
                    1 => b.truncate(i.max(1)),
                    _ => b.insert(i, rng.random()),
                }
            }
            let p = write(&format!("fuzz{case}"), &b);
            match std::panic::catch_unwind(|| load_vector(&p, Some("u"))) {
                Ok(Ok(_)) => ok += 1,
                Ok(Err(_)) => refused += 1,
                Err(_) => panic!("case {case} panicked"),
            }
            std::fs::remove_file(&p).ok();
        }
        assert_eq!(ok + refused, 600);
    }
}

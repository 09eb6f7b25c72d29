//! MATLAB `.mat` records: one numeric vector per variable, from level 5 MAT-files
//! (compressed or not, as MATLAB writes with `save` by default since R14) and from
//! version 7.3 MAT-files (HDF5, `save(..., '-v7.3')`, MATLAB's format for variables
//! over 2 GB). Level 5 is read with the `matfile` crate, HDF5 with `hdf5-reader` (pure
//! Rust, with read budgets for untrusted files); what this module adds is choosing the
//! variable, MATLAB's conventions of each format (v7.3 keeps a variable column-major
//! with its dimensions reversed and its type in the `MATLAB_class` attribute), the
//! shape and value checks, and errors that name the file and the variable. MAT-files
//! hold no time axis: the caller gives the sampling rate.

use crate::error::ModelError;
use hdf5_reader::{Datatype, Hdf5File, OpenOptions};
use matfile::{MatFile, NumericData};
use std::path::Path;

/// The header text of an HDF5-based (v7.3) MAT-file.
const V73: &[u8] = b"MATLAB 7.3 MAT-file";

/// A numeric variable of a MAT-file: its name, its MATLAB size and where its values are.
struct Variable<T> {
    name: String,
    size: Vec<usize>,
    data: T,
}

/// The numeric variables with their sizes, for messages.
fn listing<T>(vars: &[Variable<T>]) -> String {
    let v: Vec<String> = vars.iter().map(|a| format!("{} ({})", a.name, listing_size(&a.size))).collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

/// The variable `variable` of `vars` (the only one when `None`), checked to be a vector.
fn choose<'a, T>(
    vars: &'a [Variable<T>],
    variable: Option<&str>,
    err: &dyn Fn(Option<&str>, String) -> ModelError,
) -> Result<&'a Variable<T>, ModelError> {
    let chosen = match variable {
        Some(v) => vars
            .iter()
            .find(|a| a.name == v)
            .ok_or_else(|| err(Some(v), format!("no numeric variable `{v}` (variables: {})", listing(vars))))?,
        None => match vars {
            [one] => one,
            [] => {
                return Err(err(
                    None,
                    "holds no numeric variable (truncated, or only cells, structures or text)".into(),
                ))
            }
            _ => return Err(err(None, format!("name the variable to read (variables: {})", listing(vars)))),
        },
    };
    if chosen.size.iter().filter(|&&s| s > 1).count() > 1 {
        return Err(err(
            Some(&chosen.name),
            format!("expected a vector, found a {} array", listing_size(&chosen.size)),
        ));
    }
    Ok(chosen)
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
    let bytes = std::fs::read(path)
        .map_err(|e| ModelError::new(&file, None, None, format!("cannot read the MAT-file: {e}")))?;
    vector(&file, &bytes, variable)
}

/// [`load_vector`] of a MAT-file already read (`bytes`, named `file` in errors).
pub fn vector(file: &str, bytes: &[u8], variable: Option<&str>) -> Result<Vec<f64>, ModelError> {
    let err = |field: Option<&str>, m: String| ModelError::new(file, None, field, m);
    let (name, values) =
        if bytes.starts_with(V73) { v73_vector(bytes, variable, &err)? } else { v5_vector(bytes, variable, &err)? };
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(err(Some(&name), format!("element {} is {}, not a finite number", k + 1, values[k])));
    }
    Ok(values)
}

/// Whether `path` names a MAT-file (`.mat`).
pub fn is_mat(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("mat"))
}

/// The chosen vector of a level-5 MAT-file, with its name.
fn v5_vector(
    bytes: &[u8],
    variable: Option<&str>,
    err: &dyn Fn(Option<&str>, String) -> ModelError,
) -> Result<(String, Vec<f64>), ModelError> {
    // The parser is third-party code fed with untrusted bytes: a panic inside it is a
    // refusal of the file, not a crash.
    let parsed = std::panic::catch_unwind(|| MatFile::parse(bytes))
        .map_err(|_| err(None, "not a readable MAT-file (its structure is damaged)".into()))?;
    let mat = parsed.map_err(|e| err(None, format!("not a readable MAT-file: {e:?}")))?;
    let vars: Vec<Variable<&NumericData>> = mat
        .arrays()
        .iter()
        .map(|a| Variable { name: a.name().to_string(), size: a.size().clone(), data: a.data() })
        .collect();
    let chosen = choose(&vars, variable, err)?;
    let values = real_values(chosen.data)
        .ok_or_else(|| err(Some(&chosen.name), "complex values: expected a real vector".into()))?;
    Ok((chosen.name.clone(), values))
}

/// The MATLAB classes of numeric arrays (`logical` and `char` are not records).
const NUMERIC_CLASSES: [&str; 10] =
    ["double", "single", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64"];

/// The chosen vector of a version 7.3 (HDF5) MAT-file, with its name. Variables are
/// the root group's datasets whose `MATLAB_class` is numeric and that are not marked
/// `MATLAB_empty`; cells, structures and MATLAB's `#refs#` group are not records.
fn v73_vector(
    bytes: &[u8],
    variable: Option<&str>,
    err: &dyn Fn(Option<&str>, String) -> ModelError,
) -> Result<(String, Vec<f64>), ModelError> {
    let damaged = |e: String| err(None, format!("not a readable MATLAB 7.3 (HDF5) MAT-file: {e}"));
    // What a read may allocate is the memory budget: the file's own sizes are not trusted.
    let budget = seatdyn_signal::limits::memory_budget().min(usize::MAX as f64) as usize;
    let options = OpenOptions::default().with_max_read_bytes(budget);
    let opened = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || {
        let h5 = Hdf5File::from_bytes_with_options(bytes, options).map_err(|e| e.to_string())?;
        let (_, datasets) = h5.root_group().and_then(|g| g.members()).map_err(|e| e.to_string())?;
        let mut vars = vec![];
        for d in datasets {
            let class = d.attribute("MATLAB_class").and_then(|a| a.read_string()).unwrap_or_default();
            if !NUMERIC_CLASSES.contains(&class.as_str()) || d.attribute("MATLAB_empty").is_ok() {
                continue;
            }
            // MATLAB's dimensions are HDF5's reversed (column-major storage).
            let size = d.shape().iter().rev().map(|&s| s as usize).collect();
            vars.push(Variable { name: d.name().trim_start_matches('/').to_string(), size, data: d });
        }
        Ok::<_, String>(vars)
    }))
    .map_err(|_| damaged("its structure is damaged".into()))?;
    let vars = opened.map_err(damaged)?;
    let chosen = choose(&vars, variable, err)?;
    let name = chosen.name.clone();
    let d = &chosen.data;
    let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| -> Result<Option<Vec<f64>>, String> {
        let e = |e: hdf5_reader::error::Error| e.to_string();
        Ok(match d.dtype() {
            Datatype::FloatingPoint { size: 8, .. } => Some(d.read_array::<f64>().map_err(e)?.into_iter().collect()),
            Datatype::FloatingPoint { size: 4, .. } => {
                Some(d.read_array::<f32>().map_err(e)?.iter().map(|&x| x as f64).collect())
            }
            Datatype::FixedPoint { size, signed, .. } => Some(match (size, signed) {
                (1, true) => d.read_array::<i8>().map_err(e)?.iter().map(|&x| x as f64).collect(),
                (1, false) => d.read_array::<u8>().map_err(e)?.iter().map(|&x| x as f64).collect(),
                (2, true) => d.read_array::<i16>().map_err(e)?.iter().map(|&x| x as f64).collect(),
                (2, false) => d.read_array::<u16>().map_err(e)?.iter().map(|&x| x as f64).collect(),
                (4, true) => d.read_array::<i32>().map_err(e)?.iter().map(|&x| x as f64).collect(),
                (4, false) => d.read_array::<u32>().map_err(e)?.iter().map(|&x| x as f64).collect(),
                (8, true) => d.read_array::<i64>().map_err(e)?.iter().map(|&x| x as f64).collect(),
                (8, false) => d.read_array::<u64>().map_err(e)?.iter().map(|&x| x as f64).collect(),
                _ => return Err(format!("{size}-byte integers")),
            }),
            // MATLAB keeps a complex array as a compound of `real` and `imag`.
            Datatype::Compound { .. } => None,
            other => return Err(format!("values of HDF5 type {other:?}")),
        })
    }))
    .map_err(|_| err(Some(&name), "its data is damaged".into()))?;
    let values = read
        .map_err(|m| err(Some(&name), format!("cannot read the values: {m}")))?
        .ok_or_else(|| err(Some(&name), "complex values: expected a real vector".into()))?;
    Ok((name, values))
}

fn listing_size(size: &[usize]) -> String {
    size.iter().map(|s| s.to_string()).collect::<Vec<_>>().join("x")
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
        let r = crate::records::Record::at_rate("one", 100.0, &load_vector(&one, None).unwrap()).unwrap();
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

//! The record reader on the formats labs export: the same samples written with `,`,
//! `;` and tab delimiters, decimal commas, quoted fields, a units row and comments
//! read back identically to the plain CSV (reference: the values written); duplicate
//! and missing columns refused with the file, line and column.

use seatdyn_model::records::{load_columns, load_raw};
use std::path::PathBuf;

fn write(name: &str, text: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("seatdyn-formats-{}-{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

/// The reference samples: t = k / 256 (exact in binary), a and b with fractions.
fn samples() -> Vec<(f64, f64, f64)> {
    (0..64).map(|k| (k as f64 / 256.0, 0.125 * k as f64 - 3.5, -(k as f64) * 0.0625)).collect()
}

fn text(delimiter: &str, decimal_comma: bool, quoted: bool, units: bool) -> String {
    let num = |v: f64| {
        let s = format!("{v:?}");
        if decimal_comma {
            s.replace('.', ",")
        } else {
            s
        }
    };
    let q = |s: &str| if quoted { format!("\"{s}\"") } else { s.to_string() };
    let mut out = format!("# exported by a data logger\n{}\n", [q("t"), q("a"), q("b")].join(delimiter));
    if units {
        out += &["s", "m/s^2", "N"].join(delimiter);
        out.push('\n');
    }
    for (t, a, b) in samples() {
        out += &[num(t), num(a), num(b)].map(|c| q(&c)).join(delimiter);
        out.push('\n');
    }
    out
}

#[test]
fn lab_formats_read_as_the_plain_csv() {
    let plain = load_columns(&write("plain.csv", &text(",", false, false, false)), "t", &["a", "b"]).unwrap();
    assert_eq!(plain.columns[0], samples().iter().map(|s| s.1).collect::<Vec<_>>());
    assert_eq!(plain.dt, 1.0 / 256.0);
    for (name, d, comma, quoted, units) in [
        ("semicolon.csv", ";", false, false, false),
        ("semicolon-comma.csv", ";", true, false, false),
        ("tab.tsv", "\t", false, false, false),
        ("tab-comma.tsv", "\t", true, true, false),
        ("quoted.csv", ",", false, true, false),
        ("units.csv", ",", false, false, true),
        ("units-semicolon.csv", ";", true, true, true),
    ] {
        let t = load_columns(&write(name, &text(d, comma, quoted, units)), "t", &["a", "b"]).unwrap();
        assert_eq!((t.t0, t.dt, &t.columns), (plain.t0, plain.dt, &plain.columns), "{name}");
    }
}

#[test]
fn names_with_commas_and_quotes_are_read() {
    let p = write("names.csv", "t,\"seat, left.a\",\"say \"\"hi\"\"\"\n0,1,2\n0.5,3,4\n");
    let cols = load_raw(&p, &["seat, left.a", "say \"hi\""]).unwrap();
    assert_eq!(cols, vec![vec![1.0, 3.0], vec![2.0, 4.0]]);
}

#[test]
fn duplicate_missing_and_bad_cells_are_refused_with_their_place() {
    let p = write("dup.csv", "t,a,a\n0,1,2\n");
    let e = load_raw(&p, &["t", "a"]).unwrap_err().to_string();
    assert!(e.contains("column `a` appears 2 times (columns 2, 3)") && e.contains("dup.csv"), "{e}");
    let p = write("missing.csv", "t,a\n0,1\n");
    let e = load_raw(&p, &["b"]).unwrap_err().to_string();
    assert!(e.contains("no column `b`") && e.contains("columns: t, a"), "{e}");
    let p = write("cell.csv", "t,a\n0,1\n1,x\n2,3\n");
    let e = load_raw(&p, &["a"]).unwrap_err().to_string();
    assert!(e.contains("cell.csv:3:") && e.contains("found `x`"), "{e}");
    let p = write("short.csv", "t,a\n0,1\n1\n");
    let e = load_raw(&p, &["a"]).unwrap_err().to_string();
    assert!(e.contains("short.csv:3:") && e.contains("expected 2 columns, found 1"), "{e}");
}

/// Reference: t = k / 256 exactly. A logger that prints time rounded to 6 decimals
/// (t = 0.003906, 0.007813, ...) gives the same record: the step comes out within the
/// rounding over the record's length, and the samples are the same.
#[test]
fn rounded_time_columns_are_read_as_uniform() {
    let mut exact = String::from("t,a\n");
    let mut rounded = String::from("t,a\n");
    for k in 0..2560 {
        let (t, a) = (k as f64 / 256.0, (k as f64 * 0.37).sin());
        exact += &format!("{t:?},{a:?}\n");
        rounded += &format!("{t:.6},{a:?}\n");
    }
    let e = load_columns(&write("exact.csv", &exact), "t", &["a"]).unwrap();
    let r = load_columns(&write("rounded.csv", &rounded), "t", &["a"]).unwrap();
    assert_eq!(e.dt, 1.0 / 256.0);
    assert_eq!(r.dt, e.dt);
    assert_eq!(r.columns, e.columns);
}

/// A gap (the sample of file line 101 missing, so that line jumps two steps) is refused at that line, not at the
/// first row; a repeated time likewise.
#[test]
fn a_gap_in_time_is_named_at_its_line() {
    let mut gap = String::from("t,a\n");
    for k in (0..400).filter(|&k| k != 99) {
        gap += &format!("{:?},1.0\n", k as f64 / 100.0);
    }
    let e = load_columns(&write("gap.csv", &gap), "t", &["a"]).unwrap_err().to_string();
    assert!(e.contains(":101:") && e.contains("line 101") && e.contains("t = 1"), "{e}");
    let mut repeated = String::from("t,a\n");
    for k in 0..400 {
        repeated += &format!("{:?},1.0\n", (if k == 250 { k - 1 } else { k }) as f64 / 100.0);
    }
    let e = load_columns(&write("repeated.csv", &repeated), "t", &["a"]).unwrap_err().to_string();
    assert!(e.contains("line 252"), "{e}");
}

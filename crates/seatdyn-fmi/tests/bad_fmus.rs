//! FMUs and requests the importer must refuse with a clear error (file, variable,
//! line, the FMU's logged reason), never a crash: damaged archives, descriptions and
//! binaries made from a Reference FMU, and connections that do not fit it.

use seatdyn_fmi::{FmiError, Fmu, FmuUnit, Instance, UnitSpec};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/reference-fmus").join(format!("{name}.fmu"))
}

/// A copy of Dahlquist.fmu with `edit` applied to each (name, bytes) entry (None drops
/// it) and `extra` entries added.
fn variant(tag: &str, edit: impl Fn(&str, Vec<u8>) -> Option<Vec<u8>>, extra: &[(&str, &[u8])]) -> PathBuf {
    let mut src = zip::ZipArchive::new(std::fs::File::open(fixture("Dahlquist")).unwrap()).unwrap();
    let path = std::env::temp_dir().join(format!("seatdyn-bad-{tag}-{}.fmu", std::process::id()));
    let mut out = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    for i in 0..src.len() {
        let mut e = src.by_index(i).unwrap();
        if e.is_dir() {
            continue;
        }
        let name = e.name().unwrap().into_owned();
        let mut bytes = Vec::new();
        e.read_to_end(&mut bytes).unwrap();
        if let Some(b) = edit(&name, bytes) {
            out.start_file(name.as_str(), opts).unwrap();
            out.write_all(&b).unwrap();
        }
    }
    for (name, bytes) in extra {
        out.start_file(*name, opts).unwrap();
        out.write_all(bytes).unwrap();
    }
    out.finish().unwrap();
    path
}

fn description(f: impl Fn(String) -> String) -> impl Fn(&str, Vec<u8>) -> Option<Vec<u8>> {
    move |name, bytes| {
        if name == "modelDescription.xml" {
            Some(f(String::from_utf8(bytes).unwrap()).into_bytes())
        } else {
            Some(bytes)
        }
    }
}

fn load_error(path: &Path) -> String {
    match Fmu::load(path) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => {
            assert!(matches!(e, FmiError::Load { .. }), "{e:?}");
            e.to_string()
        }
    }
}

#[test]
fn damaged_archives_are_refused() {
    let missing = PathBuf::from("/nonexistent/seat.fmu");
    assert!(load_error(&missing).contains("/nonexistent/seat.fmu"));
    let not_zip = std::env::temp_dir().join(format!("seatdyn-notzip-{}.fmu", std::process::id()));
    std::fs::write(&not_zip, b"PK\x03\x04 not really").unwrap();
    assert!(load_error(&not_zip).contains("zip"));
    let slip = variant("slip", |_, b| Some(b), &[("../../escaped.txt", b"x")]);
    assert!(load_error(&slip).contains("outside"), "{}", load_error(&slip));
    let no_md = variant("nomd", |n, b| (n != "modelDescription.xml").then_some(b), &[]);
    assert!(load_error(&no_md).contains("modelDescription.xml"));
    let no_bin = variant("nobin", |n, b| (!n.ends_with(".so")).then_some(b), &[]);
    assert!(load_error(&no_bin).contains("binaries/linux64/Dahlquist.so is missing"));
    let garbage =
        variant("garbage", |n, b| Some(if n.ends_with(".so") { b"\x7fELF garbage".to_vec() } else { b }), &[]);
    assert!(load_error(&garbage).contains("cannot load"));
}

#[test]
fn bad_descriptions_name_the_line() {
    let cut = variant("cut", description(|t| t[..t.len() / 2].to_string()), &[]);
    assert!(load_error(&cut).contains("modelDescription.xml:"), "{}", load_error(&cut));
    let fmi1 = variant("fmi1", description(|t| t.replace("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"")), &[]);
    assert!(load_error(&fmi1).contains("FMI 2.0"));
    let me_only = variant(
        "me",
        description(|t| {
            let (a, b) = (t.find("<CoSimulation").unwrap(), t.find("</CoSimulation>").unwrap());
            format!("{}{}", &t[..a], &t[b + "</CoSimulation>".len()..])
        }),
        &[],
    );
    assert!(load_error(&me_only).contains("no Co-Simulation"));
    let bad_vr = variant("vr", description(|t| t.replacen("valueReference=\"1\"", "valueReference=\"-1\"", 1)), &[]);
    let e = load_error(&bad_vr);
    // The variable `x` is declared on line 42 of the Reference FMU's description.
    assert!(e.contains("modelDescription.xml:42:") && e.contains("`x`") && e.contains("valueReference"), "{e}");
}

#[test]
fn connections_that_do_not_fit_are_refused() {
    let fmu = Fmu::load(&fixture("Dahlquist")).unwrap();
    let try_spec = |spec: UnitSpec| FmuUnit::new(&fmu, &spec).err().expect("accepted").to_string();
    let e = try_spec(UnitSpec { outputs: vec!["y".into()], ..UnitSpec::default() });
    assert!(e.contains("no variable `y`") && e.contains("Dahlquist.fmu"), "{e}");
    let e = try_spec(UnitSpec { inputs: vec!["x".into()], ..UnitSpec::default() });
    assert!(e.contains("`x`") && e.contains("Input"), "{e}");
    let e = try_spec(UnitSpec { start_values: vec![("k".into(), "1e999".into())], ..UnitSpec::default() });
    assert!(e.contains("`k`") && e.contains("Real"), "{e}");
    let e = try_spec(UnitSpec { input_derivatives: Some(1), ..UnitSpec::default() });
    assert!(e.contains("cannot interpolate"), "{e}");
}

#[test]
fn a_call_the_fmu_refuses_reports_its_logged_reason() {
    let fmu = Fmu::load(&fixture("Dahlquist")).unwrap();
    let mut i = Instance::new(&fmu, "early").unwrap();
    // fmi2DoStep before initialization: the FMU refuses and logs why.
    let e = i.do_step(0.0, 0.1).unwrap_err().to_string();
    assert!(e.contains("fmi2DoStep") && e.contains("fmi2Error") && e.contains("logged"), "{e}");
}

//! The FMU binary's C interface, called as an importer calls it (the functions are
//! the ones `binaries/linux64/seatdyn_fmu.so` exports). Reference for the numbers: the
//! library's stepper driven with the same inputs (the C layer must only convert);
//! for the state machine: the FMI 2.0 standard's calling sequence, whose violations
//! must return fmi2Error with a logged reason.

use seatdyn_fmu::*;
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// The tests of this file run one at a time: the memory test reads the process's
/// resident size, which another test's allocations would change.
static SERIAL: Mutex<()> = Mutex::new(());

/// A logger for the tests. The FMI logger is variadic; the FMU calls it with one
/// `%s` argument, which on x86_64 Linux reaches a fixed-argument function the same way.
extern "C" fn logger(
    _env: *mut c_void,
    _name: *const c_char,
    status: Status,
    _cat: *const c_char,
    _fmt: *const c_char,
    msg: *const c_char,
) {
    let m = unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned();
    LOG.lock().unwrap().push(format!("{status}: {m}"));
}

fn callbacks() -> Callbacks {
    Callbacks {
        logger: Some(unsafe { std::mem::transmute::<*const (), Logger>(logger as *const ()) }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        environment: std::ptr::null_mut(),
    }
}

/// An FMU's resources for the README's one-degree-of-freedom seat with its floor
/// acceleration an input; returns (folder, GUID).
fn resources(tag: &str) -> (PathBuf, String) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(repo.join("examples/identify/one-dof.toml")).unwrap();
    let config = seatdyn::fmu::config_text(&["floor_motion".to_string()], &[]);
    let dir = std::env::temp_dir().join(format!("seatdyn-fmi-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("model.toml"), &text).unwrap();
    std::fs::write(dir.join("fmu.toml"), &config).unwrap();
    (dir, seatdyn::fmu::guid(&text, &config))
}

fn uri(dir: &Path) -> CString {
    CString::new(format!("file://{}", dir.display())).unwrap()
}

unsafe fn instantiate(dir: &Path, guid: &str) -> *mut c_void {
    let cb = callbacks();
    let (name, guid, loc) = (c"seat", CString::new(guid).unwrap(), uri(dir));
    fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), loc.as_ptr(), &cb, 0, 0)
}

/// The value reference of variable `name`.
fn vr(model: &seatdyn::model::Model, name: &str) -> u32 {
    seatdyn::fmu::variables(model).unwrap().iter().find(|v| v.name == name).unwrap().value_reference
}

#[test]
fn steps_as_the_library_stepper_and_rolls_back() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, guid) = resources("steps");
    let model = seatdyn::fmu::load(&dir).unwrap();
    let (input, output, k) = (vr(&model, "floor_motion"), vr(&model, "body.a"), vr(&model, "spring.k"));
    unsafe {
        let c = instantiate(&dir, &guid);
        assert!(!c.is_null(), "{:?}", LOG.lock().unwrap());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2SetReal(c, &k, 1, &15000.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        let mut reference_model = model.clone();
        reference_model.set_si("spring.k", 15000.0).unwrap();
        let mut reference = seatdyn::stepper::Stepper::new(&reference_model).unwrap();
        let a = reference.channels().0.iter().position(|n| n == "body.a").unwrap();
        let h = 1.0 / 256.0;
        let mut state: *mut c_void = std::ptr::null_mut();
        for n in 0..256 {
            let t = n as f64 * h;
            let (u, du) = ((6.0 * t).sin(), 6.0 * (6.0 * t).cos());
            assert_eq!(fmi2SetReal(c, &input, 1, &u), OK);
            assert_eq!(fmi2SetRealInputDerivatives(c, &input, 1, &1, &du), OK);
            if n == 100 {
                assert_eq!(fmi2GetFMUstate(c, &mut state), OK);
            }
            assert_eq!(fmi2DoStep(c, t, h, 0), OK);
            reference.set_input(0, u, &[du]).unwrap();
            reference.step(h).unwrap();
            let mut y = 0.0;
            assert_eq!(fmi2GetReal(c, &output, 1, &mut y), OK);
            assert_eq!(y, reference.outputs()[a], "step {n}");
        }
        // Back to the state before step 100, and that step taken again.
        let mut before = 0.0;
        assert_eq!(fmi2SetFMUstate(c, state), OK);
        assert_eq!(fmi2SetReal(c, &input, 1, &(6.0f64 * 100.0 * h).sin()), OK);
        assert_eq!(fmi2DoStep(c, 100.0 * h, h, 0), OK);
        assert_eq!(fmi2GetReal(c, &output, 1, &mut before), OK);
        assert!(before.is_finite());
        // The state serialized, read back by another instance (which has not even been
        // initialized), and the same step taken there: the same output, bit for bit.
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), OK);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size), OK);
        assert_eq!(fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size - 1), ERROR);
        let other = instantiate(&dir, &guid);
        let mut read: *mut c_void = std::ptr::null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(other, bytes.as_ptr(), size, &mut read), OK);
        assert_eq!(fmi2SetFMUstate(other, read), OK);
        assert_eq!(fmi2SetReal(other, &input, 1, &(6.0f64 * 100.0 * h).sin()), OK);
        assert_eq!(fmi2DoStep(other, 100.0 * h, h, 0), OK);
        let mut there = 0.0;
        assert_eq!(fmi2GetReal(other, &output, 1, &mut there), OK);
        assert_eq!(there, before);
        // Damaged bytes are refused with a reason.
        bytes[size / 2] ^= 0x55;
        bytes.truncate(size - 3);
        assert_eq!(fmi2DeSerializeFMUstate(other, bytes.as_ptr(), size - 3, &mut read), ERROR);
        assert_eq!(fmi2FreeFMUstate(other, &mut read), OK);
        fmi2FreeInstance(other);
        assert_eq!(fmi2FreeFMUstate(c, &mut state), OK);
        assert!(state.is_null());
        assert_eq!(fmi2Terminate(c), OK);
        fmi2FreeInstance(c);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_calls_return_errors_with_their_reason() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, guid) = resources("bad");
    let model = seatdyn::fmu::load(&dir).unwrap();
    let (input, output, k) = (vr(&model, "floor_motion"), vr(&model, "body.a"), vr(&model, "spring.k"));
    let logged = |what: &str| LOG.lock().unwrap().iter().any(|m| m.contains(what));
    unsafe {
        assert!(instantiate(&dir, "{00000000-0000-0000-0000-000000000000}").is_null());
        assert!(logged("does not match"));
        let cb = callbacks();
        let bad_loc = CString::new("http://example/resources").unwrap();
        let g = CString::new(guid.clone()).unwrap();
        assert!(fmi2Instantiate(c"x".as_ptr(), 1, g.as_ptr(), bad_loc.as_ptr(), &cb, 0, 0).is_null());
        assert!(fmi2Instantiate(c"x".as_ptr(), 0, g.as_ptr(), uri(&dir).as_ptr(), &cb, 0, 0).is_null());
        assert!(logged("Co-Simulation only"));
        let c = instantiate(&dir, &guid);
        let mut y = 0.0;
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 0), ERROR);
        assert_eq!(fmi2GetReal(c, &output, 1, &mut y), ERROR);
        assert!(logged("before initialization"));
        assert_eq!(fmi2GetReal(c, &9999, 1, &mut y), ERROR);
        assert!(logged("unknown value reference 9999"));
        assert_eq!(fmi2SetReal(c, &input, 1, &f64::NAN), ERROR);
        assert_eq!(fmi2SetReal(c, &output, 1, &1.0), ERROR);
        let rtol = vr(&model, "solver.rtol");
        assert_eq!(fmi2SetReal(c, &rtol, 1, &10.0), ERROR, "a tolerance out of its bounds");
        assert!(logged("solver.rtol"));
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        assert_eq!(fmi2SetReal(c, &k, 1, &1.0), ERROR);
        assert!(logged("fixed after initialization"));
        assert_eq!(fmi2DoStep(c, 0.5, 0.01, 0), ERROR);
        assert!(logged("the FMU is at t = 0"));
        assert_eq!(fmi2GetInteger(c, &0, 1, &mut 0), ERROR);
        // Input derivatives of orders 1 and 2 are taken, a third is refused.
        assert_eq!(fmi2SetRealInputDerivatives(c, &input, 1, &2, &0.5), OK);
        assert_eq!(fmi2SetRealInputDerivatives(c, &input, 1, &3, &0.5), ERROR);
        assert!(logged("orders 1 and 2"));
        assert_eq!(fmi2Reset(c), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        // Log categories: function calls only when asked for, errors unless switched off.
        let calls = || LOG.lock().unwrap().iter().filter(|m| m.contains("fmi2DoStep(t = ")).count();
        let before = calls();
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 0), OK);
        assert_eq!(calls(), before, "logCalls is off by default");
        let cats = [c"logCalls".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, cats.as_ptr()), OK);
        assert_eq!(fmi2DoStep(c, 0.01, 0.01, 0), OK);
        assert_eq!(calls(), before + 1);
        assert_eq!(fmi2SetDebugLogging(c, 0, 1, cats.as_ptr()), OK);
        assert_eq!(fmi2DoStep(c, 0.02, 0.01, 0), OK);
        assert_eq!(calls(), before + 1);
        let errors = [c"logStatusError".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(c, 0, 1, errors.as_ptr()), OK);
        let n = LOG.lock().unwrap().len();
        assert_eq!(fmi2DoStep(c, 5.0, 0.01, 0), ERROR);
        assert_eq!(LOG.lock().unwrap().len(), n, "errors switched off are not logged");
        let bogus = [c"logEverything".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(c, 1, 0, std::ptr::null()), OK);
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, bogus.as_ptr()), ERROR);
        assert!(logged("unknown log category `logEverything`"));
        fmi2FreeInstance(c);
        assert_eq!(fmi2DoStep(std::ptr::null_mut(), 0.0, 0.01, 0), ERROR);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The resident set size of this process, bytes (Linux /proc).
fn rss() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    statm.split_whitespace().nth(1).unwrap().parse::<u64>().unwrap() * 4096
}

/// 1 000 instances made, stepped and freed in one process: memory does not grow
/// (no leak per instance), and two threads run instances at once.
#[test]
fn a_thousand_instances_leave_no_memory_behind() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, guid) = resources("leak");
    let cycle = || unsafe {
        let c = instantiate(&dir, &guid);
        assert!(!c.is_null());
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        for n in 0..4 {
            assert_eq!(fmi2DoStep(c, n as f64 * 0.01, 0.01, 0), OK);
        }
        fmi2FreeInstance(c);
    };
    for _ in 0..50 {
        cycle();
    }
    let before = rss();
    for _ in 0..1000 {
        cycle();
    }
    let after = rss();
    eprintln!("RSS before {} kB, after 1000 instances {} kB", before / 1024, after / 1024);
    assert!(after < before + 4 * 1024 * 1024, "RSS grew from {before} to {after} bytes");
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| (0..20).for_each(|_| cycle()));
        }
    });
    std::fs::remove_dir_all(&dir).ok();
}

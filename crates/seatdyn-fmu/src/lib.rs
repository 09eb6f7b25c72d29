//! The binary of a seatdyn FMU: the FMI 2.0 Co-Simulation C interface over
//! `seatdyn::stepper::Stepper`. It holds no numerics: each function checks its call
//! (the instance's state, the value references, finite values), converts, and calls the
//! stepper. Variables and value references are `seatdyn::fmu::variables` of the model
//! in the FMU's `resources/` (the same function wrote `modelDescription.xml`).
//!
//! A bad call returns `fmi2Error` with the reason sent to the importer's logger; a
//! panic inside seatdyn is caught and returned as `fmi2Fatal`, never unwound into the
//! importer.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use seatdyn::fmu::{Role, Variable};
use seatdyn::model::Model;
use seatdyn::stepper::{Snapshot, Stepper};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::PathBuf;

pub type Status = c_int;
pub const OK: Status = 0;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;

/// `fmi2CallbackLogger`: (environment, instance name, status, category, format, ...).
pub type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct Callbacks {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub environment: *mut c_void,
}

/// Where an instance is in the FMI 2.0 Co-Simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Instantiated,
    Initialization,
    Stepping,
    Terminated,
    /// After a failed step: only get, reset and free are allowed.
    Failed,
}

/// One instance of the FMU.
pub struct Instance {
    name: CString,
    logger: Option<Logger>,
    environment: *mut c_void,
    /// Which of [`LOG_CATEGORIES`] are logged.
    categories: [bool; 3],
    /// The model of the resources (inputs made, export parameters set).
    base: Model,
    vars: Vec<Variable>,
    /// The current value of every parameter variable, by value reference.
    parameters: Vec<Option<f64>>,
    /// Value and first and second derivatives of every input for the next step.
    inputs: Vec<(f64, [f64; 2])>,
    stepper: Option<Stepper>,
    /// The importer's start time: the model's t = 0.
    start: f64,
    phase: Phase,
}

/// The log categories of `modelDescription.xml`, in order: errors and warnings are
/// logged unless switched off, function calls only when debug logging is on.
pub const LOG_CATEGORIES: [&str; 3] = ["logStatusError", "logStatusWarning", "logCalls"];

/// A saved state (`fmi2GetFMUstate`).
struct SavedState {
    /// The stepper's snapshot and the same state as numbers (for serialization).
    snapshot: Option<(Snapshot, Vec<f64>)>,
    inputs: Vec<(f64, [f64; 2])>,
    parameters: Vec<Option<f64>>,
    phase: Phase,
}

impl Instance {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(logger) = self.logger else { return };
        let on = LOG_CATEGORIES.iter().position(|c| *c == category).is_some_and(|k| self.categories[k]);
        if !on {
            return;
        }
        let (cat, msg) = (CString::new(category).unwrap_or_default(), CString::new(message.replace('\0', " ")));
        let msg = msg.unwrap_or_default();
        // The message goes as an argument of "%s": a `%` in it is not read as a format.
        unsafe { logger(self.environment, self.name.as_ptr(), status, cat.as_ptr(), c"%s".as_ptr(), msg.as_ptr()) };
    }

    /// A `logCalls` message (built only when that category is on).
    fn call(&self, message: impl FnOnce() -> String) {
        if self.categories[2] {
            self.log(OK, "logCalls", &message());
        }
    }

    fn error(&self, message: &str) -> Status {
        self.log(ERROR, "logStatusError", message);
        ERROR
    }

    /// The model with the importer's parameter values.
    fn model(&self) -> Result<Model, String> {
        self.model_with(&self.parameters)
    }

    /// The model with the parameter values `parameters` (by value reference).
    fn model_with(&self, parameters: &[Option<f64>]) -> Result<Model, String> {
        let mut m = self.base.clone();
        for (v, value) in self.vars.iter().zip(parameters) {
            if let (Role::Parameter(path), Some(x)) = (&v.role, value) {
                m.set_si(path, *x).map_err(|e| format!("parameter `{path}` = {x}: {}", e.message))?;
            }
        }
        Ok(m)
    }

    fn build(&mut self) -> Result<(), String> {
        let m = self.model()?;
        self.stepper = Some(Stepper::new(&m).map_err(|f| f.message)?);
        Ok(())
    }

    fn variable(&self, vr: c_uint) -> Result<&Variable, String> {
        self.vars
            .get(vr as usize)
            .ok_or_else(|| format!("unknown value reference {vr} (the FMU has {})", self.vars.len()))
    }

    /// The value of `vr`; `outputs` holds the output channels once computed for this
    /// call (one evaluation however many outputs a `fmi2GetReal` asks for).
    fn get_real(&mut self, vr: c_uint, outputs: &mut Option<Vec<f64>>) -> Result<f64, String> {
        let role = self.variable(vr)?.role.clone();
        match role {
            Role::Input(k) => Ok(self.inputs[k].0),
            Role::Parameter(_) => Ok(self.parameters[vr as usize].unwrap_or(0.0)),
            Role::Output(k) => match &mut self.stepper {
                Some(s) => Ok(outputs.get_or_insert_with(|| s.outputs())[k]),
                None => Err(format!("output `{}` has no value before initialization", self.vars[vr as usize].name)),
            },
        }
    }

    fn set_real(&mut self, vr: c_uint, value: f64) -> Result<(), String> {
        let v = self.variable(vr)?;
        if !value.is_finite() {
            return Err(format!("`{}` = {value}: expected a finite value", v.name));
        }
        match v.role.clone() {
            Role::Input(k) => self.inputs[k] = (value, [0.0; 2]),
            Role::Parameter(path) => {
                if !matches!(self.phase, Phase::Instantiated | Phase::Initialization) {
                    return Err(format!("parameter `{}` is fixed after initialization", v.name));
                }
                // Checked now against the parameter's bounds, so the call that set it fails.
                self.base
                    .clone()
                    .set_si(&path, value)
                    .map_err(|e| format!("parameter `{path}` = {value}: {}", e.message))?;
                self.parameters[vr as usize] = Some(value);
                if self.phase == Phase::Initialization {
                    self.build()?;
                }
            }
            Role::Output(_) => return Err(format!("`{}` is an output: it cannot be set", v.name)),
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.call(|| format!("fmi2DoStep(t = {t} s, h = {h} s)"));
        if self.phase != Phase::Stepping {
            return Err(format!("fmi2DoStep in the {:?} state", self.phase));
        }
        let s = self.stepper.as_mut().ok_or("no model: initialization did not finish")?;
        let now = self.start + s.time();
        if (t - now).abs() > 1e-9 * now.abs().max(1.0) {
            return Err(format!("fmi2DoStep from t = {t} s, but the FMU is at t = {now} s"));
        }
        for (k, (value, rates)) in self.inputs.iter().enumerate() {
            s.set_input(k, *value, rates).map_err(|f| f.message)?;
        }
        s.step(h).map_err(|f| f.message)?;
        // A derivative holds for the step it was given for.
        for i in &mut self.inputs {
            i.1 = [0.0; 2];
        }
        Ok(())
    }
}

/// Runs `f` on the instance `c`, catching a panic (fmi2Fatal).
unsafe fn with(c: *mut c_void, f: impl FnOnce(&mut Instance) -> Status) -> Status {
    if c.is_null() {
        return ERROR;
    }
    let inst = &mut *(c as *mut Instance);
    let name = inst.name.clone();
    let (logger, env) = (inst.logger, inst.environment);
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(inst))) {
        Ok(s) => s,
        Err(_) => {
            if let Some(l) = logger {
                l(
                    env,
                    name.as_ptr(),
                    FATAL,
                    c"logStatusError".as_ptr(),
                    c"%s".as_ptr(),
                    c"internal error in seatdyn".as_ptr(),
                );
            }
            FATAL
        }
    }
}

/// A C string argument as `&str` (empty for a null pointer).
unsafe fn text<'a>(s: *const c_char) -> &'a str {
    if s.is_null() {
        ""
    } else {
        CStr::from_ptr(s).to_str().unwrap_or("")
    }
}

/// The folder of a `file:` URI (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`),
/// with `%XX` escapes decoded (the `url` crate's reading, as WHATWG's URL standard
/// says); `None` for another scheme or a remote host.
pub fn uri_path(uri: &str) -> Option<PathBuf> {
    let url = url::Url::parse(uri).ok().filter(|u| u.scheme() == "file")?;
    url.to_file_path().ok()
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    on: c_int,
    n: usize,
    cats: *const *const c_char,
) -> Status {
    with(c, |i| {
        if n == 0 {
            // Debug logging on or off for every category; errors and warnings stay.
            i.categories = [true, true, on != 0];
            return OK;
        }
        if cats.is_null() {
            return i.error("fmi2SetDebugLogging with a null category array");
        }
        for k in 0..n {
            let p = *cats.add(k);
            let name = if p.is_null() { String::new() } else { CStr::from_ptr(p).to_string_lossy().into_owned() };
            match LOG_CATEGORIES.iter().position(|c| *c == name) {
                Some(j) => i.categories[j] = on != 0,
                None => {
                    return i.error(&format!("unknown log category `{name}` (known: {})", LOG_CATEGORIES.join(", ")))
                }
            }
        }
        OK
    })
}

/// Reads the resources, checks the GUID, and builds the instance; null (with the
/// reason logged) when any of it fails.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    name: *const c_char,
    kind: c_int,
    guid: *const c_char,
    resources: *const c_char,
    callbacks: *const Callbacks,
    _visible: c_int,
    logging: c_int,
) -> *mut c_void {
    let (logger, environment) = match callbacks.as_ref() {
        Some(cb) => (cb.logger, cb.environment),
        None => (None, std::ptr::null_mut()),
    };
    let name_c = CString::new(text(name)).unwrap_or_default();
    let fail = |msg: &str| {
        if let Some(l) = logger {
            let m = CString::new(msg.replace('\0', " ")).unwrap_or_default();
            l(environment, name_c.as_ptr(), ERROR, c"logStatusError".as_ptr(), c"%s".as_ptr(), m.as_ptr());
        }
        std::ptr::null_mut()
    };
    let made = std::panic::catch_unwind(|| -> Result<Instance, String> {
        if kind != 1 {
            return Err("this FMU is for Co-Simulation only (fmi2CoSimulation)".into());
        }
        let dir = uri_path(text(resources))
            .ok_or_else(|| format!("resource location `{}`: expected a file: URI", text(resources)))?;
        let read =
            |f: &str| std::fs::read_to_string(dir.join(f)).map_err(|e| format!("{}: {e}", dir.join(f).display()));
        let own = seatdyn::fmu::guid(&read("model.toml")?, &read("fmu.toml")?);
        if text(guid) != own {
            return Err(format!("GUID {} does not match this FMU's resources ({own})", text(guid)));
        }
        let base = seatdyn::fmu::load(&dir).map_err(|f| f.message)?;
        let vars = seatdyn::fmu::variables(&base).map_err(|f| f.message)?;
        let parameters =
            vars.iter().map(|v| if matches!(v.role, Role::Parameter(_)) { v.start } else { None }).collect();
        let inputs = vec![(0.0, [0.0; 2]); vars.iter().filter(|v| matches!(v.role, Role::Input(_))).count()];
        Ok(Instance {
            name: name_c.clone(),
            logger,
            environment,
            categories: [true, true, logging != 0],
            base,
            vars,
            parameters,
            inputs,
            stepper: None,
            start: 0.0,
            phase: Phase::Instantiated,
        })
    });
    match made {
        Ok(Ok(inst)) => Box::into_raw(Box::new(inst)) as *mut c_void,
        Ok(Err(msg)) => fail(&msg),
        Err(_) => fail("internal error in seatdyn while instantiating"),
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        drop(Box::from_raw(c as *mut Instance));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start: f64,
    _stop_defined: c_int,
    _stop: f64,
) -> Status {
    with(c, |i| {
        if i.phase != Phase::Instantiated {
            return i.error("fmi2SetupExperiment after initialization began");
        }
        if !start.is_finite() {
            return i.error(&format!("start time {start}: expected a finite time"));
        }
        i.start = start;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> Status {
    with(c, |i| {
        if i.phase != Phase::Instantiated {
            return i.error(&format!("fmi2EnterInitializationMode in the {:?} state", i.phase));
        }
        i.call(|| "fmi2EnterInitializationMode: the model built at its static equilibrium".into());
        match i.build() {
            Ok(()) => {
                i.phase = Phase::Initialization;
                OK
            }
            Err(m) => i.error(&m),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> Status {
    with(c, |i| {
        if i.phase != Phase::Initialization {
            return i.error(&format!("fmi2ExitInitializationMode in the {:?} state", i.phase));
        }
        i.phase = Phase::Stepping;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> Status {
    with(c, |i| {
        i.call(|| "fmi2Terminate".into());
        i.phase = Phase::Terminated;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> Status {
    with(c, |i| {
        i.call(|| "fmi2Reset".into());
        i.stepper = None;
        i.parameters =
            i.vars.iter().map(|v| if matches!(v.role, Role::Parameter(_)) { v.start } else { None }).collect();
        i.inputs.iter_mut().for_each(|x| *x = (0.0, [0.0; 2]));
        i.start = 0.0;
        i.phase = Phase::Instantiated;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(c: *mut c_void, vr: *const c_uint, n: usize, value: *mut f64) -> Status {
    with(c, |i| {
        if n > 0 && (vr.is_null() || value.is_null()) {
            return i.error("fmi2GetReal with a null array");
        }
        let mut outputs = None;
        for k in 0..n {
            match i.get_real(*vr.add(k), &mut outputs) {
                Ok(v) => *value.add(k) = v,
                Err(m) => return i.error(&m),
            }
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(c: *mut c_void, vr: *const c_uint, n: usize, value: *const f64) -> Status {
    with(c, |i| {
        if n > 0 && (vr.is_null() || value.is_null()) {
            return i.error("fmi2SetReal with a null array");
        }
        if matches!(i.phase, Phase::Terminated | Phase::Failed) {
            return i.error(&format!("fmi2SetReal in the {:?} state", i.phase));
        }
        for k in 0..n {
            if let Err(m) = i.set_real(*vr.add(k), *value.add(k)) {
                return i.error(&m);
            }
        }
        OK
    })
}

/// The FMU has Real variables only: any other type's value reference is refused.
unsafe fn no_such_type(c: *mut c_void, n: usize, what: &str) -> Status {
    with(c, |i| if n == 0 { OK } else { i.error(&format!("the FMU has no {what} variables")) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(c: *mut c_void, _vr: *const c_uint, n: usize, _v: *mut c_int) -> Status {
    no_such_type(c, n, "Integer")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(c: *mut c_void, _vr: *const c_uint, n: usize, _v: *mut c_int) -> Status {
    no_such_type(c, n, "Boolean")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(c: *mut c_void, _vr: *const c_uint, n: usize, _v: *mut *const c_char) -> Status {
    no_such_type(c, n, "String")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(c: *mut c_void, _vr: *const c_uint, n: usize, _v: *const c_int) -> Status {
    no_such_type(c, n, "Integer")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(c: *mut c_void, _vr: *const c_uint, n: usize, _v: *const c_int) -> Status {
    no_such_type(c, n, "Boolean")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *const *const c_char,
) -> Status {
    no_such_type(c, n, "String")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, state: *mut *mut c_void) -> Status {
    with(c, |i| {
        if state.is_null() {
            return i.error("fmi2GetFMUstate with a null pointer");
        }
        let saved = SavedState {
            snapshot: i.stepper.as_ref().map(|s| (s.snapshot(), s.values())),
            inputs: i.inputs.clone(),
            parameters: i.parameters.clone(),
            phase: i.phase,
        };
        if !(*state).is_null() {
            drop(Box::from_raw(*state as *mut SavedState));
        }
        *state = Box::into_raw(Box::new(saved)) as *mut c_void;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, state: *mut c_void) -> Status {
    with(c, |i| {
        let Some(saved) = (state as *const SavedState).as_ref() else {
            return i.error("fmi2SetFMUstate with a null state");
        };
        match &saved.snapshot {
            None => i.stepper = None,
            Some((snap, _)) => {
                // A state saved after initialization, set on an instance not yet there.
                if i.stepper.is_none() {
                    if let Err(m) = i.build() {
                        return i.error(&m);
                    }
                }
                if let Some(Err(f)) = i.stepper.as_mut().map(|s| s.restore(snap)) {
                    return i.error(&f.message);
                }
            }
        }
        i.inputs.clone_from(&saved.inputs);
        i.parameters.clone_from(&saved.parameters);
        i.phase = saved.phase;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, state: *mut *mut c_void) -> Status {
    with(c, |_| {
        if !state.is_null() && !(*state).is_null() {
            drop(Box::from_raw(*state as *mut SavedState));
            *state = std::ptr::null_mut();
        }
        OK
    })
}

/// The tag that starts a serialized state, and its format's version.
const STATE_TAG: &[u8; 8] = b"SDFMUST1";

impl Phase {
    fn code(self) -> f64 {
        match self {
            Phase::Instantiated => 0.0,
            Phase::Initialization => 1.0,
            Phase::Stepping => 2.0,
            Phase::Terminated => 3.0,
            Phase::Failed => 4.0,
        }
    }

    fn from_code(c: f64) -> Option<Phase> {
        [Phase::Instantiated, Phase::Initialization, Phase::Stepping, Phase::Terminated, Phase::Failed]
            .into_iter()
            .find(|p| p.code() == c)
    }
}

/// A saved state as bytes: the tag, then little-endian f64: the phase, every
/// parameter (set flag, value), every input (value, two derivatives), and the
/// stepper's values when the model is built.
fn serialize(s: &SavedState) -> Vec<u8> {
    let mut v = vec![s.phase.code(), s.parameters.len() as f64];
    for p in &s.parameters {
        v.extend_from_slice(&[f64::from(u8::from(p.is_some())), p.unwrap_or(0.0)]);
    }
    v.push(s.inputs.len() as f64);
    for (u, [d1, d2]) in &s.inputs {
        v.extend_from_slice(&[*u, *d1, *d2]);
    }
    if let Some((_, values)) = &s.snapshot {
        v.push(1.0);
        v.extend_from_slice(values);
    } else {
        v.push(0.0);
    }
    let mut bytes = STATE_TAG.to_vec();
    bytes.extend(v.iter().flat_map(|x| x.to_le_bytes()));
    bytes
}

/// Reads [`serialize`]'s bytes back into a state of instance `i`'s model.
fn deserialize(i: &Instance, bytes: &[u8]) -> Result<SavedState, String> {
    let wrong = || "not a serialized state of this FMU, or damaged".to_string();
    let body = bytes.strip_prefix(STATE_TAG.as_slice()).filter(|b| b.len() % 8 == 0).ok_or_else(wrong)?;
    let v: Vec<f64> = body.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
    let mut at = 0;
    let mut next = || {
        at += 1;
        v.get(at - 1).copied().ok_or_else(wrong)
    };
    let phase = Phase::from_code(next()?).ok_or_else(wrong)?;
    if next()? != i.parameters.len() as f64 {
        return Err(wrong());
    }
    let mut parameters = Vec::with_capacity(i.parameters.len());
    for _ in 0..i.parameters.len() {
        let (set, value) = (next()?, next()?);
        parameters.push((set == 1.0).then_some(value));
    }
    if next()? != i.inputs.len() as f64 {
        return Err(wrong());
    }
    let mut inputs = Vec::with_capacity(i.inputs.len());
    for _ in 0..i.inputs.len() {
        inputs.push((next()?, [next()?, next()?]));
    }
    let snapshot = if next()? == 1.0 {
        let values = v[at..].to_vec();
        let mut stepper = Stepper::new(&i.model_with(&parameters)?).map_err(|f| f.message)?;
        stepper.restore_values(&values).map_err(|f| f.message)?;
        Some((stepper.snapshot(), values))
    } else {
        None
    };
    Ok(SavedState { snapshot, inputs, parameters, phase })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: *mut c_void, s: *mut c_void, size: *mut usize) -> Status {
    with(c, |i| match ((s as *const SavedState).as_ref(), size.is_null()) {
        (Some(saved), false) => {
            *size = serialize(saved).len();
            OK
        }
        _ => i.error("fmi2SerializedFMUstateSize with a null state or size"),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: *mut c_void, s: *mut c_void, b: *mut c_char, size: usize) -> Status {
    with(c, |i| {
        let Some(saved) = (s as *const SavedState).as_ref() else {
            return i.error("fmi2SerializeFMUstate with a null state");
        };
        let bytes = serialize(saved);
        if b.is_null() || size < bytes.len() {
            return i.error(&format!("fmi2SerializeFMUstate: a buffer of {size} bytes for a state of {}", bytes.len()));
        }
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), b as *mut u8, bytes.len());
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    b: *const c_char,
    size: usize,
    s: *mut *mut c_void,
) -> Status {
    with(c, |i| {
        if b.is_null() || s.is_null() {
            return i.error("fmi2DeSerializeFMUstate with a null buffer or state");
        }
        let bytes = std::slice::from_raw_parts(b as *const u8, size);
        match deserialize(i, bytes) {
            Ok(saved) => {
                if !(*s).is_null() {
                    drop(Box::from_raw(*s as *mut SavedState));
                }
                *s = Box::into_raw(Box::new(saved)) as *mut c_void;
                OK
            }
            Err(m) => i.error(&format!("fmi2DeSerializeFMUstate: {m}")),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    _u: *const c_uint,
    _nu: usize,
    _k: *const c_uint,
    _nk: usize,
    _dk: *const f64,
    _du: *mut f64,
) -> Status {
    with(c, |i| i.error("fmi2GetDirectionalDerivative is not offered (providesDirectionalDerivative = false)"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    order: *const c_int,
    value: *const f64,
) -> Status {
    with(c, |i| {
        if n > 0 && (vr.is_null() || order.is_null() || value.is_null()) {
            return i.error("fmi2SetRealInputDerivatives with a null array");
        }
        for k in 0..n {
            let (r, o, v) = (*vr.add(k), *order.add(k), *value.add(k));
            let role = match i.variable(r) {
                Ok(var) => var.role.clone(),
                Err(m) => return i.error(&m),
            };
            match (role, o) {
                (Role::Input(p), 1 | 2) if v.is_finite() => i.inputs[p].1[o as usize - 1] = v,
                (Role::Input(_), 1 | 2) => {
                    return i.error(&format!("derivative {v} of input {r}: expected a finite value"))
                }
                (Role::Input(_), _) => return i.error(&format!("derivative of order {o}: orders 1 and 2 are used")),
                _ => return i.error(&format!("value reference {r} is not an input")),
            }
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Status {
    with(c, |i| if n == 0 { OK } else { i.error("output derivatives are not offered (maxOutputDerivativeOrder = 0)") })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, _no_set_prior: c_int) -> Status {
    with(c, |i| match i.do_step(t, h) {
        Ok(()) => OK,
        Err(m) => {
            if i.phase == Phase::Stepping {
                i.phase = Phase::Failed;
            }
            i.error(&m)
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> Status {
    with(c, |i| i.error("fmi2CancelStep: steps are not asynchronous"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, _kind: c_int, value: *mut Status) -> Status {
    with(c, |i| {
        if value.is_null() {
            return i.error("fmi2GetStatus with a null pointer");
        }
        *value = if i.phase == Phase::Failed { ERROR } else { OK };
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, kind: c_int, value: *mut f64) -> Status {
    with(c, |i| {
        // fmi2LastSuccessfulTime (2): the time reached.
        if kind != 2 || value.is_null() {
            return DISCARD;
        }
        *value = i.start + i.stepper.as_ref().map_or(0.0, Stepper::time);
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: *mut c_void, _kind: c_int, _value: *mut c_int) -> Status {
    with(c, |_| DISCARD)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: *mut c_void, kind: c_int, value: *mut c_int) -> Status {
    with(c, |i| {
        // fmi2Terminated (3): the FMU never asks to stop.
        if kind != 3 || value.is_null() {
            return DISCARD;
        }
        *value = i32::from(i.phase == Phase::Terminated);
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(c: *mut c_void, _kind: c_int, _value: *mut *const c_char) -> Status {
    with(c, |_| DISCARD)
}

#[cfg(test)]
mod tests {
    use super::uri_path;
    use std::path::PathBuf;

    /// Reference: the file URI forms of RFC 8089 (with and without an authority,
    /// `localhost` as none) and its percent-encoding.
    #[test]
    fn file_uris_of_every_form_name_the_folder() {
        for u in ["file:///a/b", "file:/a/b", "file://localhost/a/b"] {
            assert_eq!(uri_path(u), Some(PathBuf::from("/a/b")), "{u}");
        }
        assert_eq!(uri_path("file:///tmp/a%20b/resources"), Some(PathBuf::from("/tmp/a b/resources")));
        assert_eq!(uri_path("http://example.org/a"), None);
        assert_eq!(uri_path("file://remote.example.org/a"), None);
        assert_eq!(uri_path("no uri"), None);
    }
}

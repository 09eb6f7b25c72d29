//! A loaded FMU and its Co-Simulation instances. Every call's status is checked; a
//! call that fails reports the function, the status and what the FMU logged.

use crate::archive::Unpacked;
use crate::binding::{self, Api, Callbacks, Component, Status, ValueRef};
use crate::description::{ModelDescription, Type, Variable};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Why an FMU could not be loaded or a call failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FmiError {
    /// The FMU file itself (archive, description, binary) is unusable.
    #[error("{file}: {message}")]
    Load { file: String, message: String },
    /// A call returned an error status.
    #[error("{fmu}: {function} returned {status}{log}")]
    Call { fmu: String, function: &'static str, status: &'static str, log: String },
    /// What the importer was asked for does not fit the FMU.
    #[error("{fmu}: {message}")]
    Usage { fmu: String, message: String },
}

/// One message the FMU logged.
#[derive(Debug, Clone, PartialEq)]
pub struct LogMessage {
    pub status: &'static str,
    pub category: String,
    pub text: String,
}

extern "C" {
    fn seatdyn_fmi_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: Status,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// Called by `logger.c` with the formatted text; `env` is the instance's log.
#[no_mangle]
extern "C" fn seatdyn_fmi_log_sink(
    env: *mut c_void,
    _instance: *const c_char,
    status: Status,
    category: *const c_char,
    text: *const c_char,
) {
    if env.is_null() {
        return;
    }
    let read = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings; logger.c's buffer is one.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: env is the `Mutex` the instance boxed for the FMU's lifetime.
    let log = unsafe { &*(env as *const Mutex<Vec<LogMessage>>) };
    if let Ok(mut log) = log.lock() {
        // Bounded: a chatty FMU keeps its newest messages.
        if log.len() >= 1000 {
            log.remove(0);
        }
        log.push(LogMessage { status: binding::status_name(status), category: read(category), text: read(text) });
    }
}

struct Loaded {
    file: PathBuf,
    description: ModelDescription,
    api: Api,
    // Dropped after the library's instances: the binary lives in this folder.
    unpacked: Unpacked,
}

/// An FMU read from its file, its binary loaded; cheap to clone.
#[derive(Clone)]
pub struct Fmu(Arc<Loaded>);

impl Fmu {
    /// Unpacks `file`, reads its model description and loads its x86_64 Linux
    /// Co-Simulation binary.
    pub fn load(file: &Path) -> Result<Fmu, FmiError> {
        let fail = |message: String| FmiError::Load { file: file.display().to_string(), message };
        let unpacked = Unpacked::extract(file).map_err(fail)?;
        let md_path = unpacked.dir().join("modelDescription.xml");
        let text = std::fs::read_to_string(&md_path).map_err(|e| fail(format!("modelDescription.xml: {e}")))?;
        let description = ModelDescription::parse(&text).map_err(|e| fail(e.to_string()))?;
        let cs = description
            .co_simulation
            .as_ref()
            .ok_or_else(|| fail("the FMU offers no Co-Simulation interface (<CoSimulation> is missing)".into()))?;
        // needsExecutionTool (pythonfmu's FMUs need a Python): the binary is loaded
        // anyway; when the tool is missing, fmi2Instantiate fails with its reason.
        let platform = match (std::env::consts::OS, std::env::consts::ARCH) {
            ("linux", "x86_64") => "linux64",
            (os, arch) => return Err(fail(format!("no FMI 2.0 platform folder for {os}/{arch}"))),
        };
        let binary = unpacked.dir().join("binaries").join(platform).join(format!("{}.so", cs.model_identifier));
        if !binary.is_file() {
            return Err(fail(format!("binaries/{platform}/{}.so is missing", cs.model_identifier)));
        }
        let python = description.generation_tool.as_deref().is_some_and(|g| g.starts_with("PythonFMU"));
        let api = Api::load(&binary, cs.can_get_and_set_state, cs.can_interpolate_inputs, python).map_err(fail)?;
        Ok(Fmu(Arc::new(Loaded { file: file.to_path_buf(), description, api, unpacked })))
    }

    pub fn description(&self) -> &ModelDescription {
        &self.0.description
    }

    /// The FMU file it was loaded from.
    pub fn file(&self) -> &Path {
        &self.0.file
    }

    /// The `resources/` folder as the file URI FMI passes to `fmi2Instantiate`
    /// (`file:///...`, a space or another reserved character percent-encoded).
    pub fn resource_uri(&self) -> String {
        let dir = self.0.unpacked.dir().join("resources");
        url::Url::from_file_path(&dir).map_or_else(|()| format!("file://{}", dir.display()), String::from)
    }

    /// The variable `name`, or an error naming the FMU and listing what it has.
    pub fn variable(&self, name: &str) -> Result<&Variable, FmiError> {
        self.description().variable(name).ok_or_else(|| {
            let names: Vec<&str> = self.description().variables.iter().map(|v| v.name.as_str()).take(20).collect();
            self.usage(format!("no variable `{name}` (it has: {})", names.join(", ")))
        })
    }

    fn usage(&self, message: String) -> FmiError {
        FmiError::Usage { fmu: self.0.file.display().to_string(), message }
    }
}

/// A value of any FMI 2.0 type.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// A Co-Simulation instance of an [`Fmu`]; freed (and terminated if initialised) on drop.
pub struct Instance {
    fmu: Fmu,
    component: Component,
    // Boxed: the FMU may keep pointers to both for its lifetime.
    _callbacks: Box<Callbacks>,
    log: Box<Mutex<Vec<LogMessage>>>,
    initialized: bool,
}

// SAFETY: an instance is used by one thread at a time (&mut self for every call);
// FMI 2.0 allows separate instances on separate threads.
unsafe impl Send for Instance {}

impl Instance {
    /// `fmi2Instantiate` for Co-Simulation, with logging on.
    pub fn new(fmu: &Fmu, name: &str) -> Result<Instance, FmiError> {
        let md = fmu.description();
        let log: Box<Mutex<Vec<LogMessage>>> = Box::default();
        let callbacks = Box::new(Callbacks {
            logger: seatdyn_fmi_logger,
            allocate_memory: libc::calloc,
            free_memory: libc::free,
            step_finished: None,
            environment: &*log as *const Mutex<Vec<LogMessage>> as *mut c_void,
        });
        let cstr = |s: &str| CString::new(s).map_err(|_| fmu.usage(format!("`{s}` holds a NUL character")));
        let (c_name, c_guid, c_uri) = (cstr(name)?, cstr(&md.guid)?, cstr(&fmu.resource_uri())?);
        // SAFETY: the strings and the callbacks outlive the call (and the instance).
        let component = unsafe {
            (fmu.0.api.instantiate)(
                c_name.as_ptr(),
                binding::CO_SIMULATION,
                c_guid.as_ptr(),
                c_uri.as_ptr(),
                &*callbacks,
                0,
                1,
            )
        };
        let instance = Instance { fmu: fmu.clone(), component, _callbacks: callbacks, log, initialized: false };
        if component.is_null() {
            return Err(FmiError::Call {
                fmu: fmu.file().display().to_string(),
                function: "fmi2Instantiate",
                status: "NULL",
                log: instance.take_log_text(),
            });
        }
        // Debug logging for every category the FMU declares (errors get their reason).
        // SAFETY: zero categories means all.
        let status = unsafe { (fmu.0.api.set_debug_logging)(component, 1, 0, std::ptr::null()) };
        instance.check("fmi2SetDebugLogging", status)?;
        Ok(instance)
    }

    pub fn fmu(&self) -> &Fmu {
        &self.fmu
    }

    /// Everything the FMU logged since the last call that took the log.
    pub fn take_log(&self) -> Vec<LogMessage> {
        std::mem::take(&mut *self.log.lock().unwrap_or_else(|p| p.into_inner()))
    }

    fn take_log_text(&self) -> String {
        let log = self.take_log();
        let bad: Vec<String> =
            log.iter().filter(|m| m.status != "fmi2OK").map(|m| format!("{}: {}", m.status, m.text)).collect();
        let shown = if bad.is_empty() { log.iter().rev().take(3).map(|m| m.text.clone()).collect() } else { bad };
        if shown.is_empty() {
            String::new()
        } else {
            format!(" (it logged: {})", shown.join("; "))
        }
    }

    fn check(&self, function: &'static str, status: Status) -> Result<Status, FmiError> {
        match status {
            binding::OK | binding::WARNING => Ok(status),
            s => Err(FmiError::Call {
                fmu: self.fmu.file().display().to_string(),
                function,
                status: binding::status_name(s),
                log: self.take_log_text(),
            }),
        }
    }

    /// `fmi2SetupExperiment` then `fmi2EnterInitializationMode`.
    pub fn enter_initialization(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<(), FmiError> {
        let api = &self.fmu.0.api;
        // SAFETY: a live component.
        let s = unsafe {
            (api.setup_experiment)(
                self.component,
                tolerance.is_some() as c_int,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s)?;
        let s = unsafe { (api.enter_initialization_mode)(self.component) };
        self.check("fmi2EnterInitializationMode", s)?;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization(&mut self) -> Result<(), FmiError> {
        let s = unsafe { (self.fmu.0.api.exit_initialization_mode)(self.component) };
        self.check("fmi2ExitInitializationMode", s)?;
        self.initialized = true;
        Ok(())
    }

    /// Real values of the variables `vr`.
    pub fn get_real(&self, vr: &[ValueRef], out: &mut [f64]) -> Result<(), FmiError> {
        assert_eq!(vr.len(), out.len());
        let s = unsafe { (self.fmu.0.api.get_real)(self.component, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        self.check("fmi2GetReal", s).map(drop)
    }

    pub fn set_real(&mut self, vr: &[ValueRef], values: &[f64]) -> Result<(), FmiError> {
        assert_eq!(vr.len(), values.len());
        let s = unsafe { (self.fmu.0.api.set_real)(self.component, vr.as_ptr(), vr.len(), values.as_ptr()) };
        self.check("fmi2SetReal", s).map(drop)
    }

    /// `fmi2SetRealInputDerivatives` of one order for the variables `vr`.
    pub fn set_real_input_derivatives(
        &mut self,
        vr: &[ValueRef],
        order: c_int,
        values: &[f64],
    ) -> Result<(), FmiError> {
        let f = self.fmu.0.api.set_real_input_derivatives.ok_or_else(|| {
            self.fmu.usage("the FMU cannot interpolate inputs (canInterpolateInputs is not true)".into())
        })?;
        let orders = vec![order; vr.len()];
        let s = unsafe { f(self.component, vr.as_ptr(), vr.len(), orders.as_ptr(), values.as_ptr()) };
        self.check("fmi2SetRealInputDerivatives", s).map(drop)
    }

    /// The value of `var`, whatever its type.
    pub fn get(&self, var: &Variable) -> Result<Value, FmiError> {
        let vr = [var.value_reference];
        let api = &self.fmu.0.api;
        Ok(match var.kind {
            Type::Real => {
                let mut v = [0.0];
                self.get_real(&vr, &mut v)?;
                Value::Real(v[0])
            }
            Type::Integer | Type::Enumeration => {
                let mut v = [0];
                let s = unsafe { (api.get_integer)(self.component, vr.as_ptr(), 1, v.as_mut_ptr()) };
                self.check("fmi2GetInteger", s)?;
                Value::Integer(v[0])
            }
            Type::Boolean => {
                let mut v = [0];
                let s = unsafe { (api.get_boolean)(self.component, vr.as_ptr(), 1, v.as_mut_ptr()) };
                self.check("fmi2GetBoolean", s)?;
                Value::Boolean(v[0] != 0)
            }
            Type::String => {
                let mut p: [*const c_char; 1] = [std::ptr::null()];
                let s = unsafe { (api.get_string)(self.component, vr.as_ptr(), 1, p.as_mut_ptr()) };
                self.check("fmi2GetString", s)?;
                // SAFETY: the FMU's string is valid until its next call.
                Value::String(if p[0].is_null() {
                    String::new()
                } else {
                    unsafe { CStr::from_ptr(p[0]) }.to_string_lossy().into_owned()
                })
            }
        })
    }

    /// Sets `var` to `value`, which must have its type.
    pub fn set(&mut self, var: &Variable, value: &Value) -> Result<(), FmiError> {
        let vr = [var.value_reference];
        let api = &self.fmu.0.api;
        let (function, s) = match (var.kind, value) {
            (Type::Real, Value::Real(x)) => {
                ("fmi2SetReal", unsafe { (api.set_real)(self.component, vr.as_ptr(), 1, [*x].as_ptr()) })
            }
            (Type::Integer | Type::Enumeration, Value::Integer(i)) => {
                ("fmi2SetInteger", unsafe { (api.set_integer)(self.component, vr.as_ptr(), 1, [*i].as_ptr()) })
            }
            (Type::Boolean, Value::Boolean(b)) => {
                ("fmi2SetBoolean", unsafe { (api.set_boolean)(self.component, vr.as_ptr(), 1, [*b as c_int].as_ptr()) })
            }
            (Type::String, Value::String(text)) => {
                let c = CString::new(text.as_str())
                    .map_err(|_| self.fmu.usage(format!("`{}`: a string with a NUL character", var.name)))?;
                ("fmi2SetString", unsafe { (api.set_string)(self.component, vr.as_ptr(), 1, [c.as_ptr()].as_ptr()) })
            }
            (kind, v) => {
                return Err(self.fmu.usage(format!("`{}` is {kind}; {v:?} is not a value of that type", var.name)));
            }
        };
        self.check(function, s).map(drop)
    }

    /// `fmi2DoStep` from `t` by `h`. `fmi2Discard` is an outcome, not an error: the
    /// FMU ended the step early, and says whether it asks the simulation to end.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Step, FmiError> {
        let api = &self.fmu.0.api;
        let s = unsafe { (api.do_step)(self.component, t, h, 1) };
        if s != binding::DISCARD {
            return self.check("fmi2DoStep", s).map(|_| Step::Complete);
        }
        let mut terminated: c_int = 0;
        let s = unsafe { (api.get_boolean_status)(self.component, binding::TERMINATED, &mut terminated) };
        self.check("fmi2GetBooleanStatus(fmi2Terminated)", s)?;
        let mut last = f64::NAN;
        let s = unsafe { (api.get_real_status)(self.component, binding::LAST_SUCCESSFUL_TIME, &mut last) };
        let reached = if s == binding::OK && last.is_finite() { last } else { t };
        Ok(Step::Discarded { terminated: terminated != 0, reached, log: self.take_log_text() })
    }

    /// `fmi2GetFMUstate`: a copy of the instance's state, to roll back to.
    pub fn get_state(&mut self) -> Result<FmuState, FmiError> {
        let f = self.state_functions()?;
        let mut state: binding::State = std::ptr::null_mut();
        let s = unsafe { (f.get)(self.component, &mut state) };
        self.check("fmi2GetFMUstate", s)?;
        Ok(FmuState { state })
    }

    /// `fmi2GetFMUstate` into an existing state (the FMU overwrites it in place).
    pub fn update_state(&mut self, state: &mut FmuState) -> Result<(), FmiError> {
        let f = self.state_functions()?;
        let s = unsafe { (f.get)(self.component, &mut state.state) };
        self.check("fmi2GetFMUstate", s).map(drop)
    }

    /// `fmi2SetFMUstate`: back to `state` (of this instance).
    pub fn set_state(&mut self, state: &FmuState) -> Result<(), FmiError> {
        let f = self.state_functions()?;
        let s = unsafe { (f.set)(self.component, state.state) };
        self.check("fmi2SetFMUstate", s).map(drop)
    }

    /// `fmi2FreeFMUstate`.
    pub fn free_state(&mut self, mut state: FmuState) -> Result<(), FmiError> {
        let f = self.state_functions()?;
        let s = unsafe { (f.free)(self.component, &mut state.state) };
        self.check("fmi2FreeFMUstate", s).map(drop)
    }

    fn state_functions(&self) -> Result<&binding::StateFunctions, FmiError> {
        self.fmu
            .0
            .api
            .state
            .as_ref()
            .ok_or_else(|| self.fmu.usage("the FMU cannot save its state (canGetAndSetFMUstate is not true)".into()))
    }

    /// `fmi2Reset`: back to the state after instantiation.
    pub fn reset(&mut self) -> Result<(), FmiError> {
        let s = unsafe { (self.fmu.0.api.reset)(self.component) };
        self.initialized = false;
        self.check("fmi2Reset", s).map(drop)
    }
}

/// How a `fmi2DoStep` ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    Complete,
    /// `fmi2Discard`: the step stopped at `reached` (s); `terminated` if the FMU asks
    /// the simulation to end there.
    Discarded {
        terminated: bool,
        reached: f64,
        log: String,
    },
}

/// A saved FMU state (an opaque pointer the FMU owns); free it with
/// [`Instance::free_state`] or it is freed with the instance.
pub struct FmuState {
    state: binding::State,
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: a live component, freed once.
        unsafe {
            if self.initialized {
                (self.fmu.0.api.terminate)(self.component);
            }
            (self.fmu.0.api.free_instance)(self.component);
        }
    }
}

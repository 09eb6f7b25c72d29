//! The FMI 2.0 C interface of a loaded FMU binary (`fmi2Functions.h`): the function
//! pointers, looked up once when the library is loaded.
//!
//! Own thin layer rather than the `fmi` crate: seatdyn needs only Co-Simulation, a
//! logger that formats the FMU's printf-style messages into the error it reports, and
//! a binary that stays loaded while any instance lives; the crate brings Model Exchange,
//! FMI 3.0 and Arrow with it and formats no messages.

use libloading::Library;
use std::ffi::{c_char, c_int, c_uint, c_void};
use std::path::Path;

pub type Component = *mut c_void;
pub type Status = c_int;
pub type Boolean = c_int;
pub type ValueRef = c_uint;
pub type State = *mut c_void;

pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;
pub const PENDING: Status = 5;
pub const CO_SIMULATION: c_int = 1;

/// The name FMI gives a status.
pub fn status_name(s: Status) -> &'static str {
    match s {
        OK => "fmi2OK",
        WARNING => "fmi2Warning",
        DISCARD => "fmi2Discard",
        ERROR => "fmi2Error",
        FATAL => "fmi2Fatal",
        PENDING => "fmi2Pending",
        _ => "an unknown status",
    }
}

/// `fmi2CallbackLogger` (variadic in C; defined in `logger.c`).
pub type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct Callbacks {
    pub logger: Logger,
    pub allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    pub free_memory: unsafe extern "C" fn(*mut c_void),
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub environment: *mut c_void,
}

type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const Callbacks,
    Boolean,
    Boolean,
) -> Component;
type FreeInstance = unsafe extern "C" fn(Component);
type SetDebugLogging = unsafe extern "C" fn(Component, Boolean, usize, *const *const c_char) -> Status;
type SetupExperiment = unsafe extern "C" fn(Component, Boolean, f64, f64, Boolean, f64) -> Status;
type Plain = unsafe extern "C" fn(Component) -> Status;
type GetReal = unsafe extern "C" fn(Component, *const ValueRef, usize, *mut f64) -> Status;
type SetReal = unsafe extern "C" fn(Component, *const ValueRef, usize, *const f64) -> Status;
type GetInteger = unsafe extern "C" fn(Component, *const ValueRef, usize, *mut c_int) -> Status;
type SetInteger = unsafe extern "C" fn(Component, *const ValueRef, usize, *const c_int) -> Status;
type GetString = unsafe extern "C" fn(Component, *const ValueRef, usize, *mut *const c_char) -> Status;
type SetString = unsafe extern "C" fn(Component, *const ValueRef, usize, *const *const c_char) -> Status;
type GetState = unsafe extern "C" fn(Component, *mut State) -> Status;
type SetState = unsafe extern "C" fn(Component, State) -> Status;
type FreeState = unsafe extern "C" fn(Component, *mut State) -> Status;
type SetInputDerivatives = unsafe extern "C" fn(Component, *const ValueRef, usize, *const c_int, *const f64) -> Status;
type DoStep = unsafe extern "C" fn(Component, f64, f64, Boolean) -> Status;
type GetRealStatus = unsafe extern "C" fn(Component, c_int, *mut f64) -> Status;
type GetBooleanStatus = unsafe extern "C" fn(Component, c_int, *mut Boolean) -> Status;

/// `fmi2StatusKind` values.
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
pub const TERMINATED: c_int = 3;

/// The rollback functions, present when the FMU declares `canGetAndSetFMUstate`.
pub struct StateFunctions {
    pub get: GetState,
    pub set: SetState,
    pub free: FreeState,
}

/// A loaded FMU binary. The pointers stay valid while `_library` is loaded.
pub struct Api {
    pub instantiate: Instantiate,
    pub free_instance: FreeInstance,
    pub set_debug_logging: SetDebugLogging,
    pub setup_experiment: SetupExperiment,
    pub enter_initialization_mode: Plain,
    pub exit_initialization_mode: Plain,
    pub terminate: Plain,
    pub reset: Plain,
    pub get_real: GetReal,
    pub set_real: SetReal,
    pub get_integer: GetInteger,
    pub set_integer: SetInteger,
    pub get_boolean: GetInteger,
    pub set_boolean: SetInteger,
    pub get_string: GetString,
    pub set_string: SetString,
    pub set_real_input_derivatives: Option<SetInputDerivatives>,
    pub do_step: DoStep,
    pub get_real_status: GetRealStatus,
    pub get_boolean_status: GetBooleanStatus,
    pub state: Option<StateFunctions>,
    _library: Library,
}

/// The Python runtime an FMU made by pythonfmu runs in (its execution tool): its binary
/// leaves the Python C API to the host process. Loaded once, with its symbols global,
/// from `SEATDYN_LIBPYTHON` or the first `libpython3.x` the system has.
fn python_runtime() -> Result<(), String> {
    use libloading::os::unix::{Library as UnixLibrary, RTLD_GLOBAL, RTLD_NOW};
    use std::sync::OnceLock;
    static RUNTIME: OnceLock<Result<UnixLibrary, String>> = OnceLock::new();
    RUNTIME
        .get_or_init(|| {
            let mut names: Vec<String> = std::env::var("SEATDYN_LIBPYTHON").into_iter().collect();
            names.push("libpython3.so".into());
            names.extend((8..=14).rev().map(|minor| format!("libpython3.{minor}.so.1.0")));
            for name in &names {
                // SAFETY: the Python shared library's initialisers are benign.
                if let Ok(lib) = unsafe { UnixLibrary::open(Some(name), RTLD_NOW | RTLD_GLOBAL) } {
                    return Ok(lib);
                }
            }
            Err(format!("no Python runtime found (tried {}; set SEATDYN_LIBPYTHON)", names.join(", ")))
        })
        .as_ref()
        .map(drop)
        .map_err(Clone::clone)
}

impl Api {
    /// Loads the binary at `path` and looks up the Co-Simulation functions;
    /// `with_state` also the FMU-state functions, `with_derivatives` the input
    /// derivatives; `python`: the FMU runs in Python (pythonfmu), whose runtime is
    /// loaded first.
    pub fn load(path: &Path, with_state: bool, with_derivatives: bool, python: bool) -> Result<Api, String> {
        if python {
            python_runtime().map_err(|e| format!("cannot load {}: it runs in Python, and {e}", path.display()))?;
        }
        // SAFETY: loading a library runs its initialisers; an FMU's binary is trusted
        // code by the FMI contract (the importer runs it anyway).
        let library = unsafe { Library::new(path) }.map_err(|e| format!("cannot load {}: {e}", path.display()))?;
        macro_rules! get {
            ($name:literal) => {
                // SAFETY: the symbol's type is the one fmi2FunctionTypes.h declares.
                *unsafe { library.get(concat!($name, "\0").as_bytes()) }
                    .map_err(|e| format!("{} does not export {}: {e}", path.display(), $name))?
            };
        }
        let state = if with_state {
            Some(StateFunctions {
                get: get!("fmi2GetFMUstate"),
                set: get!("fmi2SetFMUstate"),
                free: get!("fmi2FreeFMUstate"),
            })
        } else {
            None
        };
        let set_real_input_derivatives =
            if with_derivatives { Some(get!("fmi2SetRealInputDerivatives")) } else { None };
        Ok(Api {
            instantiate: get!("fmi2Instantiate"),
            free_instance: get!("fmi2FreeInstance"),
            set_debug_logging: get!("fmi2SetDebugLogging"),
            setup_experiment: get!("fmi2SetupExperiment"),
            enter_initialization_mode: get!("fmi2EnterInitializationMode"),
            exit_initialization_mode: get!("fmi2ExitInitializationMode"),
            terminate: get!("fmi2Terminate"),
            reset: get!("fmi2Reset"),
            get_real: get!("fmi2GetReal"),
            set_real: get!("fmi2SetReal"),
            get_integer: get!("fmi2GetInteger"),
            set_integer: get!("fmi2SetInteger"),
            get_boolean: get!("fmi2GetBoolean"),
            set_boolean: get!("fmi2SetBoolean"),
            get_string: get!("fmi2GetString"),
            set_string: get!("fmi2SetString"),
            set_real_input_derivatives,
            do_step: get!("fmi2DoStep"),
            get_real_status: get!("fmi2GetRealStatus"),
            get_boolean_status: get!("fmi2GetBooleanStatus"),
            state,
            _library: library,
        })
    }
}

//! The FMI 2.0.x and 3.0.x C functions this crate calls, declared after the standards'
//! `fmi2FunctionTypes.h` and `fmi3FunctionTypes.h` (x86_64 Linux: `fmi2Boolean` is `int`,
//! `fmi3Boolean` is C `bool`, value references are `unsigned int` / `uint32_t`).

use std::ffi::{c_char, c_int, c_uint, c_void};

use libloading::Library;

/// `fmi2Status` / `fmi3Status` (same numbering; `fmi2Pending` = 5 exists in FMI 2.0 only).
pub type Status = c_int;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const FATAL: Status = 4;

pub fn status_name(version: crate::FmiVersion, status: Status) -> String {
    let p = match version {
        crate::FmiVersion::V2 => "fmi2",
        crate::FmiVersion::V3 => "fmi3",
    };
    match status {
        0 => format!("{p}OK"),
        1 => format!("{p}Warning"),
        2 => format!("{p}Discard"),
        3 => format!("{p}Error"),
        4 => format!("{p}Fatal"),
        5 if p == "fmi2" => "fmi2Pending".to_string(),
        n => format!("unknown status {n}"),
    }
}

pub type Handle = *mut c_void;

// ---- FMI 2.0 ----

/// `fmi2Type`: `fmi2CoSimulation`.
pub const FMI2_COSIMULATION: c_int = 1;

/// `fmi2CallbackLogger`; variadic, so implemented in C (`src/fmi2_logger.c`).
pub type Fmi2Logger =
    unsafe extern "C" fn(Handle, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    pub logger: Fmi2Logger,
    pub allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    pub free_memory: unsafe extern "C" fn(*mut c_void),
    pub step_finished: Option<unsafe extern "C" fn(Handle, Status)>,
    pub component_environment: Handle,
}

unsafe extern "C" {
    pub fn lockstep_fmi2_logger(
        env: Handle,
        instance_name: *const c_char,
        status: Status,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    pub fn calloc(nobj: usize, size: usize) -> *mut c_void;
    pub fn free(obj: *mut c_void);
}

type Vr = c_uint;

/// The FMI 2.0 co-simulation functions (the state ones only if declared capable).
pub struct Fmi2 {
    pub instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const Fmi2CallbackFunctions,
        c_int,
        c_int,
    ) -> Handle,
    pub free_instance: unsafe extern "C" fn(Handle),
    pub setup_experiment: unsafe extern "C" fn(Handle, c_int, f64, f64, c_int, f64) -> Status,
    pub enter_initialization_mode: unsafe extern "C" fn(Handle) -> Status,
    pub exit_initialization_mode: unsafe extern "C" fn(Handle) -> Status,
    pub terminate: unsafe extern "C" fn(Handle) -> Status,
    pub get_real: unsafe extern "C" fn(Handle, *const Vr, usize, *mut f64) -> Status,
    pub get_integer: unsafe extern "C" fn(Handle, *const Vr, usize, *mut c_int) -> Status,
    pub get_boolean: unsafe extern "C" fn(Handle, *const Vr, usize, *mut c_int) -> Status,
    pub set_real: unsafe extern "C" fn(Handle, *const Vr, usize, *const f64) -> Status,
    pub set_integer: unsafe extern "C" fn(Handle, *const Vr, usize, *const c_int) -> Status,
    pub set_boolean: unsafe extern "C" fn(Handle, *const Vr, usize, *const c_int) -> Status,
    pub do_step: unsafe extern "C" fn(Handle, f64, f64, c_int) -> Status,
    pub state: Option<Fmi2State>,
}

/// `fmi2GetFMUstate`, `fmi2SetFMUstate`, `fmi2FreeFMUstate`, `fmi2SerializedFMUstateSize`,
/// `fmi2SerializeFMUstate`, `fmi2DeSerializeFMUstate`.
pub struct Fmi2State {
    pub get: unsafe extern "C" fn(Handle, *mut Handle) -> Status,
    pub set: unsafe extern "C" fn(Handle, Handle) -> Status,
    pub free: unsafe extern "C" fn(Handle, *mut Handle) -> Status,
    pub size: unsafe extern "C" fn(Handle, Handle, *mut usize) -> Status,
    pub serialize: unsafe extern "C" fn(Handle, Handle, *mut c_char, usize) -> Status,
    pub deserialize: unsafe extern "C" fn(Handle, *const c_char, usize, *mut Handle) -> Status,
}

// ---- FMI 3.0 ----

/// `fmi3LogMessageCallback`.
pub type Fmi3Logger = unsafe extern "C" fn(Handle, Status, *const c_char, *const c_char);

/// `fmi3IntermediateUpdateCallback`.
pub type Fmi3IntermediateUpdate =
    unsafe extern "C" fn(Handle, f64, bool, bool, bool, bool, *mut bool, *mut f64);

/// The FMI 3.0 co-simulation functions (the state ones only if declared capable).
pub struct Fmi3 {
    #[allow(clippy::type_complexity)]
    pub instantiate_co_simulation: unsafe extern "C" fn(
        *const c_char,
        *const c_char,
        *const c_char,
        bool,
        bool,
        bool,
        bool,
        *const u32,
        usize,
        Handle,
        Option<Fmi3Logger>,
        Option<Fmi3IntermediateUpdate>,
    ) -> Handle,
    pub free_instance: unsafe extern "C" fn(Handle),
    pub enter_initialization_mode:
        unsafe extern "C" fn(Handle, bool, f64, f64, bool, f64) -> Status,
    pub exit_initialization_mode: unsafe extern "C" fn(Handle) -> Status,
    pub terminate: unsafe extern "C" fn(Handle) -> Status,
    pub get_float64: unsafe extern "C" fn(Handle, *const u32, usize, *mut f64, usize) -> Status,
    pub get_int32: unsafe extern "C" fn(Handle, *const u32, usize, *mut i32, usize) -> Status,
    pub get_int64: unsafe extern "C" fn(Handle, *const u32, usize, *mut i64, usize) -> Status,
    pub get_uint64: unsafe extern "C" fn(Handle, *const u32, usize, *mut u64, usize) -> Status,
    /// Declared with `u8` values so that a byte other than 0/1 from the FMU is no Rust `bool`.
    pub get_boolean: unsafe extern "C" fn(Handle, *const u32, usize, *mut u8, usize) -> Status,
    pub set_float64: unsafe extern "C" fn(Handle, *const u32, usize, *const f64, usize) -> Status,
    pub set_int32: unsafe extern "C" fn(Handle, *const u32, usize, *const i32, usize) -> Status,
    pub set_int64: unsafe extern "C" fn(Handle, *const u32, usize, *const i64, usize) -> Status,
    pub set_uint64: unsafe extern "C" fn(Handle, *const u32, usize, *const u64, usize) -> Status,
    pub set_boolean: unsafe extern "C" fn(Handle, *const u32, usize, *const bool, usize) -> Status,
    pub do_step: unsafe extern "C" fn(
        Handle,
        f64,
        f64,
        bool,
        *mut bool,
        *mut bool,
        *mut bool,
        *mut f64,
    ) -> Status,
    pub state: Option<Fmi3State>,
}

/// `fmi3GetFMUState`, `fmi3SetFMUState`, `fmi3FreeFMUState`, `fmi3SerializedFMUStateSize`,
/// `fmi3SerializeFMUState`, `fmi3DeserializeFMUState`.
pub struct Fmi3State {
    pub get: unsafe extern "C" fn(Handle, *mut Handle) -> Status,
    pub set: unsafe extern "C" fn(Handle, Handle) -> Status,
    pub free: unsafe extern "C" fn(Handle, *mut Handle) -> Status,
    pub size: unsafe extern "C" fn(Handle, Handle, *mut usize) -> Status,
    pub serialize: unsafe extern "C" fn(Handle, Handle, *mut u8, usize) -> Status,
    pub deserialize: unsafe extern "C" fn(Handle, *const u8, usize, *mut Handle) -> Status,
}

/// Resolves one symbol as a function pointer of type `T`; `Err(name)` if absent.
///
/// # Safety
/// `T` must be the C function's true type.
unsafe fn sym<T: Copy>(lib: &Library, name: &'static str) -> Result<T, &'static str> {
    let mut z = Vec::with_capacity(name.len() + 1);
    z.extend_from_slice(name.as_bytes());
    z.push(0);
    unsafe { lib.get::<T>(&z).map(|s| *s).map_err(|_| name) }
}

impl Fmi2 {
    /// # Safety
    /// `lib` must be an FMI 2.0 binary.
    pub unsafe fn resolve(lib: &Library, with_state: bool) -> Result<Fmi2, &'static str> {
        unsafe {
            Ok(Fmi2 {
                instantiate: sym(lib, "fmi2Instantiate")?,
                free_instance: sym(lib, "fmi2FreeInstance")?,
                setup_experiment: sym(lib, "fmi2SetupExperiment")?,
                enter_initialization_mode: sym(lib, "fmi2EnterInitializationMode")?,
                exit_initialization_mode: sym(lib, "fmi2ExitInitializationMode")?,
                terminate: sym(lib, "fmi2Terminate")?,
                get_real: sym(lib, "fmi2GetReal")?,
                get_integer: sym(lib, "fmi2GetInteger")?,
                get_boolean: sym(lib, "fmi2GetBoolean")?,
                set_real: sym(lib, "fmi2SetReal")?,
                set_integer: sym(lib, "fmi2SetInteger")?,
                set_boolean: sym(lib, "fmi2SetBoolean")?,
                do_step: sym(lib, "fmi2DoStep")?,
                state: if with_state {
                    Some(Fmi2State {
                        get: sym(lib, "fmi2GetFMUstate")?,
                        set: sym(lib, "fmi2SetFMUstate")?,
                        free: sym(lib, "fmi2FreeFMUstate")?,
                        size: sym(lib, "fmi2SerializedFMUstateSize")?,
                        serialize: sym(lib, "fmi2SerializeFMUstate")?,
                        deserialize: sym(lib, "fmi2DeSerializeFMUstate")?,
                    })
                } else {
                    None
                },
            })
        }
    }
}

impl Fmi3 {
    /// # Safety
    /// `lib` must be an FMI 3.0 binary.
    pub unsafe fn resolve(lib: &Library, with_state: bool) -> Result<Fmi3, &'static str> {
        unsafe {
            Ok(Fmi3 {
                instantiate_co_simulation: sym(lib, "fmi3InstantiateCoSimulation")?,
                free_instance: sym(lib, "fmi3FreeInstance")?,
                enter_initialization_mode: sym(lib, "fmi3EnterInitializationMode")?,
                exit_initialization_mode: sym(lib, "fmi3ExitInitializationMode")?,
                terminate: sym(lib, "fmi3Terminate")?,
                get_float64: sym(lib, "fmi3GetFloat64")?,
                get_int32: sym(lib, "fmi3GetInt32")?,
                get_int64: sym(lib, "fmi3GetInt64")?,
                get_uint64: sym(lib, "fmi3GetUInt64")?,
                get_boolean: sym(lib, "fmi3GetBoolean")?,
                set_float64: sym(lib, "fmi3SetFloat64")?,
                set_int32: sym(lib, "fmi3SetInt32")?,
                set_int64: sym(lib, "fmi3SetInt64")?,
                set_uint64: sym(lib, "fmi3SetUInt64")?,
                set_boolean: sym(lib, "fmi3SetBoolean")?,
                do_step: sym(lib, "fmi3DoStep")?,
                state: if with_state {
                    Some(Fmi3State {
                        get: sym(lib, "fmi3GetFMUState")?,
                        set: sym(lib, "fmi3SetFMUState")?,
                        free: sym(lib, "fmi3FreeFMUState")?,
                        size: sym(lib, "fmi3SerializedFMUStateSize")?,
                        serialize: sym(lib, "fmi3SerializeFMUState")?,
                        deserialize: sym(lib, "fmi3DeserializeFMUState")?,
                    })
                } else {
                    None
                },
            })
        }
    }
}

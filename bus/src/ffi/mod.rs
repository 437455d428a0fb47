//! The C ABI of the participant loop: a participant written in C, or in Python through
//! `ctypes`, serves a role of a run exactly as a Rust service does (released step by step,
//! reading its inputs stamped k, publishing its output stamped k, acknowledging, its output
//! in the mailbox for a takeover). An application exports the ABI from a `cdylib` of its own
//! with [`export_c_abi!`](crate::export_c_abi) (the library knows the application's sample
//! types, so the bus's ports stay typed); [`C_HEADER`] is its header, `lockstep.h`.
//!
//! The launcher starts a role with `exec = [...]` in the scenario's directory with the
//! environment variables [`ARGS_ENV`] (the arguments a Rust service process gets, as a JSON
//! array of strings) and [`CDYLIB_ENV`] (the library's path, when the application names it);
//! the program calls `ls_context_json` for its role, step and parameters, then `ls_serve`
//! with its callbacks, and exits with the code `ls_serve` returned.

use crate::app::App;
use crate::cli::service::ServiceArgs;
use crate::scenario::Scenario;
use crate::serve::process::serve_role;
use crate::step::foreign::{set_failure, Callbacks, InitFn, RestoreFn, StepFn};
use clap::Parser;
use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::OnceLock;

pub use crate::transport::protocol::{ARGS_ENV, CDYLIB_ENV};
/// Version of the ABI below (`ls_participant.abi_version`).
pub const ABI_VERSION: u32 = 1;

/// `ls_participant`: what a foreign participant declares (see [`C_HEADER`]).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct LsParticipant {
    /// [`ABI_VERSION`].
    pub abi_version: u32,
    /// iceoryx2 type name of the output sample.
    pub output_type: *const c_char,
    /// `sizeof` the output sample.
    pub output_size: usize,
    /// Number of inputs.
    pub n_inputs: usize,
    /// Type names of the inputs, in the service's order.
    pub input_types: *const *const c_char,
    /// Sizes of the inputs.
    pub input_sizes: *const usize,
    /// Initial output (plants; may be null).
    pub init: Option<InitFn>,
    /// Step k.
    pub step: Option<StepFn>,
    /// Handover from the last published output.
    pub restore: Option<RestoreFn>,
    /// Passed back to every callback.
    pub user: *mut c_void,
}

/// `ls_serve`'s return values (also the process's exit codes the launcher understands).
pub mod serve_code {
    use crate::serve::process::exit_code;
    /// The run completed.
    pub const STOPPED: i32 = exit_code::STOPPED as i32;
    /// The participant could not start (the message says why).
    pub const SETUP: i32 = exit_code::SETUP as i32;
    /// This participant faulted (the scheduler was told).
    pub const FAULTED: i32 = exit_code::FAULTED as i32;
    /// The run was aborted elsewhere.
    pub const ABORTED: i32 = exit_code::ABORTED as i32;
}

#[derive(Parser)]
#[command(no_binary_name = true)]
struct Args {
    #[command(flatten)]
    service: ServiceArgs,
}

fn service_args() -> Result<ServiceArgs, String> {
    let text = std::env::var(ARGS_ENV).map_err(|_| {
        format!("{ARGS_ENV} is not set: a foreign participant is started by the launcher (a role with `exec`)")
    })?;
    let argv: Vec<String> = serde_json::from_str(&text)
        .map_err(|e| format!("{ARGS_ENV} is not a JSON array of strings: {e}"))?;
    Args::try_parse_from(argv)
        .map(|a| a.service)
        .map_err(|e| format!("{ARGS_ENV}: {e}"))
}

unsafe fn text(p: *const c_char, what: &str) -> Result<String, String> {
    if p.is_null() {
        return Err(format!("{what} is null"));
    }
    // SAFETY: the caller passes a NUL-terminated string (checked non-null above).
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map(str::to_string)
        .map_err(|_| format!("{what} is not UTF-8"))
}

/// The callbacks a declaration holds, checked for the ABI version and null pointers.
///
/// # Safety
/// `p` points at a valid `ls_participant` whose strings and arrays hold what it says.
unsafe fn callbacks(p: *const LsParticipant) -> Result<Callbacks, String> {
    if p.is_null() {
        return Err("ls_serve: the participant is null".into());
    }
    // SAFETY: non-null, valid by the caller's contract.
    let p = unsafe { *p };
    if p.abi_version != ABI_VERSION {
        return Err(format!(
            "ls_serve: the participant was built for ABI version {}, this library is version {ABI_VERSION}",
            p.abi_version
        ));
    }
    let (Some(step), Some(restore)) = (p.step, p.restore) else {
        return Err("ls_serve: `step` and `restore` must both be given".into());
    };
    // SAFETY: as documented, for every pointer below.
    let output = (
        unsafe { text(p.output_type, "output_type") }?,
        p.output_size,
    );
    let mut inputs = Vec::with_capacity(p.n_inputs);
    for i in 0..p.n_inputs {
        if p.input_types.is_null() || p.input_sizes.is_null() {
            return Err("ls_serve: input_types and input_sizes must be given".into());
        }
        // SAFETY: arrays of n_inputs elements.
        let (name, size) = unsafe { (*p.input_types.add(i), *p.input_sizes.add(i)) };
        inputs.push((unsafe { text(name, "an input type") }?, size));
    }
    Ok(Callbacks {
        user: p.user,
        init: p.init,
        step,
        restore,
        output,
        inputs,
    })
}

fn write_err(err: *mut c_char, len: usize, message: &str) {
    if err.is_null() || len == 0 {
        return;
    }
    let n = message.len().min(len - 1);
    // SAFETY: the caller gives a buffer of `len` bytes; we write n < len bytes and a NUL.
    unsafe {
        core::ptr::copy_nonoverlapping(message.as_ptr(), err.cast::<u8>(), n);
        *err.add(n) = 0;
    }
}

/// `ls_serve`: serves this process's role until the run ends (see [`serve_code`]).
///
/// # Safety
/// `p` as for [`LsParticipant`]; `err` a writable buffer of `err_len` bytes (or null).
pub unsafe fn serve(app: &App, p: *const LsParticipant, err: *mut c_char, err_len: usize) -> i32 {
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        // SAFETY: forwarded from the caller.
        let cb = unsafe { callbacks(p) }?;
        let args = service_args()?.role_args();
        crate::launcher::logs::log_to(&args.out, &args.log_name());
        let end = serve_role(app, &args, Some(cb)).map_err(|e| e.to_string())?;
        Ok::<_, String>(i32::from(end.exit_code()))
    }));
    match result {
        Ok(Ok(code)) => code,
        Ok(Err(e)) => {
            write_err(err, err_len, &e);
            serve_code::SETUP
        }
        Err(_) => {
            write_err(err, err_len, "ls_serve panicked");
            serve_code::SETUP
        }
    }
}

/// `ls_context_json`: `{"role", "epoch", "dt_s", "params"}` of this process's role as JSON,
/// or `{"error": "..."}`; valid until the process exits.
pub fn context_json(app: &App) -> *const c_char {
    static TEXT: OnceLock<CString> = OnceLock::new();
    TEXT.get_or_init(|| {
        let json = context(app).unwrap_or_else(|e| serde_json::json!({ "error": e }));
        CString::new(json.to_string()).unwrap_or_default()
    })
    .as_ptr()
}

fn context(app: &App) -> Result<serde_json::Value, String> {
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    let args = service_args()?;
    let c = &args.common;
    let scenario =
        Scenario::load(&c.scenario, &app.registry, c.overrides()).map_err(|e| e.to_string())?;
    let role = scenario
        .roles
        .get(&args.role)
        .ok_or_else(|| format!("scenario has no role `{}`", args.role))?;
    let params = serde_json::to_value(&role.params).map_err(|e| e.to_string())?;
    let entry = role
        .entry(&app.registry)
        .ok_or_else(|| format!("unknown service `{}`", role.service))?;
    let reads: Vec<_> = role
        .reads
        .iter()
        .zip(&entry.input_infos)
        .map(|(topic, info)| table_json(topic, info))
        .collect();
    Ok(serde_json::json!({
        "role": args.role,
        "service": role.service,
        "epoch": args.epoch,
        "takeover": args.takeover,
        "dt_s": scenario.run.dt_s,
        "n_steps": scenario.run.n_steps,
        "params": params,
        "leads": entry.leads,
        "reads": reads,
        "writes": table_json(&role.writes, &entry.output.info),
    }))
}

/// A topic's table as the context gives it: topic, type name, struct name, size and fields
/// (name, kind as declared topics spell it, offset, unit), from which a participant can lay
/// out its samples without generated code.
fn table_json(topic: &str, info: &crate::base::topic::generate::TopicInfo) -> serde_json::Value {
    let fields: Vec<_> = info
        .fields
        .iter()
        .map(|f| {
            let mut kind = String::new();
            f.kind.write_spelling(&mut kind);
            serde_json::json!({"name": f.name, "kind": kind, "offset": f.offset, "unit": f.unit})
        })
        .collect();
    serde_json::json!({
        "topic": topic,
        "type_name": info.type_name,
        "struct_name": info.struct_name,
        "size": info.size,
        "fields": fields,
    })
}

/// The role's parameter `key` as a number (`ls_param_f64`): 0 and `*value` set if it is one,
/// 1 if the role has no such parameter (or the context could not be read), 2 if it is not a
/// number.
///
/// # Safety
/// `key` a NUL-terminated string, `value` writable.
pub unsafe fn param_f64(app: &App, key: *const c_char, value: *mut f64) -> i32 {
    static CONTEXT: OnceLock<Option<serde_json::Value>> = OnceLock::new();
    let ctx = CONTEXT.get_or_init(|| context(app).ok());
    // SAFETY: forwarded from the caller.
    let Ok(key) = (unsafe { text(key, "the key") }) else {
        return 1;
    };
    match ctx.as_ref().and_then(|c| c["params"].get(key.as_str())) {
        None => 1,
        Some(v) => match v.as_f64() {
            Some(x) if !value.is_null() => {
                // SAFETY: non-null, writable by the caller's contract.
                unsafe { *value = x };
                0
            }
            _ => 2,
        },
    }
}

/// `ls_fail`: the message of the fault a callback is about to return non-zero for.
///
/// # Safety
/// `message` is null or a NUL-terminated string.
pub unsafe fn fail(message: *const c_char) {
    // SAFETY: forwarded from the caller.
    let text = unsafe { text(message, "the message") }.unwrap_or_else(|e| e);
    set_failure(text);
}

/// Exports the C ABI (`ls_serve`, `ls_context_json`, `ls_param_f64`, `ls_fail`) from an application's
/// `cdylib`, for the [`App`] its function `$app` returns.
#[macro_export]
macro_rules! export_c_abi {
    ($app:path) => {
        /// Serves this process's role (see `lockstep.h`).
        ///
        /// # Safety
        /// As `lockstep::ffi::serve`.
        #[no_mangle]
        pub unsafe extern "C" fn ls_serve(
            p: *const $crate::ffi::LsParticipant,
            err: *mut ::core::ffi::c_char,
            err_len: usize,
        ) -> i32 {
            // SAFETY: forwarded from the caller.
            unsafe { $crate::ffi::serve(&$app(), p, err, err_len) }
        }

        /// This process's role, epoch, step and parameters as JSON (see `lockstep.h`).
        #[no_mangle]
        pub extern "C" fn ls_context_json() -> *const ::core::ffi::c_char {
            $crate::ffi::context_json(&$app())
        }

        /// The role's numeric parameter `key` (see `lockstep.h`).
        ///
        /// # Safety
        /// As `lockstep::ffi::param_f64`.
        #[no_mangle]
        pub unsafe extern "C" fn ls_param_f64(
            key: *const ::core::ffi::c_char,
            value: *mut f64,
        ) -> i32 {
            // SAFETY: forwarded from the caller.
            unsafe { $crate::ffi::param_f64(&$app(), key, value) }
        }

        /// The message of a failing callback (see `lockstep.h`).
        ///
        /// # Safety
        /// As `lockstep::ffi::fail`.
        #[no_mangle]
        pub unsafe extern "C" fn ls_fail(message: *const ::core::ffi::c_char) {
            // SAFETY: forwarded from the caller.
            unsafe { $crate::ffi::fail(message) }
        }
    };
}

/// The header of the C ABI, `lockstep.h` (checked in as `bus/include/lockstep.h`).
pub const C_HEADER: &str = r#"/* lockstep: the C ABI of the participant loop. The text of lockstep::ffi::C_HEADER (a test keeps this file equal to it); do not edit. */
#ifndef LOCKSTEP_H
#define LOCKSTEP_H

#include <stddef.h>
#include <stdint.h>

#define LS_ABI_VERSION 1

/* Return values of ls_serve (exit with them). */
#define LS_STOPPED 0 /* the run completed */
#define LS_SETUP 1   /* could not start: err says why */
#define LS_FAULTED 2 /* this participant faulted; the scheduler was told */
#define LS_ABORTED 3 /* the run was aborted elsewhere */

/* Callbacks return 0, or call ls_fail(message) and return non-zero. Samples are the
 * #[repr(C)] structs of the application's generated header; their first field is the
 * step stamp, which the bus sets before the callback: leave it as it is. */
typedef int32_t (*ls_init_fn)(void *user, void *output);
typedef int32_t (*ls_step_fn)(void *user, uint64_t step, const void *const *inputs, void *output);
typedef int32_t (*ls_restore_fn)(void *user, const void *last_output);

typedef struct ls_participant {
    uint32_t abi_version;          /* LS_ABI_VERSION */
    const char *output_type;       /* type name of the output, e.g. DEMO_CONTROL_TYPE_NAME */
    size_t output_size;            /* sizeof the output struct */
    size_t n_inputs;               /* inputs, in the service's order */
    const char *const *input_types;
    const size_t *input_sizes;
    ls_init_fn init;               /* initial output of a plant; may be NULL */
    ls_step_fn step;               /* step k: inputs stamped k -> output */
    ls_restore_fn restore;         /* take over the state of the last published output */
    void *user;                    /* passed back to every callback */
} ls_participant;

/* Serves this process's role of the run (the launcher set LOCKSTEP_ARGS) until it ends. */
int32_t ls_serve(const ls_participant *participant, char *err, size_t err_len);
/* {"role", "service", "epoch", "takeover", "dt_s", "n_steps", "params"} or {"error"}, JSON. */
const char *ls_context_json(void);
/* The role's parameter `key` as a number: 0 (and *value set), 1 no such parameter, 2 not a number. */
int32_t ls_param_f64(const char *key, double *value);
/* The message of the fault a callback is about to return non-zero for. */
void ls_fail(const char *message);

#endif /* LOCKSTEP_H */
"#;

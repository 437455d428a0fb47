//! Participants written in another language: a [`ForeignParticipant`] is a [`Participant`]
//! whose `init`, `step` and `restore` are C callbacks (a C program, or Python through
//! `ctypes`), run by the same [`ParticipantStepper`] and participant loop as a Rust one: the
//! same stamps, mailboxes, takeover, NaN check and faults. Its samples are the types of the
//! registered service the role names, so the bus's ports stay typed; the callbacks get
//! pointers to those `#[repr(C)]` samples. See [`crate::ffi`] for the C ABI.

use crate::base::topic::Topic;
use crate::step::participant::{BuildContext, BuildError, InputSet, Participant, StepError};
use crate::step::raw::{RawParticipant, RawStepper, RawTypes};
use crate::step::stepper::{ParticipantStepper, RolePorts, Stepper, StepperError};
use iceoryx2::config::Config;
use iceoryx2::prelude::*;
use std::cell::RefCell;
use std::ffi::c_void;
use std::marker::PhantomData;

/// `init(user, output)`: writes the initial output (plants only).
pub type InitFn = unsafe extern "C" fn(*mut c_void, *mut u8) -> i32;
/// `step(user, k, inputs, output)`: step k; `inputs[i]` points at input i, stamped k.
pub type StepFn = unsafe extern "C" fn(*mut c_void, u64, *const *const u8, *mut u8) -> i32;
/// `restore(user, last_output)`: takes over the state of the last published output.
pub type RestoreFn = unsafe extern "C" fn(*mut c_void, *const u8) -> i32;

/// What a foreign participant declares: its callbacks, and the type name and size of each
/// sample it was compiled against (checked against the service's own types).
#[derive(Debug, Clone)]
pub struct Callbacks {
    /// Opaque pointer passed back to every callback.
    pub user: *mut c_void,
    /// Initial output (may be absent: the output starts all zeros).
    pub init: Option<InitFn>,
    /// The step.
    pub step: StepFn,
    /// The handover.
    pub restore: RestoreFn,
    /// Output type name and size.
    pub output: (String, usize),
    /// Input type names and sizes, in order.
    pub inputs: Vec<(String, usize)>,
}

// SAFETY: the callbacks run on the thread that owns the participant loop; the user pointer
// is the foreign side's and only ever handed back to it on that thread.
unsafe impl Send for Callbacks {}

thread_local! {
    static FAILURE: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// A foreign callback's fault message (the C ABI's `ls_fail`), read after it returns non-zero.
pub fn set_failure(message: String) {
    FAILURE.with(|f| *f.borrow_mut() = Some(message));
}

fn take_failure(what: &str, code: i32) -> StepError {
    let message = FAILURE
        .with(|f| f.borrow_mut().take())
        .unwrap_or_else(|| "no message (the participant did not call ls_fail)".to_string());
    StepError::Foreign {
        call: what.to_string(),
        code,
        message,
    }
}

/// A participant behind the C ABI, of input set `I`, output `O`, leading if `LEADS`.
pub struct ForeignParticipant<I, O, const LEADS: bool> {
    callbacks: Callbacks,
    _types: PhantomData<(I, O)>,
}

impl<I: InputSet, O: Topic, const LEADS: bool> Participant for ForeignParticipant<I, O, LEADS> {
    type Input = I;
    type Output = O;
    const LEADS: bool = LEADS;

    fn build(ctx: &BuildContext) -> Result<Self, BuildError> {
        Err(BuildError::Refused(format!(
            "role `{}`: a foreign participant is built by its own process (the C ABI), not from a scenario",
            ctx.role
        )))
    }

    fn init(&mut self, out: &mut O) -> Result<(), StepError> {
        let Some(init) = self.callbacks.init else {
            return Ok(());
        };
        // SAFETY: the callback was declared for output type O (checked in `build_stepper`);
        // `out` is a valid, writable O for the call.
        let code = unsafe { init(self.callbacks.user, core::ptr::from_mut(out).cast()) };
        if code == 0 {
            Ok(())
        } else {
            Err(take_failure("init", code))
        }
    }

    fn step(&mut self, k: u64, input: &I, out: &mut O) -> Result<(), StepError> {
        let inputs = input.pointers();
        // SAFETY: as in `init`; `inputs[i]` points at input i of the declared types, valid
        // for the call.
        let code = unsafe {
            (self.callbacks.step)(
                self.callbacks.user,
                k,
                inputs.as_ptr(),
                core::ptr::from_mut(out).cast(),
            )
        };
        if code == 0 {
            Ok(())
        } else {
            Err(take_failure("step", code))
        }
    }

    fn restore(&mut self, last: &O) -> Result<(), StepError> {
        // SAFETY: as in `init`, `last` a valid O for the call.
        let code = unsafe {
            (self.callbacks.restore)(self.callbacks.user, core::ptr::from_ref(last).cast())
        };
        if code == 0 {
            Ok(())
        } else {
            Err(take_failure("restore", code))
        }
    }
}

/// The foreign side declared other samples than the service's (`ours`: its inputs' and
/// output's type names and sizes).
fn check_types(
    service: &str,
    ours: &[(String, usize)],
    out: &(String, usize),
    cb: &Callbacks,
) -> Result<(), BuildError> {
    let show = |v: &[(String, usize)]| {
        v.iter()
            .map(|(n, s)| format!("{n} ({s} bytes)"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if cb.output != *out {
        return Err(BuildError::Mismatch(format!(
            "service `{service}` publishes {} ({} bytes); the foreign participant was built for {} ({} bytes)",
            out.0, out.1, cb.output.0, cb.output.1
        )));
    }
    if cb.inputs != ours {
        return Err(BuildError::Mismatch(format!(
            "service `{service}` reads [{}]; the foreign participant was built for [{}]",
            show(ours),
            show(&cb.inputs)
        )));
    }
    Ok(())
}

fn typed_check<I: InputSet, O: Topic>(service: &str, cb: &Callbacks) -> Result<(), BuildError> {
    let ours: Vec<(String, usize)> = I::type_names()
        .into_iter()
        .map(str::to_string)
        .zip(I::sizes())
        .collect();
    let out = (O::TYPE_NAME.to_string(), core::mem::size_of::<O>());
    check_types(service, &ours, &out, cb)
}

/// A participant behind the C ABI on samples known by their tables (declared topics).
struct ForeignRaw(Callbacks);

impl RawParticipant for ForeignRaw {
    fn init(&mut self, out: &mut [u8]) -> Result<(), StepError> {
        let Some(init) = self.0.init else {
            return Ok(());
        };
        // SAFETY: the callback was declared for this output's type and size (checked in
        // `build_raw_stepper`); `out` holds that many writable bytes.
        let code = unsafe { init(self.0.user, out.as_mut_ptr()) };
        if code == 0 {
            Ok(())
        } else {
            Err(take_failure("init", code))
        }
    }

    fn step(&mut self, k: u64, inputs: &[Vec<u8>], out: &mut [u8]) -> Result<(), StepError> {
        let mut p = [core::ptr::null(); 6];
        for (p, i) in p.iter_mut().zip(inputs) {
            *p = i.as_ptr();
        }
        // SAFETY: as in `init`; `p[i]` points at input i's bytes, of its declared size.
        let code = unsafe { (self.0.step)(self.0.user, k, p.as_ptr(), out.as_mut_ptr()) };
        if code == 0 {
            Ok(())
        } else {
            Err(take_failure("step", code))
        }
    }

    fn restore(&mut self, last: &[u8]) -> Result<(), StepError> {
        // SAFETY: as in `init`, `last` the output's bytes.
        let code = unsafe { (self.0.restore)(self.0.user, last.as_ptr()) };
        if code == 0 {
            Ok(())
        } else {
            Err(take_failure("restore", code))
        }
    }
}

/// A stepper of the foreign participant `callbacks` for a role on declared topics (samples
/// of `types`).
pub fn build_raw_stepper(
    ctx: &BuildContext,
    service: &str,
    spec: &RolePorts,
    types: RawTypes<'_>,
    config: &Config,
    callbacks: Callbacks,
) -> Result<Box<dyn Stepper>, StepperError> {
    let (inputs, output) = (types.inputs, types.output);
    if inputs.len() > 6 {
        return Err(BuildError::Refused(format!(
            "role `{}` reads {} topics; a foreign participant reads at most 6",
            ctx.role,
            inputs.len()
        ))
        .into());
    }
    let ours: Vec<(String, usize)> = inputs
        .iter()
        .map(|i| (i.type_name.to_string(), i.size))
        .collect();
    check_types(
        service,
        &ours,
        &(output.type_name.to_string(), output.size),
        &callbacks,
    )?;
    Ok(Box::new(RawStepper::new(
        ForeignRaw(callbacks),
        &ctx.role,
        spec,
        types,
        config,
    )?))
}

/// A stepper of the foreign participant `callbacks` for a role of a service reading `I`
/// and publishing `O` (shared memory only: a foreign participant is a process of its own).
pub fn build_stepper<I: InputSet, O: Topic, const LEADS: bool>(
    ctx: &BuildContext,
    service: &str,
    spec: &RolePorts,
    config: &Config,
    callbacks: Callbacks,
) -> Result<Box<dyn Stepper>, StepperError> {
    typed_check::<I, O>(service, &callbacks)?;
    let participant = ForeignParticipant::<I, O, LEADS> {
        callbacks,
        _types: PhantomData,
    };
    Ok(Box::new(
        ParticipantStepper::<_, ipc::Service>::with_participant(
            participant,
            &ctx.role,
            spec,
            config,
        )?,
    ))
}

//! lockstep-fmi against the Reference FMUs (built once from third_party/reference-fmus by
//! scripts/build-reference-fmus.sh) and FMPy, plus broken FMUs made here.

mod bad;
mod compare;
mod state;
mod support;

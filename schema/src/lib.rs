//! Bus sample types, service names and layout hashes shared by every refuel process.
//!
//! Every bus sample is declared once with [`topic!`]: the macro defines the `#[repr(C)]`
//! struct and its field table ([`Topic::FIELDS`]), from which the CSV header, the NaN check,
//! the layout hash and the generated C header / Python module are all made.
//! The iceoryx2 type name is `refuel::<Name>/v<N>/<hash16>`; `tests/layout.rs` recomputes the
//! hash from the table and fails when the literal is stale.
#![warn(missing_docs)]

pub mod control;
pub mod field;
pub mod generate;
pub mod layout;
pub mod physics;
pub mod topic;

pub use field::{Field, FieldKind, FieldType, Value};
pub use layout::{layout_hash, layout_text, split_type_name, TypeNameParts};
pub use topic::{check_type_name, first_non_finite, visit_values, Topic};

#[doc(hidden)]
pub use iceoryx2;

//! Test-only fixture participants (never shipped by the product).

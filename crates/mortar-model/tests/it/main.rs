//! Integration tests of `mortar-model`: one binary, one module per area.

mod fit;
mod properties;
mod radius;
mod refusals;
mod serde_roundtrip;
mod values;

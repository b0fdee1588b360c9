//! Library of the integration suite: the exact-rational reference
//! ([`exact`]), shared by the integration tests (`integration/`) and the
//! accuracy report (`src/bin/accuracy-report.rs`).

pub mod exact;
pub mod stress_set;

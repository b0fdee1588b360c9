//! The integration suite: one binary, topical modules.

mod cli;
mod cli_designs;
mod cli_field;
mod designs;
pub(crate) use eca_tests::exact;
mod exact_vs_core;
mod field_exact;
mod fuzz_cli;
mod hardening;
mod invariants;
mod lattice;
mod paper_facts;
mod prescription;
mod stress;
mod sub_aperture;
mod validation;

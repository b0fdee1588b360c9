//! The integration suite: one binary, topical modules.

mod cli;
mod exact;
mod exact_vs_core;
mod invariants;
mod paper_facts;

//! The integration suite: one binary, topical modules.

mod cli;
mod paper_facts;

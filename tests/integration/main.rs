//! The integration suite: one binary, topical modules.

mod paper_facts;

//! `docs/config.md` documents every key of both description formats: its
//! key tables are compared with the schema the loader checks files against
//! (one source of truth; this test fails when they drift).

use std::collections::BTreeSet;
use std::path::Path;

use eca_io::config::{DESIGN_SCHEMA, Kind, SCHEMA, TEXT_SET_KEYS};

/// The keys of the Markdown table rows (`| \`key\` | …`) under `heading`,
/// up to the next `## ` heading; `relay.N.key` is read as `relay.key`.
fn documented(doc: &str, heading: &str) -> BTreeSet<String> {
    let start = doc
        .find(&format!("\n{heading}\n"))
        .unwrap_or_else(|| panic!("docs/config.md has no `{heading}`"));
    let rest = &doc[start + heading.len() + 2..];
    let section = &rest[..rest.find("\n## ").unwrap_or(rest.len())];
    section
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split('`').next())
        .map(|k| k.replace(".N.", "."))
        .collect()
}

fn schema_keys(schema: &[eca_io::config::Field]) -> BTreeSet<String> {
    schema
        .iter()
        .filter(|f| !matches!(f.kind, Kind::Section | Kind::SectionList))
        .map(|f| f.path.to_owned())
        .collect()
}

fn doc() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/config.md");
    std::fs::read_to_string(path).expect("docs/config.md")
}

#[test]
fn every_micro_lens_key_is_documented_and_nothing_else() {
    let doc = doc();
    let got = documented(&doc, "## Micro-lens cameras");
    let want = schema_keys(SCHEMA);
    assert!(want.len() > 20, "the schema lists {} keys", want.len());
    assert_eq!(got, want, "docs/config.md vs the micro-lens schema");
    // Every numeric key of the core and every text key --set takes is in it.
    for k in eca_core::spec::NUMERIC_KEYS.iter().chain(TEXT_SET_KEYS) {
        assert!(got.contains(*k), "`{k}` is not documented");
    }
}

#[test]
fn every_design_key_is_documented_and_nothing_else() {
    let doc = doc();
    let got = documented(&doc, "## General designs");
    let want = schema_keys(DESIGN_SCHEMA);
    assert!(want.len() > 25, "the schema lists {} keys", want.len());
    assert_eq!(got, want, "docs/config.md vs the design schema");
    for k in eca_core::design::DESIGN_KEYS {
        assert!(got.contains(*k), "`{k}` is not documented");
    }
}

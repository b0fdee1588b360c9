//! `eca presets`: the embedded presets.

use super::write_table;
use crate::args::PresetsArgs;
use crate::columns::{self, Column};
use crate::config::{PRESETS, load_preset};
use crate::error::Result;

eca_io::columns! {
    /// The columns of the preset list. `assumed` lists the keys whose values
    /// are assumed rather than published, separated by `;`.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum PresetColumn {
        Name => "name",
        Description => "description",
        Source => "source",
        Assumed => "assumed",
    }
}

pub(super) fn run(args: PresetsArgs) -> Result<()> {
    let cols = columns::select::<PresetColumn>(args.columns.columns.as_deref(), "presets", &[])?;
    let mut specs = Vec::new();
    for p in PRESETS {
        specs.push(load_preset(p.name)?.0);
    }
    write_table(&args.output, |out, _| {
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        out.header(&names)?;
        for (p, spec) in PRESETS.iter().zip(&specs) {
            for &c in &cols {
                match c {
                    PresetColumn::Name => out.str(p.name)?,
                    PresetColumn::Description => out.str(spec.description())?,
                    PresetColumn::Source => out.str(spec.source())?,
                    PresetColumn::Assumed => out.str(&spec.assumed().join(";"))?,
                }
            }
            out.end_row()?;
        }
        Ok(())
    })
}

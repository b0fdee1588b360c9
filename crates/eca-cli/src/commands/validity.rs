//! `eca validity`: each virtual camera's chief rays traced through the real
//! surfaces of its main lens's prescription, against the first-order
//! camera (docs/validity.md).

use super::{Progress, load_model, write_table};
use crate::args::ValidityArgs;
use crate::columns::{self, Column};
use crate::csvout::CsvOut;
use crate::error::{CliError, Result};

pub use eca_io::tables::ValidityColumn;

pub(super) fn run(args: ValidityArgs) -> Result<()> {
    let cols = columns::select::<ValidityColumn>(args.columns.columns.as_deref(), "validity", &[])?;
    let (_, model) = load_model(&args.source)?;
    let Some(eca) = model.as_micro_lens() else {
        return Err(CliError::input(
            "`eca validity` works on micro-lens cameras of the section model (not on \
             two-dimensional lattices or general designs yet)",
        ));
    };
    if eca.camera_spec().prescription().is_none() {
        return Err(CliError::input(
            "`eca validity` needs a real main lens: give [main_lens] a prescription \
             (docs/config.md, \"A prescription as the main lens\")",
        ));
    }
    write_table(&args.output, |out: &mut CsvOut<'_>, to_terminal| {
        out.header(&cols.iter().map(|c| c.name()).collect::<Vec<_>>())?;
        let progress = Progress::new(eca.len() as u64, 2_000, to_terminal, "validity");
        for i in 0..eca.len() {
            let (Some(first), Some(v)) =
                (eca.camera(i), eca_core::validity::camera(eca, i, args.rays))
            else {
                continue;
            };
            for &c in &cols {
                eca_io::tables::validity_value(c, i, &first, &v).write(out)?;
            }
            out.end_row()?;
            progress.inc(1);
        }
        progress.finish();
        Ok(())
    })
}

//! `eca lens`: the first-order data of a lens prescription (a Zemax `.zmx`
//! file or the toolkit's TOML form), as one CSV row.

use super::write_table;
use crate::args::LensArgs;
use crate::columns::{self, Column};
use crate::error::Result;

pub use eca_io::tables::LensColumn;

pub(super) fn run(args: LensArgs) -> Result<()> {
    let cols = columns::select::<LensColumn>(args.columns.columns.as_deref(), "lens", &[])?;
    let lens = eca_io::prescription::load(&args.prescription, "--prescription")?;
    let data = lens.first_order();
    write_table(&args.output, |out, _| {
        out.header(&cols.iter().map(|c| c.name()).collect::<Vec<_>>())?;
        for &c in &cols {
            eca_io::tables::lens_value(c, &data).write(out)?;
        }
        out.end_row()?;
        Ok(())
    })
}

//! Sweeps over main-lens positions.
//!
//! A sweep keeps the sensor side (pairing and grouping) and redoes only the
//! main-lens part at each position ([`Eca::with_main_lens_position`]); the
//! cameras' layouts are computed once for the whole sweep
//! ([`Eca::with_layout_table`]) when there are at most [`LAYOUT_TABLE_MAX`]
//! cameras.
//! [`Eca::sweep`] runs on the calling thread; with the `rayon` feature,
//! [`Eca::par_sweep`] spreads the positions over rayon's thread pool and
//! returns the results in position order.

use alloc::vec::Vec;

use super::Eca;
use crate::spec::SpecError;

/// The most cameras for which a sweep keeps a layout table (32 MB).
pub const LAYOUT_TABLE_MAX: usize = 1 << 20;

impl Eca {
    /// The ECA a sweep over main-lens positions should start from: this one
    /// with its layout table ([`Eca::with_layout_table`]) when it has at most
    /// [`LAYOUT_TABLE_MAX`] cameras, so that the steps pair once. What
    /// [`Eca::sweep`] and `Eca::par_sweep` do; a front end stepping the lens
    /// itself calls it first.
    ///
    /// ```
    /// use eca_core::{CameraSpec, Eca};
    /// let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
    /// let base = eca.sweep_base();
    /// let step = base.with_main_lens_position(120.0)?;
    /// assert_eq!(step.camera(5), eca.with_main_lens_position(120.0)?.camera(5));
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn sweep_base(&self) -> Eca {
        if self.len() <= LAYOUT_TABLE_MAX {
            self.with_layout_table()
        } else {
            self.clone()
        }
    }
}

impl Eca {
    /// `f` of the ECA at each main-lens position `H_z` (mm), in order.
    ///
    /// Fails on the first invalid position (no main lens, or a position out
    /// of range), naming it.
    ///
    /// ```
    /// use eca_core::{CameraSpec, Eca};
    /// let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
    /// let first = eca.sweep(&[81.0, 100.0, 200.0], |e| e.camera(0).unwrap().centre.on_plane())?;
    /// assert_eq!(first.len(), 3);
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn sweep<T>(&self, positions: &[f64], f: impl Fn(&Eca) -> T) -> Result<Vec<T>, SpecError> {
        let base = self.sweep_base();
        positions
            .iter()
            .map(|&h| base.with_main_lens_position(h).map(|e| f(&e)))
            .collect()
    }

    /// [`Eca::sweep`] on rayon's thread pool: the same results, in the same
    /// order, computed in parallel.
    ///
    /// ```
    /// use eca_core::{CameraSpec, Eca};
    /// let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
    /// let positions: Vec<f64> = (0..100).map(|i| 81.0 + i as f64).collect();
    /// let f = |e: &Eca| e.cameras().map(|c| c.view_direction).sum::<f64>();
    /// assert_eq!(eca.par_sweep(&positions, f)?, eca.sweep(&positions, f)?);
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    #[cfg(feature = "rayon")]
    pub fn par_sweep<T: Send>(
        &self,
        positions: &[f64],
        f: impl Fn(&Eca) -> T + Sync,
    ) -> Result<Vec<T>, SpecError> {
        use rayon::prelude::*;
        let base = self.sweep_base();
        positions
            .par_iter()
            .map(|&h| base.with_main_lens_position(h).map(|e| f(&e)))
            .collect()
    }
}

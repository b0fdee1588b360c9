//! The continuous camera family of an ECA: camera centres and ideal
//! sensors are affine in the camera index, which makes field queries
//! O(k + 1) (docs/model.md, "Field properties").

/// The continuous camera family: camera `τ` has centre value `c0 + τ dc` and
/// ideal sensor `[l0 + τ de, h0 + τ de]`; `pixel` is the ideal virtual
/// pixel width. Values are positions on their planes (x, or slopes at
/// infinity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Family {
    /// Centre value at `τ = 0`.
    pub c0: f64,
    /// Centre step per unit `τ`.
    pub dc: f64,
    /// Lower sensor edge at `τ = 0`.
    pub l0: f64,
    /// Upper sensor edge at `τ = 0`.
    pub h0: f64,
    /// Sensor edge step per unit `τ`.
    pub de: f64,
    /// Ideal virtual pixel width (> 0).
    pub pixel: f64,
}

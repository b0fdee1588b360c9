//! # eca-viz: the desktop explorer of Equivalent Camera Arrays
//!
//! An eframe app (wgpu renderer) that shows a light-field camera and its
//! ECA (Mignard-Debise, Restrepo, Ihrke, IEEE TCI 2017) in six views — the
//! optical layout (Fig. 6), the phase space (Fig. 7, drawn by a custom
//! instanced wgpu pipeline), the property plots (Figs. 8–12), the fit of
//! the main lens to a rays file (Figs. 15–16), the micro-lens lattice of a
//! two-dimensional camera, and the camera and its ECA in 3D (a depth-tested
//! wgpu line pipeline) — while the main lens moves. The same UI renders headlessly (offscreen wgpu, a
//! software adapter is fine) for figures and tests.
//!
//! Architecture (three separate things):
//! * [`state`] — what the user chose (serde, persisted);
//! * [`model`] — what is derived from it (the ECA, its field, cells,
//!   curves), recomputed only when the state it depends on changes;
//!   [`design_model`] the same for general designs (paper Sec. IV-A,
//!   Fig. 3) and micro-lens cameras that need the general path;
//! * [`gpu`] — GPU resources, built once per renderer.
//!
//! Views ([`views`]) draw the derived model; [`app`] ties them together;
//! [`headless`] renders the app offscreen.

pub mod app;
pub mod browser;
pub mod cli;
pub mod derived;
pub mod design_model;
pub mod export;
pub mod gpu;
pub mod headless;
pub mod model;
pub mod state;
pub mod views;

pub use app::ExplorerApp;
pub use state::{State, View};

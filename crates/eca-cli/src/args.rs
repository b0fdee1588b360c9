//! Command-line arguments (clap derive). Raw arguments only: turning them
//! into a validated job is the work of [`crate::commands`].

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// `eca`: first-order properties of light-field cameras through their
/// Equivalent Camera Array (Mignard-Debise, Restrepo, Ihrke, IEEE TCI 2017).
///
/// Tables are CSV: lengths in mm, angles in degrees (`_deg`), shortest
/// round-trip numbers, `inf`/`-inf` for infinities, an empty cell for an
/// undefined value.
#[derive(Debug, Parser)]
#[command(name = "eca", version, propagate_version = true, max_term_width = 100)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// One row per virtual camera: centre, virtual sensor, pitches, view
    /// direction, angle of view, depth of field.
    Cameras(CamerasArgs),
    /// The planes P_W (micro-lens images), Q_W (pixel images) and the main
    /// lens' front focal plane, with their nature (paper Table II).
    Planes(PlanesArgs),
    /// Any numeric parameter over a range: the per-camera table for each step
    /// (the varied value first), or one summary row per step.
    Sweep(SweepArgs),
    /// Field properties along the axis (or a parallel line), one row per
    /// depth: cameras seeing, real and theoretical baselines and accuracies,
    /// depth of field.
    Axis(AxisArgs),
    /// Field properties over a 2D (x, z) region, as CSV or a PNG heat map.
    Map(MapArgs),
    /// Phase-space cells of the two-aperture elements at an evaluation plane.
    PhaseSpace(PhaseSpaceArgs),
    /// The built-in camera presets: name, description, source.
    Presets(PresetsArgs),
    /// Check a camera description and print a readable summary.
    Validate(ValidateArgs),
    /// Simulated ray data: the world ray of every pixel for each main-lens
    /// displacement, from the first-order model (paper Sec. VI), with
    /// optional noise and tilt.
    SimulateRays(SimulateRaysArgs),
    /// The equivalent physical camera array (paper Sec. VII-A): for a chosen
    /// focal length, the sensor distance and pixel pitch of a real camera at
    /// each virtual camera's centre, with its aperture, that samples the same
    /// rays.
    Physical(PhysicalArgs),
    /// Fit the main lens (f_H, L_H, H_z at ΔZ = 0) and the MLA shift t_p to
    /// ray data, measured or simulated: the paper's global weighted
    /// least-squares fit (Sec. VI, eq. 11).
    Fit(FitArgs),
    /// One row per two-aperture element (pixel, DMU element): the images of
    /// both apertures and, with vignetting, the element's effective aperture.
    Elements(CamerasArgs),
    /// The f-number matching check (paper Sec. IV-C), whether an exact ECA
    /// exists, and how the chosen pairing rule and vignetting change the ECA
    /// against the paper's straight-behind rule.
    Matching(CamerasArgs),
    /// The full two-dimensional grid of virtual cameras (configs with a y
    /// extent): centres and view directions in x and y.
    Grid(CamerasArgs),
    /// Multi-focus arrays (two-dimensional lattices): per depth, the lens
    /// types in focus, the best type and its blur, the virtual depth and the
    /// effective resolution ratio; with --types, one row per lens type
    /// (focal length, planes, depth of field).
    Focus(FocusArgs),
    /// Depth from disparity between two cameras of a two-dimensional
    /// lattice ECA: the depth and its uncertainty for a measured disparity,
    /// or the table of depth per disparity step.
    Depth(DepthArgs),
    /// Two-dimensional lattices: which cameras see points in 3D, and their
    /// real baseline.
    See(SeeArgs),
    /// The first-order data of a lens prescription (Zemax .zmx or TOML):
    /// focal length, focal points, principal planes, pupils, f-number.
    Lens(LensArgs),
    /// How far the first-order model holds for a real main lens: each
    /// virtual camera's chief rays traced through the prescription's
    /// surfaces (real centre, view direction, angle of view, spread and
    /// deviation from the first-order camera).
    Validity(ValidityArgs),
    /// A comparison of designs (paper Sec. V in spirit): number of cameras,
    /// baseline, angle of view, depth of field, and the field properties on
    /// the axis at a common distance in front of each camera.
    Compare(CompareArgs),
}

/// Arguments of `eca compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Presets to compare, comma-separated (default: every preset).
    #[arg(long, value_name = "A,B,...")]
    pub presets: Option<String>,
    /// Object distance (mm) in front of each camera's last optic (its
    /// object-side principal plane; the DMU plane without main optics).
    #[arg(
        long,
        value_name = "MM",
        default_value = "1000",
        allow_hyphen_values = true
    )]
    pub distance: f64,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// Which camera to use: a preset or a config file, with overrides.
#[derive(Debug, Args, Clone, Default)]
pub struct CameraSource {
    /// A built-in preset (see `eca presets`).
    #[arg(long, value_name = "NAME", conflicts_with = "config")]
    pub preset: Option<String>,
    /// A config file, TOML (.toml) or JSON (.json).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override a parameter, e.g. `--set main_lens.position=120` (repeatable).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub sets: Vec<String>,
}

/// Where the output goes.
#[derive(Debug, Args, Clone, Default)]
pub struct OutputArgs {
    /// Write to FILE instead of stdout (atomically: nothing is left behind
    /// on failure).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// Which columns to compute.
#[derive(Debug, Args, Clone, Default)]
pub struct ColumnArgs {
    /// Compute and print only these columns, in this order (comma-separated).
    #[arg(long, value_name = "A,B,...")]
    pub columns: Option<String>,
}

/// Arguments of `eca lens`.
#[derive(Debug, Args)]
pub struct LensArgs {
    /// The lens: a Zemax sequential file (.zmx) or a TOML prescription
    /// (.toml; docs/config.md, "Lens prescriptions").
    #[arg(long, value_name = "FILE")]
    pub prescription: std::path::PathBuf,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// Arguments of `eca validity`.
#[derive(Debug, Args)]
pub struct ValidityArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    /// Chief rays traced per camera (spread evenly over its extent).
    #[arg(long, value_name = "N", default_value_t = 101, allow_hyphen_values = true, value_parser = rays_per_camera)]
    pub rays: u32,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// `--rays`: 2 to 100 000.
fn rays_per_camera(s: &str) -> Result<u32, String> {
    match s.trim().parse::<u32>() {
        Ok(n) if (2..=100_000).contains(&n) => Ok(n),
        _ => Err(format!(
            "`{s}` is out of range: allowed an integer from 2 to 100000"
        )),
    }
}

/// Arguments of `eca cameras`.
#[derive(Debug, Args)]
pub struct CamerasArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
    /// Only the cameras of this lens type (multi-focus arrays; type 0 is the
    /// `[mla]` lens).
    #[arg(long, value_name = "T")]
    pub lens_type: Option<u8>,
}

/// Arguments of `eca planes`.
#[derive(Debug, Args)]
pub struct PlanesArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// Arguments of `eca physical`.
#[derive(Debug, Args)]
pub struct PhysicalArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    /// Focal length of the physical cameras (mm, finite, nonzero).
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub focal_length: String,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// Arguments of `eca sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    /// The parameter and range: KEY=START:STOP:N gives N values from START
    /// to STOP inclusive (e.g. main_lens.position=81:200:1000).
    #[arg(long, value_name = "KEY=START:STOP:N")]
    pub vary: String,
    /// Logarithmic spacing (START and STOP > 0) instead of linear.
    #[arg(long)]
    pub log: bool,
    /// One row per step (ranges, depth of field, planes) instead of one row
    /// per camera and step.
    #[arg(long)]
    pub summary: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// Arguments of `eca axis`.
#[derive(Debug, Args)]
pub struct AxisArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    /// First depth z (mm), with --to and --steps.
    #[arg(long, value_name = "Z", allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// Last depth z (mm), inclusive.
    #[arg(long, value_name = "Z", allow_hyphen_values = true, requires = "from")]
    pub to: Option<f64>,
    /// Number of depths from --from to --to inclusive.
    #[arg(long, value_name = "N", requires = "from", allow_hyphen_values = true, value_parser = whole_number)]
    pub steps: Option<u64>,
    /// Depths as a comma-separated list (mm; `inf` for the point at infinity).
    #[arg(long, value_name = "Z1,Z2,...", allow_hyphen_values = true)]
    pub at: Option<String>,
    /// Depths from a file, one z (mm) or `inf` per line (`#` comments).
    #[arg(long, value_name = "FILE")]
    pub at_file: Option<PathBuf>,
    /// Transversal position of the line (mm); 0 is the optical axis.
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub x: Option<f64>,
    /// Second transversal position of the line (mm; two-dimensional
    /// lattice cameras).
    #[arg(long, value_name = "Y", allow_hyphen_values = true)]
    pub y: Option<f64>,
    /// Only the cameras of this lens type (two-dimensional lattice cameras).
    #[arg(long, value_name = "T")]
    pub lens_type: Option<u8>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// Arguments of `eca focus`.
#[derive(Debug, Args)]
pub struct FocusArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    /// One row per lens type instead of one per depth.
    #[arg(long, conflicts_with_all = ["from", "at", "at_file"])]
    pub types: bool,
    /// First depth z (mm), with --to and --steps.
    #[arg(long, value_name = "Z", allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// Last depth z (mm), inclusive.
    #[arg(long, value_name = "Z", allow_hyphen_values = true, requires = "from")]
    pub to: Option<f64>,
    /// Number of depths from --from to --to inclusive.
    #[arg(long, value_name = "N", requires = "from", allow_hyphen_values = true, value_parser = whole_number)]
    pub steps: Option<u64>,
    /// Depths as a comma-separated list (mm).
    #[arg(long, value_name = "Z1,Z2,...", allow_hyphen_values = true)]
    pub at: Option<String>,
    /// Depths from a file, one z (mm) per line (`#` comments).
    #[arg(long, value_name = "FILE")]
    pub at_file: Option<PathBuf>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// Arguments of `eca see`.
#[derive(Debug, Args)]
pub struct SeeArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    /// Points `X,Y,Z` (mm), separated by `;`.
    #[arg(long, value_name = "X,Y,Z;...", allow_hyphen_values = true)]
    pub at: String,
    /// Only the cameras of this lens type.
    #[arg(long, value_name = "T")]
    pub lens_type: Option<u8>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// Arguments of `eca depth`.
#[derive(Debug, Args)]
pub struct DepthArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    /// The two cameras, by index (`eca cameras`' `camera` column).
    #[arg(long, value_name = "I,J")]
    pub cameras: String,
    /// Measured disparity `u_i − u_j` in virtual pixels: `DX` or `DX,DY`
    /// (comma-separated list of measurements with `;`).
    #[arg(
        long,
        value_name = "DX[,DY]",
        allow_hyphen_values = true,
        conflicts_with = "from"
    )]
    pub disparity: Option<String>,
    /// Standard uncertainty of the disparity (virtual pixels, per axis).
    #[arg(
        long,
        value_name = "PX",
        default_value = "0.1",
        allow_hyphen_values = true
    )]
    pub sigma: f64,
    /// Depth-resolution table: first disparity (virtual pixels along the
    /// baseline), with --to and --steps.
    #[arg(long, value_name = "D", allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// Last disparity of the table, inclusive.
    #[arg(long, value_name = "D", allow_hyphen_values = true, requires = "from")]
    pub to: Option<f64>,
    /// Number of disparities of the table.
    #[arg(long, value_name = "N", requires = "from", allow_hyphen_values = true, value_parser = whole_number)]
    pub steps: Option<u64>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// Output format of `eca map`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MapFormat {
    /// One CSV row per grid point.
    Csv,
    /// A heat map of one --quantity.
    Png,
}

/// Arguments of `eca map`.
#[derive(Debug, Args)]
pub struct MapArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    /// The plane of the map: `xz` (the section; any camera), or for a
    /// two-dimensional lattice camera also `yz` and `xy` (at a depth).
    #[arg(long, value_name = "PLANE", default_value = "xz")]
    pub plane: MapPlane,
    /// The plane's position (mm): y of an `xz` map, x of a `yz` map (both
    /// default 0, lattice cameras only), the depth z of an `xy` map
    /// (required there).
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub at: Option<f64>,
    /// Range along x START:STOP (mm), inclusive (`xz` and `xy` maps).
    #[arg(long, value_name = "X0:X1", allow_hyphen_values = true)]
    pub x_range: Option<String>,
    /// Range along y START:STOP (mm), inclusive (`yz` and `xy` maps).
    #[arg(long, value_name = "Y0:Y1", allow_hyphen_values = true)]
    pub y_range: Option<String>,
    /// Axial range START:STOP (mm), inclusive (`xz` and `yz` maps).
    #[arg(long, value_name = "Z0:Z1", allow_hyphen_values = true)]
    pub z_range: Option<String>,
    /// Grid points along x.
    #[arg(long, value_name = "N", default_value_t = 200, allow_hyphen_values = true, value_parser = whole_usize)]
    pub nx: usize,
    /// Grid points along y.
    #[arg(long, value_name = "N", default_value_t = 200, allow_hyphen_values = true, value_parser = whole_usize)]
    pub ny: usize,
    /// Grid points along z.
    #[arg(long, value_name = "N", default_value_t = 200, allow_hyphen_values = true, value_parser = whole_usize)]
    pub nz: usize,
    /// Lattice cameras: only the cameras of this lens type.
    #[arg(long, value_name = "T")]
    pub lens_type: Option<u8>,
    /// Output format (default: png when -o ends in .png, else csv).
    #[arg(long, value_name = "FORMAT")]
    pub format: Option<MapFormat>,
    /// The quantity of a PNG map (a column name of `eca axis`, default
    /// baseline_mm).
    #[arg(long, value_name = "COLUMN")]
    pub quantity: Option<String>,
    /// Logarithmic colour scale for a PNG map.
    #[arg(long)]
    pub log: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// The plane of an `eca map`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MapPlane {
    /// The x–z plane (at y = `--at`, default 0).
    Xz,
    /// The y–z plane (at x = `--at`, default 0).
    Yz,
    /// The x–y plane at the depth z = `--at`.
    Xy,
}

/// A named evaluation plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NamedPlane {
    /// P_W, the plane of the micro-lens images.
    Pw,
    /// Q_W, the plane of the pixel images.
    Qw,
}

/// Arguments of `eca phase-space`.
#[derive(Debug, Args)]
pub struct PhaseSpaceArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    /// The evaluation plane z (mm).
    #[arg(
        long,
        value_name = "Z",
        allow_hyphen_values = true,
        conflicts_with = "plane"
    )]
    pub plane_z: Option<f64>,
    /// The evaluation plane by name.
    #[arg(long, value_name = "PLANE")]
    pub plane: Option<NamedPlane>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// Arguments of `eca presets`.
#[derive(Debug, Args)]
pub struct PresetsArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub columns: ColumnArgs,
}

/// Arguments of `eca validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
}

/// Arguments of `eca simulate-rays`.
#[derive(Debug, Args)]
pub struct SimulateRaysArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    /// Main-lens displacements ΔZ (mm, added to main_lens.position):
    /// FROM:TO:N gives N values from FROM to TO inclusive.
    #[arg(long, value_name = "FROM:TO:N", allow_hyphen_values = true)]
    pub displacements: String,
    /// Standard deviation of Gaussian noise on the ray points' x and z (mm),
    /// and on the ray directions' angle (rad) unless --noise-angle is given.
    #[arg(
        long,
        value_name = "SIGMA",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub noise: f64,
    /// Standard deviation of Gaussian noise on the ray directions' angle
    /// (degrees); default: --noise, taken in radians.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub noise_angle: Option<f64>,
    /// Seed of the noise generator (the same seed gives the same file).
    #[arg(long, value_name = "S", default_value_t = 0, allow_hyphen_values = true, value_parser = whole_number)]
    pub seed: u64,
    /// Tilt of the main lens' axis relative to the MLA (degrees, about the
    /// lens' back principal point): a misalignment the model does not have.
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub tilt: f64,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
}

/// Arguments of `eca fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub source: CameraSource,
    /// The rays file (CSV, the columns of `eca simulate-rays`).
    #[arg(long, value_name = "FILE")]
    pub rays: PathBuf,
    /// Exclude this many sub-views at each end of the sub-view range (the
    /// paper ignores the outer-most ones).
    #[arg(long, value_name = "N", default_value_t = 0, allow_hyphen_values = true, value_parser = whole_u32)]
    pub exclude: u32,
    /// Also write a PNG of measured (squares) against fitted (lines)
    /// properties per displacement (the paper's Figs. 15 and 16).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArgs,
}

/// A whole number for an integer option, with what is allowed in the error
/// (clap prints it after the option and the value).
fn whole_number(s: &str) -> Result<u64, String> {
    s.trim()
        .parse::<u64>()
        .map_err(|_| format!("allowed: a whole number from 0 to {}", u64::MAX))
}

fn whole_usize(s: &str) -> Result<usize, String> {
    s.trim()
        .parse::<usize>()
        .map_err(|_| format!("allowed: a whole number from 0 to {}", usize::MAX))
}

fn whole_u32(s: &str) -> Result<u32, String> {
    s.trim()
        .parse::<u32>()
        .map_err(|_| format!("allowed: a whole number from 0 to {}", u32::MAX))
}

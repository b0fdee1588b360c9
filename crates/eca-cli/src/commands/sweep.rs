//! `eca sweep`: a numeric parameter over a range.
//!
//! Rows are streamed step by step, so memory stays constant for sweeps of
//! any length. A main-lens position sweep reuses the sensor side of the ECA
//! ([`Eca::with_main_lens_position`]); any other parameter re-validates the
//! description at each step. Every step is checked before the first row is
//! written, so a bad step fails the run without partial output.

use eca_core::spec::{CameraSpec, NUMERIC_KEYS, closest_key};
use eca_core::{Camera, Eca};

use super::cameras::{self, CameraColumn, Lead};
use super::{Progress, load, write_table};
use crate::args::SweepArgs;
use crate::columns::{self, Column};
use crate::config::{self, Loaded};
use crate::csvout::CsvOut;
use crate::error::{CliError, Result};

/// Keys whose values are counts (integers).
const COUNT_KEYS: &[&str] = &["sensor.pixels", "mla.lenses"];

/// The sweep range of `--vary KEY=START:STOP:N` (and `--log`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vary {
    /// The varied parameter (one of [`NUMERIC_KEYS`]).
    pub key: &'static str,
    /// First value.
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of values (≥ 1).
    pub steps: u64,
    /// Logarithmic spacing.
    pub log: bool,
}

impl Vary {
    /// Parses `KEY=START:STOP:N`.
    pub fn parse(text: &str, log: bool) -> Result<Vary> {
        let bad = |why: &str| CliError::input(format!("--vary {text}: {why}"));
        let Some((key, range)) = text.split_once('=') else {
            return Err(bad(
                "expected KEY=START:STOP:N (e.g. main_lens.position=81:200:1000)",
            ));
        };
        let key = key.trim();
        let Some(&key) = NUMERIC_KEYS.iter().find(|k| **k == key) else {
            let hint = match closest_key(key, NUMERIC_KEYS) {
                Some(s) => format!(" (did you mean `{s}`?)"),
                None => format!("; allowed: {}", NUMERIC_KEYS.join(", ")),
            };
            return Err(bad(&format!("unknown parameter `{key}`{hint}")));
        };
        Vary::parse_range(text, key, range, log)
    }

    /// Parses the `START:STOP:N` part of `text` (`--vary` as given) for a
    /// key already checked.
    fn parse_range(text: &str, key: &'static str, range: &str, log: bool) -> Result<Vary> {
        let bad = |why: &str| CliError::input(format!("--vary {text}: {why}"));
        let parts: Vec<&str> = range.split(':').map(str::trim).collect();
        let [a, b, n] = parts.as_slice() else {
            return Err(bad("expected START:STOP:N after the key (three fields)"));
        };
        let num = |s: &str, what: &str| -> Result<f64> {
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(bad(&format!(
                    "{what} = `{s}` is not allowed; allowed: a finite number"
                ))),
            }
        };
        let start = num(a, "START")?;
        let stop = num(b, "STOP")?;
        let steps: u64 = match n.parse::<u64>() {
            Ok(v) if v >= 1 => v,
            _ => {
                return Err(bad(&format!(
                    "N = `{n}` is not allowed; allowed: an integer >= 1"
                )));
            }
        };
        if steps == 1 && start != stop {
            return Err(bad(
                "N = 1 gives one value: allowed only with START = STOP (or use N >= 2)",
            ));
        }
        if log && !(start > 0.0 && stop > 0.0) {
            return Err(bad("--log needs START > 0 and STOP > 0"));
        }
        Ok(Vary {
            key,
            start,
            stop,
            steps,
            log,
        })
    }

    /// Value of step `i` (0-based); the ends are exactly START and STOP.
    pub fn value(&self, i: u64) -> f64 {
        if i == 0 {
            return self.start;
        }
        if i + 1 >= self.steps {
            return self.stop;
        }
        let t = i as f64 / (self.steps - 1) as f64;
        if self.log {
            let (la, lb) = (self.start.ln(), self.stop.ln());
            (la + (lb - la) * t).exp()
        } else {
            // (stop - start) * i / (n - 1): integer-valued for integer
            // ranges whose span is a multiple of n - 1; a span that
            // overflows (-1.7e308:1.7e308) is interpolated without it.
            let w = self.stop - self.start;
            if w.is_finite() {
                self.start + w * i as f64 / (self.steps - 1) as f64
            } else {
                eca_core::field::sample_at(self.start, self.stop, self.steps, i)
            }
        }
    }

    fn is_count(&self) -> bool {
        COUNT_KEYS.contains(&self.key)
    }

    fn lead(&self, v: f64) -> Lead {
        if self.is_count() {
            Lead::Int(v as i64)
        } else {
            Lead::Float(v)
        }
    }
}

eca_io::columns! {
    /// The columns of `sweep --summary`: one row per step (after the varied
    /// value).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum SummaryColumn {
        Cameras => "cameras",
        ViewDirectionMin => "view_direction_min_deg",
        ViewDirectionMax => "view_direction_max_deg",
        AngleOfViewMin => "angle_of_view_min_deg",
        AngleOfViewMax => "angle_of_view_max_deg",
        DofNear => "dof_near_z_mm",
        DofFar => "dof_far_z_mm",
        Dof => "dof_mm",
        DofStatus => "dof_status",
        PwZ => "pw_z_mm",
        PwNature => "pw_nature",
        PwTableII => "pw_table_ii",
        QwZ => "qw_z_mm",
        QwNature => "qw_nature",
        QwTableII => "qw_table_ii",
    }
}

impl SummaryColumn {
    fn needs_cameras(self) -> bool {
        matches!(
            self,
            SummaryColumn::ViewDirectionMin
                | SummaryColumn::ViewDirectionMax
                | SummaryColumn::AngleOfViewMin
                | SummaryColumn::AngleOfViewMax
        )
    }
}

/// How each step's ECA is made.
// One value per run: its size does not matter.
#[allow(clippy::large_enum_variant)]
enum Stepper {
    /// Main-lens position: move the lens of one ECA (sensor side reused).
    Position(Eca),
    /// Any other key: set it on the description and validate.
    Spec(Loaded),
}

impl Stepper {
    fn new(loaded: Loaded, vary: &Vary) -> Result<Stepper> {
        if vary.key != "main_lens.position" {
            return Ok(Stepper::Spec(loaded));
        }
        // Validate with the first step's position, so that the base
        // description's own position does not matter.
        let mut first = loaded.clone();
        first
            .camera_spec_mut()?
            .set(vary.key, vary.start)
            .map_err(|e| step_error(vary, 0, vary.start, &e))?;
        let camera = match first.camera_spec()?.validate() {
            Ok(c) => c,
            Err(e) if e.parameter() == vary.key => {
                return Err(step_error(vary, 0, vary.start, &e));
            }
            // Reported with its origin (preset, file or --set).
            Err(_) => first.validate_camera()?,
        };
        Ok(Stepper::Position(Eca::new(&camera).sweep_base()))
    }

    /// Checks step `i` without building its ECA.
    fn check(&self, vary: &Vary, i: u64) -> Result<()> {
        let v = vary.value(i);
        match self {
            Stepper::Position(eca) => eca
                .camera_spec()
                .with_main_lens_position(v)
                .map(|_| ())
                .map_err(|e| step_error(vary, i, v, &e)),
            Stepper::Spec(l) => self::spec_step(l.camera_spec()?, vary, i, v).map(|_| ()),
        }
    }

    /// The ECA of step `i`.
    fn eca(&self, vary: &Vary, i: u64) -> Result<Eca> {
        let v = vary.value(i);
        match self {
            Stepper::Position(eca) => position_step(eca, vary, i),
            Stepper::Spec(l) => Ok(Eca::new(&spec_step(l.camera_spec()?, vary, i, v)?)),
        }
    }
}

/// The ECA of step `i` of a main-lens position sweep over `base`.
fn position_step(base: &Eca, vary: &Vary, i: u64) -> Result<Eca> {
    let v = vary.value(i);
    base.with_main_lens_position(v)
        .map_err(|e| step_error(vary, i, v, &e))
}

fn spec_step(base: &CameraSpec, vary: &Vary, i: u64, v: f64) -> Result<Camera> {
    let mut spec = base.clone();
    spec.set(vary.key, v)
        .and_then(|()| spec.validate())
        .map_err(|e| step_error(vary, i, v, &e))
}

fn step_error(vary: &Vary, i: u64, v: f64, e: &eca_core::SpecError) -> CliError {
    CliError::input(format!(
        "--vary {key}: step {step} of {n} ({key} = {v}) is invalid: {e}",
        key = vary.key,
        step = i + 1,
        n = vary.steps,
        v = eca_core::spec::Num(v),
        e = e,
    ))
}

/// A sweep through the general path: a general design, or a micro-lens
/// camera whose pairing rule or vignetting needs it. Every step sets the key,
/// validates and rebuilds the design's ECA (sequentially).
enum DesignBase {
    MicroLens(CameraSpec),
    Design(eca_core::design::DesignSpec),
}

impl DesignBase {
    fn step(
        &self,
        key: &str,
        v: f64,
    ) -> std::result::Result<eca_core::design::DesignEca, eca_core::SpecError> {
        let design = match self {
            DesignBase::MicroLens(s) => {
                let mut s = s.clone();
                s.set(key, v)?;
                s.validate()?;
                eca_core::design::DesignSpec::from_camera(&s).validate()?
            }
            DesignBase::Design(d) => {
                let mut d = d.clone();
                d.set(key, v)?;
                d.validate()?
            }
        };
        eca_core::ElementBudget::DEFAULT.check(&design)?;
        Ok(eca_core::design::DesignEca::new(&design))
    }
}

fn run_design(args: &SweepArgs, base: DesignBase) -> Result<()> {
    let text = &args.vary;
    let (key, range) = text.split_once('=').ok_or_else(|| {
        CliError::input(format!(
            "--vary {text}: expected KEY=START:STOP:N (e.g. main.1.position=190:210:11)"
        ))
    })?;
    // One string per process, for the column list (which takes static names).
    let key: &'static str = Box::leak(key.trim().to_owned().into_boxed_str());
    // Check the key on the description, then parse the range as for any
    // sweep.
    let known = match &base {
        DesignBase::MicroLens(s) => s.get(key).map(|_| ()),
        DesignBase::Design(d) => d.get(key).map(|_| ()),
    };
    known.map_err(|e| CliError::input(format!("--vary {text}: {}", e)))?;
    let vary = Vary::parse_range(text, key, range, args.log)?;
    let count = key.ends_with("pixels")
        || key.ends_with("count")
        || key.ends_with("lenses")
        || key.ends_with("pixels_y")
        || key.ends_with("count_y")
        || key.ends_with("lenses_y");
    // Each step is built when it is written (the output is committed only
    // when every step succeeded: a failing step leaves no file).
    let step = |i: u64| -> Result<(f64, eca_core::design::DesignEca)> {
        let v = vary.value(i);
        let eca = base.step(key, v).map_err(|e| {
            CliError::input(format!(
                "--vary {text}: step {i} ({key} = {}): {}",
                eca_core::spec::Num(v),
                e
            ))
        })?;
        if i == 0 && !eca.existence().exact {
            crate::error::warn(format_args!("(step 0) {}", eca.existence().reason()));
        }
        Ok((v, eca))
    };
    let lead = |out: &mut CsvOut<'_>, v: f64| if count { out.i64(v as i64) } else { out.f64(v) };
    let extra = [key];
    if args.summary {
        let cols =
            columns::select::<SummaryColumn>(args.columns.columns.as_deref(), "sweep", &extra)?;
        write_table(&args.output, |out, _| {
            let mut names = vec![key];
            names.extend(cols.iter().map(|c| c.name()));
            out.header(&names)?;
            for i in 0..vary.steps {
                let (v, eca) = step(i)?;
                lead(out, v)?;
                let cams = eca.cameras();
                let fold = |f: fn(&eca_core::VirtualCamera) -> f64| {
                    cams.iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
                            (a.min(f(&c.camera)), b.max(f(&c.camera)))
                        })
                };
                let vd = fold(|c| c.view_direction);
                let aov = fold(|c| c.angle_of_view);
                let deg = |x: f64| x.is_finite().then(|| x.to_degrees());
                let central = cams.get(cams.len() / 2).map(|c| c.camera);
                use SummaryColumn as S;
                for &c in &cols {
                    match (c, central) {
                        (S::Cameras, _) => out.u64(cams.len() as u64)?,
                        (S::ViewDirectionMin, _) => out.opt_f64(deg(vd.0))?,
                        (S::ViewDirectionMax, _) => out.opt_f64(deg(vd.1))?,
                        (S::AngleOfViewMin, _) => out.opt_f64(deg(aov.0))?,
                        (S::AngleOfViewMax, _) => out.opt_f64(deg(aov.1))?,
                        (S::DofNear, Some(k)) => out.ext(k.depth_of_field.near)?,
                        (S::DofFar, Some(k)) => out.ext(k.depth_of_field.far)?,
                        (S::Dof, Some(k)) => out.ext(k.depth_of_field.total)?,
                        (S::DofStatus, Some(k)) => out.str(k.depth_of_field.status.as_str())?,
                        (S::PwZ, Some(k)) => out.f64(k.centre.plane().to_f64())?,
                        (S::PwNature, Some(k)) => out.str(k.centre_nature.as_str())?,
                        (S::QwZ, Some(k)) => out.f64(k.sensor.plane.to_f64())?,
                        (S::QwNature, Some(k)) => out.str(k.sensor.nature.as_str())?,
                        // Table II does not apply to a general design.
                        _ => out.empty()?,
                    }
                }
                out.end_row()?;
            }
            Ok(())
        })
    } else {
        let cols =
            columns::select::<CameraColumn>(args.columns.columns.as_deref(), "sweep", &extra)?;
        write_table(&args.output, |out, _| {
            let mut names = vec![key];
            names.extend(cameras::names(&cols));
            out.header(&names)?;
            for s in 0..vary.steps {
                let (v, eca) = step(s)?;
                for (i, c) in eca.cameras().iter().enumerate() {
                    lead(out, v)?;
                    for &col in &cols {
                        cameras::cell(out, col, i, Some(&c.camera), &c.camera.depth_of_field)?;
                    }
                    out.end_row()?;
                }
            }
            Ok(())
        })
    }
}

pub(super) fn run(args: SweepArgs) -> Result<()> {
    let any = config::load(
        args.source.preset.as_deref(),
        args.source.config.as_deref(),
        &args.source.sets,
    )?;
    match any.desc {
        config::Description::Design(d) => return run_design(&args, DesignBase::Design(d)),
        config::Description::MicroLens(s) => {
            if s.eca.pairing != eca_core::design::Pairing::StraightBehind || s.eca.vignetting {
                return run_design(&args, DesignBase::MicroLens(s));
            }
        }
    }
    let vary = Vary::parse(&args.vary, args.log)?;
    let extra = [vary.key];
    let loaded = load(&args.source)?;
    let stepper = Stepper::new(loaded, &vary)?;
    if let Stepper::Position(eca) = &stepper
        && !eca.is_exact()
    {
        crate::error::warn(eca.existence().reason());
    }
    if args.summary {
        let cols =
            columns::select::<SummaryColumn>(args.columns.columns.as_deref(), "sweep", &extra)?;
        check_all(&stepper, &vary)?;
        write_table(&args.output, |out, to_terminal| {
            let mut names = vec![vary.key];
            names.extend(cols.iter().map(|c| c.name()));
            out.header(&names)?;
            let progress = Progress::new(vary.steps, 200, to_terminal, "sweep");
            for i in 0..vary.steps {
                let eca = stepper.eca(&vary, i)?;
                vary.lead(vary.value(i)).write(out)?;
                summary_row(out, &eca, &cols)?;
                out.end_row()?;
                progress.inc(1);
            }
            progress.finish();
            Ok(())
        })
    } else {
        let cols =
            columns::select::<CameraColumn>(args.columns.columns.as_deref(), "sweep", &extra)?;
        check_all(&stepper, &vary)?;
        write_table(&args.output, |out, to_terminal| {
            let mut names = vec![vary.key];
            names.extend(cameras::names(&cols));
            out.header(&names)?;
            let progress = Progress::new(vary.steps, 200, to_terminal, "sweep");
            if let Stepper::Position(base) = &stepper {
                position_rows(out, base, &vary, &cols, &progress)?;
            } else {
                for i in 0..vary.steps {
                    let eca = stepper.eca(&vary, i)?;
                    let lead = vary.lead(vary.value(i));
                    cameras::write_rows(out, &eca, &cols, Some(lead), None)?;
                    progress.inc(1);
                }
            }
            progress.finish();
            Ok(())
        })
    }
}

/// Most steps formatted in parallel per batch.
const BATCH: u64 = 64;

/// Most bytes of formatted rows one batch holds (two batches are alive at a
/// time): the batch has as many steps as fit, at least one. A step larger
/// than this on its own (a camera of hundreds of thousands of virtual
/// cameras) is written row by row instead, in O(1) memory.
const BATCH_BYTES: u64 = 32 << 20;

/// The per-camera rows of a main-lens position sweep. Batches of steps are
/// computed and formatted in parallel (rayon), each step into its own
/// fragment, and written in step order, so the output is byte for byte the
/// sequential one. Every step has the same cameras (the sensor side does not
/// change), which numbers the rows of each fragment.
fn position_rows(
    out: &mut CsvOut<'_>,
    base: &Eca,
    vary: &Vary,
    cols: &[CameraColumn],
    progress: &Progress,
) -> Result<()> {
    use rayon::prelude::*;
    let per_step = base.len() as u64;
    // A generous estimate of a row's length: a float is at most 24 bytes.
    let row_bytes = 25 * (cols.len() as u64 + 1);
    let step_bytes = per_step.max(1).saturating_mul(row_bytes);
    if step_bytes > BATCH_BYTES {
        for k in 0..vary.steps {
            let eca = position_step(base, vary, k)?;
            cameras::write_rows(out, &eca, cols, Some(vary.lead(vary.value(k))), None)?;
            progress.inc(1);
        }
        return Ok(());
    }
    let batch_len = (BATCH_BYTES / step_bytes).clamp(1, BATCH);
    let names = out.names().to_vec();
    // The buffers of the fragments written, formatted into again: fresh
    // pages cost a fault and a cache miss per 4 KiB. At most two batches'
    // buffers exist in all: after the first two batches, the spare ones
    // always suffice.
    let spare: std::sync::Mutex<Vec<Vec<u8>>> = std::sync::Mutex::new(Vec::new());
    let buffer = || {
        let reused = spare.lock().map_or(None, |mut s| s.pop());
        reused.unwrap_or_else(|| Vec::with_capacity(step_bytes as usize))
    };
    // One batch of steps, formatted in parallel, one fragment per step.
    let batch = |i: u64| -> Vec<Result<Vec<u8>>> {
        let end = (i + batch_len).min(vary.steps);
        (i..end)
            .into_par_iter()
            .map(|k| {
                let v = vary.value(k);
                let eca = position_step(base, vary, k)?;
                // Formatted in its own buffer (a written fragment's, or one
                // sized by the estimate of the rows' length: no
                // reallocation), and handed over whole.
                let mut frag = CsvOut::memory_fragment(&names, k * per_step, buffer());
                cameras::write_rows(&mut frag, &eca, cols, Some(vary.lead(v)), None)?;
                Ok(frag.into_rows())
            })
            .collect()
    };
    // Pipelined: the next batch is computed on the pool while this thread
    // writes the current one (the output stays on this thread).
    let mut i = 0;
    let mut ready = batch(0);
    while i < vary.steps {
        let next_i = i + batch_len;
        let mut next = None;
        let written = rayon::in_place_scope(|s| -> Result<u64> {
            if next_i < vary.steps {
                s.spawn(|_| next = Some(batch(next_i)));
            }
            let n = ready.len() as u64;
            for part in ready.drain(..) {
                let part = part?;
                out.append_rows(&part, per_step)?;
                if let Ok(mut s) = spare.lock() {
                    s.push(part);
                }
            }
            Ok(n)
        });
        progress.inc(written?);
        ready = next.unwrap_or_default();
        i = next_i;
    }
    Ok(())
}

/// Sweeps of at most this many steps are checked whole before any output,
/// so that an invalid step leaves stdout empty; longer ones are checked as
/// they are written (the first row comes at once; an invalid step ends the
/// command there with exit 2, and `-o` still leaves no file).
const PRECHECK_STEPS: u64 = 100_000;

/// Checks every step before any output (sweeps of at most
/// [`PRECHECK_STEPS`] steps; longer ones are checked as they are computed).
fn check_all(stepper: &Stepper, vary: &Vary) -> Result<()> {
    if vary.steps > PRECHECK_STEPS {
        return Ok(());
    }
    for i in 0..vary.steps {
        stepper.check(vary, i)?;
    }
    Ok(())
}

fn summary_row(out: &mut CsvOut<'_>, eca: &Eca, cols: &[SummaryColumn]) -> Result<()> {
    use SummaryColumn as S;
    // Ranges over the cameras, only when asked for.
    let (mut vd, mut aov) = (
        (f64::INFINITY, f64::NEG_INFINITY),
        (f64::INFINITY, f64::NEG_INFINITY),
    );
    if cols.iter().any(|c| c.needs_cameras()) {
        for c in eca.cameras() {
            vd = (vd.0.min(c.view_direction), vd.1.max(c.view_direction));
            aov = (aov.0.min(c.angle_of_view), aov.1.max(c.angle_of_view));
        }
    }
    let deg = |v: f64| v.is_finite().then(|| v.to_degrees());
    let dof = eca.depth_of_field();
    let planes = eca.planes();
    for &c in cols {
        match c {
            S::Cameras => out.u64(eca.len() as u64)?,
            S::ViewDirectionMin => out.opt_f64(deg(vd.0))?,
            S::ViewDirectionMax => out.opt_f64(deg(vd.1))?,
            S::AngleOfViewMin => out.opt_f64(deg(aov.0))?,
            S::AngleOfViewMax => out.opt_f64(deg(aov.1))?,
            S::DofNear => out.ext(dof.near)?,
            S::DofFar => out.ext(dof.far)?,
            S::Dof => out.ext(dof.total)?,
            S::DofStatus => out.str(dof.status.as_str())?,
            S::PwZ => out.f64(planes.p_w.z.to_f64())?,
            S::PwNature => out.str(planes.p_w.nature.as_str())?,
            S::PwTableII => out.str(planes.p_w.table_ii_letter())?,
            S::QwZ => out.f64(planes.q_w.z.to_f64())?,
            S::QwNature => out.str(planes.q_w.nature.as_str())?,
            S::QwTableII => out.str(planes.q_w.table_ii_letter())?,
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges() {
        let v = Vary::parse("main_lens.position=81:200:1000", false).unwrap();
        assert_eq!(v.steps, 1000);
        assert_eq!(v.value(0), 81.0);
        assert_eq!(v.value(999), 200.0);
        let v = Vary::parse("sensor.pixels=100:200:101", false).unwrap();
        for i in 0..101 {
            assert_eq!(v.value(i), 100.0 + i as f64);
        }
        let v = Vary::parse("main_lens.position=10:1000:3", true).unwrap();
        assert!((v.value(1) - 100.0).abs() < 1e-12);
        assert_eq!(v.value(2), 1000.0);
    }

    #[test]
    fn bad_ranges() {
        let e = Vary::parse("main_lens.postion=1:2:3", false).unwrap_err();
        assert_eq!(
            e.message(),
            "--vary main_lens.postion=1:2:3: unknown parameter `main_lens.postion` \
             (did you mean `main_lens.position`?)"
        );
        assert!(Vary::parse("mla.pitch=1:2", false).is_err());
        assert!(Vary::parse("mla.pitch=1:x:3", false).is_err());
        assert!(Vary::parse("mla.pitch=1:2:0", false).is_err());
        assert!(Vary::parse("mla.pitch=1:2:1", false).is_err());
        assert!(Vary::parse("mla.pitch=0:2:5", true).is_err());
        assert!(Vary::parse("mla.pitch=1:inf:5", false).is_err());
    }
}

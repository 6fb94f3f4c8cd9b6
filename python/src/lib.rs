//! The native part of the `myoinverse` Python package (`myoinverse._myoinverse`): a thin layer
//! over the library. The Python package (`python/myoinverse/__init__.py`) wraps the results in
//! classes whose columns are numpy arrays; here every array crosses as a flat list of floats in
//! and as little-endian `float64` bytes out (numpy reads them with `frombuffer`, no copy of a
//! number changes it).
//!
//! Every library error becomes `myoinverse.Error` with the library's own message (file, line,
//! column and what was expected); its `file`, `line` and `column` attributes are set when the
//! error has a location. Solves, simulations and geometry run with the GIL released.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use myoinverse::criterion::CriterionSpec;
use myoinverse::forward::{simulate as simulate_model, Inputs, SimulationOptions};
use myoinverse::inverse::{solve as solve_motion, InverseOptions, Inversion, Solution};
use myoinverse::io::{is_storage_path, Storage, Table};
use myoinverse::smoothing::{smooth_motion, Positions, SmoothingSpec};
use myoinverse::{Error as CoreError, Motion as CoreMotion};
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

pyo3::create_exception!(
    _myoinverse,
    Error,
    PyException,
    "A myoinverse error: a file, value or name to fix. The message is the library's (file:line:column: what was expected); `file`, `line` and `column` are set when it has a location."
);

/// The Python exception for a library error, with its location as attributes.
fn to_py(e: CoreError) -> PyErr {
    let location = match &e {
        CoreError::ModelSyntax { location, .. } | CoreError::Data { location, .. } => {
            Some((location.file.clone(), location.line, location.column))
        }
        CoreError::ModelInvalid { file, .. } => Some((file.clone(), 0, 0)),
        CoreError::Io { path, .. } => Some((path.clone(), 0, 0)),
        CoreError::Invalid(_) => None,
    };
    let err = Error::new_err(e.to_string());
    if let Some((file, line, column)) = location {
        Python::attach(|py| {
            let value = err.value(py);
            let _ = value.setattr("file", file.display().to_string());
            let _ = value.setattr("line", line);
            let _ = value.setattr("column", column);
        });
    }
    err
}

fn invalid(message: impl Into<String>) -> PyErr {
    to_py(CoreError::invalid(message))
}

fn bytes<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyBytes> {
    let mut out = Vec::with_capacity(values.len() * 8);
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    PyBytes::new(py, &out)
}

/// What a model was built from, to build it again (pickling, another criterion).
#[derive(Clone)]
struct ModelSource {
    text: String,
    source: PathBuf,
    criterion: Option<String>,
}

fn is_osim(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("osim"))
}

fn build_model(src: &ModelSource) -> myoinverse::Result<myoinverse::Model> {
    let model = if is_osim(&src.source) {
        let import = myoinverse::osim::import_str(&src.text, &src.source, &Default::default())?;
        myoinverse::Model::from_spec(import.spec, &src.source)?
    } else {
        myoinverse::Model::from_ron(&src.text, &src.source)?
    };
    match &src.criterion {
        Some(text) => model.with_criterion(CriterionSpec::parse(text)?),
        None => Ok(model),
    }
}

/// A validated musculoskeletal model (immutable; share it between threads freely).
#[pyclass(frozen, module = "myoinverse._myoinverse")]
struct Model {
    inner: Arc<myoinverse::Model>,
    src: ModelSource,
}

impl Model {
    fn build(src: ModelSource) -> PyResult<Self> {
        let inner = build_model(&src).map_err(to_py)?;
        Ok(Model {
            inner: Arc::new(inner),
            src,
        })
    }
}

#[pymethods]
impl Model {
    /// Reads and validates a model file: RON (also a URDF-based RON) or OpenSim `.osim`.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| to_py(CoreError::io(&path, e)))?;
        Self::build(ModelSource {
            text,
            source: path,
            criterion: None,
        })
    }

    /// Parses and validates model text (RON; OpenSim XML when `source` ends in `.osim`);
    /// `source` names it in messages and is where relative files (a URDF) are found from.
    #[staticmethod]
    #[pyo3(signature = (text, source = PathBuf::from("<text>")))]
    fn from_text(text: String, source: PathBuf) -> PyResult<Self> {
        Self::build(ModelSource {
            text,
            source,
            criterion: None,
        })
    }

    /// A bundled model by name: `happee1994_arm` (the paper's two-muscle arm).
    #[staticmethod]
    fn bundled(name: &str) -> PyResult<Self> {
        match name {
            "happee1994_arm" | "bundled" => Self::build(ModelSource {
                text: myoinverse::model::HAPPEE1994_ARM.to_string(),
                source: PathBuf::from("<bundled happee1994_arm.ron>"),
                criterion: None,
            }),
            other => Err(invalid(format!("no bundled model `{other}` (bundled: happee1994_arm)"))),
        }
    }

    /// This model with another load-sharing criterion, e.g. `power(p: 2.0, normalise: fmax)`.
    fn with_criterion(&self, criterion: String) -> PyResult<Self> {
        Self::build(ModelSource {
            criterion: Some(criterion),
            ..self.src.clone()
        })
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Where the model was read from.
    #[getter]
    fn source(&self) -> String {
        self.src.source.display().to_string()
    }

    /// The DOF names, in the model's order.
    #[getter]
    fn dofs(&self) -> Vec<String> {
        self.inner.dof_names().to_vec()
    }

    /// The muscle names, in the model's order.
    #[getter]
    fn muscles(&self) -> Vec<String> {
        self.inner.muscle_names()
    }

    /// The criterion as the model holds it (its RON form).
    #[getter]
    fn criterion(&self) -> String {
        format!("{:?}", self.inner.criterion_spec)
    }

    /// A muscle's parameters: fmax (N), states, input lag, pcsa and volume (when given),
    /// the DOFs its path spans.
    fn muscle_parameters<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
        let i = self.inner.muscle_index(name).ok_or_else(|| {
            invalid(format!(
                "the model has no muscle `{name}` (muscles: {})",
                self.inner.muscle_names().join(", ")
            ))
        })?;
        let muscle = &self.inner.muscles[i];
        let layout = muscle.dynamics.layout();
        let d = PyDict::new(py);
        d.set_item("name", &muscle.name)?;
        d.set_item("fmax", muscle.dynamics.max_isometric_force())?;
        let states: Vec<&str> = layout.states.iter().map(|s| s.name).collect();
        d.set_item("states", states)?;
        d.set_item("input_lag", layout.input_lag)?;
        d.set_item("pcsa", muscle.pcsa)?;
        d.set_item("volume", muscle.volume)?;
        let dofs = self.inner.dof_names();
        let spanned: Vec<String> = muscle.path.spanned_dofs().iter().map(|&k| dofs[k].clone()).collect();
        d.set_item("spanned_dofs", spanned)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model({:?}, {} DOFs, {} muscles, from {})",
            self.inner.name,
            self.inner.dof_names().len(),
            self.inner.muscles.len(),
            self.src.source.display()
        )
    }

    /// Pickled as its text: a worker process rebuilds it once (Dask, multiprocessing).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let py = slf.py();
        let me = slf.get();
        let rebuild = py.import("myoinverse._myoinverse")?.getattr("_model_from_parts")?;
        let args = (
            me.src.text.clone(),
            me.src.source.display().to_string(),
            me.src.criterion.clone(),
        )
            .into_pyobject(py)?
            .into_any();
        Ok((rebuild, args))
    }
}

#[pyfunction]
#[pyo3(signature = (text, source, criterion = None))]
fn _model_from_parts(text: String, source: PathBuf, criterion: Option<String>) -> PyResult<Model> {
    Model::build(ModelSource {
        text,
        source,
        criterion,
    })
}

/// A sampled movement of a model's DOFs.
#[pyclass(frozen, module = "myoinverse._myoinverse")]
struct Motion {
    inner: Arc<CoreMotion>,
    /// Coordinates only (velocities and accelerations unknown): for geometry, not for a solve.
    coordinates_only: bool,
}

#[pymethods]
impl Motion {
    #[getter]
    fn dofs(&self) -> Vec<String> {
        self.inner.dof_names.clone()
    }
    #[getter]
    fn samples(&self) -> usize {
        self.inner.samples()
    }
    #[getter]
    fn coordinates_only(&self) -> bool {
        self.coordinates_only
    }
    fn _time<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        bytes(py, &self.inner.time)
    }
    fn _position<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        bytes(py, &self.inner.position)
    }
    fn _velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        bytes(py, &self.inner.velocity)
    }
    fn _acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        bytes(py, &self.inner.acceleration)
    }
    fn _external<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        bytes(py, &self.inner.external)
    }
    /// The motion as MOTION.csv text (time, <dof>, <dof>.vel, <dof>.acc, ...).
    fn to_csv(&self) -> String {
        self.inner.to_table().to_csv()
    }
    fn __repr__(&self) -> String {
        format!(
            "Motion({} samples of {})",
            self.inner.samples(),
            self.inner.dof_names.join(", ")
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let py = slf.py();
        let m = &slf.get().inner;
        let rebuild = py.import("myoinverse._myoinverse")?.getattr("_motion_from_parts")?;
        let args = (
            m.dof_names.clone(),
            m.time.clone(),
            m.position.clone(),
            m.velocity.clone(),
            m.acceleration.clone(),
            m.external.clone(),
            slf.get().coordinates_only,
        )
            .into_pyobject(py)?
            .into_any();
        Ok((rebuild, args))
    }
}

#[pyfunction]
fn _motion_from_parts(
    dof_names: Vec<String>,
    time: Vec<f64>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    external: Vec<f64>,
    coordinates_only: bool,
) -> Motion {
    Motion {
        inner: Arc::new(CoreMotion {
            dof_names,
            time,
            position,
            velocity,
            acceleration,
            external,
        }),
        coordinates_only,
    }
}

/// A minimum-jerk movement of every DOF of `model` (exact derivatives): a clean test motion.
#[pyfunction]
#[pyo3(signature = (model, start_position, end_position, start, duration, dt, end))]
fn _minimum_jerk(
    model: &Bound<'_, Model>,
    start_position: Vec<f64>,
    end_position: Vec<f64>,
    start: f64,
    duration: f64,
    dt: f64,
    end: f64,
) -> PyResult<Motion> {
    let dofs = model.get().inner.dof_names().to_vec();
    let motion =
        CoreMotion::minimum_jerk(&dofs, &start_position, &end_position, start, duration, dt, end).map_err(to_py)?;
    Ok(Motion {
        inner: Arc::new(motion),
        coordinates_only: false,
    })
}

/// The smoothing options, as the Python keywords give them.
#[derive(Default, Clone)]
struct SmoothingOptions {
    smooth: Option<String>,
    lowpass: Option<f64>,
    spec: SmoothingSpec,
}

impl SmoothingOptions {
    fn from_dict(smooth: Option<String>, lowpass: Option<f64>, options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut spec = SmoothingSpec::default();
        if let Some(options) = options {
            for (key, value) in options.iter() {
                let key: String = key.extract()?;
                match key.as_str() {
                    "cutoff" => spec.cutoff = Some(value.extract()?),
                    "order" => spec.order = Some(value.extract()?),
                    "variance" => spec.variance = Some(value.extract()?),
                    "edf" => spec.degrees_of_freedom = Some(value.extract()?),
                    "lambda" | "lambda_" => spec.lambda = Some(value.extract()?),
                    "harmonics" => spec.harmonics = Some(value.extract()?),
                    "period" => spec.period = Some(value.extract()?),
                    "mirrored" => spec.mirrored = value.extract()?,
                    "min_t1" => spec.min_t1 = Some(value.extract()?),
                    other => {
                        return Err(invalid(format!(
                            "unknown smoothing option `{other}` (options: cutoff, order, variance, edf, lambda, harmonics, period, mirrored, min_t1)"
                        )))
                    }
                }
            }
        }
        Ok(SmoothingOptions { smooth, lowpass, spec })
    }

    /// The method's spec, or `None` for no smoothing.
    fn method(&self) -> PyResult<Option<SmoothingSpec>> {
        let mut spec = self.spec.clone();
        match (&self.smooth, self.lowpass) {
            (Some(_), Some(_)) => Err(invalid("give smooth=NAME or lowpass=HZ, not both")),
            (Some(name), None) => {
                spec.method = name.clone();
                Ok(Some(spec))
            }
            (None, Some(hz)) => {
                if spec.cutoff.is_some() {
                    return Err(invalid("lowpass=HZ already gives the cutoff; drop cutoff"));
                }
                spec.method = "lowpass".into();
                spec.cutoff = Some(hz);
                Ok(Some(spec))
            }
            (None, None) => {
                if spec != SmoothingSpec::default() {
                    return Err(invalid(
                        "smoothing options were given without smooth=NAME or lowpass=HZ",
                    ));
                }
                Ok(None)
            }
        }
    }
}

fn reshape(values: Option<Vec<f64>>, rows: usize, dofs: usize, what: &str) -> PyResult<Option<Vec<f64>>> {
    match values {
        Some(v) if v.len() != rows * dofs => Err(invalid(format!(
            "{what}: {} values for {rows} samples of {dofs} DOF(s) (expected samples x DOFs = {})",
            v.len(),
            rows * dofs
        ))),
        other => Ok(other),
    }
}

/// A motion of `model` from flat arrays (row-major samples x DOFs).
#[pyfunction]
#[pyo3(signature = (model, time, positions, velocities = None, accelerations = None, external = None,
    smooth = None, lowpass = None, options = None, coordinates_only = false))]
#[allow(clippy::too_many_arguments)]
fn _motion_from_arrays(
    py: Python<'_>,
    model: &Bound<'_, Model>,
    time: Vec<f64>,
    positions: Vec<f64>,
    velocities: Option<Vec<f64>>,
    accelerations: Option<Vec<f64>>,
    external: Option<Vec<f64>>,
    smooth: Option<String>,
    lowpass: Option<f64>,
    options: Option<&Bound<'_, PyDict>>,
    coordinates_only: bool,
) -> PyResult<Motion> {
    let model = &model.get().inner;
    let dofs = model.dof_names().to_vec();
    let (rows, n) = (time.len(), dofs.len());
    let positions = reshape(Some(positions), rows, n, "positions")?.unwrap_or_default();
    let velocities = reshape(velocities, rows, n, "velocities")?;
    let accelerations = reshape(accelerations, rows, n, "accelerations")?;
    let external = reshape(external, rows, n, "external")?.unwrap_or_else(|| vec![0.0; rows * n]);
    let method = SmoothingOptions::from_dict(smooth, lowpass, options)?.method()?;
    let given = velocities.is_some() as u8 + accelerations.is_some() as u8;
    if given == 1 {
        return Err(invalid("give both velocities and accelerations, or neither"));
    }
    if method.is_some() && given > 0 {
        return Err(invalid(
            "smoothing replaces the velocities and accelerations: give positions only with smooth= or lowpass=",
        ));
    }
    if given == 0 && method.is_none() && !coordinates_only {
        return Err(invalid(
            "positions only: inverse dynamics needs q, q' and q''. myoinverse does not differentiate positions \
             silently (noise would be amplified): smooth them with smooth=\"spline\" (or triphasic, lowpass, \
             fourier) or lowpass=HZ, or give velocities and accelerations",
        ));
    }
    for (j, t) in time.iter().enumerate() {
        if !t.is_finite() || (j > 0 && *t <= time[j - 1]) {
            return Err(invalid(format!(
                "time[{j}] = {t}: times must be finite and strictly increasing"
            )));
        }
    }
    let motion = CoreMotion {
        dof_names: dofs,
        time,
        position: positions,
        velocity: velocities.unwrap_or_else(|| vec![0.0; rows * n]),
        acceleration: accelerations.unwrap_or_else(|| vec![0.0; rows * n]),
        external,
    };
    let motion = match method {
        Some(spec) => {
            let smoother = spec.build().map_err(to_py)?;
            py.detach(|| smooth_motion(smoother.as_ref(), &motion))
                .map_err(to_py)?
                .0
        }
        None => motion,
    };
    Ok(Motion {
        inner: Arc::new(motion),
        coordinates_only: coordinates_only && given == 0,
    })
}

/// The motion table of `path` for `model` (a CSV file, or OpenSim .mot/.sto with angles in rad).
fn read_motion_table(path: &Path, model: &myoinverse::Model) -> myoinverse::Result<Table> {
    if !is_storage_path(path) {
        return Table::read(path);
    }
    let storage = Storage::read(path)?;
    storage.motion_table(model.dof_names(), &model.angular_dofs())
}

/// A motion of `model` from a file (CSV, .mot, .sto), smoothed if asked, over [start, end].
#[pyfunction]
#[pyo3(signature = (path, model, smooth = None, lowpass = None, options = None, start = None, end = None,
    coordinates_only = false))]
#[allow(clippy::too_many_arguments)]
fn _motion_from_file(
    py: Python<'_>,
    path: PathBuf,
    model: &Bound<'_, Model>,
    smooth: Option<String>,
    lowpass: Option<f64>,
    options: Option<&Bound<'_, PyDict>>,
    start: Option<f64>,
    end: Option<f64>,
    coordinates_only: bool,
) -> PyResult<Motion> {
    let model = &model.get().inner;
    let method = SmoothingOptions::from_dict(smooth, lowpass, options)?.method()?;
    let motion = py
        .detach(|| -> myoinverse::Result<CoreMotion> {
            let table = read_motion_table(&path, model)?;
            if coordinates_only {
                return CoreMotion::coordinates_from_table(&table, model.dof_names());
            }
            let Some(spec) = method else {
                return CoreMotion::from_table(&table, model.dof_names())?.window(start, end);
            };
            let smoother = spec.build()?;
            let positions = Positions::from_table(&table, model.dof_names(), None)?;
            let smoothed = positions.smooth(smoother.as_ref())?;
            positions.motion(&smoothed, &table)?.window(start, end)
        })
        .map_err(to_py)?;
    Ok(Motion {
        inner: Arc::new(motion),
        coordinates_only,
    })
}

/// A result table (a solution, a simulation, a geometry) with what belongs to it.
#[pyclass(frozen, module = "myoinverse._myoinverse")]
struct Result {
    table: Table,
    muscles: Vec<String>,
    dofs: Vec<String>,
    /// Samples x muscles force (N).
    force: Vec<f64>,
    summary: String,
    solution: Option<Solution>,
    motion: Option<Arc<CoreMotion>>,
}

#[pymethods]
impl Result {
    /// Column names, in the CSV file's order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.table.names.clone()
    }
    #[getter]
    fn muscles(&self) -> Vec<String> {
        self.muscles.clone()
    }
    #[getter]
    fn dofs(&self) -> Vec<String> {
        self.dofs.clone()
    }
    #[getter]
    fn samples(&self) -> usize {
        self.table.rows()
    }
    #[getter]
    fn summary(&self) -> String {
        self.summary.clone()
    }
    /// A numeric column as float64 bytes, or a text column as a list of str.
    fn _column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let c = self.table.index(name).ok_or_else(|| {
            pyo3::exceptions::PyKeyError::new_err(format!(
                "no column `{name}` (columns: {})",
                self.table.names.join(", ")
            ))
        })?;
        match &self.table.text[c] {
            Some(text) => Ok(PyList::new(py, text)?.into_any()),
            None => Ok(bytes(py, &self.table.columns[c]).into_any()),
        }
    }
    fn _force<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        bytes(py, &self.force)
    }
    /// The per-sample status (`ok`, `infeasible(<dof>)`, `fault(<muscle>)`...); empty for a
    /// simulation or geometry.
    #[getter]
    fn status(&self) -> Vec<String> {
        match &self.solution {
            Some(s) => (0..s.samples()).map(|j| s.status_text(j)).collect(),
            None => Vec::new(),
        }
    }
    /// The solve's counters and figures (empty for a simulation or geometry).
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let Some(s) = &self.solution else { return Ok(d) };
        let g = &s.diagnostics;
        d.set_item("limb_evaluations", g.limb_evaluations)?;
        d.set_item("muscle_simulations", g.muscle_simulations)?;
        d.set_item("muscle_integration_steps", g.muscle_integration_steps)?;
        d.set_item("load_sharing_solves", g.load_sharing_solves)?;
        d.set_item("searches", g.searches)?;
        d.set_item("search_iterations", g.search_iterations)?;
        d.set_item("max_search_iterations", g.max_search_iterations)?;
        d.set_item("mean_search_iterations", g.mean_search_iterations())?;
        d.set_item("solver_iterations", g.solver_iterations)?;
        d.set_item("fast_path_solves", g.fast_path_solves)?;
        let infeasible: Vec<(usize, f64, Vec<String>)> = g.infeasible.clone();
        d.set_item("infeasible", infeasible)?;
        d.set_item("inaccurate", g.inaccurate)?;
        d.set_item("max_residual", g.max_residual)?;
        let faults = PyList::empty(py);
        for f in &g.faults {
            let fd = PyDict::new(py);
            fd.set_item("sample", f.sample)?;
            fd.set_item("time", f.time)?;
            fd.set_item("muscle", &f.muscle)?;
            fd.set_item("stage", format!("{:?}", f.stage).to_lowercase())?;
            fd.set_item("message", &f.message)?;
            faults.append(fd)?;
        }
        d.set_item("faults", faults)?;
        let t = &g.times;
        let times = PyDict::new(py);
        times.set_item("geometry", t.geometry.as_secs_f64())?;
        times.set_item("inverse_dynamics", t.inverse_dynamics.as_secs_f64())?;
        times.set_item("bounds", t.bounds.as_secs_f64())?;
        times.set_item("programme", t.programme.as_secs_f64())?;
        times.set_item("inverse_muscle", t.inverse_muscle.as_secs_f64())?;
        times.set_item("bookkeeping", t.bookkeeping.as_secs_f64())?;
        times.set_item("total", t.total().as_secs_f64())?;
        d.set_item("times", times)?;
        let smoothing: Vec<(String, String)> = g.smoothing.iter().map(|(n, r)| (n.clone(), r.to_string())).collect();
        d.set_item("smoothing", smoothing)?;
        Ok(d)
    }
    /// The simulated movement (a simulation's result only).
    #[getter]
    fn motion(&self) -> Option<Motion> {
        self.motion.as_ref().map(|m| Motion {
            inner: m.clone(),
            coordinates_only: false,
        })
    }
    /// The table as the CLI writes it (CSV, 12 significant digits).
    fn to_csv(&self) -> String {
        self.table.to_csv()
    }
}

/// Solves the inverse problem (the GIL is released during the solve).
#[pyfunction]
#[pyo3(signature = (model, motion, criterion = None, dt = None, static_mode = false, one_stage = false, parallel_muscles = false))]
#[allow(clippy::too_many_arguments)]
fn _solve(
    py: Python<'_>,
    model: &Bound<'_, Model>,
    motion: &Bound<'_, Motion>,
    criterion: Option<String>,
    dt: Option<f64>,
    static_mode: bool,
    one_stage: bool,
    parallel_muscles: bool,
) -> PyResult<Result> {
    let motion = motion.get();
    if motion.coordinates_only {
        return Err(invalid(
            "this motion holds coordinates only (for geometry): a solve needs velocities and accelerations",
        ));
    }
    let model_ref = model.get();
    let other;
    let model = match criterion {
        Some(text) => {
            other = model_ref.with_criterion(text)?;
            &other.inner
        }
        None => &model_ref.inner,
    };
    let options = InverseOptions {
        dt,
        inversion: if one_stage {
            Inversion::OneStage
        } else {
            Inversion::ThreeStage
        },
        static_mode,
        parallel_muscles,
        ..Default::default()
    };
    let inner = &motion.inner;
    let solution = py.detach(|| solve_motion(model, inner, &options)).map_err(to_py)?;
    Ok(Result {
        table: solution.to_table(),
        muscles: solution.muscle_names.clone(),
        dofs: solution.dof_names.clone(),
        force: solution.force.clone(),
        summary: solution.to_string(),
        solution: Some(solution),
        motion: None,
    })
}

/// Forward simulation from neural inputs (samples x muscles, linear between rows).
#[pyfunction]
#[pyo3(signature = (model, time, inputs, dt = 0.01, duration = None))]
fn _simulate(
    py: Python<'_>,
    model: &Bound<'_, Model>,
    time: Vec<f64>,
    inputs: Vec<f64>,
    dt: f64,
    duration: Option<f64>,
) -> PyResult<Result> {
    let model = &model.get().inner;
    let muscles = model.muscle_names();
    let m = muscles.len();
    if inputs.len() != time.len() * m {
        return Err(invalid(format!(
            "inputs: {} values for {} times of {m} muscle(s) (expected times x muscles = {})",
            inputs.len(),
            time.len(),
            time.len() * m
        )));
    }
    let mut names = vec!["time".to_string()];
    names.extend(muscles.iter().cloned());
    let mut table = Table::with_names(&names);
    table.source = PathBuf::from("<inputs>");
    let mut row = Vec::with_capacity(m + 1);
    for (j, t) in time.iter().enumerate() {
        row.clear();
        row.push(*t);
        row.extend_from_slice(&inputs[j * m..(j + 1) * m]);
        table.push_row(&row);
    }
    let inputs = Inputs::from_table(&table, &muscles).map_err(to_py)?;
    let end = inputs.time[inputs.time.len() - 1];
    let duration = duration.unwrap_or(end - inputs.time[0].min(0.0));
    let options = SimulationOptions::new(model.dof_names().len(), dt, duration);
    let sim = py.detach(|| simulate_model(model, &inputs, &options)).map_err(to_py)?;
    Ok(Result {
        table: sim.to_table(),
        muscles: sim.muscle_names.clone(),
        dofs: sim.motion.dof_names.clone(),
        force: sim.force.clone(),
        summary: format!(
            "simulated {} samples, {} model evaluations",
            sim.motion.samples(),
            sim.evaluations
        ),
        solution: None,
        motion: Some(Arc::new(sim.motion)),
    })
}

/// Lengths and moment arms of every muscle over a motion's coordinates.
#[pyfunction]
fn _geometry(py: Python<'_>, model: &Bound<'_, Model>, motion: &Bound<'_, Motion>) -> PyResult<Result> {
    let model = &model.get().inner;
    let motion = &motion.get().inner;
    if motion.dof_names != model.dof_names() {
        return Err(invalid(format!(
            "the motion's DOFs ({}) are not the model's ({})",
            motion.dof_names.join(", "),
            model.dof_names().join(", ")
        )));
    }
    let table = py.detach(|| myoinverse::geometry::geometry_table(model, motion));
    Ok(Result {
        table,
        muscles: model.muscle_names(),
        dofs: model.dof_names().to_vec(),
        force: Vec::new(),
        summary: format!(
            "geometry of {} frames, {} muscles",
            motion.samples(),
            model.muscles.len()
        ),
        solution: None,
        motion: None,
    })
}

/// The native module.
#[pymodule]
fn _myoinverse(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    m.add_class::<Model>()?;
    m.add_class::<Motion>()?;
    m.add_class::<Result>()?;
    m.add_function(wrap_pyfunction!(_model_from_parts, m)?)?;
    m.add_function(wrap_pyfunction!(_motion_from_parts, m)?)?;
    m.add_function(wrap_pyfunction!(_motion_from_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(_motion_from_file, m)?)?;
    m.add_function(wrap_pyfunction!(_minimum_jerk, m)?)?;
    m.add_function(wrap_pyfunction!(_solve, m)?)?;
    m.add_function(wrap_pyfunction!(_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(_geometry, m)?)?;
    Ok(())
}

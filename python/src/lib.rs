//! `iaco_qdwa._iaco_qdwa`: the Python extension module of iaco-qdwa (pyo3 +
//! numpy). It calls the library through [`iaco_qdwa::api`] (the commands'
//! entry points) and the grid and scenario types; docs/python.md is its
//! reference.
//!
//! At the boundary: every library error becomes `ValueError` (bad input) or
//! `RuntimeError` (a failed run) with the command line's message, a path
//! that does not exist `FileNotFoundError`; a panic is caught and raised as
//! `RuntimeError`, never unwound into the interpreter; every call that plans,
//! simulates or reads a file runs with the GIL released.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::Instant;

use iaco_qdwa::api::{self, NavigateRequest, PlanOutput};
use iaco_qdwa::grid::{Cell, Grid as RsGrid, Point};
use iaco_qdwa::io::{MapLoadOptions, load_map};
use iaco_qdwa::render::RunFile;
use iaco_qdwa::scenario::{self, Scenario as RsScenario, embedded};
use iaco_qdwa::{Error, ErrorKind};
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString, PyTuple};

/// A library error as the Python exception the command line's exit status
/// stands for: bad input `ValueError`, a failed run `RuntimeError`, with
/// the message the command line prints after `iaco-qdwa: error: `.
fn py_err(e: Error) -> PyErr {
    match e.kind() {
        ErrorKind::BadInput => PyValueError::new_err(e.to_string()),
        ErrorKind::Failed => PyRuntimeError::new_err(e.to_string()),
    }
}

/// A library error about `path`: `FileNotFoundError` when the path does not
/// exist, else as [`py_err`].
fn path_err(path: &Path, e: Error) -> PyErr {
    if !path.exists() && e.kind() == ErrorKind::BadInput {
        PyFileNotFoundError::new_err(e.to_string())
    } else {
        py_err(e)
    }
}

/// Runs `f` with the GIL released, a panic caught: a bug of the library
/// raises `RuntimeError` instead of unwinding into the interpreter.
fn run_detached<T, F>(py: Python<'_>, f: F) -> PyResult<Result<T, Error>>
where
    F: FnOnce() -> Result<T, Error> + Send,
    T: Send,
{
    py.detach(move || catch_unwind(AssertUnwindSafe(f)))
        .map_err(|panic| {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_string());
            PyRuntimeError::new_err(format!(
                "internal error of iaco-qdwa (a bug, please report it): {what}"
            ))
        })
}

/// `repr(v)`, for messages.
fn repr(v: &Bound<'_, PyAny>) -> String {
    v.repr().map(|r| r.to_string()).unwrap_or_default()
}

/// Argument `name` as a `T`; else `ValueError` naming it and what is expected
/// (not pyo3's `TypeError`/`OverflowError`: every bad argument is bad input).
fn arg<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    name: &str,
    v: &Bound<'py, PyAny>,
    expected: &str,
) -> PyResult<T> {
    v.extract::<T>()
        .map_err(|_| PyValueError::new_err(format!("{name}: expected {expected}, got {}", repr(v))))
}

/// Extractors of the arguments, for `#[pyo3(from_py_with = ...)]`.
macro_rules! args {
    ($($fn:ident: $ty:ty, $name:literal, $expected:literal;)*) => {$(
        fn $fn<'py>(v: &Bound<'py, PyAny>) -> PyResult<$ty> {
            arg::<$ty>($name, v, $expected)
        }
    )*};
}

args! {
    seed_arg: u64, "seed", "an integer in [0, 2^64)";
    planner_arg: String, "planner", "a planner name (str)";
    preset_arg: String, "preset", "\"default\" or \"paper\"";
    global_arg: Option<String>, "global_planner", "a planner name or \"straight\" (str) or None";
    local_arg: Option<String>, "local_planner", "\"dwa\" or \"qdwa\" or None";
    avoid_arg: Option<String>, "avoid", "\"local\" or \"yield\" or None";
    replan_arg: Option<String>, "replan", "\"never\" or \"blocked\" or None";
    episodes_arg: usize, "train_episodes", "a non-negative integer";
    repeats_arg: usize, "repeats", "a non-negative integer";
    qtable_arg: Option<PathBuf>, "qtable", "a path (str or os.PathLike) or None";
    path_arg: PathBuf, "path", "a path (str or os.PathLike)";
    base_arg: Option<PathBuf>, "base_dir", "a path (str or os.PathLike) or None";
    text_arg: String, "text", "scenario TOML text (str)";
    name_arg: String, "name", "a name (str)";
    runs_arg: Option<usize>, "runs", "a positive integer or None";
    jobs_arg: Option<usize>, "jobs", "a positive integer or None";
    resolution_arg: f64, "resolution", "a number, metres per cell";
    grid_arg: Py<Grid>, "grid", "an iaco_qdwa.Grid";
    scenario_arg: Py<Scenario>, "scenario", "an iaco_qdwa.Scenario";
}

/// A Python value as a TOML value, as a scenario file would give it: bool,
/// int, float, str, or a list or tuple of those.
fn toml_value(field: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract::<f64>()?));
    }
    if !v.is_instance_of::<PyString>() {
        // Python and numpy integers, then numpy floats.
        if let Ok(i) = v.extract::<i64>() {
            return Ok(toml::Value::Integer(i));
        }
        if let Ok(f) = v.extract::<f64>() {
            return Ok(toml::Value::Float(f));
        }
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(toml::Value::String(s.extract::<String>()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<toml::Value>> = v
            .try_iter()?
            .map(|item| toml_value(field, &item?))
            .collect();
        return Ok(toml::Value::Array(items?));
    }
    Err(PyValueError::new_err(format!(
        "{field}: a value of type {} cannot be a parameter, expected a bool, an int, a float, \
         a str or a list of them",
        v.get_type().name()?
    )))
}

/// Keyword settings as `--set SECTION.KEY=VALUE` texts: a key `"dwa.predict_time"`
/// (given as `**{"dwa.predict_time": 3}`) or a section with a dict
/// (`dwa={"predict_time": 3}`).
fn set_texts(settings: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let mut texts = Vec::new();
    let Some(settings) = settings else {
        return Ok(texts);
    };
    for (key, value) in settings.iter() {
        let key: String = arg("settings", &key, "str keys")?;
        if let Ok(section) = value.cast::<PyDict>() {
            for (k, v) in section.iter() {
                let k: String = arg(&key, &k, "str keys")?;
                let field = format!("{key}.{k}");
                texts.push(format!("{field}={}", toml_value(&field, &v)?));
            }
        } else {
            texts.push(format!("{key}={}", toml_value(&key, &value)?));
        }
    }
    Ok(texts)
}

/// `(x, y)` integers: a cell, column then row from the top.
fn cell_arg(what: &str, v: &Bound<'_, PyAny>) -> PyResult<Cell> {
    let bad = || {
        PyValueError::new_err(format!(
            "{what}: expected (x, y) with an integer column and row (from the top), for example \
             (3, 7), got {}",
            v.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    };
    if v.is_instance_of::<PyString>() {
        return Err(bad());
    }
    let items: Vec<Bound<'_, PyAny>> = v.extract().map_err(|_| bad())?;
    let [x, y] = items.as_slice() else {
        return Err(bad());
    };
    let int = |c: &Bound<'_, PyAny>| -> PyResult<i32> {
        if c.is_instance_of::<PyFloat>() || c.is_instance_of::<PyBool>() {
            return Err(bad());
        }
        c.extract::<i32>().map_err(|_| bad())
    };
    Ok(Cell::new(int(x)?, int(y)?))
}

/// `(x, y)` finite floats.
fn point_arg(what: &str, v: &Bound<'_, PyAny>) -> PyResult<Point> {
    let bad = || {
        PyValueError::new_err(format!(
            "{what}: expected (x, y) with two numbers, metres, got {}",
            v.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    };
    if v.is_instance_of::<PyString>() {
        return Err(bad());
    }
    let items: Vec<f64> = v.extract().map_err(|_| bad())?;
    match items.as_slice() {
        [x, y] => Ok(Point::new(*x, *y)),
        _ => Err(bad()),
    }
}

/// `n x 2` float64 array of rows `[a, b]`.
fn pairs_f64<'py>(
    py: Python<'py>,
    rows: impl ExactSizeIterator<Item = [f64; 2]>,
) -> Bound<'py, PyArray2<f64>> {
    let n = rows.len();
    let flat: Vec<f64> = rows.flatten().collect();
    Array2::from_shape_vec((n, 2), flat)
        .unwrap_or_else(|_| Array2::zeros((0, 2)))
        .into_pyarray(py)
}

/// `n x 2` int64 array of cells `[x, y]`.
fn cells_i64<'py>(
    py: Python<'py>,
    cells: impl ExactSizeIterator<Item = [i64; 2]>,
) -> Bound<'py, PyArray2<i64>> {
    let n = cells.len();
    let flat: Vec<i64> = cells.flatten().collect();
    Array2::from_shape_vec((n, 2), flat)
        .unwrap_or_else(|_| Array2::zeros((0, 2)))
        .into_pyarray(py)
}

/// An occupancy grid: free and blocked cells, metres per cell and the world
/// position of its bottom-left corner.
#[pyclass(module = "iaco_qdwa", frozen, name = "Grid")]
struct Grid {
    grid: RsGrid,
    source: Option<PathBuf>,
}

/// A grid of the size of a 2-D view, its size checked before anything is
/// allocated, with the cells `blocked` says are blocked.
fn grid_of<T>(
    v: numpy::ndarray::ArrayView2<'_, T>,
    blocked: impl Fn(&T) -> bool,
) -> PyResult<RsGrid> {
    let (h, w) = v.dim();
    let mut grid = RsGrid::new(w, h).map_err(py_err)?;
    for ((row, col), c) in v.indexed_iter() {
        if blocked(c) {
            grid.set_blocked(Cell::new(col as i32, row as i32), true);
        }
    }
    Ok(grid)
}

/// The grid of an array of bool or integers (non-zero blocked), any strides.
fn grid_of_array(array: &Bound<'_, PyAny>) -> PyResult<RsGrid> {
    if let Ok(a) = array.extract::<PyReadonlyArray2<'_, bool>>() {
        return grid_of(a.as_array(), |&b| b);
    }
    if let Ok(a) = array.extract::<PyReadonlyArray2<'_, u8>>() {
        return grid_of(a.as_array(), |&c| c != 0);
    }
    let (ndim, dtype, kind) = match array.cast::<numpy::PyUntypedArray>() {
        Ok(a) => (a.ndim(), a.dtype().str()?.to_string(), a.dtype().kind()),
        Err(_) => (0, "?".to_string(), b'?'),
    };
    // Any other integer type (a list of 0/1 ints is int64): non-zero blocked.
    if ndim == 2 && matches!(kind, b'i' | b'u') {
        let mask = array.call_method1("astype", ("bool",))?;
        if let Ok(a) = mask.extract::<PyReadonlyArray2<'_, bool>>() {
            return grid_of(a.as_array(), |&b| b);
        }
    }
    Err(PyValueError::new_err(format!(
        "occupied: expected a 2-D array of bool or integers (rows from the top, true or \
         non-zero blocked), got {ndim} dimension(s) of dtype {dtype}"
    )))
}

#[pymethods]
impl Grid {
    /// A grid from a 2-D array of bool, uint8 or another integer type (true or
    /// non-zero: blocked),
    /// `occupied[row, column]` with row 0 the top line of the map, as in a
    /// MovingAI file; any memory order or strides.
    #[staticmethod]
    #[pyo3(signature = (occupied, resolution = 1.0, origin = None))]
    fn from_array(
        py: Python<'_>,
        occupied: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = resolution_arg)] resolution: f64,
        origin: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Grid> {
        let array = py.import("numpy")?.call_method1("asarray", (occupied,))?;
        let origin = match origin {
            Some(o) => point_arg("origin", o)?,
            None => Point::new(0.0, 0.0),
        };
        let grid = grid_of_array(&array)?
            .with_resolution(resolution)
            .and_then(|g| g.with_origin(origin))
            .map_err(py_err)?;
        Ok(Grid { grid, source: None })
    }

    /// Reads a map: a MovingAI `.map`, or a ROS map_server `.yaml` with its image.
    #[staticmethod]
    fn load(py: Python<'_>, #[pyo3(from_py_with = path_arg)] path: PathBuf) -> PyResult<Grid> {
        let p = path.clone();
        let grid = run_detached(py, move || load_map(&p, &MapLoadOptions::default()))?
            .map_err(|e| path_err(&path, e))?;
        Ok(Grid {
            grid,
            source: Some(path),
        })
    }

    /// The blocked cells as a `(height, width)` bool array, row 0 the top line.
    fn to_array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<bool>> {
        let (w, h) = (self.grid.width(), self.grid.height());
        Array2::from_shape_vec((h, w), self.grid.blocked_cells().to_vec())
            .unwrap_or_else(|_| Array2::from_elem((h, w), false))
            .into_pyarray(py)
    }

    /// Columns.
    #[getter]
    fn width(&self) -> usize {
        self.grid.width()
    }

    /// Rows.
    #[getter]
    fn height(&self) -> usize {
        self.grid.height()
    }

    /// `(height, width)`, the shape of `to_array()`.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.grid.height(), self.grid.width())
    }

    /// Metres per cell.
    #[getter]
    fn resolution(&self) -> f64 {
        self.grid.resolution()
    }

    /// The world position of the bottom-left corner, metres.
    #[getter]
    fn origin(&self) -> (f64, f64) {
        (self.grid.origin().x, self.grid.origin().y)
    }

    /// Number of blocked cells.
    fn count_blocked(&self) -> usize {
        self.grid.count_blocked()
    }

    /// The map as text rows, top first: `.` free, `@` blocked.
    fn to_rows(&self) -> Vec<String> {
        self.grid.to_rows()
    }

    fn __repr__(&self) -> String {
        let o = self.grid.origin();
        format!(
            "Grid(width={}, height={}, resolution={}, origin=({}, {}), blocked={})",
            self.grid.width(),
            self.grid.height(),
            self.grid.resolution(),
            o.x,
            o.y,
            self.grid.count_blocked()
        )
    }
}

/// The result of one `plan` query: the `plan --json` object and the curves.
#[pyclass(module = "iaco_qdwa", frozen, name = "PlanResult")]
struct PlanResult {
    out: PlanOutput,
    world: Vec<[f64; 2]>,
}

#[pymethods]
impl PlanResult {
    /// Whether a path was found.
    #[getter]
    fn found(&self) -> bool {
        self.out.record.found
    }

    /// The planner's name.
    #[getter]
    fn planner(&self) -> &str {
        &self.out.record.planner
    }

    /// The path's waypoints, an `(n, 2)` float64 array of cells (column, row
    /// from the top), start to goal; `(0, 2)` when no path was found.
    #[getter]
    fn path<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pairs_f64(
            py,
            self.out
                .record
                .path
                .iter()
                .map(|c| [f64::from(c[0]), f64::from(c[1])]),
        )
    }

    /// The waypoints as world points (cell centres, metres, y up), `(n, 2)` float64.
    #[getter]
    fn world_path<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pairs_f64(py, self.world.iter().copied())
    }

    /// The path's length in cells, `None` when no path was found.
    #[getter]
    fn length(&self) -> Option<f64> {
        self.out.record.length
    }

    /// The path's turning points, `None` when no path was found.
    #[getter]
    fn turns(&self) -> Option<usize> {
        self.out.record.turns
    }

    /// Wall time of the planner's call, milliseconds.
    #[getter]
    fn time_ms(&self) -> f64 {
        self.out.record.time_ms
    }

    /// Iterations run (iterative planners), else `None`.
    #[getter]
    fn iterations(&self) -> Option<usize> {
        self.out.record.iterations
    }

    /// The 1-based iteration of the last improvement (iterative planners).
    #[getter]
    fn converged_at(&self) -> Option<usize> {
        self.out.record.converged_at
    }

    /// The best length found in each iteration, float64 (`inf` where no ant
    /// or particle reached the goal); empty for the exact planners.
    #[getter]
    fn convergence<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.out.best_per_iteration)
    }

    /// The mean length of the successful solutions in each iteration, float64.
    #[getter]
    fn mean_per_iteration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.out.mean_per_iteration)
    }

    /// The cells the search explored, `(m, 2)` int64 (column, row).
    #[getter]
    fn explored<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        cells_i64(
            py,
            self.out
                .explored
                .iter()
                .map(|c| [i64::from(c.x), i64::from(c.y)]),
        )
    }

    /// The object `plan --json` prints for this query (one line, no newline).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.out.record)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot encode the result as JSON: {e}")))
    }

    fn __repr__(&self) -> String {
        let r = &self.out.record;
        match r.length {
            Some(l) => format!(
                "PlanResult(planner={:?}, found=True, length={l}, turns={}, waypoints={})",
                r.planner,
                r.turns.unwrap_or(0),
                r.path.len()
            ),
            None => format!("PlanResult(planner={:?}, found=False)", r.planner),
        }
    }
}

/// One query of `iaco-qdwa plan`: the planner `planner` (aco, iaco,
/// aco-elitist, pso, astar, theta-star, any-angle) from cell `start` to cell
/// `goal` (column, row from the top) on `grid`, seeded by `seed`. `params` are
/// keys of the `[aco]` section (aco, iaco, aco-elitist) or of `[pso]` (pso),
/// for example `ants=20, iterations=50`. Returns a `PlanResult`; a goal that
/// cannot be reached is `found == False`, bad input a `ValueError` with the
/// command line's message.
#[pyfunction]
#[pyo3(text_signature = "(grid, start, goal, planner='iaco', seed=0, **params)")]
#[pyo3(signature = (grid, start, goal, planner = "iaco".to_string(), seed = 0, **params))]
fn plan(
    py: Python<'_>,
    #[pyo3(from_py_with = grid_arg)] grid: Py<Grid>,
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = planner_arg)] planner: String,
    #[pyo3(from_py_with = seed_arg)] seed: u64,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<PlanResult> {
    let start = cell_arg("start", start)?;
    let goal = cell_arg("goal", goal)?;
    let mut settings = Vec::new();
    if let Some(params) = params {
        for (k, v) in params.iter() {
            let k: String = k.extract()?;
            let value = toml_value(&k, &v)?;
            settings.push((k, value));
        }
    }
    let g = grid.get();
    let rs = &g.grid;
    let out = run_detached(py, move || {
        api::plan(rs, &planner, &settings, start, goal, seed)
    })?
    .map_err(|e| {
        // As `plan --map FILE`: an endpoint error names the map file.
        let endpoint = matches!(e.field(), Some("start") | Some("goal"));
        match (&g.source, endpoint) {
            (Some(file), true) => py_err(e.with_file(file)),
            _ => py_err(e),
        }
    })?;
    let world = out
        .record
        .path
        .iter()
        .map(|c| {
            let p = rs.cell_to_world(Cell::new(c[0], c[1]));
            [p.x, p.y]
        })
        .collect();
    Ok(PlanResult { out, world })
}

/// The Rust side of the overhead measurement (docs/python.md): `repeats`
/// calls of the library's `api::plan`, each timed in Rust, seconds.
#[pyfunction]
#[pyo3(signature = (grid, start, goal, planner = "iaco".to_string(), seed = 0, repeats = 100))]
#[pyo3(text_signature = "(grid, start, goal, planner='iaco', seed=0, repeats=100)")]
fn _time_plan(
    py: Python<'_>,
    #[pyo3(from_py_with = grid_arg)] grid: Py<Grid>,
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = planner_arg)] planner: String,
    #[pyo3(from_py_with = seed_arg)] seed: u64,
    #[pyo3(from_py_with = repeats_arg)] repeats: usize,
) -> PyResult<Vec<f64>> {
    let start = cell_arg("start", start)?;
    let goal = cell_arg("goal", goal)?;
    let rs = &grid.get().grid;
    run_detached(py, move || {
        let mut times = Vec::with_capacity(repeats);
        for _ in 0..repeats {
            let t0 = Instant::now();
            let out = api::plan(rs, &planner, &[], start, goal, seed)?;
            times.push(t0.elapsed().as_secs_f64());
            std::hint::black_box(out);
        }
        Ok(times)
    })?
    .map_err(py_err)
}

/// A scenario: the map, the robot, the goal, unknown obstacles and the
/// parameter sections.
#[pyclass(module = "iaco_qdwa", frozen, name = "Scenario")]
struct Scenario {
    sc: RsScenario,
}

#[pymethods]
impl Scenario {
    /// Reads a scenario TOML file (a relative `map.file` is found beside it).
    /// As the command line's `navigate SCENARIO`, a name of an embedded
    /// scenario that is not a file loads that scenario.
    #[staticmethod]
    fn load(py: Python<'_>, #[pyo3(from_py_with = path_arg)] path: PathBuf) -> PyResult<Scenario> {
        let p = path.clone();
        let sc = run_detached(py, move || scenario::load(&p))?.map_err(|e| path_err(&path, e))?;
        Ok(Scenario { sc })
    }

    /// Parses scenario TOML text; `name` is used when the text has none, a
    /// relative `map.file` is found under `base_dir` (default: the current
    /// directory). Messages name the source `<string>`.
    #[staticmethod]
    #[pyo3(signature = (text, name = "scenario".to_string(), base_dir = None))]
    #[pyo3(text_signature = "(text, name='scenario', base_dir=None)")]
    fn from_toml(
        py: Python<'_>,
        #[pyo3(from_py_with = text_arg)] text: String,
        #[pyo3(from_py_with = name_arg)] name: String,
        #[pyo3(from_py_with = base_arg)] base_dir: Option<PathBuf>,
    ) -> PyResult<Scenario> {
        let base = base_dir.unwrap_or_else(|| PathBuf::from("."));
        let sc = run_detached(py, move || {
            scenario::parse_scenario(&text, Path::new("<string>"), &base, &name)
        })?
        .map_err(py_err)?;
        Ok(Scenario { sc })
    }

    /// One of the embedded scenarios (`Scenario.names()`).
    #[staticmethod]
    fn embedded(#[pyo3(from_py_with = name_arg)] name: String) -> PyResult<Scenario> {
        let Some(e) = embedded::get(&name) else {
            return Err(py_err(
                Error::bad_input(format!(
                    "no such embedded scenario; give one of the embedded scenarios: {}",
                    embedded::names()
                ))
                .with_file(&name),
            ));
        };
        Ok(Scenario {
            sc: e.load().map_err(py_err)?,
        })
    }

    /// The names of the embedded scenarios.
    #[staticmethod]
    fn names() -> Vec<&'static str> {
        embedded::list().iter().map(|e| e.name).collect()
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.sc.name
    }

    /// Its description.
    #[getter]
    fn description(&self) -> &str {
        &self.sc.description
    }

    /// The robot's map: the blocked cells known before the run.
    #[getter]
    fn grid(&self) -> Grid {
        Grid {
            grid: self.sc.known.clone(),
            source: None,
        }
    }

    /// The world as it is: every blocked cell, known or not.
    #[getter]
    fn truth(&self) -> Grid {
        Grid {
            grid: self.sc.truth.clone(),
            source: None,
        }
    }

    /// The start, metres.
    #[getter]
    fn start(&self) -> (f64, f64) {
        (self.sc.start().x, self.sc.start().y)
    }

    /// The goal, metres.
    #[getter]
    fn goal(&self) -> (f64, f64) {
        (self.sc.goal().x, self.sc.goal().y)
    }

    /// The start's cell on the map (column, row from the top), `None` off it.
    #[getter]
    fn start_cell(&self) -> Option<(i32, i32)> {
        self.sc.start_cell().map(|c| (c.x, c.y))
    }

    /// The goal's cell on the map, `None` off it.
    #[getter]
    fn goal_cell(&self) -> Option<(i32, i32)> {
        self.sc.goal_cell().map(|c| (c.x, c.y))
    }

    /// The static blocked cells unknown to the robot, `(k, 2)` int64.
    #[getter]
    fn unknown_cells<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        cells_i64(
            py,
            self.sc
                .unknown_cells
                .iter()
                .map(|c| [i64::from(c.x), i64::from(c.y)]),
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, map={} x {}, obstacles={})",
            self.sc.name,
            self.sc.known.width(),
            self.sc.known.height(),
            self.sc.obstacles.len()
        )
    }
}

/// One navigation episode: the `navigate --json` object, with the trace as arrays.
#[pyclass(module = "iaco_qdwa", frozen, name = "Run")]
struct Run {
    run: RunFile,
    training: Option<(usize, f64)>,
}

#[pymethods]
impl Run {
    /// `success`, `collision`, `timeout` or `no_path`.
    #[getter]
    fn outcome(&self) -> &str {
        self.run.outcome.name()
    }

    /// The scenario's name.
    #[getter]
    fn scenario(&self) -> &str {
        &self.run.scenario
    }

    /// The global planner's name.
    #[getter]
    fn global_planner(&self) -> &str {
        &self.run.global
    }

    /// The local planner's name.
    #[getter]
    fn local_planner(&self) -> &str {
        &self.run.local
    }

    /// The run seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.run.seed
    }

    /// Seconds to the goal, `None` unless the run succeeded.
    #[getter]
    fn time_to_goal_s(&self) -> Option<f64> {
        self.run.time_to_goal_s
    }

    /// Distance travelled, metres.
    #[getter]
    fn path_length_m(&self) -> f64 {
        self.run.path_length_m
    }

    /// Simulation steps.
    #[getter]
    fn steps(&self) -> usize {
        self.run.steps
    }

    /// The metrics of the run as a dict: `outcome`, `time_to_goal_s`,
    /// `path_length_m`, `global_path_length_m`, `compute_ms`, `steps`,
    /// `train_episodes`, `train_ms`.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("outcome", self.run.outcome.name())?;
        d.set_item("time_to_goal_s", self.run.time_to_goal_s)?;
        d.set_item("path_length_m", self.run.path_length_m)?;
        d.set_item("global_path_length_m", self.run.global_path_length_m)?;
        d.set_item("compute_ms", self.run.compute_ms)?;
        d.set_item("steps", self.run.steps)?;
        d.set_item("train_episodes", self.training.map_or(0, |t| t.0))?;
        d.set_item("train_ms", self.training.map_or(0.0, |t| t.1))?;
        Ok(d)
    }

    /// The trace, one entry per step: a dict of 1-D arrays `t`, `x`, `y`,
    /// `heading`, `v`, `omega` (float64) and `mode` (str: `track` or `avoid`).
    #[getter]
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let tr = &self.run.trace;
        let d = PyDict::new(py);
        d.set_item("t", PyArray1::from_slice(py, &tr.t))?;
        d.set_item("x", PyArray1::from_slice(py, &tr.x))?;
        d.set_item("y", PyArray1::from_slice(py, &tr.y))?;
        d.set_item("heading", PyArray1::from_slice(py, &tr.theta))?;
        d.set_item("v", PyArray1::from_slice(py, &tr.v))?;
        d.set_item("omega", PyArray1::from_slice(py, &tr.omega))?;
        let np = py.import("numpy")?;
        let mode: Vec<&str> = tr.mode.iter().map(|m| m.name()).collect();
        let mode = np.call_method1("array", (mode, "U5"))?;
        d.set_item("mode", mode)?;
        Ok(d)
    }

    /// Every unknown circle: a list of dicts with its `radius` (metres) and
    /// `track`, its position at every trace step, an `(n, 2)` float64 array.
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for o in &self.run.obstacles {
            let d = PyDict::new(py);
            d.set_item("radius", o.radius)?;
            d.set_item(
                "track",
                pairs_f64(
                    py,
                    o.x.iter()
                        .zip(&o.y)
                        .map(|(&x, &y)| [x, y])
                        .collect::<Vec<_>>()
                        .into_iter(),
                ),
            )?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The route the robot tracked, `(n, 2)` float64, metres.
    #[getter]
    fn global_path<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pairs_f64(py, self.run.global_path.iter().copied())
    }

    /// The global planner's own path, cell centres in metres, `(n, 2)` float64.
    #[getter]
    fn plan_path<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pairs_f64(py, self.run.plan_path.iter().copied())
    }

    /// Where the collision happened, metres, `None` unless it did.
    #[getter]
    fn collision(&self) -> Option<(f64, f64)> {
        self.run.collision.map(|c| (c[0], c[1]))
    }

    /// The object `navigate --json` prints (one line, no newline).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.run)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot encode the run as JSON: {e}")))
    }

    fn __repr__(&self) -> String {
        format!(
            "Run(scenario={:?}, global_planner={:?}, local_planner={:?}, seed={}, outcome={:?}, steps={})",
            self.run.scenario,
            self.run.global,
            self.run.local,
            self.run.seed,
            self.run.outcome.name(),
            self.run.steps
        )
    }
}

/// One episode of `iaco-qdwa navigate` on `scenario`: `preset` is `--preset`
/// (`default`, the project's best navigator, as the command line's default;
/// `paper`, Algorithm 1 as the paper states it), `global_planner` `--global`
/// (a planner of `plan`, or `straight`), `local_planner` `--local` (`dwa`,
/// `qdwa`), and `seed`, `avoid`, `replan`, `train_episodes`, `qtable` the
/// flags of those names; `None` leaves a choice to the preset, as an absent
/// flag does. `settings` are `--set` overrides, by their dotted names
/// (`**{"dwa.predict_time": 3}`) or a section at a time
/// (`dwa={"predict_time": 3}`). Returns a `Run`, whose `to_json()` is the
/// object `navigate --json` prints.
#[pyfunction]
#[pyo3(
    text_signature = "(scenario, preset='default', global_planner=None, local_planner=None, seed=0, avoid=None, replan=None, train_episodes=60, qtable=None, **settings)"
)]
#[pyo3(signature = (
    scenario, preset = "default".to_string(), global_planner = None, local_planner = None, seed = 0,
    avoid = None, replan = None, train_episodes = iaco_qdwa::combos::TRAIN_EPISODES, qtable = None,
    **settings
))]
#[allow(clippy::too_many_arguments)]
fn navigate(
    py: Python<'_>,
    #[pyo3(from_py_with = scenario_arg)] scenario: Py<Scenario>,
    #[pyo3(from_py_with = preset_arg)] preset: String,
    #[pyo3(from_py_with = global_arg)] global_planner: Option<String>,
    #[pyo3(from_py_with = local_arg)] local_planner: Option<String>,
    #[pyo3(from_py_with = seed_arg)] seed: u64,
    #[pyo3(from_py_with = avoid_arg)] avoid: Option<String>,
    #[pyo3(from_py_with = replan_arg)] replan: Option<String>,
    #[pyo3(from_py_with = episodes_arg)] train_episodes: usize,
    #[pyo3(from_py_with = qtable_arg)] qtable: Option<PathBuf>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<Run> {
    let request = NavigateRequest {
        preset,
        global: global_planner,
        local: local_planner,
        avoid,
        replan,
        seed,
        train_episodes,
        qtable: qtable.clone(),
        set: set_texts(settings)?,
    };
    let sc = &scenario.get().sc;
    let out =
        run_detached(py, move || api::navigate(sc, &request))?.map_err(|e| match &qtable {
            Some(q) if e.file() == Some(q.as_path()) => path_err(q, e),
            _ => py_err(e),
        })?;
    Ok(Run {
        run: out.run,
        training: out.training,
    })
}

/// One protocol of `iaco-qdwa experiment` (static, local, dynamic, ablation,
/// paper, dynamic-phases, sensing) with `runs` per row (default: the paper's
/// counts), base seed `seed`, `jobs` worker threads (default: every core;
/// the results do not depend on it) and `--set` overrides `settings` (as for
/// `navigate`). Returns the `results.json` document as a dict; nothing is
/// written.
#[pyfunction]
#[pyo3(signature = (name, runs = None, seed = iaco_qdwa::experiment::DEFAULT_SEED, jobs = None, **settings))]
fn experiment<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = name_arg)] name: String,
    #[pyo3(from_py_with = runs_arg)] runs: Option<usize>,
    #[pyo3(from_py_with = seed_arg)] seed: u64,
    #[pyo3(from_py_with = jobs_arg)] jobs: Option<usize>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let set = set_texts(settings)?;
    let json = run_detached(py, move || {
        let results = api::experiment(&name, runs, seed, jobs, &set)?;
        serde_json::to_string(&results)
            .map_err(|e| Error::failed(format!("cannot serialise results: {e}")))
    })?
    .map_err(py_err)?;
    py.import("json")?.call_method1("loads", (json,))
}

/// The extension module.
#[pymodule]
fn _iaco_qdwa(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Grid>()?;
    m.add_class::<Scenario>()?;
    m.add_class::<PlanResult>()?;
    m.add_class::<Run>()?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(navigate, m)?)?;
    m.add_function(wrap_pyfunction!(experiment, m)?)?;
    m.add_function(wrap_pyfunction!(_time_plan, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

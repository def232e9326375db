//! The Python package `chebrdf`: the bit-true model of a configured unit, as a cocotb test
//! bench or a script calls it (docs/interop.md). A thin layer over `chebrdf::interop::Model`:
//! numpy arrays in and out without copies where the layout allows, the GIL released while
//! a batch runs on the fast kernel, library errors raised as `chebrdf.Error` with the
//! CLI's messages.
//!
//! ```text
//!   Unit(**config) | Unit.from_config(path) --> Model
//!   eval(codes (k, P) int)          --detach--> Model::eval_rows   --> (k,) uint16 [, flags]
//!   eval_float(vectors..., exps)    --detach--> quantise, eval_rows --> (k,) uint16 [, flags]
//!   eval_one([codes])               ----------> Model::eval_row    --> int (one transaction)
//! ```

use chebrdf::interop::{Model, Shape};
use chebrdf::models::fast::Kernel;
use numpy::{
    AllowTypeChange, PyArray1, PyArrayLike1, PyArrayLike2, PyArrayMethods, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyTuple};
use serde_json::Value;

pyo3::create_exception!(
    chebrdf,
    Error,
    PyValueError,
    "A configuration or input the model refuses; the message is the CLI's `error:` line."
);

fn py_err(e: chebrdf::Error) -> PyErr {
    match e {
        chebrdf::Error::Io { .. } => PyOSError::new_err(e.to_string()),
        e => Error::new_err(e.to_string()),
    }
}

/// A Python value of a configuration keyword as JSON (the configuration file's form).
fn to_json(v: &Bound<'_, PyAny>) -> PyResult<Value> {
    if v.is_none() {
        return Ok(Value::Null);
    }
    if v.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(v.extract()?));
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(Value::from(i));
    }
    if let Ok(f) = v.extract::<f64>() {
        return serde_json::Number::from_f64(f)
            .map(Value::Number)
            .ok_or_else(|| Error::new_err(format!("{f} is not a finite number")));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(Value::String(s));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut m = serde_json::Map::new();
        for (k, x) in d.iter() {
            m.insert(k.extract::<String>()?, to_json(&x)?);
        }
        return Ok(Value::Object(m));
    }
    if let Ok(it) = v.try_iter() {
        return it
            .map(|x| to_json(&x?))
            .collect::<PyResult<Vec<_>>>()
            .map(Value::Array);
    }
    Err(PyTypeError::new_err(format!(
        "a configuration value must be a number, a string, a list or a dict, not {}",
        v.get_type().name()?
    )))
}

/// The codes of a 2-D array, row-major (a copy only when the array is not contiguous).
fn rows_of<'a>(a: &'a PyArrayLike2<'_, i64, AllowTypeChange>, p: usize) -> PyResult<RowData<'a>> {
    let shape = a.shape();
    if shape[1] != p {
        return Err(Error::new_err(format!(
            "inputs: codes of shape ({}, {}): this unit's rows hold {p} ports",
            shape[0], shape[1]
        )));
    }
    Ok(match a.as_slice() {
        Ok(s) => RowData::View(s),
        Err(_) => RowData::Owned(a.as_array().iter().copied().collect()),
    })
}

enum RowData<'a> {
    View(&'a [i64]),
    Owned(Vec<i64>),
}

impl RowData<'_> {
    fn get(&self) -> &[i64] {
        match self {
            RowData::View(s) => s,
            RowData::Owned(v) => v,
        }
    }
}

/// The float inputs of `eval_float`, `ideal`, `quantise`, owned (so that the GIL can go).
struct Floats {
    vecs: Vec<Vec<f64>>,
    x: Option<Vec<f64>>,
    exps: Vec<i64>,
}

impl Floats {
    fn vec_refs(&self) -> Vec<&[f64]> {
        self.vecs.iter().map(|v| v.as_slice()).collect()
    }
}

/// A configured unit's bit-true model.
///
/// ``Unit(**config)`` takes the keys of a configuration file (``chebrdf --config``), e.g.
/// ``Unit(model="phong", unit="explog", w_out=10)``, ``Unit(n_set=[8, 32, 128, 512])``,
/// ``Unit(target_mhz=40)``, ``Unit(rounding="half-even")`` (one mode for every point) or
/// ``Unit(rounding={"out": "trunc"})``. ``Unit.from_config(path)`` reads a configuration file
/// or a vector set's ``manifest.json``. Invalid settings raise ``chebrdf.Error`` with the
/// CLI's message.
#[pyclass(frozen, module = "chebrdf", name = "Unit")]
struct Unit {
    m: Model,
}

impl Unit {
    fn floats(&self, arrays: &Bound<'_, PyTuple>, what: &str) -> PyResult<Floats> {
        let names = match self.m.shape() {
            Shape::Blinn => "(normals, halves, exponents)",
            Shape::Phong => "(normals, lights, views, exponents)",
            Shape::Core => "(x, exponents)",
        };
        let want = self.m.vectors().max(1) + 1;
        if arrays.len() != want {
            return Err(PyTypeError::new_err(format!(
                "{what} of this unit takes {names}: {} arrays given",
                arrays.len()
            )));
        }
        let exps: PyArrayLike1<'_, i64, AllowTypeChange> = arrays.get_item(want - 1)?.extract()?;
        let exps = exps.as_array().to_vec();
        let k = exps.len();
        let mut vecs = Vec::new();
        let mut x = None;
        for i in 0..want - 1 {
            let item = arrays.get_item(i)?;
            if self.m.shape() == Shape::Core {
                let a: PyArrayLike1<'_, f64, AllowTypeChange> = item.extract()?;
                if a.len() != k {
                    return Err(Error::new_err(format!(
                        "inputs: {} angles for {k} exponents",
                        a.len()
                    )));
                }
                x = Some(a.as_array().to_vec());
            } else {
                let a: PyArrayLike2<'_, f64, AllowTypeChange> = item.extract()?;
                if a.shape() != [k, 3] {
                    return Err(Error::new_err(format!(
                        "inputs: argument {} has shape {:?}, expected ({k}, 3) for {k} exponents",
                        i + 1,
                        a.shape()
                    )));
                }
                vecs.push(a.as_array().iter().copied().collect());
            }
        }
        Ok(Floats { vecs, x, exps })
    }

    fn quantised(&self, f: &Floats) -> chebrdf::Result<Vec<i64>> {
        let mut rows = vec![0i64; f.exps.len() * self.m.ports().len()];
        self.m
            .quantise(&f.vec_refs(), f.x.as_deref(), &f.exps, &mut rows)?;
        Ok(rows)
    }

    /// Codes (and flags) as Python objects.
    fn outputs<'py>(
        py: Python<'py>,
        out: Vec<u16>,
        flags: Option<Vec<u8>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let codes = PyArray1::from_vec(py, out).into_any();
        match flags {
            None => Ok(codes),
            Some(f) => Ok((codes, PyArray1::from_vec(py, f))
                .into_pyobject(py)?
                .into_any()),
        }
    }

    fn run(
        &self,
        rows: &[i64],
        k: usize,
        flags: bool,
    ) -> chebrdf::Result<(Vec<u16>, Option<Vec<u8>>)> {
        let mut out = vec![0u16; k];
        let mut fl = flags.then(|| vec![0u8; k]);
        self.m.eval_rows(rows, &mut out, fl.as_deref_mut())?;
        Ok((out, fl))
    }
}

#[pymethods]
impl Unit {
    #[new]
    #[pyo3(signature = (**config))]
    fn new(config: Option<&Bound<'_, PyDict>>) -> PyResult<Unit> {
        let mut obj = serde_json::Map::new();
        if let Some(d) = config {
            for (k, v) in d.iter() {
                let key: String = k.extract()?;
                let mut val = to_json(&v)?;
                // One rounding mode for every point, as the CLI's --rounding gives.
                if let (true, Value::String(s)) = (key == "rounding", &val) {
                    let names = chebrdf::device::config::RoundingPoints::NAMES;
                    val = Value::Object(
                        names
                            .iter()
                            .map(|n| (n.to_string(), Value::String(s.clone())))
                            .collect(),
                    );
                }
                obj.insert(key, val);
            }
        }
        let cfg = chebrdf::device::config::Config::from_json_str(&Value::Object(obj).to_string())
            .map_err(|m| Error::new_err(format!("configuration: {m}")))?;
        Ok(Unit {
            m: Model::new(&cfg).map_err(py_err)?,
        })
    }

    /// The unit of a configuration file (the keys of ``chebrdf --config``) or of an
    /// exported vector set's ``manifest.json``.
    #[staticmethod]
    fn from_config(path: std::path::PathBuf) -> PyResult<Unit> {
        Ok(Unit {
            m: Model::from_json_file(&path).map_err(py_err)?,
        })
    }

    /// The same unit with its batches on another kernel: ``"auto"`` (the widest this CPU
    /// has), ``"scalar"``, ``"avx2"`` or ``"avx512"``.
    fn with_kernel(&self, kernel: &str) -> PyResult<Unit> {
        let k: Kernel = kernel.parse().map_err(Error::new_err)?;
        Ok(Unit {
            m: self.m.clone().with_kernel(k).map_err(py_err)?,
        })
    }

    /// Output codes of rows of port codes: ``codes`` is an integer array of shape (k, P)
    /// with the columns of ``ports`` (signed codes of the vector components, ``in_exp``
    /// the exponent's code). Returns a (k,) uint16 array, and with ``flags=True`` also a
    /// (k,) uint8 array of the ``FLAG_*`` bits (computed one sample at a time). The batch
    /// runs on the fast kernel without the GIL. A code its port cannot carry raises
    /// ``chebrdf.Error``.
    #[pyo3(signature = (codes, flags = false))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        codes: PyArrayLike2<'py, i64, AllowTypeChange>,
        flags: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let k = codes.shape()[0];
        let rows = rows_of(&codes, self.m.ports().len())?;
        let data = rows.get();
        let (out, fl) = py.detach(|| self.run(data, k, flags)).map_err(py_err)?;
        Unit::outputs(py, out, fl)
    }

    /// One transaction: the output code of one row of port codes (a sequence of ints in
    /// the order of ``ports``); with ``flags=True``, ``(code, flags)``. The cheap path for a
    /// cocotb scoreboard that predicts each transaction as it is sent.
    #[pyo3(signature = (codes, flags = false))]
    fn eval_one<'py>(
        &self,
        py: Python<'py>,
        codes: Vec<i64>,
        flags: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let o = self.m.eval_row(&codes).map_err(py_err)?;
        if flags {
            Ok((o.out, o.flags).into_pyobject(py)?.into_any())
        } else {
            Ok(o.out.into_pyobject(py)?.into_any())
        }
    }

    /// Output codes of float inputs, quantised as the CLI quantises an ``--inputs`` CSV
    /// (components rounded half to even and saturated to the input format): blinn
    /// ``eval_float(normals, halves, exponents)``, phong ``eval_float(normals, lights,
    /// views, exponents)`` with (k, 3) float arrays and (k,) integer exponents n; core mode
    /// ``eval_float(x, exponents)``. The same values ``chebrdf sim --dump`` writes in its
    /// ``out`` column; ``flags=True`` as in ``eval``.
    #[pyo3(signature = (*arrays, flags = false))]
    fn eval_float<'py>(
        &self,
        py: Python<'py>,
        arrays: &Bound<'py, PyTuple>,
        flags: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = self.floats(arrays, "eval_float")?;
        let k = f.exps.len();
        let (out, fl) = py
            .detach(|| {
                let rows = self.quantised(&f)?;
                self.run(&rows, k, flags)
            })
            .map_err(py_err)?;
        Unit::outputs(py, out, fl)
    }

    /// The port codes ``eval_float`` would send: a (k, P) int64 array (columns ``ports``).
    #[pyo3(signature = (*arrays))]
    fn quantise<'py>(
        &self,
        py: Python<'py>,
        arrays: &Bound<'py, PyTuple>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = self.floats(arrays, "quantise")?;
        let k = f.exps.len();
        let rows = py.detach(|| self.quantised(&f)).map_err(py_err)?;
        Ok(PyArray1::from_vec(py, rows)
            .reshape([k, self.m.ports().len()])?
            .into_any())
    }

    /// The float golden model's codes (the datapath recomputed in reals, independent of
    /// the integer model) for rows of port codes, as ``eval`` takes them.
    fn golden<'py>(
        &self,
        py: Python<'py>,
        codes: PyArrayLike2<'py, i64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<u16>>> {
        let k = codes.shape()[0];
        let rows = rows_of(&codes, self.m.ports().len())?;
        let data = rows.get();
        let mut out = vec![0u16; k];
        py.detach(|| self.m.golden_rows(data, &mut out))
            .map_err(py_err)?;
        Ok(PyArray1::from_vec(py, out))
    }

    /// Ideal ``cos^n`` in [0, 1] (float64, no quantisation) of float inputs given as to
    /// ``eval_float``; ``ideal * (2**w_out - 1)`` is on the output codes' scale.
    #[pyo3(signature = (*arrays))]
    fn ideal<'py>(
        &self,
        py: Python<'py>,
        arrays: &Bound<'py, PyTuple>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let f = self.floats(arrays, "ideal")?;
        let mut out = vec![0f64; f.exps.len()];
        py.detach(|| {
            self.m
                .ideal(&f.vec_refs(), f.x.as_deref(), &f.exps, &mut out)
        })
        .map_err(py_err)?;
        Ok(PyArray1::from_vec(py, out))
    }

    /// Cycles from an input transfer to its output (``params["LATENCY"]``).
    #[getter]
    fn latency(&self) -> usize {
        self.m.latency()
    }

    /// Cycles between two accepted inputs at full rate: 1 (parallel), 2 (shared).
    #[getter]
    fn interval(&self) -> usize {
        self.m.interval()
    }

    /// The ``localparam`` values of the unit's ``params.vh`` by name (docs/vectors.md; the
    /// vector-set line counts CYCLES, SAMPLES, OUTPUTS left out).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self.m.params() {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// The `` `define`` names of the unit's ``params.vh`` (``CHEBRDF_EXPLOG``, ...).
    #[getter]
    fn defines<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, self.m.defines())
    }

    /// The input ports of a row of ``eval``, in order (named as in rtl_model/brdf_unit.v).
    #[getter]
    fn ports(&self) -> Vec<&'static str> {
        self.m.ports().to_vec()
    }

    /// The configuration as a dict (the keys of a configuration file).
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text =
            serde_json::to_string(self.m.config()).map_err(|e| Error::new_err(e.to_string()))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// Output width in bits: codes are 0 ..= 2**w_out - 1 (UNORM: code / (2**w_out - 1)).
    #[getter]
    fn w_out(&self) -> u32 {
        self.m.w_out()
    }

    /// The kernel batches run on: ``"scalar"``, ``"avx2"`` or ``"avx512"``.
    #[getter]
    fn kernel(&self) -> &'static str {
        self.m.kernel().name()
    }

    fn __repr__(&self) -> String {
        format!(
            "chebrdf.Unit({})",
            chebrdf::device::describe::every_setting(self.m.design())
        )
    }
}

/// ``unit.quantise(*arrays)``: the port codes of float inputs, as the CLI quantises them.
#[pyfunction]
#[pyo3(signature = (unit, *arrays))]
fn quantise<'py>(
    py: Python<'py>,
    unit: &Bound<'py, Unit>,
    arrays: &Bound<'py, PyTuple>,
) -> PyResult<Bound<'py, PyAny>> {
    unit.get().quantise(py, arrays)
}

/// The bit-true model of the chebrdf specular unit (docs/interop.md).
#[pymodule]
#[pyo3(name = "chebrdf")]
fn chebrdf_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    use chebrdf::device::datapath::flag;
    m.add_class::<Unit>()?;
    m.add_function(wrap_pyfunction!(quantise, m)?)?;
    m.add("Error", m.py().get_type::<Error>())?;
    m.add("FLAG_BACK", flag::BACK)?;
    m.add("FLAG_D_CLAMPED", flag::D_CLAMPED)?;
    m.add("FLAG_N_BAD", flag::N_BAD)?;
    m.add("FLAG_BEYOND", flag::BEYOND)?;
    m.add("FLAG_LIGHT_BEHIND", flag::LIGHT_BEHIND)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

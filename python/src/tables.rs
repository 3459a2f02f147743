//! Tables read back for Python: a CSV table as one typed column each (int64 where every cell
//! is an integer, bool where every cell is `true` or `false`, float64 where every cell is a
//! number or empty, text otherwise), each handed to numpy without a copy; and the
//! provenance sidecar as a dict.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// What a column holds, found in a first pass over the cells.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Int,
    Bool,
    Float,
    Text,
}

impl Kind {
    /// The kind of a column that held `self` so far and then the cell `cell`.
    fn with(self, cell: &[u8]) -> Kind {
        let text = std::str::from_utf8(cell).ok();
        let is_int = || text.is_some_and(|t| t.parse::<i64>().is_ok());
        let is_bool = || matches!(cell, b"true" | b"false");
        let is_float = || cell.is_empty() || text.is_some_and(|t| t.parse::<f64>().is_ok());
        match self {
            Kind::Int if is_int() => Kind::Int,
            Kind::Bool if is_bool() => Kind::Bool,
            Kind::Int | Kind::Float if is_float() => Kind::Float,
            _ => Kind::Text,
        }
    }
}

/// A column being filled.
enum Column {
    Int(Vec<i64>),
    Bool(Vec<bool>),
    Float(Vec<f64>),
    Text(Vec<String>),
}

/// The CSV table `path`: its column names in order and a dict from each to a numpy array
/// (text columns as lists of str, made arrays by the Python side).
#[pyfunction]
pub(crate) fn read_table(py: Python<'_>, path: PathBuf) -> PyResult<(Vec<String>, Py<PyDict>)> {
    let (names, columns) = py
        .detach(|| columns_of(&path))
        .map_err(|e| crate::errors::raise("output.csv", format!("{}: {e}", path.display())))?;
    let d = PyDict::new(py);
    for (name, col) in names.iter().zip(columns) {
        match col {
            Column::Int(v) => d.set_item(name, numpy::PyArray1::from_vec(py, v))?,
            Column::Bool(v) => d.set_item(name, numpy::PyArray1::from_vec(py, v))?,
            Column::Float(v) => d.set_item(name, numpy::PyArray1::from_vec(py, v))?,
            Column::Text(v) => d.set_item(name, PyList::new(py, v)?)?,
        }
    }
    Ok((names, d.unbind()))
}

/// The columns of the CSV table `path`, read in two passes (the kinds, then the values).
fn columns_of(path: &std::path::Path) -> Result<(Vec<String>, Vec<Column>), csv::Error> {
    let bytes = std::fs::read(path).map_err(csv::Error::from)?;
    let mut r = csv::ReaderBuilder::new().from_reader(bytes.as_slice());
    let names: Vec<String> = r.headers()?.iter().map(str::to_owned).collect();
    let mut kinds: Vec<Option<Kind>> = vec![None; names.len()];
    let mut rows = 0usize;
    let mut rec = csv::ByteRecord::new();
    while r.read_byte_record(&mut rec)? {
        rows += 1;
        for (k, cell) in kinds.iter_mut().zip(rec.iter()) {
            *k = Some(match *k {
                None if cell.is_empty() => Kind::Float,
                None if matches!(cell, b"true" | b"false") => Kind::Bool,
                None => Kind::Int.with(cell),
                Some(kind) => kind.with(cell),
            });
        }
    }
    let mut columns: Vec<Column> = kinds
        .iter()
        .map(|k| match k.unwrap_or(Kind::Float) {
            Kind::Int => Column::Int(Vec::with_capacity(rows)),
            Kind::Bool => Column::Bool(Vec::with_capacity(rows)),
            Kind::Float => Column::Float(Vec::with_capacity(rows)),
            Kind::Text => Column::Text(Vec::with_capacity(rows)),
        })
        .collect();
    let mut r = csv::ReaderBuilder::new().from_reader(bytes.as_slice());
    while r.read_byte_record(&mut rec)? {
        for (col, cell) in columns.iter_mut().zip(rec.iter()) {
            let text = String::from_utf8_lossy(cell);
            match col {
                Column::Int(v) => v.push(text.parse().unwrap_or_default()),
                Column::Bool(v) => v.push(cell == b"true"),
                Column::Float(v) => v.push(text.parse().unwrap_or(f64::NAN)),
                Column::Text(v) => v.push(text.into_owned()),
            }
        }
    }
    Ok((names, columns))
}

/// The provenance sidecar `path` (TOML) as a dict.
#[pyfunction]
pub(crate) fn read_sidecar(py: Python<'_>, path: PathBuf) -> PyResult<Py<PyAny>> {
    let fail =
        |e: String| crate::errors::raise("output.sidecar", format!("{}: {e}", path.display()));
    let text = std::fs::read_to_string(&path).map_err(|e| fail(e.to_string()))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| fail(e.to_string()))?;
    value(py, &toml::Value::Table(table))
}

/// A TOML value as a Python object (dates as their text).
fn value(py: Python<'_>, v: &toml::Value) -> PyResult<Py<PyAny>> {
    use pyo3::IntoPyObjectExt;
    Ok(match v {
        toml::Value::String(s) => s.into_py_any(py)?,
        toml::Value::Integer(i) => i.into_py_any(py)?,
        toml::Value::Float(f) => f.into_py_any(py)?,
        toml::Value::Boolean(b) => b.into_py_any(py)?,
        toml::Value::Datetime(d) => d.to_string().into_py_any(py)?,
        toml::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(value(py, x)?)?;
            }
            l.into_py_any(py)?
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, value(py, x)?)?;
            }
            d.into_py_any(py)?
        }
    })
}

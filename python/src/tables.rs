//! Tables read back for Python: a CSV table as one typed column each (int64 where every cell
//! is an integer, bool where every cell is `true` or `false`, float64 where every cell is a
//! number or empty, text otherwise), each handed to numpy without a copy; and the
//! provenance sidecar as a dict.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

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
    let bytes = std::fs::read(&path)
        .map_err(|e| crate::errors::raise("output.io", format!("{}: {e}", path.display())))?;
    parse_table(py, path.display().to_string(), bytes)
}

/// The CSV table held in `data` (read from `label`), as [`read_table`] gives it.
#[pyfunction]
pub(crate) fn parse_table(
    py: Python<'_>,
    label: String,
    data: Vec<u8>,
) -> PyResult<(Vec<String>, Py<PyDict>)> {
    let (names, columns) = py
        .detach(|| columns_of(&data))
        .map_err(|e| crate::errors::raise("output.csv", format!("{label}: {e}")))?;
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

/// The columns of the CSV table `bytes`, in one pass: each column is filled as the kind its
/// cells so far allow (int64, then float64 when a cell is a float or empty, bool while every
/// cell is `true` or `false`). A column that meets text after numbers or bools is read again
/// as text in a second pass, the only case that needs one.
fn columns_of(bytes: &[u8]) -> Result<(Vec<String>, Vec<Column>), csv::Error> {
    let mut r = csv::ReaderBuilder::new().from_reader(bytes);
    let names: Vec<String> = r.headers()?.iter().map(str::to_owned).collect();
    let mut columns: Vec<Option<Column>> = (0..names.len()).map(|_| None).collect();
    let mut again = vec![false; names.len()];
    let mut rec = csv::ByteRecord::new();
    while r.read_byte_record(&mut rec)? {
        for (k, cell) in rec.iter().enumerate().take(names.len()) {
            if again[k] {
                continue;
            }
            let col = columns[k].get_or_insert_with(|| Column::first(cell));
            if !col.push(cell) {
                again[k] = true;
            }
        }
    }
    let mut columns: Vec<Column> = columns
        .into_iter()
        .map(|c| c.unwrap_or(Column::Float(Vec::new())))
        .collect();
    if again.iter().any(|&a| a) {
        for (k, a) in again.iter().enumerate() {
            if *a {
                columns[k] = Column::Text(Vec::new());
            }
        }
        let mut r = csv::ReaderBuilder::new().from_reader(bytes);
        while r.read_byte_record(&mut rec)? {
            for (k, cell) in rec.iter().enumerate().take(names.len()) {
                if let (true, Column::Text(v)) = (again[k], &mut columns[k]) {
                    v.push(String::from_utf8_lossy(cell).into_owned());
                }
            }
        }
    }
    Ok((names, columns))
}

impl Column {
    /// An empty column of the kind its first cell `cell` has.
    fn first(cell: &[u8]) -> Column {
        let text = std::str::from_utf8(cell).unwrap_or("");
        if matches!(cell, b"true" | b"false") {
            Column::Bool(Vec::new())
        } else if text.parse::<i64>().is_ok() {
            Column::Int(Vec::new())
        } else if cell.is_empty() || text.parse::<f64>().is_ok() {
            Column::Float(Vec::new())
        } else {
            Column::Text(Vec::new())
        }
    }

    /// Adds `cell`, widening int64 to float64 where it must; false if the cell is text in a
    /// column of numbers or bools (which is then read again as text).
    fn push(&mut self, cell: &[u8]) -> bool {
        let text = std::str::from_utf8(cell).unwrap_or("\u{0}");
        match self {
            Column::Text(v) => v.push(String::from_utf8_lossy(cell).into_owned()),
            Column::Bool(v) => match cell {
                b"true" => v.push(true),
                b"false" => v.push(false),
                _ => return false,
            },
            Column::Int(v) => {
                if let Ok(i) = text.parse::<i64>() {
                    v.push(i);
                } else if let Some(x) = float(cell, text) {
                    // Integers are exact in f64 to 2^53, beyond any count our tables hold.
                    let mut f: Vec<f64> = v.iter().map(|&i| i as f64).collect();
                    f.push(x);
                    *self = Column::Float(f);
                } else {
                    return false;
                }
            }
            Column::Float(v) => match float(cell, text) {
                Some(x) => v.push(x),
                None => return false,
            },
        }
        true
    }
}

/// A float cell: a number, or NaN for an empty cell; none for text.
fn float(cell: &[u8], text: &str) -> Option<f64> {
    if cell.is_empty() {
        Some(f64::NAN)
    } else {
        text.parse().ok()
    }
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

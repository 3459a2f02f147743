//! Inertia histories from a table: the abstract kind's `table`, a CSV of τ, the six components
//! of the inertia tensor I(τ) in a body-fixed frame and the internal angular momentum h(τ)
//! (over ε: per unit rate of τ) in the same frame, as another model computed them.
//!
//! Each column is interpolated by a cubic spline with not-a-knot ends (error O(h⁴) up to the
//! ends, exact derivatives of the interpolant). A τ written on two consecutive rows marks a
//! **break**: the splines restart there (two pieces joined by value only), for a history whose
//! second derivative jumps (a ramp's ends), which a C² spline through the kink would smear
//! over O(h²). The principal axes may turn: the geometry follows them as for a body with
//! parts ([`crate::mass_geometry`]) and f comes from I, I′ and h the same way.
//!
//! Checks, each naming the file, the line and the column: the header (the ten columns, in any
//! order, nothing else), numbers finite, τ increasing (one repeat = a break, never two), the
//! knots covering [0, K], rows no closer than one interval of the geometry grid
//! ([`MIN_ROW_SPACING`]), every row's tensor that of a body (positive definite,
//! each moment at most the sum of the others). Distinct moments are checked by the geometry.
//! The format: docs/body-files.md § Inertia histories.

use super::profile::{Spline, SplineBoundary};
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

/// The columns of an inertia table, in the order `export inertia-table` writes them. The
/// products of inertia carry the tensor's sign (Ixy = −Σ m x y), as in `mass_properties`.
pub const COLUMNS: [&str; 10] = [
    "tau", "ixx", "iyy", "izz", "ixy", "ixz", "iyz", "hx", "hy", "hz",
];

/// The smallest τ-spacing of two rows, as a fraction of the horizon K: one interval of the grid
/// on which the geometry is checked ([`super::GRID_INTERVALS`]). A profile's time scale must
/// span 4 intervals ([`super::MIN_PROFILE_TIME_SCALE`]) because it is the width of a whole
/// motion; a row spacing is the width of one cubic piece, and with rows no denser than the
/// grid every piece holds at most one interval: the nodes see each row's value, the gap minima
/// between nodes are bisected and the axes' continuity is checked node to node.
pub const MIN_ROW_SPACING: f64 = 1.0 / super::GRID_INTERVALS as f64;

/// Knots written at K·i/n differ from the exact spacing by a few ulps: the spacing check
/// accepts rows this much (relative) closer than [`MIN_ROW_SPACING`]·K.
const SPACING_SLACK: f64 = 1e-9;

/// A row of the table that cannot be used: where and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}{}: {message}", column.as_ref().map(|c| format!(", column {c}")).unwrap_or_default())]
pub struct TableError {
    /// The line in the file (1-based; 1 is the header, or the first line for an empty file).
    pub line: u64,
    /// The column, where one is at fault.
    pub column: Option<String>,
    /// What is wrong.
    pub message: String,
    /// A stable identifier of the problem (`header`, `not_a_number`, `unsorted`, …).
    pub kind: &'static str,
}

fn fail(line: u64, column: Option<&str>, kind: &'static str, message: String) -> TableError {
    TableError {
        line,
        column: column.map(str::to_owned),
        message,
        kind,
    }
}

/// One piece between breaks: nine splines (six tensor components, three of h) on one set of
/// knots.
#[derive(Debug, Clone, PartialEq)]
struct Piece {
    start: f64,
    splines: Vec<Spline>,
}

/// I(τ), I′(τ) and h(τ) of a table at one τ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableSample {
    /// The inertia tensor in the table's frame.
    pub inertia: Matrix3<f64>,
    /// dI/dτ.
    pub d_inertia: Matrix3<f64>,
    /// The internal angular momentum over ε.
    pub h: Vector3<f64>,
}

/// An inertia history read from a table: pieces of splines, a break between two pieces.
#[derive(Debug, Clone, PartialEq)]
pub struct InertiaTable {
    pieces: Vec<Piece>,
    rows: usize,
}

impl InertiaTable {
    /// Reads the table in `text` (CSV, `#` comment lines allowed) for a body of horizon
    /// `horizon`; every error names the line and column.
    pub fn parse(text: &str, horizon: f64) -> Result<Self, TableError> {
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header = reader
            .headers()
            .map_err(|e| fail(1, None, "header", format!("cannot read the header: {e}")))?
            .clone();
        let header_line = header.position().map_or(1, |p| p.line().max(1));
        if header.is_empty() {
            return Err(fail(
                1,
                None,
                "header",
                format!(
                    "empty table: the header must name the columns {}",
                    COLUMNS.join(", ")
                ),
            ));
        }
        // Column i of the file holds COLUMNS[index[i]].
        let mut index = Vec::with_capacity(header.len());
        for name in header.iter() {
            let lower = name.to_ascii_lowercase();
            let Some(k) = COLUMNS.iter().position(|c| *c == lower) else {
                return Err(fail(
                    header_line,
                    Some(name),
                    "header",
                    format!(
                        "unknown column \"{}\" (the columns are {})",
                        crate::text::elide(name),
                        COLUMNS.join(", ")
                    ),
                ));
            };
            if index.contains(&k) {
                return Err(fail(
                    header_line,
                    Some(name),
                    "header",
                    format!("column \"{}\" given twice", crate::text::elide(name)),
                ));
            }
            index.push(k);
        }
        if let Some(missing) = (0..COLUMNS.len()).find(|k| !index.contains(k)) {
            return Err(fail(
                header_line,
                Some(COLUMNS[missing]),
                "header",
                format!("column \"{}\" missing", COLUMNS[missing]),
            ));
        }
        // Rows: (line, [τ, six components, three of h]).
        let mut rows: Vec<(u64, [f64; 10])> = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                fail(line, None, "csv", format!("malformed row: {e}"))
            })?;
            let line = record.position().map_or(0, |p| p.line());
            let mut row = [0.0; 10];
            for (i, field) in record.iter().enumerate() {
                let col = COLUMNS[index[i]];
                let v: f64 = field.parse().map_err(|_| {
                    fail(
                        line,
                        Some(col),
                        "not_a_number",
                        format!("\"{}\" is not a number", crate::text::elide(field)),
                    )
                })?;
                if !v.is_finite() {
                    return Err(fail(
                        line,
                        Some(col),
                        "not_finite",
                        format!("{field} is not finite"),
                    ));
                }
                row[index[i]] = v;
            }
            check_tensor(line, &row)?;
            rows.push((line, row));
        }
        Self::from_rows(&rows, horizon)
    }

    /// The table from rows (line, [τ, Ixx, Iyy, Izz, Ixy, Ixz, Iyz, hx, hy, hz]) already
    /// checked one by one.
    fn from_rows(rows: &[(u64, [f64; 10])], horizon: f64) -> Result<Self, TableError> {
        let last_line = rows.last().map_or(1, |r| r.0);
        if rows.len() < 2 {
            return Err(fail(
                last_line,
                Some("tau"),
                "too_few_rows",
                format!("{} row(s): a history needs at least 2", rows.len()),
            ));
        }
        // Split at breaks: a τ equal to the previous row's.
        let mut pieces_rows: Vec<&[(u64, [f64; 10])]> = Vec::new();
        let mut start = 0;
        for i in 1..rows.len() {
            let (line, t) = (rows[i].0, rows[i].1[0]);
            let prev = rows[i - 1].1[0];
            if t < prev {
                return Err(fail(
                    line,
                    Some("tau"),
                    "unsorted",
                    format!("τ = {t} after τ = {prev}: the rows must be sorted by τ"),
                ));
            }
            if t == prev {
                if i > 1 && start == i - 1 {
                    return Err(fail(
                        line,
                        Some("tau"),
                        "unsorted",
                        format!("τ = {t} on three rows: a break repeats a τ once"),
                    ));
                }
                pieces_rows.push(&rows[start..i]);
                start = i;
            }
        }
        pieces_rows.push(&rows[start..]);
        let (first, last) = (rows[0].1[0], rows[rows.len() - 1].1[0]);
        // Coverage with the spacing's slack: a τ printed to 10 digits may end a hair short.
        let slack = SPACING_SLACK * horizon;
        if first > slack || last < horizon - slack {
            return Err(fail(
                if first > slack { rows[0].0 } else { last_line },
                Some("tau"),
                "coverage",
                format!("the knots cover [{first}, {last}], not the horizon [0, {horizon}]"),
            ));
        }
        let min_piece = MIN_ROW_SPACING * horizon;
        let mut pieces = Vec::with_capacity(pieces_rows.len());
        for p in &pieces_rows {
            if p.len() < 2 {
                return Err(fail(
                    p[0].0,
                    Some("tau"),
                    "break",
                    format!(
                        "a break at τ = {} leaves a piece of one row: a piece needs 2 rows",
                        p[0].1[0]
                    ),
                ));
            }
            for w in p.windows(2) {
                let gap = w[1].1[0] - w[0].1[0];
                if gap < min_piece * (1.0 - SPACING_SLACK) {
                    return Err(fail(
                        w[1].0,
                        Some("tau"),
                        "too_fast",
                        format!(
                            "τ = {} follows τ = {} at {gap}: rows closer than {min_piece} \
                             (one interval of the geometry grid over [0, K]) hold motions \
                             faster than the grid checks",
                            w[1].1[0], w[0].1[0]
                        ),
                    ));
                }
            }
            let tau: Vec<f64> = p.iter().map(|r| r.1[0]).collect();
            let splines = (1..10)
                .map(|k| {
                    Spline::new(
                        tau.clone(),
                        p.iter().map(|r| r.1[k]).collect(),
                        SplineBoundary::NotAKnot,
                    )
                    .map_err(|e| fail(p[0].0, Some(COLUMNS[k]), "spline", e.to_string()))
                })
                .collect::<Result<Vec<_>, _>>()?;
            pieces.push(Piece {
                start: tau[0],
                splines,
            });
        }
        Ok(InertiaTable {
            pieces,
            rows: rows.len(),
        })
    }

    /// Reads the table file `path` (for errors and the message) from its text.
    pub fn read(path: &Path, horizon: f64) -> Result<(Self, Vec<u8>), super::BodyError> {
        let bytes = std::fs::read(path).map_err(|error| super::BodyError::Read {
            path: path.to_path_buf(),
            error,
        })?;
        let text = String::from_utf8_lossy(&bytes);
        let table = Self::parse(&text, horizon).map_err(|e| super::BodyError::External {
            path: path.to_path_buf(),
            line: Some(e.line),
            element: e
                .column
                .clone()
                .map_or("row".to_owned(), |c| format!("column {c}")),
            message: e.message.clone(),
            kind: format!("body.table.{}", e.kind),
        })?;
        Ok((table, bytes))
    }

    /// The same history with h times `k`, as a body's rotors spun `k` times faster (in fixed
    /// principal axes f = I⁻¹h scales by `k`).
    pub fn scaled_h(&self, k: f64) -> Self {
        let mut t = self.clone();
        for p in &mut t.pieces {
            for s in &mut p.splines[6..] {
                *s = s.scaled(k);
            }
        }
        t
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The τ of every break, ascending.
    pub fn breaks(&self) -> Vec<f64> {
        self.pieces.iter().skip(1).map(|p| p.start).collect()
    }

    /// I, I′ and h at τ (at a break, the piece to the right; outside the knots the end pieces
    /// are extended).
    pub fn sample(&self, tau: f64) -> TableSample {
        let k = self
            .pieces
            .partition_point(|p| p.start <= tau)
            .saturating_sub(1);
        let s: Vec<_> = self.pieces[k]
            .splines
            .iter()
            .map(|sp| sp.sample(tau))
            .collect();
        let tensor = |v: [f64; 6]| crate::rigid_body::inertia_from_six(&v);
        TableSample {
            inertia: tensor([
                s[0].value, s[1].value, s[2].value, s[3].value, s[4].value, s[5].value,
            ]),
            d_inertia: tensor([s[0].d1, s[1].d1, s[2].d1, s[3].d1, s[4].d1, s[5].d1]),
            h: Vector3::new(s[6].value, s[7].value, s[8].value),
        }
    }
}

/// The row's tensor is a body's ([`crate::rigid_body::physical_moments`]).
fn check_tensor(line: u64, row: &[f64; 10]) -> Result<(), TableError> {
    let t = crate::rigid_body::inertia_from_six(&[row[1], row[2], row[3], row[4], row[5], row[6]]);
    crate::rigid_body::physical_moments(&t).map(|_| ()).map_err(|e| {
        fail(
            line,
            Some("ixx"),
            "not_an_inertia",
            format!(
                "the tensor (ixx, iyy, izz, ixy, ixz, iyz) = ({}, {}, {}, {}, {}, {}) has principal \
                 moments {:.6e}, {:.6e}, {:.6e}: not a body's (positive, each at most the sum of \
                 the others)",
                row[1], row[2], row[3], row[4], row[5], row[6], e[0], e[1], e[2]
            ),
        )
    })
}

/// The knots of an exported table over [0, K]: pieces between the `breaks` (sorted, inside
/// (0, K); those closer than the smallest accepted piece to the previous knot are dropped),
/// each cut into equal intervals no longer than K/`intervals`, a break written twice.
pub fn knots(horizon: f64, intervals: usize, breaks: &[f64]) -> Vec<f64> {
    let min_piece = MIN_ROW_SPACING * horizon;
    let mut ends = vec![0.0];
    for &b in breaks {
        let last = *ends.last().unwrap_or(&0.0);
        if b - last >= min_piece && horizon - b >= min_piece {
            ends.push(b);
        }
    }
    ends.push(horizon);
    let width = horizon / intervals.max(1) as f64;
    let mut out = Vec::new();
    for w in ends.windows(2) {
        let n = ((w[1] - w[0]) / width).ceil().max(1.0) as usize;
        // Intervals no shorter than the smallest accepted piece.
        let n = n.min(((w[1] - w[0]) / min_piece).floor().max(1.0) as usize);
        for i in 0..=n {
            out.push(if i == n {
                w[1]
            } else {
                w[0] + (w[1] - w[0]) * i as f64 / n as f64
            });
        }
    }
    out
}

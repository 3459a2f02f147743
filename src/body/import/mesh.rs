//! Triangle-mesh readers and mass properties computed **exactly as MuJoCo 4.2.0 compiles a
//! mesh geom**.
//!
//! # What this module reproduces
//!
//! MuJoCo turns a `<mesh>` asset plus a `<geom type="mesh">` into a body's `body_mass`,
//! `body_ipos`, `body_iquat` and `body_inertia`. This module re-implements that pipeline in
//! the same floating-point operation order as MuJoCo's C++ (`mjCMesh::Process`,
//! `ComputeFaceCentroid`, `ComputeVolume`, `ComputeSurfaceArea`, `ComputeInertia`,
//! `mjuu_eig3`, `mjCGeom::SetInertia`, `mjuu_frameaccum`), so that the results are
//! bit-identical to MuJoCo's in most tested cases and within 1.1e-15 relative in all 153 of
//! them (the convex hull is triangulated differently from qhull; see `REPORT.md`).
//!
//! The steps are:
//!
//! 1. **Reading.** Vertices are stored as `f32`, as MuJoCo does (OBJ numbers and inline
//!    `vertex` attributes are rounded *directly* from decimal to the nearest `f32`; binary STL
//!    is `f32` already). OBJ faces with four corners are split along the shorter diagonal
//!    (computed in `f32`), faces with more corners are ear-clipped, both as MuJoCo's OBJ
//!    loader (tinyobjloader, `triangulate = true`) does. Only the faces of the **first**
//!    `o`/`g` group that has faces are kept, as MuJoCo does. Binary STL vertices are
//!    de-duplicated by exact value in order of first appearance, as MuJoCo does.
//! 2. **Hull.** For `inertia="convex"`, for meshes without faces, and whenever the geom
//!    collides (MuJoCo then needs the hull), the convex hull is built (here: a quickhull in
//!    `f64`; MuJoCo: qhull) after MuJoCo's colocated / collinear / coplanar checks.
//! 3. **Transform.** `refpos`, `refquat` and `scale` (per axis) are applied in `f64`; a scale
//!    with negative determinant flips the winding.
//! 4. **Mass properties** per unit density (see [`InertiaMode`] for the four settings; the
//!    default in 4.2.0 is [`InertiaMode::Legacy`]):
//!    * `facecen` = area-weighted centroid of the faces;
//!    * volume and centre of mass from pyramids `(facecen, triangle)`:
//!      `V_i = ((c_i - facecen) . n_i) A_i / 3`, `com = sum V_i (3/4 c_i + 1/4 facecen) / sum V_i`
//!      (shell: weights `A_i`);
//!    * second moments about the centre of mass from pyramids `(com, triangle)` with the
//!      vertices `D, E, F` relative to `com`:
//!      `P_jk += w_i / C * (2 (D_j D_k + E_j E_k + F_j F_k) + D_j E_k + D_k E_j + D_j F_k
//!      + D_k F_j + E_j F_k + E_k F_j)` with `w_i = (c_i . n_i) A_i / 3`, `C = 20`
//!      (shell: `w_i = A_i`, `C = 12`); the volume (area) that MuJoCo keeps is `sum w_i`;
//!    * the inertia tensor about the centre is `I = tr(P) 1 - P`.
//! 5. **Principal axes** with MuJoCo's quaternion Jacobi iteration `mjuu_eig3`, which for
//!    meshes stops at an off-diagonal residual of `1e-7` relative ("vertices are float32").
//!    The equivalent inertia box `b_k = 1/2 sqrt(6 (e_j + e_l - e_k) / V)` is kept, and the
//!    geom's diagonal inertia is re-derived from it: `I_0 = m (b_1^2 + b_2^2) / 3`, ...
//! 6. **Placement.** The geom frame becomes `geom_pos + R(geom_quat) com`,
//!    `geom_quat * mesh_quat`; a body with this single geom gets exactly that frame as its
//!    inertial frame, its mass and its diagonal inertia.
//!
//! [`BodyInertial::full_inertia`] is the tensor MuJoCo's model implies,
//! `R(iquat) diag(inertia) R(iquat)^T`. Because of the `1e-7` early stop of step 5 this can
//! differ from the exact tensor of the mesh by up to ~1e-7 relative; the exact tensor is
//! [`BodyInertial::exact_full_inertia`] (and [`MeshInertia::inertia`] in the mesh frame).
//!
//! # Formats
//!
//! * Binary STL, as MuJoCo reads it: 80-byte header, `u32` triangle count in `1..=200000`, file
//!   size exactly `84 + 50 n`. A header starting with `solid` does not matter.
//! * ASCII STL: **MuJoCo refuses it** (it reads every `.stl` as binary); [`read_stl`] accepts it
//!   as an extension, choosing ASCII only when the bytes do not form a valid binary STL and
//!   start with `solid`.
//! * Wavefront OBJ: `v` and `f` lines; `v/vt/vn`, `v//vn`, `v/vt` corners; negative (relative)
//!   indices; `vt`, `vn`, `vp`, `s`, `usemtl`, `mtllib`, `l`, `p` lines are ignored; `o`/`g`
//!   start a new group (see above).
//! * Inline `vertex` / `face` attributes of `<mesh>` ([`parse_inline`]).
//!
//! The readers are stricter than MuJoCo where MuJoCo silently accepts broken input (a bad
//! number becomes 0, a missing coordinate becomes 0, a face with fewer than three corners or
//! an out-of-range quad is dropped); they return a [`MeshError`] naming the line, triangle or
//! byte offset instead. They never panic on input.

use nalgebra::{Matrix3, Quaternion, Vector3};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// MuJoCo's `mjMINVAL`.
const MJMINVAL: f64 = 1e-15;
/// MuJoCo's compiler `mjEPS`.
const MJEPS: f64 = 1e-14;
/// Largest triangle count MuJoCo accepts in a binary STL.
pub const STL_MAX_TRIANGLES: u32 = 200_000;

// ------------------------------------------------------------------------------------------------
// Errors
// ------------------------------------------------------------------------------------------------

/// Which reader produced an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// ASCII STL.
    AsciiStl,
    /// Binary STL.
    BinaryStl,
    /// Inline `vertex`/`face` attributes of `<mesh>`.
    Inline,
    /// A [`Mesh`] built in memory.
    Memory,
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Obj => "OBJ",
            Format::AsciiStl => "ASCII STL",
            Format::BinaryStl => "binary STL",
            Format::Inline => "inline mesh",
            Format::Memory => "mesh",
        })
    }
}

/// Everything that can go wrong reading a mesh or computing its mass properties.
///
/// Reader errors name the place (line for text formats, triangle and byte offset for binary
/// STL, element index for inline data). Processing errors carry MuJoCo's own wording (their
/// [`Display`](fmt::Display) text is MuJoCo's message with the mesh name left out).
#[derive(Debug, Clone, PartialEq)]
#[allow(missing_docs)] // the fields are named by what they hold; each variant says what it is
pub enum MeshError {
    /// The file could not be read.
    Io { path: PathBuf, message: String },
    /// The extension is not one MuJoCo 4.2 decodes (`.stl`, `.STL`, `.obj`, `.OBJ`).
    UnsupportedExtension { path: PathBuf },
    /// A text file is not valid UTF-8.
    NotText { format: Format, byte_offset: usize },
    /// The STL file has no bytes at all.
    StlEmpty,
    /// Shorter than the 84-byte binary header, and not ASCII.
    StlTooShort { len: usize },
    /// The triangle count at byte 80 is not in `1..=200000` (and the file is not ASCII).
    StlTriangleCount { count: u32 },
    /// The file ends before the declared triangles do.
    StlTruncated {
        /// Triangle count declared at byte 80.
        declared: u32,
        /// Number of complete 50-byte triangle records present.
        complete_triangles: u64,
        /// Zero-based index of the first incomplete triangle.
        first_incomplete_triangle: u64,
        /// Byte offset at which the first incomplete record starts.
        byte_offset: u64,
        /// Actual file length.
        len: u64,
        /// Length implied by the declared count, `84 + 50 * declared`.
        expected_len: u64,
    },
    /// The file is longer than the declared triangles.
    StlTrailingBytes {
        declared: u32,
        len: u64,
        expected_len: u64,
    },
    /// A binary STL coordinate exceeds MuJoCo's bound of `2^30` in magnitude.
    StlVertexOutOfBounds {
        triangle: u64,
        corner: usize,
        byte_offset: u64,
        value: f32,
    },
    /// A vertex coordinate is NaN or infinite.
    NonFiniteVertex { format: Format, location: Location },
    /// A token is not a number (or not an integer index).
    BadNumber {
        format: Format,
        location: Location,
        token: String,
    },
    /// A `v` line (or ASCII STL `vertex` line) has fewer than three coordinates.
    MissingCoordinate { format: Format, line: usize },
    /// An OBJ face uses index 0, which does not exist in OBJ numbering.
    ZeroIndex { line: usize },
    /// A face refers to a vertex that does not exist.
    IndexOutOfRange {
        format: Format,
        location: Location,
        index: i64,
        vertex_count: usize,
    },
    /// A face has fewer than three corners.
    FaceTooFewVertices {
        format: Format,
        line: usize,
        count: usize,
    },
    /// An OBJ polygon that tinyobjloader's ear clipping (and so MuJoCo) only partly
    /// triangulates; reported only with [`ObjOptions::strict_polygons`].
    PolygonNotTriangulated {
        line: usize,
        corners: usize,
        triangles: usize,
    },
    /// Malformed ASCII STL structure (`facet`, `outer loop`, `vertex` x3, `endloop`, `endfacet`).
    AsciiStlSyntax {
        line: usize,
        expected: &'static str,
        found: String,
    },
    /// Inline data length is not a multiple of 3.
    InlineNotMultipleOf3 { what: &'static str, len: usize },
    /// No faces where faces are required (an ASCII STL without facets).
    NoFaces { format: Format },
    /// MuJoCo: "at least 4 vertices required".
    TooFewVertices { count: usize },
    /// MuJoCo: "faces of mesh have inconsistent orientation" (only with `inertia="exact"`).
    /// The vertex numbers are 1-based, as MuJoCo prints them.
    InconsistentOrientation { vertex_a: usize, vertex_b: usize },
    /// MuJoCo: "mesh surface area is too small".
    SurfaceAreaTooSmall,
    /// MuJoCo: "mesh volume is negative (misoriented triangles)".
    NegativeVolume { volume: f64 },
    /// MuJoCo: "mesh volume is too small ... Try setting inertia to shell".
    VolumeTooSmall { volume: f64 },
    /// MuJoCo: "mesh has colocated vertices, cannot compute convex hull".
    ColocatedVertices,
    /// MuJoCo: "mesh has collinear vertices, cannot compute convex hull".
    CollinearVertices,
    /// MuJoCo: "mesh has coplanar vertices, cannot compute convex hull".
    CoplanarVertices,
    /// The hull construction failed on degenerate input (MuJoCo: "qhull error").
    HullFailed { reason: &'static str },
    /// MuJoCo: "eigenvalue of mesh inertia must be positive".
    EigenvalueNotPositive,
    /// MuJoCo: "eigenvalues of mesh inertia violate A + B >= C".
    TriangleInequality,
    /// Geom mass, inertia or density negative, or body mass/inertia not above `mjMINVAL`.
    BadMass { message: &'static str },
    /// An ASCII STL where a model names a mesh: MuJoCo 4.2 reads `.stl` files as binary only.
    AsciiStlRefused,
    /// A `.msh` file whose layout is not MuJoCo's.
    MshLayout { why: String },
}

/// Where in the input an error is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)] // the fields are named by what they hold
pub enum Location {
    /// 1-based line of a text file.
    Line(usize),
    /// Zero-based triangle of a binary STL and byte offset of the offending value.
    Triangle { triangle: u64, byte_offset: u64 },
    /// Zero-based element of an inline array.
    Element(usize),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Triangle {
                triangle,
                byte_offset,
            } => {
                write!(f, "triangle {triangle} (byte offset {byte_offset})")
            }
            Location::Element(i) => write!(f, "element {i}"),
        }
    }
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use MeshError::*;
        match self {
            Io { .. }
            | UnsupportedExtension { .. }
            | NotText { .. }
            | StlEmpty
            | StlTooShort { .. }
            | StlTriangleCount { .. }
            | StlTruncated { .. }
            | StlTrailingBytes { .. }
            | StlVertexOutOfBounds { .. }
            | MshLayout { .. }
            | AsciiStlRefused => self.fmt_file(f),
            NonFiniteVertex { .. }
            | BadNumber { .. }
            | MissingCoordinate { .. }
            | ZeroIndex { .. }
            | IndexOutOfRange { .. }
            | FaceTooFewVertices { .. }
            | PolygonNotTriangulated { .. }
            | AsciiStlSyntax { .. }
            | InlineNotMultipleOf3 { .. }
            | NoFaces { .. } => self.fmt_content(f),
            TooFewVertices { .. }
            | InconsistentOrientation { .. }
            | SurfaceAreaTooSmall
            | NegativeVolume { .. }
            | VolumeTooSmall { .. }
            | ColocatedVertices
            | CollinearVertices
            | CoplanarVertices
            | HullFailed { .. }
            | EigenvalueNotPositive
            | TriangleInequality
            | BadMass { .. } => self.fmt_processing(f),
        }
    }
}

impl MeshError {
    /// The message of an error about the file as a whole: reading it, its kind, size, layout.
    fn fmt_file(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use MeshError::*;
        match self {
            Io { path, message } => write!(f, "could not read '{}': {message}", path.display()),
            UnsupportedExtension { path } => {
                write!(f, "no decoder found for mesh file '{}'", path.display())
            }
            NotText {
                format,
                byte_offset,
            } => {
                write!(
                    f,
                    "{format} file is not UTF-8 text (byte offset {byte_offset})"
                )
            }
            StlEmpty => write!(f, "STL file is empty"),
            StlTooShort { len } => {
                write!(
                    f,
                    "invalid header in STL file ({len} bytes, a binary STL needs 84)"
                )
            }
            StlTriangleCount { count } => write!(
                f,
                "number of faces should be between 1 and 200000 in STL file (found {count}); \
                 perhaps this is an ASCII file?"
            ),
            StlTruncated {
                declared,
                complete_triangles,
                first_incomplete_triangle,
                byte_offset,
                len,
                expected_len,
            } => write!(
                f,
                "binary STL truncated: {declared} triangles declared ({expected_len} bytes), file \
                 has {len} bytes; {complete_triangles} complete, triangle \
                 {first_incomplete_triangle} starting at byte offset {byte_offset} is incomplete"
            ),
            StlTrailingBytes {
                declared,
                len,
                expected_len,
            } => write!(
                f,
                "binary STL has {len} bytes but {declared} triangles need {expected_len}; \
                 perhaps this is an ASCII file?"
            ),
            StlVertexOutOfBounds {
                triangle,
                corner,
                byte_offset,
                value,
            } => write!(
                f,
                "vertex in STL file exceeds maximum bounds: {value} at triangle {triangle}, \
                 corner {corner} (byte offset {byte_offset})"
            ),
            MshLayout { why } => write!(f, "not a MuJoCo .msh mesh: {why}"),
            AsciiStlRefused => write!(
                f,
                "an ASCII STL: MuJoCo 4.2 reads .stl files as binary only and refuses it (\"perhaps this is an ASCII file?\"); convert it to binary STL"
            ),

            _ => unreachable!("`fmt` sends the file's errors only"),
        }
    }

    /// The message of an error in the file's content: a number, a vertex, a face, a line.
    fn fmt_content(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use MeshError::*;
        match self {
            NonFiniteVertex { format, location } => {
                write!(f, "{format}: vertex coordinate is not finite at {location}")
            }
            BadNumber {
                format,
                location,
                token,
            } => {
                write!(f, "{format}: bad number '{token}' at {location}")
            }
            MissingCoordinate { format, line } => {
                write!(f, "{format}: vertex needs 3 coordinates at line {line}")
            }
            ZeroIndex { line } => {
                write!(f, "OBJ: face index 0 at line {line} (indices start at 1)")
            }
            IndexOutOfRange {
                format,
                location,
                index,
                vertex_count,
            } => write!(
                f,
                "{format}: vertex index {index} does not exist ({vertex_count} vertices) at \
                 {location}"
            ),
            FaceTooFewVertices {
                format,
                line,
                count,
            } => {
                write!(f, "{format}: face with {count} vertices at line {line}")
            }
            PolygonNotTriangulated {
                line,
                corners,
                triangles,
            } => write!(
                f,
                "OBJ: the {corners}-corner polygon at line {line} is only partly triangulated \
                 ({triangles} triangles) by MuJoCo's ear clipping"
            ),
            AsciiStlSyntax {
                line,
                expected,
                found,
            } => {
                write!(
                    f,
                    "ASCII STL: expected '{expected}' at line {line}, found '{found}'"
                )
            }
            InlineNotMultipleOf3 { what, len } => {
                write!(f, "{what} data must be a multiple of 3 (has {len} numbers)")
            }
            NoFaces { format } => write!(f, "{format}: no faces"),
            _ => unreachable!("`fmt` sends the content's errors only"),
        }
    }

    /// The message of an error of MuJoCo's mesh processing, in MuJoCo's words.
    fn fmt_processing(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use MeshError::*;
        match self {
            TooFewVertices { count } => write!(f, "at least 4 vertices required (have {count})"),
            InconsistentOrientation { vertex_a, vertex_b } => write!(
                f,
                "faces of mesh have inconsistent orientation. Please check the faces containing \
                 the vertices {vertex_a} and {vertex_b}."
            ),
            SurfaceAreaTooSmall => write!(f, "mesh surface area is too small"),
            NegativeVolume { volume } => {
                write!(
                    f,
                    "mesh volume is negative (misoriented triangles) ({volume})"
                )
            }
            VolumeTooSmall { volume } => {
                write!(
                    f,
                    "mesh volume is too small ({volume}). Try setting inertia to shell"
                )
            }
            ColocatedVertices => write!(
                f,
                "mesh has colocated vertices, cannot compute convex hull. Consider using a small \
                 sphere instead"
            ),
            CollinearVertices => write!(
                f,
                "mesh has collinear vertices, cannot compute convex hull. Consider using a thin \
                 capsule instead"
            ),
            CoplanarVertices => write!(
                f,
                "mesh has coplanar vertices, cannot compute convex hull. Consider using a \
                 primitive geom type (plane or thin box) instead"
            ),
            HullFailed { reason } => write!(f, "convex hull failed: {reason}"),
            EigenvalueNotPositive => write!(f, "eigenvalue of mesh inertia must be positive"),
            TriangleInequality => write!(f, "eigenvalues of mesh inertia violate A + B >= C"),
            BadMass { message } => f.write_str(message),
            _ => unreachable!("`fmt` sends the processing's errors only"),
        }
    }
}

impl std::error::Error for MeshError {}

impl MeshError {
    /// The distinctive part of the message MuJoCo 4.2.0 gives for the same condition, where
    /// MuJoCo refuses the input too (`None` where MuJoCo silently accepts it or has no
    /// counterpart). Used to check refusals against MuJoCo.
    pub fn mujoco_equivalent(&self) -> Option<String> {
        use MeshError::*;
        Some(match self {
            UnsupportedExtension { .. } => "no decoder found for mesh file".into(),
            StlEmpty => "is empty".into(),
            AsciiStlRefused => "perhaps this is an ASCII file?".into(),
            MshLayout { .. } => return None,
            StlTooShort { .. } => "invalid header in STL file".into(),
            StlTriangleCount { .. } => "number of faces should be between 1 and 200000".into(),
            StlTruncated { .. } | StlTrailingBytes { .. } => {
                "has wrong size; perhaps this is an ASCII file?".into()
            }
            StlVertexOutOfBounds { .. } => "exceeds maximum bounds".into(),
            NonFiniteVertex {
                format: Format::Obj | Format::Inline,
                ..
            } => "has non-finite coordinates".into(),
            ZeroIndex { .. } => "Failed to parse `f' line".into(),
            IndexOutOfRange {
                format: Format::Inline,
                ..
            } => "does not exist".into(),
            BadNumber {
                format: Format::Inline,
                ..
            } => "bad format in attribute".into(),
            InlineNotMultipleOf3 { what, .. } => format!("{what} data must be a multiple of 3"),
            TooFewVertices { .. } => "at least 4 vertices required".into(),
            InconsistentOrientation { vertex_a, vertex_b } => format!(
                "have inconsistent orientation. Please check the faces containing the vertices \
                 {vertex_a} and {vertex_b}."
            ),
            SurfaceAreaTooSmall => "mesh surface area is too small".into(),
            NegativeVolume { .. } => "mesh volume is negative (misoriented triangles)".into(),
            VolumeTooSmall { .. } => "mesh volume is too small".into(),
            ColocatedVertices => "has colocated vertices, cannot compute convex hull".into(),
            CollinearVertices => "has collinear vertices, cannot compute convex hull".into(),
            CoplanarVertices => "has coplanar vertices, cannot compute convex hull".into(),
            HullFailed { .. } => "qhull error".into(),
            EigenvalueNotPositive => "eigenvalue of mesh inertia must be positive".into(),
            TriangleInequality => "eigenvalues of mesh inertia violate A + B >= C".into(),
            BadMass { message } => (*message).into(),
            _ => return None,
        })
    }
}

// ------------------------------------------------------------------------------------------------
// Mesh data
// ------------------------------------------------------------------------------------------------

/// A triangle mesh as MuJoCo holds it after loading: `f32` vertices, zero-based triangles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions, in the file's units and frame.
    pub vertices: Vec<[f32; 3]>,
    /// Triangles as zero-based vertex indices, in file order (may be empty: MuJoCo then uses
    /// the convex hull's triangles).
    pub faces: Vec<[u32; 3]>,
}

impl Mesh {
    fn check_indices(&self, format: Format) -> Result<(), MeshError> {
        let n = self.vertices.len();
        for (i, f) in self.faces.iter().enumerate() {
            for &v in f {
                if v as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        format,
                        location: Location::Element(i),
                        index: i64::from(v),
                        vertex_count: n,
                    });
                }
            }
        }
        Ok(())
    }
}

// ------------------------------------------------------------------------------------------------
// Path resolution and loading by extension
// ------------------------------------------------------------------------------------------------

/// The mesh formats MuJoCo 4.2 decodes by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFileKind {
    /// `.stl` / `.STL`
    Stl,
    /// `.obj` / `.OBJ`
    Obj,
    /// `.msh` / `.MSH`: MuJoCo's own legacy binary mesh.
    Msh,
}

/// The kind MuJoCo 4.2 picks for a file name: the extension must be exactly lower case or
/// exactly upper case (`.Stl`, `.Obj` are refused with "no decoder found").
pub fn mesh_file_kind(path: &Path) -> Option<MeshFileKind> {
    let name = path.to_str()?;
    let dot = name.rfind('.')?;
    match &name[dot..] {
        ".stl" | ".STL" => Some(MeshFileKind::Stl),
        ".obj" | ".OBJ" => Some(MeshFileKind::Obj),
        ".msh" | ".MSH" => Some(MeshFileKind::Msh),
        _ => None,
    }
}

/// Resolve a `<mesh file=...>` as MuJoCo's compiler does: `meshdir` if given, else `assetdir`,
/// joined to the model file's directory, unless `file` (or the directory) is absolute;
/// `strippath` drops the directories of `file` first.
pub fn resolve_mesh_path(
    model_dir: &Path,
    meshdir: Option<&str>,
    assetdir: Option<&str>,
    file: &str,
    strippath: bool,
) -> PathBuf {
    let file = if strippath {
        file.rsplit(['/', '\\']).next().unwrap_or(file)
    } else {
        file
    };
    let fpath = Path::new(file);
    if fpath.is_absolute() {
        return fpath.to_path_buf();
    }
    let dir = meshdir.or(assetdir).unwrap_or("");
    let joined = Path::new(dir).join(fpath);
    if joined.is_absolute() {
        joined
    } else {
        model_dir.join(joined)
    }
}

/// Read a mesh file, choosing the reader by extension as MuJoCo does.
pub fn load_mesh_file(path: &Path) -> Result<Mesh, MeshError> {
    let bytes = std::fs::read(path).map_err(|e| MeshError::Io {
        path: path.into(),
        message: e.to_string(),
    })?;
    mesh_from_bytes(path, &bytes)
}

/// A mesh from the bytes of the file `path`, by its extension, as MuJoCo 4.2 reads it: an
/// `.stl` as binary only (an ASCII STL is refused, as MuJoCo refuses it).
pub fn mesh_from_bytes(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    let kind = mesh_file_kind(path)
        .ok_or_else(|| MeshError::UnsupportedExtension { path: path.into() })?;
    match kind {
        MeshFileKind::Stl if !is_binary_stl(bytes) && looks_like_ascii_stl(bytes) => {
            Err(MeshError::AsciiStlRefused)
        }
        MeshFileKind::Stl => read_stl_binary(bytes),
        MeshFileKind::Msh => read_msh(bytes),
        MeshFileKind::Obj => {
            let text = std::str::from_utf8(bytes).map_err(|e| MeshError::NotText {
                format: Format::Obj,
                byte_offset: e.valid_up_to(),
            })?;
            read_obj(text)
        }
    }
}

// ------------------------------------------------------------------------------------------------
// STL
// ------------------------------------------------------------------------------------------------

/// True if `bytes` form a binary STL MuJoCo accepts: at least 84 bytes, triangle count in
/// `1..=200000`, and length exactly `84 + 50 * count`.
pub fn is_binary_stl(bytes: &[u8]) -> bool {
    binary_stl_count(bytes).is_some_and(|n| {
        (1..=STL_MAX_TRIANGLES).contains(&n) && bytes.len() as u64 == 84 + 50 * u64::from(n)
    })
}

fn binary_stl_count(bytes: &[u8]) -> Option<u32> {
    let b = bytes.get(80..84)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// ASCII candidate: starts with `solid` (after whitespace) and contains no NUL byte (binary
/// headers, counts and floats practically always do).
fn looks_like_ascii_stl(bytes: &[u8]) -> bool {
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    bytes[start..].starts_with(b"solid") && !bytes.contains(&0)
}

/// Read MuJoCo's legacy binary mesh (`.msh`): four little-endian `i32` counts (vertices,
/// normals, texture coordinates, faces), then the vertices (3 `f32` each), the normals (3),
/// the texture coordinates (2) and the faces (3 `i32` each, zero-based); the size exactly
/// that. Without faces MuJoCo takes the convex hull, as for inline vertices.
pub fn read_msh(bytes: &[u8]) -> Result<Mesh, MeshError> {
    let bad = |why: String| MeshError::MshLayout { why };
    let int = |k: usize| -> Result<i64, MeshError> {
        bytes
            .get(4 * k..4 * k + 4)
            .map(|b| i64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])))
            .ok_or_else(|| {
                bad(format!(
                    "{} bytes: shorter than its 16-byte header",
                    bytes.len()
                ))
            })
    };
    let (nv, nn, nt, nf) = (int(0)?, int(1)?, int(2)?, int(3)?);
    if nv < 4 || nn < 0 || nt < 0 || nf < 0 {
        return Err(bad(format!(
            "header counts {nv} vertices, {nn} normals, {nt} texture coordinates, {nf} faces: at least 4 vertices and no negative count"
        )));
    }
    let words = |n: i64, k: i64| n.checked_mul(k);
    let need = [words(nv, 3), words(nn, 3), words(nt, 2), words(nf, 3)]
        .into_iter()
        .try_fold(4i64, |acc, w| w.and_then(|w| acc.checked_add(w)))
        .and_then(|w| w.checked_mul(4))
        .ok_or_else(|| bad("counts too large".to_owned()))?;
    if need != bytes.len() as i64 {
        return Err(bad(format!(
            "{} bytes, where its counts need {need}",
            bytes.len()
        )));
    }
    let f32_at = |k: usize| {
        let b = &bytes[4 * k..4 * k + 4];
        f32::from_le_bytes([b[0], b[1], b[2], b[3]])
    };
    let nv = nv as usize;
    let vertices: Vec<[f32; 3]> = (0..nv)
        .map(|i| [f32_at(4 + 3 * i), f32_at(5 + 3 * i), f32_at(6 + 3 * i)])
        .collect();
    if let Some(i) = vertices
        .iter()
        .position(|v| v.iter().any(|x| !x.is_finite()))
    {
        return Err(bad(format!("vertex {i} is not finite")));
    }
    let start = 4 + 3 * nv + 3 * nn as usize + 2 * nt as usize;
    let mut faces = Vec::with_capacity(nf as usize);
    for f in 0..nf as usize {
        let mut tri = [0u32; 3];
        for (c, t) in tri.iter_mut().enumerate() {
            let v = int(start + 3 * f + c)?;
            if v < 0 || v >= nv as i64 {
                return Err(bad(format!("face {f} names vertex {v}, of {nv}")));
            }
            *t = v as u32;
        }
        faces.push(tri);
    }
    Ok(Mesh { vertices, faces })
}

/// Read an STL file. Binary when the bytes form a valid binary STL (MuJoCo's only rule; a
/// header beginning with `solid` does not matter); otherwise ASCII if the text starts with
/// `solid` and has no NUL byte (an extension: MuJoCo 4.2 refuses ASCII STL); otherwise the
/// binary error MuJoCo would report (truncated, wrong count, ...).
pub fn read_stl(bytes: &[u8]) -> Result<Mesh, MeshError> {
    if bytes.is_empty() {
        return Err(MeshError::StlEmpty);
    }
    if is_binary_stl(bytes) || !looks_like_ascii_stl(bytes) {
        return read_stl_binary(bytes);
    }
    let text = std::str::from_utf8(bytes).map_err(|e| MeshError::NotText {
        format: Format::AsciiStl,
        byte_offset: e.valid_up_to(),
    })?;
    read_stl_ascii(text)
}

/// Read a binary STL with MuJoCo's checks, de-duplicating vertices as MuJoCo does.
pub fn read_stl_binary(bytes: &[u8]) -> Result<Mesh, MeshError> {
    if bytes.is_empty() {
        return Err(MeshError::StlEmpty);
    }
    let declared = binary_stl_count(bytes).ok_or(MeshError::StlTooShort { len: bytes.len() })?;
    if !(1..=STL_MAX_TRIANGLES).contains(&declared) {
        return Err(MeshError::StlTriangleCount { count: declared });
    }
    let len = bytes.len() as u64;
    let expected_len = 84 + 50 * u64::from(declared);
    if len < expected_len {
        let complete = (len - 84) / 50;
        return Err(MeshError::StlTruncated {
            declared,
            complete_triangles: complete,
            first_incomplete_triangle: complete,
            byte_offset: 84 + 50 * complete,
            len,
            expected_len,
        });
    }
    if len > expected_len {
        return Err(MeshError::StlTrailingBytes {
            declared,
            len,
            expected_len,
        });
    }
    let mut corners: Vec<[f32; 3]> = Vec::with_capacity(3 * declared as usize);
    let bound = f64::powi(2.0, 30);
    for t in 0..declared as usize {
        for j in 0..3 {
            let off = 84 + 50 * t + 12 * (j + 1);
            let mut v = [0f32; 3];
            for (k, vk) in v.iter_mut().enumerate() {
                let o = off + 4 * k;
                let b = &bytes[o..o + 4];
                *vk = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                let loc = Location::Triangle {
                    triangle: t as u64,
                    byte_offset: o as u64,
                };
                if vk.is_nan() {
                    return Err(MeshError::NonFiniteVertex {
                        format: Format::BinaryStl,
                        location: loc,
                    });
                }
                if f64::from(vk.abs()) > bound {
                    return Err(MeshError::StlVertexOutOfBounds {
                        triangle: t as u64,
                        corner: j,
                        byte_offset: o as u64,
                        value: *vk,
                    });
                }
            }
            corners.push(v);
        }
    }
    Ok(dedup_triangle_soup(&corners))
}

/// Turn a triangle soup (3 corners per triangle) into an indexed mesh, merging corners with
/// equal coordinates (`==` on `f32`, so `-0.0` and `0.0` merge and the first one is kept),
/// numbering vertices in order of first appearance, as MuJoCo's STL path does.
fn dedup_triangle_soup(corners: &[[f32; 3]]) -> Mesh {
    // canonical key: +0.0 for both zeros (NaN never reaches here)
    fn key(v: &[f32; 3]) -> [u32; 3] {
        let k = |x: f32| if x == 0.0 { 0u32 } else { x.to_bits() };
        [k(v[0]), k(v[1]), k(v[2])]
    }
    let mut map: HashMap<[u32; 3], u32> = HashMap::new();
    let mut vertices = Vec::new();
    let mut idx = Vec::with_capacity(corners.len());
    for c in corners {
        let id = *map.entry(key(c)).or_insert_with(|| {
            vertices.push(*c);
            (vertices.len() - 1) as u32
        });
        idx.push(id);
    }
    let faces = idx.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
    Mesh { vertices, faces }
}

/// Parse a decimal number to the nearest `f32` (correct rounding straight from decimal, as
/// MuJoCo 4.2's OBJ loader and XML parser do), rejecting non-finite values.
fn parse_f32(tok: &str, format: Format, location: Location) -> Result<f32, MeshError> {
    let v: f32 = tok.parse().map_err(|_| MeshError::BadNumber {
        format,
        location,
        token: tok.to_string(),
    })?;
    if !v.is_finite() {
        return Err(MeshError::NonFiniteVertex { format, location });
    }
    Ok(v)
}

/// Read an ASCII STL (`solid` / `facet normal` / `outer loop` / 3 x `vertex` / `endloop` /
/// `endfacet` / `endsolid`). Several `solid` blocks are read in sequence. Vertices are
/// de-duplicated like binary STL.
pub fn read_stl_ascii(text: &str) -> Result<Mesh, MeshError> {
    let mut reader = AsciiStl {
        st: StlState::Solid,
        saw_solid: false,
        corners: Vec::new(),
    };
    for (ln, raw) in text.lines().enumerate() {
        let mut tok = raw.split_ascii_whitespace();
        let Some(first) = tok.next() else { continue };
        reader.line(ln + 1, raw, first, tok)?;
    }
    reader.finish(text.lines().count())
}

/// Where the ASCII STL reader is in the `solid` / `facet` structure (over non-empty lines).
#[derive(PartialEq)]
enum StlState {
    Solid,
    Facet,
    Outer,
    Vertex(usize),
    EndLoop,
    EndFacet,
}

/// The ASCII STL reader's state: where it is, whether a `solid` was seen, the corners read.
struct AsciiStl {
    st: StlState,
    saw_solid: bool,
    corners: Vec<[f32; 3]>,
}

impl AsciiStl {
    /// Reads the non-empty line `line` (`raw`, its first token `first`, the others `tok`).
    fn line(
        &mut self,
        line: usize,
        raw: &str,
        first: &str,
        mut tok: std::str::SplitAsciiWhitespace<'_>,
    ) -> Result<(), MeshError> {
        let found = || raw.trim().to_string();
        match self.st {
            StlState::Solid => {
                if first == "solid" {
                    self.saw_solid = true;
                    self.st = StlState::Facet;
                } else {
                    return Err(MeshError::AsciiStlSyntax {
                        line,
                        expected: "solid",
                        found: found(),
                    });
                }
            }
            StlState::Facet => match first {
                "facet" => {
                    facet_normal(line, raw, tok)?;
                    self.st = StlState::Outer;
                }
                "endsolid" => self.st = StlState::Solid,
                _ => {
                    return Err(MeshError::AsciiStlSyntax {
                        line,
                        expected: "facet normal or endsolid",
                        found: found(),
                    })
                }
            },
            StlState::Outer => {
                if first == "outer" && tok.next() == Some("loop") {
                    self.st = StlState::Vertex(0);
                } else {
                    return Err(MeshError::AsciiStlSyntax {
                        line,
                        expected: "outer loop",
                        found: found(),
                    });
                }
            }
            StlState::Vertex(k) => {
                if first != "vertex" {
                    return Err(MeshError::AsciiStlSyntax {
                        line,
                        expected: "vertex",
                        found: found(),
                    });
                }
                self.corners.push(stl_vertex(line, tok)?);
                self.st = if k == 2 {
                    StlState::EndLoop
                } else {
                    StlState::Vertex(k + 1)
                };
            }
            StlState::EndLoop => {
                if first == "endloop" {
                    self.st = StlState::EndFacet;
                } else {
                    return Err(MeshError::AsciiStlSyntax {
                        line,
                        expected: "endloop",
                        found: found(),
                    });
                }
            }
            StlState::EndFacet => {
                if first == "endfacet" {
                    self.st = StlState::Facet;
                } else {
                    return Err(MeshError::AsciiStlSyntax {
                        line,
                        expected: "endfacet",
                        found: found(),
                    });
                }
            }
        }
        Ok(())
    }

    /// The mesh once the `last` lines are read: the file must end between facets.
    fn finish(self, last: usize) -> Result<Mesh, MeshError> {
        match self.st {
            StlState::Solid | StlState::Facet if self.saw_solid => {}
            StlState::Solid => {
                return Err(MeshError::AsciiStlSyntax {
                    line: last.max(1),
                    expected: "solid",
                    found: String::new(),
                })
            }
            _ => {
                return Err(MeshError::AsciiStlSyntax {
                    line: last,
                    expected: "end of facet",
                    found: "end of file".into(),
                })
            }
        }
        if self.corners.is_empty() {
            return Err(MeshError::NoFaces {
                format: Format::AsciiStl,
            });
        }
        Ok(dedup_triangle_soup(&self.corners))
    }
}

/// The rest of a `facet` line, `normal nx ny nz`: ignored (MuJoCo computes its own), checked.
fn facet_normal(
    line: usize,
    raw: &str,
    mut tok: std::str::SplitAsciiWhitespace<'_>,
) -> Result<(), MeshError> {
    let found = || raw.trim().to_string();
    if tok.next() != Some("normal") {
        return Err(MeshError::AsciiStlSyntax {
            line,
            expected: "facet normal nx ny nz",
            found: found(),
        });
    }
    for _ in 0..3 {
        let t = tok.next().ok_or(MeshError::AsciiStlSyntax {
            line,
            expected: "facet normal nx ny nz",
            found: found(),
        })?;
        t.parse::<f32>().map_err(|_| MeshError::BadNumber {
            format: Format::AsciiStl,
            location: Location::Line(line),
            token: t.to_string(),
        })?;
    }
    Ok(())
}

/// The three coordinates of a `vertex` line (its tokens after `vertex`).
fn stl_vertex(
    line: usize,
    mut tok: std::str::SplitAsciiWhitespace<'_>,
) -> Result<[f32; 3], MeshError> {
    let mut v = [0f32; 3];
    for c in v.iter_mut() {
        let t = tok.next().ok_or(MeshError::MissingCoordinate {
            format: Format::AsciiStl,
            line,
        })?;
        *c = parse_f32(t, Format::AsciiStl, Location::Line(line))?;
    }
    Ok(v)
}

/// Write a binary STL (80-byte header, count, 50-byte records with zero normals).
pub fn write_stl_binary(mesh: &Mesh, header: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * mesh.faces.len());
    let mut h = [0u8; 80];
    for (d, s) in h.iter_mut().zip(header) {
        *d = *s;
    }
    out.extend_from_slice(&h);
    out.extend_from_slice(&(mesh.faces.len() as u32).to_le_bytes());
    for f in &mesh.faces {
        out.extend_from_slice(&[0u8; 12]);
        for &i in f {
            for c in mesh.vertices[i as usize] {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

// ------------------------------------------------------------------------------------------------
// OBJ
// ------------------------------------------------------------------------------------------------

/// Options for [`read_obj_with`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObjOptions {
    /// Keep only the faces of the first `o`/`g` group that has faces (MuJoCo 4.2 behaviour:
    /// it reads only tinyobjloader's first shape). `false` keeps all faces.
    pub first_group_only: bool,
    /// Refuse a polygon that tinyobjloader's ear clipping gives up on (MuJoCo silently drops
    /// the part it could not clip, which leaves a hole, e.g. in a U-shaped octagon) with
    /// [`MeshError::PolygonNotTriangulated`]. Default `false` (MuJoCo behaviour).
    pub strict_polygons: bool,
}

impl Default for ObjOptions {
    fn default() -> Self {
        ObjOptions {
            first_group_only: true,
            strict_polygons: false,
        }
    }
}

/// Read a Wavefront OBJ with MuJoCo 4.2's semantics (see [`ObjOptions::default`]).
pub fn read_obj(text: &str) -> Result<Mesh, MeshError> {
    read_obj_with(text, &ObjOptions::default())
}

struct ObjFace {
    line: usize,
    group: usize,
    corners: Vec<(i64, usize)>, // (zero-based vertex index, position of the corner in line)
}

/// Read a Wavefront OBJ.
///
/// * `v x y z [...]`: the first three numbers are the position; more numbers (`w`, colours)
///   are ignored.
/// * `f a b c ...`: corners `i`, `i/t`, `i//n`, `i/t/n`; negative `i` counts back from the
///   last vertex read so far; positive indices may refer to vertices defined later.
/// * Faces with four corners are split along the shorter diagonal (in `f32`), with more
///   corners ear-clipped, as tinyobjloader does for MuJoCo.
/// * `o`/`g` start a new group; `vt`, `vn`, `vp`, `s`, `usemtl`, `mtllib`, `l`, `p`, and any
///   other keyword are ignored; `#` starts a comment.
pub fn read_obj_with(text: &str, opts: &ObjOptions) -> Result<Mesh, MeshError> {
    // tinyobjloader's line splitting: \n, \r\n and lone \r all end a line
    let normalized;
    let text = if text.contains('\r') {
        normalized = text.replace("\r\n", "\n").replace('\r', "\n");
        normalized.as_str()
    } else {
        text
    };
    let (vertices, faces) = obj_lines(text)?;
    obj_range_check(&faces, vertices.len())?;
    let tris = obj_triangles(&vertices, &faces, opts)?;
    Ok(Mesh {
        vertices,
        faces: tris,
    })
}

/// The vertices and the faces (with their groups) of an OBJ's lines.
fn obj_lines(text: &str) -> Result<(Vec<[f32; 3]>, Vec<ObjFace>), MeshError> {
    let mut vertices: Vec<[f32; 3]> = Vec::new();
    let mut faces: Vec<ObjFace> = Vec::new();
    let mut group = 0usize;
    let mut group_has_faces = false;
    for (ln, raw) in text.split('\n').enumerate() {
        let line = ln + 1;
        let content = match raw.find('#') {
            Some(p) => &raw[..p],
            None => raw,
        };
        let mut tok = content.split([' ', '\t']).filter(|s| !s.is_empty());
        let Some(key) = tok.next() else { continue };
        match key {
            "v" => {
                let mut v = [0f32; 3];
                for c in v.iter_mut() {
                    let t = tok.next().ok_or(MeshError::MissingCoordinate {
                        format: Format::Obj,
                        line,
                    })?;
                    *c = parse_f32(t, Format::Obj, Location::Line(line))?;
                }
                vertices.push(v);
            }
            "f" => {
                let mut corners = Vec::new();
                for (k, t) in tok.enumerate() {
                    corners.push((obj_corner(t, line, vertices.len())?, k));
                }
                if corners.len() < 3 {
                    return Err(MeshError::FaceTooFewVertices {
                        format: Format::Obj,
                        line,
                        count: corners.len(),
                    });
                }
                faces.push(ObjFace {
                    line,
                    group,
                    corners,
                });
                group_has_faces = true;
            }
            "o" | "g" if group_has_faces => {
                group += 1;
                group_has_faces = false;
            }
            _ => {}
        }
    }
    Ok((vertices, faces))
}

/// The zero-based vertex of corner `t` (`i`, `i/t`, `i//n`, `i/t/n`) after `known` vertices.
fn obj_corner(t: &str, line: usize, known: usize) -> Result<i64, MeshError> {
    let vtxt = t.split('/').next().unwrap_or("");
    // the vt / vn parts must be integers or empty
    for part in t.split('/').skip(1) {
        if !part.is_empty() && part.parse::<i64>().is_err() {
            return Err(MeshError::BadNumber {
                format: Format::Obj,
                location: Location::Line(line),
                token: t.to_string(),
            });
        }
    }
    if t.split('/').count() > 3 {
        return Err(MeshError::BadNumber {
            format: Format::Obj,
            location: Location::Line(line),
            token: t.to_string(),
        });
    }
    let i: i64 = vtxt.parse().map_err(|_| MeshError::BadNumber {
        format: Format::Obj,
        location: Location::Line(line),
        token: t.to_string(),
    })?;
    match i.cmp(&0) {
        std::cmp::Ordering::Greater => Ok(i - 1),
        std::cmp::Ordering::Equal => Err(MeshError::ZeroIndex { line }),
        std::cmp::Ordering::Less => {
            let r = known as i64 + i;
            if r < 0 {
                return Err(MeshError::IndexOutOfRange {
                    format: Format::Obj,
                    location: Location::Line(line),
                    index: i,
                    vertex_count: known,
                });
            }
            Ok(r)
        }
    }
}

/// Every face corner names one of the `nv` vertices (checked last: forward references).
fn obj_range_check(faces: &[ObjFace], nv: usize) -> Result<(), MeshError> {
    for f in faces {
        for &(i, _) in &f.corners {
            if i as usize >= nv {
                return Err(MeshError::IndexOutOfRange {
                    format: Format::Obj,
                    location: Location::Line(f.line),
                    index: i + 1,
                    vertex_count: nv,
                });
            }
        }
    }
    Ok(())
}

/// The triangles of the faces `opts` keeps, as tinyobjloader triangulates them.
fn obj_triangles(
    vertices: &[[f32; 3]],
    faces: &[ObjFace],
    opts: &ObjOptions,
) -> Result<Vec<[u32; 3]>, MeshError> {
    let mut tris: Vec<[u32; 3]> = Vec::new();
    for f in faces
        .iter()
        .filter(|f| !opts.first_group_only || f.group == 0)
    {
        let idx: Vec<u32> = f.corners.iter().map(|&(i, _)| i as u32).collect();
        let before = tris.len();
        let complete = triangulate_polygon(vertices, &idx, &mut tris);
        if !complete && opts.strict_polygons {
            return Err(MeshError::PolygonNotTriangulated {
                line: f.line,
                corners: idx.len(),
                triangles: tris.len() - before,
            });
        }
    }
    Ok(tris)
}

/// tinyobjloader's triangulation: triangles as is, quads split along the shorter diagonal
/// (squared lengths in `f32`; ties take `[0,1,3],[1,2,3]`), larger polygons ear-clipped in
/// the projection plane chosen from the first non-degenerate corner. Returns `false` if the
/// ear clipping gave up and dropped part of the polygon (as tinyobjloader does).
fn triangulate_polygon(v: &[[f32; 3]], idx: &[u32], out: &mut Vec<[u32; 3]>) -> bool {
    let p = |i: u32| v[i as usize];
    match idx.len() {
        0..=2 => false,
        3 => {
            out.push([idx[0], idx[1], idx[2]]);
            true
        }
        4 => {
            let (v0, v1, v2, v3) = (p(idx[0]), p(idx[1]), p(idx[2]), p(idx[3]));
            let e02 = [v2[0] - v0[0], v2[1] - v0[1], v2[2] - v0[2]];
            let e13 = [v3[0] - v1[0], v3[1] - v1[1], v3[2] - v1[2]];
            let sqr02 = e02[0] * e02[0] + e02[1] * e02[1] + e02[2] * e02[2];
            let sqr13 = e13[0] * e13[0] + e13[1] * e13[1] + e13[2] * e13[2];
            if sqr02 < sqr13 {
                out.push([idx[0], idx[1], idx[2]]);
                out.push([idx[0], idx[2], idx[3]]);
            } else {
                out.push([idx[0], idx[1], idx[3]]);
                out.push([idx[1], idx[2], idx[3]]);
            }
            true
        }
        n => {
            // choose the two axes to work in
            let mut axes = [1usize, 2usize];
            for k in 0..n {
                let c0 = p(idx[k % n]);
                let c1 = p(idx[(k + 1) % n]);
                let c2 = p(idx[(k + 2) % n]);
                let e0 = [c1[0] - c0[0], c1[1] - c0[1], c1[2] - c0[2]];
                let e1 = [c2[0] - c1[0], c2[1] - c1[1], c2[2] - c1[2]];
                let cx = (e0[1] * e1[2] - e0[2] * e1[1]).abs();
                let cy = (e0[2] * e1[0] - e0[0] * e1[2]).abs();
                let cz = (e0[0] * e1[1] - e0[1] * e1[0]).abs();
                let eps = f32::EPSILON;
                if cx > eps || cy > eps || cz > eps {
                    if !(cx > cy && cx > cz) {
                        axes[0] = 0;
                        if cz > cx && cz > cy {
                            axes[1] = 1;
                        }
                    }
                    break;
                }
            }
            let mut rem: Vec<u32> = idx.to_vec();
            let mut guess = 0usize;
            let mut remaining_iterations = n;
            let mut prev_remaining = rem.len();
            while rem.len() > 3 && remaining_iterations > 0 {
                let np = rem.len();
                if guess >= np {
                    guess -= np;
                }
                if prev_remaining != np {
                    prev_remaining = np;
                    remaining_iterations = np;
                } else {
                    remaining_iterations -= 1;
                }
                let mut ind = [0u32; 3];
                let mut vx = [0f32; 3];
                let mut vy = [0f32; 3];
                for k in 0..3 {
                    ind[k] = rem[(guess + k) % np];
                    vx[k] = p(ind[k])[axes[0]];
                    vy[k] = p(ind[k])[axes[1]];
                }
                let e0x = vx[1] - vx[0];
                let e0y = vy[1] - vy[0];
                let e1x = vx[2] - vx[1];
                let e1y = vy[2] - vy[1];
                let cross = e0x * e1y - e0y * e1x;
                let area = (vx[0] * vy[1] - vy[0] * vx[1]) * 0.5;
                if cross * area < 0.0 {
                    guess += 1;
                    continue;
                }
                let mut overlap = false;
                for other in 3..np {
                    let o = rem[(guess + other) % np];
                    let tx = p(o)[axes[0]];
                    let ty = p(o)[axes[1]];
                    if point_in_triangle(&vx, &vy, tx, ty) {
                        overlap = true;
                        break;
                    }
                }
                if overlap {
                    guess += 1;
                    continue;
                }
                out.push(ind);
                rem.remove((guess + 1) % np);
            }
            if rem.len() == 3 {
                out.push([rem[0], rem[1], rem[2]]);
                true
            } else {
                false
            }
        }
    }
}

/// pnpoly for a triangle (tinyobjloader's `pnpoly`).
fn point_in_triangle(vx: &[f32; 3], vy: &[f32; 3], tx: f32, ty: f32) -> bool {
    let mut inside = false;
    let mut j = 2;
    for i in 0..3 {
        if ((vy[i] > ty) != (vy[j] > ty))
            && (tx < (vx[j] - vx[i]) * (ty - vy[i]) / (vy[j] - vy[i]) + vx[i])
        {
            inside = !inside;
        }
        j = i;
    }
    inside
}

// ------------------------------------------------------------------------------------------------
// Inline vertex / face attributes
// ------------------------------------------------------------------------------------------------

/// Parse `<mesh vertex="..." face="...">` (whitespace-separated numbers). Vertex numbers are
/// rounded to `f32`, faces are zero-based. Without `face`, MuJoCo uses the convex hull.
pub fn parse_inline(vertex: &str, face: Option<&str>) -> Result<Mesh, MeshError> {
    let mut nums = Vec::new();
    for (i, t) in vertex.split_ascii_whitespace().enumerate() {
        nums.push(parse_f32(t, Format::Inline, Location::Element(i))?);
    }
    if nums.len() % 3 != 0 {
        return Err(MeshError::InlineNotMultipleOf3 {
            what: "vertex",
            len: nums.len(),
        });
    }
    let vertices: Vec<[f32; 3]> = nums.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let mut faces = Vec::new();
    if let Some(face) = face {
        let mut idx = Vec::new();
        for (i, t) in face.split_ascii_whitespace().enumerate() {
            let v: i64 = t.parse().map_err(|_| MeshError::BadNumber {
                format: Format::Inline,
                location: Location::Element(i),
                token: t.to_string(),
            })?;
            if v < 0 || v as usize >= vertices.len() {
                return Err(MeshError::IndexOutOfRange {
                    format: Format::Inline,
                    location: Location::Element(i),
                    index: v,
                    vertex_count: vertices.len(),
                });
            }
            idx.push(v as u32);
        }
        if idx.len() % 3 != 0 {
            return Err(MeshError::InlineNotMultipleOf3 {
                what: "face",
                len: idx.len(),
            });
        }
        faces = idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    }
    Ok(Mesh { vertices, faces })
}

// ------------------------------------------------------------------------------------------------
// MuJoCo's small vector helpers (same operation order as user_util.cc)
// ------------------------------------------------------------------------------------------------

type V3 = [f64; 3];
type Q4 = [f64; 4];
type M9 = [f64; 9];

fn dot3(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross3(b: &V3, c: &V3) -> V3 {
    [
        b[1] * c[2] - b[2] * c[1],
        b[2] * c[0] - b[0] * c[2],
        b[0] * c[1] - b[1] * c[0],
    ]
}

fn dist3(a: &V3, b: &V3) -> f64 {
    ((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]))
        .sqrt()
}

/// `mjuu_normvec`: normalize unless the norm is within `mjEPS` of 1; return the old norm.
fn normvec(v: &mut [f64]) -> f64 {
    let mut nrm = 0.0;
    for x in v.iter() {
        nrm += x * x;
    }
    if nrm < MJEPS {
        return 0.0;
    }
    nrm = nrm.sqrt();
    if (nrm - 1.0).abs() > MJEPS {
        for x in v.iter_mut() {
            *x /= nrm;
        }
    }
    nrm
}

/// `mjuu_quat2mat` (row-major).
fn quat2mat(q: &Q4) -> M9 {
    if q[0] == 1.0 && q[1] == 0.0 && q[2] == 0.0 && q[3] == 0.0 {
        return [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    }
    let q00 = q[0] * q[0];
    let q01 = q[0] * q[1];
    let q02 = q[0] * q[2];
    let q03 = q[0] * q[3];
    let q11 = q[1] * q[1];
    let q12 = q[1] * q[2];
    let q13 = q[1] * q[3];
    let q22 = q[2] * q[2];
    let q23 = q[2] * q[3];
    let q33 = q[3] * q[3];
    let mut r = [0.0; 9];
    r[0] = q00 + q11 - q22 - q33;
    r[4] = q00 - q11 + q22 - q33;
    r[8] = q00 - q11 - q22 + q33;
    r[1] = 2.0 * (q12 - q03);
    r[2] = 2.0 * (q13 + q02);
    r[3] = 2.0 * (q12 + q03);
    r[5] = 2.0 * (q23 - q01);
    r[6] = 2.0 * (q13 - q02);
    r[7] = 2.0 * (q23 + q01);
    r
}

/// `mjuu_mulquat` (normalizes the product).
fn mulquat(a: &Q4, b: &Q4) -> Q4 {
    let mut t = [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ];
    normvec(&mut t);
    t
}

/// `mjuu_mulvecmat`: `mat * vec`.
fn mulvecmat(v: &V3, m: &M9) -> V3 {
    [
        m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
        m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
        m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
    ]
}

/// `mjuu_mulvecmatT`: `mat^T * vec`.
fn mulvecmat_t(v: &V3, m: &M9) -> V3 {
    [
        m[0] * v[0] + m[3] * v[1] + m[6] * v[2],
        m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
        m[2] * v[0] + m[5] * v[1] + m[8] * v[2],
    ]
}

fn mulmat(a: &M9, b: &M9) -> M9 {
    [
        a[0] * b[0] + a[1] * b[3] + a[2] * b[6],
        a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
        a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
        a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
        a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
        a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
        a[6] * b[0] + a[7] * b[3] + a[8] * b[6],
        a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
        a[6] * b[2] + a[7] * b[5] + a[8] * b[8],
    ]
}

fn transpose(m: &M9) -> M9 {
    [m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]]
}

/// The literal MuJoCo uses for cos(pi/4) in `mjuu_eig3` (4 ulp above `FRAC_1_SQRT_2`; kept
/// for bit-identical quaternions).
#[allow(clippy::approx_constant)]
const MJ_COS_PI_4: f64 = 0.707106781186548;

/// `mjuu_eig3`: quaternion Jacobi eigen-decomposition of a symmetric 3x3 matrix, with the
/// off-diagonal stop `max|mat| * max(reltol, 4e-15)`; eigenvalues sorted decreasing.
/// Returns `(eigenvalues, quaternion whose rotation matrix has the eigenvectors as columns)`.
fn eig3(mat: &M9, reltol: f64) -> (V3, Q4) {
    const EIG_TOL: f64 = 4e-15;
    const EIG_EPS: f64 = 1e-12;
    let mut scale: f64 = 0.0;
    for x in mat {
        scale = scale.max(x.abs());
    }
    let tol = scale * reltol.max(EIG_TOL);
    let mut quat: Q4 = [1.0, 0.0, 0.0, 0.0];
    let mut eigval: V3 = [0.0; 3];
    for _ in 0..500 {
        let eigvec = quat2mat(&quat);
        let tmp2 = transpose(&eigvec);
        let tmp = mulmat(&tmp2, mat);
        let d = mulmat(&tmp, &eigvec);
        eigval = [d[0], d[4], d[8]];
        let (rk, ck, rotk) = if d[1].abs() > d[2].abs() && d[1].abs() > d[5].abs() {
            (0, 1, 2)
        } else if d[2].abs() > d[5].abs() {
            (0, 2, 1)
        } else {
            (1, 2, 0)
        };
        if d[3 * rk + ck].abs() <= tol {
            break;
        }
        let tau = (d[4 * ck] - d[4 * rk]) / (2.0 * d[3 * rk + ck]);
        let t = if tau >= 0.0 {
            1.0 / (tau + (1.0 + tau * tau).sqrt())
        } else {
            -1.0 / (-tau + (1.0 + tau * tau).sqrt())
        };
        let h = t / (1.0 + (1.0 + t * t).sqrt());
        let mut q: Q4 = [1.0 / (1.0 + h * h).sqrt(), 0.0, 0.0, 0.0];
        q[rotk + 1] = (if rotk == 1 { h } else { -h }) * q[0];
        quat = mulquat(&quat, &q);
        normvec(&mut quat);
    }
    let eps = scale * reltol.max(EIG_EPS);
    for j in 0..3 {
        let j1 = j % 2;
        if eigval[j1] + eps < eigval[j1 + 1] {
            eigval.swap(j1, j1 + 1);
            let mut q: Q4 = [MJ_COS_PI_4, 0.0, 0.0, 0.0];
            q[(j1 + 2) % 3 + 1] = q[0];
            quat = mulquat(&quat, &q);
            normvec(&mut quat);
        }
    }
    (eigval, quat)
}

/// MuJoCo's `triangle()`: area, normal (unit if the area is not tiny) and centroid.
fn triangle(v1: &V3, v2: &V3, v3: &V3, normalize: bool) -> (f64, V3, V3) {
    let center = [
        (v1[0] + v2[0] + v3[0]) / 3.0,
        (v1[1] + v2[1] + v3[1]) / 3.0,
        (v1[2] + v2[2] + v3[2]) / 3.0,
    ];
    let b = [v2[0] - v1[0], v2[1] - v1[1], v2[2] - v1[2]];
    let c = [v3[0] - v1[0], v3[1] - v1[1], v3[2] - v1[2]];
    let mut n = cross3(&b, &c);
    let len = dot3(&n, &n).sqrt();
    if len < MJMINVAL {
        return (0.0, n, center);
    }
    if normalize {
        n = [n[0] / len, n[1] / len, n[2] / len];
    }
    (0.5 * len, n, center)
}

// ------------------------------------------------------------------------------------------------
// Convex hull (quickhull, f64)
// ------------------------------------------------------------------------------------------------

/// MuJoCo's checks before qhull (`mjCMesh::MakeGraph`): colocated, collinear, coplanar.
fn hull_prechecks(p: &[V3]) -> Result<(), MeshError> {
    let n = p.len();
    let mut v1 = None;
    let mut len1 = 0.0;
    for (i, pi) in p.iter().enumerate().skip(1) {
        len1 = dist3(pi, &p[0]);
        if len1 > MJMINVAL {
            v1 = Some(i);
            break;
        }
    }
    let Some(v1) = v1 else {
        return Err(MeshError::ColocatedVertices);
    };
    let edge1 = [p[v1][0] - p[0][0], p[v1][1] - p[0][1], p[v1][2] - p[0][2]];
    let mut normal = [0.0; 3];
    let mut collinear = true;
    for (i, pi) in p.iter().enumerate().take(n).skip(1) {
        if i == v1 {
            continue;
        }
        let edge2 = [pi[0] - p[0][0], pi[1] - p[0][1], pi[2] - p[0][2]];
        let len2 = dot3(&edge2, &edge2).sqrt();
        if len2 < MJMINVAL {
            continue;
        }
        normal = cross3(&edge1, &edge2);
        let norm = dot3(&normal, &normal).sqrt();
        if norm > MJMINVAL * len1 * len2 {
            normal = [normal[0] / norm, normal[1] / norm, normal[2] / norm];
            collinear = false;
            break;
        }
    }
    if collinear {
        return Err(MeshError::CollinearVertices);
    }
    let d = dot3(&normal, &p[0]);
    if p.iter()
        .all(|pi| (dot3(&normal, pi) - d).abs() <= MJMINVAL * len1)
    {
        return Err(MeshError::CoplanarVertices);
    }
    Ok(())
}

struct HullFace {
    v: [usize; 3],
    n: V3,
    p0: V3,
    outside: Vec<usize>,
    alive: bool,
}

impl HullFace {
    fn new(pts: &[V3], v: [usize; 3]) -> HullFace {
        let (a, b, c) = (pts[v[0]], pts[v[1]], pts[v[2]]);
        let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let mut n = cross3(&e1, &e2);
        let len = dot3(&n, &n).sqrt();
        if len > 0.0 {
            n = [n[0] / len, n[1] / len, n[2] / len];
        } else {
            n = [0.0; 3];
        }
        let p0 = [
            (a[0] + b[0] + c[0]) / 3.0,
            (a[1] + b[1] + c[1]) / 3.0,
            (a[2] + b[2] + c[2]) / 3.0,
        ];
        HullFace {
            v,
            n,
            p0,
            outside: Vec::new(),
            alive: true,
        }
    }
    fn dist(&self, p: &V3) -> f64 {
        dot3(
            &self.n,
            &[p[0] - self.p0[0], p[1] - self.p0[1], p[2] - self.p0[2]],
        )
    }
}

/// Convex hull of a point set as outward-oriented triangles (indices into `points`).
///
/// Quickhull in `f64` with a distance tolerance of `2^-46` times the largest coordinate
/// magnitude: points within it of the current hull are treated as inside (their effect on
/// volume is then ~1e-14 relative). Runs MuJoCo's colocated / collinear / coplanar checks
/// first and returns the same errors.
pub fn convex_hull(points: &[[f64; 3]]) -> Result<Vec<[usize; 3]>, MeshError> {
    if points.len() < 4 {
        return Err(MeshError::TooFewVertices {
            count: points.len(),
        });
    }
    hull_prechecks(points)?;
    let pts = points;
    let mut maxabs: f64 = 0.0;
    for p in pts {
        for c in p {
            maxabs = maxabs.max(c.abs());
        }
    }
    let tol = maxabs * f64::powi(2.0, -46);
    let (corners, simplex) = initial_simplex(pts, tol)?;
    let mut hull = Quickhull {
        pts,
        tol,
        faces: simplex.iter().map(|v| HullFace::new(pts, *v)).collect(),
        edges: HashMap::new(),
    };
    for (fi, f) in hull.faces.iter().enumerate() {
        for k in 0..3 {
            hull.edges.insert((f.v[k], f.v[(k + 1) % 3]), fi);
        }
    }
    let all: Vec<usize> = (0..pts.len()).filter(|i| !corners.contains(i)).collect();
    hull.assign(&[0, 1, 2, 3], &all);

    let mut stack: Vec<usize> = (0..4).collect();
    let mut guard = 0usize;
    while let Some(fi) = stack.pop() {
        if !hull.faces[fi].alive || hull.faces[fi].outside.is_empty() {
            continue;
        }
        guard += 1;
        if guard > 16 * pts.len() + 64 {
            return Err(MeshError::HullFailed {
                reason: "no progress",
            });
        }
        stack.extend(hull.grow(fi)?);
    }
    Ok(hull.faces.iter().filter(|f| f.alive).map(|f| f.v).collect())
}

/// The initial simplex from the axis extremes: its corners and its four faces, outward.
fn initial_simplex(pts: &[V3], tol: f64) -> Result<([usize; 4], [[usize; 3]; 4]), MeshError> {
    let mut ext = [0usize; 6];
    for (i, p) in pts.iter().enumerate() {
        for k in 0..3 {
            if p[k] < pts[ext[2 * k]][k] {
                ext[2 * k] = i;
            }
            if p[k] > pts[ext[2 * k + 1]][k] {
                ext[2 * k + 1] = i;
            }
        }
    }
    let (mut i0, mut i1, mut best) = (0, 0, -1.0);
    for &a in &ext {
        for &b in &ext {
            let d = dist3(&pts[a], &pts[b]);
            if d > best {
                best = d;
                i0 = a;
                i1 = b;
            }
        }
    }
    if best <= tol {
        return Err(MeshError::HullFailed {
            reason: "all points coincide",
        });
    }
    let dir = [
        pts[i1][0] - pts[i0][0],
        pts[i1][1] - pts[i0][1],
        pts[i1][2] - pts[i0][2],
    ];
    let (mut i2, mut best2) = (0, -1.0);
    for (i, p) in pts.iter().enumerate() {
        let w = [p[0] - pts[i0][0], p[1] - pts[i0][1], p[2] - pts[i0][2]];
        let c = cross3(&dir, &w);
        let d = dot3(&c, &c).sqrt() / best;
        if d > best2 {
            best2 = d;
            i2 = i;
        }
    }
    if best2 <= tol {
        return Err(MeshError::HullFailed {
            reason: "points are collinear",
        });
    }
    let base = HullFace::new(pts, [i0, i1, i2]);
    let (mut i3, mut best3) = (0, 0.0f64);
    for (i, p) in pts.iter().enumerate() {
        let d = base.dist(p);
        if d.abs() > best3.abs() {
            best3 = d;
            i3 = i;
        }
    }
    if best3.abs() <= tol {
        return Err(MeshError::HullFailed {
            reason: "points are coplanar",
        });
    }
    let simplex: [[usize; 3]; 4] = if best3 > 0.0 {
        [[i0, i2, i1], [i0, i1, i3], [i1, i2, i3], [i2, i0, i3]]
    } else {
        [[i0, i1, i2], [i0, i3, i1], [i1, i3, i2], [i2, i3, i0]]
    };
    Ok(([i0, i1, i2, i3], simplex))
}

/// The hull being built: its faces (dead ones kept, by index), each directed edge's face.
struct Quickhull<'a> {
    pts: &'a [V3],
    tol: f64,
    faces: Vec<HullFace>,
    edges: HashMap<(usize, usize), usize>,
}

impl Quickhull<'_> {
    /// Gives each point of `ids` to the face of `cand` it is farthest outside of, if any.
    fn assign(&mut self, cand: &[usize], ids: &[usize]) {
        for &p in ids {
            let mut bestf = None;
            let mut bestd = self.tol;
            for &fi in cand {
                let d = self.faces[fi].dist(&self.pts[p]);
                if d > bestd {
                    bestd = d;
                    bestf = Some(fi);
                }
            }
            if let Some(fi) = bestf {
                self.faces[fi].outside.push(p);
            }
        }
    }

    /// Adds face `fi`'s farthest outside point, a cone to the horizon; returns the new faces.
    fn grow(&mut self, fi: usize) -> Result<Vec<usize>, MeshError> {
        let eye = self.eye(fi);
        let (visible, is_vis) = self.visible(fi, eye)?;
        let horizon = self.horizon(&visible, &is_vis)?;
        let mut orphans = Vec::new();
        for &f in &visible {
            self.faces[f].alive = false;
            let v = self.faces[f].v;
            for e in 0..3 {
                self.edges.remove(&(v[e], v[(e + 1) % 3]));
            }
            orphans.append(&mut self.faces[f].outside);
        }
        let mut newf = Vec::with_capacity(horizon.len());
        for (a, b) in horizon {
            let id = self.faces.len();
            self.faces.push(HullFace::new(self.pts, [a, b, eye]));
            for key in [(a, b), (b, eye), (eye, a)] {
                if self.edges.insert(key, id).is_some() {
                    return Err(MeshError::HullFailed {
                        reason: "non-manifold horizon",
                    });
                }
            }
            newf.push(id);
        }
        orphans.retain(|&p| p != eye);
        self.assign(&newf, &orphans);
        Ok(newf)
    }

    /// The point farthest outside face `fi` (the first of equals).
    fn eye(&self, fi: usize) -> usize {
        let f = &self.faces[fi];
        let mut e = f.outside[0];
        let mut d = f.dist(&self.pts[e]);
        for &p in &f.outside[1..] {
            let dp = f.dist(&self.pts[p]);
            if dp > d {
                d = dp;
                e = p;
            }
        }
        e
    }

    /// The faces `eye` sees (flood fill from `fi`), and whether each face looked at is seen.
    fn visible(
        &self,
        fi: usize,
        eye: usize,
    ) -> Result<(Vec<usize>, HashMap<usize, bool>), MeshError> {
        let mut visible = vec![fi];
        let mut is_vis: HashMap<usize, bool> = HashMap::new();
        is_vis.insert(fi, true);
        let mut k = 0;
        while k < visible.len() {
            let f = visible[k];
            k += 1;
            let v = self.faces[f].v;
            for e in 0..3 {
                let Some(&g) = self.edges.get(&(v[(e + 1) % 3], v[e])) else {
                    return Err(MeshError::HullFailed {
                        reason: "open hull",
                    });
                };
                if is_vis.contains_key(&g) {
                    continue;
                }
                let vis = self.faces[g].dist(&self.pts[eye]) > self.tol;
                is_vis.insert(g, vis);
                if vis {
                    visible.push(g);
                }
            }
        }
        Ok((visible, is_vis))
    }

    /// The horizon: the visible faces' edges whose other face is not visible, as they run.
    fn horizon(
        &self,
        visible: &[usize],
        is_vis: &HashMap<usize, bool>,
    ) -> Result<Vec<(usize, usize)>, MeshError> {
        let mut horizon = Vec::new();
        for &f in visible {
            let v = self.faces[f].v;
            for e in 0..3 {
                let (a, b) = (v[e], v[(e + 1) % 3]);
                let Some(&g) = self.edges.get(&(b, a)) else {
                    return Err(MeshError::HullFailed {
                        reason: "open hull",
                    });
                };
                if !is_vis.get(&g).copied().unwrap_or(false) {
                    horizon.push((a, b));
                }
            }
        }
        Ok(horizon)
    }
}

// ------------------------------------------------------------------------------------------------
// Mass properties
// ------------------------------------------------------------------------------------------------

/// MuJoCo's `<mesh inertia=...>` setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InertiaMode {
    /// Volume and inertia of the convex hull of the vertices (signed pyramids over the hull's
    /// triangles). The centroid used as pyramid apex is still that of the mesh's own faces.
    Convex,
    /// Signed pyramid volumes: exact for closed, consistently oriented meshes (also non-convex
    /// ones). MuJoCo refuses inconsistent orientation and negative volume.
    Exact,
    /// MuJoCo 4.2's **default**: absolute pyramid volumes (from the face centroid for the centre
    /// of mass, from the centre of mass for the inertia and the final volume). Exact for convex
    /// meshes; over-counts non-convex ones; insensitive to winding.
    #[default]
    Legacy,
    /// Mass on the surface: uniform area density, `mass = density * area`.
    Shell,
}

impl InertiaMode {
    /// The MJCF keyword.
    pub fn keyword(self) -> &'static str {
        match self {
            InertiaMode::Convex => "convex",
            InertiaMode::Exact => "exact",
            InertiaMode::Legacy => "legacy",
            InertiaMode::Shell => "shell",
        }
    }
    /// Parse an MJCF keyword.
    pub fn from_keyword(s: &str) -> Option<InertiaMode> {
        match s {
            "convex" => Some(InertiaMode::Convex),
            "exact" => Some(InertiaMode::Exact),
            "legacy" => Some(InertiaMode::Legacy),
            "shell" => Some(InertiaMode::Shell),
            _ => None,
        }
    }
}

/// A `<mesh>` asset: the mesh and the attributes that affect its mass properties.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshAsset {
    /// The loaded mesh.
    pub mesh: Mesh,
    /// `scale` (per axis; applied after `refpos`/`refquat`). Default `1 1 1`.
    pub scale: [f64; 3],
    /// `refpos`, subtracted from the vertices. Default `0 0 0`.
    pub refpos: [f64; 3],
    /// `refquat`: vertices are rotated by its inverse. Default `1 0 0 0`.
    pub refquat: [f64; 4],
    /// `inertia`. Default [`InertiaMode::Legacy`].
    pub inertia: InertiaMode,
}

impl MeshAsset {
    /// An asset with MuJoCo's default attributes.
    pub fn new(mesh: Mesh) -> MeshAsset {
        MeshAsset {
            mesh,
            scale: [1.0; 3],
            refpos: [0.0; 3],
            refquat: [1.0, 0.0, 0.0, 0.0],
            inertia: InertiaMode::default(),
        }
    }
    /// Set `inertia`.
    pub fn with_inertia(mut self, mode: InertiaMode) -> MeshAsset {
        self.inertia = mode;
        self
    }
    /// Set `scale`.
    pub fn with_scale(mut self, scale: [f64; 3]) -> MeshAsset {
        self.scale = scale;
        self
    }
}

/// The mass properties of a mesh asset per unit density, as MuJoCo computes them.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshInertia {
    /// Volume (for [`InertiaMode::Shell`]: surface area). MuJoCo's `mesh volume`.
    pub volume: f64,
    /// Centre of mass in the mesh file's frame (after `refpos`/`refquat`/`scale`); MuJoCo's
    /// `mesh_pos`.
    pub com: Vector3<f64>,
    /// Exact inertia tensor about the centre of mass, per unit density, in the mesh frame.
    pub inertia: Matrix3<f64>,
    /// Principal moments per unit density as MuJoCo's `mjuu_eig3` returns them (decreasing).
    pub principal: Vector3<f64>,
    /// Orientation of the principal frame in the mesh frame (`w, x, y, z`); MuJoCo's
    /// `mesh_quat`.
    pub quat: [f64; 4],
    /// Half-sizes of the equivalent inertia box.
    pub boxsz: [f64; 3],
    /// Triangles used for the volume integral (the hull's for [`InertiaMode::Convex`]).
    pub faces_used: usize,
}

/// Convert a mesh to MuJoCo's double-precision vertex array.
fn dvert(mesh: &Mesh) -> Vec<V3> {
    mesh.vertices
        .iter()
        .map(|v| [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])])
        .collect()
}

/// Compute the mass properties of a mesh asset exactly as MuJoCo 4.2's `mjCMesh::Process`.
///
/// `collision`: whether a geom using the mesh collides (MJCF default `contype="1"
/// conaffinity="1"`); MuJoCo then builds the convex hull and so refuses flat meshes even when
/// the inertia setting does not use the hull.
pub fn mesh_inertia(asset: &MeshAsset, collision: bool) -> Result<MeshInertia, MeshError> {
    let mesh = &asset.mesh;
    let nv = mesh.vertices.len();
    if nv < 4 {
        return Err(MeshError::TooFewVertices { count: nv });
    }
    mesh.check_indices(Format::Memory)?;
    let mode = asset.inertia;
    let mut dv = dvert(mesh);
    let mut faces: Vec<[usize; 3]> = mesh
        .faces
        .iter()
        .map(|f| [f[0] as usize, f[1] as usize, f[2] as usize])
        .collect();

    // half-edge orientation check (on untransformed vertices; only exact refuses)
    if mode == InertiaMode::Exact {
        check_orientation(&dv, &faces)?;
    }

    // convex hull
    let need_hull = collision || mode == InertiaMode::Convex || faces.is_empty();
    let mut hull: Vec<[usize; 3]> = if need_hull {
        convex_hull(&dv)?
    } else {
        Vec::new()
    };
    if faces.is_empty() {
        faces = hull.clone();
    }

    // left-handed scale flips the winding
    let righthand = asset.scale[0] * asset.scale[1] * asset.scale[2] > 0.0;
    if !righthand {
        for f in faces.iter_mut().chain(hull.iter_mut()) {
            f.swap(1, 2);
        }
    }
    user_transform(&mut dv, asset);

    let facecen = face_centroid(&dv, &faces)?;
    let vol_faces: &[[usize; 3]] = if mode == InertiaMode::Convex {
        &hull
    } else {
        &faces
    };
    let com = if mode == InertiaMode::Shell {
        shell_com(&dv, &faces, &facecen)?
    } else {
        solid_com(&dv, vol_faces, &facecen, mode)?
    };
    let inertia_faces: &[[usize; 3]] = if mode == InertiaMode::Convex {
        &hull
    } else {
        &faces
    };
    let (full, volume) = second_moments(&dv, inertia_faces, &com, mode);
    let (eigval, quat, boxsz) = principal(&full, volume)?;
    Ok(MeshInertia {
        volume,
        com: Vector3::new(com[0], com[1], com[2]),
        inertia: Matrix3::from_row_slice(&full),
        principal: Vector3::new(eigval[0], eigval[1], eigval[2]),
        quat,
        boxsz,
        faces_used: inertia_faces.len(),
    })
}

/// MuJoCo's half-edge check (`inertia="exact"`): no directed edge twice among non-tiny faces.
fn check_orientation(dv: &[V3], faces: &[[usize; 3]]) -> Result<(), MeshError> {
    let mut he: Vec<(usize, usize)> = Vec::new();
    for f in faces {
        if triangle(&dv[f[0]], &dv[f[1]], &dv[f[2]], false).0 > MJMINVAL.sqrt() {
            he.push((f[0], f[1]));
            he.push((f[1], f[2]));
            he.push((f[2], f[0]));
        }
    }
    he.sort();
    if let Some(w) = he.windows(2).find(|w| w[0] == w[1]) {
        return Err(MeshError::InconsistentOrientation {
            vertex_a: w[0].0 + 1,
            vertex_b: w[0].1 + 1,
        });
    }
    Ok(())
}

/// The asset's `refpos`, `refquat` and `scale` applied to the vertices, in MuJoCo's order.
fn user_transform(dv: &mut [V3], asset: &MeshAsset) {
    let rp = asset.refpos;
    if rp != [0.0; 3] {
        for v in dv.iter_mut() {
            v[0] -= rp[0];
            v[1] -= rp[1];
            v[2] -= rp[2];
        }
    }
    let rq = asset.refquat;
    if rq != [1.0, 0.0, 0.0, 0.0] {
        let mut q = rq;
        normvec(&mut q);
        let mat = quat2mat(&q);
        for v in dv.iter_mut() {
            *v = mulvecmat_t(v, &mat);
        }
    }
    let sc = asset.scale;
    if sc != [1.0; 3] {
        for v in dv.iter_mut() {
            v[0] *= sc[0];
            v[1] *= sc[1];
            v[2] *= sc[2];
        }
    }
}

/// `facecen`: the area-weighted centroid of the faces (MuJoCo's `ComputeFaceCentroid`).
fn face_centroid(dv: &[V3], faces: &[[usize; 3]]) -> Result<V3, MeshError> {
    let mut facecen = [0.0; 3];
    let mut total_area = 0.0;
    for f in faces {
        let (area, _, c) = triangle(&dv[f[0]], &dv[f[1]], &dv[f[2]], false);
        facecen[0] += area * c[0];
        facecen[1] += area * c[1];
        facecen[2] += area * c[2];
        total_area += area;
    }
    if total_area >= MJMINVAL {
        facecen = [
            facecen[0] / total_area,
            facecen[1] / total_area,
            facecen[2] / total_area,
        ];
    }
    if total_area < MJMINVAL {
        return Err(MeshError::SurfaceAreaTooSmall);
    }
    Ok(facecen)
}

/// The centre of mass of the surface ([`InertiaMode::Shell`]): the faces weighted by area.
fn shell_com(dv: &[V3], faces: &[[usize; 3]], facecen: &V3) -> Result<V3, MeshError> {
    let mut com = [0.0; 3];
    let mut surface = 0.0;
    for f in faces {
        let (area, _, c) = triangle(&dv[f[0]], &dv[f[1]], &dv[f[2]], false);
        surface += area;
        for k in 0..3 {
            com[k] += area * (c[k] * 3.0 / 4.0 + facecen[k] / 4.0);
        }
    }
    if surface >= MJMINVAL {
        com = [com[0] / surface, com[1] / surface, com[2] / surface];
    }
    if surface < MJMINVAL {
        return Err(MeshError::SurfaceAreaTooSmall);
    }
    Ok(com)
}

/// The solid's centre of mass: pyramids from `facecen`, signed (absolute for `Legacy`).
fn solid_com(
    dv: &[V3],
    faces: &[[usize; 3]],
    facecen: &V3,
    mode: InertiaMode,
) -> Result<V3, MeshError> {
    let mut com = [0.0; 3];
    let mut total = 0.0;
    for f in faces {
        let (area, n, c) = triangle(&dv[f[0]], &dv[f[1]], &dv[f[2]], true);
        let vec = [c[0] - facecen[0], c[1] - facecen[1], c[2] - facecen[2]];
        let mut volume = dot3(&vec, &n) * area / 3.0;
        if mode == InertiaMode::Legacy {
            volume = volume.abs();
        }
        total += volume;
        for k in 0..3 {
            com[k] += volume * (c[k] * 3.0 / 4.0 + facecen[k] / 4.0);
        }
    }
    if total >= MJMINVAL {
        com = [com[0] / total, com[1] / total, com[2] / total];
    }
    if total < MJMINVAL {
        return Err(if total < 0.0 {
            MeshError::NegativeVolume { volume: total }
        } else {
            MeshError::VolumeTooSmall { volume: total }
        });
    }
    Ok(com)
}

/// The tensor about `com` (row-major) from pyramids `(com, face)`, and their volume (area).
fn second_moments(dv: &[V3], faces: &[[usize; 3]], com: &V3, mode: InertiaMode) -> (M9, f64) {
    let vc: Vec<V3> = dv
        .iter()
        .map(|v| [v[0] - com[0], v[1] - com[1], v[2] - com[2]])
        .collect();
    const K: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
    let mut p = [0.0f64; 6];
    let mut total_volume = 0.0;
    let cdiv = if mode == InertiaMode::Shell {
        12.0
    } else {
        20.0
    };
    for f in faces {
        let (d, e, ff) = (&vc[f[0]], &vc[f[1]], &vc[f[2]]);
        let (area, n, c) = triangle(d, e, ff, true);
        let mut volume = if mode == InertiaMode::Shell {
            area
        } else {
            dot3(&c, &n) * area / 3.0
        };
        if mode == InertiaMode::Legacy {
            volume = volume.abs();
        }
        total_volume += volume;
        for (j, &(a, b)) in K.iter().enumerate() {
            p[j] += volume / cdiv
                * (2.0 * (d[a] * d[b] + e[a] * e[b] + ff[a] * ff[b])
                    + d[a] * e[b]
                    + d[b] * e[a]
                    + d[a] * ff[b]
                    + d[b] * ff[a]
                    + e[a] * ff[b]
                    + e[b] * ff[a]);
        }
    }
    let inert = [p[1] + p[2], p[0] + p[2], p[0] + p[1], -p[3], -p[4], -p[5]];
    let full: M9 = [
        inert[0], inert[3], inert[4], inert[3], inert[1], inert[5], inert[4], inert[5], inert[2],
    ];
    (full, total_volume)
}

/// The principal moments and frame (`mjuu_eig3` at `1e-7`), checked, and the inertia box.
fn principal(full: &M9, volume: f64) -> Result<(V3, Q4, V3), MeshError> {
    let (eigval, quat) = eig3(full, 1e-7);
    if eigval[2] <= 0.0 {
        return Err(MeshError::EigenvalueNotPositive);
    }
    let (atol, rtol) = (1e-9, 1e-6);
    if eigval[0] + eigval[1] < eigval[2] * (1.0 - rtol) - atol
        || eigval[0] + eigval[2] < eigval[1] * (1.0 - rtol) - atol
        || eigval[1] + eigval[2] < eigval[0] * (1.0 - rtol) - atol
    {
        return Err(MeshError::TriangleInequality);
    }
    let boxsz = [
        0.5 * (6.0 * (eigval[1] + eigval[2] - eigval[0]) / volume).sqrt(),
        0.5 * (6.0 * (eigval[0] + eigval[2] - eigval[1]) / volume).sqrt(),
        0.5 * (6.0 * (eigval[0] + eigval[1] - eigval[2]) / volume).sqrt(),
    ];
    Ok((eigval, quat, boxsz))
}

/// How the geom's mass is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MassSpec {
    /// `density=` (MuJoCo default 1000).
    Density(f64),
    /// `mass=`.
    Mass(f64),
}

/// A `<geom type="mesh">` in a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeomSpec {
    /// `pos` in the body frame.
    pub pos: [f64; 3],
    /// `quat` (`w x y z`, normalized as MuJoCo does).
    pub quat: [f64; 4],
    /// `density` or `mass`.
    pub mass: MassSpec,
    /// Whether the geom collides (`contype`/`conaffinity` not both 0): MuJoCo then builds the
    /// convex hull, which refuses flat meshes.
    pub collision: bool,
}

impl Default for GeomSpec {
    fn default() -> Self {
        GeomSpec {
            pos: [0.0; 3],
            quat: [1.0, 0.0, 0.0, 0.0],
            mass: MassSpec::Density(1000.0),
            collision: true,
        }
    }
}

/// The inertial properties of a body whose only geom is a mesh geom, as MuJoCo 4.2 compiles
/// them.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyInertial {
    /// `body_mass`.
    pub mass: f64,
    /// `body_ipos` (centre of mass in the body frame).
    pub ipos: Vector3<f64>,
    /// `body_iquat` (`w, x, y, z`).
    pub iquat: [f64; 4],
    /// `body_inertia` (principal moments).
    pub inertia: Vector3<f64>,
    /// Full inertia tensor about the centre of mass in the body frame, as MuJoCo's model
    /// implies it: `R(iquat) diag(inertia) R(iquat)^T`.
    pub full_inertia: Matrix3<f64>,
    /// The exact tensor of the mesh, rotated into the body frame and scaled by density
    /// (differs from `full_inertia` by MuJoCo's `1e-7`-relative eigen-solver stop).
    pub exact_full_inertia: Matrix3<f64>,
    /// The mesh-level result the body was built from.
    pub mesh: MeshInertia,
}

/// Rotation matrix of a quaternion as an nalgebra matrix (MuJoCo's `quat2mat`).
pub fn quat_to_matrix(q: &[f64; 4]) -> Matrix3<f64> {
    Matrix3::from_row_slice(&quat2mat(q))
}

/// Compute the body inertial of a body with a single mesh geom, as MuJoCo 4.2 does.
pub fn body_inertial(asset: &MeshAsset, geom: &GeomSpec) -> Result<BodyInertial, MeshError> {
    place(&mesh_inertia(asset, geom.collision)?, geom)
}

/// [`body_inertial`] from the mesh's mass properties `mi` (computed once per mesh).
pub fn place(mi: &MeshInertia, geom: &GeomSpec) -> Result<BodyInertial, MeshError> {
    let mi = mi.clone();
    let mut gquat = geom.quat;
    normvec(&mut gquat);
    // mjuu_frameaccum(pos, quat, mesh_pos, mesh_quat)
    let mat = quat2mat(&gquat);
    let com = [mi.com[0], mi.com[1], mi.com[2]];
    let vec = mulvecmat(&com, &mat);
    let ipos = [
        geom.pos[0] + vec[0],
        geom.pos[1] + vec[1],
        geom.pos[2] + vec[2],
    ];
    let iquat = mulquat(&gquat, &mi.quat);
    let volume = mi.volume;
    let mass = match geom.mass {
        MassSpec::Density(d) => {
            if d == 0.0 {
                0.0
            } else {
                d * volume
            }
        }
        MassSpec::Mass(m) => m,
    };
    if mass < 0.0 {
        return Err(MeshError::BadMass {
            message: "mass, inertia or density are negative in geom",
        });
    }
    let b = mi.boxsz;
    let inertia = [
        mass * (b[1] * b[1] + b[2] * b[2]) / 3.0,
        mass * (b[0] * b[0] + b[2] * b[2]) / 3.0,
        mass * (b[0] * b[0] + b[1] * b[1]) / 3.0,
    ];
    if mass <= MJMINVAL || inertia.iter().any(|&x| x <= MJMINVAL) {
        return Err(MeshError::BadMass {
            message: "mass and inertia of moving bodies must be larger than mjMINVAL",
        });
    }
    let r = quat_to_matrix(&iquat);
    let full = r
        * Matrix3::from_diagonal(&Vector3::new(inertia[0], inertia[1], inertia[2]))
        * r.transpose();
    let rg = quat_to_matrix(&gquat);
    let density = mass / volume;
    let exact = rg * mi.inertia * rg.transpose() * density;
    Ok(BodyInertial {
        mass,
        ipos: Vector3::new(ipos[0], ipos[1], ipos[2]),
        iquat,
        inertia: Vector3::new(inertia[0], inertia[1], inertia[2]),
        full_inertia: full,
        exact_full_inertia: exact,
        mesh: mi,
    })
}

/// Convenience: the `w, x, y, z` quaternion as an nalgebra [`Quaternion`].
pub fn to_quaternion(q: &[f64; 4]) -> Quaternion<f64> {
    Quaternion::new(q[0], q[1], q[2], q[3])
}

// ------------------------------------------------------------------------------------------------
// Tests
// ------------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;

    fn data(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/meshes")
            .join(name)
    }

    const CUBE_OBJ: &str =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
        f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

    fn rel(a: f64, b: f64, scale: f64) -> f64 {
        (a - b).abs() / scale
    }

    #[test]
    fn unit_cube_obj() {
        let m = read_obj(CUBE_OBJ).unwrap();
        assert_eq!(m.vertices.len(), 8);
        assert_eq!(m.faces.len(), 12);
        let b = body_inertial(&MeshAsset::new(m), &GeomSpec::default()).unwrap();
        assert!((b.mass - 1000.0).abs() < 1e-9);
        for k in 0..3 {
            assert!((b.ipos[k] - 0.5).abs() < 1e-12);
            assert!((b.inertia[k] - 1000.0 / 6.0).abs() < 1e-9);
        }
    }

    #[test]
    fn obj_negative_and_slash_indices() {
        let t = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvn 0 0 1\n\
                 f -4/1/1 -2/1/1 -3/1/1\nf 1//1 2//1 4//1\nf 1/1 4/1 3/1\nf 2 3 4\n";
        let m = read_obj(t).unwrap();
        assert_eq!(m.faces, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]);
    }

    #[test]
    fn obj_errors_name_the_line() {
        let e = read_obj("v 0 0 0\nv 1 zz 0\n").unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::BadNumber {
                    location: Location::Line(2),
                    ..
                }
            ),
            "{e:?}"
        );
        let e = read_obj("v 0 0 0\nv 1 0\n").unwrap_err();
        assert_eq!(
            e,
            MeshError::MissingCoordinate {
                format: Format::Obj,
                line: 2
            }
        );
        let e = read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n").unwrap_err();
        assert_eq!(e, MeshError::ZeroIndex { line: 4 });
        let e = read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 9\n").unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::IndexOutOfRange {
                    location: Location::Line(5),
                    index: 9,
                    vertex_count: 3,
                    ..
                }
            ),
            "{e:?}"
        );
        let e = read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n").unwrap_err();
        assert!(
            matches!(e, MeshError::IndexOutOfRange { index: -4, .. }),
            "{e:?}"
        );
        let e = read_obj("v 0 0 0\nv 1 0 0\nf 1 2\n").unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::FaceTooFewVertices {
                    line: 3,
                    count: 2,
                    ..
                }
            ),
            "{e:?}"
        );
        let e = read_obj("v 0 0 0\nv nan 0 0\n").unwrap_err();
        assert!(matches!(e, MeshError::NonFiniteVertex { .. }), "{e:?}");
        let e = read_obj("v 0 0 0\nf 1/x/1 1 1\n").unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::BadNumber {
                    location: Location::Line(2),
                    ..
                }
            ),
            "{e:?}"
        );
    }

    #[test]
    fn obj_first_group_only() {
        let t = format!(
            "o a\n{}",
            CUBE_OBJ.replace("f 1 2 6 5\n", "f 1 2 6 5\ng b\n")
        );
        let m = read_obj(&t).unwrap();
        assert_eq!(m.faces.len(), 6);
        let all = read_obj_with(
            &t,
            &ObjOptions {
                first_group_only: false,
                ..ObjOptions::default()
            },
        )
        .unwrap();
        assert_eq!(all.faces.len(), 12);
        // a group line before any face does not start a second group
        let t2 = format!("g x\ng y\n{CUBE_OBJ}");
        assert_eq!(read_obj(&t2).unwrap().faces.len(), 12);
    }

    #[test]
    fn obj_quad_split_shorter_diagonal() {
        // 0-2 diagonal shorter
        let m = read_obj("v 0 0 0\nv 4 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
        // tie -> [0,1,3],[1,2,3]
        let m = read_obj("v 0 0 0\nv 4 0 0\nv 4 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(m.faces, vec![[0, 1, 3], [1, 2, 3]]);
    }

    #[test]
    fn obj_concave_hexagon_is_covered() {
        // L-shaped hexagon, area 3
        let t = "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 1 2 3 4 5 6\n";
        let m = read_obj(t).unwrap();
        assert_eq!(m.faces.len(), 4);
        let dv = dvert(&m);
        let a: f64 = m
            .faces
            .iter()
            .map(|f| {
                let (p, q, r) = (dv[f[0] as usize], dv[f[1] as usize], dv[f[2] as usize]);
                let n = cross3(
                    &[q[0] - p[0], q[1] - p[1], 0.0],
                    &[r[0] - p[0], r[1] - p[1], 0.0],
                );
                0.5 * n[2]
            })
            .sum();
        assert!((a - 3.0).abs() < 1e-12, "signed area {a}");
    }

    #[test]
    fn obj_u_octagon_is_partly_dropped_like_mujoco() {
        let t = std::fs::read_to_string(data("ushape.obj")).unwrap();
        // MuJoCo (tinyobjloader) keeps 4 of the 6 triangles of the bottom octagon (line 18),
        // all 6 of the top one, and the 16 of the 8 quads
        assert_eq!(read_obj(&t).unwrap().faces.len(), 4 + 6 + 16);
        let strict = ObjOptions {
            strict_polygons: true,
            ..ObjOptions::default()
        };
        assert_eq!(
            read_obj_with(&t, &strict),
            Err(MeshError::PolygonNotTriangulated {
                line: 18,
                corners: 8,
                triangles: 4
            })
        );
    }

    #[test]
    fn obj_float_rounding_is_direct_decimal_to_f32() {
        // these decimals round differently via f64 first (verified against MuJoCo 4.2)
        let m = read_obj("v 0.3552920669317245447869 0.386613443493843065 0.715282291173934912\n")
            .unwrap();
        assert_eq!(
            m.vertices[0],
            [0.355_292_05_f32, 0.386_613_43_f32, 0.715_282_26_f32]
        );
    }

    #[test]
    fn stl_binary_ascii_and_errors() {
        let cube = read_obj(CUBE_OBJ).unwrap();
        let bin = write_stl_binary(&cube, b"solid this header starts like ASCII");
        assert!(is_binary_stl(&bin));
        let m = read_stl(&bin).unwrap();
        assert_eq!(m.vertices.len(), 8);
        assert_eq!(m.faces.len(), 12);
        assert_eq!(read_stl(&[]), Err(MeshError::StlEmpty));
        assert_eq!(
            read_stl(&[0u8; 50]),
            Err(MeshError::StlTooShort { len: 50 })
        );
        let mut zero = bin[..84].to_vec();
        zero[80..84].copy_from_slice(&0u32.to_le_bytes());
        assert_eq!(
            read_stl(&zero),
            Err(MeshError::StlTriangleCount { count: 0 })
        );
        let e = read_stl(&bin[..bin.len() - 7]).unwrap_err();
        assert_eq!(
            e,
            MeshError::StlTruncated {
                declared: 12,
                complete_triangles: 11,
                first_incomplete_triangle: 11,
                byte_offset: 84 + 550,
                len: 677,
                expected_len: 684
            }
        );
        let mut longer = bin.clone();
        longer.extend_from_slice(&[0, 0]);
        assert!(matches!(
            read_stl(&longer),
            Err(MeshError::StlTrailingBytes { .. })
        ));
        let mut nan = bin.clone();
        nan[84 + 50 * 3 + 12 + 4..84 + 50 * 3 + 12 + 8].copy_from_slice(&f32::NAN.to_le_bytes());
        assert_eq!(
            read_stl(&nan),
            Err(MeshError::NonFiniteVertex {
                format: Format::BinaryStl,
                location: Location::Triangle {
                    triangle: 3,
                    byte_offset: 84 + 150 + 16
                }
            })
        );
        let ascii =
            "solid x\n facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n\
                     vertex 0 1 0\n  endloop\n endfacet\nendsolid x\n";
        let m = read_stl(ascii.as_bytes()).unwrap();
        assert_eq!(m.faces, vec![[0, 1, 2]]);
        let bad = ascii.replace("vertex 1 0 0", "vertex 1 q 0");
        assert!(matches!(
            read_stl(bad.as_bytes()),
            Err(MeshError::BadNumber {
                format: Format::AsciiStl,
                location: Location::Line(5),
                ..
            })
        ));
        let bad = ascii.replace("  endloop\n", "");
        assert!(matches!(
            read_stl(bad.as_bytes()),
            Err(MeshError::AsciiStlSyntax { line: 7, .. })
        ));
        let empty = "solid x\nendsolid x\n";
        assert_eq!(
            read_stl(empty.as_bytes()),
            Err(MeshError::NoFaces {
                format: Format::AsciiStl
            })
        );
    }

    #[test]
    fn inline_parsing() {
        let m = parse_inline("0 0 0 1 0 0 0 1 0 0 0 1", Some("0 2 1 0 1 3 0 3 2 1 2 3")).unwrap();
        assert_eq!(m.faces.len(), 4);
        assert!(matches!(
            parse_inline("0 0 0 1", None),
            Err(MeshError::InlineNotMultipleOf3 { .. })
        ));
        assert!(matches!(
            parse_inline("0 0 0 1 0 0 0 1 0 0 0 1", Some("0 1 4")),
            Err(MeshError::IndexOutOfRange {
                location: Location::Element(2),
                ..
            })
        ));
        assert!(matches!(
            parse_inline("0 0 x", None),
            Err(MeshError::BadNumber {
                location: Location::Element(2),
                ..
            })
        ));
        let tri = parse_inline("0 0 0 1 0 0 0 1 0", Some("0 1 2")).unwrap();
        assert_eq!(
            mesh_inertia(&MeshAsset::new(tri), true),
            Err(MeshError::TooFewVertices { count: 3 })
        );
    }

    #[test]
    fn processing_errors_match_mujoco() {
        // flat square, both windings: exact -> orientation, no collision legacy -> volume
        let flat = read_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        let a = MeshAsset::new(flat.clone());
        assert_eq!(mesh_inertia(&a, true), Err(MeshError::CoplanarVertices));
        assert!(matches!(
            mesh_inertia(&a, false),
            Err(MeshError::VolumeTooSmall { .. })
        ));
        let shell = mesh_inertia(&a.clone().with_inertia(InertiaMode::Shell), false).unwrap();
        assert!((shell.volume - 1.0).abs() < 1e-15);
        // all faces reversed: exact -> negative volume, legacy fine
        let rev: String = CUBE_OBJ
            .lines()
            .map(|l| {
                if let Some(r) = l.strip_prefix("f ") {
                    let mut v: Vec<&str> = r.split(' ').collect();
                    v.reverse();
                    format!("f {}\n", v.join(" "))
                } else {
                    format!("{l}\n")
                }
            })
            .collect();
        let m = read_obj(&rev).unwrap();
        assert!(matches!(
            mesh_inertia(
                &MeshAsset::new(m.clone()).with_inertia(InertiaMode::Exact),
                true
            ),
            Err(MeshError::NegativeVolume { .. })
        ));
        assert!(mesh_inertia(&MeshAsset::new(m), true).is_ok());
        // one face reversed: MuJoCo reports "vertices 5 and 8"
        let one = CUBE_OBJ.replace("f 5 6 7 8", "f 8 7 6 5");
        let m = read_obj(&one).unwrap();
        assert_eq!(
            mesh_inertia(&MeshAsset::new(m).with_inertia(InertiaMode::Exact), true),
            Err(MeshError::InconsistentOrientation {
                vertex_a: 5,
                vertex_b: 8
            })
        );
        // collinear / colocated
        let line = parse_inline("0 0 0 1 0 0 2 0 0 3 0 0", None).unwrap();
        assert_eq!(
            mesh_inertia(&MeshAsset::new(line), true),
            Err(MeshError::CollinearVertices)
        );
        let pt = parse_inline("1 1 1 1 1 1 1 1 1 1 1 1", None).unwrap();
        assert_eq!(
            mesh_inertia(&MeshAsset::new(pt), true),
            Err(MeshError::ColocatedVertices)
        );
    }

    #[test]
    fn hull_of_cube_with_interior_and_face_points() {
        let mut pts: Vec<[f64; 3]> = Vec::new();
        for x in [0.0, 1.0] {
            for y in [0.0, 1.0] {
                for z in [0.0, 1.0] {
                    pts.push([x, y, z]);
                }
            }
        }
        pts.push([0.5, 0.5, 0.5]);
        pts.push([0.5, 0.5, 1.0]);
        pts.push([0.25, 0.0, 0.75]);
        let h = convex_hull(&pts).unwrap();
        let mut vol = 0.0;
        for f in &h {
            let (a, b, c) = (pts[f[0]], pts[f[1]], pts[f[2]]);
            vol += dot3(&a, &cross3(&b, &c)) / 6.0;
        }
        assert!((vol - 1.0).abs() < 1e-15, "{vol}");
        // every point is inside every face plane
        for f in &h {
            let hf = HullFace::new(&pts, *f);
            for p in &pts {
                assert!(hf.dist(p) < 1e-12);
            }
        }
    }

    #[test]
    fn hull_of_random_sphere_points() {
        // deterministic LCG
        let mut s: u64 = 12345;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64)
        };
        let mut pts = Vec::new();
        for _ in 0..500 {
            let (u, v) = (rnd() * 2.0 - 1.0, rnd() * std::f64::consts::TAU);
            let r = (1.0 - u * u).sqrt();
            pts.push([r * v.cos(), r * v.sin(), u]);
        }
        let h = convex_hull(&pts).unwrap();
        // closed 2-manifold: each directed edge once, with its reverse
        let mut e = HashMap::new();
        for f in &h {
            for k in 0..3 {
                assert!(e.insert((f[k], f[(k + 1) % 3]), ()).is_none());
            }
        }
        for &(a, b) in e.keys() {
            assert!(e.contains_key(&(b, a)));
        }
        for f in &h {
            let hf = HullFace::new(&pts, *f);
            for p in &pts {
                assert!(hf.dist(p) < 1e-12);
            }
        }
        assert_eq!(h.len() + 4, 2 * pts.len()); // all on hull: F = 2V - 4
    }

    #[test]
    fn mesh_file_kinds_like_mujoco() {
        assert_eq!(mesh_file_kind(Path::new("a.stl")), Some(MeshFileKind::Stl));
        assert_eq!(mesh_file_kind(Path::new("a.STL")), Some(MeshFileKind::Stl));
        assert_eq!(mesh_file_kind(Path::new("a.OBJ")), Some(MeshFileKind::Obj));
        assert_eq!(mesh_file_kind(Path::new("a.Obj")), None);
        assert_eq!(mesh_file_kind(Path::new("a.ply")), None);
        assert_eq!(mesh_file_kind(Path::new("a")), None);
        let p = resolve_mesh_path(Path::new("/m"), Some("md"), Some("ad"), "sub/x.obj", false);
        assert_eq!(p, PathBuf::from("/m/md/sub/x.obj"));
        let p = resolve_mesh_path(Path::new("/m"), None, Some("ad"), "x.obj", false);
        assert_eq!(p, PathBuf::from("/m/ad/x.obj"));
        let p = resolve_mesh_path(Path::new("/m"), Some("md"), None, "/abs/x.obj", false);
        assert_eq!(p, PathBuf::from("/abs/x.obj"));
        let p = resolve_mesh_path(Path::new("/m"), None, None, "a/b/x.obj", true);
        assert_eq!(p, PathBuf::from("/m/x.obj"));
    }

    #[test]
    fn readers_never_panic_on_damaged_input() {
        let mut s: u64 = 99;
        let mut rnd = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 33) as usize
        };
        for name in [
            "octa_binary.stl",
            "octa_ascii.stl",
            "box_rot.obj",
            "lshape.obj",
        ] {
            let bytes = std::fs::read(data(name)).unwrap();
            let run = |b: &[u8]| {
                let m = if name.ends_with(".stl") {
                    read_stl(b)
                } else {
                    match std::str::from_utf8(b) {
                        Ok(t) => read_obj(t),
                        Err(_) => return,
                    }
                };
                if let Ok(m) = m {
                    for mode in [
                        InertiaMode::Legacy,
                        InertiaMode::Convex,
                        InertiaMode::Exact,
                        InertiaMode::Shell,
                    ] {
                        let _ = body_inertial(
                            &MeshAsset::new(m.clone()).with_inertia(mode),
                            &GeomSpec::default(),
                        );
                    }
                }
            };
            for cut in (0..bytes.len()).step_by(7) {
                run(&bytes[..cut]);
            }
            for _ in 0..300 {
                let mut b = bytes.clone();
                for _ in 0..3 {
                    let i = rnd() % b.len();
                    b[i] = (rnd() % 256) as u8;
                }
                run(&b);
            }
        }
    }

    // ---------------------------------------------------------------------------------------
    // Agreement with MuJoCo 4.2.0 (numbers recorded by tools/mj_record.py)
    // ---------------------------------------------------------------------------------------

    /// mass, ipos, iquat, inertia, full tensor (row-major)
    type Expected = ([f64; 1], [f64; 3], [f64; 4], [f64; 3], [f64; 9]);

    struct Case {
        name: String,
        file: String,
        inertia: InertiaMode,
        scale: [f64; 3],
        refpos: [f64; 3],
        refquat: [f64; 4],
        geom: GeomSpec,
        expect: Result<Expected, String>,
    }

    fn nums(s: &str) -> Vec<f64> {
        s.split_ascii_whitespace()
            .map(|t| t.parse().unwrap())
            .collect()
    }

    fn load_cases() -> Vec<Case> {
        let text = std::fs::read_to_string(data("mujoco_4.2.0_expected.txt")).unwrap();
        let mut out = Vec::new();
        for line in text.lines() {
            if line.starts_with('#') || line.trim().is_empty() {
                continue;
            }
            let f: Vec<&str> = line.split('|').map(|s| s.trim()).collect();
            let scale = nums(f[3]);
            let (refpos, refquat) = if scale.len() > 3 {
                (
                    [scale[3], scale[4], scale[5]],
                    [scale[6], scale[7], scale[8], scale[9]],
                )
            } else {
                ([0.0; 3], [1.0, 0.0, 0.0, 0.0])
            };
            let pos = nums(f[4]);
            let quat = nums(f[5]);
            let (kind, val) = f[6].split_once(' ').unwrap();
            let mass = if kind == "density" {
                MassSpec::Density(val.parse().unwrap())
            } else {
                MassSpec::Mass(val.parse().unwrap())
            };
            let expect = if let Some(err) = f[7].strip_prefix("ERR ") {
                Err(err.to_string())
            } else {
                let v = nums(f[7]);
                Ok((
                    [v[0]],
                    [v[1], v[2], v[3]],
                    [v[4], v[5], v[6], v[7]],
                    [v[8], v[9], v[10]],
                    [
                        v[11], v[12], v[13], v[14], v[15], v[16], v[17], v[18], v[19],
                    ],
                ))
            };
            out.push(Case {
                name: f[0].to_string(),
                file: f[1].to_string(),
                inertia: InertiaMode::from_keyword(f[2]).unwrap(),
                scale: [scale[0], scale[1], scale[2]],
                refpos,
                refquat,
                geom: GeomSpec {
                    pos: [pos[0], pos[1], pos[2]],
                    quat: [quat[0], quat[1], quat[2], quat[3]],
                    mass,
                    collision: true,
                },
                expect,
            });
        }
        out
    }

    #[test]
    fn agrees_with_mujoco_4_2_0() {
        let cases = load_cases();
        assert!(cases.len() >= 20, "expected table missing");
        let mut worst: f64 = 0.0;
        let mut refusals = 0;
        for c in &cases {
            let loaded = if c.file.starts_with("inline:") {
                let spec = &c.file["inline:".len()..];
                let (v, f) = spec.split_once(';').unwrap();
                parse_inline(v, if f.is_empty() { None } else { Some(f) })
            } else if c.file.ends_with("_ascii.stl") {
                // The ASCII reader (kept, though a model's ASCII STL is refused as MuJoCo
                // refuses it) against MuJoCo on the same shape in binary.
                read_stl(&std::fs::read(data(&c.file)).unwrap())
            } else {
                load_mesh_file(&data(&c.file))
            };
            let res = loaded.and_then(|m| {
                let mut a = MeshAsset::new(m).with_inertia(c.inertia);
                a.scale = c.scale;
                a.refpos = c.refpos;
                a.refquat = c.refquat;
                body_inertial(&a, &c.geom)
            });
            match (&c.expect, res) {
                (Ok((m, ipos, _iq, _inert, full)), Ok(b)) => {
                    let em = rel(b.mass, m[0], m[0].abs());
                    let scale_p = ipos.iter().fold(0f64, |a, x| a.max(x.abs())).max(1e-300);
                    let ep = (0..3)
                        .map(|k| rel(b.ipos[k], ipos[k], scale_p))
                        .fold(0f64, f64::max);
                    let scale_i = full.iter().fold(0f64, |a, x| a.max(x.abs()));
                    let ei = (0..9)
                        .map(|k| rel(b.full_inertia[(k / 3, k % 3)], full[k], scale_i))
                        .fold(0f64, f64::max);
                    let e = em.max(ep).max(ei);
                    worst = worst.max(e);
                    assert!(
                        e <= 1e-12,
                        "{}: mass {em:e} ipos {ep:e} inertia {ei:e}",
                        c.name
                    );
                }
                (Err(msg), Err(e)) => {
                    let key = e
                        .mujoco_equivalent()
                        .unwrap_or_else(|| panic!("{}: {e:?}", c.name));
                    assert!(
                        msg.contains(&key),
                        "{}: MuJoCo '{msg}' vs ours '{e}'",
                        c.name
                    );
                    refusals += 1;
                }
                (Ok(_), Err(e)) => panic!("{}: MuJoCo compiled, we failed: {e}", c.name),
                (Err(msg), Ok(_)) => panic!("{}: MuJoCo refused ({msg}), we computed", c.name),
            }
        }
        eprintln!(
            "worst relative difference vs MuJoCo: {worst:e} over {} cases ({refusals} refusals)",
            cases.len()
        );
        assert!(refusals >= 5);
    }
}

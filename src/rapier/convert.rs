//! Conversions between nalgebra (the geometry's vectors and tensors) and rapier's math types,
//! and rapier mass properties from an inertia tensor with a principal frame computed here.

use nalgebra::{Matrix3, Vector3};
use rapier3d_f64::math::{Matrix, Rotation, Vector};
use rapier3d_f64::prelude::MassProperties;

/// A nalgebra vector as rapier's.
pub(super) fn to_rapier_vector(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// A rapier vector as nalgebra's.
pub(super) fn from_rapier_vector(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// A nalgebra matrix as rapier's, column by column.
pub(super) fn to_rapier_matrix(m: &Matrix3<f64>) -> Matrix {
    Matrix::from_cols(
        to_rapier_vector(&m.column(0).into_owned()),
        to_rapier_vector(&m.column(1).into_owned()),
        to_rapier_vector(&m.column(2).into_owned()),
    )
}

/// A rapier matrix as nalgebra's, column by column.
pub(super) fn from_rapier_matrix(m: &Matrix) -> Matrix3<f64> {
    Matrix3::from_columns(&[
        from_rapier_vector(m.x_axis),
        from_rapier_vector(m.y_axis),
        from_rapier_vector(m.z_axis),
    ])
}

/// Mass properties from an inertia tensor about the centre `center` (body frame), with the
/// principal frame computed here: parry's `with_inertia_matrix` takes glam's eigenvectors, which
/// are not orthonormal for a degenerate (axisymmetric) tensor, and then builds a wrong rotation.
pub(super) fn mass_props(
    center: &Vector3<f64>,
    mass: f64,
    inertia: &Matrix3<f64>,
) -> MassProperties {
    let eig = nalgebra::SymmetricEigen::new(*inertia);
    let mut v = eig.eigenvectors;
    let mut vals = eig.eigenvalues;
    if v.determinant() < 0.0 {
        v.swap_columns(1, 2);
        vals.swap_rows(1, 2);
    }
    let frame = Rotation::from_mat3(&to_rapier_matrix(&v)).normalize();
    MassProperties::with_principal_inertia_frame(
        to_rapier_vector(center),
        mass,
        to_rapier_vector(&vals),
        frame,
    )
}

//! # overturn
//!
//! Free rotation of a body whose parts move slowly relative to each other, checked against the
//! theory of Bao & Neishtadt, "Separatrix crossing in rotation of a body with changing geometry
//! of masses".
//!
//! ## The pipeline
//! Stages hand plain data to each other:
//! 1. [`body`]: a TOML body file → a validated [`body::Body`] (base + point masses on paths +
//!    rotors, or the abstract kind A(τ), B(τ), C(τ), f(τ)), with the experiment defaults.
//! 2. [`geometry`]: the mass geometry over slow time τ = εt: centre of mass, inertia tensor and
//!    its derivative, principal moments A > B > C and axes, f = I⁻¹g/ε in principal axes.
//! 3. [`theory`]: the Euler–Poinsot phase portrait in Andoyer–Deprit variables, the action in
//!    the domains D1–D4, S, Θ, ρ, the predicted crossing τ* and the capture probabilities.
//! 4. [`experiment`]: runs built from these stages (today: the prediction of `overturn predict`)
//!    and [`output`]: their CSV tables, written atomically.
//!
//! ## Conventions
//! Body frame = principal axes of the whole system about its centre of mass, A > B > C
//! (x major, z minor). G1 = √(G²−L²) sin l, G2 = √(G²−L²) cos l, G3 = L;
//! H0 = ½(G1²/A + G2²/B + G3²/C), E = H0 − G²/2B. D1: E > 0, G3 > 0; D4: E > 0, G3 < 0;
//! D2: E < 0, G1 > 0; D3: E < 0, G1 < 0.
//!
//! ## References
//! - J. Bao, A. Neishtadt, "Separatrix crossing in rotation of a body with changing geometry of
//!   masses".
//! - A. Deprit, Am. J. Phys. 35 (1967) 424; B. C. Carlson, Numer. Algorithms 10 (1995) 13.
#![warn(missing_docs)]

pub mod body;
pub mod ensemble;
pub mod error;
pub mod experiment;
pub mod full;
pub mod geometry;
pub mod output;
pub mod reduced;
pub mod report;
pub mod rigid;
pub mod theory;

pub use error::Error;

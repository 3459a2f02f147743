//! The adiabatic theory of Bao & Neishtadt: the Euler–Poinsot phase portrait in
//! Andoyer–Deprit variables ([`portrait`]), the action in every domain ([`mod@action`]),
//! the slow parameters S, Θ, ρ and the predicted crossing τ* ([`adiabatic`]), and the capture
//! probabilities ([`capture`]); the exact solution of the frozen problem ([`euler_poinsot`]), a
//! reference for the integrators.
//!
//! ## References
//! - J. Bao, A. Neishtadt, "Separatrix crossing in rotation of a body with changing geometry of
//!   masses" (`shared/paper/`).
//! - A. I. Neishtadt, "Change of an adiabatic invariant at a separatrix", Sov. J. Plasma Phys.
//!   12 (1986); "Passage through a separatrix in a resonance problem with a slowly-varying
//!   parameter", J. Appl. Math. Mech. 39 (1975).

pub mod action;
pub mod adiabatic;
pub mod capture;
pub mod euler_poinsot;
pub mod portrait;

pub use action::{action, action_at};
pub use adiabatic::{predict, Crossing, Prediction, SlowRow};
pub use capture::{Capture, Case};
pub use portrait::{classify, Deprit, Domain, Level, Moments};

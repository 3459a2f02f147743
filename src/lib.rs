//! # overturn
//!
//! Free rotation of a body whose parts move slowly relative to each other (point masses sliding
//! on paths, rotors spinning up), simulated two ways and checked against the adiabatic theory of
//! separatrix crossing of Bao & Neishtadt, "Separatrix crossing in rotation of a body with
//! changing geometry of masses":
//! - the *full* model: the body as rapier rigid bodies held by joints that impose the prescribed
//!   motions;
//! - the *reduced* model: the Liouville equation dG/dt = G × (I⁻¹(τ)G − εf(τ)), τ = εt, for the
//!   angular momentum G in principal axes;
//! - the *theory*: the action as an adiabatic invariant, the predicted crossing τ* of the
//!   separatrix, and the probabilities of capture into the domains D2 and D3 after it.
//!
//! The `overturn` binary runs each of these from a TOML body file and writes tidy CSV tables
//! with their provenance; the library is what it calls.
//!
//! ## The pipeline
//! Stages hand plain data to each other; each module uses only those above it in this list
//! (the crate's [`Error`] wraps every stage's error; a run's error wraps it, a study's a run's).
//! - [`digest`]: the FNV-1a fingerprint that the body files, the sidecars and the samples files
//!   share ([`digest::fnv1a64`]).
//! - [`text`]: how values appear in messages: numbers to 7 significant digits
//!   ([`text::short`]), long values cut ([`text::elide`]).
//! - [`setting`]: a setting out of its range, the one error every stage gives for it
//!   ([`setting::SettingError`]), with the checks that make it.
//! - [`rigid_body`]: the shared rigid-body vocabulary: [`rigid_body::Moments`], the Andoyer–Deprit
//!   variables [`rigid_body::Deprit`], energy levels and the domains D1–D4 ([`rigid_body::classify`]).
//! - [`output`]: CSV tables written atomically ([`output::write_csv`]), their provenance
//!   sidecars ([`output::Provenance`]) and the unit of every column ([`output::Row`]).
//! - [`body`]: a TOML body file → a validated [`body::Body`] with the experiment's defaults
//!   ([`body::load`]); the URDF and MJCF models it may name ([`body::import`]) and the inertia
//!   histories of the abstract kind ([`body::table`]).
//! - [`kinematics`]: a tree of links on joints over τ: poses with exact first and second
//!   derivatives, the links' inertia and angular momentum.
//! - [`mass_geometry`]: the mass geometry over slow time τ: principal moments A > B > C and axes,
//!   f = I⁻¹g/ε in principal axes ([`mass_geometry::MassModel::new`]).
//! - [`theory`]: the action, S, Θ, ρ, the predicted crossing τ* and the capture probabilities
//!   ([`theory::adiabatic::predict`]); the exact frozen solution the integrators are tested on.
//! - [`reduced`]: the Liouville equation ([`reduced::Liouville::new`]) integrated by DOP853 or a
//!   Lie–Poisson splitting ([`reduced::run`]), or in lock step for ensembles ([`reduced::batch`]).
//! - [`full`]: what both full-dynamics engines share: the rows and result of a run
//!   ([`full::FullRow`], [`full::FullRun`]), its progress and step guards.
//! - [`rapier`]: the rapier model ([`rapier::RapierModel::new`] with [`rapier::RapierOptions::default`]).
//! - [`mujoco`]: the body as MuJoCo XML ([`mujoco::mjcf`]) and, behind the feature `mujoco`,
//!   MuJoCo itself as the second full engine.
//! - [`ensemble`]: starts in a disc around the initial point against the theory
//!   ([`ensemble::measure`] with [`ensemble::EnsembleOptions::default`]), random or
//!   scrambled-Sobol starts ([`ensemble::Sampling`]) on any engine ([`ensemble::capture`]);
//!   capture runs written durably and resumable ([`ensemble::durable`]), split into shards or
//!   run across MPI ranks ([`ensemble::distribute`]); overturn times, itineraries and exports
//!   ([`ensemble::per_start`]); paired runs compared by one definition ([`ensemble::agreement`]).
//! - [`tables`]: the tables of single runs as plain rows (a comparison, the dt study, the
//!   engines, a reduced run's summary), which the runs write and the report reads back.
//! - [`report`]: every figure, drawn from the tables read back typed ([`report::draw::draw_all`])
//!   or from a study's rows ([`report::figures`]).
//! - [`Error`]: every stage's error, wrapped.
//! - [`runs`]: every command of the tool as a typed run that checks its settings and executes
//!   ([`runs::Run`], [`runs::Capture`], …), with the single runs it is made of: the prediction
//!   ([`runs::predict::predict_body`]), a reduced run ([`runs::reduced::reduced_body`]), rapier
//!   runs with [`runs::RapierRun::default`] ([`runs::rapier_run::full_body`],
//!   [`runs::compare::compare_body`], [`runs::dt_study::dt_study()`]) and their Richardson
//!   extrapolation; its error names settings by field ([`runs::RunError`]), and it never spells
//!   a flag: runs are written as command lines by the [`runs::CommandLine`] the caller gives.
//! - [`studies`]: the pipelines of runs, each with its plan and rows: the paper
//!   ([`studies::paper::steps`]), the rapier evidence, the finite-ε law, the gain of Sobol
//!   starts.
//! - `cli` (in the binary, `src/main.rs`): the command line, each subcommand a file whose exec
//!   calls one run or study and prints what it made.
//!
//! [`output`] sits this low because the row types of every stage declare their columns' units:
//! each implements [`output::Row`] next to its definition, so the trait lives below them all.
//!
//! Every stage's error converts into the crate's [`Error`], whose [`Error::kind`] is a stable
//! identifier; errors from input name the file, the field and the value.
//!
//! ## Example
//! Predict the crossing of a shipped body and measure its capture fraction on a small
//! ensemble (the batched engine):
//! ```no_run
//! use overturn::ensemble::{measure, Engine, EnsembleOptions};
//!
//! let body = overturn::body::load("bodies/rotor_case1.toml".as_ref())?;
//! let run = overturn::runs::predict::predict_body(&body)?;
//! println!("τ* = {:?}", run.summary.tau_star);
//! let opts = EnsembleOptions::default().with_samples(1000)?.with_engine(Engine::Batch);
//! let (_samples, summary) = measure(&body, &opts, &|_done| {})?;
//! println!("into D2: {:.4} [{:.4}, {:.4}], predicted {:.4}", summary.p12_measured,
//!          summary.p12_lo, summary.p12_hi, summary.p12_predicted);
//! # Ok::<(), overturn::Error>(())
//! ```
//!
//! ## Conventions
//! Body frame = principal axes of the whole system about its centre of mass, A > B > C
//! (x major, z minor). G1 = √(G²−L²) sin l, G2 = √(G²−L²) cos l, G3 = L;
//! H0 = ½(G1²/A + G2²/B + G3²/C), E = H0 − G²/2B. D1: E > 0, G3 > 0; D4: E > 0, G3 < 0;
//! D2: E < 0, G1 > 0; D3: E < 0, G1 < 0. Slow time τ = εt, ε a pure number. The full
//! statement, with the validation of each stage, is `docs/physics.md`.
//!
//! ## References
//! - J. Bao, A. Neishtadt, "Separatrix crossing in rotation of a body with changing geometry of
//!   masses".
//! - A. Deprit, Am. J. Phys. 35 (1967) 424; B. C. Carlson, Numer. Algorithms 10 (1995) 13.
#![warn(missing_docs)]

pub mod body;
pub mod digest;
pub mod ensemble;
pub mod error;
pub mod full;
pub mod kinematics;
pub mod mass_geometry;
pub mod mujoco;
pub mod output;
pub mod rapier;
pub mod reduced;
pub mod report;
pub mod rigid_body;
pub mod runs;
pub mod setting;
pub mod studies;
pub mod tables;
pub mod text;
pub mod theory;

pub use error::Error;

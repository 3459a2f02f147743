//! The ensemble runs beside capture that measure each start against its own prediction, over
//! the same disc starts: overturn times against each start's τ* ([`overturn_times`]),
//! itineraries of any start ([`itinerary`]), and the starts with their predictions and the slow
//! table exported for other tools ([`export`]).

pub mod export;
pub mod itinerary;
pub mod overturn_times;

//! The ensemble runs beside capture, over the same disc starts: overturn times ([`overturn`]),
//! itineraries of any start ([`itinerary`]), and the starts and slow table exported for other
//! tools ([`export`]).

pub mod export;
pub mod itinerary;
pub mod overturn;

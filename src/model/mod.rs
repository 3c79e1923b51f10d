//! The model: what a chain of hinged ellipses in ideal fluid is and how it moves.
//!
//! Nothing here knows about analyses or adapters; every other layer depends on this one.
//!
//! * [`params`]: the model's parameters, paper units and the table of accepted ranges;
//! * [`kinematics`]: chain kinematics, link velocities and inertial poses;
//! * [`dynamics`]: locked mass matrix, equations of motion, energy and momentum;
//! * [`articulated`]: the same equations of motion in O(N) by the articulated-body algorithm;
//! * [`hydro`]: the coupled added mass of N ellipses in potential flow (boundary integrals);
//! * [`contact`]: overlap of two links (the model has no contact; runs report it).

pub mod articulated;
pub mod contact;
pub mod dynamics;
pub mod hydro;
pub mod kinematics;
pub mod params;

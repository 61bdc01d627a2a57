//! Float reference and accuracy tooling for fixel.
#![warn(missing_docs)]

pub mod accuracy;
pub mod core_frame;
pub mod metrics;
pub mod reference;
pub mod rng;

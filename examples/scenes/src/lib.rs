#![no_std]
#![forbid(unsafe_code)]
//! The built-in scenes of fixel, defined once and drawn the same way by the
//! host simulator (`fixel-sim crc`), the firmware, the tests and the
//! benchmarks, so their CRCs can be compared bit for bit.

pub mod crc;
pub mod frame;
pub mod sphere_floor;

pub use crc::Crc32;

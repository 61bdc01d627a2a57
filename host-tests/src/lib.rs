//! Float reference and accuracy tooling for fixel.

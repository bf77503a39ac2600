//! dualeuler: dual Euler angles (Ying & Kim 2002) as a system.
pub use dualeuler_core as core;

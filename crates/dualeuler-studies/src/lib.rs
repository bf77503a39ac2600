//! # dualeuler-studies
//!
//! The two studies of Ying & Kim (2002), reproduced through the Flock of Birds emulator and the
//! [`dualeuler`] library: the gimbal accuracy test of Section 3.1 (Table 1, [`gimbal`]) and the
//! ankle study of Sections 3.2–4 (Figs. 5–6, [`ankle`]), with the ankle captures recorded for
//! it (`data/ankle/`). The `dualeuler` command (`dualeuler gimbal`, `dualeuler ankle`) runs them.

pub mod ankle;
pub mod gimbal;

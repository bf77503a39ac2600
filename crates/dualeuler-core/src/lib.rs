//! Dual-number kinematics (filled in by its own issue).
#![cfg_attr(not(any(feature = "std", test)), no_std)]

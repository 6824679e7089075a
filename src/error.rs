//! The one top-level error and its exit code (POV-Ray's: 0 done, 1 failure, 2 interrupted; 3 for a
//! `verify` mismatch).

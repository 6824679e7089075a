//! pipov: parallel, incremental rendering of POV-Ray animations with stock `povray` workers.
//!
//! Data flows one way: `options` (what POV-Ray would do with these arguments) -> `scene` (what the
//! scene files contain) -> `plan` (tasks, pure) -> `run` (POV-Ray children, events) -> `image`
//! (composite and commit frames) -> `verify` (compare with stock) -> `report` (text and JSON).
//! `cli` sits on top and is the only module that knows clap.

pub mod cli;
pub mod error;
pub mod event;
pub mod image;
pub mod job;
pub mod options;
pub mod passes;
pub mod plan;
pub mod render;
pub mod report;
pub mod run;
pub mod scene;
pub mod verify;

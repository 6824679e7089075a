//! pipov: parallel, incremental rendering of POV-Ray animations with stock `povray` workers.
//!
//! Data flows one way: `options` (what POV-Ray would do with these arguments) -> `job` (the
//! options resolved and the scene read once, `scene`) -> `plan` (tasks, pure) -> `run` (the
//! executor: POV-Ray children, events) -> `render` (the phase loop; `image` composites and
//! commits frames) -> `verify` (compare with stock) -> `report` (text and JSON). `bench` times
//! and compares contenders on one scene (stock, the frame-parallel peer, pipov's modes run as
//! child processes). `event` and `error` hold the plain values every stage may use; `report`,
//! `verify`, `error`, `plan`, `job` and `event` never import `render` (tests/module_rules.rs).
//! `cli` sits on top and is the only module that knows clap.

pub mod bench;
pub mod cli;
pub mod farm;
pub mod image;
pub mod options;
pub mod passes;
pub mod plan;
pub mod render;
pub mod report;
pub mod run;
pub mod scene;
pub mod sim;
pub mod verify;

//! pipov: parallel, incremental rendering of POV-Ray animations with stock `povray` workers.
//!
//! Layers, from the bottom; a module imports only from its own layer or those below, and no
//! files form a circle (tests/layers.rs reads every file and fails otherwise):
//! 1. `options` (what POV-Ray would do with these arguments), `image` (frames in POV-Ray's
//!    formats), `scene` (the scene's files read and analysed once, no POV-Ray run);
//! 2. `passes` (the scene files pipov writes);
//! 3. `sim::engine`, `sim::model_input` (the pure simulation of a schedule);
//! 4. `plan` (the planners: tasks as data, measurements back; `Mode`);
//! 5. `run` (the executor: POV-Ray children, events; `RunError`);
//! 6. `render` (the engine: the `Job`, the phase loop, assembly, commits, the state directory,
//!    the manifest, the events; `RenderError`);
//! 7. `report` (progress, text, JSON, the chart stack);
//! 8. the tools `verify`, `bench`, `farm` and the rest of `sim`;
//! 9. `cli`, the only module that knows clap, with the top-level error and the exit codes.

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

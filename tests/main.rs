//! Light Lab's integration tests: one binary, one module per area.

mod accuracy;
mod app;
mod classroom;
mod cli;
mod determinism;
mod effects;
mod fast;
mod golden;
mod layout;
mod lessons;
mod probe;
mod robust;
mod scene_errors;
mod shading;
mod surfaces;
mod util;
mod worksheet;

//! raygait's integration tests: one binary, shared helpers in `common`.

mod common;
mod core_cli;
mod core_input;
mod core_model;
mod fit;
mod track;

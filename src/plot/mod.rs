//! The plot layer: figures in SVG and PNG without system fonts.
//!
//! [`kit`] holds what every figure shares (font, text sizes, colour map,
//! colour bar, planform chart, [`save`]); each other module draws one
//! family of figures with it. A figure implements [`Figure`] once and
//! [`save`] renders it to both formats, each written atomically.
//!
//! This layer may use `model`, `analysis` (result types), `io` (the atomic
//! writer) and `error`; it knows nothing of studies or the CLI.

pub mod deformed;
pub mod design;
pub mod envelope;
pub mod fit;
pub mod html;
pub mod kit;
pub mod pareto;
pub mod rigidity;
pub mod strainmap;
pub mod studies;
pub mod tensile;

pub use kit::{render, save, Figure};

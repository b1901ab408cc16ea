//! One module per subcommand.

pub mod check;
pub mod compile;
pub mod demo;
pub mod dot;
pub mod equiv;
pub mod export;
pub mod import;
pub mod plot;
pub mod stats;
pub mod study;
pub mod train;

//! The subcommands, one file each, and the value parsers they share.

pub mod bench;
pub mod conform;
pub mod devices;
pub mod matrix;
pub mod parse;
pub mod render;
pub mod view;

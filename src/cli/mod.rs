//! The subcommands, one file each, and the value parsers they share.

pub mod bench;
pub mod conform;
pub mod devices;
pub mod execute;
pub mod faces;
pub mod matrix;
pub mod parse;
pub mod render;
pub mod report;
pub mod reports;
pub mod select;
pub mod view;

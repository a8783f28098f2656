//! Scene files: description, parsing, building.

pub mod desc;

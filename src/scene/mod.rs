//! Scene files: description, parsing, building.

mod build;
pub mod desc;
pub mod error;
mod lexer;
mod meshes;
mod parse;
pub mod schema;

pub use build::{not_found, resolve_path, BuildOptions, Scene, SceneHit};
pub use error::{error_at, Diagnostic, SceneError};
pub use parse::{load, parse_bytes, parse_str, read, Parsed, FORMAT_VERSION, MAX_ERRORS};

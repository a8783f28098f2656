//! # raytracer
//!
//! A CPU raytracer for scenes exported from Blender. Data flows one way:
//!
//! ```text
//! scene file --parse--> SceneDesc --build--> Scene --accel--> Bvh
//!            --integrator (per pixel, in parallel tiles)--> Film --encode--> image file
//! ```
//!
//! * [`scene`] reads the text format (`docs/scene-format.md`) into a plain description with
//!   file locations, then builds the renderable scene.
//! * [`shape`] holds the canonical object-space primitives, [`accel`] the BVH over them.
//! * [`camera`] reproduces Blender's perspective camera.
//! * [`integrator`] turns camera rays into radiance; [`render`] runs it over the image.
//! * [`job`] is the one call from a scene description and render options to a film:
//!   the CLI, the tests and the Blender engine all use it.

pub mod accel;
pub mod camera;
pub mod color;
pub mod film;
pub mod integrator;
pub mod job;
pub mod light;
pub mod material;
pub mod math;
pub mod metrics;
pub mod plan;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod shape;

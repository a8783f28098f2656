//! Vector maths shared by every stage: rays, bounding boxes, 4x4 transforms, object motion and the
//! polynomial root finders the quadric and quartic shapes need.
//!
//! Vectors are `glam`'s `f32` SIMD types; the few places that need more precision (torus
//! roots) switch to `f64` locally.

mod aabb;
pub mod fast;
mod frame;
pub mod lanes;
mod motion;
mod ray;
mod region;
pub mod roots;
mod transform;

pub use aabb::Aabb;
pub use frame::Frame;
pub use glam::{EulerRot as EulerRotation, Mat3, Mat4, Vec2, Vec3, Vec3A};
pub use motion::Motion;
pub use ray::{offset_ray_origin, ray_offset, shadow_ray_to, Ray};
pub use region::Region;
pub use transform::Transform;

//! Convex regions (a tile's camera frustum) that can rule bounding boxes out.

use super::{Aabb, Vec3};

/// A convex region of space that can tell which bounding volumes it may meet, such as the
/// frustum of a tile's camera rays. Both answers may be "maybe" for a volume that misses
/// it, never "no" for one that meets it.
pub trait Region {
    /// Whether the region may meet the box.
    fn may_meet_box(&self, b: &Aabb) -> bool;

    /// Whether it may meet the parallelepiped `centre ± half[0] ± half[1] ± half[2]` (a
    /// box under an affine map: a placed shape's bounds).
    fn may_meet_solid(&self, centre: Vec3, half: [Vec3; 3]) -> bool;
}

impl Aabb {
    /// The box as a parallelepiped for [`Region::may_meet_solid`].
    pub fn as_solid(&self) -> (Vec3, [Vec3; 3]) {
        let h = 0.5 * self.extent();
        (self.centroid(), [Vec3::X * h.x, Vec3::Y * h.y, Vec3::Z * h.z])
    }
}

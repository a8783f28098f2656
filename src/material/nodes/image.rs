//! The Image Texture node as Cycles' `svm_node_tex_image` and `svm_node_tex_image_box`
//! evaluate it: the vector projected (Flat, Box, Sphere, Tube), the image filtered
//! ([`ImageTexture::eval`]), Color and Alpha out.

use super::{NodeArgs, NodeKind, NodeSpec, Op, ShadingPoint};
use crate::material::texture::{AlphaMode, ColorSpace, Extension, ImageParams, ImageTexture, Interpolation};
use crate::math::{Vec2, Vec3};
use crate::scene::desc::NodeLine;
use glam::Vec4;

/// Cycles' colour of a missing image (what a program evaluated without the scene's images
/// gives).
const MISSING_RGBA: Vec4 = Vec4::new(1.0, 0.0, 1.0, 1.0);

/// How the node's vector becomes a point of the image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Projection {
    /// The vector's x and y.
    #[default]
    Flat,
    /// Three flat projections along the object-space axes, blended by the object-space
    /// normal (`blend` widens the seams' mixing zones, 0 to 1).
    Box { blend: f32 },
    /// Longitude and latitude of the vector about (0.5, 0.5, 0.5).
    Sphere,
    /// Angle about the z axis through (0.5, 0.5) and height.
    Tube,
}

/// How an Image Texture line's file is read: its colour space (Blender's name) and alpha
/// mode, as the line gives them.
pub(super) fn params(value: impl Fn(&str) -> Option<String>) -> Result<ImageParams, String> {
    Ok(ImageParams {
        colorspace: value("colorspace").map_or(ColorSpace::Srgb, |c| ColorSpace::from_blender(&c)),
        alpha: value("alpha_mode")
            .map(|a| a.parse::<AlphaMode>())
            .transpose()?
            .unwrap_or_default(),
    })
}

/// The op of an Image Texture line whose image is loaded.
pub(super) fn compile(node: &NodeArgs, image: u32, out: u16) -> Result<Op, String> {
    let projection = match node.word("projection")? {
        "BOX" => Projection::Box {
            blend: match node.value("projection_blend") {
                None => 0.0,
                Some(v) => v
                    .parse::<f32>()
                    .ok()
                    .filter(|b| b.is_finite())
                    .ok_or_else(|| format!("expected a number for projection_blend, found `{v}`"))?
                    .clamp(0.0, 1.0),
            },
        },
        "SPHERE" => Projection::Sphere,
        "TUBE" => Projection::Tube,
        _ => Projection::Flat,
    };
    let params = params(|name| node.value(name).map(super::decode_path))?;
    Ok(Op::Image {
        vector: node.input("vector")?,
        image,
        extension: node.word("extension")?.parse()?,
        out,
        interpolation: node.word("interpolation")?.parse()?,
        projection,
        // Until the compiler knows whether the Alpha output is read (`mark_alpha_reads`).
        unassociate: params.associates(),
    })
}

/// Cycles divides an image's colour by its alpha only when the node's Alpha output is
/// linked: clears `unassociate` of the Image ops whose Alpha no line reads.
pub(super) fn mark_alpha_reads(ops: &mut [Op], nodes: &[(&'static NodeSpec, u16)], lines: &[NodeLine]) {
    let alpha_of = |node: &str| -> Option<u16> {
        let &(spec, first) = nodes.get(node.parse::<usize>().ok()?)?;
        (spec.kind == NodeKind::TexImage).then_some(first + 1)
    };
    let read: Vec<u16> = lines
        .iter()
        .flat_map(|l| l.tokens.iter())
        .filter_map(|(token, _)| {
            let (_, link) = token.split_once("=@")?;
            let (node, output) = link.split_once('.')?;
            (output == "Alpha").then(|| alpha_of(node)).flatten()
        })
        .collect();
    for op in ops {
        if let Op::Image { out, unassociate, .. } = op {
            *unassociate &= read.contains(&(*out + 1));
        }
    }
}

/// The node's colour and alpha for vector `co` at `at` (`img`: the scene's image, `None`
/// when it is missing).
#[allow(clippy::too_many_arguments)] // the node's settings
#[inline]
pub(super) fn eval(
    img: Option<&ImageTexture>,
    co: Vec3,
    at: &ShadingPoint,
    interpolation: Interpolation,
    extension: Extension,
    projection: Projection,
    unassociate: bool,
) -> Vec4 {
    let Some(img) = img else {
        return MISSING_RGBA;
    };
    let look = |uv: Vec2| img.eval(uv, interpolation, extension, unassociate);
    match projection {
        Projection::Flat => look(Vec2::new(co.x, co.y)),
        Projection::Sphere => look(map_to_sphere((co - Vec3::splat(0.5)) * 2.0)),
        Projection::Tube => look(map_to_tube((co - Vec3::splat(0.5)) * 2.0)),
        Projection::Box { blend } => {
            let n = at.object_normal;
            let w = box_weights(n, blend);
            let mut f = Vec4::ZERO;
            // Mapped so that no face's picture is mirrored.
            if w.x > 0.0 {
                f += w.x * look(Vec2::new(if n.x < 0.0 { 1.0 - co.y } else { co.y }, co.z));
            }
            if w.y > 0.0 {
                f += w.y * look(Vec2::new(if n.y > 0.0 { 1.0 - co.x } else { co.x }, co.z));
            }
            if w.z > 0.0 {
                f += w.z * look(Vec2::new(if n.z > 0.0 { 1.0 - co.y } else { co.y }, co.x));
            }
            f
        }
    }
}

/// Cycles' box projection weights of the x, y and z projections for object-space normal
/// `n`: the normal's absolute components as barycentric coordinates of a triangle whose
/// corners are the three projections; near a corner one projection, and with `blend`,
/// bands where two mix and a middle where all three do.
fn box_weights(n: Vec3, blend: f32) -> Vec3 {
    let n = n.abs();
    let n = n / (n.x + n.y + n.z);
    let limit = 0.5 * (1.0 + blend);
    let mut w = Vec3::ZERO;
    if n.x > limit * (n.x + n.y) && n.x > limit * (n.x + n.z) {
        w.x = 1.0;
    } else if n.y > limit * (n.x + n.y) && n.y > limit * (n.y + n.z) {
        w.y = 1.0;
    } else if n.z > limit * (n.x + n.z) && n.z > limit * (n.y + n.z) {
        w.z = 1.0;
    } else if blend > 0.0 {
        let ramp = |t: f32| ((t - 0.5 * (1.0 - blend)) / blend).clamp(0.0, 1.0);
        if n.z < (1.0 - limit) * (n.y + n.x) {
            w.x = ramp(n.x / (n.x + n.y));
            w.y = 1.0 - w.x;
        } else if n.x < (1.0 - limit) * (n.y + n.z) {
            w.y = ramp(n.y / (n.y + n.z));
            w.z = 1.0 - w.y;
        } else if n.y < (1.0 - limit) * (n.x + n.z) {
            w.x = ramp(n.x / (n.x + n.z));
            w.z = 1.0 - w.x;
        } else {
            w = ((2.0 - limit) * n + Vec3::splat(limit - 1.0)) / (2.0 * limit - 1.0);
        }
    } else {
        // No corner holds it (a zero normal): one side, as Cycles falls back.
        w.x = 1.0;
    }
    w
}

/// Cycles' `map_to_sphere`: u the longitude (0.5 − atan2(x, y)/2π), v the latitude.
fn map_to_sphere(co: Vec3) -> Vec2 {
    let l = co.dot(co);
    if l > 0.0 {
        let u = if co.x == 0.0 && co.y == 0.0 {
            0.0
        } else {
            0.5 - co.x.atan2(co.y) * (0.5 * std::f32::consts::FRAC_1_PI)
        };
        let v = 1.0 - (co.z / l.sqrt()).clamp(-1.0, 1.0).acos() * std::f32::consts::FRAC_1_PI;
        Vec2::new(u, v)
    } else {
        Vec2::ZERO
    }
}

/// Cycles' `map_to_tube`: u the angle about z, v the height from −1 to 1.
fn map_to_tube(co: Vec3) -> Vec2 {
    let len = (co.x * co.x + co.y * co.y).sqrt();
    if len > 0.0 {
        let u = (1.0 - (co.x / len).atan2(co.y / len) * std::f32::consts::FRAC_1_PI) * 0.5;
        Vec2::new(u, (co.z + 1.0) * 0.5)
    } else {
        Vec2::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_weights_pick_one_side_near_an_axis_and_sum_to_one() {
        assert_eq!(box_weights(Vec3::new(0.1, 0.2, -0.9), 0.0), Vec3::Z);
        assert_eq!(box_weights(Vec3::new(-0.9, 0.1, 0.2), 0.3), Vec3::X);
        for n in [
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.6, 0.5, 0.4),
            Vec3::new(-0.3, 0.8, 0.7),
        ] {
            for blend in [0.0, 0.3, 1.0] {
                let w = box_weights(n, blend);
                assert!((w.element_sum() - 1.0).abs() < 1e-5, "{n} {blend}: {w}");
                assert!(w.min_element() >= 0.0);
            }
        }
        // on the diagonal between x and y with a blend, both mix evenly
        let w = box_weights(Vec3::new(1.0, 1.0, 0.0), 0.3);
        assert!((w - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-6, "{w}");
    }

    #[test]
    fn sphere_and_tube_maps_follow_cycles() {
        // the +y axis is the middle of the picture, +z its top
        assert!((map_to_sphere(Vec3::Y) - Vec2::new(0.5, 0.5)).length() < 1e-6);
        assert!((map_to_sphere(Vec3::X) - Vec2::new(0.25, 0.5)).length() < 1e-6);
        assert_eq!(map_to_sphere(Vec3::Z), Vec2::new(0.0, 1.0));
        assert!((map_to_tube(Vec3::new(0.0, 1.0, 0.5)) - Vec2::new(0.5, 0.75)).length() < 1e-6);
        assert!((map_to_tube(Vec3::new(-1.0, 0.0, -1.0)) - Vec2::new(0.75, 0.0)).length() < 1e-6);
        assert_eq!(map_to_tube(Vec3::new(0.0, 0.0, 0.3)), Vec2::ZERO);
    }
}

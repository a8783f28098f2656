//! Lights in Blender's units (conventions doc §1-3). Whitted shading sees every light as a
//! point or a direction; the soft versions (sphere, disk, area sampling) belong to the path
//! tracer.

use crate::math::Vec3;
use crate::scene::desc::{AreaShape, LightDesc, LightKind};
use std::f32::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Radiant intensity `P/(4π)` W/sr per channel.
    Point { position: Vec3, intensity: Vec3, radius: f32 },
    /// Irradiance `S` W/m² on a surface facing the sun; `to_light` is unit.
    Sun { to_light: Vec3, irradiance: Vec3 },
    /// A point light whose intensity fades with Blender's smoothstep cone.
    Spot { position: Vec3, direction: Vec3, intensity: Vec3, cos_half_angle: f32, blend: f32 },
    /// A one-sided Lambertian emitter of total power `P` emitting along `normal`: seen as a
    /// point, its intensity is `P/π · cos θ` in front and 0 behind.
    Area { position: Vec3, normal: Vec3, power: Vec3, area: f32 },
}

/// A light of the scene with the settings every integrator needs.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneLight {
    pub name: String,
    pub light: Light,
    pub cast_shadows: bool,
}

impl SceneLight {
    pub fn from_desc(d: &LightDesc) -> Self {
        SceneLight { name: d.name.clone(), light: Light::from_desc(d), cast_shadows: d.cast_shadows }
    }
}

/// What a light delivers at a shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Incident {
    /// Unit direction from the point towards the light.
    pub wi: Vec3,
    /// Distance to the light (infinite for the sun).
    pub distance: f32,
    /// Irradiance on a surface facing `wi` (multiply by `n·wi` for the actual irradiance).
    pub irradiance: Vec3,
}

impl Light {
    pub fn from_desc(d: &LightDesc) -> Light {
        let color = d.color * d.power * 2f32.powf(d.exposure);
        match d.kind {
            LightKind::Point => Light::Point { position: d.location, intensity: color / (4.0 * PI), radius: d.soft_size },
            LightKind::Sun => Light::Sun { to_light: -d.direction.normalize(), irradiance: color },
            LightKind::Spot { size, blend } => Light::Spot { position: d.location, direction: d.direction.normalize(), intensity: color / (4.0 * PI), cos_half_angle: (0.5 * size).cos(), blend },
            LightKind::Area { shape, size } => {
                let area = match shape {
                    AreaShape::Square => size.0 * size.0,
                    AreaShape::Rectangle => size.0 * size.1,
                    AreaShape::Disk => PI * size.0 * size.0 / 4.0,
                    AreaShape::Ellipse => PI * size.0 * size.1 / 4.0,
                };
                Light::Area { position: d.location, normal: d.direction.normalize(), power: color, area }
            }
        }
    }

    /// The light arriving at `p`, or `None` when `p` gets nothing (behind an area light,
    /// outside a spot cone).
    pub fn incident(&self, p: Vec3) -> Option<Incident> {
        match *self {
            Light::Point { position, intensity, .. } => {
                let (wi, d) = toward(position, p)?;
                Some(Incident { wi, distance: d, irradiance: intensity / (d * d) })
            }
            Light::Sun { to_light, irradiance } => Some(Incident { wi: to_light, distance: f32::INFINITY, irradiance }),
            Light::Spot { position, direction, intensity, cos_half_angle, blend } => {
                let (wi, d) = toward(position, p)?;
                let f = spot_falloff(-wi.dot(direction), cos_half_angle, blend);
                (f > 0.0).then(|| Incident { wi, distance: d, irradiance: intensity * f / (d * d) })
            }
            Light::Area { position, normal, power, .. } => {
                let (wi, d) = toward(position, p)?;
                let cos = -wi.dot(normal);
                (cos > 0.0).then(|| Incident { wi, distance: d, irradiance: power * (cos / PI) / (d * d) })
            }
        }
    }
}

fn toward(light: Vec3, p: Vec3) -> Option<(Vec3, f32)> {
    let v = light - p;
    let d = v.length();
    (d > 0.0).then(|| (v / d, d))
}

/// `smoothstep(0, 1, (cos θ − cos(φ/2)) / ((1 − cos(φ/2))·blend))`; a hard edge for blend 0.
pub fn spot_falloff(cos_theta: f32, cos_half_angle: f32, blend: f32) -> f32 {
    if cos_theta <= cos_half_angle {
        return 0.0;
    }
    let width = (1.0 - cos_half_angle) * blend;
    if width <= 0.0 {
        return 1.0;
    }
    let t = ((cos_theta - cos_half_angle) / width).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::desc::Span;

    fn desc(kind: LightKind, power: f32) -> LightDesc {
        LightDesc {
            span: Span::default(),
            name: "L".into(),
            kind,
            location: Vec3::new(0.0, 0.0, 2.0),
            direction: -Vec3::Z,
            power,
            color: Vec3::ONE,
            cast_shadows: true,
            soft_size: 0.0,
            matrix: None,
            angle: 0.0,
            exposure: 0.0,
            use_soft_falloff: true,
            visible_camera: false,
        }
    }

    #[test]
    fn point_light_gives_cycles_radiance_on_white_diffuse() {
        // L = ρ P cosθ / (4π² d²) for ρ = 1: the diffuse BRDF 1/π times the irradiance.
        let l = Light::from_desc(&desc(LightKind::Point, 100.0));
        let inc = l.incident(Vec3::ZERO).unwrap();
        let radiance = inc.irradiance.x / PI;
        assert!((radiance - 0.63326).abs() < 1e-4, "{radiance}");
    }

    #[test]
    fn sun_and_spot() {
        let s = Light::from_desc(&desc(LightKind::Sun, 3.0));
        let inc = s.incident(Vec3::ZERO).unwrap();
        assert_eq!(inc.wi, Vec3::Z);
        assert!((inc.irradiance.x / PI - 0.95493).abs() < 1e-4);
        let spot = Light::from_desc(&desc(LightKind::Spot { size: 60f32.to_radians(), blend: 0.5 }, 100.0));
        // on the axis: same as a point light of the same power
        assert!((spot.incident(Vec3::ZERO).unwrap().irradiance.x / PI - 0.63326).abs() < 1e-4);
        // outside the cone: nothing
        assert!(spot.incident(Vec3::new(5.0, 0.0, 0.0)).is_none());
        assert_eq!(spot_falloff(0.5, 0.6, 0.2), 0.0);
        assert_eq!(spot_falloff(0.99, 0.6, 0.0), 1.0);
    }

    #[test]
    fn area_light_is_one_sided() {
        let a = Light::from_desc(&desc(LightKind::Area { shape: AreaShape::Square, size: (1.0, 1.0) }, 100.0));
        assert!(a.incident(Vec3::ZERO).is_some());
        assert!(a.incident(Vec3::new(0.0, 0.0, 4.0)).is_none());
    }
}

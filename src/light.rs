//! Lights in Blender's units (conventions doc §1-3). Whitted shading sees every light as a
//! point or a direction; the soft versions (sphere, disk, area sampling) belong to the path
//! tracer.

use crate::math::{Frame, Vec2, Vec3};
use crate::sampling::{area_to_solid_angle, concentric_disk, uniform_cone, uniform_cone_pdf};
use crate::scene::desc::{AreaShape, LightDesc, LightKind};
use std::f32::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Radiant intensity `P/(4π)` W/sr per channel.
    Point {
        position: Vec3,
        intensity: Vec3,
        radius: f32,
    },
    /// Irradiance `S` W/m² on a surface facing the sun; `to_light` is unit.
    Sun { to_light: Vec3, irradiance: Vec3 },
    /// A point light whose intensity fades with Blender's smoothstep cone.
    Spot {
        position: Vec3,
        direction: Vec3,
        intensity: Vec3,
        cos_half_angle: f32,
        blend: f32,
    },
    /// A one-sided Lambertian emitter of total power `P` emitting along `normal`: seen as a
    /// point, its intensity is `P/π · cos θ` in front and 0 behind.
    Area {
        position: Vec3,
        normal: Vec3,
        power: Vec3,
        area: f32,
    },
}

/// A light of the scene with the settings every integrator needs.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneLight {
    pub name: String,
    pub light: Light,
    pub cast_shadows: bool,
    /// The shape the path tracer samples and BSDF rays can hit.
    pub emitter: Emitter,
    /// Camera rays see the light's surface (off by default in Blender, §1).
    pub visible_camera: bool,
}

impl SceneLight {
    pub fn from_desc(d: &LightDesc) -> Self {
        SceneLight {
            name: d.name.clone(),
            light: Light::from_desc(d),
            cast_shadows: d.cast_shadows,
            emitter: Emitter::from_desc(d),
            visible_camera: d.visible_camera,
        }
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
            LightKind::Point => Light::Point {
                position: d.location,
                intensity: color / (4.0 * PI),
                radius: d.soft_size,
            },
            LightKind::Sun => Light::Sun {
                to_light: -d.direction.normalize(),
                irradiance: color,
            },
            LightKind::Spot { size, blend } => Light::Spot {
                position: d.location,
                direction: d.direction.normalize(),
                intensity: color / (4.0 * PI),
                cos_half_angle: (0.5 * size).cos(),
                blend,
            },
            LightKind::Area { shape, size } => {
                let area = match shape {
                    AreaShape::Square => size.0 * size.0,
                    AreaShape::Rectangle => size.0 * size.1,
                    AreaShape::Disk => PI * size.0 * size.0 / 4.0,
                    AreaShape::Ellipse => PI * size.0 * size.1 / 4.0,
                };
                Light::Area {
                    position: d.location,
                    normal: d.direction.normalize(),
                    // Without Normalize the radiance is P/π, so the emitted power is P·A.
                    power: if d.area_normalize { color } else { color * area },
                    area,
                }
            }
        }
    }

    /// The light arriving at `p`, or `None` when `p` gets nothing (behind an area light,
    /// outside a spot cone).
    pub fn incident(&self, p: Vec3) -> Option<Incident> {
        match *self {
            Light::Point {
                position, intensity, ..
            } => {
                let (wi, d) = toward(position, p)?;
                Some(Incident {
                    wi,
                    distance: d,
                    irradiance: intensity / (d * d),
                })
            }
            Light::Sun { to_light, irradiance } => Some(Incident {
                wi: to_light,
                distance: f32::INFINITY,
                irradiance,
            }),
            Light::Spot {
                position,
                direction,
                intensity,
                cos_half_angle,
                blend,
            } => {
                let (wi, d) = toward(position, p)?;
                let f = spot_falloff(-wi.dot(direction), cos_half_angle, blend);
                (f > 0.0).then(|| Incident {
                    wi,
                    distance: d,
                    irradiance: intensity * f / (d * d),
                })
            }
            Light::Area {
                position,
                normal,
                power,
                ..
            } => {
                let (wi, d) = toward(position, p)?;
                let cos = -wi.dot(normal);
                (cos > 0.0).then(|| Incident {
                    wi,
                    distance: d,
                    irradiance: power * (cos / PI) / (d * d),
                })
            }
        }
    }
}

/// The emitting shape of a light as the path tracer samples it and as BSDF rays hit it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Emitter {
    /// Radius 0: a true point (a delta light). `spot` = (axis, cos half-angle, blend).
    Point {
        position: Vec3,
        intensity: Vec3,
        spot: Option<(Vec3, f32, f32)>,
    },
    /// Radius > 0: uniform radiance `P/(4π²r²)`. With soft falloff (Blender's default) it
    /// acts as a disk facing the shading point (§1: irradiance × d²/(d²+r²)).
    Sphere {
        position: Vec3,
        radius: f32,
        radiance: Vec3,
        soft: bool,
        spot: Option<(Vec3, f32, f32)>,
    },
    /// `cos_max = cos(angle/2)`; 1 makes it a delta direction with irradiance `radiance`.
    Sun {
        to_light: Vec3,
        radiance: Vec3,
        cos_max: f32,
    },
    /// One-sided Lambertian rectangle or ellipse with half-axes `ax`, `ay`, emitting along `normal`.
    Area {
        position: Vec3,
        ax: Vec3,
        ay: Vec3,
        normal: Vec3,
        disk: bool,
        radiance: Vec3,
        area: f32,
    },
}

/// A light sample seen from a shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    pub wi: Vec3,
    pub distance: f32,
    /// Incident radiance, or for delta lights the irradiance on a surface facing `wi`.
    pub radiance: Vec3,
    /// Solid-angle pdf (1 for delta lights).
    pub pdf: f32,
    pub delta: bool,
}

/// What a BSDF ray sees when it reaches a light's surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightHit {
    pub t: f32,
    pub radiance: Vec3,
    /// The pdf [`Emitter::sample`] would have had for this direction.
    pub pdf: f32,
}

impl Emitter {
    pub fn from_desc(d: &LightDesc) -> Emitter {
        let power = d.color * d.power * 2f32.powf(d.exposure);
        let spot = match d.kind {
            LightKind::Spot { size, blend } => Some((d.direction.normalize(), (0.5 * size).cos(), blend)),
            _ => None,
        };
        match d.kind {
            LightKind::Point | LightKind::Spot { .. } if d.soft_size > 0.0 => {
                let r = d.soft_size;
                Emitter::Sphere {
                    position: d.location,
                    radius: r,
                    radiance: power / (4.0 * PI * PI * r * r),
                    soft: d.use_soft_falloff,
                    spot,
                }
            }
            LightKind::Point | LightKind::Spot { .. } => Emitter::Point {
                position: d.location,
                intensity: power / (4.0 * PI),
                spot,
            },
            LightKind::Sun => {
                let half = 0.5 * d.angle.max(0.0);
                let radiance = if half > 0.0 {
                    power / (PI * half.sin().powi(2))
                } else {
                    power
                };
                Emitter::Sun {
                    to_light: -d.direction.normalize(),
                    radiance,
                    cos_max: half.cos(),
                }
            }
            LightKind::Area { shape, size } => {
                let normal = d.direction.normalize();
                let (ux, uy) = match d.matrix {
                    Some(m) => (m.x_axis.truncate(), m.y_axis.truncate()),
                    None => {
                        let f = Frame::from_normal(normal);
                        (f.x, f.y)
                    }
                };
                let sy = if matches!(shape, AreaShape::Square | AreaShape::Disk) {
                    size.0
                } else {
                    size.1
                };
                let (ax, ay) = (ux * (0.5 * size.0), uy * (0.5 * sy));
                let disk = matches!(shape, AreaShape::Disk | AreaShape::Ellipse);
                let full = 4.0 * ax.cross(ay).length();
                let area = if disk { full * PI / 4.0 } else { full };
                // Blender's default Normalize spreads the power over the area (§3); without it
                // the radiance is P/π whatever the size.
                let radiance = if d.area_normalize {
                    power / (PI * area)
                } else {
                    power / PI
                };
                Emitter::Area {
                    position: d.location,
                    ax,
                    ay,
                    normal,
                    disk,
                    radiance,
                    area,
                }
            }
        }
    }

    /// Rough emitted power, for choosing among many lights.
    pub fn power(&self, scene_radius: f32) -> f32 {
        let lum = |c: Vec3| c.element_sum() / 3.0;
        match *self {
            Emitter::Point { intensity, .. } => lum(intensity) * 4.0 * PI,
            Emitter::Sphere { radius, radiance, .. } => lum(radiance) * 4.0 * PI * PI * radius * radius,
            Emitter::Sun { radiance, cos_max, .. } => {
                let solid = if cos_max < 1.0 { 2.0 * PI * (1.0 - cos_max) } else { 1.0 };
                lum(radiance) * solid * PI * scene_radius * scene_radius
            }
            Emitter::Area { radiance, area, .. } => lum(radiance) * PI * area,
        }
    }

    /// Samples light arriving at `p`; `None` when `p` gets nothing from this light.
    pub fn sample(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        match *self {
            Emitter::Point {
                position,
                intensity,
                spot,
            } => {
                let (wi, d) = toward(position, p)?;
                let f = spot.map_or(1.0, |(axis, c, b)| spot_falloff(-wi.dot(axis), c, b));
                (f > 0.0).then(|| LightSample {
                    wi,
                    distance: d,
                    radiance: intensity * (f / (d * d)),
                    pdf: 1.0,
                    delta: true,
                })
            }
            Emitter::Sphere {
                position,
                radius,
                radiance,
                soft,
                spot,
            } => {
                let (to_c, d, f) = sphere_seen_from(position, radius, spot, p)?;
                if f <= 0.0 {
                    return None;
                }
                let frame = Frame::from_normal(to_c);
                let (wi, dist, pdf) = if soft {
                    let q = concentric_disk(u) * radius;
                    let v = position + frame.x * q.x + frame.y * q.y - p;
                    let dist = v.length();
                    let wi = v / dist;
                    (wi, dist, area_to_solid_angle(PI * radius * radius, dist, wi.dot(to_c)))
                } else {
                    let cos_max = (1.0 - (radius / d).powi(2)).max(0.0).sqrt();
                    let wi = frame.to_world(uniform_cone(u, cos_max));
                    (
                        wi,
                        sphere_hit(p, wi, position, radius).unwrap_or(d - radius),
                        uniform_cone_pdf(cos_max),
                    )
                };
                (pdf > 0.0).then(|| LightSample {
                    wi,
                    distance: dist,
                    radiance: radiance * f,
                    pdf,
                    delta: false,
                })
            }
            Emitter::Sun {
                to_light,
                radiance,
                cos_max,
            } => {
                if cos_max >= 1.0 {
                    return Some(LightSample {
                        wi: to_light,
                        distance: f32::INFINITY,
                        radiance,
                        pdf: 1.0,
                        delta: true,
                    });
                }
                let wi = Frame::from_normal(to_light).to_world(uniform_cone(u, cos_max));
                Some(LightSample {
                    wi,
                    distance: f32::INFINITY,
                    radiance,
                    pdf: uniform_cone_pdf(cos_max),
                    delta: false,
                })
            }
            Emitter::Area {
                position,
                ax,
                ay,
                normal,
                disk,
                radiance,
                area,
            } => {
                let q = if disk { concentric_disk(u) } else { 2.0 * u - Vec2::ONE };
                let (wi, dist) = toward(position + ax * q.x + ay * q.y, p)?;
                let pdf = area_to_solid_angle(area, dist, -wi.dot(normal));
                (pdf > 0.0).then_some(LightSample {
                    wi,
                    distance: dist,
                    radiance,
                    pdf,
                    delta: false,
                })
            }
        }
    }

    /// The light's surface along a ray from `o` in direction `dir` (unit), if it is there.
    /// The sun is "hit" by any ray inside its cone; its `t` is infinite.
    pub fn intersect(&self, o: Vec3, dir: Vec3) -> Option<LightHit> {
        match *self {
            Emitter::Point { .. } => None,
            Emitter::Sphere {
                position,
                radius,
                radiance,
                soft,
                spot,
            } => {
                let (to_c, d, f) = sphere_seen_from(position, radius, spot, o)?;
                if soft {
                    // The disk through the centre facing `o`.
                    let cos = dir.dot(to_c);
                    if cos <= 0.0 {
                        return None;
                    }
                    let t = d / cos;
                    let off = o + dir * t - position;
                    (off.length_squared() <= radius * radius && f > 0.0).then(|| LightHit {
                        t,
                        radiance: radiance * f,
                        pdf: area_to_solid_angle(PI * radius * radius, t, cos),
                    })
                } else {
                    let t = sphere_hit(o, dir, position, radius)?;
                    let cos_max = (1.0 - (radius / d).powi(2)).max(0.0).sqrt();
                    (f > 0.0).then(|| LightHit {
                        t,
                        radiance: radiance * f,
                        pdf: uniform_cone_pdf(cos_max),
                    })
                }
            }
            Emitter::Sun {
                to_light,
                radiance,
                cos_max,
            } => (cos_max < 1.0 && dir.dot(to_light) >= cos_max).then(|| LightHit {
                t: f32::INFINITY,
                radiance,
                pdf: uniform_cone_pdf(cos_max),
            }),
            Emitter::Area {
                position,
                ax,
                ay,
                normal,
                disk,
                radiance,
                area,
            } => {
                let cos = -dir.dot(normal);
                if cos <= 0.0 {
                    return None;
                }
                let t = (position - o).dot(normal) / dir.dot(normal);
                if t <= 0.0 {
                    return None;
                }
                let off = o + dir * t - position;
                let (x, y) = (off.dot(ax) / ax.length_squared(), off.dot(ay) / ay.length_squared());
                let inside = if disk {
                    x * x + y * y <= 1.0
                } else {
                    x.abs() <= 1.0 && y.abs() <= 1.0
                };
                inside.then(|| LightHit {
                    t,
                    radiance,
                    pdf: area_to_solid_angle(area, t, cos),
                })
            }
        }
    }
}

/// Distance along a unit ray from `o` to a sphere it starts outside of.
fn sphere_hit(o: Vec3, dir: Vec3, c: Vec3, r: f32) -> Option<f32> {
    let oc = o - c;
    let b = oc.dot(dir);
    let disc = b * b - (oc.length_squared() - r * r);
    if disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t > 0.0).then_some(t)
}

/// A sphere light seen from `p`: the unit direction to its centre, the distance, and the
/// spot falloff in that direction; `None` from inside the sphere.
fn sphere_seen_from(position: Vec3, radius: f32, spot: Option<(Vec3, f32, f32)>, p: Vec3) -> Option<(Vec3, f32, f32)> {
    let (to_c, d) = toward(position, p)?;
    if d <= radius {
        return None;
    }
    let f = spot.map_or(1.0, |(axis, c, b)| spot_falloff(-to_c.dot(axis), c, b));
    Some((to_c, d, f))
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
            area_normalize: true,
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
        let spot = Light::from_desc(&desc(
            LightKind::Spot {
                size: 60f32.to_radians(),
                blend: 0.5,
            },
            100.0,
        ));
        // on the axis: same as a point light of the same power
        assert!((spot.incident(Vec3::ZERO).unwrap().irradiance.x / PI - 0.63326).abs() < 1e-4);
        // outside the cone: nothing
        assert!(spot.incident(Vec3::new(5.0, 0.0, 0.0)).is_none());
        assert_eq!(spot_falloff(0.5, 0.6, 0.2), 0.0);
        assert_eq!(spot_falloff(0.99, 0.6, 0.0), 1.0);
    }

    #[test]
    fn area_light_is_one_sided() {
        let a = Light::from_desc(&desc(
            LightKind::Area {
                shape: AreaShape::Square,
                size: (1.0, 1.0),
            },
            100.0,
        ));
        assert!(a.incident(Vec3::ZERO).is_some());
        assert!(a.incident(Vec3::new(0.0, 0.0, 4.0)).is_none());
    }

    /// Conventions doc §3: a 2x2 square of 100 W has radiance P/(πA) = 7.95775 with
    /// Normalize, P/π = 31.831 without.
    #[test]
    fn area_light_radiance_with_and_without_normalize() {
        let square = LightKind::Area {
            shape: AreaShape::Square,
            size: (2.0, 2.0),
        };
        for (normalize, expected) in [(true, 100.0 / (PI * 4.0)), (false, 100.0 / PI)] {
            let d = LightDesc {
                area_normalize: normalize,
                ..desc(square.clone(), 100.0)
            };
            // The light sits at z = 2 pointing down: look up at it from the origin.
            let hit = Emitter::from_desc(&d)
                .intersect(Vec3::ZERO, Vec3::Z)
                .expect("the ray meets the light");
            assert!(
                (hit.radiance.x - expected).abs() < 1e-3 * expected,
                "{normalize}: {}",
                hit.radiance.x
            );
        }
    }
}

//! Lights in Blender's units (conventions doc §1-3). Whitted shading sees every light as a
//! point or a direction; the soft versions (sphere, disk, area sampling) belong to the path
//! tracer. [`emissive`] makes emissive objects and meshes lights too, and [`pick`] chooses the
//! light that next-event estimation samples at a vertex.

pub mod emissive;
pub mod pick;
pub mod world;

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
    #[inline]
    pub fn incident(&self, p: Vec3) -> Option<Incident> {
        let r = self.incident_lanes::<1>(&[[p.x], [p.y], [p.z]]);
        let at = |a: &[[f32; 1]; 3]| Vec3::new(a[0][0], a[1][0], a[2][0]);
        r.lit[0].then_some(Incident {
            wi: at(&r.wi),
            distance: r.distance[0],
            irradiance: at(&r.irradiance),
        })
    }

    /// [`Light::incident`] at `L` points at once, as component arrays, computed without
    /// branches (what an unlit lane holds is meaningless). The light's kind is matched once
    /// and each arm is a straight loop over the lanes, written component by component:
    /// with a `Vec3` per lane the compiler vectorised the three components of one lane
    /// instead of the lanes, and left the divisions scalar.
    #[inline]
    pub fn incident_lanes<const L: usize>(&self, p: &[[f32; L]; 3]) -> IncidentLanes<L> {
        let mut r = IncidentLanes::default();
        self.incident_lanes_into(p, &mut r);
        r
    }

    /// [`Light::incident_lanes`] written over every field of `r`, for callers that keep the
    /// lanes in a buffer of their own (a fresh one is zeroed first).
    #[inline]
    #[allow(clippy::needless_range_loop)] // lane `i` of several arrays at once
    pub fn incident_lanes_into<const L: usize>(&self, p: &[[f32; L]; 3], r: &mut IncidentLanes<L>) {
        // Each lane's irradiance on a surface facing the light is `power × scale[i]`.
        let (power, scale) = match *self {
            Light::Sun { to_light, irradiance } => {
                for k in 0..3 {
                    r.wi[k] = [to_light[k]; L];
                    r.irradiance[k] = [irradiance[k]; L];
                }
                r.distance = [f32::INFINITY; L];
                r.lit = [true; L];
                return;
            }
            Light::Point {
                position, intensity, ..
            } => {
                let inv_d = toward_lanes(position, p, r);
                let mut scale = [0.0; L];
                for i in 0..L {
                    scale[i] = inv_d[i] * inv_d[i];
                    r.lit[i] = r.distance[i] > 0.0;
                }
                (intensity, scale)
            }
            Light::Spot {
                position,
                direction,
                intensity,
                cos_half_angle,
                blend,
            } => {
                let inv_d = toward_lanes(position, p, r);
                let mut scale = [0.0; L];
                for i in 0..L {
                    let f = spot_falloff(-lane_dot(&r.wi, i, direction), cos_half_angle, blend);
                    scale[i] = f * inv_d[i] * inv_d[i];
                    r.lit[i] = r.distance[i] > 0.0 && f > 0.0;
                }
                (intensity, scale)
            }
            Light::Area {
                position,
                normal,
                power,
                ..
            } => {
                let inv_d = toward_lanes(position, p, r);
                let mut scale = [0.0; L];
                for i in 0..L {
                    let cos = -lane_dot(&r.wi, i, normal);
                    scale[i] = cos / PI * inv_d[i] * inv_d[i];
                    r.lit[i] = r.distance[i] > 0.0 && cos > 0.0;
                }
                (power, scale)
            }
        };
        for k in 0..3 {
            for i in 0..L {
                r.irradiance[k][i] = power[k] * scale[i];
            }
        }
    }
}

/// The dot product of lane `i` of the component arrays `a` with `v`.
#[inline(always)]
fn lane_dot<const L: usize>(a: &[[f32; L]; 3], i: usize, v: Vec3) -> f32 {
    a[0][i] * v.x + a[1][i] * v.y + a[2][i] * v.z
}

/// Fills `r.wi` and `r.distance` with the unit directions from the points `p` to `light`
/// and their distances, and returns the distances' reciprocals: one division for all three
/// (in the vectorised light loop each division is a long step of the chain it waits on).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn toward_lanes<const L: usize>(light: Vec3, p: &[[f32; L]; 3], r: &mut IncidentLanes<L>) -> [f32; L] {
    let mut inv_d = [0.0; L];
    for i in 0..L {
        let v = [light.x - p[0][i], light.y - p[1][i], light.z - p[2][i]];
        let d = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        inv_d[i] = 1.0 / d;
        r.distance[i] = d;
        for k in 0..3 {
            r.wi[k][i] = v[k] * inv_d[i];
        }
    }
    inv_d
}

/// [`Light::incident`] of `L` points: lane `i` of each array is point `i`'s value, and
/// `lit[i]` says whether it gets any light (the other values of an unlit lane are
/// meaningless).
#[derive(Clone, Copy, Debug)]
pub struct IncidentLanes<const L: usize> {
    pub wi: [[f32; L]; 3],
    pub distance: [f32; L],
    pub irradiance: [[f32; L]; 3],
    pub lit: [bool; L],
}

impl<const L: usize> Default for IncidentLanes<L> {
    fn default() -> Self {
        IncidentLanes {
            wi: [[0.0; L]; 3],
            distance: [0.0; L],
            irradiance: [[0.0; L]; 3],
            lit: [false; L],
        }
    }
}

/// A spot light's cone: where its light goes, and Blender's smoothstep edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spot {
    /// The unit direction the spot points along.
    pub axis: Vec3,
    /// The cosine of half the cone's angle.
    pub cos_half_angle: f32,
    /// Blender's Spot Blend: the soft share of the cone's edge.
    pub blend: f32,
}

/// The emitting shape of a light as the path tracer samples it and as BSDF rays hit it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Emitter {
    /// Radius 0: a true point (a delta light).
    Point {
        position: Vec3,
        intensity: Vec3,
        spot: Option<Spot>,
    },
    /// Radius > 0: uniform radiance `P/(4π²r²)`. With soft falloff (Blender's default) it
    /// acts as a disk facing the shading point (§1: irradiance × d²/(d²+r²)).
    Sphere {
        position: Vec3,
        radius: f32,
        radiance: Vec3,
        soft: bool,
        spot: Option<Spot>,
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

/// [`Emitter::importance`] of a point light (with its cone, if a spot).
#[inline(always)]
fn point_importance(position: Vec3, intensity: Vec3, spot: Option<Spot>, p: Vec3, n: Option<Vec3>) -> f32 {
    // `cos θ / d²` as `(n·v) / d³` of the unnormalised `v`, and the direction only for a
    // spot: each vertex weighs every light, and the normalisation's division was one more
    // step of the chain it waited on. No early return at the light itself, a select at
    // the end: a branch kept the lanes' loop over this from vectorising.
    let v = position - p;
    let d2 = v.length_squared();
    let d = d2.sqrt();
    let f = match spot {
        None => 1.0,
        Some(_) => spot_factor(spot, v / d),
    };
    let cos_d = match n {
        None => d,
        Some(n) => clamp_to_distance(n.dot(v), d),
    };
    let w = (intensity.element_sum() / 3.0) * f * cos_d / (d2 * d);
    if d2 <= 0.0 {
        0.0
    } else {
        w
    }
}

/// `x.clamp(0.0, d)` without `clamp`'s assertion, which panics when `d` is NaN (a NaN
/// hit point) and keeps a loop of lanes from vectorising.
#[inline(always)]
fn clamp_to_distance(x: f32, d: f32) -> f32 {
    let x = if x < 0.0 { 0.0 } else { x };
    if x > d {
        d
    } else {
        x
    }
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
            LightKind::Spot { size, blend } => Some(Spot {
                axis: d.direction.normalize(),
                cos_half_angle: (0.5 * size).cos(),
                blend,
            }),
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

    /// How much light this emitter can bring to a shading point at `p` with normal `n`
    /// (`None` when the surface also transmits, so both sides count): an estimate of the
    /// unoccluded irradiance, used to choose which light to sample there, as the leaves of
    /// Cycles' light tree do. The angle terms are bounded over the emitter's extent, so it
    /// is 0 only where the light cannot contribute at all (behind the surface, outside a
    /// spot cone, on the back of an area light); choosing by it is therefore unbiased.
    /// [`Emitter::importance`] at `LANES`-many points `p` with normals `n`, into `out`.
    /// The same bits; for a point light without a cone the loop vectorises.
    #[allow(clippy::needless_range_loop)] // lane `i` of several arrays at once
    pub fn importance_lanes<const L: usize>(&self, p: &[[f32; L]; 3], n: &[[f32; L]; 3], out: &mut [f32; L]) {
        let at = |a: &[[f32; L]; 3], i: usize| Vec3::new(a[0][i], a[1][i], a[2][i]);
        let mut r = [0.0; L];
        match *self {
            Emitter::Point {
                position,
                intensity,
                spot: None,
            } => {
                for i in 0..L {
                    r[i] = point_importance(position, intensity, None, at(p, i), Some(at(n, i)));
                }
            }
            _ => {
                for i in 0..L {
                    r[i] = self.importance(at(p, i), Some(at(n, i)));
                }
            }
        }
        *out = r;
    }

    pub fn importance(&self, p: Vec3, n: Option<Vec3>) -> f32 {
        let lum = |c: Vec3| c.element_sum() / 3.0;
        // cos of the angle between `n` and the cone of directions within `spread` (the
        // emitter's angular radius, as a sine) around `wi`.
        let facing = |wi: Vec3, sin_spread: f32| match n {
            None => 1.0,
            Some(n) => cos_within(n.dot(wi), sin_spread),
        };
        match *self {
            Emitter::Point {
                position,
                intensity,
                spot,
            } => point_importance(position, intensity, spot, p, n),
            Emitter::Sphere {
                position,
                radius,
                radiance,
                spot,
                ..
            } => {
                // None inside the light, which sends nothing inwards.
                let Some((wi, d, f)) = sphere_seen_from(position, radius, spot, p) else {
                    return 0.0;
                };
                lum(radiance) * PI * radius * radius * f * facing(wi, radius / d) / (d * d + radius * radius)
            }
            Emitter::Sun {
                to_light,
                radiance,
                cos_max,
            } => {
                let (solid, sin_spread) = if cos_max < 1.0 {
                    (2.0 * PI * (1.0 - cos_max), (1.0 - cos_max * cos_max).max(0.0).sqrt())
                } else {
                    (1.0, 0.0)
                };
                lum(radiance) * solid * facing(to_light, sin_spread)
            }
            Emitter::Area {
                position,
                ax,
                ay,
                normal,
                radiance,
                area,
                ..
            } => {
                let v = p - position;
                // Every point of the (planar) light sees `p` on the same side.
                if v.dot(normal) <= 0.0 {
                    return 0.0;
                }
                let d2 = v.length_squared();
                let d = d2.sqrt();
                let r = (ax.length_squared() + ay.length_squared()).sqrt();
                let sin_spread = (r / d).min(1.0);
                let emit = cos_within(v.dot(normal) / d, sin_spread);
                lum(radiance) * area * emit * facing(-v / d, sin_spread) / (d2 + r * r)
            }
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
                let f = spot_factor(spot, wi);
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
                let sphere = SphereSeen::from(position, radius, spot, p)?;
                sphere.sample(position, radius, radiance, soft, p, u)
            }
            Emitter::Sun {
                to_light,
                radiance,
                cos_max,
            } => Some(sun_sample(to_light, radiance, cos_max, u)),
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

    /// Whether any ray can meet the light ([`Emitter::intersect`]): all but a point of
    /// radius 0.
    pub fn can_be_hit(&self) -> bool {
        !matches!(self, Emitter::Point { .. })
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

/// A sphere light as a shading point sees it, when it lies outside: the unit direction to
/// its centre, the distance and the spot falloff that way (positive).
struct SphereSeen {
    to_c: Vec3,
    d: f32,
    f: f32,
}

impl SphereSeen {
    fn from(position: Vec3, radius: f32, spot: Option<Spot>, p: Vec3) -> Option<SphereSeen> {
        let (to_c, d, f) = sphere_seen_from(position, radius, spot, p)?;
        (f > 0.0).then_some(SphereSeen { to_c, d, f })
    }

    /// A sample of the sphere: of the disk facing `p` with soft falloff (Blender's
    /// default), else of the cone it subtends.
    #[inline]
    fn sample(&self, position: Vec3, radius: f32, radiance: Vec3, soft: bool, p: Vec3, u: Vec2) -> Option<LightSample> {
        let SphereSeen { to_c, d, f } = *self;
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
}

/// A sample of the sun: its direction when it is a delta light (`cos_max` 1), else a
/// direction in its cone.
#[inline]
fn sun_sample(to_light: Vec3, radiance: Vec3, cos_max: f32, u: Vec2) -> LightSample {
    if cos_max >= 1.0 {
        return LightSample {
            wi: to_light,
            distance: f32::INFINITY,
            radiance,
            pdf: 1.0,
            delta: true,
        };
    }
    LightSample {
        wi: Frame::from_normal(to_light).to_world(uniform_cone(u, cos_max)),
        distance: f32::INFINITY,
        radiance,
        pdf: uniform_cone_pdf(cos_max),
        delta: false,
    }
}

/// A sphere light seen from `p`: the unit direction to its centre, the distance, and the
/// spot falloff in that direction; `None` from inside the sphere.
fn sphere_seen_from(position: Vec3, radius: f32, spot: Option<Spot>, p: Vec3) -> Option<(Vec3, f32, f32)> {
    let (to_c, d) = toward(position, p)?;
    if d <= radius {
        return None;
    }
    let f = spot_factor(spot, to_c);
    Some((to_c, d, f))
}

/// The largest cosine between a unit normal and any direction within the angular radius
/// `asin(sin_spread)` of a direction at cosine `cos` to it (clamped at 0).
pub(crate) fn cos_within(cos: f32, sin_spread: f32) -> f32 {
    if sin_spread >= 1.0 {
        return 1.0;
    }
    let cos = cos.clamp(-1.0, 1.0);
    // A point (no spread), as for every point light: the same value without the roots.
    if sin_spread <= 0.0 {
        return cos.max(0.0);
    }
    cone_bound(cos, sin_spread)
}

/// [`cos_within`] for `cos` in [-1, 1] and `sin_spread` below 1, by the cone formula.
fn cone_bound(cos: f32, sin_spread: f32) -> f32 {
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let cos_spread = (1.0 - sin_spread * sin_spread).max(0.0).sqrt();
    // cos(θ − θs) when θ > θs, else 1 (the cone contains the normal).
    if cos >= cos_spread {
        1.0
    } else {
        (cos * cos_spread + sin * sin_spread).max(0.0)
    }
}

/// The unit direction from `p` to `light` and the distance, unless they coincide.
fn toward(light: Vec3, p: Vec3) -> Option<(Vec3, f32)> {
    let v = light - p;
    let d = v.length();
    (d > 0.0).then_some((v / d, d))
}

/// The spot cone's falloff for light leaving towards `-wi` (`wi` points from the shading
/// point to the light); 1 without a cone.
#[inline]
fn spot_factor(spot: Option<Spot>, wi: Vec3) -> f32 {
    spot.map_or(1.0, |s| spot_falloff(-wi.dot(s.axis), s.cos_half_angle, s.blend))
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

    /// Importance may be 0 only where the light cannot contribute: every light sample seen
    /// from such a point is below the surface (or carries nothing). Checked for each light
    /// type from random points and normals around it.
    #[test]
    fn importance_is_zero_only_where_no_light_arrives() {
        let mut rng = crate::sampling::sampler::Rng::for_sample(1, 2, 3, 4);
        let mut lights = Vec::new();
        for soft in [0.0, 0.3] {
            let mut point = desc(LightKind::Point, 50.0);
            point.soft_size = soft;
            lights.push(point);
            let mut spot = desc(LightKind::Spot { size: 1.0, blend: 0.2 }, 50.0);
            spot.soft_size = soft;
            lights.push(spot);
        }
        let mut sun = desc(LightKind::Sun, 3.0);
        sun.angle = 0.3;
        lights.push(sun);
        for shape in [AreaShape::Rectangle, AreaShape::Disk] {
            lights.push(desc(
                LightKind::Area {
                    shape,
                    size: (1.5, 0.5),
                },
                50.0,
            ));
        }
        let (mut zeros, mut positives) = (0, 0);
        for d in &lights {
            let e = Emitter::from_desc(d);
            for _ in 0..2000 {
                let p = (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - Vec3::splat(0.5)) * 6.0;
                let n = crate::sampling::uniform_sphere(rng.next_2d());
                let imp = e.importance(p, Some(n));
                assert!(imp >= 0.0 && imp.is_finite(), "{d:?} at {p}: {imp}");
                assert!(e.importance(p, None) >= imp);
                if imp > 0.0 {
                    positives += 1;
                    continue;
                }
                zeros += 1;
                for _ in 0..64 {
                    if let Some(ls) = e.sample(p, rng.next_2d()) {
                        let arrives = ls.radiance.max_element() > 0.0 && ls.wi.dot(n) > 0.0;
                        assert!(
                            !arrives,
                            "{:?}: importance 0 at {p} (n {n}) but light arrives along {}",
                            d.kind, ls.wi
                        );
                    }
                }
            }
        }
        // Both cases really occur.
        assert!(zeros > 1000 && positives > 1000, "{zeros} {positives}");
    }

    /// Without spread the cosine is the clamped cosine itself, bit for bit what the cone
    /// formula gives there; with spread the cone can only raise it.
    #[test]
    fn cos_within_a_point_is_the_clamped_cosine() {
        for i in 0..=2000 {
            let c = -1.1 + 2.2 * i as f32 / 2000.0;
            let cone = cone_bound(c.clamp(-1.0, 1.0), 0.0);
            assert_eq!(cos_within(c, 0.0).to_bits(), cone.to_bits(), "cos {c}");
            assert!(cos_within(c, 0.2) >= cos_within(c, 0.0));
        }
    }

    /// A closer light of the same power is more important; a point light's importance is
    /// its irradiance on the surface.
    #[test]
    fn importance_of_a_point_light_is_its_irradiance() {
        let e = Emitter::from_desc(&desc(LightKind::Point, 100.0));
        let up = Some(Vec3::Z);
        let at = |z: f32| e.importance(Vec3::new(0.0, 0.0, z), up);
        // 100 W / 4π sr at 1 m: 7.958 W/m².
        assert!((at(1.0) - 100.0 / (4.0 * PI)).abs() < 1e-3, "{}", at(1.0));
        assert!((at(1.0) / at(0.0) - 4.0).abs() < 1e-4);
        assert_eq!(e.importance(Vec3::new(0.0, 0.0, 1.0), Some(-Vec3::Z)), 0.0);
    }

    /// The lanes weigh a point light as the one-point form does, bit for bit, at the
    /// light itself too; and a NaN point (a degenerate hit) gives NaN, not a positive
    /// weight and not a panic, in either form.
    #[test]
    fn point_importance_lanes_match_and_survive_nan() {
        let e = Emitter::from_desc(&desc(LightKind::Point, 100.0));
        let points = [
            Vec3::new(0.3, -0.2, 0.5),
            Vec3::new(0.0, 0.0, 2.0),
            Vec3::new(-4.0, 7.0, 2.5),
            Vec3::new(1.0, 1.0, 1.0) * 1e-3,
            Vec3::splat(f32::NAN),
        ];
        let normals = [Vec3::Z, -Vec3::Z, Vec3::new(0.6, 0.0, 0.8), Vec3::X, Vec3::Z];
        let lanes = |v: &[Vec3]| [0, 1, 2].map(|k| std::array::from_fn::<f32, 5, _>(|i| v[i][k]));
        let mut out = [0.0; 5];
        e.importance_lanes(&lanes(&points), &lanes(&normals), &mut out);
        for i in 0..5 {
            let one = e.importance(points[i], Some(normals[i]));
            assert_eq!(out[i].to_bits(), one.to_bits(), "point {i}");
        }
        assert!(out[4].is_nan() || out[4] == 0.0, "{}", out[4]);
    }
}

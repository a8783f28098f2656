//! Cycles' Voronoi Texture (`svm/voronoi.h`): F1, F2, Smooth F1, Distance to Edge and
//! N-Sphere Radius in one to four dimensions, under four distance metrics, with its fractal
//! octaves. One dimension hashes float cells with lookup3; two to four hash integer cells
//! with PCG, as Cycles does.

use glam::{Vec3, Vec4};

use super::hash;
use super::noise::lerp;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    F1,
    F2,
    SmoothF1,
    DistanceToEdge,
    NSphereRadius,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    Euclidean,
    Manhattan,
    Chebychev,
    Minkowski,
}

/// The node's inputs (clamped as Cycles clamps them by [`voronoi`]) and its settings.
#[derive(Clone, Copy, Debug)]
pub struct Params {
    pub feature: Feature,
    pub metric: Metric,
    pub normalize: bool,
    pub scale: f32,
    pub detail: f32,
    pub roughness: f32,
    pub lacunarity: f32,
    pub smoothness: f32,
    pub exponent: f32,
    pub randomness: f32,
    pub max_distance: f32,
}

/// One octave's (or the fractal sum's) Distance, Color and Position (x, y, z, w).
#[derive(Clone, Copy, Debug, Default)]
struct Octave {
    distance: f32,
    color: Vec3,
    position: Vec4,
}

/// The node's outputs: Distance, Color, Position, W, Radius.
pub type Outputs = (f32, Vec3, Vec3, f32, f32);

/// `svm_node_tex_voronoi`: the texture of `dims` dimensions at `coord` and `w` (unscaled).
pub fn voronoi(dims: u8, mut p: Params, coord: Vec3, w: f32) -> Outputs {
    p.detail = p.detail.clamp(0.0, 15.0);
    p.roughness = p.roughness.clamp(0.0, 1.0);
    p.randomness = p.randomness.clamp(0.0, 1.0);
    p.smoothness = (p.smoothness / 2.0).clamp(0.0, 0.5);
    let (c, w) = (coord * p.scale, w * p.scale);
    let (c2, c3, c4) = ([c.x, c.y], [c.x, c.y, c.z], [c.x, c.y, c.z, w]);
    match p.feature {
        Feature::DistanceToEdge => {
            p.max_distance = 0.5 + 0.5 * p.randomness;
            let d = match dims {
                1 => fractal_edge(&p, |s| edge_1d(&p, w * s)),
                2 => fractal_edge(&p, |s| edge(&p, c2.map(|v| v * s))),
                4 => fractal_edge(&p, |s| edge(&p, c4.map(|v| v * s))),
                _ => fractal_edge(&p, |s| edge(&p, c3.map(|v| v * s))),
            };
            (d, Vec3::ZERO, Vec3::ZERO, 0.0, 0.0)
        }
        Feature::NSphereRadius => {
            let r = match dims {
                1 => n_sphere_radius_1d(&p, w),
                2 => n_sphere_radius(&p, c2),
                4 => n_sphere_radius(&p, c4),
                _ => n_sphere_radius(&p, c3),
            };
            (0.0, Vec3::ZERO, Vec3::ZERO, 0.0, r)
        }
        _ => {
            let f2 = if p.feature == Feature::F2 { 2.0 } else { 1.0 };
            let r = 0.5 + 0.5 * p.randomness;
            p.max_distance = f2
                * match dims {
                    1 => r,
                    2 => metric(&p, [0.0; 2], [r; 2]),
                    4 => metric(&p, [0.0; 4], [r; 4]),
                    _ => metric(&p, [0.0; 3], [r; 3]),
                };
            let o = match dims {
                1 => fractal(&p, |s| octave_1d(&p, w * s)),
                2 => fractal(&p, |s| octave(&p, c2.map(|v| v * s))),
                4 => fractal(&p, |s| octave(&p, c4.map(|v| v * s))),
                _ => fractal(&p, |s| octave(&p, c3.map(|v| v * s))),
            };
            (o.distance, o.color, o.position.truncate(), o.position.w, 0.0)
        }
    }
}

/// `fractal_voronoi_x_fx`: octaves of F1, F2 or Smooth F1 (`at(scale)` is the octave at
/// the coordinates times `scale`), summed like fBM noise with some sums made lerps.
fn fractal(p: &Params, at: impl Fn(f32) -> Octave) -> Octave {
    let (mut amplitude, mut max_amplitude, mut scale) = (1.0f32, 0.0f32, 1.0f32);
    let mut out = Octave::default();
    let zero_input = p.detail == 0.0 || p.roughness == 0.0;
    let mut i = 0;
    while i as f32 <= p.detail.ceil() {
        let o = at(scale);
        if zero_input {
            max_amplitude = 1.0;
            out = o;
            break;
        }
        if i as f32 <= p.detail {
            max_amplitude += amplitude;
            out.distance += o.distance * amplitude;
            out.color += o.color * amplitude;
            out.position = out.position.lerp(o.position / scale, amplitude);
            scale *= p.lacunarity;
            amplitude *= p.roughness;
        } else {
            let remainder = p.detail - p.detail.floor();
            if remainder != 0.0 {
                max_amplitude = lerp(max_amplitude, max_amplitude + amplitude, remainder);
                out.distance = lerp(out.distance, out.distance + o.distance * amplitude, remainder);
                out.color = out.color.lerp(out.color + o.color * amplitude, remainder);
                let to = out.position.lerp(o.position / scale, amplitude);
                out.position = out.position.lerp(to, remainder);
            }
        }
        i += 1;
    }
    if p.normalize {
        out.distance /= max_amplitude * p.max_distance;
        out.color /= max_amplitude;
    }
    out.position = if p.scale != 0.0 {
        out.position / p.scale
    } else {
        Vec4::ZERO
    };
    out
}

/// `fractal_voronoi_distance_to_edge`.
fn fractal_edge(p: &Params, at: impl Fn(f32) -> f32) -> f32 {
    let (mut amplitude, mut max_amplitude, mut scale) = (1.0f32, p.max_distance, 1.0f32);
    let mut distance = 8.0f32;
    let zero_input = p.detail == 0.0 || p.roughness == 0.0;
    let mut i = 0;
    while i as f32 <= p.detail.ceil() {
        let d = at(scale);
        if zero_input {
            distance = d;
            break;
        }
        if i as f32 <= p.detail {
            max_amplitude = lerp(max_amplitude, p.max_distance / scale, amplitude);
            distance = lerp(distance, distance.min(d / scale), amplitude);
            scale *= p.lacunarity;
            amplitude *= p.roughness;
        } else {
            let remainder = p.detail - p.detail.floor();
            if remainder != 0.0 {
                let lerp_amplitude = lerp(max_amplitude, p.max_distance / scale, amplitude);
                max_amplitude = lerp(max_amplitude, lerp_amplitude, remainder);
                let lerp_distance = lerp(distance, distance.min(d / scale), amplitude);
                distance = lerp(distance, distance.min(lerp_distance), remainder);
            }
        }
        i += 1;
    }
    if p.normalize {
        distance /= max_amplitude;
    }
    distance
}

// ---- One dimension ----

fn cell_1d(p: &Params, cell: f32, offset: f32) -> f32 {
    offset + hash::float_to_float(cell + offset) * p.randomness
}

/// F1, F2 or Smooth F1 in one dimension (the metric is always the absolute difference).
fn octave_1d(p: &Params, coord: f32) -> Octave {
    let cell = coord.floor();
    let local = coord - cell;
    let position = |x: f32| Vec4::new(0.0, 0.0, 0.0, x + cell);
    if p.feature == Feature::SmoothF1 && p.smoothness != 0.0 {
        let mut s = Smooth::default();
        for i in -2..=2 {
            let offset = i as f32;
            let point = cell_1d(p, cell, offset);
            let color = hash::float_to_float3(cell + offset);
            s.add(
                p.smoothness,
                (point - local).abs(),
                color,
                Vec4::new(0.0, 0.0, 0.0, point),
            );
        }
        return Octave {
            distance: s.distance,
            color: s.color,
            position: Vec4::new(0.0, 0.0, 0.0, cell + s.position.w),
        };
    }
    let mut near = Nearest::default();
    for i in -1..=1 {
        let offset = i as f32;
        let point = cell_1d(p, cell, offset);
        near.add((point - local).abs(), [offset], [point]);
    }
    let (distance, [offset], [point]) = if p.feature == Feature::F2 {
        near.second
    } else {
        near.first
    };
    Octave {
        distance,
        color: hash::float_to_float3(cell + offset),
        position: position(point),
    }
}

fn edge_1d(p: &Params, coord: f32) -> f32 {
    let cell = coord.floor();
    let local = coord - cell;
    let mid = hash::float_to_float(cell) * p.randomness;
    let left = -1.0 + hash::float_to_float(cell - 1.0) * p.randomness;
    let right = 1.0 + hash::float_to_float(cell + 1.0) * p.randomness;
    let to_left = ((mid + left) / 2.0 - local).abs();
    let to_right = ((mid + right) / 2.0 - local).abs();
    to_left.min(to_right)
}

fn n_sphere_radius_1d(p: &Params, coord: f32) -> f32 {
    let cell = coord.floor();
    let local = coord - cell;
    let (mut closest, mut closest_offset, mut min) = (0.0f32, 0.0f32, f32::MAX);
    for i in -1..=1 {
        let offset = i as f32;
        let point = cell_1d(p, cell, offset);
        let d = (point - local).abs();
        if d < min {
            (min, closest, closest_offset) = (d, point, offset);
        }
    }
    let (mut min, mut to_closest) = (f32::MAX, 0.0f32);
    for i in [-1, 1] {
        let offset = i as f32 + closest_offset;
        let point = cell_1d(p, cell, offset);
        let d = (closest - point).abs();
        if d < min {
            (min, to_closest) = (d, point);
        }
    }
    (to_closest - closest).abs() / 2.0
}

// ---- Two to four dimensions, on arrays of N floats ----

/// The F1 and F2 candidates seen so far: distance, cell offset, point.
struct Nearest<const N: usize> {
    first: (f32, [f32; N], [f32; N]),
    second: (f32, [f32; N], [f32; N]),
}

impl<const N: usize> Default for Nearest<N> {
    fn default() -> Self {
        Nearest {
            first: (f32::MAX, [0.0; N], [0.0; N]),
            second: (f32::MAX, [0.0; N], [0.0; N]),
        }
    }
}

impl<const N: usize> Nearest<N> {
    fn add(&mut self, d: f32, offset: [f32; N], point: [f32; N]) {
        if d < self.first.0 {
            self.second = self.first;
            self.first = (d, offset, point);
        } else if d < self.second.0 {
            self.second = (d, offset, point);
        }
    }
}

/// Smooth F1's running blend of the cells' distances, colours and points.
struct Smooth {
    h: f32,
    distance: f32,
    color: Vec3,
    position: Vec4,
}

impl Default for Smooth {
    fn default() -> Self {
        Smooth {
            h: -1.0,
            distance: 0.0,
            color: Vec3::ZERO,
            position: Vec4::ZERO,
        }
    }
}

impl Smooth {
    fn add(&mut self, smoothness: f32, d: f32, color: Vec3, point: Vec4) {
        self.h = if self.h == -1.0 {
            1.0
        } else {
            smoothstep(0.5 + 0.5 * (self.distance - d) / smoothness)
        };
        let h = self.h;
        let mut correction = smoothness * h * (1.0 - h);
        self.distance = lerp(self.distance, d, h) - correction;
        correction /= 1.0 + 3.0 * smoothness;
        self.color = self.color.lerp(color, h) - Vec3::splat(correction);
        self.position = self.position.lerp(point, h) - Vec4::splat(correction);
    }
}

/// Cycles' `smoothstep(0, 1, x)`.
fn smoothstep(x: f32) -> f32 {
    if x < 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else {
        (3.0 - 2.0 * x) * (x * x)
    }
}

/// A cell's point in [0, 1]^N before the randomness (`hash_int*_to_float*`).
#[inline]
fn cell_hash<const N: usize>(c: [i32; N]) -> [f32; N] {
    let mut h = [0i32; 4];
    match N {
        2 => h[..2].copy_from_slice(&hash::pcg2([c[0], c[1]])),
        3 => h[..3].copy_from_slice(&hash::pcg3([c[0], c[1], c[2]])),
        _ => h = hash::pcg4([c[0], c[1], c[2], c[3]]),
    }
    let h = hash::pcg_unit(h);
    std::array::from_fn(|i| h[i])
}

/// A cell's colour (`hash_int*_to_float3`; two dimensions hash (x, y, 0)).
fn cell_color<const N: usize>(c: [i32; N]) -> Vec3 {
    let h = match N {
        2 => hash::pcg_unit(hash::pcg3([c[0], c[1], 0])),
        3 => hash::pcg_unit(hash::pcg3([c[0], c[1], c[2]])),
        _ => {
            let h = hash::pcg_unit(hash::pcg4([c[0], c[1], c[2], c[3]]));
            [h[0], h[1], h[2]]
        }
    };
    Vec3::from_array(h)
}

fn as_vec4<const N: usize>(a: [f32; N]) -> Vec4 {
    let mut v = [0.0; 4];
    v[..N].copy_from_slice(&a);
    Vec4::from_array(v)
}

/// The cell offsets of a (2r+1)^N window, x fastest, as Cycles' nested loops.
fn window<const N: usize>(r: i32) -> impl Iterator<Item = [i32; N]> {
    let side = 2 * r + 1;
    (0..side.pow(N as u32)).map(move |k| std::array::from_fn(|d| (k / side.pow(d as u32)) % side - r))
}

/// The cell a point is in (as integers, for the hashes, and floats) and the point's
/// position in it.
struct Cells<const N: usize> {
    cell: [i32; N],
    cell_f: [f32; N],
    local: [f32; N],
}

impl<const N: usize> Cells<N> {
    fn new(coord: [f32; N]) -> Self {
        let cell_f = coord.map(f32::floor);
        Cells {
            cell: cell_f.map(|c| c as i32),
            cell_f,
            local: std::array::from_fn(|i| coord[i] - cell_f[i]),
        }
    }

    fn at(&self, offset: [i32; N]) -> [i32; N] {
        std::array::from_fn(|i| self.cell[i].wrapping_add(offset[i]))
    }

    /// The point of the cell at `offset` from this one, relative to this one.
    fn point(&self, p: &Params, offset: [i32; N]) -> [f32; N] {
        let h = cell_hash(self.at(offset));
        std::array::from_fn(|i| offset[i] as f32 + h[i] * p.randomness)
    }
}

/// `voronoi_distance` (`bound`: its cheaper stand-in that orders distances the same).
fn distance_by<const N: usize>(p: &Params, a: [f32; N], b: [f32; N], bound: bool) -> f32 {
    let d: [f32; N] = std::array::from_fn(|i| (a[i] - b[i]).abs());
    match p.metric {
        Metric::Euclidean => {
            let s: f32 = d.iter().map(|v| v * v).sum();
            if bound {
                s
            } else {
                s.sqrt()
            }
        }
        Metric::Manhattan => d.iter().sum(),
        Metric::Chebychev => d.iter().fold(d[0], |m, &v| m.max(v)),
        Metric::Minkowski => {
            let s: f32 = d.iter().map(|v| v.powf(p.exponent)).sum();
            if bound {
                s
            } else {
                s.powf(1.0 / p.exponent)
            }
        }
    }
}

fn metric<const N: usize>(p: &Params, a: [f32; N], b: [f32; N]) -> f32 {
    distance_by(p, a, b, false)
}

/// F1, F2 or Smooth F1 in N dimensions.
fn octave<const N: usize>(p: &Params, coord: [f32; N]) -> Octave {
    let c = Cells::new(coord);
    let position = |point: [f32; N]| as_vec4(std::array::from_fn::<f32, N, _>(|i| point[i] + c.cell_f[i]));
    if p.feature == Feature::SmoothF1 && p.smoothness != 0.0 {
        let mut s = Smooth::default();
        for offset in window::<N>(2) {
            let point = c.point(p, offset);
            let color = cell_color(c.at(offset));
            s.add(p.smoothness, metric(p, point, c.local), color, as_vec4(point));
        }
        let sp = s.position.to_array();
        return Octave {
            distance: s.distance,
            color: s.color,
            position: position(std::array::from_fn(|i| sp[i])),
        };
    }
    let f2 = p.feature == Feature::F2;
    let mut near = Nearest::<N>::default();
    for offset in window::<N>(1) {
        let point = c.point(p, offset);
        near.add(distance_by(p, point, c.local, !f2), offset.map(|o| o as f32), point);
    }
    let (d, offset, point) = if f2 { near.second } else { near.first };
    Octave {
        distance: if f2 { d } else { metric(p, point, c.local) },
        color: cell_color(c.at(offset.map(|o| o as i32))),
        position: position(point),
    }
}

fn dot<const N: usize>(a: [f32; N], b: [f32; N]) -> f32 {
    (0..N).map(|i| a[i] * b[i]).sum()
}

/// `voronoi_distance_to_edge` in N dimensions.
fn edge<const N: usize>(p: &Params, coord: [f32; N]) -> f32 {
    let c = Cells::new(coord);
    let to_point = |offset| {
        let point = c.point(p, offset);
        std::array::from_fn::<f32, N, _>(|i| point[i] - c.local[i])
    };
    let (mut to_closest, mut min) = ([0.0f32; N], f32::MAX);
    for offset in window::<N>(1) {
        let v = to_point(offset);
        let d = dot(v, v);
        if d < min {
            (min, to_closest) = (d, v);
        }
    }
    let mut min = f32::MAX;
    for offset in window::<N>(1) {
        let v = to_point(offset);
        let perpendicular: [f32; N] = std::array::from_fn(|i| v[i] - to_closest[i]);
        let len2 = dot(perpendicular, perpendicular);
        if len2 > 0.0001 {
            let len = len2.sqrt();
            let mid: [f32; N] = std::array::from_fn(|i| (to_closest[i] + v[i]) / 2.0);
            let d = dot(mid, perpendicular.map(|x| x / len));
            min = min.min(d);
        }
    }
    min
}

/// `voronoi_n_sphere_radius` in N dimensions.
fn n_sphere_radius<const N: usize>(p: &Params, coord: [f32; N]) -> f32 {
    let c = Cells::new(coord);
    let sq = |a: [f32; N], b: [f32; N]| (0..N).map(|i| (a[i] - b[i]) * (a[i] - b[i])).sum::<f32>();
    let (mut closest, mut closest_offset, mut min) = ([0.0f32; N], [0i32; N], f32::MAX);
    for offset in window::<N>(1) {
        let point = c.point(p, offset);
        let d = sq(point, c.local);
        if d < min {
            (min, closest, closest_offset) = (d, point, offset);
        }
    }
    let (mut min, mut to_closest) = (f32::MAX, [0.0f32; N]);
    for offset in window::<N>(1) {
        if offset.iter().all(|&o| o == 0) {
            continue;
        }
        let offset: [i32; N] = std::array::from_fn(|i| offset[i] + closest_offset[i]);
        let point = c.point(p, offset);
        let d = sq(closest, point);
        if d < min {
            (min, to_closest) = (d, point);
        }
    }
    sq(to_closest, closest).sqrt() / 2.0
}

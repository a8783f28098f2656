//! The path tracer's vertices whose material has a [`Recipe`] (a Diffuse and a rough
//! Glossy lobe, the material of most exported scenes, or Blender's default: a Principled
//! BSDF that is a rough specular layer over diffuse), [`LANES`] at a time from component
//! arrays, so that the arithmetic vectorises: the shading frame and the BSDF are built, a
//! light picked and sampled, the light's direction evaluated and the BSDF sampled. The
//! scalar route spent a thousand instructions on a vertex, most of them in these steps.
//!
//! Every lane runs the scalar route's functions ([`Recipe::build`], [`Standard`], the
//! lights' importance and samples) in the same order, so a vertex gets the same bits from
//! here as from the scalar route; only the sines and cosines are taken in a loop of their
//! own (libm's calls do not vectorise).

use crate::light::pick::{pick_weighted, Picked};
use crate::light::LightSample;
use crate::material::bsdf::{reflect, Standard};
use crate::material::closures::{Recipe, RecipeInputs};
use crate::material::microfacet as mf;
use crate::math::{fast, offset_ray_origin, shadow_ray_to, Frame, Ray, Vec2, Vec3};
use crate::sampling::{concentric_polar, lift_to_hemisphere, power_heuristic};

pub use crate::math::lanes::{get, set, Lanes, Lanes3, LANES};

/// What a vertex brings to the lanes.
#[derive(Clone, Copy, Debug)]
pub struct LaneVertex {
    /// The shading normal and the geometric one, on the side of `wo`.
    pub n: Vec3,
    pub ng: Vec3,
    /// The direction to the previous vertex.
    pub wo: Vec3,
    /// What the lanes build the vertex's BSDF from.
    pub bsdf: RecipeInputs,
    pub u_lobe: f32,
    pub u: Vec2,
    /// The hit point, and the numbers that pick a light and place a sample on it.
    pub p: Vec3,
    pub u_pick: f32,
    pub u_light: Vec2,
    /// Whether `ng` is the surface's own normal rather than its negation (the record's
    /// `front_face`): rays leave the surface by the record's normal.
    pub front_face: bool,
}

/// Next-event estimation's choice of a light, as the lanes ask for it.
pub trait LightChoice {
    /// The number of emitters when each vertex weighs them all by their importance there
    /// ([`LightChoice::importance_lanes`]); `None` when one is picked by power alone
    /// ([`LightChoice::pick`]).
    fn weighed(&self) -> Option<usize>;
    /// Emitter `k`'s importance at the points `p` with normals `n`.
    fn importance_lanes(&self, k: usize, p: &Lanes3, n: &Lanes3, out: &mut Lanes);
    /// An emitter picked by `u` and its probability, by power.
    fn pick(&self, u: f32) -> Option<(usize, f32)>;
    /// A sample of emitter `k` seen from `p`, placed by `u`, and whether it casts shadows.
    fn sample(&self, k: usize, p: Vec3, u: Vec2) -> Option<(LightSample, bool)>;
    /// When every emitter is a point light without a cone: their positions, intensities
    /// and whether they cast shadows (their samples are then taken in lanes).
    fn points(&self) -> Option<&[PointLight]>;
}

/// A point light without a cone, whose samples the lanes take themselves.
#[derive(Clone, Copy, Debug)]
pub struct PointLight {
    pub position: Vec3,
    /// Radiant intensity, W/sr per channel.
    pub intensity: Vec3,
    pub casts: bool,
}

/// What the lanes give back for one vertex.
#[derive(Clone, Copy, Debug)]
pub struct LaneResult {
    /// The light sample's term; `None` when it adds nothing.
    pub light: Option<LitTerm>,
    /// The shadow ray towards the light sample (`shadow_ray_to`, at time 0).
    pub shadow: Ray,
    /// The BSDF sample; `None` when the path ends here.
    pub sample: Option<LaneSample>,
    /// Where the BSDF sample's ray starts (`SurfaceInteraction::spawn_ray`'s origin).
    pub origin: Vec3,
}

/// A light sample of the lanes and what makes its term: with the light's radiance (and a
/// transmittance) `fc · radiance · scale`.
#[derive(Clone, Copy, Debug)]
pub struct LitTerm {
    pub sample: LightSample,
    /// Whether the light casts shadows.
    pub casts: bool,
    /// `f·|cos θ|` towards the light.
    pub fc: Vec3,
    /// `w_MIS / pdf`.
    pub scale: f32,
}

/// A BSDF sample of the lanes.
#[derive(Clone, Copy, Debug)]
pub struct LaneSample {
    /// The world direction.
    pub wi: Vec3,
    /// `f·|cos θ|/pdf`.
    pub weight: Vec3,
    pub pdf: f32,
    /// Whether the Glossy lobe was sampled (else the Diffuse one).
    pub glossy: bool,
}

/// [`LANES`] vertices as component arrays. Lanes past the queue's length hold older
/// vertices (or zeros), which are computed and ignored.
#[derive(Clone, Copy, Debug, Default)]
struct Group {
    n: Lanes3,
    ng: Lanes3,
    wo: Lanes3,
    diffuse: Lanes3,
    glossy: Lanes3,
    roughness: Lanes,
    glossy_first: [bool; LANES],
    alpha_min: Lanes,
    diffuse_scale: Lanes,
    eta: Lanes,
    f_avg: Lanes,
    u_lobe: Lanes,
    u: [Lanes; 2],
    p: Lanes3,
    u_pick: Lanes,
    u_light: [Lanes; 2],
    front_face: [bool; LANES],
    out: Out,
}

/// Each lane's light sample, as [`Group::choose_lights`] leaves them: a [`LightSample`]
/// in components, its pdf including the light's selection, whether the light casts
/// shadows, and whether there is a sample at all.
#[derive(Clone, Copy, Debug, Default)]
struct Chosen {
    wi: Lanes3,
    distance: Lanes,
    radiance: Lanes3,
    pdf: Lanes,
    delta: [bool; LANES],
    select_pdf: Lanes,
    casts: [bool; LANES],
    some: [bool; LANES],
}

impl Chosen {
    fn put(&mut self, i: usize, ls: &LightSample, select: f32, casts: bool) {
        set(&mut self.wi, i, ls.wi);
        self.distance[i] = ls.distance;
        set(&mut self.radiance, i, ls.radiance);
        self.pdf[i] = ls.pdf;
        self.delta[i] = ls.delta;
        self.select_pdf[i] = select * ls.pdf;
        self.casts[i] = casts;
        self.some[i] = true;
    }

    fn get(&self, i: usize) -> LightSample {
        LightSample {
            wi: get(&self.wi, i),
            distance: self.distance[i],
            radiance: get(&self.radiance, i),
            pdf: self.pdf[i],
            delta: self.delta[i],
        }
    }
}

/// The results of a [`Group`]. The passes build them in local arrays and store them at
/// the end: written into the group lane by lane, the loops stayed scalar.
#[derive(Clone, Copy, Debug, Default)]
struct Out {
    lights: Chosen,
    fc: Lanes3,
    scale: Lanes,
    light_ok: [bool; LANES],
    glossy: [bool; LANES],
    wi: Lanes3,
    weight: Lanes3,
    pdf: Lanes,
    sample_ok: [bool; LANES],
    shadow_origin: Lanes3,
    shadow_dir: Lanes3,
    shadow_t_max: Lanes,
    origin: Lanes3,
}

/// The shading frames of a group's lanes (their `z` is the group's `n`) and `wo` in them
/// ([`Group::frames`]).
#[derive(Clone, Copy, Debug, Default)]
struct Frames {
    x: Lanes3,
    y: Lanes3,
    wo: Lanes3,
}

/// The [`Standard`] BSDFs of a group's lanes, and whether each has a lobe at all.
#[derive(Clone, Copy, Debug, Default)]
struct Bsdfs {
    diffuse: Lanes3,
    glossy: Lanes3,
    alpha: Lanes,
    eta: Lanes,
    select_diffuse: Lanes,
    select_glossy: Lanes,
    second_from: Lanes,
    first_glossy: [bool; LANES],
    second_glossy: [bool; LANES],
    scatters: [bool; LANES],
}

impl Bsdfs {
    #[inline(always)]
    fn put(&mut self, i: usize, s: &Standard, scatters: bool) {
        set(&mut self.diffuse, i, s.diffuse);
        set(&mut self.glossy, i, s.glossy);
        self.alpha[i] = s.alpha;
        self.eta[i] = s.eta;
        self.select_diffuse[i] = s.select_diffuse;
        self.select_glossy[i] = s.select_glossy;
        self.second_from[i] = s.second_from;
        self.first_glossy[i] = s.first_glossy;
        self.second_glossy[i] = s.second_glossy;
        self.scatters[i] = scatters;
    }

    #[inline(always)]
    fn get(&self, i: usize) -> Standard {
        Standard {
            diffuse: get(&self.diffuse, i),
            glossy: get(&self.glossy, i),
            alpha: self.alpha[i],
            eta: self.eta[i],
            select_diffuse: self.select_diffuse[i],
            select_glossy: self.select_glossy[i],
            second_from: self.second_from[i],
            first_glossy: self.first_glossy[i],
            second_glossy: self.second_glossy[i],
        }
    }
}

impl Group {
    fn put(&mut self, i: usize, v: &LaneVertex) {
        set(&mut self.n, i, v.n);
        set(&mut self.ng, i, v.ng);
        set(&mut self.wo, i, v.wo);
        let b = &v.bsdf;
        set(&mut self.diffuse, i, b.diffuse);
        set(&mut self.glossy, i, b.glossy);
        self.roughness[i] = b.roughness;
        self.glossy_first[i] = b.glossy_first;
        self.alpha_min[i] = b.alpha_min;
        self.diffuse_scale[i] = b.diffuse_scale;
        self.eta[i] = b.eta;
        self.f_avg[i] = b.f_avg;
        self.u_lobe[i] = v.u_lobe;
        self.u[0][i] = v.u.x;
        self.u[1][i] = v.u.y;
        set(&mut self.p, i, v.p);
        self.u_pick[i] = v.u_pick;
        self.u_light[0][i] = v.u_light.x;
        self.u_light[1][i] = v.u_light.y;
        self.front_face[i] = v.front_face;
    }

    /// `PathTracer::choose_light` for the first `len` lanes: weights by importance (or a
    /// pick by power), the pick, then each lane's sample of its light. `weights` is room
    /// for one row of lanes per emitter.
    fn choose_lights(&self, len: usize, lights: &impl LightChoice, weights: &mut Vec<Lanes>) -> Chosen {
        let picked = match lights.weighed() {
            Some(count) => {
                weights.resize(count, [0.0; LANES]);
                for (k, w) in weights.iter_mut().enumerate() {
                    lights.importance_lanes(k, &self.p, &self.n, w);
                }
                pick_weighted(weights, &self.u_pick)
            }
            None => {
                let mut picked = Picked {
                    index: [0; LANES],
                    select: [0.0; LANES],
                    some: [false; LANES],
                };
                for i in 0..len {
                    if let Some((k, p)) = lights.pick(self.u_pick[i]) {
                        (picked.index[i], picked.select[i], picked.some[i]) = (k as u32, p, true);
                    }
                }
                picked
            }
        };
        match lights.points() {
            Some(points) => self.sample_points(points, &picked),
            None => {
                let mut chosen = Chosen::default();
                for i in 0..len {
                    let u = Vec2::new(self.u_light[0][i], self.u_light[1][i]);
                    if picked.some[i] {
                        let k = picked.index[i] as usize;
                        if let Some((ls, casts)) = lights.sample(k, get(&self.p, i), u) {
                            chosen.put(i, &ls, picked.select[i], casts);
                        }
                    }
                }
                chosen
            }
        }
    }

    /// The samples of spotless point lights `points` that the lanes picked: each light's
    /// sample for every lane, kept where the lane picked it. `Emitter::sample`'s
    /// arithmetic (glam's, component by component), vectorised.
    #[allow(clippy::needless_range_loop)] // lane `i` of several arrays at once
    fn sample_points(&self, points: &[PointLight], picked: &Picked<LANES>) -> Chosen {
        let mut chosen = Chosen::default();
        let c = &mut chosen;
        (c.pdf, c.delta) = ([1.0; LANES], [true; LANES]);
        for (
            k,
            &PointLight {
                position,
                intensity,
                casts,
            },
        ) in points.iter().enumerate()
        {
            for i in 0..LANES {
                let v = [0, 1, 2].map(|a| position[a] - self.p[a][i]);
                let d = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                let falloff = 1.0 / (d * d);
                let picked_here = picked.some[i] && picked.index[i] == k as u32 && d > 0.0;
                let keep = |new: f32, old: f32| if picked_here { new } else { old };
                for a in 0..3 {
                    c.wi[a][i] = keep(v[a] / d, c.wi[a][i]);
                    c.radiance[a][i] = keep(intensity[a] * falloff, c.radiance[a][i]);
                }
                c.distance[i] = keep(d, c.distance[i]);
                // `select × ls.pdf`, whose pdf is 1, as `Chosen::put` writes it.
                c.select_pdf[i] = keep(picked.select[i] * 1.0, c.select_pdf[i]);
                c.casts[i] = if picked_here { casts } else { c.casts[i] };
                c.some[i] |= picked_here;
            }
        }
        chosen
    }

    /// Lane `i`'s [`RecipeInputs`], as `LaneVertex::bsdf` brought them.
    fn inputs(&self, i: usize) -> RecipeInputs {
        RecipeInputs {
            diffuse: get(&self.diffuse, i),
            glossy: get(&self.glossy, i),
            roughness: self.roughness[i],
            glossy_first: self.glossy_first[i],
            alpha_min: self.alpha_min[i],
            diffuse_scale: self.diffuse_scale[i],
            eta: self.eta[i],
            f_avg: self.f_avg[i],
        }
    }

    /// Whether some lane's BSDF has a specular layer (a Fresnel term, and a diffuse
    /// weight that depends on it).
    fn layered(&self) -> bool {
        self.eta.iter().any(|&eta| eta > 0.0)
    }

    /// `Recipe::build` for every lane; the layers' albedo tables are read only when some
    /// lane has a layer.
    fn build(&self, frames: &Frames, layered: bool) -> Bsdfs {
        let mu_o: Lanes = std::array::from_fn(|i| frames.wo[2][i].clamp(0.0, 1.0));
        if layered {
            let albedo = std::array::from_fn(|i| Recipe::layer_albedo(&self.inputs(i), mu_o[i]));
            self.build_lanes::<true>(&mu_o, &albedo)
        } else {
            self.build_lanes::<false>(&mu_o, &[0.0; LANES])
        }
    }

    #[inline(always)]
    fn build_lanes<const LAYERED: bool>(&self, mu_o: &Lanes, albedo: &Lanes) -> Bsdfs {
        let mut b = Bsdfs::default();
        for i in 0..LANES {
            let built = Recipe::build_with::<LAYERED>(&self.inputs(i), mu_o[i], albedo[i]);
            b.put(i, &built.unwrap_or(Standard::BLACK), built.is_some());
        }
        b
    }

    /// Each lane's shading frame (`Frame::from_normal`, as the scalar route builds it) and
    /// `wo` in it. Built here rather than by `PathTracer::begin`: its nine components,
    /// stored into the group lane by lane, cost more than computing them in the lanes.
    fn frames(&self) -> Frames {
        let (mut x, mut y, mut wo) = ([[0.0; LANES]; 3], [[0.0; LANES]; 3], [[0.0; LANES]; 3]);
        for i in 0..LANES {
            let f = Frame::from_normal(get(&self.n, i));
            set(&mut x, i, f.x);
            set(&mut y, i, f.y);
            set(&mut wo, i, f.to_local(get(&self.wo, i)));
        }
        Frames { x, y, wo }
    }

    #[inline(always)]
    fn frame(&self, frames: &Frames, i: usize) -> Frame {
        Frame {
            x: get(&frames.x, i),
            y: get(&frames.y, i),
            z: get(&self.n, i),
        }
    }

    /// Everything for the first `len` lanes (the rest compute and are ignored).
    fn run(&mut self, len: usize, lights: &impl LightChoice, weights: &mut Vec<Lanes>) {
        let mut out = Out {
            lights: self.choose_lights(len, lights, weights),
            ..Out::default()
        };
        // The frames, the BSDFs, the lobe each lane samples and the angle it needs, ...
        let frames = self.frames();
        let layered = self.layered();
        let bsdfs = self.build(&frames, layered);
        let (mut radius, mut phi) = ([0.0; LANES], [0.0; LANES]);
        for i in 0..LANES {
            let u = Vec2::new(self.u[0][i], self.u[1][i]);
            let glossy = bsdfs.get(i).samples_glossy(self.u_lobe[i]);
            let (r, angle) = concentric_polar(u);
            out.glossy[i] = glossy;
            radius[i] = r;
            phi[i] = if glossy { mf::vndf_angle(u) } else { angle };
        }
        // ... its cosine and sine, ...
        let (mut cos, mut sin) = ([0.0; LANES], [0.0; LANES]);
        for i in 0..LANES {
            (sin[i], cos[i]) = fast::sin_cos(phi[i]);
        }
        // ... and the rest.
        // Two copies of each loop: lanes without a Fresnel term leave its arithmetic out.
        if layered {
            self.light_lanes::<true>(&bsdfs, &frames, &mut out);
            self.sample_lanes::<true>(&bsdfs, &frames, &radius, &cos, &sin, &mut out);
        } else {
            self.light_lanes::<false>(&bsdfs, &frames, &mut out);
            self.sample_lanes::<false>(&bsdfs, &frames, &radius, &cos, &sin, &mut out);
        }
        self.ray_lanes(&mut out);
        self.out = out;
    }

    /// The rays that leave each lane's point: `shadow_ray_to` towards its light
    /// sample and the origin `SurfaceInteraction::spawn_ray` gives its BSDF sample, with
    /// the record's own normal: a square root and three divisions a vertex, which cost
    /// more taken one vertex at a time after the lanes (bench/RESULTS.md).
    #[allow(clippy::needless_range_loop)] // lane `i` of several arrays at once
    fn ray_lanes(&self, out: &mut Out) {
        let (mut origin, mut dir, mut t_max, mut next) =
            ([[0.0; LANES]; 3], [[0.0; LANES]; 3], [0.0; LANES], [[0.0; LANES]; 3]);
        for i in 0..LANES {
            let (p, ng) = (get(&self.p, i), get(&self.ng, i));
            let ng = if self.front_face[i] { ng } else { -ng };
            let shadow = shadow_ray_to(p, ng, get(&out.lights.wi, i), out.lights.distance[i]);
            set(&mut origin, i, shadow.origin);
            set(&mut dir, i, shadow.dir);
            t_max[i] = shadow.t_max;
            set(&mut next, i, offset_ray_origin(p, ng, get(&out.wi, i)));
        }
        (out.shadow_origin, out.shadow_dir, out.shadow_t_max, out.origin) = (origin, dir, t_max, next);
    }

    /// `PathTracer::unoccluded` and `light_sample` up to the shadow test.
    fn light_lanes<const FRESNEL: bool>(&self, bsdfs: &Bsdfs, frames: &Frames, out: &mut Out) {
        let chosen = &out.lights;
        let (mut fc, mut scale, mut ok) = ([[0.0; LANES]; 3], [0.0; LANES], [false; LANES]);
        for i in 0..LANES {
            let frame = self.frame(frames, i);
            let (wo, ng, wi) = (get(&frames.wo, i), get(&self.ng, i), get(&chosen.wi, i));
            let wi_l = frame.to_local(wi);
            let same_side = (wi_l.z > 0.0) == (wi.dot(ng) > 0.0);
            let (f, pdf) = bsdfs.get(i).eval_with::<FRESNEL>(wo, wi_l);
            let c = f * wi_l.z.abs();
            let light_pdf = chosen.select_pdf[i];
            let w = if chosen.delta[i] {
                1.0
            } else {
                power_heuristic(light_pdf, pdf)
            };
            set(&mut fc, i, c);
            scale[i] = w / light_pdf;
            let black = c.max_element() <= 0.0;
            ok[i] = bsdfs.scatters[i] && chosen.some[i] && same_side && !black;
        }
        (out.fc, out.scale, out.light_ok) = (fc, scale, ok);
    }

    /// `Bsdf::sample` for each lane's lobe, and the checks of `PathTracer::scatter`.
    #[allow(clippy::too_many_arguments)]
    fn sample_lanes<const FRESNEL: bool>(
        &self,
        bsdfs: &Bsdfs,
        frames: &Frames,
        radius: &Lanes,
        cos: &Lanes,
        sin: &Lanes,
        out: &mut Out,
    ) {
        let (mut wis, mut weights) = ([[0.0; LANES]; 3], [[0.0; LANES]; 3]);
        let (mut pdfs, mut ok) = ([0.0; LANES], [false; LANES]);
        for i in 0..LANES {
            let frame = self.frame(frames, i);
            let bsdf = bsdfs.get(i);
            let (wo, ng) = (get(&frames.wo, i), get(&self.ng, i));
            let u = Vec2::new(self.u[0][i], self.u[1][i]);
            let r = radius[i];
            let diffuse_wi = lift_to_hemisphere(Vec2::new(r * cos[i], r * sin[i]));
            let h = mf::sample_vndf_at(wo, bsdf.alpha, u, cos[i], sin[i]);
            let glossy_wi = reflect(wo, h);
            let glossy = out.glossy[i];
            let wi = if glossy { glossy_wi } else { diffuse_wi };
            let (f, pdf) = bsdf.eval_with::<FRESNEL>(wo, wi);
            let weight = f * (wi.z.abs() / pdf);
            let world = frame.to_world(wi);
            set(&mut wis, i, world);
            set(&mut weights, i, weight);
            pdfs[i] = pdf;
            // The scalar route's tests as it writes them, so that NaNs fail alike.
            let below = glossy_wi.z.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater);
            let fails = (glossy && below) || pdf <= 0.0 || world.dot(ng) < 0.0 || weight.max_element() <= 0.0;
            ok[i] = bsdfs.scatters[i] && !fails;
        }
        (out.wi, out.weight, out.pdf, out.sample_ok) = (wis, weights, pdfs, ok);
    }

    fn result(&self, i: usize) -> LaneResult {
        let o = &self.out;
        LaneResult {
            light: o.light_ok[i].then(|| LitTerm {
                sample: o.lights.get(i),
                casts: o.lights.casts[i],
                fc: get(&o.fc, i),
                scale: o.scale[i],
            }),
            sample: o.sample_ok[i].then(|| LaneSample {
                wi: get(&o.wi, i),
                weight: get(&o.weight, i),
                pdf: o.pdf[i],
                glossy: o.glossy[i],
            }),
            shadow: Ray::segment(get(&o.shadow_origin, i), get(&o.shadow_dir, i), o.shadow_t_max[i]),
            origin: get(&o.origin, i),
        }
    }
}

/// A round's vertices with a [`Recipe`], in the order they were pushed. The groups are
/// kept from round to round and overwritten, not cleared.
#[derive(Clone, Debug, Default)]
pub struct LaneQueue {
    groups: Vec<Group>,
    len: usize,
    /// Light weights of one group, one row per emitter.
    weights: Vec<Lanes>,
}

impl LaneQueue {
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Queues a vertex; its results are at the index of how many were queued before it.
    pub fn push(&mut self, v: &LaneVertex) {
        let (g, i) = (self.len / LANES, self.len % LANES);
        if g == self.groups.len() {
            self.groups.push(Group::default());
        }
        self.groups[g].put(i, v);
        self.len += 1;
    }

    /// Samples a light, evaluates both directions and samples the BSDF for every queued
    /// vertex.
    pub fn run(&mut self, lights: &impl LightChoice) {
        let used = self.len.div_ceil(LANES);
        for (k, g) in self.groups[..used].iter_mut().enumerate() {
            let len = (self.len - k * LANES).min(LANES);
            g.run(len, lights, &mut self.weights);
        }
    }

    /// The results of vertex `k` (after [`LaneQueue::run`]).
    pub fn result(&self, k: usize) -> LaneResult {
        self.groups[k / LANES].result(k % LANES)
    }
}

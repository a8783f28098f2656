//! Scattering: mirror and Snell directions, Fresnel, and the closures the path tracer
//! samples and evaluates (conventions §7). Directions point away from the surface; `n` is on
//! the side of `wo`. Closures work in the local frame where z is the shading normal.

use crate::material::anisotropic::Aniso;
use crate::material::microfacet::{self as mf, SMOOTH_ALPHA};
use crate::material::oren_nayar::OrenNayar;
use crate::material::sheen;
use crate::material::thin_film::{self, Substrate, ThinFilm};
use crate::math::{Vec2, Vec3};
use crate::sampling::{cosine_hemisphere, cosine_hemisphere_pdf};
use std::f32::consts::FRAC_1_PI;

/// Mirror direction of `wo` about `n`.
#[inline]
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    2.0 * wo.dot(n) * n - wo
}

/// Refraction of `wo` through a surface with normal `n` (on `wo`'s side) and relative index
/// `eta = n_transmitted / n_incident`; `None` on total internal reflection.
#[inline]
pub fn refract(wo: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = wo.dot(n);
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((-wo / eta + (cos_i / eta - cos_t) * n).normalize())
}

/// Unpolarised Fresnel reflectance of a dielectric interface for incidence cosine `cos_i`
/// and relative index `eta = n_t / n_i`; 1 under total internal reflection.
#[inline]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// Schlick's approximation `F0 + (1 − F0)(1 − c)^5` per channel (Principled metal, §7.5).
#[inline]
pub fn fresnel_schlick(f0: Vec3, cos: f32) -> Vec3 {
    let m = (1.0 - cos.clamp(0.0, 1.0)).powi(5);
    f0 + (Vec3::ONE - f0) * m
}

/// How a microfacet reflection lobe weighs its facets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fresnel {
    /// Glossy BSDF: F is the lobe colour, already in the weight.
    One,
    Schlick(Vec3),
    Dielectric(f32),
    /// Cycles' F82-tint metal: Schlick less `b·cos·(1 − cos)⁶` (Kutz et al., "Novel aspects
    /// of the Adobe Standard Material"), clamped to [0, 1].
    F82 {
        f0: Vec3,
        b: Vec3,
    },
    /// A conductor of complex index `n + ik` per channel, from air.
    Conductor {
        n: Vec3,
        k: Vec3,
    },
    /// Principled's tinted dielectric specular (Cycles' generalized Schlick with a negative
    /// exponent): the real Fresnel of `eta` remapped from [F0, 1] to [`f0`, 1].
    DielectricTinted {
        eta: f32,
        f0: Vec3,
    },
    /// [`Fresnel::DielectricTinted`] under a thin film (Cycles scales each channel of the
    /// film's reflectance towards `f0 / F0` instead).
    FilmTinted {
        eta: f32,
        f0: Vec3,
        film: ThinFilm,
    },
    /// [`Fresnel::Conductor`] under a thin film.
    FilmConductor {
        n: Vec3,
        k: Vec3,
        film: ThinFilm,
    },
    /// [`Fresnel::F82`] under a thin film: a conductor estimated from F0 and F82.
    FilmF82 {
        f0: Vec3,
        b: Vec3,
        film: ThinFilm,
    },
}

/// The share `s` of the way from F0 to 1 that the real Fresnel `f` of `eta` has gone
/// (Cycles' `inverse_lerp(F0_real, 1, F_real)`, saturated).
pub fn fresnel_remap_share(f: f32, eta: f32) -> f32 {
    let f0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
    ((f - f0) / (1.0 - f0)).clamp(0.0, 1.0)
}

impl Fresnel {
    /// Cycles' `bsdf_microfacet_estimate_albedo` of a GGX lobe of roughness `alpha` seen at
    /// `cos` under this Fresnel: tabulated for Schlick-like and dielectric terms (above 1),
    /// the smooth surface's Fresnel for the others.
    pub fn albedo(self, cos: f32, alpha: f32) -> Vec3 {
        let share = |f0: Vec3, s: f32| f0 + (Vec3::ONE - f0) * s;
        match self {
            Fresnel::Schlick(f0) | Fresnel::F82 { f0, .. } => share(f0, mf::schlick_share(cos, alpha)),
            Fresnel::Dielectric(eta) if eta > 1.0 => Vec3::splat(mf::dielectric_reflectance(cos, alpha, eta)),
            Fresnel::DielectricTinted { eta, f0 } if eta > 1.0 => {
                let real = mf::dielectric_reflectance(cos, alpha, eta);
                share(f0, fresnel_remap_share(real, eta))
            }
            _ => self.eval(cos),
        }
    }

    #[inline]
    fn eval(self, cos: f32) -> Vec3 {
        match self {
            Fresnel::One => Vec3::ONE,
            Fresnel::Schlick(f0) => fresnel_schlick(f0, cos),
            Fresnel::Dielectric(eta) => Vec3::splat(fresnel_dielectric(cos, eta)),
            Fresnel::F82 { f0, b } => fresnel_f82(f0, b, cos),
            Fresnel::Conductor { n, k } => fresnel_conductor(cos, n, k),
            Fresnel::DielectricTinted { eta, f0 } => {
                let s = fresnel_remap_share(fresnel_dielectric(cos, eta), eta);
                f0 + (Vec3::ONE - f0) * s
            }
            Fresnel::FilmTinted { eta, f0, film } => thin_film::tinted_reflectance(film, eta, f0, cos),
            Fresnel::FilmConductor { n, k, film } => {
                thin_film::reflectance(film, Substrate::Conductor { n, k, f82: None }, cos)
            }
            Fresnel::FilmF82 { f0, b, film } => thin_film::f82_reflectance(film, f0, b, cos),
        }
    }
}

/// Cycles' `fresnel_f82`.
pub fn fresnel_f82(f0: Vec3, b: Vec3, cos: f32) -> Vec3 {
    let s = (1.0 - cos).clamp(0.0, 1.0);
    let s5 = (s * s) * (s * s) * s;
    let schlick = f0 + (Vec3::ONE - f0) * s5;
    (schlick - b * (cos * s5 * s)).clamp(Vec3::ZERO, Vec3::ONE)
}

/// Cycles' `fresnel_f82tint_B`: the `b` that makes F82 at cos = 1/7 the Schlick value
/// times `tint`.
pub fn fresnel_f82_tint_b(f0: Vec3, tint: Vec3) -> Vec3 {
    let f = 6.0f32 / 7.0;
    let f5 = (f * f) * (f * f) * f;
    let schlick = f0 + (Vec3::ONE - f0) * f5;
    schlick * (7.0 / (f5 * f)) * (Vec3::ONE - tint)
}

/// Cycles' `fresnel_f82_Fss`: the hemispherical average of F82.
pub fn fresnel_f82_average(f0: Vec3, b: Vec3) -> Vec3 {
    f0 + (Vec3::ONE - f0) / 21.0 - b / 126.0
}

/// Unpolarised reflectance of a conductor `n + ik` (per channel) seen from air at incidence
/// cosine `cos` (Born and Wolf; what Cycles' `fresnel_conductor` gives without thin film).
pub fn fresnel_conductor(cos: f32, n: Vec3, k: Vec3) -> Vec3 {
    let c = cos.clamp(0.0, 1.0);
    let one = |n: f32, k: f32| {
        // r_s and r_p from the complex index η = n + ik: with a² + b² = |η² − sin²θ| and
        // a² − b² = n² − k² − sin²θ (the textbook closed form).
        let (c2, s2) = (c * c, 1.0 - c * c);
        let t0 = n * n - k * k - s2;
        let a2b2 = (t0 * t0 + 4.0 * n * n * k * k).sqrt();
        let a = (0.5 * (a2b2 + t0)).max(0.0).sqrt();
        let t1 = a2b2 + c2;
        let t2 = 2.0 * c * a;
        let rs = (t1 - t2) / (t1 + t2);
        let t3 = c2 * a2b2 + s2 * s2;
        let t4 = t2 * s2;
        let rp = rs * (t3 - t4) / (t3 + t4);
        0.5 * (rs + rp)
    };
    Vec3::new(one(n.x, k.x), one(n.y, k.y), one(n.z, k.z))
}

/// Cycles' `fresnel_conductor_Fss`: the average of the F82 curve fitted to the conductor at
/// normal incidence and at cos = 1/7.
pub fn fresnel_conductor_average(n: Vec3, k: Vec3) -> Vec3 {
    let (f0, f82) = (fresnel_conductor(1.0, n, k), fresnel_conductor(1.0 / 7.0, n, k));
    let f = 6.0f32 / 7.0;
    let f5 = (f * f) * (f * f) * f;
    let b = (7.0 / (f5 * f)) * (f0 + (Vec3::ONE - f0) * f5 - f82);
    fresnel_f82_average(f0, b).clamp(Vec3::ZERO, Vec3::ONE)
}

/// One closure of a shading point, in the local frame (z = shading normal on `wo`'s side).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Closure {
    Diffuse,
    /// GGX reflection, α = roughness² (Beckmann's distribution when `beckmann`).
    Reflect {
        alpha: f32,
        fresnel: Fresnel,
        beckmann: bool,
    },
    /// A dielectric interface of relative index `eta` (other side over `wo`'s side). `refl`
    /// and `trans` tint the two parts; without `fresnel` (Refraction BSDF) all is transmitted.
    Dielectric {
        alpha: f32,
        eta: f32,
        refl: Vec3,
        trans: Vec3,
        fresnel: bool,
        beckmann: bool,
    },
    /// Straight through, unchanged direction.
    Transparent,
    /// Lambertian transmission: cosine-distributed on the side opposite `wo`.
    Translucent,
    /// Microfiber sheen: the transformed cosine `(a, b)` of [`sheen::microfiber`].
    Sheen {
        a: f32,
        b: f32,
    },
    /// Ashikhmin velvet of `1/σ²`.
    Velvet {
        inv_sigma2: f32,
    },
    /// Anisotropic reflection, in a lobe frame whose x is the tangent ([`LobeFrame`]).
    Anisotropic {
        facets: Aniso,
        fresnel: Fresnel,
    },
    /// [`Closure::Dielectric`] with Fresnel and reflection untinted, whose facets' Fresnel
    /// is RGB: a Glass BSDF (or Principled's transmission) under a thin film over the
    /// dielectric `eta` (the film's IOR relative to `wo`'s side too), or Principled's
    /// transmission with its Specular Tint (Cycles' generalized Schlick there too).
    DielectricRgb {
        alpha: f32,
        eta: f32,
        trans: Vec3,
        fresnel: Fresnel,
        beckmann: bool,
    },
    /// Rough diffuse: Cycles' energy-preserving Oren-Nayar.
    OrenNayar(OrenNayar),
}

/// The kinds of closures a light leaves out of next-event estimation: those of the rays it
/// is hidden from (Cycles' `SHADER_EXCLUDE_DIFFUSE`, `_GLOSSY`, `_TRANSMIT`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Excluded {
    pub diffuse: bool,
    pub glossy: bool,
    pub transmission: bool,
}

impl Excluded {
    pub fn any(self) -> bool {
        self.diffuse || self.glossy || self.transmission
    }
}

impl Closure {
    /// Whether `excluded` leaves this closure out, by Cycles' `_surface_shader_exclude`:
    /// diffuse are Diffuse, Oren-Nayar, microfiber Sheen and Translucent; glossy the
    /// microfacet reflections and Ashikhmin velvet; a Refraction BSDF is transmission; a
    /// glass is both, and only left out when both are.
    pub fn excluded_by(&self, excluded: Excluded) -> bool {
        match self {
            Closure::Diffuse | Closure::OrenNayar(_) | Closure::Sheen { .. } | Closure::Translucent => excluded.diffuse,
            Closure::Reflect { .. } | Closure::Anisotropic { .. } | Closure::Velvet { .. } => excluded.glossy,
            Closure::Dielectric { fresnel: false, .. } => excluded.transmission,
            Closure::Dielectric { .. } | Closure::DielectricRgb { .. } => excluded.glossy && excluded.transmission,
            Closure::Transparent => false,
        }
    }
}

/// A lobe's own frame, as rows in the shading frame: `z` its normal (a BSDF's Normal input,
/// Principled's Coat Normal), `x` its tangent (anisotropy). Directions go into it with
/// [`LobeFrame::to_lobe`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeFrame {
    pub x: Vec3,
    pub y: Vec3,
    pub z: Vec3,
}

impl LobeFrame {
    /// The frame of normal `n` and tangent `t` (both in the shading frame; `t` is made
    /// orthogonal to `n` as Cycles' `make_orthonormals_tangent` does, and any tangent
    /// serves when it has none).
    pub fn new(n: Vec3, t: Option<Vec3>) -> Self {
        let y = t.map(|t| n.cross(t)).filter(|y| y.length_squared() > 1e-12);
        match y {
            Some(y) => {
                let y = y.normalize();
                LobeFrame { x: y.cross(n), y, z: n }
            }
            None => {
                let f = crate::math::Frame::from_normal(n);
                LobeFrame { x: f.x, y: f.y, z: n }
            }
        }
    }

    #[inline]
    pub fn to_lobe(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
    }

    #[inline]
    pub fn from_lobe(&self, v: Vec3) -> Vec3 {
        self.x * v.x + self.y * v.y + self.z * v.z
    }
}

/// What kind of bounce a sampled direction is, for Blender's per-type bounce limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BounceKind {
    Diffuse,
    Glossy,
    Transmission,
    Transparent,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lobe {
    pub weight: Vec3,
    pub closure: Closure,
    /// 0: the closure works in the shading frame; `k`: in [`Bsdf`]'s frame `k − 1`.
    frame: u8,
}

/// Roughness (√(α_x·α_y)) above which the denoiser's guides count a lobe as diffuse.
const GUIDE_ROUGHNESS: f32 = 0.075;

/// One lobe as the denoiser's guide passes see it (Cycles' `film_write_denoising_features`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuideLobe {
    /// Cycles' `bsdf_albedo`: the share of a uniform white background the lobe would send
    /// back, estimated as its weight times its Fresnel at the lobe's normal (the smooth
    /// surface's, which is what Cycles takes for all but its tabulated Schlick lobes).
    pub albedo: Vec3,
    /// The lobe's normal, in the shading frame.
    pub normal: Vec3,
    /// Rough enough to count as diffuse: the guides stop at it rather than looking
    /// through it.
    pub diffuse: bool,
}

/// A sampled direction with `weight = f·|cos θi|/pdf`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    pub wi: Vec3,
    pub weight: Vec3,
    /// Solid-angle pdf; meaningless for `delta` samples.
    pub pdf: f32,
    pub delta: bool,
    pub kind: BounceKind,
}

pub const MAX_LOBES: usize = 8;
/// Lobe frames a BSDF holds (a Principled BSDF needs two: its tangent, its coat's normal).
pub const MAX_FRAMES: usize = 4;

/// The closures of one shading point: a fixed array, so building one never allocates.
#[derive(Clone, Copy, Debug)]
pub struct Bsdf {
    lobes: [Lobe; MAX_LOBES],
    /// Selection probability of each lobe for sampling (sums to 1 when `n > 0`).
    select: [f32; MAX_LOBES],
    n: usize,
    frames: [LobeFrame; MAX_FRAMES],
    n_frames: usize,
    /// The frame [`Bsdf::push`] gives lobes (a `Lobe::frame` index).
    current: u8,
}

impl Default for Bsdf {
    fn default() -> Self {
        let empty = Lobe {
            weight: Vec3::ZERO,
            closure: Closure::Diffuse,
            frame: 0,
        };
        let identity = LobeFrame {
            x: Vec3::X,
            y: Vec3::Y,
            z: Vec3::Z,
        };
        Bsdf {
            lobes: [empty; MAX_LOBES],
            select: [0.0; MAX_LOBES],
            n: 0,
            frames: [identity; MAX_FRAMES],
            n_frames: 0,
            current: 0,
        }
    }
}

impl Bsdf {
    /// Adds a lobe (ignored when black or when the array is full).
    pub fn push(&mut self, weight: Vec3, closure: Closure) {
        if self.n < MAX_LOBES && weight.max_element() > 0.0 {
            self.lobes[self.n] = Lobe {
                weight,
                closure,
                frame: self.current,
            };
            self.n += 1;
        }
    }

    /// Lobes pushed from now on work in `frame` (`None`: the shading frame). Lobes in the
    /// same frame share it; past [`MAX_FRAMES`] frames they keep the shading frame.
    pub fn enter(&mut self, frame: Option<LobeFrame>) {
        self.current = frame.map_or(0, |f| match self.frames[..self.n_frames].iter().position(|g| *g == f) {
            Some(k) => k as u8 + 1,
            None if self.n_frames < MAX_FRAMES => {
                self.frames[self.n_frames] = f;
                self.n_frames += 1;
                self.n_frames as u8
            }
            None => 0,
        });
    }

    /// No lobes (what the slots beyond the count hold is never read).
    pub fn clear(&mut self) {
        self.n = 0;
        self.n_frames = 0;
        self.current = 0;
    }

    /// The frame lobe `l` works in (`None`: the shading frame).
    #[inline]
    fn frame_of(&self, l: &Lobe) -> Option<&LobeFrame> {
        (l.frame > 0).then(|| &self.frames[l.frame as usize - 1])
    }

    pub fn lobes(&self) -> &[Lobe] {
        &self.lobes[..self.n]
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Whether every lobe is a delta distribution (no light sampling possible).
    pub fn all_delta(&self) -> bool {
        self.lobes().iter().all(|l| is_delta(&l.closure))
    }

    /// Whether some lobe sends light through the surface (so light from below counts).
    pub fn transmits(&self) -> bool {
        self.lobes().iter().any(|l| {
            matches!(
                l.closure,
                Closure::Dielectric { .. }
                    | Closure::Transparent
                    | Closure::Translucent
                    | Closure::DielectricRgb { .. }
            )
        })
    }

    /// Fixes the lobe-selection probabilities: proportional to each lobe's weight.
    pub fn finish(&mut self) {
        let total: f32 = self.lobes().iter().map(|l| l.weight.element_sum()).sum();
        for i in 0..self.n {
            self.select[i] = self.lobes[i].weight.element_sum() / total;
        }
    }

    /// The BSDF as a [`Standard`] one, when it is one: one Diffuse lobe and one rough
    /// GGX reflection lobe without Fresnel (Glossy) or with dielectric Fresnel
    /// (Principled's specular), or either alone. The path tracer builds its standard BSDFs
    /// from a [`crate::material::closures::Recipe`]; this is what those are tested against.
    pub fn standard(&self) -> Option<Standard> {
        let mut s = Standard::BLACK;
        let (mut diffuse, mut glossy) = (false, false);
        if self.n_frames > 0 {
            return None;
        }
        for (i, l) in self.lobes().iter().enumerate() {
            let is_glossy = match l.closure {
                Closure::Diffuse if !diffuse => {
                    diffuse = true;
                    s.diffuse = l.weight;
                    s.select_diffuse = self.select[i];
                    false
                }
                Closure::Reflect {
                    alpha,
                    fresnel,
                    beckmann: false,
                } if !glossy && alpha >= SMOOTH_ALPHA => {
                    s.eta = match fresnel {
                        Fresnel::One => 0.0,
                        Fresnel::Dielectric(eta) => eta,
                        Fresnel::Schlick(_)
                        | Fresnel::F82 { .. }
                        | Fresnel::Conductor { .. }
                        | Fresnel::DielectricTinted { .. }
                        | Fresnel::FilmTinted { .. }
                        | Fresnel::FilmConductor { .. }
                        | Fresnel::FilmF82 { .. } => return None,
                    };
                    glossy = true;
                    s.glossy = l.weight;
                    s.alpha = alpha;
                    s.select_glossy = self.select[i];
                    true
                }
                _ => return None,
            };
            if i == 0 {
                s.first_glossy = is_glossy;
            } else {
                s.second_from = self.select[0];
                s.second_glossy = is_glossy;
            }
        }
        (self.n > 0).then_some(s)
    }

    /// `f(wo, wi)` summed over non-delta lobes, and the pdf of sampling `wi` with
    /// [`Bsdf::sample`] (delta lobes excluded).
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        self.eval_kept(wo, wi, |_| true)
    }

    /// [`Bsdf::eval`] for a light hidden from some kinds of rays: the lobes of those kinds
    /// add nothing to `f`, but their pdf still counts (Cycles' `surface_shader_bsdf_eval`
    /// with the light's exclusion flags, which keeps MIS with the BSDF's own samples).
    pub fn eval_excluding(&self, wo: Vec3, wi: Vec3, excluded: Excluded) -> (Vec3, f32) {
        self.eval_kept(wo, wi, |c| !c.excluded_by(excluded))
    }

    #[inline(always)]
    fn eval_kept(&self, wo: Vec3, wi: Vec3, keep: impl Fn(&Closure) -> bool) -> (Vec3, f32) {
        let (mut f, mut pdf) = (Vec3::ZERO, 0.0);
        for i in 0..self.n {
            let l = &self.lobes[i];
            let (fl, pl) = match self.frame_of(l) {
                None => eval_closure(&l.closure, wo, wi),
                Some(fr) => {
                    // The caller weighs by the shading frame's cosine; a lobe of its own
                    // normal is weighed by its own (each Cycles closure by its N).
                    let wi_f = fr.to_lobe(wi);
                    let (fl, pl) = eval_closure(&l.closure, fr.to_lobe(wo), wi_f);
                    let ratio = if wi.z.abs() > 1e-7 {
                        wi_f.z.abs() / wi.z.abs()
                    } else {
                        0.0
                    };
                    (fl * ratio, pl)
                }
            };
            if keep(&l.closure) {
                f += l.weight * fl;
            }
            pdf += self.select[i] * pl;
        }
        (f, pdf)
    }

    /// The normal of lobe `i`, in the shading frame.
    pub fn lobe_normal(&self, i: usize) -> Vec3 {
        self.frame_of(&self.lobes[i]).map_or(Vec3::Z, |f| f.z)
    }

    /// What the denoiser's guide passes take of lobe `i` seen from `wo`: see [`GuideLobe`].
    pub fn guide_lobe(&self, i: usize, wo: Vec3) -> GuideLobe {
        let lobe = &self.lobes[i];
        let frame = self.frame_of(lobe);
        let wo = frame.map_or(wo, |f| f.to_lobe(wo));
        let cos = wo.z.clamp(0.0, 1.0);
        // Cycles' `bsdf_get_specular_roughness_squared`: α_x·α_y, 0 for a delta lobe, 1 for
        // lobes without facets.
        let (rough2, fresnel) = match lobe.closure {
            Closure::Diffuse
            | Closure::Translucent
            | Closure::Sheen { .. }
            | Closure::Velvet { .. }
            | Closure::OrenNayar(_) => (1.0, Vec3::ONE),
            Closure::Transparent => (0.0, Vec3::ONE),
            Closure::Reflect { alpha, fresnel, .. } => (alpha * alpha, fresnel.albedo(cos, alpha)),
            Closure::Anisotropic { facets, fresnel } => {
                (facets.ax * facets.ay, fresnel.albedo(cos, facets.mean_alpha()))
            }
            Closure::Dielectric {
                alpha,
                eta,
                refl,
                trans,
                fresnel,
                ..
            } => {
                let (r, t) = match fresnel {
                    // Cycles takes the reflection from its table, the transmission as the
                    // smooth surface's.
                    true => (
                        Fresnel::Dielectric(eta).albedo(cos, alpha).x,
                        1.0 - fresnel_dielectric(cos, eta),
                    ),
                    false => (0.0, 1.0),
                };
                // The weight of a dielectric lobe is 1; its tints are its own.
                (alpha * alpha, refl * r + trans * t)
            }
            Closure::DielectricRgb {
                alpha, trans, fresnel, ..
            } => {
                let f = fresnel.eval(cos);
                (alpha * alpha, f + trans * (Vec3::ONE - f))
            }
        };
        GuideLobe {
            albedo: lobe.weight * fresnel,
            normal: self.lobe_normal(i),
            diffuse: rough2 > GUIDE_ROUGHNESS * GUIDE_ROUGHNESS,
        }
    }

    /// Samples a direction: a lobe by `u_lobe`, a direction in it by `u`.
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if self.n == 0 {
            return None;
        }
        let mut i = 0;
        let mut acc = self.select[0];
        while u_lobe >= acc && i + 1 < self.n {
            i += 1;
            acc += self.select[i];
        }
        let lobe = &self.lobes[i];
        // Reuse the part of `u_lobe` inside the chosen interval for the R/T choice.
        let u_rt = ((u_lobe - (acc - self.select[i])) / self.select[i]).clamp(0.0, 0.999_999);
        let s = match self.frame_of(lobe) {
            None => sample_closure(&lobe.closure, wo, u_rt, u)?,
            Some(fr) => {
                let s = sample_closure(&lobe.closure, fr.to_lobe(wo), u_rt, u)?;
                BsdfSample {
                    wi: fr.from_lobe(s.wi),
                    ..s
                }
            }
        };
        if s.delta {
            return Some(BsdfSample {
                weight: lobe.weight * s.weight / self.select[i],
                pdf: f32::INFINITY,
                ..s
            });
        }
        let (f, pdf) = self.eval(wo, s.wi);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            weight: f * (s.wi.z.abs() / pdf),
            pdf,
            ..s
        })
    }
}

/// A BSDF of at most one Diffuse and one rough GGX lobe, with dielectric Fresnel or
/// without ([`Bsdf::standard`]), as plain
/// numbers: evaluating and sampling it has no branches on the closure kinds, so loops over
/// many shading points vectorise. Each gives the same bits as the [`Bsdf`] it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Standard {
    /// Lobe weights (zero for an absent lobe).
    pub diffuse: Vec3,
    pub glossy: Vec3,
    pub alpha: f32,
    /// The Glossy lobe's facets weigh by dielectric Fresnel of this relative index
    /// (Principled's specular layer), or by 1 when it is 0 (the Glossy BSDF).
    pub eta: f32,
    pub select_diffuse: f32,
    pub select_glossy: f32,
    /// [`Bsdf::sample`] takes the second lobe when `u_lobe` is at least this.
    pub second_from: f32,
    pub first_glossy: bool,
    pub second_glossy: bool,
}

impl Standard {
    /// No lobes: what [`Bsdf::standard`] starts from, and what lanes without a BSDF
    /// compute with (their results are not used).
    pub const BLACK: Standard = Standard {
        diffuse: Vec3::ZERO,
        glossy: Vec3::ZERO,
        // A stand-in that keeps an absent Glossy lobe's value finite (it is weighed by 0).
        alpha: 1.0,
        eta: 0.0,
        select_diffuse: 0.0,
        select_glossy: 0.0,
        second_from: f32::INFINITY,
        first_glossy: false,
        second_glossy: false,
    };

    /// [`Bsdf::eval`]. The two lobes' sum does not depend on their order, and an absent
    /// lobe adds an exact 0.
    #[inline(always)]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        self.eval_with::<true>(wo, wi)
    }

    /// [`Standard::eval`], where `FRESNEL = false` promises `eta == 0`: loops over many
    /// BSDFs of which none has a Fresnel term leave its arithmetic out.
    #[inline(always)]
    pub fn eval_with<const FRESNEL: bool>(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let below = wi.z <= 0.0 || wo.z <= 0.0;
        let fd = if below { 0.0 } else { FRAC_1_PI };
        let pd = if below { 0.0 } else { cosine_hemisphere_pdf(wi.z) };
        let (fg, pg) = mf::reflection_eval(wi, wo, self.alpha);
        let fr = if FRESNEL && self.eta > 0.0 {
            fresnel_dielectric(half_cos(wo, wi), self.eta)
        } else {
            1.0
        };
        (
            self.diffuse * Vec3::splat(fd) + self.glossy * (fr * fg),
            self.select_diffuse * pd + self.select_glossy * pg,
        )
    }

    /// Whether [`Bsdf::sample`] with `u_lobe` takes the Glossy lobe.
    #[inline(always)]
    pub fn samples_glossy(&self, u_lobe: f32) -> bool {
        if u_lobe >= self.second_from {
            self.second_glossy
        } else {
            self.first_glossy
        }
    }
}

/// `wo·h` for the unit half vector `h` of the unit directions `wo` and `wi`, without
/// building it: `|wi + wo|² = 2(1 + wo·wi)`, so `wo·h = √((1 + wo·wi)/2)`. The
/// normalisation was a square root and a division that every light sample waited on.
#[inline(always)]
fn half_cos(wo: Vec3, wi: Vec3) -> f32 {
    (0.5 + 0.5 * wo.dot(wi)).max(0.0).sqrt()
}

fn is_delta(c: &Closure) -> bool {
    match *c {
        Closure::Diffuse
        | Closure::Translucent
        | Closure::Sheen { .. }
        | Closure::Velvet { .. }
        | Closure::OrenNayar(_) => false,
        Closure::Reflect { alpha, .. } | Closure::Dielectric { alpha, .. } | Closure::DielectricRgb { alpha, .. } => {
            alpha < SMOOTH_ALPHA
        }
        Closure::Anisotropic { facets, .. } => facets.mean_alpha() < SMOOTH_ALPHA,
        Closure::Transparent => true,
    }
}

/// Value (without cos) and pdf of one closure; 0 for delta closures.
/// Longer than 80 lines: one short arm per closure kind, beside each other so that a new
/// closure is one more arm.
fn eval_closure(c: &Closure, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
    match *c {
        Closure::Diffuse => {
            if wi.z <= 0.0 || wo.z <= 0.0 {
                return (Vec3::ZERO, 0.0);
            }
            (Vec3::splat(FRAC_1_PI), cosine_hemisphere_pdf(wi.z))
        }
        Closure::Reflect {
            alpha,
            fresnel,
            beckmann,
        } => {
            if alpha < SMOOTH_ALPHA || wi.z <= 0.0 || wo.z <= 0.0 {
                return (Vec3::ZERO, 0.0);
            }
            let (f, pdf) = if beckmann {
                mf::beckmann::reflection_eval(wi, wo, alpha)
            } else {
                mf::reflection_eval(wi, wo, alpha)
            };
            let fr = if fresnel == Fresnel::One {
                Vec3::ONE
            } else {
                fresnel.eval(half_cos(wo, wi))
            };
            (fr * f, pdf)
        }
        Closure::Dielectric {
            alpha,
            eta,
            refl,
            trans,
            fresnel,
            beckmann,
        } => {
            if alpha < SMOOTH_ALPHA || wo.z <= 0.0 || wi.z == 0.0 {
                return (Vec3::ZERO, 0.0);
            }
            let facets = Facets { alpha, beckmann };
            eval_rough_dielectric(
                (wo, wi),
                facets,
                eta,
                (refl, trans),
                scalar_facets(eta, refl, trans, fresnel),
            )
        }
        Closure::Transparent => (Vec3::ZERO, 0.0),
        Closure::Translucent => {
            if wi.z >= 0.0 || wo.z <= 0.0 {
                return (Vec3::ZERO, 0.0);
            }
            (Vec3::splat(FRAC_1_PI), cosine_hemisphere_pdf(-wi.z))
        }
        Closure::Sheen { a, b } => {
            let (f, pdf) = sheen::microfiber_eval(wo, wi, a, b);
            (Vec3::splat(f), pdf)
        }
        Closure::Velvet { inv_sigma2 } => {
            let (f, pdf) = sheen::velvet_eval(wo, wi, inv_sigma2);
            (Vec3::splat(f), pdf)
        }
        Closure::Anisotropic { facets, fresnel } => {
            if is_delta(c) {
                return (Vec3::ZERO, 0.0);
            }
            let (f, pdf) = facets.reflection_eval(wi, wo);
            (fresnel.eval(half_cos(wo, wi)) * f, pdf)
        }
        Closure::DielectricRgb {
            alpha,
            eta,
            trans,
            fresnel,
            beckmann,
        } => {
            if alpha < SMOOTH_ALPHA || wo.z <= 0.0 || wi.z == 0.0 {
                return (Vec3::ZERO, 0.0);
            }
            let facet = rgb_facets(fresnel, trans);
            eval_rough_dielectric((wo, wi), Facets { alpha, beckmann }, eta, (Vec3::ONE, trans), facet)
        }
        Closure::OrenNayar(on) => {
            if wi.z <= 0.0 || wo.z <= 0.0 {
                return (Vec3::ZERO, 0.0);
            }
            (on.eval(wo, wi), cosine_hemisphere_pdf(wi.z))
        }
    }
}

/// Cycles' choice between a glass's reflection and refraction at a facet with RGB Fresnel
/// `f`: the average reflectance over the average of both.
#[inline]
fn rgb_reflect_probability(f: Vec3, trans: Vec3) -> f32 {
    let (r, t) = (f.element_sum(), ((Vec3::ONE - f) * trans).element_sum());
    if r + t <= 0.0 {
        0.0
    } else {
        r / (r + t)
    }
}

/// Probability of choosing reflection at a facet with Fresnel `f`.
#[inline]
fn reflect_probability(f: f32, refl: Vec3, trans: Vec3) -> f32 {
    let (r, t) = (f * refl.element_sum(), (1.0 - f) * trans.element_sum());
    if r + t <= 0.0 {
        0.0
    } else {
        r / (r + t)
    }
}

#[inline]
fn facet_fresnel(cos: f32, eta: f32, fresnel: bool) -> f32 {
    if fresnel {
        fresnel_dielectric(cos, eta)
    } else {
        0.0
    }
}

/// A dielectric's facet Fresnel (one for all channels) and its reflection probability,
/// at the cosine a facet is seen at.
fn scalar_facets(eta: f32, refl: Vec3, trans: Vec3, fresnel: bool) -> impl Fn(f32) -> (Vec3, f32) {
    move |cos| {
        let f = facet_fresnel(cos, eta, fresnel);
        (Vec3::splat(f), reflect_probability(f, refl, trans))
    }
}

/// The same for an RGB facet Fresnel.
fn rgb_facets(fresnel: Fresnel, trans: Vec3) -> impl Fn(f32) -> (Vec3, f32) {
    move |cos| {
        let f = fresnel.eval(cos);
        (f, rgb_reflect_probability(f, trans))
    }
}

/// Rough dielectric (Walter et al. 2007) without the 1/η² radiance scaling (§7.6): the
/// transmission term is written so that `f·|cos θi|/pdf = (1−F)·G2/G1` under VNDF sampling.
/// `facet` gives the Fresnel and the reflection probability at a facet's cosine.
fn eval_rough_dielectric(
    (wo, wi): (Vec3, Vec3),
    facets: Facets,
    eta: f32,
    (refl, trans): (Vec3, Vec3),
    facet: impl Fn(f32) -> (Vec3, f32),
) -> (Vec3, f32) {
    let alpha = facets.alpha;
    if wi.z > 0.0 {
        let h = (wi + wo).normalize();
        let (f, pr) = facet(wo.dot(h));
        let (r, pdf) = if facets.beckmann {
            mf::beckmann::reflection_eval(wi, wo, alpha)
        } else {
            (mf::reflection(wi, wo, alpha), mf::reflection_pdf(wi, wo, alpha))
        };
        return (refl * (f * r), pr * pdf);
    }
    let mut h = (wo + eta * wi).normalize();
    if h.z < 0.0 {
        h = -h;
    }
    let (oh, ih) = (wo.dot(h), wi.dot(h));
    // Both directions must see the facet from their own side.
    if oh <= 0.0 || ih >= 0.0 {
        return (Vec3::ZERO, 0.0);
    }
    let (f, pr) = facet(oh);
    let pt = 1.0 - pr;
    let denom = (oh + eta * ih) * (oh + eta * ih);
    let jacobian = eta * eta * ih.abs() / denom;
    let (dg, pdf_h) = facets.d_g2_pdf(wo, wi, h);
    let value = trans * ((Vec3::ONE - f) * dg * oh * ih.abs() * eta * eta / (wo.z * wi.z.abs() * denom));
    (value, pt * pdf_h * jacobian)
}

/// A rough interface's facets: GGX (sampled by visible normals) or Beckmann (by `D·cos θh`).
#[derive(Clone, Copy)]
struct Facets {
    alpha: f32,
    beckmann: bool,
}

impl Facets {
    /// `D(h)·G2(wi, wo)` and the density of `h` under [`Facets::sample`].
    #[inline]
    fn d_g2_pdf(self, wo: Vec3, wi: Vec3, h: Vec3) -> (f32, f32) {
        let a = self.alpha;
        if self.beckmann {
            let d = mf::beckmann::d(h, a);
            (d * mf::beckmann::g2(wi, wo, a), d * h.z.max(0.0))
        } else {
            (mf::d(h, a) * mf::g2(wi, wo, a), mf::pdf_vndf(wo, h, a))
        }
    }

    #[inline]
    fn sample(self, wo: Vec3, u: Vec2) -> Vec3 {
        if self.beckmann {
            mf::beckmann::sample_h(self.alpha, u)
        } else {
            mf::sample_vndf(wo, self.alpha, u)
        }
    }
}

/// A smooth reflection lobe's sample: the mirror direction, weighed by its Fresnel.
fn mirror(wo: Vec3, fresnel: Fresnel) -> BsdfSample {
    BsdfSample {
        wi: Vec3::new(-wo.x, -wo.y, wo.z),
        weight: fresnel.eval(wo.z),
        pdf: 0.0,
        delta: true,
        kind: BounceKind::Glossy,
    }
}

/// Samples one closure. For delta closures `weight` is `f·cos/pdf` of the closure alone.
/// Longer than 80 lines: one arm per closure kind, as in [`eval_closure`].
fn sample_closure(c: &Closure, wo: Vec3, u_rt: f32, u: Vec2) -> Option<BsdfSample> {
    let lobe = |wi: Vec3, kind| BsdfSample {
        wi,
        weight: Vec3::ZERO,
        pdf: 0.0,
        delta: false,
        kind,
    };
    match *c {
        Closure::Diffuse => Some(lobe(cosine_hemisphere(u), BounceKind::Diffuse)),
        // Cycles counts it as a transmission bounce (its label is transmit and diffuse).
        Closure::Translucent => Some(lobe(-cosine_hemisphere(u), BounceKind::Transmission)),
        // Cycles labels both sheens diffuse reflection.
        Closure::Sheen { a, b } => sheen::microfiber_sample(wo, a, b, u).map(|wi| lobe(wi, BounceKind::Diffuse)),
        Closure::Velvet { .. } => Some(lobe(sheen::velvet_sample(u), BounceKind::Diffuse)),
        Closure::OrenNayar(_) => Some(lobe(cosine_hemisphere(u), BounceKind::Diffuse)),
        Closure::Reflect {
            alpha,
            fresnel,
            beckmann,
        } => {
            if alpha < SMOOTH_ALPHA {
                return Some(mirror(wo, fresnel));
            }
            let h = Facets { alpha, beckmann }.sample(wo, u);
            let wi = reflect(wo, h);
            (wi.z > 0.0).then(|| lobe(wi, BounceKind::Glossy))
        }
        Closure::Dielectric {
            alpha,
            eta,
            refl,
            trans,
            fresnel,
            beckmann,
        } => {
            let facets = Facets { alpha, beckmann };
            let facet = scalar_facets(eta, refl, trans, fresnel);
            sample_dielectric(wo, facets, eta, (refl, trans), facet, (u_rt, u))
        }
        Closure::Transparent => Some(BsdfSample {
            weight: Vec3::ONE,
            delta: true,
            ..lobe(-wo, BounceKind::Transparent)
        }),
        Closure::Anisotropic { facets, fresnel } => {
            if is_delta(c) {
                // Cycles makes such a lobe a mirror (its eval flag is off below its α).
                return Some(mirror(wo, fresnel));
            }
            if wo.z <= 0.0 {
                return None;
            }
            let h = facets.sample_h(wo, u);
            if wo.dot(h) <= 0.0 {
                return None;
            }
            let wi = reflect(wo, h);
            (wi.z > 0.0).then(|| lobe(wi, BounceKind::Glossy))
        }
        Closure::DielectricRgb {
            alpha,
            eta,
            trans,
            fresnel,
            beckmann,
        } => {
            let facet = rgb_facets(fresnel, trans);
            sample_dielectric(
                wo,
                Facets { alpha, beckmann },
                eta,
                (Vec3::ONE, trans),
                facet,
                (u_rt, u),
            )
        }
    }
}

/// Samples a dielectric interface: a facet, then reflection or refraction by `u_rt`
/// against the tinted Fresnel weights (`facet` as for [`eval_rough_dielectric`]).
fn sample_dielectric(
    wo: Vec3,
    facets: Facets,
    eta: f32,
    (refl, trans): (Vec3, Vec3),
    facet: impl Fn(f32) -> (Vec3, f32),
    (u_rt, u): (f32, Vec2),
) -> Option<BsdfSample> {
    let smooth = facets.alpha < SMOOTH_ALPHA;
    let h = if smooth { Vec3::Z } else { facets.sample(wo, u) };
    // Facets drawn by D·cos θh (Beckmann) may face away from `wo`; visible ones do not.
    if facets.beckmann && wo.dot(h) <= 0.0 {
        return None;
    }
    let (f, pr) = facet(wo.dot(h));
    let (wi, kind, w) = if u_rt < pr {
        (reflect(wo, h), BounceKind::Glossy, refl * (f / pr))
    } else {
        (
            refract(wo, h, eta)?,
            BounceKind::Transmission,
            trans * ((Vec3::ONE - f) / (1.0 - pr)),
        )
    };
    let sample = BsdfSample {
        wi,
        weight: Vec3::ZERO,
        pdf: 0.0,
        delta: false,
        kind,
    };
    if smooth {
        return Some(BsdfSample {
            weight: w,
            delta: true,
            ..sample
        });
    }
    let ok = if kind == BounceKind::Glossy {
        wi.z > 0.0
    } else {
        wi.z < 0.0
    };
    ok.then_some(sample)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A light hidden from diffuse rays sees a diffuse-and-glossy BSDF as its glossy part
    /// alone, with the pdf of the whole (what MIS against the BSDF's own samples needs).
    #[test]
    fn excluded_closures_add_nothing_but_keep_their_pdf() {
        let glossy = Closure::Reflect {
            alpha: 0.3,
            fresnel: Fresnel::One,
            beckmann: false,
        };
        let mut both = Bsdf::default();
        both.push(Vec3::splat(0.5), Closure::Diffuse);
        both.push(Vec3::splat(0.5), glossy);
        both.finish();
        let mut alone = Bsdf::default();
        alone.push(Vec3::splat(0.5), glossy);
        alone.finish();
        let (wo, wi) = (
            Vec3::new(0.3, 0.1, 0.9).normalize(),
            Vec3::new(-0.2, 0.3, 0.8).normalize(),
        );
        let hidden = Excluded {
            diffuse: true,
            ..Excluded::default()
        };
        let (f, pdf) = both.eval_excluding(wo, wi, hidden);
        assert_eq!(f, alone.eval(wo, wi).0);
        assert_eq!(pdf, both.eval(wo, wi).1);
        // A glass goes only when both of its kinds are hidden.
        let glass = Closure::Dielectric {
            alpha: 0.1,
            eta: 1.5,
            refl: Vec3::ONE,
            trans: Vec3::ONE,
            fresnel: true,
            beckmann: false,
        };
        let glossy_only = Excluded {
            glossy: true,
            ..Excluded::default()
        };
        assert!(!glass.excluded_by(glossy_only));
        assert!(glass.excluded_by(Excluded {
            glossy: true,
            transmission: true,
            diffuse: false
        }));
    }

    /// A Diffuse + rough Glossy BSDF (with dielectric Fresnel or without), in either
    /// order or alone, is [`Standard`], whose eval and lobe choice give the bits of
    /// [`Bsdf`]'s; anything else is not.
    #[test]
    fn standard_bsdfs_evaluate_and_choose_as_bsdf_does() {
        let glossy = Closure::Reflect {
            alpha: 0.09,
            fresnel: Fresnel::One,
            beckmann: false,
        };
        let layer = |eta| Closure::Reflect {
            alpha: 0.16,
            fresnel: Fresnel::Dielectric(eta),
            beckmann: false,
        };
        let (wd, wg) = (Vec3::new(0.5, 0.3, 0.2), Vec3::new(0.2, 0.25, 0.3));
        let lobe_sets: [&[(Vec3, Closure)]; 7] = [
            &[(wd, Closure::Diffuse), (wg, glossy)],
            &[(wg, glossy), (wd, Closure::Diffuse)],
            &[(wd, Closure::Diffuse)],
            &[(wg, glossy)],
            &[(wg, layer(1.5)), (wd, Closure::Diffuse)],
            &[(wg, layer(1.0 / 1.5)), (wd, Closure::Diffuse)],
            &[(wg, layer(2.2))],
        ];
        let mut rng = crate::sampling::sampler::Rng::for_sample(1, 2, 3, 4);
        for lobes in lobe_sets {
            let mut b = Bsdf::default();
            for &(w, c) in lobes {
                b.push(w, c);
            }
            b.finish();
            let s = b.standard().expect("standard");
            for _ in 0..500 {
                let d = |r: &mut crate::sampling::sampler::Rng| {
                    Vec3::new(r.next_f32() - 0.5, r.next_f32() - 0.5, r.next_f32() - 0.2).normalize()
                };
                let (wo, wi) = (d(&mut rng), d(&mut rng));
                let (fa, pa) = b.eval(wo, wi);
                let (fb, pb) = s.eval(wo, wi);
                assert_eq!((fa, pa.to_bits()), (fb, pb.to_bits()), "{lobes:?}");
                if s.eta == 0.0 {
                    let (fc, pc) = s.eval_with::<false>(wo, wi);
                    assert_eq!((fc, pc.to_bits()), (fb, pb.to_bits()), "{lobes:?}");
                }
                let u = rng.next_f32();
                let chosen = b.sample(Vec3::Z, u, Vec2::new(0.3, 0.6)).unwrap().kind;
                assert_eq!(chosen == BounceKind::Glossy, s.samples_glossy(u), "{lobes:?} u {u}");
            }
        }
        let not_standard = [
            Closure::Reflect {
                alpha: 1e-5,
                fresnel: Fresnel::One,
                beckmann: false,
            },
            Closure::Reflect {
                alpha: 0.09,
                fresnel: Fresnel::Schlick(Vec3::splat(0.9)),
                beckmann: false,
            },
            Closure::Reflect {
                alpha: 0.09,
                fresnel: Fresnel::One,
                beckmann: true,
            },
            Closure::Transparent,
        ];
        for c in not_standard {
            let mut b = Bsdf::default();
            b.push(wd, Closure::Diffuse);
            b.push(wg, c);
            b.finish();
            assert!(b.standard().is_none(), "{c:?}");
        }
        let mut two_diffuse = Bsdf::default();
        two_diffuse.push(wd, Closure::Diffuse);
        two_diffuse.push(wg, Closure::Diffuse);
        two_diffuse.finish();
        assert!(two_diffuse.standard().is_none());
        assert!(Bsdf::default().standard().is_none());
    }

    #[test]
    fn fresnel_matches_the_measured_glass_table() {
        // conventions doc §7.6: R at 0°, 60°, 80° for IOR 1.5, and from inside at 40°
        let f = |deg: f32, eta: f32| fresnel_dielectric(deg.to_radians().cos(), eta);
        assert!((f(0.0, 1.5) - 0.04).abs() < 1e-5);
        assert!((f(60.0, 1.5) - 0.08919).abs() < 1e-4);
        assert!((f(80.0, 1.5) - 0.38770).abs() < 1e-4);
        assert!((f(40.0, 1.0 / 1.5) - 0.24529).abs() < 1e-4);
        assert_eq!(f(45.0, 1.0 / 1.5), 1.0);
    }

    #[test]
    fn snell_and_tir() {
        let n = Vec3::Z;
        let wo = Vec3::new(30f32.to_radians().sin(), 0.0, 30f32.to_radians().cos());
        let t = refract(wo, n, 1.5).unwrap();
        // sin θt = sin 30° / 1.5, on the far side, bent towards the normal
        assert!((t.x + 0.5 / 1.5).abs() < 1e-6 && t.z < 0.0);
        let steep = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos());
        assert!(refract(steep, n, 1.0 / 1.5).is_none());
        assert!((reflect(wo, n) - Vec3::new(-wo.x, 0.0, wo.z)).length() < 1e-6);
    }
}
#[test]
fn tmp_sizes() {
    eprintln!(
        "SIZES fresnel {} closure {} lobe {} bsdf {}",
        std::mem::size_of::<Fresnel>(),
        std::mem::size_of::<Closure>(),
        std::mem::size_of::<Lobe>(),
        std::mem::size_of::<Bsdf>()
    );
}

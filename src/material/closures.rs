//! From a material at a hit to the closures the path tracer samples: Blender's shader leaves
//! with their Mix/Add weights (`Material::lobes`), or, for files without them, lobes derived
//! from the Whitted parameters. Principled v2 is layered as measured (conventions §7.5).

use crate::material::anisotropic::{self, Aniso};
use crate::material::bsdf;
use crate::material::bsdf::{Bsdf, Closure, Fresnel, LobeFrame, Standard};
use crate::material::microfacet::{self as mf};
use crate::material::nodes::LobeGeometry;
use crate::material::oren_nayar::OrenNayar;
use crate::material::sheen;
use crate::material::thin_film::{self, ThinFilm};
use crate::material::Material;
use crate::math::{Frame, Vec3};
use crate::scene::desc::{Distribution, LobeDesc, LobeKind, MetalFresnel, PrincipledDesc, SheenModel, ThinFilmDesc};

/// The shading point's view of the hit, as the lobe builder needs it.
#[derive(Clone, Copy, Debug, Default)]
pub struct ShadingContext<'a> {
    /// cos θo against the shading normal (on `wo`'s side).
    pub mu_o: f32,
    /// The ray arrived from the outward side.
    pub front_face: bool,
    /// Filter Glossy: every microfacet α is raised to at least this (0 = off).
    pub alpha_min: f32,
    /// The colour texture at the hit (tint included), when the material has one.
    pub texture: Option<Vec3>,
    /// The lobes the material's node graph gives at the hit, in place of its own.
    pub lobes: Option<&'a [LobeDesc]>,
    /// Per graph lobe, its own normal and tangent (empty: all in the shading frame), with
    /// the shading frame (world to local) and `wo` in it, which they need.
    pub geometry: &'a [LobeGeometry],
    pub frame: Frame,
    pub wo: Vec3,
    /// The axes of the lobe being built, in the shading frame (from `geometry`; the
    /// default is the shading frame's).
    pub axes: LobeAxes,
}

/// A lobe's normal, the tangent and amount of its anisotropy, and a coat's normal, in the
/// shading frame.
#[derive(Clone, Copy, Debug)]
pub struct LobeAxes {
    pub n: Vec3,
    pub tangent: Vec3,
    pub anisotropy: f32,
    pub coat_n: Option<Vec3>,
}

impl Default for LobeAxes {
    fn default() -> Self {
        LobeAxes {
            n: Vec3::Z,
            tangent: Vec3::ZERO,
            anisotropy: 0.0,
            coat_n: None,
        }
    }
}

impl ShadingContext<'_> {
    /// The context of a lobe of geometry `g`: its axes, and μo about its own normal.
    fn about(&self, g: &LobeGeometry) -> Self {
        let n = self.frame.to_local(g.normal);
        let axes = LobeAxes {
            n,
            tangent: self.frame.to_local(g.tangent),
            anisotropy: g.anisotropy,
            coat_n: g.coat_normal.map(|c| self.frame.to_local(c)),
        };
        ShadingContext {
            mu_o: self.wo.dot(n).clamp(0.0, 1.0),
            axes,
            ..*self
        }
    }

    /// This context about normal `n` (in the shading frame), without anisotropy.
    fn about_normal(&self, n: Vec3) -> Self {
        ShadingContext {
            mu_o: self.wo.dot(n).clamp(0.0, 1.0),
            axes: LobeAxes {
                n,
                ..LobeAxes::default()
            },
            ..*self
        }
    }

    /// The frame of normal `n` (and `tangent`), unless it is the shading frame.
    fn lobe_frame(&self, n: Vec3, tangent: Option<Vec3>) -> Option<LobeFrame> {
        (n.z < 1.0 - 1e-6 || tangent.is_some()).then(|| LobeFrame::new(n, tangent))
    }

    /// The frame of the lobe's normal, without its tangent.
    fn base_frame(&self) -> Option<LobeFrame> {
        self.lobe_frame(self.axes.n, None)
    }

    /// An anisotropic lobe's facets and frame, for αx, αy from `alphas`; `None` when the
    /// lobe is isotropic (no anisotropy, or no tangent).
    fn anisotropic(&self, alphas: Option<(f32, f32)>, beckmann: bool) -> Option<(Aniso, Option<LobeFrame>)> {
        let (ax, ay) = alphas?;
        let t = Some(self.axes.tangent).filter(|t| t.length_squared() > 0.0)?;
        let facets = Aniso { ax, ay, beckmann };
        Some((facets, self.lobe_frame(self.axes.n, Some(t))))
    }
}

/// Closures and emitted radiance of a surface.
#[derive(Clone, Copy, Debug, Default)]
pub struct Shading {
    pub bsdf: Bsdf,
    pub emission: Vec3,
    /// The Holdout closures' summed weight: not a BSDF, it only matters where a camera
    /// ray meets it (elsewhere it absorbs).
    pub holdout: Vec3,
}

/// The seed exporter wrote `reflectivity = 0.15 × mix factor` (docs/exporter.md).
const SEED_REFLECTIVITY_SCALE: f32 = 0.15;

pub fn shade(m: &Material, ctx: &ShadingContext) -> Shading {
    let mut s = Shading::default();
    shade_into(m, ctx, &mut s);
    s
}

/// [`shade`] into `s`, which is overwritten: a path vertex reuses one, since filling a
/// fresh one (eight lobes) and copying it out was a quarter of building the BSDF.
pub fn shade_into(m: &Material, ctx: &ShadingContext, s: &mut Shading) {
    s.bsdf.clear();
    s.emission = Vec3::ZERO;
    s.holdout = Vec3::ZERO;
    if let Some(lobes) = ctx.lobes {
        if ctx.geometry.is_empty() {
            for l in lobes {
                push_lobe(l, ctx, false, s);
            }
        } else {
            for (l, g) in lobes.iter().zip(ctx.geometry) {
                push_lobe(l, &ctx.about(g), false, s);
            }
            s.bsdf.enter(None);
        }
    } else if m.lobes.is_empty() {
        s.emission = m.emission;
        whitted_lobes(m, ctx, s);
    } else {
        // The lobes carry the emission too (Emission leaves, Principled emission), so the
        // summary `material_emission` would count it twice.
        for l in &m.lobes {
            push_lobe(l, ctx, m.texture.is_some(), s);
        }
    }
    s.bsdf.finish();
}

/// A lobe's α: roughness², at least Filter Glossy's `alpha_min`.
fn alpha(roughness: f32, ctx: &ShadingContext) -> f32 {
    (roughness * roughness).max(ctx.alpha_min)
}

/// The film of `d`, when it is one (thicker than Cycles' cutoff), its IOR relative to the
/// medium on `wo`'s side: over a dielectric of IOR `ior` seen from inside (a glass's back
/// face), Cycles divides it by that IOR as it inverts the dielectric's.
fn film(d: ThinFilmDesc, ior: Option<f32>, ctx: &ShadingContext) -> Option<ThinFilm> {
    let ior_film = d.ior.max(1e-5);
    let ior_film = match ior {
        Some(ior) if !ctx.front_face => ior_film / ior.max(1.0 + 1e-4),
        _ => ior_film,
    };
    (d.thickness > thin_film::THICKNESS_CUTOFF).then_some(ThinFilm {
        thickness: d.thickness,
        ior: ior_film,
    })
}

fn eta(ior: f32, ctx: &ShadingContext) -> f32 {
    let ior = ior.max(1.0 + 1e-4);
    if ctx.front_face {
        ior
    } else {
        1.0 / ior
    }
}

/// Cycles' multiscatter energy compensation for mean Fresnel `f_avg`: only Multiscatter GGX
/// has it.
fn multiscatter(d: Distribution, mu_o: f32, a: f32, f_avg: Vec3) -> Vec3 {
    match d {
        Distribution::MultiGgx => mf::multiscatter(mu_o, a, f_avg),
        Distribution::Ggx | Distribution::Beckmann => Vec3::ONE,
    }
}

/// A Glossy BSDF: F = colour, and with Multiscatter GGX compensation with F_avg = colour.
fn glossy(s: &mut Shading, weight: Vec3, roughness: f32, distribution: Distribution, ctx: &ShadingContext) {
    let a = roughness * roughness;
    let stretch = (ctx.axes.anisotropy.abs() > 1e-4).then(|| anisotropic::glossy_alphas(a, ctx.axes.anisotropy));
    let facets = Facets {
        alpha: a,
        stretch,
        distribution,
        alpha_min: ctx.alpha_min,
    };
    reflect(s, ctx, facets, Fresnel::One, weight, weight);
}

/// A reflection lobe's facets: α, and αx, αy when anisotropic, as the material sets them,
/// and Filter Glossy's least α. The lobe itself is blurred to `alpha_min`, but its energy
/// compensation and the albedo it takes from the layers beneath keep the material's α:
/// Cycles sets those up with the closure and blurs the closure afterwards
/// (`surface_shader_prepare_closures`), without recomputing them.
#[derive(Clone, Copy)]
struct Facets {
    alpha: f32,
    stretch: Option<(f32, f32)>,
    distribution: Distribution,
    alpha_min: f32,
}

impl Facets {
    /// The facets of α `a` with Principled's (and the Metallic BSDF's) anisotropy.
    fn principled(a: f32, distribution: Distribution, ctx: &ShadingContext) -> Self {
        let amount = ctx.axes.anisotropy.clamp(0.0, 1.0);
        Facets {
            alpha: a,
            stretch: (amount > 0.0).then(|| anisotropic::principled_alphas(a, amount)),
            distribution,
            alpha_min: ctx.alpha_min,
        }
    }

    /// The blurred lobe's α (Cycles' `bsdf_microfacet_blur`: each α at least `alpha_min`).
    fn lobe_alpha(&self) -> f32 {
        self.alpha.max(self.alpha_min)
    }

    /// The α of the isotropic lobe with the same albedo (the one anisotropic lobes look
    /// their multiscatter terms up with, as Cycles does).
    fn mean_alpha(&self, ctx: &ShadingContext) -> f32 {
        match ctx.anisotropic(self.stretch, false) {
            Some((a, _)) => a.mean_alpha(),
            None => self.alpha,
        }
    }
}

/// Pushes a microfacet reflection of `facets` (anisotropic when they have αx, αy and the
/// lobe a tangent) and Fresnel `fresnel`, of weight `weight` times the multiscatter
/// compensation for mean Fresnel `f_avg`, and gives that compensation.
fn reflect(s: &mut Shading, ctx: &ShadingContext, facets: Facets, fresnel: Fresnel, f_avg: Vec3, weight: Vec3) -> Vec3 {
    let beckmann = facets.distribution == Distribution::Beckmann;
    match ctx.anisotropic(facets.stretch, beckmann) {
        Some((aniso, frame)) => {
            let ms = multiscatter(facets.distribution, ctx.mu_o, aniso.mean_alpha(), f_avg);
            let blurred = Aniso {
                ax: aniso.ax.max(facets.alpha_min),
                ay: aniso.ay.max(facets.alpha_min),
                ..aniso
            };
            s.bsdf.enter(frame);
            s.bsdf.push(
                ms * weight,
                Closure::Anisotropic {
                    facets: blurred,
                    fresnel,
                },
            );
            s.bsdf.enter(ctx.base_frame());
            ms
        }
        None => {
            let ms = multiscatter(facets.distribution, ctx.mu_o, facets.alpha, f_avg);
            let closure = Closure::Reflect {
                alpha: facets.lobe_alpha(),
                fresnel,
                beckmann,
            };
            s.bsdf.push(ms * weight, closure);
            ms
        }
    }
}

fn whitted_lobes(m: &Material, ctx: &ShadingContext, s: &mut Shading) {
    let albedo = ctx.texture.map_or(m.diffuse, |t| t * m.diffuse);
    let (k_diffuse, k_glossy, roughness) = seed_lobes(m);
    s.bsdf.push(albedo * k_diffuse, Closure::Diffuse);
    if k_glossy > 0.0 {
        glossy(s, m.specular * k_glossy, roughness, Distribution::MultiGgx, ctx);
    }
    if m.transparency > 0.0 {
        let w = Vec3::splat(m.transparency);
        let closure = Closure::Dielectric {
            alpha: alpha(0.0, ctx),
            eta: eta(m.ior, ctx),
            refl: Vec3::ONE,
            trans: Vec3::ONE,
            fresnel: true,
            beckmann: false,
        };
        s.bsdf.push(w, closure);
    }
}

/// The Diffuse and Glossy weights and the Glossy roughness of a material without lobes
/// (the seed's files), for [`whitted_lobes`] and [`Recipe::of`]. The roughness is the one
/// behind the material's Blinn-Phong exponent `n`: the inverse of
/// `material::blinn_phong_exponent`, `n = 2/α² − 2` with α = roughness².
fn seed_lobes(m: &Material) -> (f32, f32, f32) {
    let k_glossy = (m.reflectivity / SEED_REFLECTIVITY_SCALE).min(1.0 - m.transparency);
    let k_diffuse = (1.0 - k_glossy - m.transparency).max(0.0);
    let roughness = (2.0 / (m.shininess.max(0.0) + 2.0)).sqrt().sqrt();
    (k_diffuse, k_glossy, roughness)
}

fn push_lobe(l: &LobeDesc, ctx: &ShadingContext, has_texture: bool, s: &mut Shading) {
    let color = match (l.textured && has_texture, ctx.texture) {
        (true, Some(t)) => t,
        _ => l.color,
    };
    let w = color * l.weight;
    s.bsdf.enter(ctx.base_frame());
    match l.kind {
        LobeKind::Diffuse { roughness } => s.bsdf.push(w, diffuse(roughness, color, ctx)),
        LobeKind::Glossy {
            roughness,
            distribution,
        } => glossy(s, w, roughness, distribution, ctx),
        LobeKind::Glass {
            roughness,
            ior,
            distribution,
            ..
        }
        | LobeKind::Refraction {
            roughness,
            ior,
            distribution,
        } => {
            let glass_film = match l.kind {
                LobeKind::Glass { thin_film, .. } => film(thin_film, Some(ior), ctx),
                _ => None,
            };
            let (alpha, eta, beckmann) = (
                alpha(roughness, ctx),
                eta(ior, ctx),
                distribution == Distribution::Beckmann,
            );
            let closure = match glass_film {
                Some(film) => Closure::DielectricRgb {
                    alpha,
                    eta,
                    trans: Vec3::ONE,
                    fresnel: filmed_dielectric(eta, Vec3::ONE, film),
                    beckmann,
                },
                None => Closure::Dielectric {
                    alpha,
                    eta,
                    refl: Vec3::ONE,
                    trans: Vec3::ONE,
                    fresnel: matches!(l.kind, LobeKind::Glass { .. }),
                    beckmann,
                },
            };
            s.bsdf.push(w, closure);
        }
        LobeKind::Transparent => s.bsdf.push(w, Closure::Transparent),
        LobeKind::Translucent => s.bsdf.push(w, Closure::Translucent),
        LobeKind::Emission { strength } => s.emission += w * strength,
        LobeKind::Principled(p) => principled(&p, color, l.weight, ctx, s),
        LobeKind::Metallic {
            roughness,
            fresnel,
            distribution,
            thin_film,
        } => {
            let film = film(thin_film, None, ctx);
            metallic(fresnel, l.weight, roughness, distribution, film, ctx, s)
        }
        LobeKind::Sheen { roughness, model } => sheen_lobe(s, w, roughness, model, ctx),
        LobeKind::Holdout => s.holdout += w,
    }
}

/// A Sheen BSDF of weight `w` (its colour included). The microfiber lobe carries its albedo
/// in its weight; the closure is dropped where Cycles' fit is degenerate.
fn sheen_lobe(s: &mut Shading, w: Vec3, roughness: f32, model: SheenModel, ctx: &ShadingContext) {
    match model {
        SheenModel::Microfiber => {
            if let Some((a, b, albedo)) = sheen::microfiber(ctx.mu_o, roughness.clamp(0.0, 1.0)) {
                s.bsdf.push(w * albedo, Closure::Sheen { a, b });
            }
        }
        SheenModel::Ashikhmin => s.bsdf.push(
            w,
            Closure::Velvet {
                inv_sigma2: sheen::velvet_inv_sigma2(roughness),
            },
        ),
    }
}

/// Principled v2 (§7.5): coat over a linear Metallic blend of Schlick metal and a
/// dielectric that is part glass (Transmission) and part specular-over-diffuse.
fn principled(p: &PrincipledDesc, base: Vec3, weight: f32, ctx: &ShadingContext, s: &mut Shading) {
    let opacity = p.alpha.clamp(0.0, 1.0);
    s.bsdf.push(Vec3::splat(weight * (1.0 - opacity)), Closure::Transparent);
    let w = sheen_layer(p, ctx, weight * opacity, s);
    let (w, tint) = coat_layer(p, ctx, w, s);
    // Cycles: the emission lies under the alpha and the coat.
    s.emission += p.emission * (p.emission_strength * w) * tint;
    let a = p.roughness * p.roughness;
    let metallic = p.metallic.clamp(0.0, 1.0);
    let facets = Facets::principled(a, p.distribution, ctx);
    if metallic > 0.0 {
        let (fresnel, f_avg) = f82_metal(base, p.specular_tint);
        let fresnel = film(p.thin_film, None, ctx).map_or(fresnel, |film| filmed_f82(fresnel, film));
        reflect(s, ctx, facets, fresnel, f_avg, (w * metallic) * tint);
    }
    let dielectric = w * (1.0 - metallic);
    let transmission = p.transmission.clamp(0.0, 1.0);
    if transmission > 0.0 {
        // Cycles tints the transmission by √base: light crosses the colour twice.
        let trans = base.max(Vec3::ZERO).min(Vec3::ONE).powf(0.5);
        let e = eta(p.ior, ctx);
        // Cycles' generalized Schlick with F0 = F0(IOR)·Specular Tint (the IOR's own F0,
        // not Specular IOR Level's).
        let fresnel = match film(p.thin_film, Some(p.ior), ctx) {
            Some(film) => Some(filmed_dielectric(e, p.specular_tint, film)),
            None if p.specular_tint != Vec3::ONE => Some(Fresnel::DielectricTinted {
                eta: e,
                f0: (f0_of(e) * p.specular_tint.max(Vec3::ZERO)).min(Vec3::ONE),
            }),
            None => None,
        };
        let closure = match fresnel {
            Some(fresnel) => Closure::DielectricRgb {
                alpha: facets.lobe_alpha(),
                eta: e,
                trans,
                fresnel,
                beckmann: false,
            },
            None => Closure::Dielectric {
                alpha: facets.lobe_alpha(),
                eta: eta(p.ior, ctx),
                refl: Vec3::ONE,
                trans,
                fresnel: true,
                beckmann: false,
            },
        };
        s.bsdf.push(Vec3::splat(dielectric * transmission) * tint, closure);
    }
    let opaque = dielectric * (1.0 - transmission);
    let a_spec = specular_layer(p, facets, ctx, opaque, tint, s);
    let diffuse = diffuse(p.diffuse_roughness, base, ctx);
    s.bsdf.push(base * (opaque * (1.0 - a_spec)) * tint, diffuse);
}

/// A diffuse closure of roughness `roughness` and albedo `albedo`: Lambert, or Cycles'
/// Oren-Nayar from its threshold up.
fn diffuse(roughness: f32, albedo: Vec3, ctx: &ShadingContext) -> Closure {
    if roughness < 1e-5 {
        Closure::Diffuse
    } else {
        Closure::OrenNayar(OrenNayar::new(roughness, albedo, ctx.mu_o))
    }
}

/// Cycles' first Principled layer, the microfiber sheen (about the normal turned towards the
/// coat's by the coat weight): it takes its albedo's largest channel from the weight `w`
/// of all beneath, which it gives back.
fn sheen_layer(p: &PrincipledDesc, ctx: &ShadingContext, w: f32, s: &mut Shading) -> f32 {
    if p.sheen_weight <= 0.0 {
        return w;
    }
    let r = p.sheen_roughness.clamp(0.0, 1.0);
    let sheen_ctx = ctx.axes.coat_n.map(|c| {
        let n = ctx.axes.n.lerp(c, p.coat_weight.clamp(0.0, 1.0)).normalize_or_zero();
        ctx.about_normal(if n == Vec3::ZERO { ctx.axes.n } else { n })
    });
    let sheen_ctx = sheen_ctx.as_ref().unwrap_or(ctx);
    let Some((a, b, albedo)) = sheen::microfiber(sheen_ctx.mu_o, r) else {
        return w;
    };
    let sheen = p.sheen_tint.max(Vec3::ZERO) * (p.sheen_weight * albedo);
    s.bsdf.enter(sheen_ctx.base_frame());
    s.bsdf.push(sheen * w, Closure::Sheen { a, b });
    s.bsdf.enter(ctx.base_frame());
    w * (1.0 - sheen.max_element()).clamp(0.0, 1.0)
}

/// Principled's coat (about its Coat Normal) over the weight `w` beneath: the weight it
/// leaves, and its tint on everything beneath (1: untinted, and the products exact).
fn coat_layer(p: &PrincipledDesc, ctx: &ShadingContext, w: f32, s: &mut Shading) -> (f32, Vec3) {
    if p.coat_weight <= 0.0 {
        return (w, Vec3::ONE);
    }
    let coat_ctx = ctx.axes.coat_n.map(|c| ctx.about_normal(c));
    let cctx = coat_ctx.as_ref().unwrap_or(ctx);
    // The compensation and albedo take the coat's own α, the lobe Filter Glossy's (`Facets`).
    let a = p.coat_roughness * p.coat_roughness;
    // Like the specular layer, the coat is not inverted on a back face.
    let e = p.coat_ior.max(1.0 + 1e-4);
    let f_avg = Vec3::splat(mf::fresnel_avg(e));
    let ms = mf::multiscatter(cctx.mu_o, a, f_avg);
    let a_coat = mf::albedo_dielectric(cctx.mu_o, a, e) * ms.x;
    s.bsdf.enter(cctx.base_frame());
    s.bsdf.push(
        ms * (w * p.coat_weight),
        Closure::Reflect {
            alpha: a.max(cctx.alpha_min),
            fresnel: Fresnel::Dielectric(e),
            beckmann: false,
        },
    );
    s.bsdf.enter(ctx.base_frame());
    (w * (1.0 - p.coat_weight * a_coat.min(1.0)), coat_tint(p, cctx.mu_o))
}

/// F0 of a dielectric of relative index `eta`.
fn f0_of(eta: f32) -> Vec3 {
    Vec3::splat(((eta - 1.0) / (eta + 1.0)).powi(2))
}

/// The RGB facet Fresnel of a dielectric `eta` under `film`, its F0 tinted by `tint`
/// (Cycles' film branch of the generalized Schlick).
fn filmed_dielectric(eta: f32, tint: Vec3, film: ThinFilm) -> Fresnel {
    let f0 = (f0_of(eta) * tint.max(Vec3::ZERO)).min(Vec3::ONE);
    Fresnel::FilmTinted { eta, f0, film }
}

/// Cycles' coat tint at the cosine `mu_o`: `tint^(1/cos θt)` (the coat's colour along the
/// refracted path through a coat of unit thickness), mixed in by the coat's weight.
fn coat_tint(p: &PrincipledDesc, mu_o: f32) -> Vec3 {
    if p.coat_tint == Vec3::ONE {
        return Vec3::ONE;
    }
    let ior = p.coat_ior.max(1.0);
    let cos_t = (1.0 - (1.0 - mu_o * mu_o) / (ior * ior)).max(0.0).sqrt();
    let t = p.coat_tint.max(Vec3::ZERO).powf(1.0 / cos_t.max(1e-4));
    Vec3::ONE.lerp(t, p.coat_weight.clamp(0.0, 1.0))
}

/// The Fresnel of an F82-tint metal of colour `base` and edge tint `edge` (Schlick when the
/// tint is white), and its hemispherical average for the multiscatter compensation.
fn f82_metal(base: Vec3, edge: Vec3) -> (Fresnel, Vec3) {
    if edge == Vec3::ONE {
        return (Fresnel::Schlick(base), base + (Vec3::ONE - base) / 21.0);
    }
    let f0 = base.clamp(Vec3::ZERO, Vec3::ONE);
    let b = bsdf::fresnel_f82_tint_b(f0, edge.clamp(Vec3::ZERO, Vec3::ONE));
    (Fresnel::F82 { f0, b }, bsdf::fresnel_f82_average(f0, b))
}

/// An F82-tint metal's Fresnel ([`f82_metal`]) under `film` (Cycles' F82-tint model,
/// whose untinted case is Schlick's).
fn filmed_f82(fresnel: Fresnel, film: ThinFilm) -> Fresnel {
    match fresnel {
        Fresnel::Schlick(f0) => Fresnel::FilmF82 {
            f0: f0.clamp(Vec3::ZERO, Vec3::ONE),
            b: Vec3::ZERO,
            film,
        },
        Fresnel::F82 { f0, b } => Fresnel::FilmF82 { f0, b, film },
        other => other,
    }
}

/// Blender's Metallic BSDF: GGX with a metal's Fresnel, energy kept by the multiscatter
/// term with the Fresnel's average. A film changes the Fresnel but not that average:
/// Cycles keeps the filmless one for the compensation.
fn metallic(
    fresnel: MetalFresnel,
    weight: f32,
    roughness: f32,
    distribution: Distribution,
    film: Option<ThinFilm>,
    ctx: &ShadingContext,
    s: &mut Shading,
) {
    let a = roughness.clamp(0.0, 1.0).powi(2);
    let (fresnel, f_avg) = match fresnel {
        MetalFresnel::F82 { base, edge_tint } => {
            let base = base.clamp(Vec3::ZERO, Vec3::ONE);
            f82_metal(base, edge_tint.clamp(Vec3::ZERO, Vec3::ONE))
        }
        MetalFresnel::Conductor { ior, extinction } => {
            let (n, k) = (ior.max(Vec3::ZERO), extinction.max(Vec3::ZERO));
            (Fresnel::Conductor { n, k }, bsdf::fresnel_conductor_average(n, k))
        }
    };
    let fresnel = match (fresnel, film) {
        (Fresnel::Conductor { n, k }, Some(film)) => Fresnel::FilmConductor { n, k, film },
        (fresnel, Some(film)) => filmed_f82(fresnel, film),
        (fresnel, None) => fresnel,
    };
    let facets = Facets::principled(a, distribution, ctx);
    reflect(s, ctx, facets, fresnel, f_avg, Vec3::splat(weight));
}

/// Pushes the dielectric specular lobe with Specular IOR Level's F0 scaling and returns its
/// directional albedo A_spec(μo), whose largest channel the diffuse underneath loses.
/// Specular Tint (when the metal does not take all of it) tints its F0, the real Fresnel
/// remapped to [F0·tint, 1] as Cycles does; F stays linear in the real Fresnel, so the
/// albedo follows from the untinted one.
fn specular_layer(
    p: &PrincipledDesc,
    facets: Facets,
    ctx: &ShadingContext,
    weight: f32,
    tint: Vec3,
    s: &mut Shading,
) -> f32 {
    // Unlike a glass, the layer is the same seen from either face: Cycles inverts neither
    // its IOR nor its film's on a back face (a ray inside a cut-out ball meets it there).
    if let Some(film) = film(p.thin_film, None, ctx) {
        // A film's specular layer is isotropic (anisotropy and a film together are rare).
        return filmed_specular_layer(p, facets.alpha, ctx, weight * tint, film, s);
    }
    let Some(eta_eff) = specular_eta(p).filter(|_| weight > 0.0) else {
        return 0.0;
    };
    // Anisotropic facets' albedo is the isotropic one of their mean α.
    let a = facets.mean_alpha(ctx);
    let smooth = a < mf::SMOOTH_ALPHA;
    let f_avg = mf::fresnel_avg(eta_eff);
    if p.specular_tint == Vec3::ONE {
        let fresnel = Fresnel::Dielectric(eta_eff);
        let ms = reflect(s, ctx, facets, fresnel, Vec3::splat(f_avg), weight * tint);
        let a_spec = if smooth {
            bsdf::fresnel_dielectric(ctx.mu_o, eta_eff)
        } else {
            mf::albedo_dielectric(ctx.mu_o, a, eta_eff) * ms.x
        };
        return a_spec.clamp(0.0, 1.0);
    }
    let f0 = (p.specular_tint.max(Vec3::ZERO) * ((eta_eff - 1.0) / (eta_eff + 1.0)).powi(2)).min(Vec3::ONE);
    let remap = |share: f32| f0 + (Vec3::ONE - f0) * share;
    let fresnel = Fresnel::DielectricTinted { eta: eta_eff, f0 };
    let f_avg = remap(bsdf::fresnel_remap_share(f_avg, eta_eff));
    let ms = reflect(s, ctx, facets, fresnel, f_avg, weight * tint);
    let a_spec = if smooth {
        remap(bsdf::fresnel_remap_share(
            bsdf::fresnel_dielectric(ctx.mu_o, eta_eff),
            eta_eff,
        ))
    } else {
        // ∫ (f0 + (1 − f0)·(F − F0)/(1 − F0)) over the lobe: f0·E + (1 − f0)·(A_F − F0·E)/(1 − F0).
        let e = mf::albedo_e(ctx.mu_o, a);
        let real_f0 = ((eta_eff - 1.0) / (eta_eff + 1.0)).powi(2);
        let share = (mf::albedo_dielectric(ctx.mu_o, a, eta_eff) - real_f0 * e) / (1.0 - real_f0);
        (f0 * e + (Vec3::ONE - f0) * share) * ms
    };
    a_spec.max_element().clamp(0.0, 1.0)
}

/// [`specular_layer`] under a film, of weight `weight`. Cycles keeps the layer where the
/// film alone reflects (an IOR of 1, or Specular IOR Level 0: a dielectric of IOR 1) and
/// its multiscatter compensation as without the film. Lacking a table of the film's
/// albedo, it estimates the layer's albedo by the film's reflectance at `wo` times the
/// compensation's darkening (`bsdf_microfacet_estimate_albedo`'s fallback), which is what
/// the diffuse loses.
fn filmed_specular_layer(
    p: &PrincipledDesc,
    a: f32,
    ctx: &ShadingContext,
    weight: Vec3,
    film: ThinFilm,
    s: &mut Shading,
) -> f32 {
    if weight.max_element() <= 0.0 {
        return 0.0;
    }
    let eta_eff = specular_eta(p).unwrap_or(1.0);
    let real_f0 = ((eta_eff - 1.0) / (eta_eff + 1.0)).powi(2);
    let f0 = (p.specular_tint.max(Vec3::ZERO) * real_f0).min(Vec3::ONE);
    let share = bsdf::fresnel_remap_share(mf::fresnel_avg(eta_eff), eta_eff);
    let ms = multiscatter(p.distribution, ctx.mu_o, a, f0 + (Vec3::ONE - f0) * share);
    s.bsdf.push(
        ms * weight,
        Closure::Reflect {
            // Blurred, while the compensation keeps the layer's own α (`Facets`).
            alpha: a.max(ctx.alpha_min),
            fresnel: Fresnel::FilmTinted { eta: eta_eff, f0, film },
            beckmann: false,
        },
    );
    // Cycles' darkening is the compensation over its energy scale 1/E.
    let darkening = if p.distribution == Distribution::MultiGgx && a >= mf::SMOOTH_ALPHA {
        ms * mf::albedo_e(ctx.mu_o, a)
    } else {
        Vec3::ONE
    };
    let f = thin_film::tinted_reflectance(film, eta_eff, f0, ctx.mu_o);
    (f * darkening).max_element().clamp(0.0, 1.0)
}

/// The relative IOR of Principled's specular layer, on either face, as Cycles derives it:
/// the IOR, or at a Specular IOR Level other than 0.5 the IOR whose F0 is the IOR's scaled
/// by `2 × level` (kept below 1 for an IOR below 1); `None` when it is 1 (no layer).
fn specular_eta(p: &PrincipledDesc) -> Option<f32> {
    let ior = p.ior.max(1e-5);
    let level = p.specular_ior_level.max(0.0);
    let eta = if level == 0.5 {
        ior
    } else {
        let f0 = ((ior - 1.0) / (ior + 1.0)).powi(2) * 2.0 * level;
        let sf0 = f0.clamp(0.0, 0.99).sqrt();
        let eta = (1.0 + sf0) / (1.0 - sf0);
        if ior < 1.0 {
            1.0 / eta
        } else {
            eta
        }
    };
    (eta != 1.0).then_some(eta)
}

/// How a material whose closures are always one Diffuse and one rough Glossy lobe (or
/// either alone, and no emission), or a Principled BSDF that is a rough dielectric
/// specular layer over diffuse alone, makes them at a hit, as plain numbers: the path
/// tracer builds the [`Standard`] BSDF of many hits at once from it ([`Recipe::build`])
/// instead of walking the material's lobe list at each. [`shade_into`] gives the same bits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Recipe {
    pub diffuse: Option<RecipeLobe>,
    /// The Glossy lobe and its roughness (α = roughness², at least [`mf::SMOOTH_ALPHA`]).
    pub glossy: Option<(RecipeLobe, f32)>,
    /// The Glossy lobe comes first in the material's list (which lobe a sample takes
    /// depends on the order).
    pub glossy_first: bool,
    /// Principled's specular layer: the Glossy lobe's Fresnel, and the share of the
    /// diffuse it leaves (`1 − A_spec`).
    pub specular: Option<SpecularLayer>,
    /// The diffuse weight's factor besides `1 − A_spec`: Principled's opaque share with a
    /// specular layer, 1 otherwise (without a layer, the diffuse lobe's weight holds it).
    pub diffuse_scale: f32,
}

/// A dielectric specular layer's relative index and its hemispherical average Fresnel
/// (the same from either face).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpecularLayer {
    pub eta: f32,
    pub f_avg: f32,
}

/// A lobe's weight before the hit's texture: `colour × weight`, where the colour is
/// replaced by the texture, or tinted by it, or left as it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecipeLobe {
    pub color: Vec3,
    pub weight: f32,
    pub texture: TextureUse,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextureUse {
    Ignore,
    /// Node-described lobes: the texture is the colour.
    Replace,
    /// Whitted-derived diffuse: the texture times the colour.
    Tint,
}

impl RecipeLobe {
    #[inline]
    fn weight(&self, texture: Option<Vec3>) -> Vec3 {
        match (self.texture, texture) {
            (TextureUse::Replace, Some(t)) => t * self.weight,
            (TextureUse::Tint, Some(t)) => (t * self.color) * self.weight,
            _ => self.color * self.weight,
        }
    }
}

/// What [`Recipe::build`] needs of one hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecipeInputs {
    /// The lobes' weights before multiscatter (zero for an absent lobe).
    pub diffuse: Vec3,
    pub glossy: Vec3,
    /// The Glossy lobe's roughness (1 when it has none: a finite stand-in).
    pub roughness: f32,
    pub glossy_first: bool,
    pub alpha_min: f32,
    /// [`Recipe::diffuse_scale`], and the specular layer's relative index on this side
    /// and its average Fresnel (both 0 without one; the Fresnel average is the material's,
    /// looked up once rather than per vertex).
    pub diffuse_scale: f32,
    pub eta: f32,
    pub f_avg: f32,
}

impl Recipe {
    /// The recipe of `m`, when its closures are always [`Standard`].
    pub fn of(m: &Material) -> Option<Recipe> {
        // A holdout object's camera hits are not a BSDF's (its holdout lobes, any
        // material's, fall to the last arm below).
        if m.graph.is_some() || m.object_holdout {
            return None;
        }
        let smooth = |r: f32| r * r < mf::SMOOTH_ALPHA;
        if m.lobes.is_empty() {
            // `whitted_lobes`: a Diffuse and, with some reflectivity, a Glossy lobe.
            let (k_diffuse, k_glossy, roughness) = seed_lobes(m);
            if m.transparency > 0.0 || m.emission.max_element() > 0.0 || (k_glossy > 0.0 && smooth(roughness)) {
                return None;
            }
            let diffuse = RecipeLobe {
                color: m.diffuse,
                weight: k_diffuse,
                texture: TextureUse::Tint,
            };
            let specular = RecipeLobe {
                color: m.specular,
                weight: k_glossy,
                texture: TextureUse::Ignore,
            };
            return Some(Recipe {
                diffuse: Some(diffuse),
                glossy: (k_glossy > 0.0).then_some((specular, roughness)),
                glossy_first: false,
                specular: None,
                diffuse_scale: 1.0,
            });
        }
        if let [l] = m.lobes.as_slice() {
            if let LobeKind::Principled(p) = &l.kind {
                return principled_recipe(p, l, m.texture.is_some());
            }
        }
        let mut r = Recipe {
            diffuse: None,
            glossy: None,
            glossy_first: false,
            specular: None,
            diffuse_scale: 1.0,
        };
        for l in &m.lobes {
            let lobe = RecipeLobe {
                color: l.color,
                weight: l.weight,
                texture: if l.textured && m.texture.is_some() {
                    TextureUse::Replace
                } else {
                    TextureUse::Ignore
                },
            };
            match l.kind {
                // Lambert only: a rough one is Oren-Nayar.
                LobeKind::Diffuse { roughness } if r.diffuse.is_none() && roughness < 1e-5 => r.diffuse = Some(lobe),
                LobeKind::Glossy {
                    roughness,
                    distribution: Distribution::MultiGgx,
                } if r.glossy.is_none() && !smooth(roughness) => {
                    r.glossy_first = r.diffuse.is_none();
                    r.glossy = Some((lobe, roughness));
                }
                _ => return None,
            }
        }
        Some(r)
    }

    /// The inputs of [`Recipe::build`] at a hit with colour texture `texture` and Filter
    /// Glossy's `alpha_min` (the same on either face).
    #[inline]
    pub fn inputs(&self, texture: Option<Vec3>, alpha_min: f32) -> RecipeInputs {
        let (glossy, roughness) = match self.glossy {
            Some((l, r)) => (l.weight(texture), r),
            None => (Vec3::ZERO, 1.0),
        };
        let (eta, f_avg) = self.specular.map_or((0.0, 0.0), |l| (l.eta, l.f_avg));
        RecipeInputs {
            diffuse: self.diffuse.map_or(Vec3::ZERO, |l| l.weight(texture)),
            glossy,
            roughness,
            glossy_first: self.glossy_first,
            alpha_min,
            diffuse_scale: self.diffuse_scale,
            eta,
            f_avg,
        }
    }

    /// The directional albedo of the single-scattering specular layer at `mu_o`, which
    /// [`Recipe::build_with`] takes (0 without a layer). Apart so that loops over hits of
    /// which none has a layer can leave out its table lookups.
    #[inline(always)]
    pub fn layer_albedo(x: &RecipeInputs, mu_o: f32) -> f32 {
        if x.eta > 0.0 {
            mf::albedo_dielectric(mu_o, x.roughness * x.roughness, x.eta)
        } else {
            0.0
        }
    }

    /// The BSDF [`shade_into`] builds (as [`Bsdf::standard`] gives it) where `wo` makes
    /// the cosine `mu_o` with the shading normal ([`ShadingContext`]), or `None` when both
    /// lobes are black.
    #[inline(always)]
    pub fn build(x: &RecipeInputs, mu_o: f32) -> Option<Standard> {
        if x.eta > 0.0 {
            Self::build_with::<true>(x, mu_o, Self::layer_albedo(x, mu_o))
        } else {
            Self::build_with::<false>(x, mu_o, 0.0)
        }
    }

    /// [`Recipe::build`] given [`Recipe::layer_albedo`]. `LAYERED = false` promises that
    /// `x` has no specular layer (`eta == 0`, hence `diffuse_scale == 1`), and leaves the
    /// layer's arithmetic out. Branch-free, for loops over many hits.
    #[inline(always)]
    pub fn build_with<const LAYERED: bool>(x: &RecipeInputs, mu_o: f32, layer_albedo: f32) -> Option<Standard> {
        // The compensation keeps the material's α, the lobe takes Filter Glossy's (`Facets`).
        let a_energy = x.roughness * x.roughness;
        let a = a_energy.max(x.alpha_min);
        // Cycles' multiscatter takes the lobe colour as F_avg for Glossy, the dielectric's
        // average Fresnel for Principled (`specular_layer`).
        let layered = LAYERED && x.eta > 0.0;
        let f_avg = if layered { Vec3::splat(x.f_avg) } else { x.glossy };
        let ms = mf::multiscatter(mu_o, a_energy, f_avg);
        let g = x.glossy * ms;
        let diffuse = if LAYERED {
            // Without a layer, `diffuse_scale` is 1 and `a_spec` 0, which leave the bits.
            let a_spec = if layered {
                (layer_albedo * ms.x).clamp(0.0, 1.0)
            } else {
                0.0
            };
            x.diffuse * (x.diffuse_scale * (1.0 - a_spec))
        } else {
            x.diffuse
        };
        // `Bsdf::push` drops black lobes.
        let has_d = diffuse.max_element() > 0.0;
        let has_g = g.max_element() > 0.0;
        let d = if has_d { diffuse } else { Vec3::ZERO };
        let g = if has_g { g } else { Vec3::ZERO };
        // `Bsdf::finish`: the sum in either order is the same.
        let (sum_d, sum_g) = (d.element_sum(), g.element_sum());
        let total = sum_d + sum_g;
        let (select_diffuse, select_glossy) = (sum_d / total, sum_g / total);
        let both = has_d && has_g;
        let first_glossy = if both { x.glossy_first } else { has_g };
        let first_select = if first_glossy { select_glossy } else { select_diffuse };
        let s = Standard {
            diffuse: d,
            glossy: g,
            alpha: if has_g { a } else { 1.0 },
            eta: if has_g { x.eta } else { 0.0 },
            select_diffuse: if has_d { select_diffuse } else { 0.0 },
            select_glossy: if has_g { select_glossy } else { 0.0 },
            second_from: if both { first_select } else { f32::INFINITY },
            first_glossy,
            second_glossy: both && !first_glossy,
        };
        (has_d || has_g).then_some(s)
    }
}

/// The recipe of a material that is one Principled BSDF `p` (lobe `l`), when it is a rough
/// specular layer over diffuse alone: opaque, without metal, transmission, coat or
/// emission. Its weights are those of [`principled`] and [`specular_layer`].
fn principled_recipe(p: &PrincipledDesc, l: &LobeDesc, has_texture: bool) -> Option<Recipe> {
    let opacity = p.alpha.clamp(0.0, 1.0);
    let (metallic, transmission) = (p.metallic.clamp(0.0, 1.0), p.transmission.clamp(0.0, 1.0));
    let emits = (p.emission * (p.emission_strength * l.weight)).max_element() > 0.0;
    let smooth = p.roughness * p.roughness < mf::SMOOTH_ALPHA;
    let plain = p.distribution == Distribution::MultiGgx
        && p.sheen_weight <= 0.0
        && p.diffuse_roughness < 1e-5
        && p.specular_tint == Vec3::ONE
        && p.thin_film.thickness <= thin_film::THICKNESS_CUTOFF;
    if opacity < 1.0 || metallic > 0.0 || transmission > 0.0 || p.coat_weight > 0.0 || emits || smooth || !plain {
        return None;
    }
    // `principled`'s `weight · opacity · (1 − metallic) · (1 − transmission)`, each factor
    // past the weight exactly 1 here.
    let opaque = l.weight;
    let texture = if l.textured && has_texture {
        TextureUse::Replace
    } else {
        TextureUse::Ignore
    };
    let specular = specular_eta(p).filter(|_| opaque > 0.0).map(|eta| SpecularLayer {
        eta,
        f_avg: mf::fresnel_avg(eta),
    });
    let white = RecipeLobe {
        color: Vec3::ONE,
        weight: opaque,
        texture: TextureUse::Ignore,
    };
    // `base × (opaque × (1 − A_spec))`: without a layer, `base × opaque` (× 1 is exact).
    let (base_weight, diffuse_scale) = if specular.is_some() {
        (1.0, opaque)
    } else {
        (opaque, 1.0)
    };
    let base = RecipeLobe {
        color: l.color,
        weight: base_weight,
        texture,
    };
    Some(Recipe {
        diffuse: Some(base),
        glossy: specular.map(|_| (white, p.roughness)),
        glossy_first: true,
        specular,
        diffuse_scale,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A material with every field set, for the tests to change.
    fn plain() -> Material {
        Material {
            diffuse: Vec3::splat(0.8),
            diffuse_weight: 1.0,
            specular_weight: 0.0,
            specular: Vec3::ONE,
            shininess: 50.0,
            reflectivity: 0.0,
            transparency: 0.0,
            ior: 1.45,
            ambient: Vec3::ZERO,
            emission: Vec3::ZERO,
            texture: None,
            bump: None,
            lobes: Vec::new(),
            graph: None,
            shader_holdout: None,
            object_holdout: false,
        }
    }

    /// A Holdout lobe is no BSDF: its weight is the shading's holdout, and a material with
    /// one, or a holdout object, never takes the lanes' route.
    #[test]
    fn a_holdout_is_a_weight_beside_the_bsdf() {
        let lobe = |weight, kind| LobeDesc {
            weight,
            color: Vec3::ONE,
            textured: false,
            kind,
        };
        let diffuse = lobe(0.75, LobeKind::Diffuse { roughness: 0.0 });
        let m = Material {
            lobes: vec![lobe(0.25, LobeKind::Holdout), diffuse],
            shader_holdout: Some(0.25),
            ..plain()
        };
        let s = shade(&m, &ShadingContext::default());
        assert_eq!(s.holdout, Vec3::splat(0.25));
        assert_eq!(s.bsdf.lobes().len(), 1);
        assert_eq!(s.bsdf.lobes()[0].weight, Vec3::splat(0.75));
        assert!(Recipe::of(&m).is_none());
        let object = Material {
            lobes: vec![diffuse],
            object_holdout: true,
            ..plain()
        };
        assert!(Recipe::of(&Material {
            object_holdout: false,
            ..object.clone()
        })
        .is_some());
        assert!(Recipe::of(&object).is_none() && object.may_hold_out());
        assert_eq!((object.holdout_at_rest(), m.holdout_at_rest()), (1.0, 0.25));
    }

    /// A seed file's glossy lobe (glossiness = 1 − roughness) keeps its roughness in the
    /// path tracer: the material holds the Blinn-Phong exponent, which the lobe inverts.
    #[test]
    fn seed_glossiness_gives_the_glossy_lobe_its_roughness() {
        for roughness in [0.1f32, 0.14, 0.3, 0.6] {
            let d = crate::scene::desc::MaterialDesc {
                glossiness: 1.0 - roughness,
                reflectivity: 0.05,
                ..Default::default()
            };
            let m = Material::from_desc(&d, |_, _| unreachable!()).unwrap();
            let ctx = ShadingContext {
                mu_o: 1.0,
                front_face: true,
                alpha_min: 0.0,
                texture: None,
                lobes: None,
                ..Default::default()
            };
            let glossy = shade(&m, &ctx).bsdf.lobes().iter().find_map(|l| match l.closure {
                Closure::Reflect { alpha, .. } => Some(alpha),
                _ => None,
            });
            let alpha = glossy.expect("a glossy lobe");
            assert!(
                (alpha - roughness * roughness).abs() < 1e-4 * roughness,
                "{roughness}: α {alpha}"
            );
        }
    }

    /// A recipe builds the BSDF `shade_into` builds, field for field, for seed-style,
    /// node-style and Principled materials, textured or not, over the hit's angle, both
    /// faces and Filter Glossy.
    #[test]
    fn recipes_build_what_shade_into_builds() {
        use crate::material::texture::Checker;
        use crate::material::{ColorTexture, Coordinates, TextureSource};
        let mut seed = plain();
        seed.diffuse = Vec3::new(0.6, 0.3, 0.2);
        seed.specular = Vec3::new(0.9, 0.8, 0.7);
        seed.reflectivity = 0.05;
        seed.shininess = 60.0;
        let mut matte = seed.clone();
        matte.reflectivity = 0.0;
        let lobe = |kind, color: Vec3, weight, textured| LobeDesc {
            weight,
            color,
            textured,
            kind,
        };
        let mut nodes = plain();
        nodes.lobes = vec![
            lobe(
                LobeKind::Glossy {
                    roughness: 0.3,
                    distribution: Distribution::MultiGgx,
                },
                Vec3::new(0.8, 0.7, 0.6),
                0.25,
                false,
            ),
            lobe(
                LobeKind::Diffuse { roughness: 0.0 },
                Vec3::new(0.2, 0.5, 0.3),
                0.75,
                true,
            ),
        ];
        let mut textured = nodes.clone();
        textured.texture = Some(ColorTexture {
            source: TextureSource::Checker(Checker {
                color1: Vec3::ZERO,
                color2: Vec3::ONE,
                scale: 5.0,
            }),
            coordinates: Coordinates::Uv,
            mapping: None,
            tint: Vec3::ONE,
        });
        let mut seed_textured = seed.clone();
        seed_textured.texture = textured.texture.clone();
        let mut black_glossy = nodes.clone();
        black_glossy.lobes[0].color = Vec3::ZERO;
        let checker = textured.texture.clone();
        let base = Vec3::new(0.7, 0.4, 0.1);
        let principled = |p: PrincipledDesc, weight, textured: bool| {
            let mut m = plain();
            m.lobes = vec![lobe(LobeKind::Principled(p), base, weight, textured)];
            m.texture = checker.clone().filter(|_| textured);
            m
        };
        let plastic = principled(PrincipledDesc::default(), 1.0, false);
        let mixed_in = principled(PrincipledDesc::default(), 0.6, true);
        let rough_ior = principled(
            PrincipledDesc {
                roughness: 0.8,
                ior: 1.33,
                specular_ior_level: 0.9,
                ..PrincipledDesc::default()
            },
            1.0,
            false,
        );
        // Specular IOR Level 0: no layer, and the lobe weight scales the diffuse alone.
        let no_layer = principled(
            PrincipledDesc {
                specular_ior_level: 0.0,
                ..PrincipledDesc::default()
            },
            0.7,
            false,
        );
        let materials = [
            seed,
            seed_textured,
            matte,
            nodes,
            textured,
            black_glossy,
            plastic.clone(),
            mixed_in,
            rough_ior,
            no_layer,
        ];
        for m in materials {
            let recipe = Recipe::of(&m).expect("a recipe");
            for (k, mu_o) in [0.05f32, 0.4, 0.93, 1.0].into_iter().enumerate() {
                for (alpha_min, front_face) in [(0.0, true), (0.2, true), (0.0, false), (0.3, false)] {
                    let texture = m.texture.as_ref().map(|_| Vec3::new(0.1, 0.9, 0.4 * k as f32));
                    let ctx = ShadingContext {
                        mu_o,
                        front_face,
                        alpha_min,
                        texture,
                        lobes: None,
                        ..Default::default()
                    };
                    let mut s = Shading::default();
                    shade_into(&m, &ctx, &mut s);
                    let built = Recipe::build(&recipe.inputs(texture, alpha_min), mu_o);
                    let what = format!("{m:?} mu {mu_o} alpha_min {alpha_min} front {front_face}");
                    assert_eq!(built, s.bsdf.standard(), "{what}");
                    // The Principled layer's Fresnel and its albedo's toll on the diffuse.
                    if let Some(layer) = recipe.specular {
                        let built = built.unwrap();
                        assert_eq!(built.eta, layer.eta, "{what}");
                        let unlayered = texture.unwrap_or(base).x * m.lobes[0].weight;
                        assert!(built.diffuse.x < unlayered, "{what}: {}", built.diffuse);
                    }
                }
            }
        }
        // No recipe for glass, emission, a mirror, or a Principled BSDF with a lobe that is
        // not a rough specular layer over diffuse.
        let mut glass = plain();
        glass.transparency = 0.5;
        let mut lamp = plain();
        lamp.emission = Vec3::ONE;
        let mut mirror = plain();
        mirror.lobes = vec![lobe(
            LobeKind::Glossy {
                roughness: 0.0,
                distribution: Distribution::MultiGgx,
            },
            Vec3::ONE,
            1.0,
            false,
        )];
        let d = PrincipledDesc::default();
        let principled_others = [
            PrincipledDesc { metallic: 0.5, ..d },
            PrincipledDesc { transmission: 1.0, ..d },
            PrincipledDesc { coat_weight: 0.2, ..d },
            PrincipledDesc {
                emission_strength: 1.0,
                ..d
            },
            PrincipledDesc { alpha: 0.5, ..d },
            PrincipledDesc { roughness: 0.0, ..d },
        ]
        .map(|p| principled(p, 1.0, false));
        let mut two = plastic;
        two.lobes
            .push(lobe(LobeKind::Diffuse { roughness: 0.0 }, Vec3::ONE, 0.5, false));
        for m in [glass, lamp, mirror, two].into_iter().chain(principled_others) {
            assert!(Recipe::of(&m).is_none(), "{m:?}");
        }
    }

    /// A film on Principled reaches its metal, specular and transmission (relative to the
    /// glass on a back face), and takes the material off the recipe path; thinner than
    /// Cycles' cutoff, it is no film.
    #[test]
    fn principled_films_reach_every_lobe_cycles_puts_them_on() {
        let with = |thickness: f32, metallic: f32, transmission: f32| {
            let p = PrincipledDesc {
                metallic,
                transmission,
                thin_film: ThinFilmDesc { thickness, ior: 1.4 },
                ..PrincipledDesc::default()
            };
            let mut m = plain();
            m.lobes = vec![LobeDesc {
                weight: 1.0,
                color: Vec3::splat(0.5),
                textured: false,
                kind: LobeKind::Principled(p),
            }];
            m
        };
        assert!(Recipe::of(&with(0.1, 0.0, 0.0)).is_some());
        assert!(Recipe::of(&with(300.0, 0.0, 0.0)).is_none());
        for front_face in [true, false] {
            let ctx = ShadingContext {
                mu_o: 0.7,
                front_face,
                ..ShadingContext::default()
            };
            let films: Vec<_> = shade(&with(300.0, 0.5, 0.5), &ctx)
                .bsdf
                .lobes()
                .iter()
                .filter_map(|l| match l.closure {
                    Closure::Reflect {
                        fresnel: Fresnel::FilmF82 { film, .. } | Fresnel::FilmTinted { film, .. },
                        ..
                    }
                    | Closure::DielectricRgb {
                        fresnel: Fresnel::FilmTinted { film, .. },
                        ..
                    } => Some(film),
                    _ => None,
                })
                .collect();
            assert_eq!(films.len(), 3, "{front_face}");
            // Only the transmission's film is seen relative to the glass from inside; the
            // metal's and the specular layer's are the same on both faces, as in Cycles.
            let glass = if front_face { 1.4 } else { 1.4 / 1.5 };
            assert_eq!(films.iter().map(|f| f.ior).collect::<Vec<_>>(), [1.4, glass, 1.4]);
            let none = shade(&with(0.1, 0.5, 0.5), &ctx);
            assert!(!format!("{:?}", none.bsdf.lobes()).contains("Film"));
        }
    }

    /// A material of one green Principled lobe.
    fn green_principled(p: PrincipledDesc) -> Material {
        let mut m = plain();
        m.lobes = vec![LobeDesc {
            weight: 1.0,
            color: Vec3::new(0.2, 0.8, 0.3),
            textured: false,
            kind: LobeKind::Principled(p),
        }];
        m
    }

    #[test]
    fn filter_glossy_blurs_lobes_but_not_their_energy_terms() {
        // Cycles blurs a closure after its setup has fixed its multiscatter compensation
        // and the albedo the layers beneath lose, and does not recompute them. Recomputed
        // at the blurred α, a metal seen after a diffuse bounce came out a few percent bright.
        let p = PrincipledDesc {
            roughness: 0.3,
            coat_weight: 0.5,
            coat_roughness: 0.2,
            ..PrincipledDesc::default()
        };
        let m = green_principled(p);
        let lobes = |alpha_min| {
            let ctx = ShadingContext {
                mu_o: 0.6,
                alpha_min,
                ..ShadingContext::default()
            };
            shade(&m, &ctx).bsdf.lobes().to_vec()
        };
        let (sharp, blurred) = (lobes(0.0), lobes(0.45));
        assert_eq!(sharp.len(), blurred.len());
        let mut reflections = 0;
        for (a, b) in sharp.iter().zip(&blurred) {
            assert_eq!(a.weight, b.weight, "{a:?} / {b:?}");
            if let (Closure::Reflect { alpha: sa, .. }, Closure::Reflect { alpha: ba, .. }) = (a.closure, b.closure) {
                assert!(sa < 0.1 && ba == 0.45, "{sa} -> {ba}");
                reflections += 1;
            }
        }
        assert_eq!(reflections, 2, "the coat and the specular layer");
    }

    #[test]
    fn an_opaque_principled_is_the_same_seen_from_either_face() {
        // Cycles inverts the IOR on a back face for the transmission lobe only: the
        // specular layer and the coat keep theirs (seen from inside a cut-out ball, an
        // inverted layer has total internal reflection, and the ball glowed 2% bright).
        let p = PrincipledDesc {
            coat_weight: 0.5,
            coat_roughness: 0.3,
            coat_ior: 1.6,
            ..PrincipledDesc::default()
        };
        let mut m = green_principled(p);
        for mu_o in [0.1, 0.5, 1.0] {
            let side = |front_face| {
                let ctx = ShadingContext {
                    mu_o,
                    front_face,
                    ..ShadingContext::default()
                };
                format!("{:?}", shade(&m, &ctx).bsdf.lobes())
            };
            assert_eq!(side(true), side(false), "mu_o {mu_o}");
        }
        // A glass is not: its lobe is relative to the medium on either side.
        let glass = PrincipledDesc {
            transmission: 1.0,
            ..PrincipledDesc::default()
        };
        m = green_principled(glass);
        let lobes = |front_face| {
            let ctx = ShadingContext {
                mu_o: 0.5,
                front_face,
                ..ShadingContext::default()
            };
            format!("{:?}", shade(&m, &ctx).bsdf.lobes())
        };
        assert_ne!(lobes(true), lobes(false));
    }

    #[test]
    fn white_principled_loses_the_measured_specular_albedo() {
        // §7.5: white, Metallic 0, Roughness 0.5, IOR 1.5, level 0.5, normal incidence:
        // A_spec = 0.0374, so the diffuse weight is 0.9626.
        let p = PrincipledDesc::default();
        let ctx = ShadingContext {
            mu_o: 1.0,
            front_face: true,
            alpha_min: 0.0,
            texture: None,
            lobes: None,
            ..Default::default()
        };
        let mut s = Shading::default();
        principled(&p, Vec3::ONE, 1.0, &ctx, &mut s);
        let diffuse = s.bsdf.lobes().iter().find(|l| l.closure == Closure::Diffuse).unwrap();
        assert!((diffuse.weight.x - 0.9626).abs() < 0.003, "{}", diffuse.weight.x);
    }
}

//! From a material at a hit to the closures the path tracer samples: Blender's shader leaves
//! with their Mix/Add weights (`Material::lobes`), or, for files without them, lobes derived
//! from the Whitted parameters. Principled v2 is layered as measured (conventions §7.5).

use crate::bsdf::{Bsdf, Closure, Fresnel};
use crate::material::Material;
use crate::math::Vec3;
use crate::microfacet::{self as mf};
use crate::scene::desc::{LobeDesc, LobeKind, PrincipledDesc};

/// The shading point's view of the hit, as the lobe builder needs it.
#[derive(Clone, Copy, Debug)]
pub struct ShadingContext {
    /// cos θo against the shading normal (on `wo`'s side).
    pub mu_o: f32,
    /// The ray arrived from the outward side.
    pub front_face: bool,
    /// Filter Glossy: every microfacet α is raised to at least this (0 = off).
    pub alpha_min: f32,
    /// The colour texture at the hit (tint included), when the material has one.
    pub texture: Option<Vec3>,
}

/// Closures and emitted radiance of a surface.
#[derive(Clone, Copy, Debug, Default)]
pub struct Shading {
    pub bsdf: Bsdf,
    pub emission: Vec3,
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
    if m.lobes.is_empty() {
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

fn alpha(roughness: f32, ctx: &ShadingContext) -> f32 {
    (roughness * roughness).max(ctx.alpha_min)
}

fn eta(ior: f32, ctx: &ShadingContext) -> f32 {
    let ior = ior.max(1.0 + 1e-4);
    if ctx.front_face {
        ior
    } else {
        1.0 / ior
    }
}

/// A Glossy BSDF: GGX with F = colour and multiscatter compensation with F_avg = colour.
fn glossy(s: &mut Shading, weight: Vec3, roughness: f32, ctx: &ShadingContext) {
    let a = alpha(roughness, ctx);
    s.bsdf.push(
        weight * mf::multiscatter(ctx.mu_o, a, weight),
        Closure::Reflect {
            alpha: a,
            fresnel: Fresnel::One,
        },
    );
}

fn whitted_lobes(m: &Material, ctx: &ShadingContext, s: &mut Shading) {
    let albedo = ctx.texture.map_or(m.diffuse, |t| t * m.diffuse);
    let k_glossy = (m.reflectivity / SEED_REFLECTIVITY_SCALE).min(1.0 - m.transparency);
    let k_diffuse = (1.0 - k_glossy - m.transparency).max(0.0);
    s.bsdf.push(albedo * k_diffuse, Closure::Diffuse);
    if k_glossy > 0.0 {
        // shininess = 120·(1 − r)^2.5 (docs/exporter.md), so r follows from it exactly.
        let roughness = 1.0 - (m.shininess / 120.0).clamp(0.0, 1.0).powf(0.4);
        glossy(s, m.specular * k_glossy, roughness, ctx);
    }
    if m.transparency > 0.0 {
        let w = Vec3::splat(m.transparency);
        let closure = Closure::Dielectric {
            alpha: alpha(0.0, ctx),
            eta: eta(m.ior, ctx),
            refl: Vec3::ONE,
            trans: Vec3::ONE,
            fresnel: true,
        };
        s.bsdf.push(w, closure);
    }
}

fn push_lobe(l: &LobeDesc, ctx: &ShadingContext, has_texture: bool, s: &mut Shading) {
    let color = match (l.textured && has_texture, ctx.texture) {
        (true, Some(t)) => t,
        _ => l.color,
    };
    let w = color * l.weight;
    match l.kind {
        LobeKind::Diffuse { .. } => s.bsdf.push(w, Closure::Diffuse),
        LobeKind::Glossy { roughness } => glossy(s, w, roughness, ctx),
        LobeKind::Glass { roughness, ior } | LobeKind::Refraction { roughness, ior } => {
            let fresnel = matches!(l.kind, LobeKind::Glass { .. });
            let closure = Closure::Dielectric {
                alpha: alpha(roughness, ctx),
                eta: eta(ior, ctx),
                refl: Vec3::ONE,
                trans: Vec3::ONE,
                fresnel,
            };
            s.bsdf.push(w, closure);
        }
        LobeKind::Transparent => s.bsdf.push(w, Closure::Transparent),
        LobeKind::Emission { strength } => s.emission += w * strength,
        LobeKind::Principled(p) => principled(&p, color, l.weight, ctx, s),
    }
}

/// Principled v2 (§7.5): coat over a linear Metallic blend of Schlick metal and a
/// dielectric that is part glass (Transmission) and part specular-over-diffuse.
fn principled(p: &PrincipledDesc, base: Vec3, weight: f32, ctx: &ShadingContext, s: &mut Shading) {
    s.emission += p.emission * (p.emission_strength * weight);
    let opacity = p.alpha.clamp(0.0, 1.0);
    s.bsdf.push(Vec3::splat(weight * (1.0 - opacity)), Closure::Transparent);
    let mut w = weight * opacity;
    if p.coat_weight > 0.0 {
        let a = alpha(p.coat_roughness, ctx);
        let e = eta(p.coat_ior, ctx);
        let f_avg = Vec3::splat(mf::fresnel_avg(e));
        let ms = mf::multiscatter(ctx.mu_o, a, f_avg);
        let a_coat = mf::albedo_dielectric(ctx.mu_o, a, e) * ms.x;
        s.bsdf.push(
            ms * (w * p.coat_weight),
            Closure::Reflect {
                alpha: a,
                fresnel: Fresnel::Dielectric(e),
            },
        );
        w *= 1.0 - p.coat_weight * a_coat.min(1.0);
    }
    let a = alpha(p.roughness, ctx);
    let metallic = p.metallic.clamp(0.0, 1.0);
    if metallic > 0.0 {
        let f_avg = base + (Vec3::ONE - base) / 21.0;
        let ms = mf::multiscatter(ctx.mu_o, a, f_avg);
        s.bsdf.push(
            ms * (w * metallic),
            Closure::Reflect {
                alpha: a,
                fresnel: Fresnel::Schlick(base),
            },
        );
    }
    let dielectric = w * (1.0 - metallic);
    let transmission = p.transmission.clamp(0.0, 1.0);
    if transmission > 0.0 {
        let closure = Closure::Dielectric {
            alpha: a,
            eta: eta(p.ior, ctx),
            refl: Vec3::ONE,
            trans: base,
            fresnel: true,
        };
        s.bsdf.push(Vec3::splat(dielectric * transmission), closure);
    }
    let opaque = dielectric * (1.0 - transmission);
    let a_spec = specular_layer(p, a, ctx, opaque, s);
    s.bsdf.push(base * (opaque * (1.0 - a_spec)), Closure::Diffuse);
}

/// Pushes the dielectric specular lobe with Specular IOR Level's F0 scaling and returns its
/// directional albedo A_spec(μo), which the diffuse underneath loses.
fn specular_layer(p: &PrincipledDesc, a: f32, ctx: &ShadingContext, weight: f32, s: &mut Shading) -> f32 {
    let f0 = ((p.ior - 1.0) / (p.ior + 1.0)).powi(2) * 2.0 * p.specular_ior_level.max(0.0);
    if f0 <= 0.0 || weight <= 0.0 {
        return 0.0;
    }
    let sf0 = f0.sqrt().min(0.99);
    let eta_eff = eta((1.0 + sf0) / (1.0 - sf0), ctx);
    let ms = mf::multiscatter(ctx.mu_o, a, Vec3::splat(mf::fresnel_avg(eta_eff)));
    s.bsdf.push(
        ms * weight,
        Closure::Reflect {
            alpha: a,
            fresnel: Fresnel::Dielectric(eta_eff),
        },
    );
    let a_spec = if a < mf::SMOOTH_ALPHA {
        crate::bsdf::fresnel_dielectric(ctx.mu_o, eta_eff)
    } else {
        mf::albedo_dielectric(ctx.mu_o, a, eta_eff) * ms.x
    };
    a_spec.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_principled_loses_the_measured_specular_albedo() {
        // §7.5: white, Metallic 0, Roughness 0.5, IOR 1.5, level 0.5, normal incidence:
        // A_spec = 0.0374, so the diffuse weight is 0.9626.
        let p = PrincipledDesc {
            metallic: 0.0,
            roughness: 0.5,
            ior: 1.5,
            transmission: 0.0,
            specular_ior_level: 0.5,
            coat_weight: 0.0,
            coat_roughness: 0.03,
            coat_ior: 1.5,
            emission: Vec3::ZERO,
            emission_strength: 0.0,
            alpha: 1.0,
        };
        let ctx = ShadingContext {
            mu_o: 1.0,
            front_face: true,
            alpha_min: 0.0,
            texture: None,
        };
        let mut s = Shading::default();
        principled(&p, Vec3::ONE, 1.0, &ctx, &mut s);
        let diffuse = s.bsdf.lobes().iter().find(|l| l.closure == Closure::Diffuse).unwrap();
        assert!((diffuse.weight.x - 0.9626).abs() < 0.003, "{}", diffuse.weight.x);
    }
}

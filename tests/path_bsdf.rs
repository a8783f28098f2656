//! The path tracer's closures: white furnace (energy), χ² of sampled directions against
//! the pdf, and reciprocity. All in the local frame (z = normal).

use raytracer::material::anisotropic::Aniso;
use raytracer::material::bsdf::{Bsdf, Closure, Fresnel, LobeFrame};
use raytracer::material::closures::{shade, ShadingContext};
use raytracer::material::oren_nayar::OrenNayar;
use raytracer::material::thin_film::ThinFilm;
use raytracer::material::Material;
use raytracer::math::{Vec2, Vec3};
use raytracer::sampling::sampler::Rng;
use raytracer::scene::desc::{Distribution, LobeDesc, LobeKind, MaterialDesc, PrincipledDesc};
use std::f32::consts::PI;

fn wo_at(deg: f32) -> Vec3 {
    let t = deg.to_radians();
    Vec3::new(t.sin(), 0.0, t.cos())
}

fn single(c: Closure) -> Bsdf {
    let mut b = Bsdf::default();
    b.push(Vec3::ONE, c);
    b.finish();
    b
}

/// An anisotropic lobe (αx 0.4 along its tangent, αy 0.1) in a frame of its own: its
/// normal tilted `tilt`° from the shading normal, its tangent turned 30° about it; with a
/// diffuse lobe in the shading frame beside it when `diffuse`.
fn tilted_anisotropic(beckmann: bool, diffuse: bool, tilt: f32) -> Bsdf {
    let mut b = Bsdf::default();
    if diffuse {
        b.push(Vec3::splat(0.5), Closure::Diffuse);
    }
    let n = Vec3::new(tilt.to_radians().sin(), 0.0, tilt.to_radians().cos());
    let t = Vec3::new(30f32.to_radians().cos(), 30f32.to_radians().sin(), 0.0);
    b.enter(Some(LobeFrame::new(n, Some(t))));
    let facets = Aniso {
        ax: 0.4,
        ay: 0.1,
        beckmann,
    };
    let fresnel = Fresnel::Schlick(Vec3::splat(0.5));
    b.push(Vec3::ONE, Closure::Anisotropic { facets, fresnel });
    b.finish();
    b
}

/// Mean of `f·cos/pdf` over `n` samples: the directional albedo.
fn albedo(b: &Bsdf, wo: Vec3, n: u32) -> Vec3 {
    let mut rng = Rng::for_sample(1, 2, 3, 4);
    let mut sum = Vec3::ZERO;
    for _ in 0..n {
        let u_lobe = rng.next_f32();
        if let Some(s) = b.sample(wo, u_lobe, rng.next_2d()) {
            sum += s.weight;
        }
    }
    sum / n as f32
}

/// A rough (α 0.3) glass interface of relative index `eta`, GGX or Beckmann.
fn rough_glass(eta: f32, beckmann: bool) -> Bsdf {
    single(Closure::Dielectric {
        alpha: 0.3,
        eta,
        refl: Vec3::ONE,
        trans: Vec3::ONE,
        fresnel: true,
        beckmann,
    })
}

/// The microfiber sheen lobe at cos θo = `mu_o` (sampled and evaluated in any frame whose
/// `wo` has that cosine: the lobe turns with `wo`).
fn sheen(mu_o: f32, roughness: f32) -> Bsdf {
    let (a, b, _) = raytracer::material::sheen::microfiber(mu_o, roughness).unwrap();
    single(Closure::Sheen { a, b })
}

fn principled(metallic: f32, roughness: f32, transmission: f32, coat: f32) -> Material {
    let p = PrincipledDesc {
        metallic,
        roughness,
        ior: 1.5,
        transmission,
        specular_ior_level: 0.5,
        coat_weight: coat,
        coat_roughness: 0.03,
        coat_ior: 1.5,
        emission: Vec3::ZERO,
        emission_strength: 0.0,
        alpha: 1.0,
        ..PrincipledDesc::default()
    };
    let lobe = LobeDesc {
        weight: 1.0,
        color: Vec3::ONE,
        textured: false,
        kind: LobeKind::Principled(p),
    };
    let d = MaterialDesc {
        lobes: vec![lobe],
        ..Default::default()
    };
    Material::from_desc(&d, |_, _| unreachable!()).unwrap()
}

#[test]
fn white_furnace_diffuse_and_multiscatter_glossy() {
    for deg in [0.0, 45.0, 75.0] {
        let wo = wo_at(deg);
        let d = albedo(&single(Closure::Diffuse), wo, 20_000);
        assert!((d.x - 1.0).abs() < 1e-4, "diffuse {deg}: {d}");
        // Translucent: the same, all of it to the other side.
        let t = albedo(&single(Closure::Translucent), wo, 20_000);
        assert!((t.x - 1.0).abs() < 1e-4, "translucent {deg}: {t}");
        // Glossy through the lobe builder, so the multiscatter factor is included.
        for roughness in [0.2, 0.5, 0.8] {
            let lobe = LobeDesc {
                weight: 1.0,
                color: Vec3::ONE,
                textured: false,
                kind: LobeKind::Glossy {
                    roughness,
                    distribution: Distribution::MultiGgx,
                },
            };
            let m = Material::from_desc(
                &MaterialDesc {
                    lobes: vec![lobe],
                    ..Default::default()
                },
                |_, _| unreachable!(),
            )
            .unwrap();
            let ctx = ShadingContext {
                mu_o: wo.z,
                front_face: true,
                alpha_min: 0.0,
                texture: None,
                lobes: None,
                ..Default::default()
            };
            let a = albedo(&shade(&m, &ctx).bsdf, wo, 200_000);
            println!("glossy r={roughness} θ={deg}: {}", a.x);
            assert!((a.x - 1.0).abs() < 0.02, "glossy r={roughness} θ={deg}: {a}");
        }
    }
}

#[test]
fn white_furnace_glass_and_principled() {
    for deg in [0.0, 45.0, 75.0] {
        let wo = wo_at(deg);
        for eta in [1.5, 1.0 / 1.5] {
            let smooth = Closure::Dielectric {
                alpha: 0.0,
                eta,
                refl: Vec3::ONE,
                trans: Vec3::ONE,
                fresnel: true,
                beckmann: false,
            };
            let a = albedo(&single(smooth), wo, 20_000);
            assert!((a.x - 1.0).abs() < 1e-4, "smooth glass η={eta} θ={deg}: {a}");
            // GGX facets, then Beckmann's of the same α: energy within the same bounds.
            for beckmann in [false, true] {
                let rough = Closure::Dielectric {
                    alpha: 0.25,
                    eta,
                    refl: Vec3::ONE,
                    trans: Vec3::ONE,
                    fresnel: true,
                    beckmann,
                };
                let a = albedo(&single(rough), wo, 200_000);
                println!("rough glass (Beckmann {beckmann}) η={eta} θ={deg}: {}", a.x);
                // Single scattering loses energy (most at grazing TIR from inside), never
                // gains; rough glass has no multiscatter compensation here.
                let floor = if eta > 1.0 { 0.9 } else { 0.75 };
                assert!(
                    a.x < 1.01 && a.x > floor,
                    "rough glass (Beckmann {beckmann}) η={eta} θ={deg}: {a}"
                );
            }
        }
        for (name, m) in [
            ("dielectric", principled(0.0, 0.5, 0.0, 0.0)),
            ("metal", principled(1.0, 0.5, 0.0, 0.0)),
            ("coat", principled(0.0, 0.2, 0.0, 1.0)),
        ] {
            let ctx = ShadingContext {
                mu_o: wo.z,
                front_face: true,
                alpha_min: 0.0,
                texture: None,
                lobes: None,
                ..Default::default()
            };
            let a = albedo(&shade(&m, &ctx).bsdf, wo, 200_000);
            println!("principled {name} θ={deg}: {}", a.x);
            // §7.5: Cycles' furnace gives 0.994–1.0003
            assert!((a.x - 1.0).abs() < 0.03, "principled {name} θ={deg}: {a}");
        }
    }
}

/// χ² test of sampled directions against the pdf over a (y, φ) grid of the sphere: the
/// polar axis is normal to the plane of incidence, so the peaked lobes lie on the equator
/// where bins are regular and the quadrature of the expected counts is accurate.
fn chi2(b: &Bsdf, wo: Vec3) -> (f64, usize) {
    const NT: usize = 20;
    const NP: usize = 40;
    let n = 400_000u32;
    let bin = |w: Vec3| {
        let t = (((w.y + 1.0) * 0.5 * NT as f32) as usize).min(NT - 1);
        let p = (((w.z.atan2(w.x) + PI) / (2.0 * PI) * NP as f32) as usize).min(NP - 1);
        t * NP + p
    };
    let mut observed = vec![0f64; NT * NP];
    let mut rng = Rng::for_sample(5, 6, 7, 8);
    for _ in 0..n {
        let u_lobe = rng.next_f32();
        if let Some(s) = b.sample(wo, u_lobe, rng.next_2d()) {
            observed[bin(s.wi)] += 1.0;
        }
    }
    // Expected counts: the pdf integrated over each bin (dω = dz dφ) with a sub-grid.
    let sub = 12;
    let mut expected = vec![0f64; NT * NP];
    for t in 0..NT {
        for p in 0..NP {
            let mut s = 0.0;
            for i in 0..sub {
                for j in 0..sub {
                    let z = -1.0 + 2.0 * ((t * sub + i) as f32 + 0.5) / (NT * sub) as f32;
                    let phi = -PI + 2.0 * PI * ((p * sub + j) as f32 + 0.5) / (NP * sub) as f32;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    s += b.eval(wo, Vec3::new(r * phi.cos(), z, r * phi.sin())).1 as f64;
                }
            }
            let d_omega = (2.0 / NT as f64) * (2.0 * std::f64::consts::PI / NP as f64) / (sub * sub) as f64;
            expected[t * NP + p] = s * d_omega * n as f64;
        }
    }
    // Pool bins with small expectations (the usual χ² validity rule).
    let (mut stat, mut dof, mut pool_o, mut pool_e) = (0.0, 0usize, 0.0, 0.0);
    for (o, e) in observed.iter().zip(&expected) {
        if *e < 20.0 {
            pool_o += o;
            pool_e += e;
        } else {
            stat += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    if pool_e > 20.0 {
        stat += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        dof += 1;
    }
    (stat, dof)
}

#[test]
fn chi2_sampling_matches_pdf() {
    let cases = [
        ("diffuse", single(Closure::Diffuse)),
        ("translucent", single(Closure::Translucent)),
        (
            "ggx 0.1",
            single(Closure::Reflect {
                alpha: 0.1,
                fresnel: Fresnel::One,
                beckmann: false,
            }),
        ),
        (
            "ggx 0.5",
            single(Closure::Reflect {
                alpha: 0.5,
                fresnel: Fresnel::One,
                beckmann: false,
            }),
        ),
        ("rough glass", rough_glass(1.5, false)),
        ("rough glass inside", rough_glass(1.0 / 1.5, false)),
        (
            "beckmann 0.3",
            single(Closure::Reflect {
                alpha: 0.3,
                fresnel: Fresnel::One,
                beckmann: true,
            }),
        ),
        ("rough beckmann glass", rough_glass(1.5, true)),
        ("rough beckmann glass inside", rough_glass(1.0 / 1.5, true)),
        ("sheen", sheen(0.6, 0.5)),
        ("sheen grazing", sheen(0.15, 0.2)),
        ("velvet", single(Closure::Velvet { inv_sigma2: 1.0 / 0.25 })),
        (
            "oren-nayar",
            single(Closure::OrenNayar(OrenNayar::new(0.8, Vec3::splat(0.6), 0.7))),
        ),
        ("anisotropic ggx, tilted", tilted_anisotropic(false, false, 20.0)),
        ("anisotropic beckmann, tilted", tilted_anisotropic(true, false, 20.0)),
        ("diffuse and tilted anisotropic", tilted_anisotropic(false, true, 20.0)),
    ];
    for (name, b) in cases {
        for deg in [10.0, 60.0] {
            let (stat, dof) = chi2(&b, wo_at(deg));
            // Wilson–Hilferty: the 0.1% critical value of χ²(dof) is about dof + 3.1·√(2·dof).
            let crit = dof as f64 + 3.1 * (2.0 * dof as f64).sqrt() + 10.0;
            println!("{name} θ={deg}: χ² {stat:.1} dof {dof} (critical {crit:.1})");
            assert!(stat < crit, "{name} θ={deg}: χ² {stat:.1} with {dof} dof");
        }
    }
}

/// A glass under a thin film: each channel's energy is kept (reflected or transmitted)
/// smooth and lost only as rough glass loses it, and the directions sampled by its RGB
/// Fresnel's average follow its pdf, from outside and inside.
#[test]
fn thin_film_glass_keeps_energy_and_samples_its_pdf() {
    let film = |eta: f32, alpha: f32| {
        let film = ThinFilm {
            thickness: 400.0,
            ior: if eta > 1.0 { 1.33 } else { 1.33 / 1.5 },
        };
        let f0 = Vec3::splat(((eta - 1.0) / (eta + 1.0)).powi(2));
        single(Closure::DielectricRgb {
            alpha,
            eta,
            trans: Vec3::ONE,
            fresnel: Fresnel::FilmTinted { eta, f0, film },
            beckmann: false,
        })
    };
    for eta in [1.5, 1.0 / 1.5] {
        for deg in [10.0, 60.0] {
            let wo = wo_at(deg);
            let a = albedo(&film(eta, 0.0), wo, 50_000);
            assert!(
                (a - Vec3::ONE).abs().max_element() < 0.02,
                "smooth film η={eta} θ={deg}: {a}"
            );
            let rough = albedo(&film(eta, 0.25), wo, 200_000);
            let plain = albedo(&rough_glass(eta, false), wo, 200_000);
            println!("film glass η={eta} θ={deg}: {rough} (without the film {})", plain.x);
            assert!(
                rough.max_element() < 1.01 && rough.min_element() > plain.x - 0.05,
                "{rough}"
            );
            let (stat, dof) = chi2(&film(eta, 0.3), wo);
            let crit = dof as f64 + 3.1 * (2.0 * dof as f64).sqrt() + 10.0;
            assert!(stat < crit, "film glass η={eta} θ={deg}: χ² {stat:.1} with {dof} dof");
        }
    }
}

#[test]
fn reflection_closures_are_reciprocal() {
    let closures = [
        Closure::Diffuse,
        Closure::Reflect {
            alpha: 0.3,
            fresnel: Fresnel::One,
            beckmann: false,
        },
        Closure::Reflect {
            alpha: 0.3,
            fresnel: Fresnel::Schlick(Vec3::new(0.9, 0.5, 0.2)),
            beckmann: false,
        },
        Closure::Reflect {
            alpha: 0.6,
            fresnel: Fresnel::Dielectric(1.5),
            beckmann: false,
        },
        Closure::Dielectric {
            alpha: 0.4,
            eta: 1.5,
            refl: Vec3::ONE,
            trans: Vec3::ONE,
            fresnel: true,
            beckmann: false,
        },
        Closure::Reflect {
            alpha: 0.4,
            fresnel: Fresnel::One,
            beckmann: true,
        },
        Closure::Dielectric {
            alpha: 0.4,
            eta: 1.5,
            refl: Vec3::ONE,
            trans: Vec3::ONE,
            fresnel: true,
            beckmann: true,
        },
        Closure::Velvet { inv_sigma2: 1.0 / 0.16 },
    ];
    let mut rng = Rng::for_sample(9, 9, 9, 9);
    // A lobe tilted away from the shading normal is weighed by its own cosine (as in
    // Cycles), which is not reciprocal in the shading frame: this one is only turned.
    let bsdfs = closures
        .into_iter()
        .map(single)
        .chain([tilted_anisotropic(false, false, 0.0)]);
    for b in bsdfs {
        let c = b.lobes()[0].closure;
        for _ in 0..200 {
            let a = raytracer::sampling::cosine_hemisphere(rng.next_2d());
            let w = raytracer::sampling::cosine_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
            let (f1, f2) = (b.eval(a, w).0, b.eval(w, a).0);
            assert!(
                (f1 - f2).abs().max_element() <= 1e-4 * f1.max_element().max(1.0),
                "{c:?}: {f1} vs {f2}"
            );
        }
    }
}

//! Thin-film iridescence as Cycles 5.0 computes it (`fresnel_iridescence` in
//! kernel/closure/bsdf_util.h): Belcour and Barla's "A Practical Extension to Microfacet
//! Theory for the Modeling of Varying Iridescence" (2017). A film of some thickness (nm)
//! and IOR lies on a dielectric or conductor substrate; the reflectance is the Airy sum of
//! the waves bouncing inside it, integrated against the RGB matching functions in Fourier
//! space (the sum's terms are phasors of the optical path difference), truncated after the
//! third order. The matching functions' Fourier table is Cycles' own: its XYZ table and
//! XYZ-to-RGB matrix, combined at compile time in f32 as `compute_thin_film_table` does.

use crate::math::Vec3;

/// Cycles' `THINFILM_THICKNESS_CUTOFF`: thinner films are no film at all.
pub const THICKNESS_CUTOFF: f32 = 0.1;

/// A film's thickness in nanometres and its IOR relative to the medium above it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinFilm {
    pub thickness: f32,
    pub ior: f32,
}

/// Cycles' `THIN_FILM_TABLE_SIZE`.
const SIZE: usize = 512;
const CMF: [f32; 6 * SIZE] = include!("thin_film_cmf.in");
const XYZ_TO_RGB: [f32; 9] = include!("thin_film_xyz_to_rgb.in");

/// Cycles' `thin_film_table`: six rows of `SIZE` (Re R, Re G, Re B, Im R, Im G, Im B), the
/// RGB sensitivities' Fourier transform normalised to a DC term of 1.
static TABLE: [f32; 6 * SIZE] = table();

/// `compute_thin_film_table`: both the resampling and the FFT are linear, so the RGB
/// table is the XYZ one times the matrix (`transform_direction`'s order of sums, no FMA).
const fn table() -> [f32; 6 * SIZE] {
    let m = XYZ_TO_RGB;
    let mut t = [0.0; 6 * SIZE];
    let mut norm = [0.0f32; 3];
    let mut i = 0;
    while i < SIZE {
        let row = 6 * i;
        let mut c = 0;
        while c < 3 {
            let re = m[3 * c] * CMF[row] + m[3 * c + 1] * CMF[row + 1] + m[3 * c + 2] * CMF[row + 2];
            let im = m[3 * c] * CMF[row + 3] + m[3 * c + 1] * CMF[row + 4] + m[3 * c + 2] * CMF[row + 5];
            if i == 0 {
                norm[c] = 1.0 / re;
            }
            t[i + c * SIZE] = re * norm[c];
            t[i + (3 + c) * SIZE] = im * norm[c];
            c += 1;
        }
        i += 1;
    }
    t
}

/// `iridescence_lookup_sensitivity`: the table at optical path difference `opd` (nm; the
/// table spans 0 to 60 µm), read as `lookup_table_read` does.
fn sensitivity(opd: f32) -> (Vec3, Vec3) {
    let x = std::f32::consts::TAU * opd / 60000.0;
    let x = x.clamp(0.0, 1.0) * (SIZE - 1) as f32;
    let index = (x as usize).min(SIZE - 1);
    let next = (index + 1).min(SIZE - 1);
    let t = x - index as f32;
    let read = |row: usize| {
        let d0 = TABLE[row * SIZE + index];
        if t == 0.0 {
            d0
        } else {
            (1.0 - t) * d0 + t * TABLE[row * SIZE + next]
        }
    };
    (
        Vec3::new(read(0), read(1), read(2)),
        Vec3::new(read(3), read(4), read(5)),
    )
}

/// A complex number per channel.
#[derive(Clone, Copy)]
struct Phasor {
    re: Vec3,
    im: Vec3,
}

impl Phasor {
    fn mul(self, o: Phasor) -> Phasor {
        Phasor {
            re: self.re * o.re - self.im * o.im,
            im: self.re * o.im + self.im * o.re,
        }
    }
}

/// `iridescence_airy_summation`: the film's reflectance for one polarisation, from the
/// interfaces' reflectances `r12` (top) and `r23` (bottom), the path difference and the
/// phasor of the phase shifts on reflection. Per channel, the arithmetic of Cycles' float
/// and Spectrum instances alike.
fn airy_summation(r12: f32, r23: Vec3, opd: f32, phasor: Phasor) -> Vec3 {
    let t121 = 1.0 - r12;
    let r123 = r23 * r12;
    let sqrt_r123 = r123.map(f32::sqrt);
    let rs = (t121 * t121) * r23 / (Vec3::ONE - r123);
    let mut acc = phasor;
    let mut r = rs + r12;
    let mut cm = rs - t121;
    // Cycles stops after m = 3: the higher orders barely matter.
    for m in 1..4 {
        cm *= sqrt_r123;
        let (s_re, s_im) = sensitivity(m as f32 * opd);
        r += cm * 2.0 * (acc.re * s_re + acc.im * s_im);
        acc = acc.mul(phasor);
    }
    r
}

/// `fresnel_dielectric_polarized`: the s and p reflectances of an interface of relative
/// index `eta`, the refracted cosine (negative: against the normal) and the signs of the
/// reflected amplitudes (the phase shifts' cosines); `None` under total internal
/// reflection.
fn dielectric_polarized(cos_i: f32, eta: f32) -> Option<([f32; 2], f32, [f32; 2])> {
    let eta_cos_t_sq = eta * eta - (1.0 - cos_i * cos_i);
    if eta_cos_t_sq <= 0.0 {
        return None;
    }
    let cos_i = cos_i.abs();
    let cos_t = -eta_cos_t_sq.max(0.0).sqrt() / eta;
    let r_s = (cos_i + eta * cos_t) / (cos_i - eta * cos_t);
    let r_p = (cos_t + eta * cos_i) / (eta * cos_i - cos_t);
    let sign = |r: f32| if r >= 0.0 { 1.0 } else { -1.0 };
    Some(([r_s * r_s, r_p * r_p], cos_t, [sign(r_s), sign(r_p)]))
}

fn safe_divide(a: f32, b: f32) -> f32 {
    if b != 0.0 {
        a / b
    } else {
        0.0
    }
}

/// Cycles' scalar `fresnel_f82`.
fn f82(cos: f32, f0: f32, b: f32) -> f32 {
    let s = (1.0 - cos).clamp(0.0, 1.0);
    let s5 = (s * s) * (s * s) * s;
    let schlick = f0 + s5 * (1.0 - f0);
    (schlick - b * cos * s5 * s).clamp(0.0, 1.0)
}

/// Cycles' scalar `fresnel_f82_B`.
fn f82_b(f0: f32, f82: f32) -> f32 {
    let f = 6.0f32 / 7.0;
    let f5 = (f * f) * (f * f) * f;
    let schlick = f0 + f5 * (1.0 - f0);
    (7.0 / (f5 * f)) * (schlick - f82)
}

/// One channel of `fresnel_conductor_polarized`: s and p reflectances at a conductor
/// `n + ik` seen from a medium of index `eta1` (through the F82 model of the F82 value
/// `f82` when that is not negative), and the phasors of their phase shifts.
fn conductor_polarized(cos: f32, eta1: f32, n: f32, k: f32, f82_value: f32) -> ([f32; 2], [(f32, f32); 2]) {
    let (eta1_sq, eta2_sq, k2_sq) = (eta1 * eta1, n * n, k * k);
    let two_eta2_k2 = 2.0 * n * k;
    let t1 = eta2_sq - k2_sq - eta1_sq * (1.0 - cos * cos);
    let t2 = (t1 * t1 + two_eta2_k2 * two_eta2_k2).sqrt();
    let u_sq = (0.5 * (t2 + t1)).max(0.0);
    let v_sq = (0.5 * (t2 - t1)).max(0.0);
    let (u, v) = (u_sq.sqrt(), v_sq.sqrt());
    let r = if f82_value >= 0.0 {
        // The F82 model, with n and k scaled by the film's index.
        let n = n / eta1;
        let k_sq = (k / eta1) * (k / eta1);
        let f0 = ((n - 1.0) * (n - 1.0) + k_sq) / ((n + 1.0) * (n + 1.0) + k_sq);
        let r = f82(cos, f0, f82_b(f0, f82_value));
        [r, r]
    } else {
        let r_s = safe_divide(
            (eta1 * cos - u) * (eta1 * cos - u) + v_sq,
            (eta1 * cos + u) * (eta1 * cos + u) + v_sq,
        );
        let t3 = (eta2_sq - k2_sq) * cos;
        let t4 = two_eta2_k2 * cos;
        let r_p = safe_divide(
            (t3 - eta1 * u) * (t3 - eta1 * u) + (t4 - eta1 * v) * (t4 - eta1 * v),
            (t3 + eta1 * u) * (t3 + eta1 * u) + (t4 + eta1 * v) * (t4 + eta1 * v),
        );
        [r_s, r_p]
    };
    let unit = |re: f32, im: f32| {
        let mag = (re * re + im * im).sqrt();
        if mag == 0.0 {
            (1.0, 0.0)
        } else {
            (re / mag, im / mag)
        }
    };
    let s = unit(-u_sq - v_sq + (eta1 * cos) * (eta1 * cos), -2.0 * eta1 * cos * v);
    let p = unit(
        ((eta2_sq + k2_sq) * cos) * ((eta2_sq + k2_sq) * cos) - eta1_sq * (u_sq + v_sq),
        2.0 * eta1 * cos * (two_eta2_k2 * u - (eta2_sq - k2_sq) * v),
    );
    (r, [s, p])
}

/// What lies under the film.
#[derive(Clone, Copy, Debug)]
pub enum Substrate {
    /// A dielectric of index `eta` (relative to the medium above the film).
    Dielectric(f32),
    /// A conductor `n + ik` per channel; with `f82`, its reflectance is the F82 model of
    /// that value at cos = 1/7 (Cycles' F82-tint metals with a film).
    Conductor { n: Vec3, k: Vec3, f82: Option<Vec3> },
}

/// `fresnel_iridescence` from a medium of index 1: the film's RGB reflectance at the
/// incidence cosine `cos`.
pub fn reflectance(film: ThinFilm, substrate: Substrate, cos: f32) -> Vec3 {
    // Below 1 nm the wave optics no longer apply: the film fades into the medium above.
    let mut film_ior = film.ior;
    if film.thickness < 1.0 {
        let x = film.thickness.max(0.0);
        film_ior = 1.0 + (3.0 - 2.0 * x) * (x * x) * (film_ior - 1.0);
    }
    let Some((r12, cos2, phase12)) = dielectric_polarized(cos, film_ior) else {
        return Vec3::ONE;
    };
    let (r23, phasor23) = match substrate {
        Substrate::Dielectric(eta) => {
            let Some((r23, _, phase23)) = dielectric_polarized(-cos2, eta / film_ior) else {
                // The Airy sum is 1 as well.
                return Vec3::ONE;
            };
            let real = |x: f32| Phasor {
                re: Vec3::splat(x),
                im: Vec3::ZERO,
            };
            (
                [Vec3::splat(r23[0]), Vec3::splat(r23[1])],
                [real(phase23[0]), real(phase23[1])],
            )
        }
        Substrate::Conductor { n, k, f82 } => {
            let f = f82.unwrap_or(Vec3::splat(-1.0));
            let c = [0, 1, 2].map(|i| conductor_polarized(-cos2, film_ior, n[i], k[i], f[i]));
            let r = |p: usize| Vec3::new(c[0].0[p], c[1].0[p], c[2].0[p]);
            let phasor = |p: usize| Phasor {
                re: Vec3::new(c[0].1[p].0, c[1].1[p].0, c[2].1[p].0),
                im: Vec3::new(c[0].1[p].1, c[1].1[p].1, c[2].1[p].1),
            };
            ([r(0), r(1)], [phasor(0), phasor(1)])
        }
    };
    let opd = -2.0 * film_ior * film.thickness * cos2;
    // The full phase shifts, exp(i(φ23 + φ21)): φ21 is φ12 turned over.
    let shift = |p: usize| Phasor {
        re: phasor23[p].re * -phase12[p],
        im: phasor23[p].im * -phase12[p],
    };
    let r_s = airy_summation(r12[0], r23[0], opd, shift(0));
    let r_p = airy_summation(r12[1], r23[1], opd, shift(1));
    (r_s + 0.5 * (r_p - r_s)).clamp(Vec3::ZERO, Vec3::ONE)
}

/// Cycles' F82-tint metal under a film: `n` and `k` estimated from F0 and the F82 value by
/// reading them as Gulbrandsen's "Artist Friendly Metallic Fresnel" `r` and `g`.
pub fn f82_reflectance(film: ThinFilm, f0: Vec3, b: Vec3, cos: f32) -> Vec3 {
    let r = f0.min(Vec3::splat(0.999));
    let g = Vec3::new(
        f82(1.0 / 7.0, f0.x, b.x),
        f82(1.0 / 7.0, f0.y, b.y),
        f82(1.0 / 7.0, f0.z, b.z),
    );
    let sqrt_r = r.map(f32::sqrt);
    let a = (Vec3::ONE + sqrt_r) / (Vec3::ONE - sqrt_r);
    let n = a + g * ((Vec3::ONE - r) / (Vec3::ONE + r) - a);
    let k = ((r * ((n + 1.0) * (n + 1.0)) - (n - 1.0) * (n - 1.0)) / (Vec3::ONE - r)).max(Vec3::ZERO);
    let k = k.map(f32::sqrt);
    reflectance(film, Substrate::Conductor { n, k, f82: Some(g) }, cos)
}

/// Principled's specular (Cycles' generalized Schlick with a film): the film over the
/// dielectric `eta`, each channel scaled towards `f0 / F0(eta)` the closer it is to F0.
pub fn tinted_reflectance(film: ThinFilm, eta: f32, f0: Vec3, cos: f32) -> Vec3 {
    let mut f = reflectance(film, Substrate::Dielectric(eta), cos);
    let f0_real = ((eta - 1.0) / (eta + 1.0)) * ((eta - 1.0) / (eta + 1.0));
    if f0_real > 1e-5 && f != Vec3::ONE {
        for i in 0..3 {
            let s = ((f[i] - 1.0) / (f0_real - 1.0)).clamp(0.0, 1.0);
            let factor = f0[i] / f0_real;
            f[i] *= 1.0 + s * (factor - 1.0);
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table's DC terms are 1 by construction, and its RGB transform of the XYZ table
    /// is the matrix's (checked in f64 against the f32 table).
    #[test]
    fn the_table_is_the_normalised_rgb_transform() {
        for c in 0..3 {
            assert!((TABLE[c * SIZE] - 1.0).abs() <= f32::EPSILON);
            assert_eq!(TABLE[(3 + c) * SIZE], 0.0);
        }
        let rgb = |i: usize, part: usize, c: usize| {
            (0..3)
                .map(|j| XYZ_TO_RGB[3 * c + j] as f64 * CMF[6 * i + 3 * part + j] as f64)
                .sum::<f64>()
        };
        for i in [1, 7, 100, 511] {
            for part in 0..2 {
                for c in 0..3 {
                    let want = rgb(i, part, c) / rgb(0, 0, c);
                    let got = TABLE[i + (3 * part + c) * SIZE] as f64;
                    assert!(
                        (got - want).abs() < 1e-6,
                        "row {i} part {part} channel {c}: {got} {want}"
                    );
                }
            }
        }
    }
    /// Cycles' own reflectances: a plane at 0°, 30°, 50°, 65° and 80° to an orthographic
    /// camera, smooth (a mirror of the white world, so a pixel is the Fresnel at the angle),
    /// rendered by Blender 5.0.1 with scripts/thin_film_probe.py (`cos` is the plane's normal
    /// as Blender gives it).
    const COS: [f32; 5] = [1.0, 0.866_025_4, 0.642_787_64, 0.422_618_24, 0.173_648_21];

    fn assert_cycles(what: &str, cycles: [[f32; 3]; 5], ours: impl Fn(f32) -> Vec3) {
        for (cos, want) in COS.into_iter().zip(cycles) {
            let got = ours(cos);
            let err = (got - Vec3::from(want)).abs().max_element();
            assert!(err < 2e-6, "{what} at cos {cos}: ours {got}, Cycles {want:?}");
        }
    }

    /// The Metallic BSDF's physical conductor (gold) and F82 metal under films.
    #[test]
    fn metals_under_films_reflect_as_cycles_renders_them() {
        let film = ThinFilm {
            thickness: 500.0,
            ior: 1.33,
        };
        let gold = Substrate::Conductor {
            n: Vec3::new(0.18, 0.42, 1.37),
            k: Vec3::new(3.42, 2.35, 1.77),
            f82: None,
        };
        let conductor = [
            [0.9276748, 0.7015897, 0.3858308],
            [0.9517142, 0.6838871, 0.3815358],
            [0.9419445, 0.7729222, 0.2221661],
            [0.9274604, 0.7614894, 0.3772732],
            [0.9217265, 0.7246156, 0.6002267],
        ];
        assert_cycles("gold", conductor, |cos| reflectance(film, gold, cos));
        let film = ThinFilm {
            thickness: 300.0,
            ior: 1.5,
        };
        let f0 = Vec3::new(0.95, 0.64, 0.54);
        let b = crate::material::bsdf::fresnel_f82_tint_b(f0, Vec3::new(0.5, 0.9, 0.6));
        let f82 = [
            [0.8855832, 0.5478735, 0.5456592],
            [0.9024395, 0.4610431, 0.5572015],
            [0.9419125, 0.3793202, 0.4776209],
            [0.9535179, 0.4615114, 0.388794],
            [0.9178469, 0.7315365, 0.4649445],
        ];
        assert_cycles("F82", f82, |cos| f82_reflectance(film, f0, b, cos));
    }

    /// Principled's specular layer (IOR 1.5) under a film, untinted and tinted.
    #[test]
    fn dielectrics_under_films_reflect_as_cycles_renders_them() {
        let film = ThinFilm {
            thickness: 500.0,
            ior: 1.33,
        };
        let plain = [
            [0.03572493, 0.008452406, 0.03654927],
            [0.04824412, 0.02043242, 0.02253019],
            [0.03681965, 0.05782167, 0.01949825],
            [0.05143934, 0.1021576, 0.106603],
            [0.2980921, 0.3260117, 0.3905001],
        ];
        let f0 = Vec3::splat(0.04);
        assert_cycles("plain", plain, |cos| tinted_reflectance(film, 1.5, f0, cos));
        assert_cycles("dielectric", plain, |cos| {
            reflectance(film, Substrate::Dielectric(1.5), cos)
        });
        let tinted = [
            [0.03572493, 0.004226203, 0.007309854],
            [0.04824412, 0.01021621, 0.004506038],
            [0.03681965, 0.02944755, 0.00389965],
            [0.05143934, 0.05438603, 0.02723732],
            [0.2980921, 0.21157, 0.1921586],
        ];
        let f0 = Vec3::new(1.0, 0.5, 0.2) * 0.04;
        assert_cycles("tinted", tinted, |cos| tinted_reflectance(film, 1.5, f0, cos));
    }
}

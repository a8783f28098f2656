//! The colours of light the converter nodes make, as Cycles computes them: Blackbody (its
//! piecewise fit of the Planckian locus in Rec.709) and Wavelength (the CIE 1931 colour
//! matching functions, to Rec.709). The tables are Cycles' `kernel/tables.h` data.

use crate::math::Vec3;

/// Per temperature interval: `a/t + b·t + c` for red and green, a cubic for blue. (The
/// digits are Cycles', as published, past what an f32 holds.)
#[allow(clippy::excessive_precision)]
const BLACKBODY_R: [[f32; 3]; 7] = [
    [1.61919106e+03, -2.05010916e-03, 5.02995757e+00],
    [2.48845471e+03, -1.11330907e-03, 3.22621544e+00],
    [3.34143193e+03, -4.86551192e-04, 1.76486769e+00],
    [4.09461742e+03, -1.27446582e-04, 7.25731635e-01],
    [4.67028036e+03, 2.91258199e-05, 1.26703442e-01],
    [4.59509185e+03, 2.87495649e-05, 1.50345020e-01],
    [3.78717450e+03, 9.35907826e-06, 3.99075871e-01],
];
#[allow(clippy::excessive_precision)]
const BLACKBODY_G: [[f32; 3]; 7] = [
    [-4.88999748e+02, 6.04330754e-04, -7.55807526e-02],
    [-7.55994277e+02, 3.16730098e-04, 4.78306139e-01],
    [-1.02363977e+03, 1.20223470e-04, 9.36662319e-01],
    [-1.26571316e+03, 4.87340896e-06, 1.27054498e+00],
    [-1.42529332e+03, -4.01150431e-05, 1.43972784e+00],
    [-1.17554822e+03, -2.16378048e-05, 1.30408023e+00],
    [-5.00799571e+02, -4.59832026e-06, 1.09098763e+00],
];
#[allow(clippy::excessive_precision)]
const BLACKBODY_B: [[f32; 4]; 7] = [
    [5.96945309e-11, -4.85742887e-08, -9.70622247e-05, -4.07936148e-03],
    [2.40430366e-11, 5.55021075e-08, -1.98503712e-04, 2.89312858e-02],
    [-1.40949732e-11, 1.89878968e-07, -3.56632824e-04, 9.10767778e-02],
    [-3.61460868e-11, 2.84822009e-07, -4.93211319e-04, 1.56723440e-01],
    [-1.97075738e-11, 1.75359352e-07, -2.50542825e-04, -2.22783266e-02],
    [-1.61997957e-13, -1.64216008e-08, 3.86216271e-04, -7.38077418e-01],
    [6.72650283e-13, -2.73078809e-08, 4.24098264e-04, -7.52335691e-01],
];

/// Where each interval of the fit starts (kelvin).
const BLACKBODY_FROM: [f32; 6] = [965.0, 1167.0, 1449.0, 1902.0, 3315.0, 6365.0];

/// The Blackbody node: the colour of a black body at `t` kelvin, of luminance about 1,
/// negative channels (outside Rec.709) clamped to 0.
pub fn blackbody(t: f32) -> Vec3 {
    let c = if t >= 12000.0 {
        Vec3::new(0.826_295_5, 0.994_508, 1.566_307_7)
    } else if t < 800.0 || t.is_nan() {
        // Cycles' lower limit, where the light is very dim.
        Vec3::new(5.413_294_5, -0.203_193_9, -0.082_253_52)
    } else {
        let i = BLACKBODY_FROM.iter().filter(|&&from| t >= from).count();
        let (r, g, b) = (BLACKBODY_R[i], BLACKBODY_G[i], BLACKBODY_B[i]);
        let t_inv = 1.0 / t;
        Vec3::new(
            r[0] * t_inv + r[1] * t + r[2],
            g[0] * t_inv + g[1] * t + g[2],
            ((b[0] * t + b[1]) * t + b[2]) * t + b[3],
        )
    };
    c.max(Vec3::ZERO)
}

/// CIE 1931 colour matching functions x̄, ȳ, z̄ from 380 to 780 nm in steps of 5.
const CIE: [[f32; 3]; 81] = [
    [0.0014, 0.0000, 0.0065],
    [0.0022, 0.0001, 0.0105],
    [0.0042, 0.0001, 0.0201],
    [0.0076, 0.0002, 0.0362],
    [0.0143, 0.0004, 0.0679],
    [0.0232, 0.0006, 0.1102],
    [0.0435, 0.0012, 0.2074],
    [0.0776, 0.0022, 0.3713],
    [0.1344, 0.0040, 0.6456],
    [0.2148, 0.0073, 1.0391],
    [0.2839, 0.0116, 1.3856],
    [0.3285, 0.0168, 1.6230],
    [0.3483, 0.0230, 1.7471],
    [0.3481, 0.0298, 1.7826],
    [0.3362, 0.0380, 1.7721],
    [0.3187, 0.0480, 1.7441],
    [0.2908, 0.0600, 1.6692],
    [0.2511, 0.0739, 1.5281],
    [0.1954, 0.0910, 1.2876],
    [0.1421, 0.1126, 1.0419],
    [0.0956, 0.1390, 0.8130],
    [0.0580, 0.1693, 0.6162],
    [0.0320, 0.2080, 0.4652],
    [0.0147, 0.2586, 0.3533],
    [0.0049, 0.3230, 0.2720],
    [0.0024, 0.4073, 0.2123],
    [0.0093, 0.5030, 0.1582],
    [0.0291, 0.6082, 0.1117],
    [0.0633, 0.7100, 0.0782],
    [0.1096, 0.7932, 0.0573],
    [0.1655, 0.8620, 0.0422],
    [0.2257, 0.9149, 0.0298],
    [0.2904, 0.9540, 0.0203],
    [0.3597, 0.9803, 0.0134],
    [0.4334, 0.9950, 0.0087],
    [0.5121, 1.0000, 0.0057],
    [0.5945, 0.9950, 0.0039],
    [0.6784, 0.9786, 0.0027],
    [0.7621, 0.9520, 0.0021],
    [0.8425, 0.9154, 0.0018],
    [0.9163, 0.8700, 0.0017],
    [0.9786, 0.8163, 0.0014],
    [1.0263, 0.7570, 0.0011],
    [1.0567, 0.6949, 0.0010],
    [1.0622, 0.6310, 0.0008],
    [1.0456, 0.5668, 0.0006],
    [1.0026, 0.5030, 0.0003],
    [0.9384, 0.4412, 0.0002],
    [0.8544, 0.3810, 0.0002],
    [0.7514, 0.3210, 0.0001],
    [0.6424, 0.2650, 0.0000],
    [0.5419, 0.2170, 0.0000],
    [0.4479, 0.1750, 0.0000],
    [0.3608, 0.1382, 0.0000],
    [0.2835, 0.1070, 0.0000],
    [0.2187, 0.0816, 0.0000],
    [0.1649, 0.0610, 0.0000],
    [0.1212, 0.0446, 0.0000],
    [0.0874, 0.0320, 0.0000],
    [0.0636, 0.0232, 0.0000],
    [0.0468, 0.0170, 0.0000],
    [0.0329, 0.0119, 0.0000],
    [0.0227, 0.0082, 0.0000],
    [0.0158, 0.0057, 0.0000],
    [0.0114, 0.0041, 0.0000],
    [0.0081, 0.0029, 0.0000],
    [0.0058, 0.0021, 0.0000],
    [0.0041, 0.0015, 0.0000],
    [0.0029, 0.0010, 0.0000],
    [0.0020, 0.0007, 0.0000],
    [0.0014, 0.0005, 0.0000],
    [0.0010, 0.0004, 0.0000],
    [0.0007, 0.0002, 0.0000],
    [0.0005, 0.0002, 0.0000],
    [0.0003, 0.0001, 0.0000],
    [0.0002, 0.0001, 0.0000],
    [0.0002, 0.0001, 0.0000],
    [0.0001, 0.0000, 0.0000],
    [0.0001, 0.0000, 0.0000],
    [0.0001, 0.0000, 0.0000],
    [0.0000, 0.0000, 0.0000],
];

/// XYZ to linear Rec.709, from the Rec.709 primaries and the D65 white point (0.3127,
/// 0.3290): the matrix Blender's colour management gives Cycles (measured: Wavelength at
/// 620 nm matches to 1e-6 with it, 1.4e-4 off with the rounded textbook one).
pub(super) const XYZ_TO_REC709: [[f32; 3]; 3] = [
    [3.240_97, -1.537_383_2, -0.498_610_76],
    [-0.969_243_6, 1.875_967_5, 0.041_555_06],
    [0.055_630_08, -0.203_976_96, 1.056_971_5],
];

/// The Wavelength node: the colour of light of `nm` nanometres (black outside 380-780),
/// scaled by 1/2.52 as Cycles does so that no channel passes 1, negative channels clamped.
pub fn wavelength(nm: f32) -> Vec3 {
    let x = (nm - 380.0) / 5.0;
    if !(0.0..80.0).contains(&x) {
        return Vec3::ZERO;
    }
    let i = x as usize;
    let t = x - i as f32;
    let (a, b) = (Vec3::from(CIE[i]), Vec3::from(CIE[i + 1]));
    let xyz = a * (1.0 - t) + b * t;
    let m = XYZ_TO_REC709;
    let rgb = Vec3::new(
        Vec3::from(m[0]).dot(xyz),
        Vec3::from(m[1]).dot(xyz),
        Vec3::from(m[2]).dot(xyz),
    );
    (rgb / 2.52).max(Vec3::ZERO)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values of Cycles 5.0 (emission planes rendered to a linear EXR, tests/python's grid).
    #[test]
    fn blackbody_and_wavelength_give_cycles_values() {
        let close = |a: Vec3, b: [f32; 3]| (a - Vec3::from(b)).abs().max_element() < 2e-5;
        assert!(close(blackbody(6500.0), [1.042552, 0.984053, 1.035272]));
        assert!(close(blackbody(1600.0), [3.080953, 0.487272, 0.0]));
        assert!(close(blackbody(700.0), [5.413294, 0.0, 0.0]));
        assert!(close(wavelength(620.0), [0.866366, 0.0, 0.0]));
        assert!(close(wavelength(532.0), [0.0, 0.58515, 0.0]));
        assert!(close(wavelength(470.0), [0.0, 0.013821, 0.53701]));
        assert_eq!(wavelength(781.0), Vec3::ZERO);
    }
}

//! Tests of the Sky Texture: Preetham against its published formula, the Sun disc, the
//! horizon, the settings' wrapping, the Hosek–Wilkie tables, and the compile step.
//! (Cycles' own values are checked in tests/python/test_sky_vs_cycles.py.)

use super::*;
use crate::material::nodes::tests::lines;
use crate::material::nodes::{NodeProgram, ShadingPoint};

fn sky(settings: &str) -> NodeProgram {
    let text = format!("0 TexCoord\n1 TexSky {settings} vector=@0.Normal\n2 Output color=@1.Color");
    NodeProgram::compile(&lines(&text)).unwrap_or_else(|e| panic!("{e}"))
}

fn at(p: &NodeProgram, dir: Vec3) -> Vec3 {
    let point = ShadingPoint {
        n: dir,
        ..Default::default()
    };
    p.eval(&point, &[])
}

/// A direction at `elevation` above the horizon and `azimuth` from +y towards −x.
fn direction(elevation: f32, azimuth: f32) -> Vec3 {
    let (e, a) = (elevation.to_radians(), azimuth.to_radians());
    Vec3::new(-e.cos() * a.sin(), e.cos() * a.cos(), e.sin())
}

fn close(a: Vec3, b: Vec3, rel: f32) -> bool {
    (a - b).abs().max_element() <= rel * b.abs().max_element().max(1e-6)
}

/// Preetham, Shirley and Smits' model as the paper writes it, in f64: the Perez
/// distribution of Y, x and y normalized by its value at the zenith, times the zenith
/// values of the paper's fits (Y scaled by Cycles' 0.06), xyY to Rec.709.
fn preetham_paper(sun: [f64; 3], t: f64, view: [f64; 3]) -> [f64; 3] {
    let norm = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / l, v[1] / l, v[2] / l]
    };
    let (sun, view) = (norm(sun), norm(view));
    let theta_s = sun[2].acos();
    let theta = view[2].acos().min(std::f64::consts::FRAC_PI_2 - 0.001);
    let gamma = (sun[0] * view[0] + sun[1] * view[1] + sun[2] * view[2])
        .clamp(-1.0, 1.0)
        .acos();
    let perez = |c: [f64; 5], theta: f64, gamma: f64| {
        (1.0 + c[0] * (c[1] / theta.cos()).exp()) * (1.0 + c[2] * (c[3] * gamma).exp() + c[4] * gamma.cos().powi(2))
    };
    let cy = [
        0.1787 * t - 1.4630,
        -0.3554 * t + 0.4275,
        -0.0227 * t + 5.3251,
        0.1206 * t - 2.5771,
        -0.0670 * t + 0.3703,
    ];
    let cx = [
        -0.0193 * t - 0.2592,
        -0.0665 * t + 0.0008,
        -0.0004 * t + 0.2125,
        -0.0641 * t - 0.8989,
        -0.0033 * t + 0.0452,
    ];
    let cyc = [
        -0.0167 * t - 0.2608,
        -0.0950 * t + 0.0092,
        -0.0079 * t + 0.2102,
        -0.0441 * t - 1.6537,
        -0.0109 * t + 0.0529,
    ];
    let chi = (4.0 / 9.0 - t / 120.0) * (std::f64::consts::PI - 2.0 * theta_s);
    let yz = ((4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192) * 0.06;
    let (t1, t2, t3) = (theta_s, theta_s * theta_s, theta_s * theta_s * theta_s);
    let xz = (0.00166 * t3 - 0.00375 * t2 + 0.00209 * t1) * t * t
        + (-0.02903 * t3 + 0.06377 * t2 - 0.03202 * t1 + 0.00394) * t
        + (0.11693 * t3 - 0.21196 * t2 + 0.06052 * t1 + 0.25886);
    let ycz = (0.00275 * t3 - 0.00610 * t2 + 0.00317 * t1) * t * t
        + (-0.04214 * t3 + 0.08970 * t2 - 0.04153 * t1 + 0.00516) * t
        + (0.15346 * t3 - 0.26756 * t2 + 0.06670 * t1 + 0.26688);
    let big_y = yz * perez(cy, theta, gamma) / perez(cy, 0.0, theta_s);
    let x = xz * perez(cx, theta, gamma) / perez(cx, 0.0, theta_s);
    let y = ycz * perez(cyc, theta, gamma) / perez(cyc, 0.0, theta_s);
    let xyz = [x / y * big_y, big_y, (1.0 - x - y) / y * big_y];
    XYZ_TO_REC709.map(|row| (row[0] as f64 * xyz[0] + row[1] as f64 * xyz[1] + row[2] as f64 * xyz[2]).max(0.0))
}

#[test]
fn preetham_follows_the_published_formula() {
    for (sun, t) in [([0.0, 0.9, 0.35], 2.2), ([0.4, 0.7, 0.6], 5.0), ([-0.2, 0.3, 0.9], 8.0)] {
        let p = sky(&format!(
            "sky_type=PREETHAM sun_direction={},{},{} turbidity={t}",
            sun[0], sun[1], sun[2]
        ));
        for view in [
            [0.0, 0.0, 1.0],
            [0.3, 0.9, 0.2],
            [-0.8, -0.1, 0.5],
            [0.1, 0.99, 0.02],
            [0.0, 0.8, -0.3],
        ] {
            let want = Vec3::from(preetham_paper(sun, t, view).map(|c| c as f32));
            let got = at(&p, Vec3::from(view.map(|c| c as f32)).normalize());
            assert!(
                close(got, want, 2e-4),
                "sun {sun:?} T {t} view {view:?}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn the_sun_disc_is_its_two_pixels_mixed_and_limb_darkened() {
    for kind in ["MULTIPLE_SCATTERING", "SINGLE_SCATTERING"] {
        let settings = format!("sky_type={kind} sun_elevation=0.5 sun_rotation=0.3 sun_size=0.02 sun_intensity=2");
        let disc = sky(&settings);
        let no_disc = sky(&format!("{settings} sun_disc=0"));
        let Some(Op::Sky(s)) = disc.ops.iter().find(|op| matches!(op, Op::Sky(_))) else {
            panic!("no sky op");
        };
        let Model::Scattering(s) = &s.model else {
            panic!("not a scattering sky")
        };
        // The kernel's Sun: rotation 0.3 turns it from +y towards +x.
        let centre = direction(0.5f32.to_degrees(), -0.3f32.to_degrees());
        let sun = (s.sun.bottom + s.sun.top) * 0.5 * 2.0;
        let want = xyz_to_rgb(sun + s.lookup_dir(centre));
        assert!(
            close(at(&disc, centre), want, 1e-3),
            "{kind}: {} vs {want}",
            at(&disc, centre)
        );
        // Many times brighter than the sky, and gone with the disc.
        assert!(at(&disc, centre).y > 1000.0 * at(&no_disc, centre).y, "{kind}");
        // Towards the limb the disc darkens to 0.4 of its centre; past it, the sky alone.
        let near_limb = direction(0.5f32.to_degrees() + 0.0099f32.to_degrees(), -0.3f32.to_degrees());
        let ratio = at(&disc, near_limb).y / at(&disc, centre).y;
        assert!((0.4..0.6).contains(&ratio), "{kind}: limb {ratio}");
        let outside = direction(0.5f32.to_degrees() + 0.0101f32.to_degrees(), -0.3f32.to_degrees());
        assert_eq!(at(&disc, outside), at(&no_disc, outside), "{kind}");
    }
}

#[test]
fn single_scattering_has_no_sun_below_the_horizon() {
    let p = sky("sky_type=SINGLE_SCATTERING sun_elevation=-0.1");
    let Some(Op::Sky(s)) = p.ops.iter().find(|op| matches!(op, Op::Sky(_))) else {
        panic!("no sky op");
    };
    let Model::Scattering(s) = &s.model else {
        panic!("not a scattering sky")
    };
    assert_eq!(s.sun.bottom, Vec3::ZERO);
    assert_eq!(s.sun.top, Vec3::ZERO);
}

#[test]
fn every_model_is_continuous_at_the_horizon() {
    for settings in [
        "sky_type=MULTIPLE_SCATTERING sun_disc=0",
        "sky_type=SINGLE_SCATTERING sun_disc=0",
        "sky_type=PREETHAM sun_direction=0,0.9,0.35",
        "sky_type=HOSEK_WILKIE sun_direction=0,0.9,0.35 turbidity=4",
    ] {
        let p = sky(settings);
        for azimuth in [0.0, 60.0, 180.0] {
            let above = at(&p, direction(0.01, azimuth));
            let below = at(&p, direction(-0.01, azimuth));
            assert!(above.y > 0.0, "{settings}");
            assert!(
                close(below, above, 0.02),
                "{settings} at {azimuth}: {below} below, {above} above"
            );
        }
    }
}

#[test]
fn the_precompute_is_deterministic() {
    for kind in ["MULTIPLE_SCATTERING", "SINGLE_SCATTERING"] {
        let settings = format!("sky_type={kind} sun_elevation=0.3 altitude=500 aerosol_density=2");
        assert_eq!(sky(&settings), sky(&settings), "{kind}");
    }
}

#[test]
fn the_sun_wraps_as_cycles_simplifies_it() {
    let (e, r) = wrap_sun(100f32.to_radians(), 0.0);
    assert!(
        (e - 80f32.to_radians()).abs() < 1e-5 && (r - PI).abs() < 1e-5,
        "{e} {r}"
    );
    let (e, r) = wrap_sun(0.2, -0.5);
    assert!((e - 0.2).abs() < 1e-6 && (r - 0.5).abs() < 1e-5, "{e} {r}");
    let (e, _) = wrap_sun(0.2 + TAU, 0.0);
    assert!((e - 0.2).abs() < 1e-5, "{e}");
}

#[test]
fn hosek_tables_hold_the_published_entries() {
    // datasetXYZ1 starts -1.117001, -0.1867262; datasetXYZRad3 ends 59.36468, 31.10255.
    assert_eq!(perez::HOSEK_XYZ[0][..2], [-1.117001, -0.1867262]);
    assert_eq!(perez::HOSEK_XYZ_RAD[2][118..], [59.36468, 31.10255]);
}

#[test]
fn an_unknown_model_or_setting_is_an_error() {
    let text = "0 TexCoord\n1 TexSky sky_type=NISHITA vector=@0.Normal\n2 Output color=@1.Color";
    let err = NodeProgram::compile(&lines(text)).unwrap_err();
    assert!(err.contains("sky_type") && err.contains("MULTIPLE_SCATTERING"), "{err}");
    let text = "0 TexCoord\n1 TexSky altitude=@0.Normal vector=@0.Normal\n2 Output color=@1.Color";
    let err = NodeProgram::compile(&lines(text)).unwrap_err();
    assert!(err.contains("altitude"), "{err}");
}

#[test]
fn bad_directions_do_not_panic() {
    let p = sky("sky_type=MULTIPLE_SCATTERING");
    for dir in [
        Vec3::ZERO,
        Vec3::splat(f32::NAN),
        Vec3::splat(f32::INFINITY),
        Vec3::new(0.0, 0.0, -5.0),
    ] {
        let _ = at(&p, dir);
    }
}

#[test]
fn degenerate_settings_do_not_panic() {
    for kind in SKY_TYPES {
        // (The parser refuses NaN and infinities.)
        for v in ["0", "1e30", "-3e38"] {
            let settings: Vec<String> = [
                "sun_size",
                "sun_intensity",
                "sun_elevation",
                "sun_rotation",
                "altitude",
                "air_density",
                "aerosol_density",
                "ozone_density",
                "turbidity",
                "ground_albedo",
            ]
            .iter()
            .map(|n| format!("{n}={v}"))
            .collect();
            let p = sky(&format!(
                "sky_type={kind} sun_direction={v},{v},{v} {}",
                settings.join(" ")
            ));
            let _ = at(&p, direction(10.0, 30.0));
        }
    }
}

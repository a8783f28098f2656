//! World lighting against closed forms: a white diffuse sphere inside a constant world
//! stays at the world's value (the furnace), inside a world that grows linearly with
//! height it shows the analytic irradiance, and under a world with a small hot spot the
//! importance map finds the spot (same mean as BSDF rays alone, far less variance); inside
//! a checker HDRI of values from 0.01 to 1000 it shows the exact irradiance of the cells.

mod common;

use common::render_path;
use std::f64::consts::PI;

const RES: u32 = 16;

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn variance(v: &[f64]) -> f64 {
    let m = mean(v);
    v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64
}

/// Each pixel's channels, red first.
fn render(text: &str, spp: u32, seed: u64) -> Vec<[f64; 3]> {
    let film = render_path(text, RES, spp, seed);
    film.pixels
        .iter()
        .map(|p| [p.x as f64, p.y as f64, p.z as f64])
        .collect()
}

fn red(px: &[[f64; 3]]) -> Vec<f64> {
    px.iter().map(|p| p[0]).collect()
}

/// A camera 20 m from the origin along `dir`, looking back at it through a very long lens:
/// every pixel sees the unit sphere's point of normal ≈ `dir` (within half a degree).
fn camera(dir: [f64; 3]) -> String {
    let from = dir.map(|c| c * 20.0);
    let up = if dir[2].abs() > 0.9 { "0 1 0" } else { "0 0 1" };
    format!(
        "CAMERAS 1\nname Camera\nlocation {} {} {}\ngaze {} {} {}\nup {up}\nfocal 30000\nsensor 36 24\n\
         resolution {RES} {RES}\nclip_start 0.01\nclip_end 100\n",
        from[0], from[1], from[2], -dir[0], -dir[1], -dir[2]
    )
}

const SPHERE: &str =
    "SPHERES 1\nname Ball\nlocation 0 0 0\nscale 1 1 1\nmaterial_diffuse 1 1 1\nmaterial_specular 0 0 0\n\
    material_bsdf_diffuse 1\n1 1 1 1 0 0\n";

fn scene(settings: &str, dir: [f64; 3]) -> String {
    format!(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nclamp_indirect 0\n{settings}LIGHTS 0\n{}{SPHERE}",
        camera(dir)
    )
}

/// A world whose radiance along d is `1 + 0.5·d.z` (grey), as a graph.
const LINEAR_WORLD: &str = "world_nodes 5\n0 TexCoord\n1 SeparateXYZ vector=@0.Generated\n\
    2 Math operation=MULTIPLY_ADD a=@1.Z b=0.5 c=1\n3 Background color=1 strength=@2.Value\n\
    4 Output surface=@3.Background\n";

#[test]
fn a_white_sphere_in_a_constant_world_is_the_world() {
    for settings in [
        "background_color 0.7 0.5 0.3\nbackground_strength 1\n",
        // The same world as a graph that is constant: evaluated once when the scene loads.
        "world_nodes 2\n0 Background color=0.7,0.5,0.3 strength=1\n1 Output surface=@0.Background\n",
    ] {
        for dir in [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, -0.6, -0.8]] {
            let px = render(&scene(settings, dir), 64, 1);
            for (c, want) in [0.7, 0.5, 0.3].into_iter().enumerate() {
                let m = mean(&px.iter().map(|p| p[c]).collect::<Vec<_>>());
                assert!(
                    (m / want - 1.0).abs() < 0.01,
                    "{settings:?} {dir:?}: channel {c} {m} (want {want})"
                );
            }
        }
    }
}

/// Under `L(d) = a + b·d.z` a diffuse surface of normal n receives
/// `E = π·a + b·(2π/3)·n.z` (the cosine-weighted hemisphere's mean direction is 2n/3), so a
/// white sphere shows `a + (2/3)·b·n.z`; it is convex, so nothing else reaches it.
#[test]
fn a_white_sphere_in_a_linear_world_shows_the_analytic_irradiance() {
    for sampling in ["AUTOMATIC", "NONE"] {
        let settings = format!("{LINEAR_WORLD}world_sampling {sampling}\n");
        for dir in [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, 0.6, 0.8]] {
            let want = 1.0 + 2.0 / 3.0 * 0.5 * dir[2];
            let m = mean(&red(&render(&scene(&settings, dir), 128, 2)));
            assert!((m / want - 1.0).abs() < 0.005, "{sampling} {dir:?}: {m} (want {want})");
        }
    }
}

/// A world of 0.05 everywhere and a hot spot 17.5° from the zenith: `2000·max(d·s, 0)^4000`
/// around the unit `s` (a few degrees across, 95% of the light on the sphere's top).
const SPOT_WORLD: &str =
    "world_nodes 7\n0 TexCoord\n1 VectorMath operation=DOT_PRODUCT a=@0.Generated b=0.3,0,0.9539392\n\
    2 Math operation=MAXIMUM a=@1.Value b=0\n3 Math operation=POWER a=@2.Value b=4000\n\
    4 Math operation=MULTIPLY_ADD a=@3.Value b=2000 c=0.05\n5 Background color=1 strength=@4.Value\n\
    6 Output surface=@5.Background\n";

/// The sphere's top under [`SPOT_WORLD`]: `0.05 + 2000·(n·s)·2/(k + 2)` with k = 4000
/// (`∫ (d·s)^k d dω = 2π s/(k + 2)`; the spot lies wholly above the top's horizon).
const SPOT_TOP: f64 = 0.05 + 2000.0 * 0.9539392 * 2.0 / 4002.0;

/// The variance of a 16-spp render of the sphere's top under the hot spot: the importance
/// map's against BSDF sampling alone (the issue asks for the ratio; printed with
/// `--nocapture`). The map's render converges to the closed form; BSDF rays alone find the
/// spot so rarely that their variance is thousands of times larger.
#[test]
fn the_importance_map_finds_a_small_hot_spot() {
    let run = |sampling: &str, spp: u32, seed: u64| {
        let settings = format!("{SPOT_WORLD}world_sampling {sampling}\n");
        red(&render(&scene(&settings, [0.0, 0.0, 1.0]), spp, seed))
    };
    let (map, bsdf) = (run("AUTOMATIC", 16, 3), run("NONE", 16, 3));
    let ratio = variance(&bsdf) / variance(&map);
    println!(
        "hot spot, 16 spp: mean map {:.4} bsdf {:.4} (exact {SPOT_TOP:.4}); variance map {:.3e} bsdf {:.3e}, ratio {ratio:.0}",
        mean(&map),
        mean(&bsdf),
        variance(&map),
        variance(&bsdf)
    );
    assert!(ratio > 100.0, "variance ratio {ratio}");
    let m = mean(&run("AUTOMATIC", 256, 4));
    assert!((m / SPOT_TOP - 1.0).abs() < 0.005, "map {m} vs {SPOT_TOP}");
    // BSDF rays alone converge too, slowly: 4096 spp leave a few percent of noise.
    let b = mean(&run("NONE", 4096, 5));
    assert!((b / SPOT_TOP - 1.0).abs() < 0.12, "bsdf {b} vs {SPOT_TOP}");
}

/// The values of a checker HDRI of 16 × 8 cells, row by row from the top: 0.01 to 1000,
/// log-spaced.
fn checker_cells() -> Vec<f64> {
    // Log-spaced values, visited in a scrambled order so bright and dark cells mix.
    (0..128)
        .map(|k| 0.01 * 1e5f64.powf(((k * 37) % 128) as f64 / 127.0))
        .collect()
}

/// The checker as a 128 × 64 OpenEXR, each cell 8 × 8 texels.
fn write_checker(path: &std::path::Path) {
    let cells = checker_cells();
    exr::prelude::write_rgb_file(path, 128, 64, |x, y| {
        let v = cells[(y / 8) * 16 + x / 8] as f32;
        (v, v, v)
    })
    .unwrap();
}

/// Under a world made of lat-long cells a surface facing +Z receives, exactly,
/// `E = Σ L·Δφ·(sin²θ₁ − sin²θ₀)/2` over the cells of the upper hemisphere (θ polar, from
/// the zenith): ∫ cos θ sin θ dθ = sin²θ/2. A white sphere's top shows E/π.
#[test]
fn a_white_sphere_in_a_checker_hdri_shows_the_exact_irradiance() {
    let dir = common::out_dir("path_world");
    let image = dir.join("checker.exr");
    write_checker(&image);
    let cells = checker_cells();
    let mut e = 0.0;
    // Rows 0..4 (from the top) are the upper hemisphere; each spans π/8 of θ.
    for j in 0..4 {
        let (t0, t1) = (j as f64 * PI / 8.0, (j + 1) as f64 * PI / 8.0);
        let band = (t1.sin().powi(2) - t0.sin().powi(2)) / 2.0;
        for i in 0..16 {
            e += cells[j * 16 + i] * (2.0 * PI / 16.0) * band;
        }
    }
    let want = e / PI;
    let world = format!(
        "world_nodes 3\n0 TexEnvironment image={} interpolation=Closest colorspace=Linear%20Rec.709\n\
         1 Background color=@0.Color strength=1\n2 Output surface=@1.Background\n",
        image.display().to_string().replace(' ', "%20")
    );
    let m = mean(&red(&render(&scene(&world, [0.0, 0.0, 1.0]), 256, 6)));
    println!("checker HDRI: the top shows {m:.4}, exactly {want:.4}");
    assert!((m / want - 1.0).abs() < 0.01, "{m} vs {want}");
}

/// A world graph that is the same in every direction but looks an image up (an Environment
/// Texture read along a constant vector) is the texel there, not the missing-image magenta
/// a constant folded without the scene's images would give.
#[test]
fn a_constant_world_that_reads_an_image_shows_its_texel() {
    let dir = common::out_dir("path_world");
    let image = dir.join("checker-constant.exr");
    write_checker(&image);
    let v = raytracer::math::Vec3::new(1.0, 0.2, 0.3);
    let uv = raytracer::material::nodes::direction_to_equirectangular(v);
    // Closest: the texel under uv (image rows from the top), then its cell.
    let (x, y) = ((uv.x * 128.0) as usize, ((1.0 - uv.y) * 64.0) as usize);
    let want = checker_cells()[(y / 8) * 16 + x / 8];
    let world = format!(
        "world_nodes 3\n0 TexEnvironment image={} interpolation=Closest colorspace=Linear%20Rec.709 vector=1,0.2,0.3\n\
         1 Background color=@0.Color strength=1\n2 Output surface=@1.Background\n",
        image.display().to_string().replace(' ', "%20")
    );
    let px = render(&scene(&world, [0.0, 0.0, 1.0]), 16, 7);
    for c in 0..3 {
        let m = mean(&px.iter().map(|p| p[c]).collect::<Vec<_>>());
        assert!((m / want - 1.0).abs() < 0.01, "channel {c}: {m} (want {want})");
    }
}

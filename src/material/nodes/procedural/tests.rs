//! Procedural textures against values read from Cycles renders.
//!
//! Every expected value below is a centre pixel of a Cycles render (Blender 5.0.1, bpy,
//! CPU, linear EXR): a grid of emission planes, each showing one texture whose vector is a
//! constant Combine XYZ (so the plane is uniform and the pixel is the texture's value at
//! that point, free of sampling jitter). The lines are what the exporter wrote for them.

use crate::material::nodes::tests::lines;
use crate::material::nodes::{NodeProgram, ShadingPoint};
use crate::math::Vec3;

/// Output `output` of the one-node graph `node`.
fn eval(node: &str, output: &str) -> Vec3 {
    let text = format!("0 {node}\n1 Output color=@0.{output}");
    let program = NodeProgram::compile(&lines(&text)).unwrap_or_else(|e| panic!("{e}"));
    program.eval(&ShadingPoint::default(), &[])
}

/// `got` is Cycles' value up to float rounding (the ports keep Cycles' float arithmetic).
fn close(got: f32, cycles: f32, what: &str) {
    assert!((got - cycles).abs() < 1e-6, "{what}: {got} but Cycles gives {cycles}");
}

/// Checks Fac (or Value, Distance...) `first` and the Color's green and blue.
fn fac_and_color(node: &str, first: &str, cycles: [f32; 3]) {
    close(eval(node, first).x, cycles[0], first);
    let color = eval(node, "Color");
    close(color.y, cycles[1], "Color.g");
    close(color.z, cycles[2], "Color.b");
}

const P: &str = "vector=0.3,1.7,-2.2";

#[test]
fn noise_matches_cycles_in_every_dimension() {
    fac_and_color(
        &format!("TexNoise noise_dimensions=3D {P} scale=1.3 detail=2.5 roughness=0.6 lacunarity=2.1"),
        "Fac",
        [0.4353169, 0.516368, 0.6487468],
    );
    fac_and_color(
        "TexNoise noise_dimensions=1D noise_type=RIDGED_MULTIFRACTAL w=0.77 scale=2 detail=3 offset=1 gain=2",
        "Fac",
        [0.4022031, 1.1794055, 1.6130795],
    );
    fac_and_color(
        &format!(
            "TexNoise noise_dimensions=2D noise_type=HETERO_TERRAIN {P} scale=1.1 detail=1.5 offset=0.5 distortion=0.6"
        ),
        "Fac",
        [0.4003557, 0.5158477, 1.4299105],
    );
    fac_and_color(
        &format!("TexNoise noise_dimensions=4D noise_type=MULTIFRACTAL {P} w=1.3 scale=0.9 detail=4 roughness=0.4"),
        "Fac",
        [0.5573863, 0.805711, 1.4603614],
    );
}

#[test]
fn white_noise_hashes_as_cycles() {
    fac_and_color(
        "TexWhiteNoise noise_dimensions=3D vector=0.37,-1.11,2",
        "Value",
        [0.1693795, 0.0473412, 0.8192939],
    );
    fac_and_color(
        "TexWhiteNoise noise_dimensions=1D w=3",
        "Value",
        [0.7937327, 0.6276821, 0.934084],
    );
}

#[test]
fn voronoi_features_match_cycles() {
    let f1 = "TexVoronoi vector=0.3,1.7,2.2 scale=2";
    close(eval(f1, "Distance").x, 0.6365162, "F1 distance");
    close(eval(f1, "Color").y, 0.8329868, "F1 colour");
    close(eval(f1, "Position").x, 0.4414355, "F1 position");
    let smooth = format!("TexVoronoi voronoi_dimensions=2D feature=SMOOTH_F1 {P} scale=2 smoothness=0.7");
    close(eval(&smooth, "Distance").x, 0.3901349, "smooth F1 distance");
    close(eval(&smooth, "Color").x, 0.7359994, "smooth F1 colour");
    close(eval(&smooth, "Position").y, 1.605858, "smooth F1 position");
    let f2 = "TexVoronoi voronoi_dimensions=4D feature=F2 distance=MANHATTAN normalize=1 \
              vector=0.3,1.7,2.2 w=0.4 scale=1.5 detail=1.5";
    close(eval(f2, "Distance").x, 0.1483441, "fractal F2 distance");
    close(eval(f2, "Color").z, 0.3566481, "fractal F2 colour");
    close(eval(f2, "W").x, 0.5309163, "fractal F2 W");
    let edge = "TexVoronoi voronoi_dimensions=1D feature=DISTANCE_TO_EDGE w=0.77 scale=3 randomness=0.8";
    close(eval(edge, "Distance").x, 0.3967009, "distance to edge");
    let radius = format!("TexVoronoi feature=N_SPHERE_RADIUS {P} scale=2");
    close(eval(&radius, "Radius").x, 0.1729963, "n-sphere radius");
}

#[test]
fn gradient_magic_wave_and_brick_match_cycles() {
    close(
        eval("TexGradient gradient_type=RADIAL vector=-0.3,0.4,0", "Fac").x,
        0.8524163,
        "radial gradient",
    );
    let magic = eval(
        &format!("TexMagic turbulence_depth=3 {P} scale=1.2 distortion=1.7"),
        "Color",
    );
    for (got, cycles) in magic.to_array().into_iter().zip([0.0037495, 0.4311079, 0.6117133]) {
        close(got, cycles, "magic");
    }
    let wave = format!("TexWave wave_type=RINGS rings_direction=SPHERICAL {P} scale=0.7 distortion=4 detail=3");
    close(eval(&wave, "Fac").x, 0.1861376, "wave");
    let brick = eval(
        "TexBrick offset=0.3 vector=0.3,1.7,0 color1=0.9,0.3,0.1 color2=0.2,0.5,0.8 mortar=0 scale=1 bias=0.1",
        "Color",
    );
    for (got, cycles) in brick.to_array().into_iter().zip([0.2709512, 0.4797282, 0.7290488]) {
        close(got, cycles, "brick");
    }
}

#[test]
fn one_dimensional_textures_need_no_coordinates() {
    // A 1D Noise or Voronoi reads W only: no Texture Coordinate node is needed.
    assert!(eval("TexNoise noise_dimensions=1D w=0.3", "Fac").x.is_finite());
    assert!(eval("TexVoronoi voronoi_dimensions=1D w=0.3", "Distance").x.is_finite());
}

#[test]
fn gabor_matches_cycles_in_2d_and_3d() {
    let cases = [
        (
            format!("TexGabor {P} scale=1.2 frequency=1.5 anisotropy=0.6 orientation_2d=2"),
            [0.6207467, 0.9285935, 0.5567447],
        ),
        (
            format!("TexGabor gabor_type=3D {P} scale=1.2 frequency=1.5 anisotropy=0.5 orientation_3d=1,0.5,0.3"),
            [0.5248331, 0.9666479, 0.2387476],
        ),
    ];
    for (node, cycles) in cases {
        for (output, cycles) in ["Value", "Phase", "Intensity"].into_iter().zip(cycles) {
            close(eval(&node, output).x, cycles, output);
        }
    }
}

#[test]
fn noise_skips_its_color_only_when_no_line_reads_it() {
    let noise = format!("TexNoise {P} scale=1.3 detail=2.5 roughness=0.6 lacunarity=2.1");
    // Fac alone (Color not computed) and Color (computed, its red Fac) agree.
    assert_eq!(eval(&noise, "Fac").x, eval(&noise, "Color").x);
    let program = |text: &str| NodeProgram::compile(&lines(text)).unwrap_or_else(|e| panic!("{e}"));
    // Color read by a later node than the Output's: still computed.
    let via_mix = program(&format!(
        "0 {noise}\n1 Mix factor=1 a=0 b=@0.Color\n2 Output color=@1.Result"
    ));
    let color = via_mix.eval(&ShadingPoint::default(), &[]);
    assert!((color.y - 0.516368).abs() < 1e-6 && (color.z - 0.6487468).abs() < 1e-6);
}

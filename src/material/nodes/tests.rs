//! Tests of the node compiler and evaluator: what the ops compute, the conversions between
//! sockets, and the errors a bad line gives.

use super::*;
use crate::scene::desc::NodeLine;

/// A block's lines as the parser gives them (also the procedural textures' tests').
pub(super) fn lines(text: &str) -> Vec<NodeLine> {
    text.lines()
        .enumerate()
        .map(|(i, l)| NodeLine {
            span: Span {
                line: i as u32 + 1,
                col: 1,
            },
            tokens: l.split_whitespace().map(|t| (t.to_string(), Span::default())).collect(),
        })
        .collect()
}

fn eval(text: &str, at: &ShadingPoint) -> Vec3 {
    NodeProgram::compile(&lines(text))
        .unwrap_or_else(|e| panic!("{e}"))
        .eval(at, &[])
}

#[test]
fn a_lighten_mixed_checker_is_white_where_blender_shows_white() {
    let text = "0 TexCoord\n1 TexChecker vector=@0.UV color1=1,1,1 color2=0,0,0 scale=2\n\
                2 Mix data_type=RGBA blend_type=LIGHTEN factor=1 a=@1.Color b=0.25,0.5,0.75\n3 Output color=@2.Result";
    let at = |u: f32, v: f32| ShadingPoint {
        uv: Vec3::new(u, v, 0.0),
        ..Default::default()
    };
    // The first square of a scale-2 checker at the origin is colour 2 (black).
    assert_eq!(eval(text, &at(0.1, 0.1)), Vec3::new(0.25, 0.5, 0.75));
    assert_eq!(eval(text, &at(0.6, 0.1)), Vec3::ONE);
}

#[test]
fn math_and_conversions_follow_blender() {
    // A colour into a float input reads its luminance; a float into a colour is grey.
    let text = "0 RGB color=1,0,0\n1 Math operation=MULTIPLY a=@0.Color b=2\n2 Output color=@1.Value";
    let v = eval(text, &ShadingPoint::default());
    assert!((v - Vec3::splat(2.0 * 0.2126729)).abs().max_element() < 1e-6, "{v}");
    let text =
        "0 Math operation=POWER use_clamp=1 a=3 b=2\n1 CombineXYZ x=@0.Value y=0.25 z=-1\n2 Output color=@1.Vector";
    assert_eq!(eval(text, &ShadingPoint::default()), Vec3::new(1.0, 0.25, -1.0));
}

#[test]
fn separate_combine_and_invert() {
    let text = "0 TexCoord\n1 SeparateXYZ vector=@0.Object\n2 CombineColor red=@1.Z green=@1.Y blue=@1.X\n\
                3 Invert fac=1 color=@2.Color\n4 Output color=@3.Color";
    let at = ShadingPoint {
        object: Vec3::new(0.1, 0.2, 0.3),
        ..Default::default()
    };
    let v = eval(text, &at);
    assert!((v - Vec3::new(0.7, 0.8, 0.9)).abs().max_element() < 1e-6, "{v}");
}

#[test]
fn mistakes_are_named_with_their_line() {
    let err = |text: &str| NodeProgram::compile(&lines(text)).unwrap_err();
    assert_eq!(
        err("0 Math operation=MULTIPLY a=@1.Value\n1 Value value=2\n2 Output color=@0.Value"),
        "material_nodes line 1: `@1.Value` links to node 1, which is not an earlier line"
    );
    assert!(err("0 Blur\n1 Output").contains("unknown node type `Blur`"));
    assert!(err("0 Math operation=MUL\n1 Output").contains("operation must be one of ADD"));
    assert!(err("0 Math size=2\n1 Output").contains("Math has no input or setting `size`"));
    assert!(err("0 RGB color=1,0\n1 Output").contains("expected a number or r,g,b, found `1,0`"));
    assert!(err("0 TexChecker\n1 Output").contains("a Texture Coordinate node must come before it"));
    assert!(err("0 RGB\n1 RGB").contains("no Output node"));
    assert!(err("1 RGB\n0 Output").contains("expected the node number 0 first, found `1`"));
    assert!(err("0 TexCoord\n1 Value value=@0.UV\n2 Output").contains("Value's value is a constant, not a link"));
}

#[test]
fn a_color_ramp_is_baked_and_looked_up_as_cycles_does() {
    let ramp = |interp: &str, fac: f32| {
        let text = format!(
            "0 ValToRGB fac={fac} interpolation={interp} stops=0.25:1,0,0,1;0.75:0,0,1,0\n1 Output color=@0.Color"
        );
        eval(&text, &ShadingPoint::default())
    };
    assert_eq!(ramp("LINEAR", 0.1), Vec3::new(1.0, 0.0, 0.0));
    assert_eq!(ramp("LINEAR", 0.9), Vec3::new(0.0, 0.0, 1.0));
    let mid = ramp("LINEAR", 0.5);
    assert!((mid - Vec3::new(0.5, 0.0, 0.5)).abs().max_element() < 1e-6, "{mid}");
    assert_eq!(ramp("CONSTANT", 0.7), Vec3::new(1.0, 0.0, 0.0));
    let err = NodeProgram::compile(&lines("0 ValToRGB stops=0:1,0,0\n1 Output")).unwrap_err();
    assert!(err.contains("expected stops as pos:r,g,b,a"), "{err}");
}

fn shade(text: &str, at: &ShadingPoint) -> Vec<crate::scene::desc::LobeDesc> {
    let mut out = GraphLobes::default();
    NodeProgram::compile(&lines(text))
        .unwrap_or_else(|e| panic!("{e}"))
        .shade(at, &[], &mut out);
    out.lobes().to_vec()
}

#[test]
fn mix_shader_weights_follow_the_factor_and_add_shader_keeps_both() {
    use crate::scene::desc::LobeKind;
    // A checker factor: colour 1 squares (factor 1) take the second shader.
    let text = "0 TexCoord\n1 TexChecker vector=@0.UV color1=1,1,1 color2=0,0,0 scale=2\n\
                2 BsdfDiffuse color=1,0,0\n3 Emission color=0,1,0 strength=2\n\
                4 BsdfGlossy roughness=@1.Fac\n5 AddShader shader1=@3.Emission shader2=@4.BSDF\n\
                6 MixShader fac=@1.Fac shader1=@2.BSDF shader2=@5.Shader\n7 Output surface=@6.Shader";
    let at = |u: f32| ShadingPoint {
        uv: Vec3::new(u, 0.1, 0.0),
        ..Default::default()
    };
    let black = shade(text, &at(0.1));
    assert_eq!(black.len(), 1, "{black:?}");
    assert_eq!((black[0].weight, black[0].color), (1.0, Vec3::X));
    let white = shade(text, &at(0.6));
    let kinds: Vec<_> = white.iter().map(|l| (l.weight, l.kind)).collect();
    assert_eq!(
        kinds,
        [
            (1.0, LobeKind::Emission { strength: 2.0 }),
            (
                1.0,
                LobeKind::Glossy {
                    roughness: 1.0,
                    distribution: crate::scene::desc::Distribution::MultiGgx,
                }
            )
        ]
    );
    // Factors outside [0, 1] are clamped, as Cycles clamps them.
    let over = shade(
        "0 BsdfDiffuse\n1 BsdfTransparent\n2 MixShader fac=1.7 shader1=@0.BSDF shader2=@1.BSDF\n3 Output surface=@2.Shader",
        &ShadingPoint::default(),
    );
    assert_eq!(over.iter().map(|l| l.weight).collect::<Vec<_>>(), [1.0]);
}

#[test]
fn fresnel_and_layer_weight_are_cycles_formulas() {
    let at = |cos: f32, back: bool| ShadingPoint {
        n: Vec3::Z,
        incoming: Vec3::new((1.0 - cos * cos).sqrt(), 0.0, cos),
        backfacing: back,
        ..Default::default()
    };
    let fresnel = |cos, back| eval("0 Fresnel ior=1.5\n1 Output color=@0.Fac", &at(cos, back)).x;
    // Normal incidence: ((η − 1)/(η + 1))² = 0.04; grazing: 1.
    assert!((fresnel(1.0, false) - 0.04).abs() < 1e-6);
    assert!((fresnel(1e-4, false) - 1.0).abs() < 1e-3);
    // From inside, 1/1.5 past the critical angle reflects everything.
    assert_eq!(fresnel(0.5, true), 1.0);
    let facing = |blend: f32, cos| {
        eval(
            &format!("0 LayerWeight blend={blend}\n1 Output color=@0.Facing"),
            &at(cos, false),
        )
        .x
    };
    assert!((facing(0.5, 0.8) - 0.2).abs() < 1e-6);
    // blend 0.25: 1 − cos^(2·0.25).
    assert!((facing(0.25, 0.64) - 0.2).abs() < 1e-6);
}

#[test]
fn light_path_reads_the_ray() {
    let at = ShadingPoint {
        path: PathInfo {
            flags: PathInfo::GLOSSY | PathInfo::REFLECT,
            ray_length: 2.5,
            depth: 3,
            glossy_depth: 2,
            ..Default::default()
        },
        ..Default::default()
    };
    let out = |name: &str| eval(&format!("0 LightPath\n1 Output color=@0.{name}"), &at).x;
    let got = [
        "Is%20Camera%20Ray",
        "Is%20Glossy%20Ray",
        "Is%20Reflection%20Ray",
        "Ray%20Length",
        "Ray%20Depth",
        "Glossy%20Depth",
    ];
    // Output names with spaces are written with %20.
    assert_eq!(got.map(out), [0.0, 1.0, 1.0, 2.5, 3.0, 2.0]);
}

#[test]
fn shaders_and_values_do_not_mix() {
    let err = |text: &str| NodeProgram::compile(&lines(text)).expect_err("an error");
    assert_eq!(
        err("0 BsdfDiffuse\n1 Math a=@0.BSDF\n2 Output color=@1.Value"),
        "material_nodes line 2: `@0.BSDF` is a shader, which only a shader input takes"
    );
    assert_eq!(
        err("0 Value value=1\n1 Output surface=@0.Value"),
        "material_nodes line 2: `@0.Value` is a value, where a shader was expected"
    );
}

/// A Bump runs again, beside the point, only what its height depends on: a texture whose
/// vector is the implicit Generated coordinates (the first Texture Coordinate node, with no
/// link in its line) still sees the moved point, and a colour branch beside the height
/// neither changes the normal nor is run.
#[test]
fn bump_heights_run_their_cone_only() {
    let bumped = || {
        let text = "0 TexCoord\n1 TexGradient gradient_type=LINEAR\n2 Bump height=@1.Fac distance=1\n\
                    3 Output color=@2.Normal";
        let program = NodeProgram::compile(&lines(text)).unwrap_or_else(|e| panic!("{e}"));
        let at = ShadingPoint {
            n: Vec3::Z,
            ng: Vec3::Z,
            generated: Vec3::new(0.3, 0.5, 0.5),
            offsets: [
                BumpPoint {
                    p: Vec3::X * 0.01,
                    generated: Vec3::new(0.31, 0.5, 0.5),
                    ..Default::default()
                },
                BumpPoint {
                    p: Vec3::Y * 0.01,
                    generated: Vec3::new(0.3, 0.51, 0.5),
                    ..Default::default()
                },
            ],
            ..Default::default()
        };
        (program.eval(&at, &[]), program)
    };
    let (n, program) = bumped();
    // A linear gradient along x: dh/dx = 1 over the step of 0.01, so the normal leans
    // back along −x at 45°.
    assert!((n - Vec3::new(-1.0, 0.0, 1.0).normalize()).length() < 1e-4, "{n}");
    assert_eq!(program.bump_cones[0].1.as_ref(), &[0, 1]);
    // Renumbered with a colour branch (a Math of the gradient's Color) before the Bump.
    let text = "0 TexCoord\n1 TexGradient gradient_type=LINEAR\n2 TexChecker vector=@0.UV\n\
                3 Bump height=@1.Fac distance=1\n4 Output color=@3.Normal";
    let program = NodeProgram::compile(&lines(text)).unwrap();
    assert_eq!(
        program.bump_cones[0].1.as_ref(),
        &[0, 1],
        "the checker is not in the cone"
    );
}

/// The Image Texture node: Color and Alpha, the colour divided by alpha only when a line
/// reads the Alpha output (as Cycles' compiler decides), its settings checked.
#[test]
fn image_alpha_is_unassociated_only_when_read() {
    use crate::material::texture::{ColorSpace, ImageParams, ImageTexture};
    let img = ::image::RgbaImage::from_fn(1, 1, |_, _| ::image::Rgba([200, 100, 50, 102]));
    let images = [ImageTexture::from_rgba8(
        &img,
        ImageParams {
            colorspace: ColorSpace::Linear,
            ..Default::default()
        },
    )];
    let compile = |text: &str| {
        NodeProgram::compile_with(&lines(text), &mut |path, params| {
            assert_eq!((path, params.colorspace), ("a b.png", ColorSpace::Linear));
            Ok(0)
        })
    };
    let image = "0 TexCoord\n1 TexImage image=a%20b.png colorspace=Linear%20Rec.709 interpolation=Closest vector=@0.UV";
    let at = ShadingPoint::default();
    let colour = compile(&format!("{image}\n2 Output color=@1.Color")).unwrap();
    assert!((colour.eval(&at, &images).x - 200.0 * 102.0 / 255.0 / 255.0).abs() < 1e-3);
    let mixed = compile(&format!(
        "{image}\n2 Mix data_type=RGBA factor=@1.Alpha a=0 b=@1.Color\n3 Output color=@2.Result"
    ))
    .unwrap();
    let v = mixed.eval(&at, &images);
    assert!((v.x - 0.4 * 200.0 / 255.0).abs() < 3e-3, "{v}");
    let err = compile(&format!(
        "{image} projection=BOX projection_blend=x\n2 Output color=@1.Color"
    ))
    .unwrap_err();
    assert!(err.contains("projection_blend") && err.contains("line 2"), "{err}");
    let err = compile(&format!("{image} alpha_mode=premul\n2 Output color=@1.Color")).unwrap_err();
    assert!(err.contains("alpha mode `premul`") && err.contains("line 2"), "{err}");
    // Without the scene's images, Cycles' missing-image magenta with alpha 1.
    let v = mixed.eval(&at, &[]);
    assert_eq!(v, Vec3::new(1.0, 0.0, 1.0));
}

/// The Environment Texture node: its unlinked vector is the point's position, a linked one
/// is normalised, Cycles' projections pick the texels, the image wraps around the seam and
/// over the poles, and the colour is never divided by alpha.
#[test]
fn environment_reads_directions_as_cycles() {
    use crate::material::texture::{ColorSpace, ImageParams, ImageTexture};
    // 4×2 texels, rows top first; alpha 0.5 everywhere.
    let texel = |x: usize, y: usize| [x as f32 * 0.25, y as f32, 0.125, 0.5];
    let pixels: Vec<[f32; 4]> = (0..8).map(|k| texel(k % 4, k / 4)).collect();
    let params = ImageParams {
        colorspace: ColorSpace::Linear,
        ..Default::default()
    };
    let images = [ImageTexture::from_float(4, 2, &pixels, params)];
    let compile = |text: &str| {
        NodeProgram::compile_with(&lines(text), &mut |path, p| {
            assert_eq!((path, p.colorspace), ("sky.exr", ColorSpace::Linear));
            Ok(0)
        })
        .unwrap_or_else(|e| panic!("{e}"))
    };
    let env = "0 TexEnvironment image=sky.exr colorspace=Linear%20Rec.709";
    let at = |p: Vec3| ShadingPoint {
        p,
        ..Default::default()
    };
    let closest = compile(&format!("{env} interpolation=Closest\n1 Output color=@0.Color"));
    assert!(!closest.is_constant() && closest.reads_images());
    // u = 0.625 (column 2), v = 0.75 (the top row): 45° above the horizon, −45° about z.
    let dir = Vec3::new(0.5, -0.5, std::f32::consts::FRAC_1_SQRT_2);
    assert_eq!(closest.eval(&at(dir * 3.0), &images), Vec3::new(0.5, 0.0, 0.125));
    // The same through a linked vector (a Geometry node's position), and the mirror ball.
    let linked = compile(
        "0 NewGeometry\n1 TexEnvironment image=sky.exr colorspace=Linear%20Rec.709 interpolation=Closest \
         vector=@0.Position projection=MIRROR_BALL\n2 Output color=@1.Color",
    );
    // −y is the ball's middle: u = v = 0.5, texel (2, 0) from the top.
    assert_eq!(linked.eval(&at(-Vec3::Y), &images), Vec3::new(0.5, 0.0, 0.125));
    let linear = compile(&format!("{env}\n1 Output color=@0.Color"));
    // At −x (u = 0) the seam blends the first and last columns...
    let seam = linear.eval(&at(Vec3::new(-1.0, 0.0, 0.1)), &images);
    assert!((seam.x - 0.5 * (0.0 + 0.75)).abs() < 1e-4, "{seam}");
    // ... and at the pole (v = 1) REPEAT blends the top row with the bottom one, as Cycles.
    let pole = linear.eval(&at(Vec3::Z), &images);
    assert!(
        (pole - Vec3::new(0.375, 0.5, 0.125)).abs().max_element() < 1e-5,
        "{pole}"
    );
    // Alpha read, and the colour still premultiplied (Cycles has no unassociate flag here).
    let alpha = compile(&format!(
        "{env} interpolation=Closest\n1 Mix data_type=RGBA factor=1 a=@0.Alpha b=@0.Color\n2 Output color=@1.Result"
    ));
    assert_eq!(alpha.eval(&at(dir), &images), Vec3::new(0.5, 0.0, 0.125));
    let just_alpha = compile(&format!("{env}\n1 Output color=@0.Alpha"));
    assert_eq!(just_alpha.eval(&at(dir), &images), Vec3::splat(0.5));
    // Without the scene's images, Cycles' missing-image magenta.
    assert_eq!(closest.eval(&at(dir), &[]), Vec3::new(1.0, 0.0, 1.0));
    for (bad, want) in [
        (
            "projection=SPHERE",
            "projection must be one of EQUIRECTANGULAR, MIRROR_BALL",
        ),
        ("extension=CLIP", "has no input or setting `extension`"),
        ("alpha_mode=premul", "alpha mode `premul`"),
    ] {
        let text = format!("{env} {bad}\n1 Output color=@0.Color");
        let err = NodeProgram::compile_with(&lines(&text), &mut |_, _| Ok(0)).unwrap_err();
        assert!(err.contains(want) && err.contains("line 1"), "{err}");
    }
    let err = NodeProgram::compile(&lines("0 TexEnvironment\n1 Output color=@0.Color")).unwrap_err();
    assert!(err.contains("TexEnvironment needs its image"), "{err}");
}

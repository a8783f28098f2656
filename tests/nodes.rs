//! Shader-node graphs end to end: a `material_nodes` block in a scene file is parsed,
//! compiled with the material and evaluated while rendering; a mistake in it stops loading
//! with the file, the object's line and the node's line. (Node by node against Cycles:
//! tests/python/test_nodes_vs_cycles.py.)

mod common;

use common::*;
use raytracer::integrator::IntegratorKind;
use raytracer::job::{RenderJob, RenderOptions};
use raytracer::scene;
use std::path::Path;

/// A camera looking straight down at a unit plane whose Emission colour is `nodes`'s.
fn plane(nodes: &str) -> String {
    let lines = nodes.lines().count();
    format!(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0 0 0\nbackground_strength 0\nfilter_width 0.01\n\
         CAMERAS 1\nname Camera\nlocation 0 0 2\ngaze 0 0 -1\nup 0 1 0\nfocal 36\nsensor 36 36\nresolution 8 8\n\
         clip_start 0.1\nclip_end 100\n\
         PLANES 1\nname Plane\npoints 4\n-1 -1 0\n1 -1 0\n-1 1 0\n1 1 0\n\
         material_bsdf_emission 1\n1 1 1 1 1 1\nmaterial_nodes {lines}\n{nodes}\n"
    )
}

#[test]
fn a_graph_colours_the_surface() {
    // LIGHTEN of a checker (black or white squares) over a colour: white squares stay
    // white, black ones take the colour. Blender's default grey world is off.
    let text = plane(
        "0 TexCoord\n1 TexChecker vector=@0.Generated color1=1,1,1 color2=0,0,0 scale=2\n\
         2 Mix data_type=RGBA blend_type=LIGHTEN factor=1 a=@1.Color b=0.25,0.5,0.75\n3 Output color=@2.Result",
    );
    let job = text_job(
        &text,
        RenderOptions {
            integrator: IntegratorKind::Path,
            spp: Some(4),
            ..Default::default()
        },
    );
    let film = film(&job);
    let mut seen = Vec::new();
    for p in &film.pixels {
        let close = |c: [f32; 3]| (p.x - c[0]).abs() < 1e-3 && (p.y - c[1]).abs() < 1e-3 && (p.z - c[2]).abs() < 1e-3;
        let c = if close([1.0, 1.0, 1.0]) {
            "white"
        } else if close([0.25, 0.5, 0.75]) {
            "colour"
        } else {
            "other"
        };
        seen.push(c);
    }
    assert!(seen.iter().filter(|&&c| c == "white").count() >= 16, "{seen:?}");
    assert!(seen.iter().filter(|&&c| c == "colour").count() >= 16, "{seen:?}");
}

#[test]
fn a_mistake_names_the_file_the_object_and_the_node_line() {
    let text = plane("0 Math operation=MULTIPLY a=@1.Value\n1 Output color=@0.Value");
    let parsed = scene::parse_str(&text, Path::new("nodes.txt")).unwrap_or_else(|e| panic!("{e}"));
    let err = RenderJob::new(&parsed.desc, RenderOptions::default())
        .err()
        .expect("a bad link");
    let line_of = |start: &str| text.lines().position(|l| l.starts_with(start)).unwrap() + 1;
    let (object, node) = (line_of("name Plane"), line_of("0 Math"));
    assert_eq!(
        err.to_string(),
        format!(
            "nodes.txt:{object}:1: error: object `Plane`: material_nodes line {node}: `@1.Value` links to node 1, \
             which is not an earlier line"
        )
    );
}

/// A lit ball on a floor whose ball material is `material` (lines of keys).
fn ball(material: &str) -> String {
    format!(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0.2 0.2 0.2\nbackground_strength 1\n\
         CAMERAS 1\nname Camera\nlocation 0 -6 3\ngaze 0 0.9 -0.45\nup 0 0.45 0.9\nfocal 35\nsensor 36 24\n\
         resolution 24 16\nclip_start 0.1\nclip_end 100\n\
         LIGHTS 1\nname Light\nlocation 2 -2 5\nintensity 300\ncolor 1 1 1\nlight_type POINT\n\
         PLANES 1\nname Floor\npoints 4\n-5 -5 0\n5 -5 0\n-5 5 0\n5 5 0\n\
         material_bsdf_diffuse 1\n1 0.8 0.8 0.8 0 0\n\
         SPHERES 1\nname Ball\nlocation 0 0 1\nscale 1 1 1\n{material}\n"
    )
}

fn render(text: &str) -> Vec<raytracer::math::Vec3> {
    let job = text_job(
        text,
        RenderOptions {
            integrator: IntegratorKind::Path,
            spp: Some(8),
            ..Default::default()
        },
    );
    let pixels = film(&job).pixels;
    // The ball and the floor are lit (a black picture would match anything).
    let red = pixels.iter().filter(|p| p.x > 0.05).count();
    assert!(red > pixels.len() / 2, "{red} of {} pixels lit", pixels.len());
    pixels
}

#[test]
fn a_constant_surface_graph_renders_as_its_rows_do() {
    // Roughness 0.2 · 2 through a Math node, Mix Shader factor 0.25: constants, folded
    // when the scene loads into the rows that say the same.
    let graph = "material_nodes 6\n0 Value value=0.2\n1 Math operation=MULTIPLY a=@0.Value b=2\n\
                 2 BsdfDiffuse color=0.8,0.2,0.1\n3 BsdfGlossy color=1,1,1 roughness=@1.Value\n\
                 4 MixShader fac=0.25 shader1=@2.BSDF shader2=@3.BSDF\n5 Output surface=@4.Shader";
    let rows = "material_bsdf_diffuse 1\n0.75 0.8 0.2 0.1 0 0\nmaterial_bsdf_glossy 1\n0.25 1 1 1 0.4 0";
    assert_eq!(render(&ball(graph)), render(&ball(rows)));
}

#[test]
fn a_varying_surface_graph_shades_each_point() {
    // A Mix Shader whose factor is the Geometry node's Backfacing... seen from outside, 0:
    // the ball is the first shader everywhere, and renders as its rows do.
    let graph =
        "material_nodes 5\n0 NewGeometry\n1 BsdfDiffuse color=0.8,0.2,0.1\n2 Emission color=1,0,0 strength=50\n\
                 3 MixShader fac=@0.Backfacing shader1=@1.BSDF shader2=@2.Emission\n4 Output surface=@3.Shader";
    let rows = "material_bsdf_diffuse 1\n1 0.8 0.2 0.1 0 0";
    let (a, b) = (render(&ball(graph)), render(&ball(rows)));
    let diff: f32 = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0, f32::max);
    assert!(diff < 1e-4, "largest difference {diff}");
}

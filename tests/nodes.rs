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

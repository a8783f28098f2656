//! The parser's tests: values, entries, sections and errors with their locations, and the
//! conversion of every key to the description. The expected values are written as the seed
//! files write them.
#![allow(clippy::excessive_precision)]

use super::*;
use std::path::PathBuf;

const SEED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/scenes/seed-ascii");

fn parse(src: &str) -> Result<Parsed, SceneError> {
    parse_str(src, Path::new("t.txt"))
}

/// The first error of `src`, displayed.
fn err(src: &str) -> String {
    match parse(src) {
        Ok(_) => panic!("expected an error for:\n{src}"),
        Err(e) => e.to_string(),
    }
}

fn ok(src: &str) -> Parsed {
    parse(src).unwrap_or_else(|e| panic!("{e}"))
}

fn warnings(src: &str) -> Vec<String> {
    ok(src).warnings.iter().map(|w| w.to_string()).collect()
}

/// A valid camera section (5 lines) to put in front of the line under test.
const CAM: &str = "CAMERAS 1\nname Cam\nlocation 0 0 0\ngaze 0 1 0\nup 0 0 1\n";

fn sphere_with(line: &str) -> String {
    format!("SPHERES 1\nname S\n{line}\n")
}

fn seed(name: &str) -> Parsed {
    let path = PathBuf::from(SEED).join(name);
    load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-6
}

// ---- Values ----

#[test]
fn wrong_count_of_numbers_points_at_key_or_first_surplus_value() {
    assert_eq!(
        err(&sphere_with("location 1 2")),
        "t.txt:3:1: error: expected 3 numbers after `location`, found 2"
    );
    assert_eq!(
        err(&sphere_with("location 1 2 3 4")),
        "t.txt:3:16: error: expected 3 numbers after `location`, found 4"
    );
    assert_eq!(
        err(&sphere_with("material_shininess")),
        "t.txt:3:1: error: expected 1 number after `material_shininess`, found 0"
    );
}

#[test]
fn not_a_number() {
    assert_eq!(
        err(&sphere_with("location 1 abc 3")),
        "t.txt:3:12: error: expected a number, found `abc`"
    );
    assert_eq!(
        err(&sphere_with("scale 1 2 3,")),
        "t.txt:3:11: error: expected a number, found `3,`"
    );
}

#[test]
fn nan_infinity_and_out_of_range() {
    assert_eq!(
        err(&sphere_with("location nan 0 0")),
        "t.txt:3:10: error: expected a finite number, found `nan`"
    );
    assert_eq!(
        err(&sphere_with("location 0 -inf 0")),
        "t.txt:3:12: error: expected a finite number, found `-inf`"
    );
    assert_eq!(
        err(&sphere_with("location 0 0 1e39")),
        "t.txt:3:14: error: number `1e39` is out of range (the largest is about 3.4e38)"
    );
    assert_eq!(
        err(&sphere_with("scale -1e400 1 1")),
        "t.txt:3:7: error: number `-1e400` is out of range (the largest is about 3.4e38)"
    );
    // Underflow is not an error: the value is zero.
    let p = ok(&sphere_with("location 1e-50 0 0"));
    assert_eq!(p.desc.objects[0].location, Vec3::ZERO);
}

#[test]
fn integers() {
    let res = |v: &str| err(&CAM.replace("up 0 0 1\n", &format!("up 0 0 1\nresolution {v}\n")));
    assert_eq!(
        res("1920.5 1080"),
        "t.txt:6:12: error: expected a non-negative integer, found `1920.5`"
    );
    assert_eq!(
        res("-1 1080"),
        "t.txt:6:12: error: expected a non-negative integer, found `-1`"
    );
    assert_eq!(
        res("1920"),
        "t.txt:6:1: error: expected 2 integers after `resolution`, found 1"
    );
    assert_eq!(
        res("99999999999 1"),
        "t.txt:6:12: error: integer `99999999999` is out of range"
    );
    assert_eq!(
        res("0 1080"),
        "t.txt:6:1: error: expected a resolution of at least 1 1, found `0 1080`"
    );
    assert_eq!(
        err("SCENE_SETTINGS\nframe_current 1.5\n"),
        "t.txt:2:15: error: expected an integer, found `1.5`"
    );
    assert_eq!(
        err("SCENE_SETTINGS\nframe_end 3000000000\n"),
        "t.txt:2:11: error: integer `3000000000` is out of range"
    );
    assert_eq!(ok("SCENE_SETTINGS\nframe_current -5\n").desc.settings.frame_current, -5);
}

#[test]
fn booleans_and_words() {
    assert_eq!(
        err(&sphere_with("visible 2")),
        "t.txt:3:9: error: expected 0 or 1, found `2`"
    );
    assert_eq!(
        err(&sphere_with("visible")),
        "t.txt:3:1: error: expected 0 or 1 after `visible`, found 0"
    );
    let light = |l: &str| format!("LIGHTS 1\nname L\nlocation 0 0 0\nintensity 1\n{l}\n");
    assert_eq!(
        err(&light("light_type LAMP")),
        "t.txt:5:12: error: expected one of POINT, SUN, SPOT, AREA after `light_type`, found `LAMP`"
    );
    assert_eq!(
        err(&light("light_type SPOT AREA")),
        "t.txt:5:17: error: expected 1 word after `light_type`, found 2"
    );
}

#[test]
fn empty_text_is_an_error() {
    assert_eq!(
        err("SPHERES 1\nname   \n"),
        "t.txt:2:1: error: expected text after `name`, found end of line"
    );
    assert_eq!(
        err(&sphere_with("material_texture ")),
        "t.txt:3:1: error: expected text after `material_texture`, found end of line"
    );
    let p = ok(&sphere_with("material_texture  my textures/wood 1.png  "));
    assert_eq!(
        p.desc.objects[0].material.texture.as_deref(),
        Some("my textures/wood 1.png")
    );
}

// ---- Structure ----

#[test]
fn section_count_mismatch_is_reported_at_the_header() {
    let two = CAM.replace("CAMERAS 1", "CAMERAS 2");
    assert_eq!(err(&two), "t.txt:1:1: error: CAMERAS declares 2 entries but 1 follows");
    assert_eq!(
        err("SPHERES 1\n"),
        "t.txt:1:1: error: SPHERES declares 1 entry but 0 follow"
    );
    assert_eq!(
        err("SPHERES 0\nname A\nname B\n"),
        "t.txt:1:1: error: SPHERES declares 0 entries but 2 follow"
    );
    assert_eq!(
        err("SPHERES\n"),
        "t.txt:1:1: error: expected 1 integer after `SPHERES`, found 0"
    );
    assert_eq!(
        err("SPHERES -1\n"),
        "t.txt:1:9: error: expected a non-negative integer, found `-1`"
    );
    assert_eq!(
        err("SCENE_SETTINGS 1\n"),
        "t.txt:1:16: error: expected nothing after `SCENE_SETTINGS`, found `1`"
    );
}

#[test]
fn unknown_section() {
    assert_eq!(
        err("SPHERES 0\nWIDGETS 2\nname W\nsize 3\nCONES 0\n"),
        "t.txt:2:1: error: unknown section `WIDGETS`; the sections are SCENE_SETTINGS, CAMERAS, LIGHTS, SPHERES, CUBES, PLANES, TORUSES, CYLINDERS, CONES, MESHES"
    );
    // Its body is skipped, so that error is the only one.
    let e = parse("SPHERES 0\nWIDGETS 2\nname W\nsize 3\nCONES 0\n")
        .err()
        .map(|e| e.more.len());
    assert_eq!(e, Some(0));
}

#[test]
fn key_outside_an_entry() {
    assert_eq!(
        err("SPHERES 1\nlocation 0 0 0\nname S\n"),
        "t.txt:2:1: error: `location` comes before the first `name` of SPHERES: each entry starts with its `name` line"
    );
    assert_eq!(
        err("location 0 0 0\nSPHERES 0\n"),
        "t.txt:1:1: error: key `location` is outside a section: the file must start with a section header such as `SCENE_SETTINGS`"
    );
    assert_eq!(err("1 2 3\n"), "t.txt:1:1: error: expected a section header, found `1`");
    assert_eq!(
        err(&sphere_with("0.5 0.5 0.5")),
        "t.txt:3:1: error: expected a key, found `0.5`"
    );
}

#[test]
fn missing_required_key_is_reported_at_the_name_line() {
    let no_gaze = CAM.replace("gaze 0 1 0\n", "");
    assert_eq!(
        err(&no_gaze),
        "t.txt:2:1: error: missing required key `gaze` for camera `Cam`"
    );
    assert_eq!(
        err("LIGHTS 1\nname L\nlocation 0 0 0\n"),
        "t.txt:2:1: error: missing required key `intensity` for light `L`"
    );
    assert_eq!(
        err("PLANES 1\nname P\nvisible 1\n"),
        "t.txt:2:1: error: missing required key `points` for plane `P`"
    );
}

#[test]
fn duplicate_section() {
    assert_eq!(
        err("SPHERES 0\nCUBES 0\nSPHERES 0\n"),
        "t.txt:3:1: error: duplicate section `SPHERES` (first at line 1)"
    );
}

#[test]
fn format_line() {
    assert_eq!(
        ok("FORMAT raytracer 1\nSPHERES 0\n").desc.dialect,
        Dialect::Raytracer(1)
    );
    assert_eq!(ok("SPHERES 0\n").desc.dialect, Dialect::Seed);
    assert_eq!(
        err("FORMAT raytracer 2\nSPHERES 0\n"),
        "t.txt:1:18: error: unsupported format version 2: this program reads `FORMAT raytracer 1`"
    );
    assert_eq!(
        err("FORMAT raytracer 0\n"),
        "t.txt:1:18: error: unsupported format version 0: this program reads `FORMAT raytracer 1`"
    );
    assert_eq!(
        err("FORMAT povray 1\n"),
        "t.txt:1:8: error: expected `raytracer` after `FORMAT`, found `povray`"
    );
    assert_eq!(
        err("FORMAT raytracer\n"),
        "t.txt:1:1: error: expected a version number after `FORMAT raytracer`, found end of line"
    );
    assert_eq!(
        err("FORMAT raytracer 1.5\n"),
        "t.txt:1:18: error: expected a non-negative integer, found `1.5`"
    );
    assert_eq!(
        err("SPHERES 0\nFORMAT raytracer 1\n"),
        "t.txt:2:1: error: `FORMAT` must be the first line of the file"
    );
    // A comment or blank line may come first.
    assert_eq!(
        ok("# exported\n\nFORMAT raytracer 1\n").desc.dialect,
        Dialect::Raytracer(1)
    );
}

#[test]
fn unknown_key_is_a_warning_and_skipped_with_its_rows() {
    let src = sphere_with("sheen 0.5\nlocation 1 2 3\ntangents 2\n1 0 0\n0 1 0\nscale 2 2 2");
    assert_eq!(
        warnings(&src),
        [
            "t.txt:3:1: warning: unknown key `sheen` in SPHERES; it is ignored",
            "t.txt:5:1: warning: unknown key `tangents` in SPHERES; it is ignored"
        ]
    );
    let o = &ok(&src).desc.objects[0];
    assert_eq!((o.location, o.scale), (Vec3::new(1.0, 2.0, 3.0), Vec3::splat(2.0)));
}

#[test]
fn repeated_key_is_a_warning_and_the_last_wins() {
    let src = sphere_with("location 1 1 1\nlocation 2 2 2");
    assert_eq!(
        warnings(&src),
        ["t.txt:4:1: warning: `location` is given twice for sphere `S` (first at line 3); the last value is used"]
    );
    assert_eq!(ok(&src).desc.objects[0].location, Vec3::splat(2.0));
    // `translation` and `location` are the same key in CUBES.
    let cube = "CUBES 1\nname C\ntranslation 1 1 1\nlocation 3 3 3\n";
    assert_eq!(ok(cube).desc.objects[0].location, Vec3::splat(3.0));
    assert_eq!(ok(cube).warnings.len(), 1);
}

#[test]
fn several_errors_are_collected_in_file_order() {
    let src = "SPHERES 3\nname A\nlocation 1 2\nname B\nvisible 7\nname C\nscale x 1 1\n";
    let e = parse(src).expect_err("three errors");
    let all: Vec<String> = e.all().map(|e| e.to_string()).collect();
    assert_eq!(
        all,
        [
            "t.txt:3:1: error: expected 3 numbers after `location`, found 2",
            "t.txt:5:9: error: expected 0 or 1, found `7`",
            "t.txt:7:7: error: expected a number, found `x`",
        ]
    );
    let many = "SPHERES 0\n".to_string() + &"1 2 3\nFOO\n".repeat(100);
    assert_eq!(parse(&many).err().map(|e| e.more.len() + 1), Some(MAX_ERRORS));
}

// ---- Cameras, lights, objects ----

#[test]
fn camera_frame_is_orthonormalised() {
    let p = ok(&CAM.replace("gaze 0 1 0", "gaze 0 2 0").replace("up 0 0 1", "up 0 1 1"));
    let c = &p.desc.cameras[0];
    assert!(close(c.gaze, Vec3::Y) && close(c.up, Vec3::Z), "{c:?}");
    let huge = ok(&CAM.replace("gaze 0 1 0", "gaze 3e38 3e38 0"));
    assert!(close(huge.desc.cameras[0].gaze, Vec3::new(1.0, 1.0, 0.0).normalize()));
    assert_eq!(
        err(&CAM.replace("gaze 0 1 0", "gaze 0 0 0")),
        "t.txt:4:1: error: `gaze` is the zero vector"
    );
    assert_eq!(
        err(&CAM.replace("up 0 0 1", "up 0 -3 0")),
        "t.txt:5:1: error: `up` is parallel to `gaze`"
    );
    assert_eq!(
        err(&CAM.replace("up 0 0 1", "up 0 0 0")),
        "t.txt:5:1: error: `up` is the zero vector"
    );
}

#[test]
fn camera_defaults() {
    let c = ok(CAM).desc.cameras.remove(0);
    assert_eq!((c.name.as_str(), c.span), ("Cam", Span { line: 2, col: 1 }));
    assert_eq!(
        (c.focal_mm, c.sensor_mm, c.sensor_fit, c.shift),
        (50.0, (36.0, 24.0), SensorFit::Auto, (0.0, 0.0))
    );
    assert_eq!((c.resolution, c.clip_start, c.clip_end), ((1920, 1080), 0.1, 100.0));
    assert_eq!(
        (c.dof_enabled, c.focus_distance, c.aperture_fstop, c.aperture_blades),
        (false, 10.0, 2.8, 0)
    );
    assert_eq!(c.projection, Projection::Perspective);
}

#[test]
fn invisible_objects_are_kept() {
    let o = &ok(&sphere_with("visible 0")).desc.objects[0];
    assert!(!o.visible);
}

#[test]
fn primitive_parameters_and_defaults() {
    let src = "TORUSES 2\nname T\nname U\nmajor_radius 2\nminor_radius 0.5\n\
               CYLINDERS 1\nname Cy\nCONES 1\nname Co\nradius 0.5\ndepth 3\n";
    let kinds: Vec<PrimitiveKind> = ok(src).desc.objects.iter().map(|o| o.kind).collect();
    assert_eq!(
        kinds,
        [
            PrimitiveKind::Torus {
                major_radius: 1.0,
                minor_radius: 0.25
            },
            PrimitiveKind::Torus {
                major_radius: 2.0,
                minor_radius: 0.5
            },
            PrimitiveKind::Cylinder {
                radius: 1.0,
                depth: 2.0
            },
            PrimitiveKind::Cone {
                radius: 0.5,
                depth: 3.0
            },
        ]
    );
    let s = &ok("SPHERES 1\nname S\n").desc.objects[0];
    assert_eq!(
        (s.location, s.rotation, s.scale, s.visible, s.matrix, s.motion.clone()),
        (Vec3::ZERO, Vec3::ZERO, Vec3::ONE, true, None, None)
    );
    assert_eq!(s.material, MaterialDesc::default());
}

#[test]
fn plane_points() {
    let plane = |pts: &str| format!("PLANES 1\nname P\npoints {pts}\n");
    assert_eq!(
        err(&plane("3\n0 0 0\n1 0 0\n0 1 0")),
        "t.txt:3:8: error: expected `points 4`, found `points 3`"
    );
    assert_eq!(
        err(&plane("4\n0 0 0\n1 0 0\nvisible 1")),
        "t.txt:3:1: error: expected 4 lines of 3 numbers after `points 4`, found 2"
    );
    assert_eq!(
        err(&plane("4\n0 0 0\n1 0\n0 1 0\n1 1 0")),
        "t.txt:5:1: error: expected 3 numbers on each line after `points 4`, found 2"
    );
    assert_eq!(
        err(&plane("4\n0 0 0\n1 0 0 9\n0 1 0\n1 1 0")),
        "t.txt:5:7: error: expected 3 numbers on each line after `points 4`, found 4"
    );
    assert_eq!(
        err(&plane("4\n0 0 0\n1 0 0\n0 nan 0\n1 1 0")),
        "t.txt:6:3: error: expected a finite number, found `nan`"
    );
}

#[test]
fn lights() {
    let light = |extra: &str| {
        ok(&format!("LIGHTS 1\nname L\nlocation 1 2 3\nintensity 100\n{extra}"))
            .desc
            .lights
            .remove(0)
    };
    let p = light("");
    assert_eq!(
        (p.kind.clone(), p.power, p.color, p.cast_shadows, p.soft_size),
        (LightKind::Point, 100.0, Vec3::ONE, true, 0.0)
    );
    assert_eq!(
        (p.location, p.direction, p.matrix),
        (Vec3::new(1.0, 2.0, 3.0), Vec3::NEG_Z, None)
    );
    assert_eq!((p.exposure, p.use_soft_falloff, p.visible_camera), (0.0, true, false));
    let sun = light("light_type SUN\nangle 0.1\ndirection 0 0 -2\nshadow_soft_size 0.5\n");
    assert_eq!(
        (sun.kind, sun.soft_size, sun.angle, sun.direction),
        (LightKind::Sun, 0.1, 0.1, Vec3::NEG_Z)
    );
    let disk = light("light_type AREA\narea_shape DISK\narea_size 2\narea_size_y 5\n");
    assert_eq!(
        disk.kind,
        LightKind::Area {
            shape: AreaShape::Disk,
            size: (2.0, 2.0)
        }
    );
    assert_eq!(
        err("LIGHTS 1\nname L\nlocation 1 2 3\nintensity 100\ndirection 0 0 0\n"),
        "t.txt:5:1: error: `direction` is the zero vector"
    );
}

#[test]
fn matrices_are_row_major_in_the_file() {
    let src = sphere_with("matrix\n1 0 0 5\n0 2 0 6\n0 0 3 7\n0 0 0 1");
    let m = ok(&src).desc.objects[0].matrix.expect("a matrix");
    assert_eq!(m.transform_point3(Vec3::ZERO), Vec3::new(5.0, 6.0, 7.0));
    assert_eq!(m.transform_vector3(Vec3::ONE), Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(
        err(&sphere_with("matrix 1\n")),
        "t.txt:3:8: error: expected nothing after `matrix` (its 4 rows follow on the next lines), found `1`"
    );
    assert_eq!(
        err(&sphere_with("matrix\n1 0 0 5\n0 2 0 6\nvisible 1")),
        "t.txt:3:1: error: expected 4 lines of 4 numbers after `matrix`, found 2"
    );
    assert_eq!(
        err(&sphere_with("matrix\n1 0 0 5\n0 2 0\n")),
        "t.txt:5:1: error: expected 4 numbers on each line after `matrix`, found 3"
    );
}

#[test]
fn motion_blur_needs_both_matrices() {
    let m = "\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1";
    assert_eq!(
        err(&sphere_with(&format!("motion_blur 1\nmatrix_t0{m}"))),
        "t.txt:2:1: error: missing required key `matrix_t1` for sphere `S` (`motion_blur 1` needs `matrix_t0` and `matrix_t1`)"
    );
    let still = ok(&sphere_with(&format!("motion_blur 0\nmatrix_t0{m}\nmatrix_t1{m}")));
    assert_eq!(still.desc.objects[0].motion, None);
}

// ---- Meshes ----

const MESH: &str = "MESHES 1\nname M\nvertices 3\n0 0 0\n1 0 0\n0 1 0\nfaces 1\n0 1 2\n";

#[test]
fn mesh_face_index_out_of_range() {
    assert_eq!(
        err(&MESH.replace("0 1 2", "0 1 3")),
        "t.txt:8:5: error: vertex index 3 is out of range: mesh `M` has 3 vertices (indices start at 0)"
    );
    assert_eq!(
        err(&MESH.replace("0 1 2", "0 -1 2")),
        "t.txt:8:3: error: expected a non-negative integer, found `-1`"
    );
    assert_eq!(
        err(&MESH.replace("0 1 2", "0 1.5 2")),
        "t.txt:8:3: error: expected a non-negative integer, found `1.5`"
    );
}

#[test]
fn mesh_data_must_be_consistent() {
    assert_eq!(
        err(&format!("{MESH}normals 2\n0 0 1\n0 0 1\n")),
        "t.txt:9:1: error: expected 3 normals (one per vertex), found 2"
    );
    assert_eq!(
        err(&format!("{MESH}obj a.obj\n")),
        "t.txt:3:1: error: `vertices` cannot be combined with `obj` (line 9)"
    );
    assert_eq!(
        err("MESHES 1\nname M\nobj a.obj\nfaces 0\n"),
        "t.txt:4:1: error: `faces` cannot be combined with `obj` (line 3)"
    );
    assert_eq!(
        err("MESHES 1\nname M\nvisible 1\n"),
        "t.txt:2:1: error: missing required key `obj` or `vertices` for mesh `M`"
    );
    assert_eq!(
        err("MESHES 1\nname M\nvertices 1\n0 0 0\n"),
        "t.txt:2:1: error: missing required key `faces` for mesh `M`"
    );
    let obj = ok("MESHES 1\nname M\nobj meshes/bunny 2.obj\n").desc.meshes.remove(0);
    assert_eq!(
        obj.data,
        MeshData::Obj {
            path: "meshes/bunny 2.obj".into()
        }
    );
    assert_eq!(obj.matrix, Mat4::IDENTITY);
}

#[test]
fn huge_row_counts_do_not_allocate_ahead() {
    assert_eq!(
        err("MESHES 1\nname M\nvertices 4000000000\n0 0 0\n"),
        "t.txt:3:1: error: expected 4000000000 lines of 3 numbers after `vertices 4000000000`, found 1"
    );
}

// ---- Whole files ----

#[test]
fn settings_and_extensions() {
    let src = "SCENE_SETTINGS\nbackground_color 0.1 0.2 0.3\nmax_bounces 3\nview_transform Standard\nlook AgX - High Contrast\n\
               exposure -1\ngamma 2.2\nsamples 256\nclamp_direct 0\nclamp_indirect 5\nfilter_width 2\nblur_glossy 0.5\n\
               caustics_reflective 0\ncaustics_refractive 1\nmotion_blur 1\nmotion_blur_shutter 0.25\nfilm_exposure 2\ntransparent_bounces 4\ndither_intensity 0.5\n";
    let p = ok(src);
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    let s = p.desc.settings;
    assert_eq!(
        (s.background_color, s.max_bounces, s.diffuse_bounces),
        (Vec3::new(0.1, 0.2, 0.3), 3, 4)
    );
    assert_eq!(
        (s.view_transform.as_deref(), s.look.as_deref()),
        (Some("Standard"), Some("AgX - High Contrast"))
    );
    assert_eq!(
        (
            s.exposure,
            s.gamma,
            s.samples.unwrap_or(0),
            s.clamp_direct,
            s.clamp_indirect
        ),
        (-1.0, 2.2, 256, 0.0, 5.0)
    );
    assert_eq!(
        (
            s.filter_width,
            s.blur_glossy,
            s.caustics_reflective,
            s.caustics_refractive
        ),
        (2.0, 0.5, false, true)
    );
    assert_eq!(
        (
            s.motion_blur,
            s.motion_blur_shutter,
            s.film_exposure,
            s.transparent_bounces
        ),
        (true, 0.25, 2.0, 4)
    );
    assert_eq!(s.dither, 0.5);
    assert_eq!(ok("").desc.settings, SettingsDesc::default());
    assert_eq!(SettingsDesc::default().dither, 1.0, "Blender's default");
}

#[test]
fn raytracer_dialect_round_trip() {
    // Every key of the dialect, written by hand (tests/data/roundtrip_scene.txt).
    let src = include_str!("../../../tests/data/roundtrip_scene.txt");
    let p = parse_str(src, Path::new("dir/scene.txt")).unwrap_or_else(|e| panic!("{e}"));
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    let d = p.desc;
    assert_eq!(
        (d.source.as_path(), d.dialect),
        (Path::new("dir/scene.txt"), Dialect::Raytracer(1))
    );
    assert_eq!((d.settings.samples, d.settings.motion_blur), (Some(16), true));

    let c = &d.cameras[0];
    assert_eq!(
        (c.name.as_str(), c.span.line, c.sensor_fit, c.shift, c.resolution),
        ("Main Camera", 8, SensorFit::Vertical, (0.1, -0.2), (640, 480))
    );

    let [spot, area, sun] = [&d.lights[0], &d.lights[1], &d.lights[2]];
    assert_eq!(
        (spot.kind.clone(), spot.soft_size, spot.direction),
        (LightKind::Spot { size: 0.5, blend: 0.3 }, 0.05, Vec3::NEG_Z)
    );
    assert_eq!(
        area.kind,
        LightKind::Area {
            shape: AreaShape::Rectangle,
            size: (2.0, 0.5)
        }
    );
    assert_eq!(
        (
            area.power,
            area.color,
            area.exposure,
            area.visible_camera,
            area.use_soft_falloff
        ),
        (200.5, Vec3::new(1.0, 0.9, 0.8), 1.5, true, false)
    );
    assert_eq!(
        area.matrix.map(|m| m.transform_point3(Vec3::ZERO)),
        Some(Vec3::new(1.0, 1.0, 3.0))
    );
    assert_eq!(
        (sun.kind.clone(), sun.soft_size, sun.cast_shadows),
        (LightKind::Sun, 0.02, false)
    );
    assert!(close(sun.direction, Vec3::new(1.0, 0.0, -1.0).normalize()));

    let ball = &d.objects[0];
    let steps = ball.motion.clone().expect("moving");
    let (t0, t1) = (steps[0], steps[1]);
    assert_eq!(steps.len(), 2);
    assert_eq!(
        (t0.transform_point3(Vec3::ZERO), t1.transform_point3(Vec3::ZERO)),
        (Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.5, 0.0, 1.0))
    );
    assert_eq!(
        (ball.material.emission, ball.material.emission_strength),
        (Vec3::new(1.0, 0.5, 0.0), 4.0)
    );
    assert_eq!(ball.material.texture.as_deref(), Some("tex 1.png"));

    let tri = &d.meshes[0];
    assert_eq!(
        (tri.name.as_str(), tri.span, tri.visible, tri.motion.clone()),
        ("Tri", Span { line: 66, col: 1 }, true, None)
    );
    assert_eq!(tri.matrix, Mat4::from_scale(Vec3::splat(2.0)));
    assert_eq!(
        tri.data,
        MeshData::Inline {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![Vec3::Z; 3],
            uvs: vec![Vec2::ZERO, Vec2::X, Vec2::Y],
            triangles: vec![[0, 1, 2]],
        }
    );
    assert_eq!(
        (
            tri.material.diffuse,
            tri.material.bump_map.as_deref(),
            tri.material.bump_strength
        ),
        (Vec3::new(0.1, 0.2, 0.3), Some("bump.png"), 0.5)
    );
}

#[test]
fn exporter_material_keys() {
    let src = sphere_with(
        "material_name Red Paint.001\n\
         material_bsdf_diffuse 2\n0.5 1 0 0 0.1 0\n0.25 1 1 1 0 1\n\
         material_bsdf_principled 1\n1 0.1 0.2 0.3 0.9 0.4 1.5 0 0.5 0.2 0.03 1.5 1 1 0 2 1 0\n\
         material_bsdf_glass 1\n0.25 1 1 1 0 1.45 0\n\
         material_bsdf_emission 0\n\
         material_texture_tint 0.8 0.3 0.1\nmaterial_texture_extension CLIP\nmaterial_texture_coordinates GENERATED\n\
         material_texture_interpolation Closest\nmaterial_texture_mapping_scale 2 2 2\n\
         material_checker_color1 1 0 0\nmaterial_bump_distance 0.1\nmaterial_bump_invert 1\nmaterial_bump_colorspace Non-Color",
    );
    let p = ok(&src);
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    let m = &p.desc.objects[0].material;
    let kinds: Vec<(f32, LobeKind, bool)> = m.lobes.iter().map(|l| (l.weight, l.kind, l.textured)).collect();
    let principled = PrincipledDesc {
        metallic: 0.9,
        roughness: 0.4,
        ior: 1.5,
        transmission: 0.0,
        specular_ior_level: 0.5,
        coat_weight: 0.2,
        coat_roughness: 0.03,
        coat_ior: 1.5,
        emission: Vec3::new(1.0, 1.0, 0.0),
        emission_strength: 2.0,
        alpha: 1.0,
        ..PrincipledDesc::default()
    };
    // Kind by kind in the exporter's order, whatever the order in the file.
    assert_eq!(
        kinds,
        [
            (0.5, LobeKind::Diffuse { roughness: 0.1 }, false),
            (0.25, LobeKind::Diffuse { roughness: 0.0 }, true),
            (
                0.25,
                LobeKind::Glass {
                    roughness: 0.0,
                    ior: 1.45,
                    distribution: Distribution::MultiGgx,
                    thin_film: ThinFilmDesc::NONE,
                },
                false
            ),
            (1.0, LobeKind::Principled(principled), false),
        ]
    );
    assert_eq!(m.lobes[0].color, Vec3::X);
    assert_eq!(m.lobes[3].color, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(m.texture_tint, Vec3::new(0.8, 0.3, 0.1));
    assert_eq!(
        (m.texture_extension.as_deref(), m.texture_coordinates.as_deref()),
        (Some("CLIP"), Some("GENERATED"))
    );
    assert_eq!(m.texture_mapping, Some((Vec3::ZERO, Vec3::ZERO, Vec3::splat(2.0))));
    assert_eq!(m.checker, Some((Vec3::X, Vec3::splat(0.2), 5.0)));
    assert_eq!((m.bump_distance, m.bump_invert), (0.1, true));
    let extra: Vec<(&str, &str)> = m.extra.iter().map(|(k, v)| (k.as_str(), v[0].as_str())).collect();
    assert_eq!(
        extra,
        [
            ("material_name", "Red Paint.001"),
            ("material_texture_interpolation", "Closest"),
            ("material_bump_colorspace", "Non-Color"),
        ]
    );
    assert_eq!(
        err(&sphere_with("material_bsdf_glossy 1\n1 1 1 1 0.5")),
        "t.txt:4:1: error: expected 6 numbers on each line after `material_bsdf_glossy 1`, found 5"
    );
    // Without the exporter's keys: no lobes, no texture options.
    let plain = &ok(&sphere_with("material_diffuse 1 1 1")).desc.objects[0].material;
    assert!(plain.lobes.is_empty() && plain.checker.is_none() && plain.texture_mapping.is_none());
}

#[test]
fn exporter_settings_and_light_keys() {
    let src = "SCENE_SETTINGS\nmotion_blur_position START\nLIGHTS 1\nname L\nlocation 0 0 0\nintensity 1\n";
    let p = ok(src);
    assert_eq!(
        p.desc.settings.extra,
        [("motion_blur_position".to_string(), vec!["START".to_string()])]
    );
    assert!(p.desc.lights[0].area_normalize);
    let off = ok(&format!("{src}area_normalize 0\n"));
    assert!(!off.desc.lights[0].area_normalize && off.warnings.is_empty());
}

#[test]
fn every_schema_key_is_used_by_the_description() {
    // One entry per section with every key of the schema: nothing may be left unused.
    let sample = |k: &KeySpec| -> String {
        match k.kind {
            ValueKind::Numbers(n) => vec!["1"; n].join(" "),
            ValueKind::Integers(n) | ValueKind::Counts(n) => vec!["1"; n].join(" "),
            ValueKind::Bool => "1".into(),
            ValueKind::Word(choices) => choices.first().copied().unwrap_or("PERSP").into(),
            ValueKind::Text => "text".into(),
            ValueKind::Rows { width, count, .. } => {
                let n = count.unwrap_or(1);
                format!("{n}{}", format!("\n{}", vec!["0"; width].join(" ")).repeat(n))
            }
            ValueKind::Matrix => "\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1".into(),
            ValueKind::Lines => "1\n0 RGB color=1,0,0".into(),
        }
    };
    for section in Section::ALL {
        let mut src = section.header().to_string();
        if section.has_entries() {
            src.push_str(" 1\nname E");
        }
        for k in section.keys().filter(|k| k.name != "name" && k.alias_of.is_none()) {
            // The entry gives its data inline: `obj` and `instance_of` are the other ways.
            if section == Section::Meshes && (k.name == "obj" || k.name == "instance_of") {
                continue;
            }
            src.push_str(&format!("\n{} {}", k.name, sample(k)));
        }
        // A camera needs an up that is not along the gaze.
        let src = if section == Section::Cameras {
            src.replace("up 1 1 1", "up 0 0 1")
        } else {
            src
        };
        let p = parse(&src).unwrap_or_else(|e| panic!("{e}\n{src}"));
        assert!(p.warnings.is_empty(), "{}: {:?}", section.header(), p.warnings);
    }
}

#[test]
fn seed_def_scene() {
    let p = seed("def_scene.txt");
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    let d = &p.desc;
    assert_eq!(d.dialect, Dialect::Seed);
    assert_eq!(
        (d.cameras.len(), d.lights.len(), d.objects.len(), d.meshes.len()),
        (1, 1, 3, 0)
    );
    let kinds: Vec<_> = d.objects.iter().map(|o| std::mem::discriminant(&o.kind)).collect();
    let want = [
        PrimitiveKind::Sphere,
        PrimitiveKind::Cube,
        PrimitiveKind::Plane {
            corners: [Vec3::ZERO; 4],
        },
    ];
    assert_eq!(kinds, want.iter().map(std::mem::discriminant).collect::<Vec<_>>());

    assert_eq!(d.settings.ambient_light, Vec3::splat(0.1));
    let c = &d.cameras[0];
    assert_eq!(
        (c.location, c.resolution, c.clip_end),
        (
            Vec3::new(7.358891487121582, -6.925790786743164, 4.958309173583984),
            (1920, 1080),
            100.0
        )
    );
    assert!((c.gaze.length() - 1.0).abs() < 1e-6 && c.gaze.dot(c.up).abs() < 1e-6);
    let l = &d.lights[0];
    assert_eq!(
        (l.name.as_str(), l.power, l.soft_size, l.span.line),
        ("Light", 51.0000114440918, 0.10000000149011612, 30)
    );
    let cube = &d.objects[1];
    assert_eq!(
        (cube.name.as_str(), cube.location),
        (
            "Cube",
            Vec3::new(0.24843302369117737, 0.3694864511489868, 0.8107300996780396)
        )
    );
    assert_eq!(
        cube.scale,
        Vec3::new(-0.2094457447528839, -0.09342926740646362, -0.28670254349708557)
    );
    let PrimitiveKind::Plane { corners } = d.objects[2].kind else {
        panic!("not a plane")
    };
    assert_eq!(corners[1], Vec3::new(-3.4864485263824463, 3.4864485263824463, 0.0));
    assert_eq!(d.objects[2].material.ambient, Vec3::splat(0.05));
}

#[test]
fn seed_test1() {
    let d = seed("Test1.txt").desc;
    assert_eq!((d.cameras.len(), d.lights.len(), d.objects.len()), (1, 2, 21));
    let spheres = d.objects.iter().filter(|o| o.kind == PrimitiveKind::Sphere).count();
    assert_eq!(spheres, 20);
    assert!(matches!(d.objects[20].kind, PrimitiveKind::Plane { .. }));
    assert_eq!(d.lights[1].name, "Point.001");
    assert_eq!(d.objects[1].material.shininess, 96.43675205174536);
}

#[test]
fn seed_test2() {
    let d = seed("Test2.txt").desc;
    let cubes = d.objects.iter().filter(|o| o.kind == PrimitiveKind::Cube).count();
    assert_eq!((cubes, d.objects.len()), (140, 141));
    assert!(matches!(d.objects[140].kind, PrimitiveKind::Plane { .. }));
    let c0 = &d.objects[0];
    assert_eq!(
        (c0.name.as_str(), c0.material.texture.as_deref(), c0.span.line),
        ("Cube_00", Some("tex2.jpg"), 46)
    );
    assert_eq!(
        c0.location,
        Vec3::new(0.5287643074989319, 0.6708042621612549, -0.08998827636241913)
    );
}

#[test]
fn seed_test3() {
    let d = seed("Test3.txt").desc;
    assert_eq!((d.lights.len(), d.objects.len()), (4, 1));
    let s = &d.objects[0];
    assert_eq!(
        (s.name.as_str(), s.kind, s.material.bump_map.as_deref()),
        ("Textured_Sphere", PrimitiveKind::Sphere, Some("tex3.jpg"))
    );
    assert_eq!(s.material.bump_strength, 0.5416666865348816);
    assert_eq!(d.lights[1].location, Vec3::new(1.8369701465288538e-16, 3.0, 1.5));
    assert_eq!(d.cameras[0].clip_end, 1000.0);
}

#[test]
fn load_reports_io_and_encoding_errors() {
    let missing = load(Path::new("/nonexistent/scene.txt")).expect_err("no file");
    assert!(missing.span.is_none());
    assert!(
        missing
            .to_string()
            .starts_with("/nonexistent/scene.txt: error: cannot read the scene file: "),
        "{missing}"
    );

    let dir = std::env::temp_dir().join(format!("raytracer-parse-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("latin1.txt");
    std::fs::write(&path, b"SPHERES 1\nname K\xfcbel\n").expect("write");
    let e = load(&path).expect_err("not UTF-8");
    assert_eq!(e.span, Some(Span { line: 2, col: 7 }));
    assert!(e.message.ends_with("(byte 0xfc)"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn camera_types() {
    let with = |v: &str| CAM.replace("up 0 0 1\n", &format!("up 0 0 1\n{v}\n"));
    let c = &ok(&with("camera_type ORTHO\northo_scale 3.5")).desc.cameras[0];
    assert_eq!((c.projection, c.ortho_scale), (Projection::Orthographic, 3.5));
    let c = &ok(&with("camera_type PERSP")).desc.cameras[0];
    assert_eq!((c.projection, c.ortho_scale), (Projection::Perspective, 6.0));
    assert_eq!(
        err(&with("camera_type PANO")),
        "t.txt:6:1: error: expected a camera_type of PERSP or ORTHO, found `PANO` (panoramic cameras are not supported)"
    );
    assert!(err(&with("camera_type FISHEYE")).starts_with("t.txt:6:13: error: "));
}

//! The key tables of the scene format: for every section, the keys it accepts and the
//! shape of their values. The parser reads values by these tables and the description is
//! filled from what they produce; `docs/scene-format.md` documents the same tables (a test
//! below keeps the two in step, in both directions).

/// A section of a scene file, named by its header line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Section {
    Settings,
    Cameras,
    Lights,
    Spheres,
    Cubes,
    Planes,
    Toruses,
    Cylinders,
    Cones,
    Meshes,
}

/// The shape of a key's value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueKind {
    /// `n` finite numbers on the key's line.
    Numbers(usize),
    /// `n` integers (signed, 32-bit) on the key's line.
    Integers(usize),
    /// `n` non-negative integers (32-bit) on the key's line.
    Counts(usize),
    /// `0` or `1`.
    Bool,
    /// One token; one of `choices` unless it is empty.
    Word(&'static [&'static str]),
    /// The rest of the line, trimmed; must not be empty.
    Text,
    /// `key n` on its line (n exactly `count` when given), then n lines of `width` values
    /// each: numbers, or non-negative integers when `integers`.
    Rows {
        width: usize,
        integers: bool,
        count: Option<usize>,
    },
    /// The key alone, then 4 lines of 4 numbers: a matrix written row by row.
    Matrix,
    /// `key n`, then n lines of words, each starting with a number (a shader node each:
    /// docs/scene-format.md, "Shader nodes").
    Lines,
}

/// One key of a section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KeySpec {
    pub name: &'static str,
    pub kind: ValueKind,
    /// Loading fails when an entry lacks it (reported at the entry's `name` line).
    pub required: bool,
    /// Another spelling of this key: the value is stored under the other key's name.
    pub alias_of: Option<&'static str>,
}

impl KeySpec {
    /// The name the value is stored under.
    pub fn canonical(&self) -> &'static str {
        self.alias_of.unwrap_or(self.name)
    }
}

const fn key(name: &'static str, kind: ValueKind) -> KeySpec {
    KeySpec {
        name,
        kind,
        required: false,
        alias_of: None,
    }
}

const fn required(name: &'static str, kind: ValueKind) -> KeySpec {
    KeySpec {
        name,
        kind,
        required: true,
        alias_of: None,
    }
}

const fn alias(name: &'static str, of: &'static str, kind: ValueKind) -> KeySpec {
    KeySpec {
        name,
        kind,
        required: false,
        alias_of: Some(of),
    }
}

use ValueKind::{Bool, Counts, Integers, Lines, Matrix, Numbers, Rows, Text, Word};

const NUMBER: ValueKind = Numbers(1);
const VEC2: ValueKind = Numbers(2);
const VEC3: ValueKind = Numbers(3);
const COUNT: ValueKind = Counts(1);

/// The light types, as `light_type` spells them.
pub const LIGHT_TYPES: &[&str] = &["POINT", "SUN", "SPOT", "AREA"];
/// The area light shapes, as `area_shape` spells them.
pub const AREA_SHAPES: &[&str] = &["SQUARE", "RECTANGLE", "DISK", "ELLIPSE"];
/// The camera sensor fits, as `sensor_fit` spells them.
pub const SENSOR_FITS: &[&str] = &["AUTO", "HORIZONTAL", "VERTICAL"];
/// The lobe kinds of `material_bsdf_<kind>` blocks, in the order the exporter writes them.
pub const LOBE_KINDS: &[&str] = &[
    "diffuse",
    "glossy",
    "glass",
    "refraction",
    "transparent",
    "emission",
    "principled",
];

const SETTINGS_KEYS: &[KeySpec] = &[
    key("background_color", VEC3),
    key("background_strength", NUMBER),
    key("ambient_light", VEC3),
    key("frame_current", Integers(1)),
    key("frame_start", Integers(1)),
    key("frame_end", Integers(1)),
    key("fps", NUMBER),
    key("max_bounces", COUNT),
    key("diffuse_bounces", COUNT),
    key("glossy_bounces", COUNT),
    key("transmission_bounces", COUNT),
    key("transparent_bounces", COUNT),
    key("view_transform", Text),
    key("look", Text),
    key("display_device", Text),
    key("ocio_config", Text),
    key("exposure", NUMBER),
    key("gamma", NUMBER),
    key("samples", COUNT),
    key("integrator", Word(&["path", "whitted", "normals"])),
    key("threads", COUNT),
    key("clamp_direct", NUMBER),
    key("clamp_indirect", NUMBER),
    key("filter_width", NUMBER),
    key("blur_glossy", NUMBER),
    key("caustics_reflective", Bool),
    key("caustics_refractive", Bool),
    key("motion_blur", Bool),
    key("motion_blur_shutter", NUMBER),
    key("motion_blur_position", Word(&["START", "CENTER", "END"])),
    key("film_exposure", NUMBER),
    key("dither_intensity", NUMBER),
    key(
        "shutter_curve",
        Rows {
            width: 1,
            integers: false,
            count: None,
        },
    ),
    key("film_transparent", Bool),
    key("film_transparent_glass", Bool),
    key("render_region", Numbers(4)),
    key("crop_to_region", Bool),
    key("seed", Integers(1)),
    key("animated_seed", Bool),
    key("time_limit", NUMBER),
    key("adaptive_sampling", Bool),
    key("adaptive_threshold", NUMBER),
    key("adaptive_min_samples", COUNT),
    key("denoising", Bool),
    key(
        "denoising_input_passes",
        Word(&["RGB", "RGB_ALBEDO", "RGB_ALBEDO_NORMAL"]),
    ),
    key("denoising_prefilter", Word(&["NONE", "FAST", "ACCURATE"])),
    key("denoising_quality", Word(&["HIGH", "BALANCED", "FAST"])),
    key("pixel_filter_type", Word(&["BLACKMAN_HARRIS", "GAUSSIAN", "BOX"])),
    key("world_nodes", Lines),
    key("world_visible_camera", Bool),
    key("world_visible_diffuse", Bool),
    key("world_visible_glossy", Bool),
    key("world_visible_transmission", Bool),
    key("world_sampling", Word(&["AUTOMATIC", "MANUAL", "NONE"])),
    key("world_map_resolution", COUNT),
];

const CAMERA_KEYS: &[KeySpec] = &[
    required("name", Text),
    required("location", VEC3),
    required("gaze", VEC3),
    required("up", VEC3),
    key("focal", NUMBER),
    key("sensor", VEC2),
    key("sensor_fit", Word(SENSOR_FITS)),
    key("shift", VEC2),
    key("resolution", Counts(2)),
    key("dof_enabled", Bool),
    key("focus_distance", NUMBER),
    key("aperture_fstop", NUMBER),
    key("aperture_blades", COUNT),
    // `PANO` is read so that the camera's entry can refuse it by name.
    key("camera_type", Word(&["PERSP", "ORTHO", "PANO"])),
    key("ortho_scale", NUMBER),
    key("clip_start", NUMBER),
    key("clip_end", NUMBER),
    // Camera motion blur: the camera object's world matrix at the frame and over the shutter.
    key("matrix", Matrix),
    key("motion_blur", Bool),
    key("matrix_t0", Matrix),
    key("matrix_t1", Matrix),
    key("matrix_steps", MATRIX_ROWS),
];

const LIGHT_KEYS: &[KeySpec] = &[
    required("name", Text),
    required("location", VEC3),
    required("intensity", NUMBER),
    key("color", VEC3),
    key("light_type", Word(LIGHT_TYPES)),
    key("cast_shadows", Bool),
    key("shadow_soft_size", NUMBER),
    key("direction", VEC3),
    key("angle", NUMBER),
    key("spot_size", NUMBER),
    key("spot_blend", NUMBER),
    key("area_shape", Word(AREA_SHAPES)),
    key("area_size", NUMBER),
    key("area_size_y", NUMBER),
    key("matrix", Matrix),
    key("exposure", NUMBER),
    key("use_soft_falloff", Bool),
    key("visible_camera", Bool),
    key("area_normalize", Bool),
];

/// Matrices one per row, row-major (16 numbers).
const MATRIX_ROWS: ValueKind = Rows {
    width: 16,
    integers: false,
    count: None,
};

/// Keys of every analytic object section.
const OBJECT_KEYS: &[KeySpec] = &[
    required("name", Text),
    key("location", VEC3),
    key("rotation", VEC3),
    key("scale", VEC3),
    key("matrix", Matrix),
    // The Blender object's world matrix, where the canonical shape is not the object.
    key("object_matrix", Matrix),
    key("visible", Bool),
    key("motion_blur", Bool),
    key("matrix_t0", Matrix),
    key("matrix_t1", Matrix),
    key("matrix_steps", MATRIX_ROWS),
];

/// The seed writes a cube's location as `translation`.
const CUBE_KEYS: &[KeySpec] = &[
    alias("translation", "location", VEC3),
    key(
        "face_uvs",
        Rows {
            width: 8,
            integers: false,
            count: Some(6),
        },
    ),
];

const PLANE_KEYS: &[KeySpec] = &[required(
    "points",
    Rows {
        width: 3,
        integers: false,
        count: Some(4),
    },
)];

const TORUS_KEYS: &[KeySpec] = &[key("major_radius", NUMBER), key("minor_radius", NUMBER)];

/// Cylinders and cones.
const ROUND_KEYS: &[KeySpec] = &[key("radius", NUMBER), key("depth", NUMBER)];

const MESH_KEYS: &[KeySpec] = &[
    required("name", Text),
    key("matrix", Matrix),
    key("visible", Bool),
    key("motion_blur", Bool),
    key("matrix_t0", Matrix),
    key("matrix_t1", Matrix),
    key("matrix_steps", MATRIX_ROWS),
    key("obj", Text),
    key("instance_of", Text),
    key(
        "vertices",
        Rows {
            width: 3,
            integers: false,
            count: None,
        },
    ),
    key(
        "normals",
        Rows {
            width: 3,
            integers: false,
            count: None,
        },
    ),
    key(
        "uvs",
        Rows {
            width: 2,
            integers: false,
            count: None,
        },
    ),
    key("color_names", Text),
    key("color_default", Text),
    key(
        "colors",
        Rows {
            width: 4,
            integers: false,
            count: None,
        },
    ),
    key(
        "faces",
        Rows {
            width: 3,
            integers: true,
            count: None,
        },
    ),
];

/// `material_*`: shared by every object section and `MESHES`.
/// What the Object Info node reads of an object or mesh (ext.).
const OBJECT_INFO_KEYS: &[KeySpec] = &[
    key("object_color", Numbers(4)),
    key("pass_index", COUNT),
    key("material_pass_index", COUNT),
    key("object_random", NUMBER),
    key("holdout", Bool),
];

const MATERIAL_KEYS: &[KeySpec] = &[
    key("material_diffuse", VEC3),
    key("material_specular", VEC3),
    key("material_ambient", VEC3),
    key("material_shininess", NUMBER),
    key("material_glossiness", NUMBER),
    key("material_reflectivity", NUMBER),
    key("material_transparency", NUMBER),
    key("material_refractive_index", NUMBER),
    key("material_texture", Text),
    key("material_bump_map", Text),
    key("material_bump_strength", NUMBER),
    key("material_emission", VEC3),
    key("material_emission_strength", NUMBER),
    // Our exporter's exact description of the material (docs/exporter.md).
    key("material_name", Text),
    key("material_bsdf_diffuse", lobe_rows(6)),
    key("material_bsdf_glossy", lobe_rows(6)),
    key("material_bsdf_glass", lobe_rows(7)),
    key("material_bsdf_refraction", lobe_rows(7)),
    key("material_bsdf_transparent", lobe_rows(5)),
    key("material_bsdf_emission", lobe_rows(6)),
    key("material_bsdf_principled", lobe_rows(18)),
    key("material_nodes", Lines),
    key("material_texture_tint", VEC3),
    key("material_texture_colorspace", Text),
    key(
        "material_texture_interpolation",
        Word(&["Linear", "Closest", "Cubic", "Smart"]),
    ),
    key(
        "material_texture_extension",
        Word(&["REPEAT", "EXTEND", "CLIP", "MIRROR"]),
    ),
    key("material_texture_coordinates", Word(&["UV", "GENERATED", "OBJECT"])),
    key("material_texture_mapping_location", VEC3),
    key("material_texture_mapping_rotation", VEC3),
    key("material_texture_mapping_scale", VEC3),
    key("material_checker_color1", VEC3),
    key("material_checker_color2", VEC3),
    key("material_checker_scale", NUMBER),
    key("material_bump_distance", NUMBER),
    key("material_bump_invert", Bool),
    key("material_bump_colorspace", Text),
];

const fn lobe_rows(width: usize) -> ValueKind {
    Rows {
        width,
        integers: false,
        count: None,
    }
}

impl Section {
    pub const ALL: [Section; 10] = [
        Section::Settings,
        Section::Cameras,
        Section::Lights,
        Section::Spheres,
        Section::Cubes,
        Section::Planes,
        Section::Toruses,
        Section::Cylinders,
        Section::Cones,
        Section::Meshes,
    ];

    /// The header word.
    pub fn header(self) -> &'static str {
        match self {
            Section::Settings => "SCENE_SETTINGS",
            Section::Cameras => "CAMERAS",
            Section::Lights => "LIGHTS",
            Section::Spheres => "SPHERES",
            Section::Cubes => "CUBES",
            Section::Planes => "PLANES",
            Section::Toruses => "TORUSES",
            Section::Cylinders => "CYLINDERS",
            Section::Cones => "CONES",
            Section::Meshes => "MESHES",
        }
    }

    pub fn from_header(word: &str) -> Option<Section> {
        Section::ALL.into_iter().find(|s| s.header() == word)
    }

    /// What one entry is called in messages ("camera `Camera`").
    pub fn noun(self) -> &'static str {
        match self {
            Section::Settings => "scene settings",
            Section::Cameras => "camera",
            Section::Lights => "light",
            Section::Spheres => "sphere",
            Section::Cubes => "cube",
            Section::Planes => "plane",
            Section::Toruses => "torus",
            Section::Cylinders => "cylinder",
            Section::Cones => "cone",
            Section::Meshes => "mesh",
        }
    }

    /// Whether the section is a list of `name`-started entries with a count in its header
    /// (all but `SCENE_SETTINGS`).
    pub fn has_entries(self) -> bool {
        self != Section::Settings
    }

    /// The key tables of the section, searched in order.
    fn key_groups(self) -> &'static [&'static [KeySpec]] {
        match self {
            Section::Settings => &[SETTINGS_KEYS],
            Section::Cameras => &[CAMERA_KEYS],
            Section::Lights => &[LIGHT_KEYS],
            Section::Spheres => &[OBJECT_KEYS, MATERIAL_KEYS, OBJECT_INFO_KEYS],
            Section::Cubes => &[OBJECT_KEYS, CUBE_KEYS, MATERIAL_KEYS, OBJECT_INFO_KEYS],
            Section::Planes => &[OBJECT_KEYS, PLANE_KEYS, MATERIAL_KEYS, OBJECT_INFO_KEYS],
            Section::Toruses => &[OBJECT_KEYS, TORUS_KEYS, MATERIAL_KEYS, OBJECT_INFO_KEYS],
            Section::Cylinders | Section::Cones => &[OBJECT_KEYS, ROUND_KEYS, MATERIAL_KEYS, OBJECT_INFO_KEYS],
            Section::Meshes => &[MESH_KEYS, MATERIAL_KEYS, OBJECT_INFO_KEYS],
        }
    }

    /// Every key the section accepts.
    pub fn keys(self) -> impl Iterator<Item = &'static KeySpec> {
        self.key_groups().iter().flat_map(|g| g.iter())
    }

    /// The spec of `name` in this section.
    pub fn key(self, name: &str) -> Option<&'static KeySpec> {
        self.keys().find(|k| k.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    const DOC: &str = include_str!("../../docs/scene-format.md");

    /// The key names written in backticks in the first column of the doc's tables of keys
    /// (those whose header starts `| key`; `vertices n` counts as `vertices`).
    fn documented_keys() -> BTreeSet<&'static str> {
        let mut keys = BTreeSet::new();
        let mut in_key_table = false;
        for line in DOC.lines() {
            if !line.starts_with('|') {
                in_key_table = false;
                continue;
            }
            if !line.starts_with("| `") {
                in_key_table |= line.starts_with("| key");
                continue;
            }
            if !in_key_table {
                continue;
            }
            let first_cell = line.split('|').nth(1).unwrap_or("");
            for quoted in first_cell.split('`').skip(1).step_by(2) {
                if let Some(name) = quoted.split_whitespace().next() {
                    keys.insert(name);
                }
            }
        }
        keys
    }

    #[test]
    fn every_schema_key_is_documented() {
        let documented = documented_keys();
        for section in Section::ALL {
            for k in section.keys() {
                assert!(
                    documented.contains(k.name),
                    "key `{}` of {} is missing from docs/scene-format.md",
                    k.name,
                    section.header()
                );
            }
        }
    }

    #[test]
    fn every_documented_key_is_in_the_schema() {
        for name in documented_keys() {
            assert!(
                Section::ALL.iter().any(|s| s.key(name).is_some()),
                "docs/scene-format.md documents `{name}`, which no section accepts"
            );
        }
    }

    #[test]
    fn every_section_header_is_documented() {
        for s in Section::ALL {
            let heading = DOC.lines().filter(|l| l.starts_with("## ")).any(|l| {
                l.split(|c: char| !(c.is_ascii_uppercase() || c == '_'))
                    .any(|w| w == s.header())
            });
            assert!(heading, "docs/scene-format.md has no heading for {}", s.header());
        }
    }

    #[test]
    fn keys_are_unique_per_section_and_entries_start_at_name() {
        for s in Section::ALL {
            let names: Vec<_> = s.keys().map(|k| k.name).collect();
            let unique: BTreeSet<_> = names.iter().collect();
            assert_eq!(names.len(), unique.len(), "{} lists a key twice", s.header());
            assert_eq!(s.key("name").is_some(), s.has_entries(), "{}", s.header());
            for k in s.keys() {
                if let Some(of) = k.alias_of {
                    assert_eq!(
                        s.key(of).map(|t| t.kind),
                        Some(k.kind),
                        "alias `{}` in {}",
                        k.name,
                        s.header()
                    );
                }
            }
        }
    }

    #[test]
    fn material_keys_are_shared_by_objects_and_meshes() {
        for s in Section::ALL {
            let has = s.key("material_diffuse").is_some();
            assert_eq!(
                has,
                !matches!(s, Section::Settings | Section::Cameras | Section::Lights),
                "{}",
                s.header()
            );
        }
        assert_eq!(
            Section::Cubes.key("translation").map(|k| k.canonical()),
            Some("location")
        );
        assert_eq!(Section::from_header("CONES"), Some(Section::Cones));
        assert_eq!(Section::from_header("Cones"), None);
    }
}

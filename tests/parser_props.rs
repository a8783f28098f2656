//! The parser returns `Ok` or `Err` for any text, and never panics: mutated copies of the
//! seed scenes (truncated, lines duplicated, swapped and deleted, tokens swapped and
//! replaced by hostile ones, random bytes inserted), plus small hand-picked edge cases.
//! What it accepts must also satisfy the description's invariants.

use proptest::prelude::*;
use raytracer::scene::desc::{MeshData, SceneDesc};
use raytracer::scene::{parse_str, MAX_ERRORS};
use std::path::Path;
use std::sync::OnceLock;

const SEED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/scenes/seed-ascii");
const FILES: [&str; 4] = ["def_scene.txt", "Test1.txt", "Test2.txt", "Test3.txt"];

fn seeds() -> &'static [String] {
    static SEEDS: OnceLock<Vec<String>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        FILES
            .iter()
            .map(|f| {
                let path = Path::new(SEED).join(f);
                std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            })
            .collect()
    })
}

/// Tokens that stress number parsing, counts and structure.
const HOSTILE: &[&str] = &[
    "1e39",
    "-1e400",
    "1e-50",
    "nan",
    "-inf",
    "infinity",
    "-0",
    "4294967296",
    "99999999999999999999999",
    "-1",
    "0",
    "0x10",
    "CAMERAS",
    "SPHERES 4000000000",
    "WIDGETS",
    "FORMAT raytracer 2",
    "name",
    "points 4",
    "vertices 3",
    "faces 2",
    "matrix",
    "motion_blur 1",
    "material_texture",
    "#",
    "\u{feff}",
    "é",
    "\r",
    "",
];

#[derive(Clone, Debug)]
enum Mutation {
    Truncate(usize),
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    SwapTokens(usize, usize, usize),
    ReplaceToken(usize, usize, usize),
    InsertLine(usize, usize),
    InsertBytes(usize, Vec<u8>),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let i = any::<usize>();
    prop_oneof![
        i.prop_map(Mutation::Truncate),
        i.prop_map(Mutation::DeleteLine),
        i.prop_map(Mutation::DuplicateLine),
        (i, i).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        (i, i, i).prop_map(|(l, a, b)| Mutation::SwapTokens(l, a, b)),
        (i, i, i).prop_map(|(l, t, h)| Mutation::ReplaceToken(l, t, h)),
        (i, i).prop_map(|(l, h)| Mutation::InsertLine(l, h)),
        (i, proptest::collection::vec(any::<u8>(), 1..8)).prop_map(|(p, b)| Mutation::InsertBytes(p, b)),
    ]
}

fn apply(src: &str, mutations: &[Mutation]) -> String {
    let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
    for m in mutations {
        let n = lines.len().max(1);
        match m {
            Mutation::Truncate(at) => lines.truncate(at % n),
            Mutation::DeleteLine(l) if !lines.is_empty() => {
                lines.remove(l % n);
            }
            Mutation::DuplicateLine(l) if !lines.is_empty() => {
                let line = lines[l % n].clone();
                lines.insert(l % n, line);
            }
            Mutation::SwapLines(a, b) if !lines.is_empty() => lines.swap(a % n, b % n),
            Mutation::SwapTokens(l, a, b) if !lines.is_empty() => {
                let mut tokens: Vec<&str> = lines[l % n].split(' ').collect();
                let k = tokens.len();
                tokens.swap(a % k, b % k);
                lines[l % n] = tokens.join(" ");
            }
            Mutation::ReplaceToken(l, t, h) if !lines.is_empty() => {
                let mut tokens: Vec<&str> = lines[l % n].split(' ').collect();
                let k = tokens.len();
                tokens[t % k] = HOSTILE[h % HOSTILE.len()];
                lines[l % n] = tokens.join(" ");
            }
            Mutation::InsertLine(l, h) => lines.insert(l % (lines.len() + 1), HOSTILE[h % HOSTILE.len()].to_string()),
            Mutation::InsertBytes(p, bytes) => {
                let mut text = lines.join("\n").into_bytes();
                let at = p % (text.len() + 1);
                text.splice(at..at, bytes.iter().copied());
                lines = String::from_utf8_lossy(&text).lines().map(str::to_string).collect();
            }
            _ => {}
        }
    }
    lines.join("\n")
}

/// Parses and checks what must hold either way.
fn check(src: &str) {
    match parse_str(src, Path::new("mutant.txt")) {
        Ok(p) => invariants(&p.desc),
        Err(e) => {
            assert!(e.to_string().starts_with("mutant.txt:"), "{e}");
            assert!(e.span.is_some() && e.more.len() < MAX_ERRORS, "{e:?}");
        }
    }
}

fn invariants(d: &SceneDesc) {
    for c in &d.cameras {
        assert!((c.gaze.length() - 1.0).abs() < 1e-5, "{c:?}");
        assert!(
            (c.up.length() - 1.0).abs() < 1e-5 && c.gaze.dot(c.up).abs() < 1e-5,
            "{c:?}"
        );
        assert!(c.resolution.0 > 0 && c.resolution.1 > 0);
    }
    for l in &d.lights {
        assert!(
            l.power.is_finite() && l.location.is_finite() && l.direction.is_normalized(),
            "{l:?}"
        );
    }
    for o in &d.objects {
        assert!(
            o.location.is_finite() && o.rotation.is_finite() && o.scale.is_finite(),
            "{o:?}"
        );
    }
    for m in &d.meshes {
        if let MeshData::Inline {
            positions,
            normals,
            uvs,
            triangles,
        } = &m.data
        {
            assert!(normals.is_empty() || normals.len() == positions.len());
            assert!(uvs.is_empty() || uvs.len() == positions.len());
            assert!(triangles.iter().flatten().all(|&i| (i as usize) < positions.len()));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_seed_files_never_panic(file in 0..FILES.len(), mutations in proptest::collection::vec(mutation(), 1..10)) {
        check(&apply(&seeds()[file], &mutations));
    }

    #[test]
    fn arbitrary_text_never_panics(src in "\\PC{0,200}") {
        check(&src);
    }

    /// Text made of the format's own vocabulary, so more of it gets past the first line.
    #[test]
    fn scene_like_text_never_panics(
        src in "(((SCENE_SETTINGS|CAMERAS [0-3]|LIGHTS [0-3]|SPHERES [0-3]|PLANES 1|MESHES 1|FORMAT raytracer 1|\
name [a-z]{0,3}|location|gaze|up|resolution|visible|points [0-5]|vertices [0-3]|faces [0-3]|normals [0-3]|uvs [0-3]|\
matrix|matrix_t0|motion_blur|light_type|obj|[-+]?[0-9]{1,3}(\\.[0-9]{1,3})?(e[-+]?[0-9]{1,3})?|nan|POINT|SPOT|x)[ \t]{0,2}){0,6}\n){0,40}"
    ) {
        check(&src);
    }
}

#[test]
fn edge_cases() {
    let cases = [
        "",
        "\n\n\n",
        "# only a comment",
        "SCENE_SETTINGS",
        "CAMERAS 1",
        "CAMERAS 0",
        "FORMAT raytracer 1",
        "FORMAT",
        "FORMAT raytracer 99999999999999999999",
        "MESHES 1\nname M\nvertices 4294967295\n",
        "MESHES 1\nname M\nfaces 1\n0 0 0\nvertices 0\n",
        "PLANES 1\nname P\npoints 4\n",
        "SPHERES 1\nname S\nmatrix\n",
        "\u{feff}",
        "\r\n\r\n",
        "SPHERES 1\r\nname S\r\nlocation 1 2 3\r\n",
    ];
    for c in cases {
        check(c);
    }
    assert!(parse_str("", Path::new("e.txt")).is_ok());
    assert!(parse_str("SCENE_SETTINGS", Path::new("e.txt")).is_ok());
}

#[test]
fn every_prefix_of_every_seed_file() {
    for src in seeds() {
        let lines: Vec<&str> = src.lines().collect();
        for n in 0..lines.len() {
            check(&lines[..n].join("\n"));
        }
    }
}

#[test]
fn huge_and_tiny_numbers_in_every_numeric_token() {
    // def_scene with each number in turn replaced by one out of range or at its edge.
    let src = &seeds()[0];
    let lines: Vec<&str> = src.lines().collect();
    for (i, line) in lines.iter().enumerate() {
        // Keys never parse as numbers, so only values are replaced.
        for (t, _) in line.split(' ').enumerate().filter(|(_, s)| s.parse::<f64>().is_ok()) {
            for weird in ["1e39", "-1e400", "1e-45", "3.4028235e38"] {
                let mut copy = lines.clone();
                let replaced: Vec<&str> = line
                    .split(' ')
                    .enumerate()
                    .map(|(k, s)| if k == t { weird } else { s })
                    .collect();
                let new_line = replaced.join(" ");
                copy[i] = &new_line;
                check(&copy.join("\n"));
            }
        }
    }
}

//! A parsed `config.ocio`: its colour spaces, view transforms, displays and looks, and the
//! compilation of a display/view/look into ops.

use super::grading;
use super::lut::{self, LutFile};
use super::ops::{self, Op, Pending};
use super::yaml::{self, Node, Value};
use super::{OcioError, Processor};
use glam::{DMat3, DVec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// A transform as the config writes it, with its direction and line.
#[derive(Debug, Clone)]
struct Transform {
    kind: Kind,
    inverse: bool,
    line: usize,
}

#[derive(Debug, Clone)]
enum Kind {
    Group(Vec<Transform>),
    ColorSpace {
        src: String,
        dst: String,
    },
    File {
        src: String,
        interpolation: String,
    },
    Lg2 {
        min: f64,
        max: f64,
        offset: f64,
    },
    Uniform {
        min: f64,
        max: f64,
    },
    Matrix {
        m: DMat3,
        offset: DVec3,
    },
    Exponent(DVec3),
    ExponentWithLinear {
        gamma: DVec3,
        offset: DVec3,
    },
    Cdl {
        slope: DVec3,
        offset: DVec3,
        power: DVec3,
        saturation: f64,
    },
    GradingPrimary(grading::PrimaryLog),
    GradingTone(grading::Tone),
    /// A transform this module does not implement (its tag).
    Unsupported(String),
}

#[derive(Debug, Clone)]
struct ColorSpace {
    names: Vec<String>,
    display: bool,
    data: bool,
    to_ref: Option<Transform>,
    from_ref: Option<Transform>,
}

#[derive(Debug, Clone)]
struct ViewTransformDef {
    name: String,
    from_scene: Option<Transform>,
    to_scene: Option<Transform>,
}

#[derive(Debug, Clone)]
struct View {
    name: String,
    view_transform: Option<String>,
    display_colorspace: Option<String>,
    colorspace: Option<String>,
}

#[derive(Debug, Clone)]
struct Look {
    name: String,
    process_space: String,
    transform: Option<Transform>,
    inverse_transform: Option<Transform>,
}

/// A loaded OCIO config.
#[derive(Debug)]
pub struct Config {
    path: PathBuf,
    search: Vec<PathBuf>,
    roles: Vec<(String, String)>,
    colorspaces: Vec<ColorSpace>,
    view_transforms: Vec<ViewTransformDef>,
    default_view_transform: Option<String>,
    displays: Vec<(String, Vec<View>)>,
    looks: Vec<Look>,
    files: Mutex<HashMap<PathBuf, Arc<LutFile>>>,
}

fn text_of(n: Option<&Node>) -> Option<String> {
    n.and_then(Node::as_str).map(str::to_string)
}

fn numbers(n: &Node) -> Vec<f64> {
    match &n.value {
        Value::Scalar(s) => s.parse().ok().into_iter().collect(),
        Value::Seq(items) => items.iter().filter_map(|i| i.as_str()?.parse().ok()).collect(),
        Value::Map(_) => Vec::new(),
    }
}

impl Config {
    /// Reads and parses `path` (LUT files are read when a processor first needs them).
    pub fn load(path: &Path) -> Result<Config, OcioError> {
        let err = |line: usize, message: String| OcioError {
            path: path.to_path_buf(),
            line,
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(0, format!("cannot read the OCIO config: {e}")))?;
        let root = yaml::parse(&text).map_err(|(l, m)| err(l, m))?;
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let mut search = Vec::new();
        match root.get("search_path") {
            Some(n) if !n.as_seq().is_empty() => {
                search.extend(n.as_seq().iter().filter_map(|p| p.as_str()).map(|p| dir.join(p)))
            }
            Some(n) => search.extend(n.as_str().unwrap_or("").split(':').map(|p| dir.join(p))),
            None => {}
        }
        search.push(dir.clone());
        let roles = match root.get("roles").map(|r| &r.value) {
            Some(Value::Map(entries)) => entries
                .iter()
                .filter_map(|(k, v)| Some((k.clone(), v.as_str()?.to_string())))
                .collect(),
            _ => Vec::new(),
        };
        let mut colorspaces = Vec::new();
        for (section, display) in [("colorspaces", false), ("display_colorspaces", true)] {
            for cs in root.get(section).map(Node::as_seq).unwrap_or(&[]) {
                colorspaces.push(parse_colorspace(cs, display).map_err(|(l, m)| err(l, m))?);
            }
        }
        let mut view_transforms = Vec::new();
        for vt in root.get("view_transforms").map(Node::as_seq).unwrap_or(&[]) {
            view_transforms.push(ViewTransformDef {
                name: text_of(vt.get("name")).unwrap_or_default(),
                from_scene: opt_transform(vt.get("from_scene_reference")).map_err(|(l, m)| err(l, m))?,
                to_scene: opt_transform(vt.get("to_scene_reference")).map_err(|(l, m)| err(l, m))?,
            });
        }
        let mut displays = Vec::new();
        if let Some(Value::Map(entries)) = root.get("displays").map(|d| &d.value) {
            for (name, views) in entries {
                let views = views
                    .as_seq()
                    .iter()
                    .map(|v| View {
                        name: text_of(v.get("name")).unwrap_or_default(),
                        view_transform: text_of(v.get("view_transform")),
                        display_colorspace: text_of(v.get("display_colorspace")),
                        colorspace: text_of(v.get("colorspace")),
                    })
                    .collect();
                displays.push((name.clone(), views));
            }
        }
        let mut looks = Vec::new();
        for l in root.get("looks").map(Node::as_seq).unwrap_or(&[]) {
            looks.push(Look {
                name: text_of(l.get("name")).unwrap_or_default(),
                process_space: text_of(l.get("process_space")).unwrap_or_default(),
                transform: opt_transform(l.get("transform")).map_err(|(l, m)| err(l, m))?,
                inverse_transform: opt_transform(l.get("inverse_transform")).map_err(|(l, m)| err(l, m))?,
            });
        }
        Ok(Config {
            path: path.to_path_buf(),
            search,
            roles,
            colorspaces,
            view_transforms,
            default_view_transform: text_of(root.get("default_view_transform")),
            displays,
            looks,
            files: Mutex::new(HashMap::new()),
        })
    }

    /// The config's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The names of the views of `display`.
    pub fn views(&self, display: &str) -> Vec<&str> {
        self.display(display)
            .map(|(_, v)| v.iter().map(|v| v.name.as_str()).collect())
            .unwrap_or_default()
    }

    /// The names of the looks.
    pub fn looks(&self) -> Vec<&str> {
        self.looks.iter().map(|l| l.name.as_str()).collect()
    }

    fn display(&self, name: &str) -> Option<&(String, Vec<View>)> {
        self.displays.iter().find(|(d, _)| d.eq_ignore_ascii_case(name))
    }

    fn error(&self, line: usize, message: String) -> OcioError {
        OcioError {
            path: self.path.clone(),
            line,
            message,
        }
    }

    /// Compiles scene-linear → `display`/`view` with `look` (`None` or `"None"`: no look).
    pub fn processor(&self, display: &str, view: &str, look: Option<&str>) -> Result<Processor, OcioError> {
        let (display_name, views) = self.display(display).ok_or_else(|| {
            let names: Vec<&str> = self.displays.iter().map(|(d, _)| d.as_str()).collect();
            self.error(
                0,
                format!("no display {display:?} (the config has {})", names.join(", ")),
            )
        })?;
        let v = views
            .iter()
            .find(|v| v.name.eq_ignore_ascii_case(view))
            .ok_or_else(|| {
                let names: Vec<&str> = views.iter().map(|v| v.name.as_str()).collect();
                self.error(
                    0,
                    format!(
                        "display {display_name} has no view {view:?} (it has {})",
                        names.join(", ")
                    ),
                )
            })?;
        let mut out = Vec::new();
        let scene_linear = self.role("scene_linear").unwrap_or("Linear Rec.709").to_string();
        let input = match look.filter(|l| !l.is_empty() && !l.eq_ignore_ascii_case("none")) {
            Some(looks) => self.emit_looks(&scene_linear, looks, &mut out)?,
            None => scene_linear,
        };
        match (&v.view_transform, &v.colorspace) {
            (Some(vt_name), _) => {
                let vt = self
                    .view_transforms
                    .iter()
                    .find(|t| t.name.eq_ignore_ascii_case(vt_name))
                    .ok_or_else(|| {
                        self.error(0, format!("view {view:?} names an unknown view transform {vt_name:?}"))
                    })?;
                let src = self.colorspace(&input)?;
                if !src.data {
                    self.reference_from(src, &mut out)?;
                    self.view_from_scene(vt, &mut out)?;
                    let dcs_name = match v.display_colorspace.as_deref() {
                        Some("<USE_DISPLAY_NAME>") | None => display_name.as_str(),
                        Some(n) => n,
                    };
                    let dcs = self.colorspace(dcs_name)?;
                    self.reference_to(dcs, &mut out)?;
                }
            }
            (None, Some(cs)) => self.convert(&input, cs, &mut out)?,
            (None, None) => {
                return Err(self.error(
                    0,
                    format!("view {view:?} has neither a view transform nor a colour space"),
                ))
            }
        }
        Ok(Processor {
            ops: ops::finish(out),
            name: format!("{display_name} / {} / {}", v.name, look.unwrap_or("None")),
        })
    }

    /// Blender's look step: from `input` to each look's process space and through the look
    /// (several looks: comma separated, `-` for an inverse). Returns the space it ends in.
    fn emit_looks(&self, input: &str, looks: &str, out: &mut Vec<Pending>) -> Result<String, OcioError> {
        let mut input = input.to_string();
        for name in looks.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            let (name, inverse) = match name.strip_prefix('-') {
                Some(n) => (n, true),
                None => (name.trim_start_matches('+'), false),
            };
            let l = self
                .looks
                .iter()
                .find(|l| l.name.eq_ignore_ascii_case(name))
                .ok_or_else(|| {
                    self.error(
                        0,
                        format!("no look {name:?} (the config has {})", self.looks().join(", ")),
                    )
                })?;
            self.convert(&input, &l.process_space, out)?;
            match (inverse, &l.transform, &l.inverse_transform) {
                (false, Some(t), _) => self.emit(t, false, out)?,
                (false, None, Some(t)) => self.emit(t, true, out)?,
                (true, _, Some(t)) => self.emit(t, false, out)?,
                (true, Some(t), None) => self.emit(t, true, out)?,
                (_, None, None) => {}
            }
            input = l.process_space.clone();
        }
        Ok(input)
    }

    fn role(&self, role: &str) -> Option<&str> {
        self.roles
            .iter()
            .find(|(r, _)| r.eq_ignore_ascii_case(role))
            .map(|(_, cs)| cs.as_str())
    }

    fn colorspace(&self, name: &str) -> Result<&ColorSpace, OcioError> {
        let find = |n: &str| {
            self.colorspaces
                .iter()
                .find(|cs| cs.names.iter().any(|x| x.eq_ignore_ascii_case(n)))
        };
        find(name)
            .or_else(|| self.role(name).and_then(find))
            .ok_or_else(|| self.error(0, format!("no colour space {name:?}")))
    }

    /// `forward`, else the inverse of `backward`, else nothing: how OCIO goes one way
    /// between a space and its reference when a config defines only the other way.
    fn either_way(
        &self,
        forward: &Option<Transform>,
        backward: &Option<Transform>,
        out: &mut Vec<Pending>,
    ) -> Result<(), OcioError> {
        match (forward, backward) {
            (Some(t), _) => self.emit(t, false, out),
            (None, Some(t)) => self.emit(t, true, out),
            (None, None) => Ok(()),
        }
    }

    fn reference_from(&self, cs: &ColorSpace, out: &mut Vec<Pending>) -> Result<(), OcioError> {
        self.either_way(&cs.to_ref, &cs.from_ref, out)
    }

    fn reference_to(&self, cs: &ColorSpace, out: &mut Vec<Pending>) -> Result<(), OcioError> {
        self.either_way(&cs.from_ref, &cs.to_ref, out)
    }

    fn view_from_scene(&self, vt: &ViewTransformDef, out: &mut Vec<Pending>) -> Result<(), OcioError> {
        self.either_way(&vt.from_scene, &vt.to_scene, out)
    }

    fn view_to_scene(&self, vt: &ViewTransformDef, out: &mut Vec<Pending>) -> Result<(), OcioError> {
        self.either_way(&vt.to_scene, &vt.from_scene, out)
    }

    /// `src` → `dst` through the reference spaces; between a scene-referred and a
    /// display-referred space the config's default view transform bridges the two
    /// references, as OCIO does.
    fn convert(&self, src: &str, dst: &str, out: &mut Vec<Pending>) -> Result<(), OcioError> {
        let (s, d) = (self.colorspace(src)?, self.colorspace(dst)?);
        if s.data || d.data || std::ptr::eq(s, d) {
            return Ok(());
        }
        self.reference_from(s, out)?;
        if s.display != d.display {
            let name = self.default_view_transform.as_deref().unwrap_or("");
            let vt = self
                .view_transforms
                .iter()
                .find(|t| t.name == name)
                .or(self.view_transforms.first())
                .ok_or_else(|| self.error(0, "no view transform to go between scene and display references".into()))?;
            if s.display {
                self.view_to_scene(vt, out)?;
            } else {
                self.view_from_scene(vt, out)?;
            }
        }
        self.reference_to(d, out)
    }

    fn file(&self, src: &str, line: usize) -> Result<Arc<LutFile>, OcioError> {
        let path = self
            .search
            .iter()
            .map(|dir| dir.join(src))
            .find(|p| p.is_file())
            .ok_or_else(|| {
                let dirs: Vec<String> = self.search.iter().map(|d| d.display().to_string()).collect();
                self.error(
                    line,
                    format!("LUT file {src:?} not found (looked in {})", dirs.join(", ")),
                )
            })?;
        let mut files = self.files.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(f) = files.get(&path) {
            return Ok(f.clone());
        }
        let f = Arc::new(lut::read(&path).map_err(|(l, message)| OcioError {
            path: path.clone(),
            line: l,
            message,
        })?);
        files.insert(path, f.clone());
        Ok(f)
    }

    fn emit(&self, t: &Transform, inverse: bool, out: &mut Vec<Pending>) -> Result<(), OcioError> {
        let inv = t.inverse != inverse;
        let op = |out: &mut Vec<Pending>, op: Op| ops::push(out, Pending::Op(op));
        match &t.kind {
            Kind::Group(children) => {
                if inv {
                    for c in children.iter().rev() {
                        self.emit(c, true, out)?;
                    }
                } else {
                    for c in children {
                        self.emit(c, false, out)?;
                    }
                }
            }
            Kind::ColorSpace { src, dst } => {
                if inv {
                    self.convert(dst, src, out)?
                } else {
                    self.convert(src, dst, out)?
                }
            }
            Kind::File { src, interpolation } => self.emit_file(t, src, interpolation, inv, out)?,
            &Kind::Lg2 { min, max, offset } => emit_lg2(out, min, max, offset, inv),
            &Kind::Uniform { min, max } => {
                let scale = 1.0 / (max - min);
                let m = DMat3::from_diagonal(DVec3::splat(scale));
                affine(out, m, DVec3::splat(-min * scale), inv);
            }
            &Kind::Matrix { m, offset } => affine(out, m, offset, inv),
            &Kind::Exponent(e) => {
                let e = if inv { DVec3::ONE / e } else { e };
                op(out, Op::Power(e.as_vec3()));
            }
            &Kind::ExponentWithLinear { gamma, offset } => op(
                out,
                Op::MonCurve {
                    gamma: gamma.as_vec3(),
                    offset: offset.as_vec3(),
                    to_linear: !inv,
                },
            ),
            &Kind::Cdl {
                slope,
                offset,
                power,
                saturation,
            } => {
                self.forward_only(t, inv, "CDLTransform")?;
                op(
                    out,
                    Op::Cdl {
                        slope: slope.as_vec3(),
                        offset: offset.as_vec3(),
                        power: power.as_vec3(),
                        saturation: saturation as f32,
                    },
                )
            }
            Kind::GradingPrimary(g) => {
                self.forward_only(t, inv, "GradingPrimaryTransform")?;
                op(out, Op::GradingLog(g.clone()))
            }
            Kind::GradingTone(g) => {
                self.forward_only(t, inv, "GradingToneTransform")?;
                op(out, Op::GradingTone(g.clone()))
            }
            Kind::Unsupported(tag) => {
                return Err(self.error(t.line, format!("{tag} is not supported by this renderer's OCIO reader")))
            }
        }
        Ok(())
    }

    /// A transform this reader applies in its forward direction only.
    fn forward_only(&self, t: &Transform, inv: bool, what: &str) -> Result<(), OcioError> {
        if inv {
            Err(self.error(t.line, format!("the inverse of a {what} is not supported")))
        } else {
            Ok(())
        }
    }

    /// A `FileTransform`: a matrix, a 1D LUT (either way) or a 3D LUT (forward).
    fn emit_file(
        &self,
        t: &Transform,
        src: &str,
        interpolation: &str,
        inv: bool,
        out: &mut Vec<Pending>,
    ) -> Result<(), OcioError> {
        match &*self.file(src, t.line)? {
            LutFile::Matrix { m, offset } => {
                let m = DMat3::from_cols_array_2d(m).transpose();
                affine(out, m, DVec3::from_array(*offset), inv);
            }
            LutFile::OneD(l) => ops::push(
                out,
                Pending::Op(Op::Lut1d {
                    lut: Arc::new(l.clone()),
                    inverse: inv,
                }),
            ),
            LutFile::ThreeD(l) => {
                self.forward_only(t, inv, "3D LUT")?;
                ops::push(
                    out,
                    Pending::Op(Op::Lut3d {
                        lut: Arc::new(l.clone()),
                        // OCIO: trilinear unless tetrahedral (or "best") is asked for.
                        tetrahedral: matches!(interpolation, "tetrahedral" | "best"),
                    }),
                )
            }
        }
        Ok(())
    }
}

/// `m·x + o`, or its inverse.
fn affine(out: &mut Vec<Pending>, m: DMat3, o: DVec3, inv: bool) {
    if inv {
        let mi = m.inverse();
        ops::push(out, Pending::Affine(mi, -(mi * o)));
    } else {
        ops::push(out, Pending::Affine(m, o));
    }
}

/// The lg2 `AllocationTransform`: `log2(x + offset)` fitted from `[min, max]` to `[0, 1]`,
/// or back.
fn emit_lg2(out: &mut Vec<Pending>, min: f64, max: f64, offset: f64, inv: bool) {
    let scale = 1.0 / (max - min);
    if inv {
        affine_plain(out, DVec3::splat(max - min), DVec3::splat(min));
        ops::push(out, Pending::Op(Op::Exp2));
        if offset != 0.0 {
            affine_plain(out, DVec3::ONE, DVec3::splat(-offset));
        }
    } else {
        if offset != 0.0 {
            affine_plain(out, DVec3::ONE, DVec3::splat(offset));
        }
        ops::push(out, Pending::Op(Op::Log2));
        affine_plain(out, DVec3::splat(scale), DVec3::splat(-min * scale));
    }
}

fn affine_plain(out: &mut Vec<Pending>, scale: DVec3, offset: DVec3) {
    ops::push(out, Pending::Affine(DMat3::from_diagonal(scale), offset));
}

type ParseError = (usize, String);

fn parse_colorspace(n: &Node, display: bool) -> Result<ColorSpace, ParseError> {
    let mut names: Vec<String> = text_of(n.get("name")).into_iter().collect();
    names.extend(
        n.get("aliases")
            .map(Node::as_seq)
            .unwrap_or(&[])
            .iter()
            .filter_map(|a| a.as_str().map(str::to_string)),
    );
    let (to, from) = if display {
        ("to_display_reference", "from_display_reference")
    } else {
        ("to_scene_reference", "from_scene_reference")
    };
    Ok(ColorSpace {
        names,
        display,
        data: n.get("isdata").and_then(Node::as_str) == Some("true"),
        to_ref: opt_transform(n.get(to).or_else(|| n.get("to_reference")))?,
        from_ref: opt_transform(n.get(from).or_else(|| n.get("from_reference")))?,
    })
}

fn opt_transform(n: Option<&Node>) -> Result<Option<Transform>, ParseError> {
    n.map(transform).transpose()
}

fn vec3_of(n: Option<&Node>, default: f64) -> DVec3 {
    match n.map(numbers).as_deref() {
        Some([v]) => DVec3::splat(*v),
        Some([r, g, b, ..]) => DVec3::new(*r, *g, *b),
        _ => DVec3::splat(default),
    }
}

/// An `AllocationTransform` (OCIO's defaults: lg2 over [−10, 6], uniform over [0, 1]).
fn allocation(n: &Node, kind: &str) -> Result<Kind, ParseError> {
    let vars = n.get("vars").map(numbers).unwrap_or_default();
    Ok(match (kind, vars.as_slice()) {
        ("lg2", &[min, max]) => Kind::Lg2 { min, max, offset: 0.0 },
        ("lg2", &[min, max, offset]) => Kind::Lg2 { min, max, offset },
        ("lg2", []) => Kind::Lg2 {
            min: -10.0,
            max: 6.0,
            offset: 0.0,
        },
        ("uniform", &[min, max, ..]) => Kind::Uniform { min, max },
        ("uniform", []) => Kind::Uniform { min: 0.0, max: 1.0 },
        (a, v) => {
            return Err((
                n.line,
                format!("AllocationTransform {a:?} with {} vars is not supported", v.len()),
            ))
        }
    })
}

/// A `MatrixTransform`: 16 numbers row by row (the 4th row and column are the affine part
/// and alpha), and an offset of 4.
fn matrix_transform(n: &Node) -> Result<Kind, ParseError> {
    let m = n.get("matrix").map(numbers).unwrap_or_default();
    let o = n.get("offset").map(numbers).unwrap_or_default();
    let m = match m.len() {
        16 => DMat3::from_cols_array(&[m[0], m[4], m[8], m[1], m[5], m[9], m[2], m[6], m[10]]),
        0 => DMat3::IDENTITY,
        k => return Err((n.line, format!("a MatrixTransform matrix has 16 numbers, this one {k}"))),
    };
    let offset = match o.len() {
        0 => DVec3::ZERO,
        k if k >= 3 => DVec3::new(o[0], o[1], o[2]),
        k => return Err((n.line, format!("a MatrixTransform offset has 4 numbers, this one {k}"))),
    };
    Ok(Kind::Matrix { m, offset })
}

fn transform(n: &Node) -> Result<Transform, ParseError> {
    let tag = n.tag.clone().unwrap_or_default();
    let inverse = n.get("direction").and_then(Node::as_str) == Some("inverse");
    let s = |key: &str| text_of(n.get(key)).unwrap_or_default();
    let kind = match tag.as_str() {
        "GroupTransform" => Kind::Group(
            n.get("children")
                .map(Node::as_seq)
                .unwrap_or(&[])
                .iter()
                .map(transform)
                .collect::<Result<_, _>>()?,
        ),
        "ColorSpaceTransform" => Kind::ColorSpace {
            src: s("src"),
            dst: s("dst"),
        },
        "FileTransform" => Kind::File {
            src: s("src"),
            interpolation: s("interpolation"),
        },
        "AllocationTransform" => allocation(n, &s("allocation"))?,
        "MatrixTransform" => matrix_transform(n)?,
        "ExponentTransform" => Kind::Exponent(vec3_of(n.get("value"), 1.0)),
        "ExponentWithLinearTransform" => Kind::ExponentWithLinear {
            gamma: vec3_of(n.get("gamma"), 1.0),
            offset: vec3_of(n.get("offset"), 0.0),
        },
        "CDLTransform" => Kind::Cdl {
            slope: vec3_of(n.get("slope"), 1.0),
            offset: vec3_of(n.get("offset"), 0.0),
            power: vec3_of(n.get("power"), 1.0),
            saturation: n
                .get("sat")
                .map(numbers)
                .and_then(|v| v.first().copied())
                .unwrap_or(1.0),
        },
        "GradingPrimaryTransform" => Kind::GradingPrimary(grading::PrimaryLog::parse(n)?),
        "GradingToneTransform" => Kind::GradingTone(grading::Tone::parse(n)?),
        other => Kind::Unsupported(if other.is_empty() {
            "an untagged transform".into()
        } else {
            other.into()
        }),
    };
    Ok(Transform {
        kind,
        inverse,
        line: n.line,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn vec(x: Vec3) -> [f32; 3] {
        x.to_array()
    }

    #[test]
    fn a_small_config_compiles_and_runs() {
        let dir = std::env::temp_dir().join(format!("ocio-test-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("luts")).unwrap();
        std::fs::write(
            dir.join("luts/half.spi1d"),
            "Version 1\nFrom 0.0 1.0\nLength 2\nComponents 1\n{\n 0\n 0.5\n}\n",
        )
        .unwrap();
        let config = "ocio_profile_version: 2\nsearch_path: luts\nroles:\n  scene_linear: lin\n\
            displays:\n  sRGB:\n    - !<View> {name: Half, view_transform: halve, display_colorspace: out}\n    - !<View> {name: Raw, colorspace: data}\n\
            view_transforms:\n  - !<ViewTransform>\n    name: halve\n    from_scene_reference: !<GroupTransform>\n      children:\n        - !<MatrixTransform> {matrix: [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1]}\n        - !<FileTransform> {src: half.spi1d, interpolation: linear}\n\
            looks:\n  - !<Look>\n    name: Brighter\n    process_space: lin\n    transform: !<ExponentTransform> {value: 0.5}\n\
            colorspaces:\n  - !<ColorSpace>\n    name: lin\n  - !<ColorSpace>\n    name: data\n    isdata: true\n\
            display_colorspaces:\n  - !<ColorSpace>\n    name: out\n";
        let path = dir.join("config.ocio");
        std::fs::write(&path, config).unwrap();
        let c = Config::load(&path).unwrap();
        assert_eq!(c.views("srgb"), vec!["Half", "Raw"]);
        // 0.2 → ×2 → 0.4 → half-scale table → 0.2 (the scene/display bridge is the first view transform).
        let p = c.processor("sRGB", "Half", None).unwrap();
        assert!((p.apply(Vec3::splat(0.2)) - Vec3::splat(0.2)).abs().max_element() < 1e-6);
        let p = c.processor("sRGB", "Half", Some("Brighter")).unwrap();
        let got = vec(p.apply(Vec3::splat(0.16)));
        assert!((got[0] - 0.4).abs() < 1e-6, "{got:?}"); // 0.16^0.5 = 0.4, ×2 → 0.8, → 0.4
        let raw = c.processor("sRGB", "Raw", None).unwrap();
        assert!(raw.is_empty());
        let e = c.processor("sRGB", "Nope", None).unwrap_err();
        assert!(e.to_string().contains("has no view \"Nope\""), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}

//! Materials: what a surface is made of, as the scene file describes it, with textures
//! resolved. One material type serves every integrator.
//!
//! * [`texture`]: images and Blender's Checker, evaluated at a surface point;
//! * [`closures`]: from a material at a hit to the weighted BSDF closures the path tracer
//!   samples (Blender's shader leaves with their Mix/Add weights);
//! * [`bsdf`]: the closures themselves, with sample, eval and pdf, and Fresnel;
//! * [`microfacet`]: GGX as Cycles uses it, and its albedo tables.
//!
//! * [`nodes`]: Blender's shader nodes, compiled once per material and evaluated at each
//!   shading point.

pub mod anisotropic;
pub mod bsdf;
pub mod closures;
pub mod microfacet;
pub mod nodes;
pub mod oren_nayar;
pub mod sheen;
pub mod texture;
pub mod thin_film;

use crate::material::nodes::{
    BumpPoint, CameraSpace, GraphLobes, NodeProgram, ObjectInfo, PathInfo, PointNeeds, ShadingPoint, MAX_ATTRIBUTES,
};
use crate::material::texture::{Checker, ColorSpace, Extension, ImageParams, ImageTexture, TextureCache};
use crate::math::{EulerRotation, Mat3, Transform, Vec2, Vec3};
use crate::scene::desc::{LobeDesc, MaterialDesc};
use crate::shape::{SurfaceInteraction, SurfaceNeeds};
use std::path::Path;
use std::sync::Arc;

/// Where a texture is looked up (Blender's Texture Coordinate outputs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Coordinates {
    #[default]
    Uv,
    /// Object-space position normalised to the object's bounding box.
    Generated,
    /// Object-space position.
    Object,
}

/// What colours the surface: an image or a checker, looked up through a coordinate source
/// and Blender's Mapping node (POINT: `R·(S ⊙ v) + T`), times a constant tint.
#[derive(Clone, Debug, PartialEq)]
pub struct ColorTexture {
    pub source: TextureSource,
    pub coordinates: Coordinates,
    pub mapping: Option<(Mat3, Vec3, Vec3)>,
    pub tint: Vec3,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TextureSource {
    Image {
        image: u32,
        extension: Extension,
    },
    Checker(Checker),
    /// A shader-node graph, which reads its own coordinates.
    Nodes(Arc<NodeProgram>),
}

/// A height map and how strongly it bends the shading normal (Blender's Bump node).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bump {
    pub image: u32,
    pub strength: f32,
    pub distance: f32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Diffuse albedo; multiplied by the colour texture when there is one.
    pub diffuse: Vec3,
    /// Weights of the diffuse and specular terms of the local BRDF: the Mix shader factor
    /// between Blender's Diffuse and Glossy (from the lobes, or recovered from the seed's
    /// `reflectivity = 0.15 × factor`).
    pub diffuse_weight: f32,
    pub specular_weight: f32,
    pub specular: Vec3,
    /// Blinn-Phong exponent.
    pub shininess: f32,
    /// Mirror weight k_r.
    pub reflectivity: f32,
    /// Transmission weight k_t.
    pub transparency: f32,
    pub ior: f32,
    /// The file's ambient colour (used only when the world is black).
    pub ambient: Vec3,
    /// Emitted radiance (colour × strength), two-sided.
    pub emission: Vec3,
    pub texture: Option<ColorTexture>,
    pub bump: Option<Bump>,
    /// The exact BSDFs when the file gives them (our exporter); the path tracer uses them.
    pub lobes: Vec<LobeDesc>,
    /// A node graph that gives the lobes at each shading point, in place of `lobes` (a
    /// graph whose values are the same everywhere is evaluated once into `lobes` instead).
    pub graph: Option<Arc<NodeProgram>>,
    /// Some point of the surface is a Holdout: the holdout lobes' weight (a graph's at a
    /// default point), which the Whitted integrator reads everywhere.
    pub shader_holdout: Option<f32>,
    /// The object is a holdout (Object > Visibility > Holdout, or a collection set to
    /// Holdout): every object has a material of its own, which carries it.
    pub object_holdout: bool,
}

impl Material {
    /// Resolves a description; `load` finds and loads an image named in the file.
    pub fn from_desc(
        d: &MaterialDesc,
        mut load: impl FnMut(&str, ImageParams) -> Result<u32, String>,
    ) -> Result<Self, String> {
        let program = match d.nodes.is_empty() {
            true => None,
            false => Some(NodeProgram::compile_with(&d.nodes, &mut load)?),
        };
        if let Some(program) = program.filter(NodeProgram::has_surface) {
            return Ok(Material::from_graph(d, program));
        }
        let texture = color_texture(d, &mut load)?;
        // Blender reads 8-bit images as sRGB unless told otherwise, and the Bump node's
        // height is the decoded colour's luminance.
        let bump_params = ImageParams {
            colorspace: d
                .extra
                .iter()
                .find(|(k, _)| k == "material_bump_colorspace")
                .map_or(ColorSpace::Srgb, |(_, v)| ColorSpace::from_blender(&v.join(" "))),
            ..ImageParams::default()
        };
        let bump = match d.bump_map.as_deref() {
            Some(b) => Some(Bump {
                image: load(b, bump_params)?,
                strength: d.bump_strength,
                distance: if d.bump_invert {
                    -d.bump_distance
                } else {
                    d.bump_distance
                },
            }),
            None => None,
        };
        let (diffuse_weight, specular_weight) = lobe_weights(d);
        Ok(Material {
            diffuse: d.diffuse,
            diffuse_weight,
            specular_weight,
            specular: d.specular,
            shininess: blinn_phong_exponent(d),
            reflectivity: d.reflectivity.clamp(0.0, 1.0),
            transparency: d.transparency.clamp(0.0, 1.0),
            ior: if d.refractive_index > 0.0 {
                d.refractive_index
            } else {
                1.0
            },
            ambient: d.ambient,
            emission: d.emission * d.emission_strength,
            texture,
            bump,
            lobes: d.lobes.clone(),
            graph: None,
            shader_holdout: holdout_weight(&d.lobes),
            object_holdout: false,
        })
    }

    /// A material whose graph gives its surface. A graph that reads nothing of the shading
    /// point is evaluated once into constant lobes, which render as the exporter's rows do
    /// (on the fast routes); the Whitted summary comes from the lobes at a default point.
    fn from_graph(d: &MaterialDesc, program: NodeProgram) -> Material {
        let mut at_rest = GraphLobes::default();
        program.shade(&ShadingPoint::default(), &[], &mut at_rest);
        let constant = program.is_constant() && !program.reads_images() && at_rest.normal.is_none();
        let summary = MaterialDesc {
            lobes: at_rest.lobes().to_vec(),
            nodes: Vec::new(),
            ..d.clone()
        };
        let mut m = Material::from_desc(&summary, |_, _| Err(String::new()))
            .expect("a description without images or nodes always resolves");
        if program.may_hold_out() {
            m.shader_holdout.get_or_insert(0.0);
        }
        if !constant {
            m.lobes.clear();
            m.graph = Some(Arc::new(program));
        }
        m
    }

    /// Whether a camera ray may find a holdout on it.
    #[inline]
    pub fn may_hold_out(&self) -> bool {
        self.object_holdout || self.shader_holdout.is_some()
    }

    /// The holdout weight the Whitted integrator gives the whole surface: all of it for a
    /// holdout object, else its holdout lobes' (0 without).
    pub fn holdout_at_rest(&self) -> f32 {
        if self.object_holdout {
            1.0
        } else {
            self.shader_holdout.unwrap_or(0.0)
        }
    }

    /// The graph's lobes at a shading point, into `out`; false for a material without a
    /// graph (its lobes are [`Material::lobes`]).
    #[inline]
    pub fn graph_lobes(
        &self,
        at: impl FnOnce() -> ShadingPoint,
        images: &[ImageTexture],
        out: &mut GraphLobes,
    ) -> bool {
        match &self.graph {
            None => false,
            Some(g) => {
                g.shade(&at(), images, out);
                true
            }
        }
    }

    /// What [`shading_point`] must compute for this material's graphs.
    pub fn point_needs(&self) -> PointNeeds {
        let colour = match &self.texture {
            Some(ColorTexture {
                source: TextureSource::Nodes(p),
                ..
            }) => p.point_needs(),
            _ => PointNeeds::default(),
        };
        let surface = self.graph.as_ref().map(|g| g.point_needs()).unwrap_or_default();
        PointNeeds {
            object_space: colour.object_space || surface.object_space,
            offsets: colour.offsets || surface.offsets,
            tangents: colour.tangents || surface.tangents,
            attributes: colour.attributes || surface.attributes,
            object_info: colour.object_info || surface.object_info,
            transform: colour.transform || surface.transform,
            camera: colour.camera || surface.camera,
            parametric: colour.parametric || surface.parametric,
            object_normal: colour.object_normal || surface.object_normal,
        }
    }

    /// The mesh attributes its graph reads, in the order of [`ShadingPoint::attributes`]:
    /// the surface graph's, or else the colour graph's (a material with both reads the
    /// surface graph's names in both).
    pub fn attribute_names(&self) -> &[String] {
        if let Some(g) = &self.graph {
            return g.attribute_names();
        }
        match &self.texture {
            Some(ColorTexture {
                source: TextureSource::Nodes(p),
                ..
            }) => p.attribute_names(),
            _ => &[],
        }
    }

    /// The colour texture's value at the hit (tint included), if there is one.
    /// `object_point` maps the hit to object space and gives the object's bounds, for
    /// Object and Generated coordinates; `(wo, path)`, the direction back along the ray
    /// and its kind, are what a colour graph's Incoming, Fresnel, Layer Weight and Light
    /// Path read.
    pub fn texture_color(
        &self,
        si: &SurfaceInteraction,
        images: &[ImageTexture],
        space: impl HitSpace,
        (wo, path): (Vec3, PathInfo),
    ) -> Option<Vec3> {
        let t = self.texture.as_ref()?;
        if let TextureSource::Nodes(program) = &t.source {
            let at = shading_point(si, wo, path, program.point_needs(), space);
            return Some(program.eval(&at, images) * t.tint);
        }
        let mut v = match t.coordinates {
            Coordinates::Uv => si.uv.extend(0.0),
            Coordinates::Object => space.object_point(si.p).0,
            Coordinates::Generated => {
                let (p, lo, hi) = space.object_point(si.p);
                generated(p, lo, hi)
            }
        };
        if let Some((r, s, l)) = t.mapping {
            v = r * (v * s) + l;
        }
        let c = match &t.source {
            TextureSource::Image { image, extension } => {
                images[*image as usize].sample(Vec2::new(v.x, v.y), *extension)
            }
            TextureSource::Checker(c) => c.eval(v),
            TextureSource::Nodes(_) => unreachable!("evaluated above"),
        };
        Some(c * t.tint)
    }

    /// What shading of this material reads of a surface record beyond its point and
    /// normals: the UV for a texture, and the tangents too for a bump map.
    pub fn surface_needs(&self) -> SurfaceNeeds {
        match (&self.texture, &self.bump) {
            (_, Some(_)) => SurfaceNeeds::Tangents,
            // A Normal Map on an analytic object reads ∂p/∂u.
            (_, None) if self.point_needs().tangents => SurfaceNeeds::Tangents,
            (Some(_), None) => SurfaceNeeds::Uv,
            // A Bump node's offsets follow the surface's tangents.
            (None, None) if self.point_needs().offsets => SurfaceNeeds::Tangents,
            (None, None) if self.graph.is_some() => SurfaceNeeds::Uv,
            (None, None) => SurfaceNeeds::Plain,
        }
    }

    /// Diffuse albedo at the hit: the texture (times its tint) times the diffuse colour.
    pub fn base_color(&self, si: &SurfaceInteraction, images: &[ImageTexture], space: impl HitSpace) -> Vec3 {
        if let Some(g) = &self.graph {
            // Whitted reads the graph as seen along the normal.
            let wo = if si.front_face { si.ns } else { -si.ns };
            let at = shading_point(si, wo, PathInfo::camera(si.t), g.point_needs(), space);
            let mut lobes = GraphLobes::default();
            g.shade(&at, images, &mut lobes);
            return diffuse_albedo(lobes.lobes());
        }
        let wo = if si.front_face { si.ns } else { -si.ns };
        match self.texture_color(si, images, space, (wo, PathInfo::camera(si.t))) {
            Some(c) => c * self.diffuse,
            None => self.diffuse,
        }
    }

    /// The shading normal after bump mapping, on the same side as `si.ns`.
    ///
    /// Like Blender's Bump node: the height's surface gradient (from central differences one
    /// texel apart, converted to world space through ∂p/∂u and ∂p/∂v) tilts the normal,
    /// `N' = normalize(N − distance·∇h)`, and `strength` blends between `N` and `N'`.
    #[inline]
    pub fn shading_normal(&self, si: &SurfaceInteraction, images: &[ImageTexture]) -> Vec3 {
        match &self.bump {
            None => si.ns,
            Some(b) => bumped_normal(si, images, b),
        }
    }
}

/// [`Material::shading_normal`] with a bump map (out of line: the inlined check is all
/// that materials without one pay).
#[inline(never)]
fn bumped_normal(si: &SurfaceInteraction, images: &[ImageTexture], b: &Bump) -> Vec3 {
    let img = &images[b.image as usize];
    let h = |uv: Vec2| luminance(img.sample(uv, Extension::Repeat));
    let (du, dv) = (1.0 / img.width as f32, 1.0 / img.height as f32);
    let dh_du = (h(si.uv + Vec2::new(du, 0.0)) - h(si.uv - Vec2::new(du, 0.0))) / (2.0 * du);
    let dh_dv = (h(si.uv + Vec2::new(0.0, dv)) - h(si.uv - Vec2::new(0.0, dv))) / (2.0 * dv);
    let n = si.ns;
    // Surface gradient of h: solve for ∇h in the tangent plane from the chain rule
    // dh/du = ∇h·∂p/∂u, dh/dv = ∇h·∂p/∂v.
    let (pu, pv) = (si.dpdu - n * n.dot(si.dpdu), si.dpdv - n * n.dot(si.dpdv));
    let (a, bb, c) = (pu.dot(pu), pu.dot(pv), pv.dot(pv));
    let det = a * c - bb * bb;
    if det.abs() < 1e-20 {
        return n;
    }
    let (gu, gv) = ((dh_du * c - dh_dv * bb) / det, (dh_dv * a - dh_du * bb) / det);
    let grad = pu * gu + pv * gv;
    let bumped = (n - b.distance * grad).normalize_or(n);
    n.lerp(bumped, b.strength.clamp(0.0, 1.0)).normalize_or(n)
}

/// The summed weight of the Holdout lobes (their colour's average: Cycles averages the
/// holdout's transparency), `None` without any.
fn holdout_weight(lobes: &[LobeDesc]) -> Option<f32> {
    use crate::scene::desc::LobeKind;
    let mut holdouts = lobes.iter().filter(|l| l.kind == LobeKind::Holdout).peekable();
    holdouts.peek()?;
    Some(holdouts.map(|l| l.weight * l.color.element_sum() / 3.0).sum())
}

/// Diffuse and specular weights of the Whitted BRDF. With lobes: the summed weights of
/// the diffuse-like and glossy-like lobes. Without (the seed's files): the seed exporter
/// wrote `reflectivity = 0.15 × mix factor` for its Diffuse/Glossy mix, so the factor is
/// recovered from it; a file with no reflectivity keeps the report's full-weight BRDF.
fn lobe_weights(d: &MaterialDesc) -> (f32, f32) {
    use crate::scene::desc::LobeKind;
    if d.lobes.is_empty() {
        if d.reflectivity <= 0.0 {
            return (1.0, 1.0);
        }
        let f = (d.reflectivity / 0.15).min(1.0);
        return (1.0 - f, f);
    }
    let (mut wd, mut ws) = (0.0, 0.0);
    for l in &d.lobes {
        match &l.kind {
            LobeKind::Diffuse { .. } => wd += l.weight,
            LobeKind::Glossy { .. } => ws += l.weight,
            LobeKind::Principled(p) => {
                wd += l.weight * (1.0 - p.metallic) * (1.0 - p.transmission);
                ws += l.weight;
            }
            _ => {}
        }
    }
    (wd, ws)
}

/// The Blinn-Phong exponent. Blender's glossy lobe is GGX with α = roughness², and a
/// normalised Blinn-Phong lobe has the same peak and width as a microfacet lobe of that α
/// for `n = 2/α² − 2` (Walter et al. 2007). The roughness is the glossy lobes' (exporter) or
/// `1 − material_glossiness` (the seed's exporter wrote glossiness = 1 − roughness); the
/// file's `material_shininess` is used when neither says anything.
fn blinn_phong_exponent(d: &MaterialDesc) -> f32 {
    use crate::scene::desc::LobeKind;
    let (mut sum, mut weight) = (0.0, 0.0);
    for l in &d.lobes {
        if let LobeKind::Glossy { roughness, .. }
        | LobeKind::Principled(crate::scene::desc::PrincipledDesc { roughness, .. }) = l.kind
        {
            sum += l.weight * roughness;
            weight += l.weight;
        }
    }
    let roughness = if weight > 0.0 {
        sum / weight
    } else if d.glossiness > 0.0 {
        1.0 - d.glossiness.min(1.0)
    } else {
        return d.shininess.max(0.0);
    };
    let alpha = (roughness * roughness).max(1e-3);
    (2.0 / (alpha * alpha) - 2.0).clamp(1.0, 1e6)
}

/// What shading reads of a hit's object beyond its surface record: a world point of the
/// surface in object space with the object's bounds (Object and Generated coordinates),
/// and what a Normal Map reads (its tangent frame and normal-to-world matrix; a bare
/// closure has none, and tangent-space maps then keep the unperturbed normal).
pub trait HitSpace {
    fn object_point(&self, p: Vec3) -> (Vec3, Vec3, Vec3);
    fn tangents(&self) -> (Option<crate::shape::TangentFrame>, Mat3) {
        (None, Mat3::IDENTITY)
    }
    /// The material's attributes at the hit (left at zero where the surface has none).
    fn attributes(&self, _out: &mut [[f32; 4]; MAX_ATTRIBUTES]) {}
    /// The hit object's Object Info values, its object-to-world transform at the hit's
    /// time, the render camera, and Cycles' barycentrics of the hit (Geometry's Parametric).
    fn object_info(&self) -> ObjectInfo {
        ObjectInfo::default()
    }
    fn object_transform(&self) -> Transform {
        Transform::IDENTITY
    }
    fn camera(&self) -> CameraSpace {
        CameraSpace::default()
    }
    fn parametric(&self) -> Vec3 {
        Vec3::ZERO
    }
    /// A world-space normal at the hit in the object's space (the space of
    /// [`HitSpace::object_point`]), unit.
    fn object_normal(&self, n: Vec3) -> Vec3 {
        n
    }
}

impl<F: Fn(Vec3) -> (Vec3, Vec3, Vec3)> HitSpace for F {
    fn object_point(&self, p: Vec3) -> (Vec3, Vec3, Vec3) {
        self(p)
    }
}

/// What a graph reads of the hit `si` seen from direction `wo` (unit, towards the viewer)
/// by a ray of kind `path`; `object_point` maps a world point of the surface to object
/// space (with the object's bounds). The object-space point costs a transform, and the
/// Bump node's two points beside the hit two more: only graphs that read them get them.
pub fn shading_point(
    si: &SurfaceInteraction,
    wo: Vec3,
    path: PathInfo,
    needs: PointNeeds,
    space: impl HitSpace,
) -> ShadingPoint {
    let coordinates = |p: Vec3, uv: Vec2| {
        let (generated, object) = if needs.object_space {
            let (object, lo, hi) = space.object_point(p);
            (generated(object, lo, hi), object)
        } else {
            (Vec3::ZERO, Vec3::ZERO)
        };
        BumpPoint {
            p,
            uv: uv.extend(0.0),
            generated,
            object,
        }
    };
    // Cycles turns both normals to the side the ray came from.
    let side = if si.front_face { 1.0 } else { -1.0 };
    let n = si.ns * side;
    let here = coordinates(si.p, si.uv);
    let (tangent, object_to_world_normal) = if needs.tangents {
        space.tangents()
    } else {
        (None, Mat3::IDENTITY)
    };
    let mut attributes = [[0.0; 4]; MAX_ATTRIBUTES];
    if needs.attributes {
        space.attributes(&mut attributes);
    }
    let object_normal = if needs.object_normal { space.object_normal(n) } else { n };
    let offsets = if needs.offsets {
        bump_offsets(si, n).map(|(dp, duv)| coordinates(si.p + dp, si.uv + duv))
    } else {
        [here; 2]
    };
    let (info, transform, camera, parametric) = object_reads(needs, &space);
    ShadingPoint {
        uv: here.uv,
        generated: here.generated,
        object: here.object,
        p: si.p,
        n,
        ng: si.ng * side,
        incoming: wo,
        backfacing: !si.front_face,
        path,
        offsets,
        tangent,
        object_to_world_normal,
        attributes,
        info,
        transform,
        camera,
        parametric,
        object_normal,
        background: false,
    }
}

/// What [`shading_point`] reads of the hit's object and the camera, each only when the
/// graph needs it (the defaults are what a graph that does not read them never sees).
fn object_reads(needs: PointNeeds, space: &impl HitSpace) -> (ObjectInfo, Transform, CameraSpace, Vec3) {
    let info = if needs.object_info {
        space.object_info()
    } else {
        ObjectInfo::default()
    };
    let transform = if needs.transform {
        space.object_transform()
    } else {
        Transform::IDENTITY
    };
    let camera = if needs.camera {
        space.camera()
    } else {
        CameraSpace::default()
    };
    let parametric = if needs.parametric {
        space.parametric()
    } else {
        Vec3::ZERO
    };
    (info, transform, camera, parametric)
}

/// The two steps beside the hit at which a Bump node evaluates its height, along the
/// surface's tangents (orthogonal, in the tangent plane of `n`), and the UV change of each.
///
/// Cycles steps a tenth of the ray's footprint; without ray differentials, a step of
/// 1/1000 of the ray's length (at least 2·10⁻⁴ of the point's scale, for float precision)
/// gives the same derivative wherever the height is smooth at that scale.
fn bump_offsets(si: &SurfaceInteraction, n: Vec3) -> [(Vec3, Vec2); 2] {
    let scale = si.p.abs().max_element().max(1.0);
    let step = (1e-3 * si.t).max(2e-4 * scale);
    let (pu, pv) = (si.dpdu - n * n.dot(si.dpdu), si.dpdv - n * n.dot(si.dpdv));
    let t = pu.try_normalize().unwrap_or_else(|| n.any_orthonormal_vector());
    let b = n.cross(t);
    // The UV change of a world step d in the tangent plane: the least-squares solution of
    // d = ∂p/∂u·du + ∂p/∂v·dv.
    let (a, bb, c) = (pu.dot(pu), pu.dot(pv), pv.dot(pv));
    let det = a * c - bb * bb;
    let duv = |d: Vec3| {
        if det.abs() < 1e-20 {
            return Vec2::ZERO;
        }
        let (x, y) = (d.dot(pu), d.dot(pv));
        Vec2::new((x * c - y * bb) / det, (y * a - x * bb) / det)
    };
    let (dx, dy) = (t * step, b * step);
    [(dx, duv(dx)), (dy, duv(dy))]
}

/// The diffuse colour of a set of lobes, weighted as the Whitted BRDF's diffuse weight
/// counts them ([`lobe_weights`]): what Whitted shades a graph material with.
fn diffuse_albedo(lobes: &[LobeDesc]) -> Vec3 {
    use crate::scene::desc::LobeKind;
    let (mut sum, mut weight) = (Vec3::ZERO, 0.0);
    for l in lobes {
        let w = match &l.kind {
            LobeKind::Diffuse { .. } => l.weight,
            LobeKind::Principled(p) => l.weight * (1.0 - p.metallic) * (1.0 - p.transmission),
            _ => 0.0,
        };
        sum += l.color * w;
        weight += w;
    }
    if weight > 0.0 {
        sum / weight
    } else {
        Vec3::ZERO
    }
}

/// Rec.709 luminance, Cycles' colour-to-float conversion.
pub fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// Loads the images a scene's materials name, resolving paths against the scene file.
pub fn load_image(
    cache: &mut TextureCache,
    scene_file: &Path,
    written: &str,
    params: ImageParams,
) -> Result<u32, String> {
    let path = crate::scene::resolve_path(scene_file, written)
        .map_err(|tried| crate::scene::not_found("texture", written, &tried))?;
    cache
        .image(&path, params)
        .map_err(|e| format!("texture `{written}`: {e}"))
}
/// The colour texture of a description: its node graph, else its image or checker, with
/// coordinates, mapping and tint.
fn color_texture(
    d: &MaterialDesc,
    load: &mut impl FnMut(&str, ImageParams) -> Result<u32, String>,
) -> Result<Option<ColorTexture>, String> {
    let params = ImageParams {
        colorspace: d
            .texture_colorspace
            .as_deref()
            .map_or(ColorSpace::Srgb, ColorSpace::from_blender),
        ..ImageParams::default()
    };
    let extension = d
        .texture_extension
        .as_deref()
        .map(str::parse)
        .transpose()?
        .unwrap_or_default();
    let source = match (&d.texture, d.checker, d.nodes.is_empty()) {
        (_, _, false) => Some(TextureSource::Nodes(Arc::new(NodeProgram::compile_with(
            &d.nodes, load,
        )?))),
        (Some(t), _, _) => Some(TextureSource::Image {
            image: load(t, params)?,
            extension,
        }),
        (None, Some((color1, color2, scale)), _) => Some(TextureSource::Checker(Checker { color1, color2, scale })),
        (None, None, _) => None,
    };
    let coordinates = match d.texture_coordinates.as_deref().map(str::to_ascii_uppercase).as_deref() {
        None | Some("UV") => Coordinates::Uv,
        Some("GENERATED") => Coordinates::Generated,
        Some("OBJECT") => Coordinates::Object,
        Some(other) => {
            return Err(format!(
                "unknown texture coordinates `{other}` (expected UV, GENERATED or OBJECT)"
            ))
        }
    };
    let mapping = d
        .texture_mapping
        .map(|(loc, rot, scale)| (Mat3::from_euler(EulerRotation::ZYX, rot.z, rot.y, rot.x), scale, loc));
    let texture = source.map(|source| ColorTexture {
        source,
        coordinates,
        mapping,
        tint: d.texture_tint,
    });
    Ok(texture)
}

/// Blender's Generated coordinates: the object-space point over the object's bounds. A flat
/// extent maps to the middle, as Blender's flat planes have z = 0.5.
fn generated(p: Vec3, lo: Vec3, hi: Vec3) -> Vec3 {
    let size = hi - lo;
    Vec3::select(size.cmpgt(Vec3::ZERO), (p - lo) / size, Vec3::splat(0.5))
}

//! Shader nodes in a graph: BSDFs, Emission, Mix and Add Shader. As Cycles' SVM does, the
//! compiler flattens the closure tree behind the Output's `surface` into leaves, each with
//! the operands of its inputs and a weight operand (the product of the Mix Shader factors on
//! its way to the Output, computed by ops of its own), so that at a shading point the
//! leaves become [`LobeDesc`]s with the inputs' values of that point.

use super::{read, Compiler, Conversion, Kind, NodeArgs, NodeKind, NodeSpec, Op, Operand, Span};
use crate::material::nodes::MathOp;
use crate::math::Vec3;
use crate::scene::desc::{Distribution, LobeDesc, LobeKind, MetalFresnel, PrincipledDesc, SheenModel, ThinFilmDesc};

/// Most lobes a graph gives a shading point (the BSDF keeps as many).
pub const MAX_GRAPH_LOBES: usize = crate::material::bsdf::MAX_LOBES;

/// One BSDF or emission of the graph, with its inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Leaf {
    kind: LeafKind,
    /// A linked Normal input (unlinked: the shading point's normal).
    normal: Option<Operand>,
    /// Anisotropy that is not a constant 0 (Glossy, Metallic, Principled).
    aniso: Option<AnisoInputs>,
    /// Principled's linked Coat Normal.
    coat_normal: Option<Operand>,
}

/// An anisotropic BSDF's amount, its rotation (in turns) and its tangent.
#[derive(Clone, Copy, Debug, PartialEq)]
struct AnisoInputs {
    amount: Operand,
    rotation: Operand,
    /// `None` until the compiler links the default (radial) tangent.
    tangent: Option<Operand>,
}

/// Where one of a graph's lobes points and how its facets stretch, in world space: its
/// normal (facing the ray), the tangent its anisotropy follows (rotated already), and
/// Principled's coat normal. The path tracer turns them into [`crate::material::bsdf::LobeFrame`]s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeGeometry {
    pub normal: Vec3,
    pub anisotropy: f32,
    pub tangent: Vec3,
    pub coat_normal: Option<Vec3>,
}

#[derive(Clone, Debug, PartialEq)]
enum LeafKind {
    Diffuse {
        color: Operand,
        roughness: Operand,
    },
    Glossy {
        color: Operand,
        roughness: Operand,
        distribution: Distribution,
    },
    Glass {
        color: Operand,
        roughness: Operand,
        ior: Operand,
        distribution: Distribution,
        thin_film: FilmInputs,
    },
    Refraction {
        color: Operand,
        roughness: Operand,
        ior: Operand,
        distribution: Distribution,
    },
    Transparent {
        color: Operand,
    },
    Translucent {
        color: Operand,
    },
    Emission {
        color: Operand,
        strength: Operand,
    },
    Principled(Box<PrincipledInputs>),
    Metallic {
        conductor: bool,
        /// Base colour and edge tint (F82), or IOR and extinction (conductor).
        a: Operand,
        b: Operand,
        roughness: Operand,
        distribution: Distribution,
        thin_film: FilmInputs,
    },
    Sheen {
        color: Operand,
        roughness: Operand,
        model: SheenModel,
    },
    Holdout,
}

/// The Principled BSDF's inputs that the renderer reads.
#[derive(Clone, Debug, PartialEq)]
struct PrincipledInputs {
    base_color: Operand,
    metallic: Operand,
    roughness: Operand,
    ior: Operand,
    alpha: Operand,
    specular_ior_level: Operand,
    transmission: Operand,
    coat_weight: Operand,
    coat_roughness: Operand,
    coat_ior: Operand,
    emission_color: Operand,
    emission_strength: Operand,
    specular_tint: Operand,
    coat_tint: Operand,
    sheen_weight: Operand,
    sheen_roughness: Operand,
    sheen_tint: Operand,
    distribution: Distribution,
    thin_film: FilmInputs,
    diffuse_roughness: Operand,
}

/// A BSDF's Thin Film Thickness and IOR.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FilmInputs {
    thickness: Operand,
    ior: Operand,
}

impl FilmInputs {
    fn read(&self, regs: &[Vec3]) -> ThinFilmDesc {
        ThinFilmDesc {
            thickness: read(self.thickness, regs).x,
            ior: read(self.ior, regs).x,
        }
    }
}

/// A leaf as the Output sees it: which one, and its weight there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Term {
    leaf: u16,
    weight: Operand,
}

/// The lobes of a graph at one shading point, and the normal its first leaf with a linked
/// Normal input gives (on the side the ray came from, as the graph's normals are).
impl LobeGeometry {
    /// The shading frame's own (what lobes hold when the program needs no frames).
    const FLAT: LobeGeometry = LobeGeometry {
        normal: Vec3::Z,
        anisotropy: 0.0,
        tangent: Vec3::ZERO,
        coat_normal: None,
    };
}

#[derive(Clone, Copy, Debug)]
pub struct GraphLobes {
    lobes: [LobeDesc; MAX_GRAPH_LOBES],
    len: usize,
    pub normal: Option<Vec3>,
    /// Per lobe, when some lobe has a geometry of its own ([`lobe_frames`]).
    geometry: [LobeGeometry; MAX_GRAPH_LOBES],
    has_geometry: bool,
}

impl Default for GraphLobes {
    fn default() -> Self {
        let empty = LobeDesc {
            weight: 0.0,
            color: Vec3::ZERO,
            textured: false,
            kind: LobeKind::Transparent,
        };
        GraphLobes {
            lobes: [empty; MAX_GRAPH_LOBES],
            len: 0,
            normal: None,
            geometry: [LobeGeometry::FLAT; MAX_GRAPH_LOBES],
            has_geometry: false,
        }
    }
}

impl GraphLobes {
    pub fn lobes(&self) -> &[LobeDesc] {
        &self.lobes[..self.len]
    }

    /// Each lobe's [`LobeGeometry`], or none when all lobes share the shading frame.
    pub fn geometry(&self) -> &[LobeGeometry] {
        if self.has_geometry {
            &self.geometry[..self.len]
        } else {
            &[]
        }
    }

    fn push(&mut self, lobe: LobeDesc, geometry: LobeGeometry) {
        if self.len < MAX_GRAPH_LOBES {
            self.lobes[self.len] = lobe;
            self.geometry[self.len] = geometry;
            self.len += 1;
        }
    }

    /// Makes every lobe's normal face the ray as Cycles' closures do (lifting one that
    /// would reflect below the surface), with `fix`.
    pub(super) fn fix_normals(&mut self, fix: impl Fn(Vec3) -> Vec3) {
        self.normal = self.normal.map(&fix);
        if self.has_geometry {
            for g in &mut self.geometry[..self.len] {
                g.normal = fix(g.normal);
                g.coat_normal = g.coat_normal.map(&fix);
            }
        }
    }
}

/// Whether some lobe of these leaves may need a frame of its own: anisotropy, a coat
/// normal, or leaves whose normals differ.
pub(super) fn lobe_frames(leaves: &[Leaf], default_normal: Option<Operand>) -> bool {
    let normal = |l: &Leaf| l.normal.or(default_normal);
    leaves.iter().any(|l| l.aniso.is_some() || l.coat_normal.is_some())
        || leaves.iter().any(|l| normal(l) != leaves.first().and_then(normal))
}

/// Whether some leaf can let light straight through: a Transparent BSDF, or a Principled
/// BSDF whose alpha is not a constant 1.
pub(super) fn may_be_transparent(leaves: &[Leaf]) -> bool {
    leaves.iter().any(|l| match &l.kind {
        LeafKind::Transparent { .. } => true,
        LeafKind::Principled(p) => p.alpha != Operand::Const(Vec3::ONE),
        _ => false,
    })
}

/// Whether some leaf is a Holdout.
pub(super) fn may_hold_out(leaves: &[Leaf]) -> bool {
    leaves.iter().any(|l| l.kind == LeafKind::Holdout)
}

/// Fills `out` with the lobes of `terms` at the point whose registers are `regs` and
/// whose own normal is `n`; `frames` ([`lobe_frames`]) asks for each lobe's geometry.
pub(super) fn lobes(
    leaves: &[Leaf],
    terms: &[Term],
    default_normal: Option<Operand>,
    (regs, n, frames): (&[Vec3], Vec3, bool),
    out: &mut GraphLobes,
) {
    out.len = 0;
    out.normal = None;
    out.has_geometry = frames;
    let unit = |o: Operand| Some(read(o, regs).normalize_or_zero()).filter(|n| *n != Vec3::ZERO);
    for term in terms {
        let weight = read(term.weight, regs).x;
        // Cycles drops closures of zero weight (a Mix Shader at 0 or 1).
        if weight == 0.0 {
            continue;
        }
        let leaf = &leaves[term.leaf as usize];
        // Without frames only the first normal is read: the others are not normalised.
        let normal = if frames || out.normal.is_none() {
            leaf.normal.or(default_normal).and_then(unit)
        } else {
            None
        };
        if out.normal.is_none() {
            out.normal = normal;
        }
        let geometry = if frames {
            geometry(leaf, normal.unwrap_or(n), regs)
        } else {
            LobeGeometry::FLAT
        };
        out.push(lobe(&leaf.kind, weight, regs), geometry);
    }
}

/// The emission of `terms` at the point whose registers are `regs`: the Emission (and
/// Background) leaves' colour × strength × weight. BSDFs emit nothing here: in a world
/// Cycles ignores them.
pub(super) fn emission(leaves: &[Leaf], terms: &[Term], regs: &[Vec3]) -> Vec3 {
    let mut sum = Vec3::ZERO;
    for term in terms {
        let weight = read(term.weight, regs).x;
        let light = match &leaves[term.leaf as usize].kind {
            LeafKind::Emission { color, strength } => read(*color, regs) * read(*strength, regs).x,
            _ => continue,
        };
        if weight != 0.0 {
            sum += light * weight;
        }
    }
    sum
}

/// A leaf's [`LobeGeometry`] about its normal `n`: the tangent turned about `n` by the
/// rotation (Cycles' `rotate_around_axis`, in turns).
fn geometry(leaf: &Leaf, n: Vec3, regs: &[Vec3]) -> LobeGeometry {
    let (anisotropy, tangent) = match leaf.aniso {
        Some(a) => {
            let t = a.tangent.map_or(Vec3::ZERO, |t| read(t, regs));
            let turns = read(a.rotation, regs).x;
            let t = if turns != 0.0 {
                glam::Quat::from_axis_angle(n, turns * std::f32::consts::TAU) * t
            } else {
                t
            };
            (read(a.amount, regs).x, t)
        }
        None => (0.0, Vec3::ZERO),
    };
    let coat_normal = leaf.coat_normal.map(|c| {
        Some(read(c, regs).normalize_or_zero())
            .filter(|c| *c != Vec3::ZERO)
            .unwrap_or(n)
    });
    LobeGeometry {
        normal: n,
        anisotropy,
        tangent,
        coat_normal,
    }
}

/// The lobe of leaf `kind` with its inputs' values. Longer than 80 lines: one short arm per
/// leaf kind, beside each other as in [`NodeArgs::leaf`].
fn lobe(kind: &LeafKind, weight: f32, regs: &[Vec3]) -> LobeDesc {
    let c = |o: &Operand| read(*o, regs);
    let f = |o: &Operand| read(*o, regs).x;
    let (color, kind) = match kind {
        LeafKind::Diffuse { color, roughness } => (
            c(color),
            LobeKind::Diffuse {
                roughness: f(roughness),
            },
        ),
        &LeafKind::Glossy {
            ref color,
            ref roughness,
            distribution,
        } => (
            c(color),
            LobeKind::Glossy {
                roughness: f(roughness),
                distribution,
            },
        ),
        &LeafKind::Glass {
            ref color,
            ref roughness,
            ref ior,
            distribution,
            thin_film,
        } => (
            c(color),
            LobeKind::Glass {
                roughness: f(roughness),
                ior: f(ior),
                distribution,
                thin_film: thin_film.read(regs),
            },
        ),
        &LeafKind::Refraction {
            ref color,
            ref roughness,
            ref ior,
            distribution,
        } => (
            c(color),
            LobeKind::Refraction {
                roughness: f(roughness),
                ior: f(ior),
                distribution,
            },
        ),
        LeafKind::Transparent { color } => (c(color), LobeKind::Transparent),
        LeafKind::Translucent { color } => (c(color), LobeKind::Translucent),
        LeafKind::Emission { color, strength } => (c(color), LobeKind::Emission { strength: f(strength) }),
        LeafKind::Principled(p) => (c(&p.base_color), principled(p, regs)),
        LeafKind::Metallic {
            conductor,
            a,
            b,
            roughness,
            distribution,
            thin_film,
        } => {
            let film = thin_film.read(regs);
            (
                Vec3::ONE,
                metallic(*conductor, c(a), c(b), f(roughness), *distribution, film),
            )
        }
        LeafKind::Sheen {
            color,
            roughness,
            model,
        } => (
            c(color),
            LobeKind::Sheen {
                roughness: f(roughness),
                model: *model,
            },
        ),
        // Cycles' holdout closure weight is white: only the Mix weights scale it.
        LeafKind::Holdout => (Vec3::ONE, LobeKind::Holdout),
    };
    LobeDesc {
        weight,
        color,
        textured: false,
        kind,
    }
}

fn principled(p: &PrincipledInputs, regs: &[Vec3]) -> LobeKind {
    let c = |o: &Operand| read(*o, regs);
    let f = |o: &Operand| read(*o, regs).x;
    LobeKind::Principled(PrincipledDesc {
        metallic: f(&p.metallic),
        roughness: f(&p.roughness),
        ior: f(&p.ior),
        transmission: f(&p.transmission),
        specular_ior_level: f(&p.specular_ior_level),
        coat_weight: f(&p.coat_weight),
        coat_roughness: f(&p.coat_roughness),
        coat_ior: f(&p.coat_ior),
        emission: c(&p.emission_color),
        emission_strength: f(&p.emission_strength),
        alpha: f(&p.alpha),
        specular_tint: c(&p.specular_tint),
        coat_tint: c(&p.coat_tint),
        sheen_weight: f(&p.sheen_weight),
        sheen_roughness: f(&p.sheen_roughness),
        sheen_tint: c(&p.sheen_tint),
        distribution: p.distribution,
        thin_film: p.thin_film.read(regs),
        diffuse_roughness: f(&p.diffuse_roughness),
    })
}

/// A Metallic BSDF of F82 colour `a` and edge tint `b`, or of complex index `a + i·b`.
fn metallic(
    conductor: bool,
    a: Vec3,
    b: Vec3,
    roughness: f32,
    distribution: Distribution,
    thin_film: ThinFilmDesc,
) -> LobeKind {
    let fresnel = if conductor {
        MetalFresnel::Conductor { ior: a, extinction: b }
    } else {
        MetalFresnel::F82 { base: a, edge_tint: b }
    };
    LobeKind::Metallic {
        roughness,
        fresnel,
        distribution,
        thin_film,
    }
}

impl Compiler<'_> {
    /// The terms of a shader node's output: a leaf of weight 1, or the terms of a Mix or
    /// Add Shader's inputs, weighted by ops written now.
    pub(super) fn shader_node(
        &mut self,
        spec: &'static NodeSpec,
        given: &[(&str, &str, Span)],
    ) -> Result<Vec<Term>, String> {
        let node = NodeArgs {
            spec,
            given,
            compiler: self,
            image: None,
            slots: [None; 2],
        };
        match spec.kind {
            NodeKind::AddShader => {
                let mut terms = node.shader("shader1")?;
                terms.extend(node.shader("shader2")?);
                Ok(terms)
            }
            NodeKind::MixShader => {
                let (fac, first, second) = (node.input("fac")?, node.shader("shader1")?, node.shader("shader2")?);
                // Cycles clamps the factor to [0, 1].
                let fac = self.math(MathOp::Add, true, fac, Operand::Const(Vec3::ZERO))?;
                let rest = self.math(MathOp::Subtract, false, Operand::Const(Vec3::ONE), fac)?;
                let mut terms = self.scaled(first, rest)?;
                terms.extend(self.scaled(second, fac)?);
                Ok(terms)
            }
            _ => {
                let mut leaf = node.leaf()?;
                if let Some(a) = leaf.aniso.as_mut().filter(|a| a.tangent.is_none()) {
                    a.tangent = Some(self.default_tangent()?);
                }
                let index = u16::try_from(self.leaves.len()).map_err(|_| "too many shader nodes")?;
                self.leaves.push(leaf);
                Ok(vec![Term {
                    leaf: index,
                    weight: Operand::Const(Vec3::ONE),
                }])
            }
        }
    }

    /// The radial tangent around Z that an unlinked Tangent input reads (one op per graph).
    fn default_tangent(&mut self) -> Result<Operand, String> {
        if let Some(t) = self.default_tangent {
            return Ok(t);
        }
        let out = self.temp()?;
        self.ops.push(Op::Tangent {
            kind: super::input::TangentKind::RadialZ,
            out,
        });
        let t = Operand::Reg(out, Conversion::None);
        self.default_tangent = Some(t);
        Ok(t)
    }

    /// The terms with their weights multiplied by `factor`.
    fn scaled(&mut self, terms: Vec<Term>, factor: Operand) -> Result<Vec<Term>, String> {
        terms
            .into_iter()
            .map(|t| {
                Ok(Term {
                    weight: self.math(MathOp::Multiply, false, t.weight, factor)?,
                    ..t
                })
            })
            .collect()
    }

    /// `op(a, b)` (clamped to [0, 1] if `clamp`): folded when both are constants, else an
    /// op of its own with a fresh register.
    fn math(&mut self, op: MathOp, clamp: bool, a: Operand, b: Operand) -> Result<Operand, String> {
        if let (Operand::Const(x), Operand::Const(y)) = (a, b) {
            let v = op.eval(x.x, y.x, 0.0);
            return Ok(Operand::Const(Vec3::splat(if clamp { v.clamp(0.0, 1.0) } else { v })));
        }
        let out = self.temp()?;
        let c = Operand::Const(Vec3::ZERO);
        self.ops.push(Op::Math {
            op,
            clamp,
            a,
            b,
            c,
            out,
        });
        Ok(Operand::Reg(out, Conversion::None))
    }
}

impl NodeArgs<'_, '_> {
    /// The terms of shader input `name`: none when it is not linked.
    pub(super) fn shader(&self, name: &str) -> Result<Vec<Term>, String> {
        let Some(link) = self.value(name) else {
            return Ok(Vec::new());
        };
        let link = link
            .strip_prefix('@')
            .ok_or_else(|| format!("{name} takes a link to a shader, found `{link}`"))?;
        self.compiler.shader_link(link)
    }

    /// A linked Normal input, if there is one.
    /// A microfacet node's `distribution` setting.
    fn distribution(&self) -> Result<Distribution, String> {
        Ok(match self.word("distribution")? {
            "GGX" => Distribution::Ggx,
            "BECKMANN" => Distribution::Beckmann,
            _ => Distribution::MultiGgx,
        })
    }

    fn thin_film(&self) -> Result<FilmInputs, String> {
        Ok(FilmInputs {
            thickness: self.input("thin_film_thickness")?,
            ior: self.input("thin_film_ior")?,
        })
    }

    fn normal(&self) -> Result<Option<Operand>, String> {
        self.value("normal").map(|_| self.input("normal")).transpose()
    }

    /// The leaf of a BSDF or Emission node. Longer than 80 lines: one short arm per shader
    /// node type, beside each other so that a new shader is one more arm.
    fn leaf(&self) -> Result<Leaf, String> {
        let i = |name| self.input(name);
        let kind = match self.spec.kind {
            NodeKind::BsdfDiffuse => LeafKind::Diffuse {
                color: i("color")?,
                roughness: i("roughness")?,
            },
            NodeKind::BsdfGlossy => LeafKind::Glossy {
                color: i("color")?,
                roughness: i("roughness")?,
                distribution: self.distribution()?,
            },
            NodeKind::BsdfGlass => LeafKind::Glass {
                color: i("color")?,
                roughness: i("roughness")?,
                ior: i("ior")?,
                distribution: self.distribution()?,
                thin_film: self.thin_film()?,
            },
            NodeKind::BsdfRefraction => LeafKind::Refraction {
                color: i("color")?,
                roughness: i("roughness")?,
                ior: i("ior")?,
                distribution: self.distribution()?,
            },
            NodeKind::BsdfTransparent => LeafKind::Transparent { color: i("color")? },
            NodeKind::BsdfTranslucent => LeafKind::Translucent { color: i("color")? },
            NodeKind::Emission | NodeKind::Background => LeafKind::Emission {
                color: i("color")?,
                strength: i("strength")?,
            },
            NodeKind::BsdfPrincipled => LeafKind::Principled(Box::new(PrincipledInputs {
                base_color: i("base_color")?,
                metallic: i("metallic")?,
                roughness: i("roughness")?,
                ior: i("ior")?,
                alpha: i("alpha")?,
                specular_ior_level: i("specular_ior_level")?,
                transmission: i("transmission_weight")?,
                coat_weight: i("coat_weight")?,
                coat_roughness: i("coat_roughness")?,
                coat_ior: i("coat_ior")?,
                emission_color: i("emission_color")?,
                emission_strength: i("emission_strength")?,
                specular_tint: i("specular_tint")?,
                coat_tint: i("coat_tint")?,
                sheen_weight: i("sheen_weight")?,
                sheen_roughness: i("sheen_roughness")?,
                sheen_tint: i("sheen_tint")?,
                diffuse_roughness: i("diffuse_roughness")?,
                distribution: self.distribution()?,
                thin_film: self.thin_film()?,
            })),
            NodeKind::BsdfMetallic => {
                let conductor = self.word("fresnel_type")? == "PHYSICAL_CONDUCTOR";
                let (a, b) = if conductor {
                    ("ior", "extinction")
                } else {
                    ("base_color", "edge_tint")
                };
                LeafKind::Metallic {
                    conductor,
                    a: i(a)?,
                    b: i(b)?,
                    roughness: i("roughness")?,
                    distribution: self.distribution()?,
                    thin_film: self.thin_film()?,
                }
            }
            NodeKind::BsdfSheen => LeafKind::Sheen {
                color: i("color")?,
                roughness: i("roughness")?,
                model: match self.word("distribution")? {
                    "ASHIKHMIN" => SheenModel::Ashikhmin,
                    _ => SheenModel::Microfiber,
                },
            },
            NodeKind::Holdout => LeafKind::Holdout,
            other => return Err(format!("{other:?} is not a BSDF")),
        };
        let normal = if self.spec.inputs.iter().any(|i| i.0 == "normal") {
            self.normal()?
        } else {
            None
        };
        let coat_normal = if self.spec.kind == NodeKind::BsdfPrincipled {
            self.value("coat_normal").map(|_| i("coat_normal")).transpose()?
        } else {
            None
        };
        Ok(Leaf {
            kind,
            normal,
            aniso: self.aniso()?,
            coat_normal,
        })
    }

    /// The anisotropy inputs of a Glossy, Metallic or Principled node, unless its amount is
    /// a constant 0 (then the lobe is isotropic, as in Cycles).
    fn aniso(&self) -> Result<Option<AnisoInputs>, String> {
        let (amount, rotation) = match self.spec.kind {
            NodeKind::BsdfGlossy | NodeKind::BsdfMetallic => ("anisotropy", "rotation"),
            NodeKind::BsdfPrincipled => ("anisotropic", "anisotropic_rotation"),
            _ => return Ok(None),
        };
        let amount = self.input(amount)?;
        if amount == Operand::Const(Vec3::ZERO) {
            return Ok(None);
        }
        Ok(Some(AnisoInputs {
            amount,
            rotation: self.input(rotation)?,
            tangent: self.value("tangent").map(|_| self.input("tangent")).transpose()?,
        }))
    }
}

impl Compiler<'_> {
    /// The terms of `@node.Output` when that output is a shader.
    fn shader_link(&self, link: &str) -> Result<Vec<Term>, String> {
        let node = link.split_once('.').map_or(link, |(n, _)| n);
        let index: usize = node
            .parse()
            .map_err(|_| format!("expected a node number in `@{link}`"))?;
        // Checks the output's name and that it is a shader.
        self.link(link, Kind::Shader)?;
        Ok(self.shaders.get(index).cloned().unwrap_or_default())
    }
}

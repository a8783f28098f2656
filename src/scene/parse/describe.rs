//! From parsed entries to the scene description: one function per kind of entry, reading
//! its keys with their defaults and checking what a key alone cannot (a unit gaze, a
//! positive radius, both shutter matrices).

use super::*;

pub(super) fn settings(e: &mut Entry) -> SettingsDesc {
    let d = SettingsDesc::default();
    SettingsDesc {
        background_color: e.vec3("background_color", d.background_color),
        background_strength: e.number("background_strength", d.background_strength),
        ambient_light: e.vec3("ambient_light", d.ambient_light),
        frame_current: e.int("frame_current", d.frame_current),
        frame_start: e.int("frame_start", d.frame_start),
        frame_end: e.int("frame_end", d.frame_end),
        fps: e.number("fps", d.fps),
        max_bounces: e.count("max_bounces", d.max_bounces),
        diffuse_bounces: e.count("diffuse_bounces", d.diffuse_bounces),
        glossy_bounces: e.count("glossy_bounces", d.glossy_bounces),
        transmission_bounces: e.count("transmission_bounces", d.transmission_bounces),
        transparent_bounces: e.count("transparent_bounces", d.transparent_bounces),
        view_transform: e.text("view_transform").or(d.view_transform),
        look: e.text("look").or(d.look),
        display_device: e.text("display_device").or(d.display_device),
        ocio_config: e.text("ocio_config").or(d.ocio_config),
        exposure: e.number("exposure", d.exposure),
        gamma: e.number("gamma", d.gamma),
        samples: e.has("samples").then(|| e.count("samples", 1)).or(d.samples),
        integrator: e.text("integrator").or(d.integrator),
        threads: e.count("threads", d.threads),
        shutter_curve: e.rows("shutter_curve").map(|(v, _)| v).or(d.shutter_curve),
        film_transparent: e.flag("film_transparent", d.film_transparent),
        film_transparent_glass: e.flag("film_transparent_glass", d.film_transparent_glass),
        render_region: e
            .numbers("render_region")
            .and_then(|(v, _)| <[f32; 4]>::try_from(v.as_slice()).ok())
            .or(d.render_region),
        crop_to_region: e.flag("crop_to_region", d.crop_to_region),
        seed: e
            .integers("seed")
            .and_then(|(v, _)| v.first().map(|&s| s as u64))
            .or(d.seed),
        animated_seed: e.flag("animated_seed", d.animated_seed),
        time_limit: e.number("time_limit", d.time_limit),
        adaptive_sampling: e.flag("adaptive_sampling", d.adaptive_sampling),
        adaptive_threshold: e.number("adaptive_threshold", d.adaptive_threshold),
        adaptive_min_samples: e.count("adaptive_min_samples", d.adaptive_min_samples),
        denoising: denoising(e),
        pixel_filter_type: e.text("pixel_filter_type").or(d.pixel_filter_type),
        clamp_direct: e.number("clamp_direct", d.clamp_direct),
        clamp_indirect: e.number("clamp_indirect", d.clamp_indirect),
        filter_width: e.number("filter_width", d.filter_width),
        blur_glossy: e.number("blur_glossy", d.blur_glossy),
        caustics_reflective: e.flag("caustics_reflective", d.caustics_reflective),
        caustics_refractive: e.flag("caustics_refractive", d.caustics_refractive),
        motion_blur: e.flag("motion_blur", d.motion_blur),
        motion_blur_shutter: e.number("motion_blur_shutter", d.motion_blur_shutter),
        film_exposure: e.number("film_exposure", d.film_exposure),
        dither: e.number("dither_intensity", d.dither),
        world: world(e),
        extra: e
            .text("motion_blur_position")
            .map(|p| ("motion_blur_position".to_string(), vec![p]))
            .into_iter()
            .collect(),
    }
}

/// The `denoising*` keys.
fn denoising(e: &mut Entry) -> DenoiseDesc {
    let enabled = e.flag("denoising", DenoiseDesc::default().enabled);
    let guides = e.text("denoising_input_passes");
    let prefilter = e.text("denoising_prefilter");
    let quality = e.text("denoising_quality");
    DenoiseDesc {
        enabled,
        ..DenoiseDesc::from_names(guides.as_deref(), prefilter.as_deref(), quality.as_deref())
    }
}

/// The `world_*` keys.
fn world(e: &mut Entry) -> WorldDesc {
    let d = WorldDesc::default();
    let resolution = e.count("world_map_resolution", 1024);
    WorldDesc {
        nodes: e.lines("world_nodes").unwrap_or_default(),
        camera: e.flag("world_visible_camera", d.camera),
        diffuse: e.flag("world_visible_diffuse", d.diffuse),
        glossy: e.flag("world_visible_glossy", d.glossy),
        transmission: e.flag("world_visible_transmission", d.transmission),
        sampling: match e.text("world_sampling").as_deref() {
            Some("MANUAL") => WorldSampling::Manual(resolution),
            Some("NONE") => WorldSampling::None,
            _ => d.sampling,
        },
    }
}

/// A unit vector along `v`, or an error at `span` when `v` is zero.
pub(super) fn unit(key: &str, v: DVec3, span: Span) -> Res<DVec3> {
    let len = v.length();
    if len > 0.0 && len.is_finite() {
        Ok(v / len)
    } else {
        Err(problem(span, format!("`{key}` is the zero vector")))
    }
}

/// The camera's unit gaze and the unit up made perpendicular to it (Gram–Schmidt), in f64
/// so that huge or tiny inputs normalise exactly.
pub(super) fn camera_frame(gaze: (Vec3, Span), up: (Vec3, Span)) -> Res<(Vec3, Vec3)> {
    let g = unit("gaze", gaze.0.as_dvec3(), gaze.1)?;
    let u = unit("up", up.0.as_dvec3(), up.1)?;
    let perp = u - g * u.dot(g);
    if perp.length() <= 1e-6 {
        return Err(problem(up.1, "`up` is parallel to `gaze`"));
    }
    Ok((g.as_vec3(), perp.normalize().as_vec3()))
}

pub(super) fn camera(e: &mut Entry) -> Res<CameraDesc> {
    let location = e.vec3("location", Vec3::ZERO);
    let gaze = e.vec3_at("gaze").ok_or_else(|| e.missing("gaze"))?;
    let up = e.vec3_at("up").ok_or_else(|| e.missing("up"))?;
    let (gaze, up) = camera_frame(gaze, up)?;
    let resolution = match e.integers("resolution") {
        Some((v, span)) => match *v.as_slice() {
            [w, h] if w > 0 && h > 0 => (u32::try_from(w).unwrap_or(1), u32::try_from(h).unwrap_or(1)),
            [w, h] => {
                return Err(problem(
                    span,
                    format!("expected a resolution of at least 1 1, found `{w} {h}`"),
                ))
            }
            _ => (1920, 1080),
        },
        None => (1920, 1080),
    };
    let projection = match e.text_at("camera_type") {
        None => Projection::Perspective,
        Some((t, _)) if t == "PERSP" => Projection::Perspective,
        Some((t, _)) if t == "ORTHO" => Projection::Orthographic,
        Some((t, span)) => {
            return Err(problem(
                span,
                format!("expected a camera_type of PERSP or ORTHO, found `{t}` (panoramic cameras are not supported)"),
            ))
        }
    };
    let sensor_fit = match e.text("sensor_fit").as_deref() {
        Some("HORIZONTAL") => SensorFit::Horizontal,
        Some("VERTICAL") => SensorFit::Vertical,
        _ => SensorFit::Auto,
    };
    Ok(CameraDesc {
        span: e.span,
        name: e.name.clone(),
        location,
        gaze,
        up,
        focal_mm: e.number("focal", 50.0),
        sensor_mm: e.vec2("sensor", (36.0, 24.0)),
        sensor_fit,
        shift: e.vec2("shift", (0.0, 0.0)),
        resolution,
        clip_start: e.number("clip_start", 0.1),
        clip_end: e.number("clip_end", 100.0),
        dof_enabled: e.flag("dof_enabled", false),
        focus_distance: e.number("focus_distance", 10.0),
        aperture_fstop: e.number("aperture_fstop", 2.8),
        aperture_blades: e.count("aperture_blades", 0),
        projection,
        ortho_scale: e.number("ortho_scale", 6.0),
        matrix: e.matrix("matrix"),
        motion: motion(e)?,
    })
}

pub(super) fn light(e: &mut Entry) -> Res<LightDesc> {
    // Every key is read whatever the type, so none is reported unused.
    let light_type = e.text("light_type");
    let spot_size = e.number("spot_size", std::f32::consts::FRAC_PI_4);
    let spot_blend = e.number("spot_blend", 0.15);
    let shape = match e.text("area_shape").as_deref() {
        Some("RECTANGLE") => AreaShape::Rectangle,
        Some("DISK") => AreaShape::Disk,
        Some("ELLIPSE") => AreaShape::Ellipse,
        _ => AreaShape::Square,
    };
    let size_x = e.number("area_size", 0.25);
    let size_y = e.number("area_size_y", 0.25);
    let angle = e.number("angle", 0.00918);
    let shadow_soft_size = e.number("shadow_soft_size", 0.0);
    let kind = match light_type.as_deref() {
        Some("SUN") => LightKind::Sun,
        Some("SPOT") => LightKind::Spot {
            size: spot_size,
            blend: spot_blend,
        },
        Some("AREA") => {
            // Square and disk lights have one size, like Blender's `size`.
            let y = if matches!(shape, AreaShape::Square | AreaShape::Disk) {
                size_x
            } else {
                size_y
            };
            LightKind::Area {
                shape,
                size: (size_x, y),
            }
        }
        _ => LightKind::Point,
    };
    let direction = match e.vec3_at("direction") {
        Some((v, span)) => unit("direction", v.as_dvec3(), span)?.as_vec3(),
        None => Vec3::NEG_Z,
    };
    Ok(LightDesc {
        span: e.span,
        name: e.name.clone(),
        soft_size: if kind == LightKind::Sun {
            angle
        } else {
            shadow_soft_size
        },
        kind,
        location: e.vec3("location", Vec3::ZERO),
        direction,
        power: e.number("intensity", 0.0),
        color: e.vec3("color", Vec3::ONE),
        cast_shadows: e.flag("cast_shadows", true),
        matrix: e.matrix("matrix"),
        angle,
        exposure: e.number("exposure", 0.0),
        use_soft_falloff: e.flag("use_soft_falloff", true),
        visible_camera: e.flag("visible_camera", false),
        area_normalize: e.flag("area_normalize", true),
    })
}

/// Keys kept as text in `extra` because no stage reads them yet.
pub(super) const MATERIAL_EXTRA: [&str; 3] = [
    "material_name",
    "material_texture_interpolation",
    "material_bump_colorspace",
];

// `..d`: a field another stage adds to `MaterialDesc` keeps its default until it is read here.
#[allow(clippy::needless_update)]
pub(super) fn material(e: &mut Entry) -> MaterialDesc {
    let d = MaterialDesc::default();
    let mapping = [
        e.vec3_at("material_texture_mapping_location"),
        e.vec3_at("material_texture_mapping_rotation"),
        e.vec3_at("material_texture_mapping_scale"),
    ];
    let texture_mapping = mapping.iter().any(Option::is_some).then(|| {
        let [l, r, s] = mapping.map(|m| m.map(|(v, _)| v));
        (l.unwrap_or(Vec3::ZERO), r.unwrap_or(Vec3::ZERO), s.unwrap_or(Vec3::ONE))
    });
    let colors = [
        e.vec3_at("material_checker_color1"),
        e.vec3_at("material_checker_color2"),
    ];
    let scale = e
        .numbers("material_checker_scale")
        .and_then(|(v, _)| v.first().copied());
    // Blender's Checker Texture defaults for what is not given.
    let checker = (colors.iter().any(Option::is_some) || scale.is_some()).then(|| {
        let [c1, c2] = colors.map(|c| c.map(|(v, _)| v));
        (
            c1.unwrap_or(Vec3::splat(0.8)),
            c2.unwrap_or(Vec3::splat(0.2)),
            scale.unwrap_or(5.0),
        )
    });
    let extra = MATERIAL_EXTRA
        .iter()
        .filter_map(|&k| Some((k.to_string(), vec![e.text(k)?])))
        .collect();
    MaterialDesc {
        diffuse: e.vec3("material_diffuse", d.diffuse),
        specular: e.vec3("material_specular", d.specular),
        ambient: e.vec3("material_ambient", d.ambient),
        shininess: e.number("material_shininess", d.shininess),
        glossiness: e.number("material_glossiness", d.glossiness),
        reflectivity: e.number("material_reflectivity", d.reflectivity),
        transparency: e.number("material_transparency", d.transparency),
        refractive_index: e.number("material_refractive_index", d.refractive_index),
        texture: e.text("material_texture"),
        bump_map: e.text("material_bump_map"),
        bump_strength: e.number("material_bump_strength", d.bump_strength),
        emission: e.vec3("material_emission", d.emission),
        emission_strength: e.number("material_emission_strength", d.emission_strength),
        lobes: lobes(e),
        texture_tint: e.vec3("material_texture_tint", d.texture_tint),
        texture_colorspace: e.text("material_texture_colorspace"),
        texture_extension: e.text("material_texture_extension"),
        texture_coordinates: e.text("material_texture_coordinates"),
        texture_mapping,
        checker,
        bump_distance: e.number("material_bump_distance", d.bump_distance),
        bump_invert: e.flag("material_bump_invert", d.bump_invert),
        nodes: e.lines("material_nodes").unwrap_or_default(),
        extra,
        ..d
    }
}

/// The `material_bsdf_<kind>` blocks, kind by kind in [`LOBE_KINDS`] order, row by row.
pub(super) fn lobes(e: &mut Entry) -> Vec<LobeDesc> {
    let mut lobes = Vec::new();
    for kind in LOBE_KINDS {
        let key = format!("material_bsdf_{kind}");
        let width = match e.section.key(&key).map(|k| k.kind) {
            Some(ValueKind::Rows { width, .. }) => width,
            _ => continue,
        };
        if let Some((rows, _)) = e.rows(&key) {
            lobes.extend(rows.chunks_exact(width).filter_map(|row| lobe(kind, row)));
        }
    }
    lobes
}

/// One row of a `material_bsdf_<kind>` block (columns in docs/scene-format.md).
pub(super) fn lobe(kind: &str, row: &[f32]) -> Option<LobeDesc> {
    let rgb = |r, g, b| Vec3::new(r, g, b);
    let (weight, color, textured, kind) = match (kind, row) {
        ("diffuse", &[w, r, g, b, roughness, t]) => (w, rgb(r, g, b), t, LobeKind::Diffuse { roughness }),
        // The rows are Multiscatter GGX: the exporter writes other distributions as graphs.
        ("glossy", &[w, r, g, b, roughness, t]) => {
            let distribution = Distribution::MultiGgx;
            (
                w,
                rgb(r, g, b),
                t,
                LobeKind::Glossy {
                    roughness,
                    distribution,
                },
            )
        }
        ("glass", &[w, r, g, b, roughness, ior, t]) => {
            let distribution = Distribution::MultiGgx;
            (
                w,
                rgb(r, g, b),
                t,
                LobeKind::Glass {
                    roughness,
                    ior,
                    distribution,
                    thin_film: ThinFilmDesc::NONE,
                },
            )
        }
        ("refraction", &[w, r, g, b, roughness, ior, t]) => {
            let distribution = Distribution::MultiGgx;
            (
                w,
                rgb(r, g, b),
                t,
                LobeKind::Refraction {
                    roughness,
                    ior,
                    distribution,
                },
            )
        }
        ("transparent", &[w, r, g, b, t]) => (w, rgb(r, g, b), t, LobeKind::Transparent),
        ("emission", &[w, r, g, b, strength, t]) => (w, rgb(r, g, b), t, LobeKind::Emission { strength }),
        (
            "principled",
            &[w, r, g, b, metallic, roughness, ior, transmission, specular_ior_level, coat_weight, coat_roughness, coat_ior, er, eg, eb, emission_strength, alpha, t],
        ) => {
            let p = PrincipledDesc {
                metallic,
                roughness,
                ior,
                transmission,
                specular_ior_level,
                coat_weight,
                coat_roughness,
                coat_ior,
                emission: rgb(er, eg, eb),
                emission_strength,
                alpha,
                // The rest (tints, sheen, distribution) only graphs give.
                ..PrincipledDesc::default()
            };
            (w, rgb(r, g, b), t, LobeKind::Principled(p))
        }
        _ => return None,
    };
    Some(LobeDesc {
        weight,
        color,
        textured: textured != 0.0,
        kind,
    })
}

/// `motion_blur 1` with `matrix_t0`, `matrix_t1` and optionally the `matrix_steps` between
/// them (row-major, in time order); the matrices alone do not make an object move.
pub(super) fn motion(e: &mut Entry) -> Res<Option<Vec<Mat4>>> {
    let moving = e.flag("motion_blur", false);
    let t0 = e.matrix("matrix_t0");
    let t1 = e.matrix("matrix_t1");
    let between: Vec<Mat4> = e
        .rows("matrix_steps")
        .map(|(v, _)| {
            v.chunks_exact(16)
                .map(|r| Mat4::from_cols_slice(r).transpose())
                .collect()
        })
        .unwrap_or_default();
    match (moving, t0, t1) {
        (false, _, _) => Ok(None),
        (true, Some(a), Some(b)) => Ok(Some(std::iter::once(a).chain(between).chain([b]).collect())),
        (true, t0, _) => {
            let key = if t0.is_none() { "matrix_t0" } else { "matrix_t1" };
            let mut p = e.missing(key);
            p.message
                .push_str(" (`motion_blur 1` needs `matrix_t0` and `matrix_t1`)");
            Err(p)
        }
    }
}

pub(super) fn plane_corners(e: &mut Entry) -> [Vec3; 4] {
    let mut corners = [Vec3::ZERO; 4];
    if let Some((v, _)) = e.rows("points") {
        corners
            .iter_mut()
            .zip(v.chunks_exact(3))
            .for_each(|(c, p)| *c = Vec3::from_slice(p));
    }
    corners
}

pub(super) fn object(e: &mut Entry, kind: PrimitiveKind) -> Res<ObjectDesc> {
    Ok(ObjectDesc {
        span: e.span,
        name: e.name.clone(),
        kind,
        location: e.vec3("location", Vec3::ZERO),
        rotation: e.vec3("rotation", Vec3::ZERO),
        scale: e.vec3("scale", Vec3::ONE),
        matrix: e.matrix("matrix"),
        object_matrix: e.matrix("object_matrix"),
        visible: e.flag("visible", true),
        motion: motion(e)?,
        material: material(e),
        face_uvs: face_uvs(e),
        info: object_info(e),
        holdout: e.flag("holdout", false),
    })
}

/// The Object Info keys; without `object_random`, Cycles' random number of an object of
/// the entry's name.
fn object_info(e: &mut Entry) -> ObjectInfo {
    let color = match e.numbers("object_color") {
        Some((v, _)) if v.len() == 4 => [v[0], v[1], v[2], v[3]],
        _ => [1.0; 4],
    };
    ObjectInfo {
        color,
        pass_index: e.count("pass_index", 0) as f32,
        material_index: e.count("material_pass_index", 0) as f32,
        random: e.number("object_random", crate::material::nodes::object_random(&e.name)),
    }
}

/// `face_uvs 6`: per face (−X, +X, −Y, +Y, −Z, +Z) the UVs of its corners.
pub(super) fn face_uvs(e: &mut Entry) -> Option<[[Vec2; 4]; 6]> {
    let (v, _) = e.rows("face_uvs")?;
    let mut faces = [[Vec2::ZERO; 4]; 6];
    for (face, row) in faces.iter_mut().zip(v.chunks_exact(8)) {
        for (corner, uv) in face.iter_mut().zip(row.chunks_exact(2)) {
            *corner = Vec2::new(uv[0], uv[1]);
        }
    }
    Some(faces)
}

pub(super) fn mesh(e: &mut Entry) -> Res<MeshDesc> {
    if let Some((name, span)) = e.text_at("instance_of") {
        return instance(e, name, span);
    }
    let obj = e.text_at("obj");
    let vertices = e.rows("vertices");
    let (normals, uvs) = (e.rows("normals"), e.rows("uvs"));
    let faces = e.indices("faces");
    let data = match (obj, vertices) {
        (Some((path, obj_span)), None) => {
            let inline = [
                normals.map(|n| ("normals", n.1)),
                uvs.map(|u| ("uvs", u.1)),
                faces.map(|f| ("faces", f.2)),
            ];
            if let Some((key, span)) = inline.into_iter().flatten().min_by_key(|(_, s)| *s) {
                return Err(problem(
                    span,
                    format!("`{key}` cannot be combined with `obj` (line {})", obj_span.line),
                ));
            }
            MeshData::Obj { path }
        }
        (Some((_, obj_span)), Some((_, span))) => {
            return Err(problem(
                span,
                format!("`vertices` cannot be combined with `obj` (line {})", obj_span.line),
            ));
        }
        (None, None) => {
            return Err(problem(
                e.span,
                format!("missing required key `obj` or `vertices` for {}", e.title()),
            ));
        }
        (None, Some((positions, _))) => {
            let (triangles, spans, _) = faces.ok_or_else(|| e.missing("faces"))?;
            let n = positions.len() / 3;
            let per_vertex = |rows: Option<(Vec<f32>, Span)>, key: &str, width: usize| -> Res<Vec<f32>> {
                match rows {
                    Some((v, span)) if v.len() / width != n => Err(problem(
                        span,
                        format!(
                            "expected {} (one per vertex), found {}",
                            count_of(n, key),
                            v.len() / width
                        ),
                    )),
                    Some((v, _)) => Ok(v),
                    None => Ok(Vec::new()),
                }
            };
            let normals = per_vertex(normals, "normal", 3)?;
            let uvs = per_vertex(uvs, "uv", 2)?;
            if let Some((&i, &span)) = triangles.iter().zip(&spans).find(|(&i, _)| i as usize >= n) {
                return Err(problem(
                    span,
                    format!(
                        "vertex index {i} is out of range: {} has {} (indices start at 0)",
                        e.title(),
                        count_of(n, "vertex")
                    ),
                ));
            }
            MeshData::Inline {
                positions: positions.chunks_exact(3).map(Vec3::from_slice).collect(),
                normals: normals.chunks_exact(3).map(Vec3::from_slice).collect(),
                uvs: uvs.chunks_exact(2).map(Vec2::from_slice).collect(),
                triangles: triangles.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
            }
        }
    };
    mesh_desc(e, data)
}

/// An entry that shows another's data (`instance_of`): it gives none of its own.
fn instance(e: &mut Entry, name: String, span: Span) -> Res<MeshDesc> {
    const DATA: [&str; 8] = [
        "obj",
        "vertices",
        "normals",
        "uvs",
        "faces",
        "color_names",
        "colors",
        "color_default",
    ];
    if let Some((key, at)) = DATA
        .iter()
        .filter_map(|k| e.take(k).map(|f| (k, f.span)))
        .min_by_key(|(_, s)| *s)
    {
        return Err(problem(
            at,
            format!(
                "`{key}` cannot be combined with `instance_of` (line {}): an instance shows the data of the entry it names",
                span.line
            ),
        ));
    }
    let data = MeshData::Instance {
        name,
        of: usize::MAX,
        span,
    };
    mesh_desc(e, data)
}

/// Points each `instance_of` at the entry it names: one with data of its own, in the same
/// section (before or after the instance).
pub(super) fn resolve_instances(meshes: &mut [MeshDesc]) -> Vec<Problem> {
    let mut with_data: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    for (i, m) in meshes.iter().enumerate() {
        if !matches!(m.data, MeshData::Instance { .. }) {
            with_data.entry(m.name.as_str()).or_insert(i);
        }
    }
    let is_instance: std::collections::HashSet<&str> = meshes
        .iter()
        .filter(|m| matches!(m.data, MeshData::Instance { .. }))
        .map(|m| m.name.as_str())
        .collect();
    let mut resolved = Vec::new();
    let mut problems = Vec::new();
    for (i, m) in meshes.iter().enumerate() {
        let MeshData::Instance { name, span, .. } = &m.data else {
            continue;
        };
        match with_data.get(name.as_str()) {
            Some(&of) => resolved.push((i, of)),
            None if is_instance.contains(name.as_str()) => problems.push(problem(
                *span,
                format!("`instance_of` names `{name}`, which is itself an instance: name the entry that has the data"),
            )),
            None => problems.push(problem(
                *span,
                format!("`instance_of` names `{name}`, but MESHES has no entry of that name with data"),
            )),
        }
    }
    for (i, target) in resolved {
        if let MeshData::Instance { of, .. } = &mut meshes[i].data {
            *of = target;
        }
    }
    problems
}

/// A mesh entry's keys besides its data.
fn mesh_desc(e: &mut Entry, data: MeshData) -> Res<MeshDesc> {
    Ok(MeshDesc {
        span: e.span,
        name: e.name.clone(),
        data,
        matrix: e.matrix("matrix").unwrap_or(Mat4::IDENTITY),
        visible: e.flag("visible", true),
        motion: motion(e)?,
        material: material(e),
        colors: mesh_colors(e)?,
        info: object_info(e),
        holdout: e.flag("holdout", false),
    })
}

/// A name as the exporter writes it: `%20` for a space, `%25` for `%`.
fn decode_name(text: &str) -> String {
    text.replace("%20", " ").replace("%09", "\t").replace("%25", "%")
}

/// `color_names a b ...` and `colors n`: the attributes' rows one after the other, the
/// same count for each (checked against the vertex count when the mesh is built).
fn mesh_colors(e: &mut Entry) -> Res<MeshColors> {
    let default = e.text("color_default").map(|n| decode_name(&n));
    let names: Vec<String> = e
        .text("color_names")
        .map(|t| t.split_whitespace().map(decode_name).collect())
        .unwrap_or_default();
    let Some((rows, span)) = e.rows("colors") else {
        return match names.is_empty() {
            true => Ok(MeshColors {
                layers: Vec::new(),
                default,
            }),
            false => Err(problem(e.span, "`color_names` needs its `colors`".to_string())),
        };
    };
    let per = rows.len() / 4 / names.len().max(1);
    if names.is_empty() || per * names.len() * 4 != rows.len() {
        return Err(problem(
            span,
            format!(
                "expected the same number of rows for each of the {} color_names",
                names.len()
            ),
        ));
    }
    let values: Vec<[f32; 4]> = rows.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
    let layers = names
        .into_iter()
        .zip(values.chunks(per.max(1)).map(<[_]>::to_vec))
        .collect();
    Ok(MeshColors { layers, default })
}

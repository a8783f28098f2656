//! Argument parsing (clap) and the commands. Everything here is glue: loading, calling
//! the library, printing; the library itself never prints.

use anyhow::{anyhow, Context};
use clap::{Args, Parser, Subcommand};
use raytracer::accel::{AccelKind, SplitMethod};
use raytracer::color::{select_view, Display};
use raytracer::film::image_io::{self, ExrLayout, Format};
use raytracer::film::Film;
use raytracer::integrator::IntegratorKind;
use raytracer::job::{unrendered_settings, Bounces, JobError, RenderJob, RenderOptions, Rendered};
use raytracer::math::{Ray, Vec3};
use raytracer::render::{PixelRegion, Preview, RenderReport};
use raytracer::scene::desc::SettingsDesc;
use raytracer::scene::{self, BuildOptions, Parsed, Scene};
use raytracer::shape::Owner;
use std::io::{BufRead, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// The scene rendered when `raytracer` runs without arguments.
const DEFAULT_SCENE: &str = include_str!("../scenes/default.txt");
const DEFAULT_SCENE_NAME: &str = "<built-in default scene>";

pub enum Failure {
    /// The user's input (arguments, scene file) is wrong: exit code 2.
    BadInput(anyhow::Error),
    /// A render stopped by SIGINT or SIGTERM, which wrote what it had: exit code 130 (as a
    /// shell reports a process ended by Ctrl-C), the message says where and how to go on.
    Interrupted(String),
    /// Anything else (an output file cannot be written): exit code 1.
    Other(anyhow::Error),
}

type Result<T> = std::result::Result<T, Failure>;

fn bad(e: impl Into<anyhow::Error>) -> Failure {
    Failure::BadInput(e.into())
}

fn other(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Other(e.into())
}

#[derive(Parser)]
#[command(name = "raytracer", version, about = "Renders scenes exported from Blender", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to an image (.png, .ppm, .jpg, .exr).
    Render(Box<RenderArgs>),
    /// Print what a scene contains.
    Info {
        scene: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Compare two images: FLIP (mean, LDR), PSNR and SSIM. The reference is resized to
    /// the test image's size when they differ.
    Compare {
        reference: PathBuf,
        test: PathBuf,
        /// Write the FLIP error map as a heat map image.
        #[arg(long)]
        diff: Option<PathBuf>,
        /// Resize both images to this width first (keeping the aspect ratio).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
        width: Option<u32>,
    },
    /// Encode a linear EXR (a render's `.exr` output) for display with any view transform,
    /// look and display of Blender's, as Blender saves a render: no re-render needed.
    Encode(EncodeArgs),
    /// Combine the parts of one render (its regions and sample ranges, the EXRs `render -o
    /// PART.exr --region ... --samples ...` wrote) into the whole: checked to be one
    /// scene with one set of settings, regions tiling the frame, sample ranges apart; each
    /// pixel the parts' mean weighted by their samples. The view transform, exposure,
    /// dither and denoising are applied only to the whole, as the render would have.
    Merge(MergeArgs),
    /// Print, as JSON, the parts a render splits into for several machines: a grid of
    /// regions times ranges of samples, for each frame, with the `render` arguments of each
    /// (what a farm driver hands out; `merge` puts each frame back together).
    Plan(PlanArgs),
    /// Cast the rays listed in a file and print the hits as JSON lines.
    Probe {
        scene: PathBuf,
        /// Text file with one ray per line: `ox oy oz dx dy dz [time]` (`#` starts a comment);
        /// `time` in [0, 1) is the shutter time for moving objects (default 0).
        #[arg(long)]
        rays: PathBuf,
        #[arg(long, value_parser = parse_accel, default_value = "bvh")]
        accel: AccelKind,
    },
}

#[derive(Args)]
struct EncodeArgs {
    /// A linear (scene-referred) OpenEXR image.
    input: PathBuf,
    /// The display image to write (.png, .jpg, .ppm).
    #[arg(short, long)]
    output: PathBuf,
    /// View transform, as `render --view` (default AgX).
    #[arg(long, default_value = "AgX")]
    view: String,
    /// Look ("None": none).
    #[arg(long)]
    look: Option<String>,
    /// Display device (default sRGB).
    #[arg(long)]
    display: Option<String>,
    /// Exposure in stops, before the view transform.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    exposure: f32,
    /// Display gamma, after it.
    #[arg(long, default_value_t = 1.0)]
    gamma: f32,
    /// Dither intensity (Blender's default is 1; 0 = off).
    #[arg(long, value_parser = parse_dither, default_value_t = 0.0)]
    dither: f32,
}

#[derive(Args)]
struct MergeArgs {
    /// The whole render: .exr (linear, laid out as the parts), or .png, .jpg, .ppm (through
    /// the view the parts recorded).
    output: PathBuf,
    /// The parts, EXRs written by `raytracer render`.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// Denoise the whole (default: as the scene asks; the parts need the guide passes,
    /// `render --passes`).
    #[arg(long, overrides_with = "no_denoise")]
    denoise: bool,
    /// Do not denoise, whatever the scene asks.
    #[arg(long, overrides_with = "denoise")]
    no_denoise: bool,
    /// Write PPM as ASCII (P3) instead of binary (P6).
    #[arg(long)]
    ppm_ascii: bool,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Args)]
struct PlanArgs {
    /// Scene file; with --frames, a name with a run of `#` for the frame number.
    scene: PathBuf,
    /// Regions: COLUMNSxROWS of the frame (default 1x1, the whole frame).
    #[arg(long, value_parser = parse_tiles, default_value = "1x1")]
    tiles: (u32, u32),
    /// Ranges of the sample sequence each region is split into (default 1).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..), default_value_t = 1)]
    sample_parts: u32,
    /// Frames, as `render --frames`; the first frame's scene gives the frame size and samples.
    #[arg(long, value_parser = parse_frames)]
    frames: Option<FrameList>,
    /// As `render`: they change the frame size and samples the parts are cut from.
    #[command(flatten)]
    frame: FrameArgs,
}

/// The options that decide a render's frame and samples, which `render` and `plan` share.
#[derive(Args, Clone)]
struct FrameArgs {
    /// Override the camera's resolution, e.g. 960x540.
    #[arg(long, value_parser = parse_resolution)]
    resolution: Option<(u32, u32)>,
    /// Samples per pixel (default: the path tracer takes the scene's Render > Samples, the
    /// other integrators 1).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    spp: Option<u32>,
    /// Integrator: whitted, path or normals (default: the scene's `integrator`, else whitted).
    #[arg(long, value_parser = parse_integrator)]
    integrator: Option<IntegratorKind>,
    /// Camera name (default: the first camera).
    #[arg(long)]
    camera: Option<String>,
}

impl FrameArgs {
    /// The render options they set (`--integrator`, else the scene's `integrator`, else
    /// Whitted), every other one its default.
    fn options(&self, scene: &SettingsDesc) -> RenderOptions {
        let named = scene.integrator.as_deref().and_then(|name| name.parse().ok());
        RenderOptions {
            integrator: self.integrator.or(named).unwrap_or(IntegratorKind::Whitted),
            camera: self.camera.clone(),
            resolution: self.resolution,
            spp: self.spp,
            ..RenderOptions::default()
        }
    }

    /// The `render` arguments that say the same, for the parts of a plan.
    fn args(&self) -> Vec<String> {
        let mut out = Vec::new();
        let mut pass = |flag: &str, value: Option<String>| {
            if let Some(v) = value {
                out.extend([flag.to_string(), v]);
            }
        };
        pass("--integrator", self.integrator.map(|i| format!("{i:?}").to_lowercase()));
        pass("--spp", self.spp.map(|n| n.to_string()));
        pass("--resolution", self.resolution.map(|(w, h)| format!("{w}x{h}")));
        pass("--camera", self.camera.clone());
        out
    }
}

fn parse_tiles(s: &str) -> std::result::Result<(u32, u32), String> {
    let bad = || format!("expected COLUMNSxROWS (whole numbers from 1), found `{s}`");
    let (c, r) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    match (c.trim().parse::<u32>(), r.trim().parse::<u32>()) {
        (Ok(c), Ok(r)) if c > 0 && r > 0 => Ok((c, r)),
        _ => Err(bad()),
    }
}

/// `raytracer` with no subcommand: `render` with every default.
#[derive(Parser)]
struct DefaultRender {
    #[command(flatten)]
    args: RenderArgs,
}

#[derive(Args, Clone)]
struct RenderArgs {
    /// Scene file; the built-in default scene when absent. With --frames, a name with a run
    /// of `#` that each frame's number replaces (zero-padded to the run's length).
    scene: Option<PathBuf>,
    /// Output image; the format follows the extension.
    #[arg(short, long, default_value = "render.png")]
    output: PathBuf,
    #[command(flatten)]
    frame: FrameArgs,
    /// View transform: agx, standard, raw, gamma (the report's 2.2 power), or any other
    /// view of Blender's config ("Filmic", "Khronos PBR Neutral", "False Color", ...).
    /// Default: the scene's, else AgX (Blender's default).
    #[arg(long)]
    view: Option<String>,
    /// Look, as Blender names it ("AgX - Punchy", "Medium High Contrast"; "None": none).
    /// Default: the scene's.
    #[arg(long)]
    look: Option<String>,
    /// Display device ("sRGB", "Display P3", "Rec.1886", ...). Default: the scene's, else sRGB.
    #[arg(long)]
    display: Option<String>,
    /// Exposure in stops, applied before the view transform (default: the scene's).
    #[arg(long, allow_negative_numbers = true)]
    exposure: Option<f32>,
    /// Dither intensity for 8-bit output, as Blender's `dither_intensity`: noise of up to
    /// ±0.84 levels times this before rounding; 0 = off (default: the scene's, else 1,
    /// Blender's default).
    #[arg(long, value_parser = parse_dither)]
    dither: Option<f32>,
    /// Acceleration structure: bvh (SAH), median (the report's median split) or none.
    #[arg(long, value_parser = parse_accel, default_value = "bvh")]
    accel: AccelKind,
    /// Worker threads (default: the scene's `threads`, else all cores). The image does not
    /// depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    threads: Option<u32>,
    /// Seed of the sample streams (default: the scene's Cycles seed, changing with the frame
    /// when the scene animates it; else 0).
    #[arg(long)]
    seed: Option<u64>,
    /// Leave the world out of what the camera sees and write alpha (Film > Transparent);
    /// the default is the scene's setting.
    #[arg(long)]
    transparent: bool,
    /// Render only the pixels x0,y0,x1,y1 (full-resolution pixel bounds, rows from the top;
    /// default: the scene's render region, if it has one).
    #[arg(long, value_parser = parse_region)]
    region: Option<PixelRegion>,
    /// Write only the region (Blender's "Crop to Render Region"; default: the scene's).
    #[arg(long)]
    crop: bool,
    /// Maximum recursion depth of secondary rays.
    #[arg(long, default_value_t = 5)]
    max_depth: u32,
    /// Whitted: reflected and refracted rays of less weight in their pixel than this go on
    /// by Russian roulette (default 1/255, one display step; 0 traces every ray down to
    /// --max-depth).
    #[arg(long, value_parser = parse_min_weight)]
    min_weight: Option<f32>,
    /// Print render statistics on stderr.
    #[arg(long)]
    stats: bool,
    /// Write render statistics as JSON.
    #[arg(long)]
    stats_json: Option<PathBuf>,
    /// Write PPM as ASCII (P3) instead of binary (P6).
    #[arg(long)]
    ppm_ascii: bool,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
    /// Path tracer: stop adding samples after this many seconds (at most --spp; default:
    /// the scene's Cycles time limit, if any).
    #[arg(long)]
    time_limit: Option<f64>,
    /// Path tracer: override the scene's total bounce limit.
    #[arg(long)]
    max_bounces: Option<u32>,
    #[arg(long)]
    diffuse_bounces: Option<u32>,
    #[arg(long)]
    glossy_bounces: Option<u32>,
    #[arg(long)]
    transmission_bounces: Option<u32>,
    /// Path tracer: denoise with Intel Open Image Denoise as Cycles does, guided by albedo
    /// and normal passes (default: the scene's Render > Denoise; an error in a build
    /// without the denoiser).
    #[arg(long, overrides_with = "no_denoise")]
    denoise: bool,
    /// Do not denoise, whatever the scene says.
    #[arg(long, overrides_with = "denoise")]
    no_denoise: bool,
    /// Path tracer: sample adaptively as Cycles does (pixels stop once their error is below
    /// the scene's Noise Threshold; default: the scene's setting).
    #[arg(long, overrides_with = "no_adaptive")]
    adaptive: bool,
    /// Take every sample in every pixel, whatever the scene says.
    #[arg(long, overrides_with = "adaptive")]
    no_adaptive: bool,
    /// Path tracer: write the passes besides the colour into the EXR output, named as in
    /// Blender's multilayer EXRs (Combined, Noisy Image, Denoising Albedo, Denoising
    /// Normal, Depth, Normal, Object Index). Needs `-o NAME.exr`.
    #[arg(long)]
    passes: bool,
    /// Write the EXR output as a Blender multilayer EXR of this view layer
    /// (`NAME.Combined.R`, ..., with --passes the passes too), the layout Blender's render
    /// results load (default with --passes: `ViewLayer`).
    #[arg(long)]
    layer: Option<String>,
    /// Write the image so far to this EXR (atomically, laid out as the output) after each
    /// pass, at most every --preview-interval seconds: for a program that shows the render
    /// as it refines. The samples are then taken in passes of doubling size.
    #[arg(long)]
    preview: Option<PathBuf>,
    /// Go on with the render that was interrupted (Ctrl-C, SIGTERM) into this EXR, with the
    /// same scene and arguments: the samples it had are kept, the others taken as the
    /// uninterrupted render would have.
    #[arg(long, conflicts_with = "frames")]
    resume: Option<PathBuf>,
    #[arg(long, default_value_t = 1.0, value_parser = parse_seconds)]
    preview_interval: f64,
    /// Take only samples A..B (from 0, B excluded) of the --spp N render, e.g. 0..32 and
    /// 32..64 of 64 (Cycles' sample subset): the sample sequence is the N-sample render's,
    /// so the parts' means, weighted by their sample counts, make the whole render. EXR
    /// output records the samples in its header (`raytracer/samples`, `first_sample`, `spp`).
    #[arg(long, value_parser = parse_sample_range)]
    samples: Option<[u32; 2]>,
    /// Render these frames, one scene file each: a list of frames and ranges, e.g.
    /// `1-5,8,10-20`; the scene and the output name a `####` that the frame's number
    /// replaces, as Blender names animation frames.
    #[arg(long, value_parser = parse_frames)]
    frames: Option<FrameList>,
    /// Report progress on stderr as lines for a program that drives the renderer:
    /// `progress DONE TOTAL` (pixel samples, at most ten lines a second) and `preview
    /// SAMPLES` after each --preview write.
    #[arg(long)]
    progress_lines: bool,
}

/// The frames of `--frames`, in the order given.
#[derive(Clone, Debug)]
struct FrameList(Vec<i32>);

fn parse_frames(s: &str) -> std::result::Result<FrameList, String> {
    let mut frames = Vec::new();
    for part in s.split(',') {
        let bad = || format!("expected frames like 1-5,8 (whole numbers, ranges low-high), found `{part}`");
        let (a, b) = match part.trim().split_once('-').filter(|(a, _)| !a.is_empty()) {
            Some((a, b)) => (a.trim().parse::<i32>(), b.trim().parse::<i32>()),
            None => (part.trim().parse::<i32>(), part.trim().parse::<i32>()),
        };
        match (a, b) {
            (Ok(a), Ok(b)) if a <= b => frames.extend(a..=b),
            _ => return Err(bad()),
        }
    }
    Ok(FrameList(frames))
}

/// `path` with its last run of `#` replaced by `frame`, zero-padded to the run's length (as
/// Blender names frames); None when it has no `#`.
fn frame_path(path: &Path, frame: i32) -> Option<PathBuf> {
    let text = path.to_str()?;
    let end = text.rfind('#')? + 1;
    let start = text[..end].trim_end_matches('#').len();
    let width = end - start;
    let number = if frame < 0 {
        format!("-{:0width$}", -frame, width = width.saturating_sub(1))
    } else {
        format!("{frame:0width$}")
    };
    Some(PathBuf::from(format!("{}{number}{}", &text[..start], &text[end..])))
}

/// `--frames`: each frame's scene rendered to its own output, in order; the first failure
/// stops the list (its message names the frame's files).
fn render_frames(args: RenderArgs, frames: &[i32]) -> Result<()> {
    let pattern = |p: Option<&Path>, what: &str| {
        p.filter(|p| frame_path(p, 0).is_some()).map(Path::to_path_buf).ok_or_else(|| {
            bad(anyhow!(
                "--frames renders one scene per frame: give the {what} a run of # for the frame number (scene_####.txt, out_####.png), found {}",
                p.map_or("the default scene".into(), |p| p.display().to_string())
            ))
        })
    };
    let scene = pattern(args.scene.as_deref(), "scene")?;
    let output = pattern(Some(&args.output), "output")?;
    for &frame in frames {
        let mut one = args.clone();
        one.frames = None;
        one.scene = frame_path(&scene, frame);
        one.output = frame_path(&output, frame).unwrap_or_default();
        render_command(one)?;
    }
    Ok(())
}

fn parse_sample_range(s: &str) -> std::result::Result<[u32; 2], String> {
    let bad = || format!("expected samples A..B (whole numbers, A below B), found `{s}`");
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    match (a.trim().parse::<u32>(), b.trim().parse::<u32>()) {
        (Ok(a), Ok(b)) if a < b => Ok([a, b]),
        _ => Err(bad()),
    }
}

fn parse_seconds(s: &str) -> std::result::Result<f64, String> {
    s.parse::<f64>()
        .ok()
        .filter(|t| t.is_finite() && *t >= 0.0)
        .ok_or_else(|| format!("expected seconds (0 or more), found `{s}`"))
}

fn parse_resolution(s: &str) -> std::result::Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, found `{s}`"))?;
    let num = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| (1..=65536).contains(&n))
            .ok_or_else(|| format!("expected a size from 1 to 65536, found `{v}`"))
    };
    Ok((num(w)?, num(h)?))
}

fn parse_region(s: &str) -> std::result::Result<PixelRegion, String> {
    let v: Vec<u32> = s
        .split(',')
        .map(|t| t.trim().parse::<u32>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("expected x0,y0,x1,y1 (whole pixels), found `{s}`"))?;
    match *v.as_slice() {
        [x0, y0, x1, y1] if x1 > x0 && y1 > y0 => Ok(PixelRegion { x0, y0, x1, y1 }),
        [_, _, _, _] => Err(format!(
            "the region `{s}` is empty (x1 must exceed x0, y1 must exceed y0)"
        )),
        _ => Err(format!("expected x0,y0,x1,y1 (four whole pixels), found `{s}`")),
    }
}

fn parse_min_weight(s: &str) -> std::result::Result<f32, String> {
    s.parse::<f32>()
        .ok()
        .filter(|w| (0.0..=1.0).contains(w))
        .ok_or_else(|| format!("expected a weight from 0 to 1, found `{s}`"))
}

fn parse_dither(s: &str) -> std::result::Result<f32, String> {
    s.parse::<f32>()
        .ok()
        .filter(|d| d.is_finite() && *d >= 0.0)
        .ok_or_else(|| format!("expected a dither intensity of 0 or more, found `{s}`"))
}

fn parse_integrator(s: &str) -> std::result::Result<IntegratorKind, String> {
    s.parse()
}

fn parse_accel(s: &str) -> std::result::Result<AccelKind, String> {
    match s {
        "bvh" | "sah" => Ok(AccelKind::Bvh(SplitMethod::Sah)),
        "median" => Ok(AccelKind::Bvh(SplitMethod::Median)),
        "none" => Ok(AccelKind::BruteForce),
        _ => Err(format!(
            "unknown acceleration structure `{s}` (expected bvh, median or none)"
        )),
    }
}

pub fn run() -> Result<()> {
    let cli = Cli::try_parse().map_err(|e| {
        // --help and --version are not failures.
        if !e.use_stderr() {
            let _ = e.print();
            std::process::exit(0);
        }
        bad(anyhow!(e.to_string().trim_end().to_string()))
    })?;
    match cli.command {
        None => render_command(DefaultRender::parse_from(["raytracer"]).args),
        Some(Command::Render(args)) => render_command(*args),
        Some(Command::Info { scene, json }) => info_command(&scene, json),
        Some(Command::Probe { scene, rays, accel }) => probe_command(&scene, &rays, accel),
        Some(Command::Compare {
            reference,
            test,
            diff,
            width,
        }) => compare_command(&reference, &test, diff.as_deref(), width),
        Some(Command::Encode(args)) => encode_command(&args),
        Some(Command::Merge(args)) => merge_command(&args),
        Some(Command::Plan(args)) => plan_command(&args),
    }
}

fn encode_command(args: &EncodeArgs) -> Result<()> {
    let format = Format::from_path(&args.output, false).map_err(bad)?;
    if matches!(format, Format::Exr) {
        return Err(bad(anyhow!(
            "{}: encode writes display images (.png, .jpg, .ppm), not EXR",
            args.output.display()
        )));
    }
    if args.gamma.is_nan() || args.gamma <= 0.0 {
        return Err(bad(anyhow!("--gamma must be positive, found {}", args.gamma)));
    }
    image_io::check_writable(&args.output).map_err(bad)?;
    let view = select_view(args.display.as_deref(), &args.view, args.look.as_deref(), None).map_err(bad)?;
    let (w, h, pixels) = image_io::read_exr(&args.input).map_err(bad)?;
    let display = Display::new(view)
        .with_exposure(args.exposure)
        .with_gamma(args.gamma)
        .with_dither(args.dither);
    let img = display.encode_image(&pixels, w, h);
    image_io::write_rgb8(&args.output, &img, format).map_err(other)
}

fn plan_command(args: &PlanArgs) -> Result<()> {
    use raytracer::plan::{plan, Split};
    let frames: Vec<Option<i32>> = match &args.frames {
        Some(FrameList(f)) => f.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    let scene_of = |frame: Option<i32>| match frame {
        Some(f) => frame_path(&args.scene, f).ok_or_else(|| {
            bad(anyhow!(
                "--frames plans one scene per frame: give the scene a run of # for the frame number, found {}",
                args.scene.display()
            ))
        }),
        None => Ok(args.scene.clone()),
    };
    let first = scene_of(frames[0])?;
    let parsed = load(Some(&first), true)?;
    let options = args.frame.options(&parsed.desc.settings);
    let (width, height, spp) = raytracer::job::frame_and_samples(&parsed.desc, &options).map_err(job_failure)?;
    let split = Split {
        columns: args.tiles.0,
        rows: args.tiles.1,
        sample_parts: args.sample_parts,
    };
    let parts = plan(width, height, spp, split).map_err(bad)?;
    let common = part_options(args, &parsed.desc.settings, options.integrator);
    let mut tasks = Vec::new();
    for &frame in &frames {
        let scene = scene_of(frame)?;
        for (index, part) in parts.iter().enumerate() {
            let stem = frame.map_or(String::new(), |f| format!("frame{f:04}_"));
            let render_args = [common.clone(), part.args()].concat();
            tasks.push(serde_json::json!({
                "frame": frame,
                "scene": scene.display().to_string(),
                "region": part.region.map(|r| [r.x0, r.y0, r.x1, r.y1]),
                "samples": part.samples,
                "args": render_args,
                "part": format!("{stem}part{index:04}.exr"),
            }));
        }
    }
    let out = serde_json::json!({
        "width": width,
        "height": height,
        "spp": spp,
        "integrator": format!("{:?}", options.integrator).to_lowercase(),
        "frames": frames,
        "parts_per_frame": parts.len(),
        "tasks": tasks,
    });
    say(&serde_json::to_string_pretty(&out).map_err(other)?)
}

/// The `render` arguments every part of a planned job shares: the options `plan` was given
/// (they change the render, not only its split), and the denoiser kept for the whole (`merge`
/// denoises; a part is never denoised alone) with the guide passes it will need.
fn part_options(args: &PlanArgs, scene: &SettingsDesc, integrator: IntegratorKind) -> Vec<String> {
    let mut out = args.frame.args();
    if integrator == IntegratorKind::Path && scene.denoising.enabled {
        out.push("--no-denoise".into());
        if scene.denoising.guides != raytracer::scene::desc::DenoiseGuides::None {
            out.push("--passes".into());
        }
    }
    out
}

fn merge_command(args: &MergeArgs) -> Result<()> {
    use raytracer::film::{denoise, merge, part};
    let format = Format::from_path(&args.output, args.ppm_ascii).map_err(bad)?;
    image_io::check_writable(&args.output).map_err(bad)?;
    let parts = args
        .parts
        .iter()
        .map(|p| part::read_part(p).map(|part| (p.clone(), part)))
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(bad)?;
    let merged = merge::merge(&parts).map_err(bad)?;
    let mut film = merged.to_film().ok_or_else(|| {
        bad(anyhow!(
            "{}: the parts have no colour channels (R, G, B or LAYER.Combined.R, ...)",
            args.parts[0].display()
        ))
    })?;
    let mut stamp = merged.stamp.clone();
    let scene = stamp.denoise.filter(|d| d.enabled);
    let wanted = !args.no_denoise && (args.denoise || scene.is_some());
    if wanted && !denoise::AVAILABLE {
        let e = denoise::DenoiseError::NotBuilt;
        if args.denoise {
            return Err(bad(e));
        }
        if !args.quiet {
            eprintln!("warning: the scene asks for denoising, and {e}");
        }
    } else if wanted {
        let settings = stamp.denoise.unwrap_or_default();
        if film.passes.is_none() && settings.guides != raytracer::scene::desc::DenoiseGuides::None {
            return Err(bad(anyhow!(
                "{}: denoising needs the albedo and normal passes: render the parts with --passes (or merge with --no-denoise)",
                args.parts[0].display()
            )));
        }
        if film.passes.is_some() {
            film.noisy = Some(film.pixels.clone());
        }
        denoise::denoise(&mut film, &settings).map_err(other)?;
        stamp.denoised = true;
    }
    let display = match &stamp.display {
        Some(d) => d.compile().map_err(bad)?,
        None => Display::default(),
    };
    match format {
        Format::Exr => {
            let layout = ExrLayout {
                layer: merged.layer(),
                window: None,
                stamp: Some(&stamp),
            };
            image_io::write_film_exr(&args.output, &film, &layout)
        }
        _ => write_picture(&args.output, &film, &display, format),
    }
    .map_err(other)?;
    if !args.quiet {
        let samples = stamp.samples.map_or(0, |s| s.taken);
        eprintln!(
            "wrote {} ({}x{}, {samples} spp, {} parts)",
            args.output.display(),
            film.width,
            film.height,
            parts.len()
        );
    }
    Ok(())
}

/// Loads a scene file (or the built-in one) and prints its warnings unless `quiet`.
fn load(path: Option<&Path>, quiet: bool) -> Result<Parsed> {
    Ok(load_with_bytes(path, quiet)?.0)
}

/// [`load`], with the scene file's bytes (the built-in scene's without one), which the
/// render's fingerprint hashes: the file is read once.
fn load_with_bytes(path: Option<&Path>, quiet: bool) -> Result<(Parsed, Vec<u8>)> {
    let report = |e: scene::SceneError| bad(anyhow!(e.all().map(|e| e.to_string()).collect::<Vec<_>>().join("\n")));
    let (parsed, bytes) = match path {
        Some(p) => {
            let bytes = scene::read(p).map_err(report)?;
            (scene::parse_bytes(&bytes, p).map_err(report)?, bytes)
        }
        None => {
            let parsed = scene::parse_str(DEFAULT_SCENE, Path::new(DEFAULT_SCENE_NAME)).map_err(report)?;
            (parsed, DEFAULT_SCENE.as_bytes().to_vec())
        }
    };
    if !quiet {
        for w in &parsed.warnings {
            eprintln!("{w}");
        }
    }
    Ok((parsed, bytes))
}

impl RenderArgs {
    /// The flags as the library's render options; what they leave out comes from the
    /// scene's settings where it has them.
    fn options(&self, scene: &SettingsDesc) -> RenderOptions {
        RenderOptions {
            accel: self.accel,
            seed: self.seed,
            time_limit: self.time_limit.map(Duration::from_secs_f64),
            samples: self.samples,
            max_depth: self.max_depth,
            min_weight: self.min_weight,
            bounces: Bounces {
                max: self.max_bounces,
                diffuse: self.diffuse_bounces,
                glossy: self.glossy_bounces,
                transmission: self.transmission_bounces,
            },
            transparent: self.transparent,
            region: self.region,
            crop: self.crop,
            threads: self
                .threads
                .or((scene.threads > 0).then_some(scene.threads))
                .map(|t| t as usize),
            view: self.view.clone(),
            look: self.look.clone(),
            display: self.display.clone(),
            exposure: self.exposure,
            dither: self.dither,
            passes: self.passes,
            adaptive: match (self.adaptive, self.no_adaptive) {
                (true, _) => Some(true),
                (_, true) => Some(false),
                _ => None,
            },
            denoise: match (self.denoise, self.no_denoise) {
                (true, _) => Some(true),
                (_, true) => Some(false),
                _ => None,
            },
            ..self.frame.options(scene)
        }
    }
}

/// A job's errors are the user's input, but for threads that cannot start.
fn job_failure(e: JobError) -> Failure {
    match e {
        JobError::Threads { .. } => other(e),
        e => bad(e),
    }
}

/// The output formats the flags ask for, and the outputs they name writable (refused
/// before the render, not after it).
fn check_outputs(args: &RenderArgs) -> Result<Format> {
    let format = Format::from_path(&args.output, args.ppm_ascii).map_err(bad)?;
    let preview_format = args
        .preview
        .as_deref()
        .map(|p| Format::from_path(p, false))
        .transpose()
        .map_err(bad)?;
    if preview_format.is_some_and(|f| f != Format::Exr) || (args.layer.is_some() && format != Format::Exr) {
        return Err(bad(anyhow::anyhow!(
            "--preview and --layer write EXR: give NAME.exr (found {})",
            args.preview
                .as_ref()
                .filter(|_| preview_format != Some(Format::Exr))
                .unwrap_or(&args.output)
                .display()
        )));
    }
    for path in std::iter::once(&args.output)
        .chain(&args.stats_json)
        .chain(&args.preview)
    {
        image_io::check_writable(path).map_err(bad)?;
    }
    Ok(format)
}

/// `--passes` needs the path tracer (the passes are its) and an EXR to hold them.
fn check_passes(args: &RenderArgs, format: Format, options: &RenderOptions) -> Result<()> {
    if args.passes && (format != Format::Exr || options.integrator != IntegratorKind::Path) {
        return Err(bad(anyhow::anyhow!(
            "--passes writes the path tracer's passes into an EXR: give --integrator path and -o NAME.exr (found {})",
            args.output.display()
        )));
    }
    Ok(())
}

fn render_command(args: RenderArgs) -> Result<()> {
    if let Some(FrameList(frames)) = args.frames.clone() {
        return render_frames(args, &frames);
    }
    let format = check_outputs(&args)?;
    let (parsed, scene_file) = load_with_bytes(args.scene.as_deref(), args.quiet)?;
    let options = args.options(&parsed.desc.settings);
    check_passes(&args, format, &options)?;
    let job = RenderJob::new(&parsed.desc, options).map_err(job_failure)?;
    // A linear EXR carries the view's names, not the view: a farm's workers need no OCIO
    // config (`merge` applies the view to the whole).
    let display = match format {
        Format::Exr => Display::default(),
        _ => job.display().map_err(job_failure)?,
    };
    print_warnings(&args, &job);
    let shown = Progress::new(&args, job.total_samples());
    let progress = |done: u64| shown.report(done);
    let layer = args.layer.as_deref().or(args.passes.then_some("ViewLayer"));
    let linear = LinearOutput {
        job: &job,
        layer,
        scene_file: &scene_file,
    };
    let previews = args.preview.as_deref().map(|path| Previews {
        path,
        output: &linear,
        args: &args,
        every: Throttle::new(Duration::from_secs_f64(args.preview_interval)),
    });
    let preview = |film: &Film, samples: u32| {
        if let Some(p) = &previews {
            p.write(film, samples);
        }
    };
    let watch = previews.is_some().then_some(&preview as Preview);
    let from = args
        .resume
        .as_deref()
        .map(|p| resume_from(p, &job, &scene_file))
        .transpose()?;
    let rendered = job
        .resume(&progress, watch, Some(stop_on_signals()), from)
        .map_err(job_failure)?;
    shown.finish();
    if rendered.report.interrupted {
        let output = Interrupted {
            args: &args,
            job: &job,
            scene_file: &scene_file,
            format,
            display: &display,
        };
        return output.write(&rendered, previews.as_ref());
    }
    let Rendered { film, report, .. } = rendered;
    let encode_start = std::time::Instant::now();
    match format {
        Format::Exr => linear.write(&args.output, &film, report.samples),
        _ => write_picture(&args.output, &film, &display, format),
    }
    .map_err(other)?;
    let encode = encode_start.elapsed();
    write_statistics(&args, &job, &report, encode)?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({}x{}, {} spp) in {:.0} ms",
            args.output.display(),
            job.camera.width,
            job.camera.height,
            report.samples,
            (report.render_time + encode).as_secs_f64() * 1e3
        );
    }
    Ok(())
}

fn print_warnings(args: &RenderArgs, job: &RenderJob) {
    if !args.quiet {
        for w in job.warnings() {
            eprintln!("warning: {}: {w}", job.scene.source.display());
        }
    }
}

/// A render's progress on stderr: a bar on a terminal, or `--progress-lines` for programs.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    lines: Option<ProgressLines>,
}

impl Progress {
    fn new(args: &RenderArgs, total: u64) -> Self {
        let terminal = !args.quiet && !args.progress_lines && std::io::stderr().is_terminal();
        Progress {
            bar: terminal.then(|| progress_bar(total)),
            lines: args.progress_lines.then(|| ProgressLines::new(total)),
        }
    }

    fn report(&self, done: u64) {
        if let Some(b) = &self.bar {
            b.set_position(done);
        }
        if let Some(l) = &self.lines {
            l.report(done);
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
        if let Some(l) = &self.lines {
            l.finish();
        }
    }
}

/// SIGINT and SIGTERM stop the render (see [`Interrupted`]); a second one ends the process
/// at once (outputs are written atomically: nothing torn is left).
fn stop_on_signals() -> &'static AtomicBool {
    static STOP: AtomicBool = AtomicBool::new(false);
    static HANDLER: std::sync::Once = std::sync::Once::new();
    HANDLER.call_once(|| {
        let installed = ctrlc::set_handler(|| {
            if STOP.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
        if let Err(e) = installed {
            eprintln!("warning: Ctrl-C will not keep the render's work: {e}");
        }
    });
    &STOP
}

/// `--resume`: the interrupted render of this job that `path` holds.
fn resume_from(path: &Path, job: &RenderJob, scene_file: &[u8]) -> Result<raytracer::render::Resume> {
    let (stamp, resume) = raytracer::film::unfinished::read_unfinished(path).map_err(bad)?;
    let here = job.stamp(scene_file, 0);
    let differs = |what: &str, found: String, expected: String| {
        bad(anyhow!(
            "{}: {what} is {found}, this render's is {expected}: resume with the scene and arguments of the interrupted render",
            path.display()
        ))
    };
    if stamp.scene != here.scene {
        let fp = |s: Option<String>| s.unwrap_or_else(|| "missing".into());
        return Err(differs("the scene's fingerprint", fp(stamp.scene), fp(here.scene)));
    }
    let run =
        |s: Option<image_io::SampleCount>| s.map_or("missing".into(), |s| format!("{} from sample {}", s.spp, s.first));
    if stamp.samples.map(|s| (s.spp, s.first)) != here.samples.map(|s| (s.spp, s.first)) {
        return Err(differs("the samples per pixel", run(stamp.samples), run(here.samples)));
    }
    let size = (resume.film.width, resume.film.height);
    if size != (job.camera.width, job.camera.height) {
        let wh = |(w, h): (u32, u32)| format!("{w}x{h}");
        return Err(differs(
            "the frame",
            wh(size),
            wh((job.camera.width, job.camera.height)),
        ));
    }
    Ok(resume)
}

/// What an interrupted render writes: the file to resume from (the output itself when it
/// is an EXR, else NAME.resume.exr beside it), the picture of what it has in the output's
/// format, and the preview if asked.
struct Interrupted<'a> {
    args: &'a RenderArgs,
    job: &'a RenderJob,
    scene_file: &'a [u8],
    format: Format,
    display: &'a Display,
}

impl Interrupted<'_> {
    fn write(&self, rendered: &Rendered, previews: Option<&Previews>) -> Result<()> {
        let Rendered { film, report, stopped } = rendered;
        let out = &self.args.output;
        let resume = match self.format {
            Format::Exr => out.clone(),
            _ => out.with_extension("resume.exr"),
        };
        let stamp = self.job.stamp(self.scene_file, report.samples);
        let stopped = stopped
            .as_ref()
            .ok_or_else(|| other(anyhow!("an interrupted render says where it stopped")))?;
        raytracer::film::unfinished::write_unfinished(&resume, film, stopped, &stamp).map_err(other)?;
        if self.format != Format::Exr {
            write_picture(out, film, self.display, self.format).map_err(other)?;
        }
        if let Some(p) = previews {
            p.write_now(film, report.samples);
        }
        let counts = film.samples.as_deref().unwrap_or_default();
        let (least, most) = (counts.iter().min(), counts.iter().max());
        let range = match (least, most) {
            (Some(a), Some(b)) if a != b => format!("{a} to {b}"),
            (Some(a), _) => a.to_string(),
            _ => report.samples.to_string(),
        };
        let wrote = match self.format {
            Format::Exr => resume.display().to_string(),
            _ => format!("{} and {}", out.display(), resume.display()),
        };
        Err(Failure::Interrupted(format!(
            "interrupted with {range} of {} samples per pixel: wrote {wrote}; go on with the same command and --resume {}",
            self.job.settings.sample_range().len(),
            resume.display()
        )))
    }
}

/// The film through `display` as an 8-bit picture: RGBA for a transparent film in a PNG.
fn write_picture(
    path: &Path,
    film: &Film,
    display: &Display,
    format: Format,
) -> std::result::Result<(), image_io::ImageIoError> {
    match (format, &film.alpha) {
        (Format::Png, Some(_)) => image_io::write_rgba8(path, &raytracer::film::encode_rgba(film, display)),
        _ => image_io::write_rgb8(path, &raytracer::film::encode(film, display), format),
    }
}

/// How a render's EXRs (the output and the previews) are written: Blender's multilayer
/// layout under `layer` (with the passes the film has), else plain RGB(A); a region of the
/// frame alone, placed by the data window; the render's stamp in the header.
struct LinearOutput<'a> {
    job: &'a RenderJob,
    layer: Option<&'a str>,
    /// The scene file's bytes, for the fingerprint.
    scene_file: &'a [u8],
}

impl LinearOutput<'_> {
    fn write(&self, path: &Path, film: &Film, taken: u32) -> std::result::Result<(), image_io::ImageIoError> {
        let stamp = self.job.stamp(self.scene_file, taken);
        let window = self.job.window();
        let region = window.and(self.job.settings.region);
        let cropped = region.map(|r| film.crop(r.x0, r.y0, r.width(), r.height()));
        let layout = ExrLayout {
            layer: self.layer,
            window,
            stamp: Some(&stamp),
        };
        image_io::write_film_exr(path, cropped.as_ref().unwrap_or(film), &layout)
    }
}

/// Lets something happen at most once every `every`, from any thread; the first time always.
struct Throttle {
    every: Duration,
    last: std::sync::Mutex<Option<std::time::Instant>>,
}

impl Throttle {
    fn new(every: Duration) -> Self {
        Throttle {
            every,
            last: std::sync::Mutex::new(None),
        }
    }

    /// Whether it may happen now (and then it counts as having happened).
    fn ready(&self) -> bool {
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        if last.is_some_and(|t| t.elapsed() < self.every) {
            return false;
        }
        *last = Some(std::time::Instant::now());
        true
    }
}

/// `--preview`: the image so far, written at most every `--preview-interval` seconds.
struct Previews<'a> {
    path: &'a Path,
    output: &'a LinearOutput<'a>,
    args: &'a RenderArgs,
    every: Throttle,
}

impl Previews<'_> {
    fn write(&self, film: &Film, samples: u32) {
        if self.every.ready() {
            self.write_now(film, samples);
        }
    }

    fn write_now(&self, film: &Film, samples: u32) {
        // A preview that cannot be written is not worth stopping the render for.
        match self.output.write(self.path, film, samples) {
            Ok(()) if self.args.progress_lines => eprintln!("preview {samples}"),
            Ok(()) => {}
            Err(e) if !self.args.quiet => eprintln!("warning: preview not written: {e}"),
            Err(_) => {}
        }
    }
}

/// `--progress-lines`: `progress DONE TOTAL` on stderr, at most ten lines a second and
/// always the last.
struct ProgressLines {
    total: u64,
    every: Throttle,
}

impl ProgressLines {
    fn new(total: u64) -> Self {
        let lines = Self {
            total,
            every: Throttle::new(Duration::from_millis(100)),
        };
        lines.every.ready(); // the first line, now
        eprintln!("progress 0 {total}");
        lines
    }

    fn report(&self, done: u64) {
        if self.every.ready() {
            eprintln!("progress {done} {}", self.total);
        }
    }

    fn finish(&self) {
        eprintln!("progress {} {}", self.total, self.total);
    }
}

/// The progress bar on a terminal, counted in pixel samples so that the rate reads as
/// samples/s.
fn progress_bar(total: u64) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::new(total);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {percent:>3}% {human_pos}/{human_len} samples, {rate}, {elapsed_precise}, eta {eta}",
        )
        .expect("static template")
        .with_key("rate", |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
            let _ = write!(w, "{:.2} Msamples/s", s.per_sec() / 1e6);
        }),
    );
    b
}

/// `--stats` (a table on stderr) and `--stats-json` (a file).
fn write_statistics(args: &RenderArgs, job: &RenderJob, report: &RenderReport, encode: Duration) -> Result<()> {
    if !args.stats && args.stats_json.is_none() {
        return Ok(());
    }
    let s = report.stats;
    let accel = job.scene.accel();
    let memory = accel.memory();
    let build_ms = accel.build_time.as_secs_f64() * 1e3;
    let render_ms = report.render_time.as_secs_f64() * 1e3;
    let per_ray = |v: u64| if s.rays > 0 { v as f64 / s.rays as f64 } else { 0.0 };
    let stats = serde_json::json!({
        "scene": args.scene.as_ref().map_or(DEFAULT_SCENE_NAME.to_string(), |p| p.display().to_string()),
        "width": job.camera.width,
        "height": job.camera.height,
        "spp": job.settings.spp,
        "samples_done": report.samples,
        "accel": format!("{:?}", args.accel),
        "primitives": accel.primitive_count(),
        "bvh_nodes": accel.bvh().map_or(0, |b| b.node_count()),
        "triangles": memory.triangles,
        "placed_triangles": memory.placed_triangles,
        "geometry_bytes": memory.geometry,
        "accel_bytes": memory.accel,
        "bytes_per_triangle": memory.bytes_per_triangle(),
        "rays": s.rays,
        "hits": s.hits,
        "intersection_tests": s.traversal.intersection_tests,
        "node_visits": s.traversal.node_visits,
        "tests_per_ray": per_ray(s.traversal.intersection_tests),
        "nodes_per_ray": per_ray(s.traversal.node_visits),
        "build_ms": build_ms,
        "render_ms": render_ms,
        "encode_ms": encode.as_secs_f64() * 1e3,
        "denoise_ms": report.denoise_time.map(|t| t.as_secs_f64() * 1e3),
        "mrays_per_s": if render_ms > 0.0 { s.rays as f64 / render_ms / 1e3 } else { 0.0 },
    });
    if args.stats {
        eprintln!("{:<20} {:>14}", "statistic", "value");
        for (k, v) in stats.as_object().expect("json object") {
            eprintln!("{k:<20} {v:>14}");
        }
    }
    if let Some(p) = &args.stats_json {
        let text = serde_json::to_string_pretty(&stats).map_err(other)?;
        image_io::write_atomically(p, |w| {
            w.write_all(text.as_bytes())
                .map_err(|error| image_io::ImageIoError::Io { path: p.clone(), error })
        })
        .map_err(other)?;
    }
    Ok(())
}

/// What `info` reports beyond [`unrendered_settings`]: a view that cannot be had (`render`
/// compiles the view itself and stops on that error instead).
fn not_rendered(scene: &Scene) -> Vec<String> {
    let s = &scene.settings;
    let mut out = unrendered_settings(scene, None, false);
    let view = s.view_transform.as_deref().unwrap_or("AgX");
    if let Err(e) = select_view(
        s.display_device.as_deref(),
        view,
        s.look.as_deref(),
        s.ocio_config.as_deref(),
    ) {
        out.push(format!("the view cannot be had: {e}"));
    }
    out
}

/// Prints a line on stdout. A closed pipe (`raytracer info … | head`) ends the output
/// quietly instead of panicking as `println!` would.
fn say(line: &str) -> Result<()> {
    match writeln!(std::io::stdout(), "{line}") {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        r => r.map_err(other),
    }
}

/// The exporter's warnings, which it writes as `# warning: …` comment lines after the
/// FORMAT line: what the Blender scene had that the file does not carry.
fn export_warnings(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines()
        .take_while(|l| l.starts_with('#') || l.starts_with("FORMAT") || l.trim().is_empty())
        .filter_map(|l| l.strip_prefix("# warning: "))
        .map(str::to_string)
        .collect()
}

/// The files the scene reads besides itself: where they were found, and where a copy of the
/// scene needs them (relative to the scene file; beside it, by name, for a file elsewhere,
/// where the renderer looks when the path as written is not there).
fn scene_files(scene: &Scene) -> Vec<serde_json::Value> {
    let dir = scene.source.parent().unwrap_or(Path::new(""));
    let dir = dir.canonicalize().unwrap_or(dir.to_path_buf());
    scene
        .files
        .iter()
        .map(|f| {
            let found = f.canonicalize().unwrap_or(f.clone());
            let relative = match found.strip_prefix(&dir) {
                Ok(r) => r.to_path_buf(),
                Err(_) => PathBuf::from(found.file_name().unwrap_or_default()),
            };
            serde_json::json!({"path": found.display().to_string(), "relative": relative.display().to_string()})
        })
        .collect()
}

fn info_command(path: &Path, json: bool) -> Result<()> {
    let parsed = load(Some(path), json)?;
    let scene = Scene::build(&parsed.desc, BuildOptions::default()).map_err(bad)?;
    let count = |kind: &str| scene.objects().iter().filter(|o| o.shape.kind_name() == kind).count();
    let not_rendered = not_rendered(&scene);
    let lost = export_warnings(path);
    let info = serde_json::json!({
        "cameras": scene.cameras.len(),
        "lights": scene.lights.len(),
        "spheres": count("sphere"),
        "cubes": count("cube"),
        "planes": count("plane"),
        "tori": count("torus"),
        "cylinders": count("cylinder"),
        "cones": count("cone"),
        "meshes": scene.meshes().len(),
        "triangles": scene.triangle_count(),
        "warnings": parsed.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        "not_rendered": not_rendered,
        "export_warnings": lost,
        "files": scene_files(&scene),
    });
    if json {
        say(&serde_json::to_string_pretty(&info).map_err(other)?)?;
    } else {
        for (k, v) in info.as_object().expect("json object") {
            if !matches!(k.as_str(), "warnings" | "not_rendered" | "export_warnings") {
                say(&format!("{k:<10} {v}"))?;
            }
        }
        for w in &not_rendered {
            say(&format!("not rendered: {w}"))?;
        }
        for w in &lost {
            say(&format!("lost in export: {w}"))?;
        }
        for c in &scene.cameras {
            say(&format!(
                "camera `{}`: {}x{}, {} mm lens",
                c.name, c.resolution.0, c.resolution.1, c.focal_mm
            ))?;
        }
    }
    Ok(())
}

fn compare_command(reference: &Path, test: &Path, diff: Option<&Path>, width: Option<u32>) -> Result<()> {
    use raytracer::metrics::{flip, flip_heatmap, psnr, ssim, RgbImage32, DEFAULT_PPD};
    let open = |p: &Path| image_io::read_rgb8(p).map(|i| RgbImage32::from_rgb8(&i)).map_err(bad);
    let (mut r, mut t) = (open(reference)?, open(test)?);
    if let Some(d) = diff {
        image_io::check_writable(d).map_err(bad)?;
    }
    if let Some(w) = width {
        let h = |img: &RgbImage32| ((img.height as f64 * w as f64 / img.width as f64).round() as u32).max(1);
        r = r.resize(w, h(&r));
        t = t.resize(w, h(&t));
    }
    if (r.width, r.height) != (t.width, t.height) {
        r = r.resize(t.width, t.height);
    }
    let f = flip(&r, &t, DEFAULT_PPD);
    say(&format!(
        "FLIP {:.4}\nPSNR {:.2} dB\nSSIM {:.4}",
        f.mean,
        psnr(&r, &t),
        ssim(&r, &t)
    ))?;
    if let Some(d) = diff {
        let format = Format::from_path(d, false).map_err(bad)?;
        image_io::write_rgb8(d, &flip_heatmap(&f.error_map, t.width, t.height), format).map_err(other)?;
    }
    Ok(())
}

fn probe_command(path: &Path, rays: &Path, accel: AccelKind) -> Result<()> {
    let parsed = load(Some(path), true)?;
    let scene = Scene::build(&parsed.desc, BuildOptions { accel }).map_err(bad)?;
    let file = std::fs::File::open(rays)
        .with_context(|| format!("{}: cannot open", rays.display()))
        .map_err(bad)?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut stats = Default::default();
    for (n, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line
            .with_context(|| format!("{}: cannot read", rays.display()))
            .map_err(bad)?;
        let text = line.split('#').next().unwrap_or("").trim();
        if text.is_empty() {
            continue;
        }
        let v: Vec<f32> = text
            .split_whitespace()
            .map(|t| t.parse::<f32>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| bad(anyhow!("{}:{}: {e}", rays.display(), n + 1)))?;
        if !(6..=7).contains(&v.len()) || v.iter().any(|x| !x.is_finite()) {
            return Err(bad(anyhow!(
                "{}:{}: expected 6 or 7 finite numbers `ox oy oz dx dy dz [time]`, found `{text}`",
                rays.display(),
                n + 1
            )));
        }
        let dir = Vec3::new(v[3], v[4], v[5]).normalize_or_zero();
        if dir == Vec3::ZERO {
            return Err(bad(anyhow!("{}:{}: the direction is zero", rays.display(), n + 1)));
        }
        let ray = Ray::new(Vec3::new(v[0], v[1], v[2]), dir).at_time(v.get(6).copied().unwrap_or(0.0));
        let record = match scene.intersect(&ray, &mut stats) {
            Some(hit) => {
                let si = scene.surface(&ray, hit);
                let mut record = serde_json::json!({"hit": true, "object": scene.owner_name(si.owner), "t": si.t, "point": si.p.to_array(), "normal": si.ng.to_array()});
                // A mesh's MikkTSpace frame there, when its material has a Normal Map.
                if let (Owner::Mesh { .. }, (Some(f), _)) = (si.owner, scene.tangent_frame(&si)) {
                    record["tangent"] = serde_json::json!([f.t.to_array(), f.b.to_array(), f.n.to_array()]);
                }
                record
            }
            None => serde_json::json!({"hit": false}),
        };
        match writeln!(out, "{record}") {
            // The reader has what it wanted (`probe … | head`): stop quietly, as Unix tools do.
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
            r => r.map_err(other)?,
        }
    }
    match out.flush() {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.map_err(other),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_lists_and_names() {
        assert_eq!(parse_frames("1-3,8").unwrap().0, [1, 2, 3, 8]);
        assert_eq!(parse_frames("-2").unwrap().0, [-2]);
        assert!(parse_frames("3-1").is_err() && parse_frames("a").is_err() && parse_frames("1,").is_err());
        assert_eq!(
            frame_path(Path::new("out/f_####.png"), 7),
            Some(PathBuf::from("out/f_0007.png"))
        );
        assert_eq!(frame_path(Path::new("f_#.png"), 12), Some(PathBuf::from("f_12.png")));
        assert_eq!(frame_path(Path::new("f_###.png"), -4), Some(PathBuf::from("f_-04.png")));
        assert_eq!(frame_path(Path::new("f.png"), 1), None);
    }
}

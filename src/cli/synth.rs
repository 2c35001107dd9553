//! `facefit synth --out DIR [--seed N] [--family realistic|uniform] [--triangles N] [--noise MM] [--holes] [--pose frontal|random]
//! [--units mm|m] [--atlas single|two-view]` (DESIGN §5): a synthetic scan with ground truth.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use clap::{Args, ValueEnum};

use crate::synth::options::{MAX_TRIANGLES, MIN_TRIANGLES};
use crate::synth::write::{write_scan_with_progress, SCAN_FILES};
use crate::synth::{generate, Atlas, Family, Pose, SynthOptions, Units};

/// Arguments of `facefit synth`.
#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  facefit synth --out person --seed 2
  facefit synth --out old-figure --seed 2 --family uniform
  facefit synth --out stereo --seed 4 --atlas two-view --noise 0.1 --holes
  facefit synth --out turned --pose random --units m --triangles 480000")]
pub struct SynthArgs {
    /// Folder to write scan.obj, scan.mtl, reflectance.png, landmarks.json, truth.json and
    /// truth_surface.obj into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace an earlier `facefit synth` output in `--out` (never a folder of other files).
    #[arg(long)]
    pub force: bool,
    /// Seeds the person, the sampling, the noise, the holes and the pose.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The family of faces: realistic (correlated proportions, asymmetry, tissue thickness, a smooth
    /// warp off the generic's chart) or uniform (each parameter ±20 % alone, mirror-symmetric: the
    /// family of earlier figures, reproduced exactly).
    #[arg(long, value_enum, default_value_t = FamilyArg::Realistic)]
    pub family: FamilyArg,
    /// Triangles in the scan (10,000 to 2,000,000; met within ±5 %).
    #[arg(long, default_value_t = crate::synth::options::DEFAULT_TRIANGLES,
          value_parser = parse_triangles)]
    pub triangles: usize,
    /// Scanner noise: σ in millimetres along the surface normal.
    #[arg(long, value_name = "MM", default_value_t = 0.0, value_parser = parse_noise)]
    pub noise: f32,
    /// Holes at the nostrils, under the chin and a few random ones, and a ragged border.
    #[arg(long)]
    pub holes: bool,
    /// Frontal (the generic's frame) or a random rigid pose.
    #[arg(long, value_enum, default_value_t = PoseArg::Frontal)]
    pub pose: PoseArg,
    /// Units of the scan's coordinates.
    #[arg(long, value_enum, default_value_t = UnitsArg::Mm)]
    pub units: UnitsArg,
    /// The reflectance image: one frontal photo, or two photos side by side (the subject's right half
    /// on the left, the left half on the right) with a UV seam at the midline, as stereo rigs deliver.
    #[arg(long, value_enum, default_value_t = AtlasArg::Single)]
    pub atlas: AtlasArg,
}

/// `--family`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FamilyArg {
    /// Correlated Farkas-style proportions with asymmetry, tissue thickness and a smooth space warp.
    Realistic,
    /// Every parameter scaled by its own 0.8–1.2, mirror-symmetric.
    Uniform,
}

/// `--atlas`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AtlasArg {
    /// One frontal photo.
    Single,
    /// Two photos from the subject's right and left, each half-face one UV island.
    TwoView,
}

/// `--pose`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PoseArg {
    /// The generic's frame.
    Frontal,
    /// Rotated up to ±25° about each axis and moved up to ±150 mm.
    Random,
}

/// `--units`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum UnitsArg {
    /// Millimetres.
    Mm,
    /// Metres.
    M,
}

fn parse_triangles(s: &str) -> Result<usize, String> {
    let n: usize = s
        .replace(['_', ','], "")
        .parse()
        .map_err(|_| format!("{s:?} is not a whole number"))?;
    if (MIN_TRIANGLES..=MAX_TRIANGLES).contains(&n) {
        Ok(n)
    } else {
        Err(format!(
            "{n} is outside {MIN_TRIANGLES}..={MAX_TRIANGLES} triangles"
        ))
    }
}

fn parse_noise(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("{s:?} is not a number"))?;
    if v.is_finite() && (0.0..=10.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("noise {v} mm is outside 0..=10 mm"))
    }
}

impl SynthArgs {
    /// The generator's options.
    pub fn options(&self) -> SynthOptions {
        SynthOptions {
            family: match self.family {
                FamilyArg::Realistic => Family::Realistic,
                FamilyArg::Uniform => Family::Uniform,
            },
            seed: self.seed,
            triangles: self.triangles,
            noise_mm: self.noise,
            holes: self.holes,
            pose: match self.pose {
                PoseArg::Frontal => Pose::Frontal,
                PoseArg::Random => Pose::Random,
            },
            units: match self.units {
                UnitsArg::Mm => Units::Mm,
                UnitsArg::M => Units::M,
            },
            atlas: match self.atlas {
                AtlasArg::Single => Atlas::Single,
                AtlasArg::TwoView => Atlas::TwoView,
            },
            ..SynthOptions::default()
        }
    }
}

/// Runs `facefit synth`.
pub fn run(args: &SynthArgs, quiet: bool) -> anyhow::Result<()> {
    use crate::io::guard::{check_output_folder, OutputKind, MANIFEST};
    check_output_folder(&args.out, OutputKind::Synth, &[], args.force)
        .map_err(anyhow::Error::msg)?;
    let options = args.options();
    let start = Instant::now();
    let bar = super::progress::bar(1 + SCAN_FILES.len() as u64, "synth", quiet);
    bar.set_message("sampling");
    let scan = generate(&options);
    bar.inc(1);
    bar.set_message("writing");
    crate::io::atomic::write_folder_atomic(&args.out, |dir| {
        write_scan_with_progress(dir, &scan, &mut |_| bar.inc(1))?;
        crate::io::atomic::write_atomic_bytes(
            &dir.join(MANIFEST),
            OutputKind::Synth.manifest().as_bytes(),
        )?;
        Ok(Vec::new())
    })
    .with_context(|| {
        format!(
            "cannot write the synthetic scan into {}",
            args.out.display()
        )
    })?;
    bar.finish_and_clear();
    if !quiet {
        eprintln!(
            "synth: {} seed {} → {} ({} triangles, {} vertices, noise {} mm, {}, pose {}, units {}, atlas {}) in {:.2} s",
            options.family.name(),
            options.seed,
            args.out.display(),
            scan.scan.triangle_count(),
            scan.scan.vertex_count(),
            options.effective_noise_mm(),
            if options.holes { "holes" } else { "no holes" },
            match options.pose {
                Pose::Frontal => "frontal",
                Pose::Random => "random",
            },
            options.units.symbol(),
            options.atlas.name(),
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

//! `hula-cad render`: draws the viewport at a chosen dance time to a PNG, offscreen (a surfaceless
//! EGL context; no window is shown). The drawing is [`crate::render`]'s; this reads the flags
//! into its request.

use super::CliResult;
use crate::viewport::ViewPreset;
use clap::builder::PossibleValue;
use std::path::PathBuf;

/// Arguments of `hula-cad render`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Exit codes: 0 ok; 1 the simulation became NaN/infinite before --time (no \
picture is written), no offscreen OpenGL, or the PNG could not be written (a full disk); 2 bad \
arguments or an unusable project (missing, broken, a value out of its range, an avatar or print \
image that cannot be loaded)."
)]
pub struct RenderArgs {
    /// Project file (.ron); the built-in default project when omitted.
    pub project: Option<PathBuf>,
    /// Dance time to draw, s (the simulation runs from 0 up to it).
    #[arg(long, default_value_t = 2.0, value_parser = parse_time)]
    pub time: f64,
    /// Output PNG file.
    #[arg(long)]
    pub out: PathBuf,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "960x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// View direction: front, side, back, or three-quarter (the window's start view).
    #[arg(long, value_enum, default_value_t = ViewPreset::ThreeQuarter)]
    pub view: ViewPreset,
    /// Also draw the collision capsules.
    #[arg(long)]
    pub capsules: bool,
}

/// `--view` takes a preset by its name; clap rejects any other (exit code 2).
impl clap::ValueEnum for ViewPreset {
    fn value_variants<'a>() -> &'a [Self] {
        &ViewPreset::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.name()))
    }
}

/// Parses `WIDTHxHEIGHT` (each 16..=8192).
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size '{s}' is not WIDTHxHEIGHT, e.g. 960x720"))?;
    let parse = |v: &str| -> Result<u32, String> {
        let n: u32 = v
            .trim()
            .parse()
            .map_err(|_| format!("'{v}' in size '{s}' is not a whole number"))?;
        if (16..=8192).contains(&n) {
            Ok(n)
        } else {
            Err(format!("size {n} in '{s}' is outside 16..=8192 pixels"))
        }
    };
    Ok((parse(w)?, parse(h)?))
}

/// Parses a non-negative, finite time in seconds (at most an hour).
pub fn parse_time(s: &str) -> Result<f64, String> {
    let t: f64 = s
        .parse()
        .map_err(|_| format!("time '{s}' is not a number of seconds"))?;
    if t.is_finite() && (0.0..=3600.0).contains(&t) {
        Ok(t)
    } else {
        Err(format!("time {s} s is outside 0..=3600 s"))
    }
}

/// Runs `hula-cad render`.
#[cfg(feature = "gui")]
pub fn run(args: RenderArgs) -> CliResult {
    let (width, height) = args.size;
    let request = crate::render::RenderRequest {
        project: args.project,
        time_s: args.time,
        width,
        height,
        view: args.view,
        capsules: args.capsules,
    };
    Ok(crate::render::render_to_png(&request, &args.out)?)
}

/// Runs `hula-cad render` (this build has no GUI: explain).
#[cfg(not(feature = "gui"))]
pub fn run(args: RenderArgs) -> CliResult {
    let _ = args;
    Err(super::CliError::NoViewport)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[test]
    fn sizes_and_times_parse_or_explain() {
        assert_eq!(parse_size("640x480"), Ok((640, 480)));
        assert!(parse_size("640").unwrap_err().contains("WIDTHxHEIGHT"));
        assert!(parse_size("0x480").unwrap_err().contains("outside"));
        assert!(parse_size("ax480").is_err());
        assert_eq!(parse_time("1.5"), Ok(1.5));
        assert!(
            parse_time("-1").is_err() && parse_time("nan").is_err() && parse_time("x").is_err()
        );
    }

    #[test]
    fn view_names_parse_to_presets_and_others_are_refused() {
        #[derive(Parser)]
        struct Probe {
            #[command(flatten)]
            render: RenderArgs,
        }
        let view = |v: &str| {
            Probe::try_parse_from(["render", "--out", "x.png", "--view", v]).map(|p| p.render.view)
        };
        for preset in ViewPreset::ALL {
            assert_eq!(view(preset.name()).unwrap(), preset);
        }
        let e = view("nonsense").unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::InvalidValue);
        assert_eq!(e.exit_code(), 2);
        let default = Probe::try_parse_from(["render", "--out", "x.png"]).unwrap();
        assert_eq!(default.render.view, ViewPreset::ThreeQuarter);
    }
}

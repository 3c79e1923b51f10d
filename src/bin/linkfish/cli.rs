//! Argument parsing and output of the `linkfish` command-line tool. Validation itself lives in
//! the core (`linkfish::request`), so the CLI and the wasm API accept the same inputs.

use crate::Failure;
use clap::{Args, Parser, Subcommand, ValueEnum};
use linkfish::output::{
    AddedMassResult, IntervalsResult, LimitResult, MapResult, SpectrumResult, TrajectoryResult,
    map_csv,
};
use linkfish::params::{Hydro, JointValues, limits};
use linkfish::request::{
    AddedMassRequest, EigenRequest, IntervalsRequest, LimitRequest, MapRequest, SimulationRequest,
    joint_values, number,
};
use linkfish::simulate::{DEFAULT_RTOL, Method};
use linkfish::{Error, hydro, map, simulate, stability};
use std::io::Write;
use std::process::ExitCode;
use std::sync::LazyLock;

/// Stability of a passive, flexible swimmer: N ellipses hinged by torsional springs in ideal
/// fluid (Jing & Kanso, DETC2009-86911). All quantities in paper units: lengths in a, masses in
/// rho pi a^2, times in a/U.
#[derive(Parser, Debug)]
#[command(name = "linkfish", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Eigenvalues, growth rate and verdict of steady swimming
    Eig(EigArgs),
    /// Stable intervals of uniform k in (0, k_max], ends located by root-finding
    Intervals(IntervalsArgs),
    /// Stability map over a (b, k) grid (one row per k value)
    Map(MapArgs),
    /// Nonlinear simulation from the paper's initial state
    Simulate(SimulateArgs),
    /// The 3N x 3N fluid added mass at joint angles theta, body by body (Omega, v_x, v_y) in
    /// each body's frame at its centre, in units of rho pi a^2
    AddedMass(AddedMassArgs),
    /// The stable region as N -> infinity at one b: the ladder of chains, its Richardson
    /// extrapolation and the continuum (beam) model, in kappa = k / k_ref(N)
    Limit(LimitArgs),
    /// Every figure of the paper (SVG + CSV) and its Table 1 into a directory; prints a JSON
    /// list of the files written
    Figures(crate::figures::FiguresArgs),
    #[command(about = format!(
        "One view ({}) for one state as SVG, the static copy of a <linkfish-view> element; \
         prints a JSON line about the file written", linkfish::embed::views().join(", ")))]
    Snapshot(crate::snapshot::SnapshotArgs),
}

/// The help of a per-joint input (`--k`, `--theta0`, `--theta`): the core's scalar-or-per-joint
/// rule ([`JointValues`]).
fn joint_help(what: &str, absent: &str) -> String {
    format!("{what}: one value for every joint, or N-1 comma-separated values ({absent})")
}

/// A chain as every subcommand that takes one names it: N and b.
#[derive(Args, Debug)]
struct ChainArgs {
    #[arg(long, value_name = "N", allow_hyphen_values = true,
          help = format!("Number of links N (1 to {})", limits::MAX_LINKS))]
    links: String,
    #[arg(long, value_name = "B", allow_hyphen_values = true,
          help = format!("Aspect ratio b/a of each ellipse ({} to {})", limits::B_MIN, limits::B_MAX))]
    b: String,
}

impl ChainArgs {
    /// `(links, b)` as the core's requests take them.
    fn parse(&self) -> Result<(f64, f64), Failure> {
        Ok((number("links", &self.links)?, number("b", &self.b)?))
    }
}

/// The body: the chain and its stiffness.
#[derive(Args, Debug)]
struct BodyArgs {
    #[command(flatten)]
    chain: ChainArgs,
    #[arg(long, value_name = "K|K1,K2,...", allow_hyphen_values = true,
          help = joint_help("Joint stiffness", "not for N = 1"))]
    k: Option<String>,
}

/// An optional number argument, as the core's requests take it.
fn opt_number(name: &str, text: &Option<String>) -> Result<Option<f64>, Failure> {
    Ok(text.as_deref().map(|t| number(name, t)).transpose()?)
}

/// An optional per-joint argument, as the core's requests take it.
fn opt_joints(name: &str, text: &Option<String>) -> Result<Option<JointValues>, Failure> {
    Ok(text.as_deref().map(|t| joint_values(name, t)).transpose()?)
}

/// The value name and the help of a choice among the core's named models (`--hydro`,
/// `--method`): their spellings joined by `|`, and `what` with each spelling and summary, the
/// default marked.
fn choice<T: Copy + PartialEq + Default>(
    what: &str,
    all: &[T],
    name: fn(T) -> &'static str,
    summary: fn(T) -> &'static str,
) -> [String; 2] {
    let default = |m| if m == T::default() { "; default" } else { "" };
    let names: Vec<&str> = all.iter().map(|&m| name(m)).collect();
    let described: Vec<String> = all
        .iter()
        .map(|&m| format!("{} ({}{})", name(m), summary(m), default(m)))
        .collect();
    let help = format!("{what}: {}", described.join(" or "));
    [names.join("|"), help]
}

/// `--hydro`: the added-mass models ([`Hydro::ALL`]).
static HYDRO: LazyLock<[String; 2]> =
    LazyLock::new(|| choice("Added mass", &Hydro::ALL, Hydro::as_str, Hydro::summary));

/// `--method`: the time integrators ([`Method::ALL`]).
static METHOD: LazyLock<[String; 2]> = LazyLock::new(|| {
    choice(
        "Time integrator",
        &Method::ALL,
        Method::as_str,
        Method::summary,
    )
});

/// The fluid model: `--hydro` and `--gap G`.
#[derive(Args, Debug)]
struct FluidArgs {
    #[arg(long, value_name = HYDRO[0].as_str(), help = HYDRO[1].as_str(), allow_hyphen_values = true)]
    hydro: Option<String>,
    #[arg(long, value_name = "G", allow_hyphen_values = true, help = format!(
        "Gap between neighbouring tips in the straight chain, hinges midway (0 to {}, default 0; \
         the coupled model needs at least {} for b <= {}, rising with b to {} at \
         b = {})", limits::GAP_MAX, limits::GAP_MIN_COUPLED, hydro::b_max_at_gap_floor(),
         hydro::min_gap(hydro::B_MAX_COUPLED), hydro::B_MAX_COUPLED))]
    gap: Option<String>,
}

impl FluidArgs {
    /// `(hydro, gap)` as the core's requests take them.
    fn parse(&self) -> Result<(Option<String>, Option<f64>), Failure> {
        Ok((self.hydro.clone(), opt_number("gap", &self.gap)?))
    }
}

#[derive(Args, Debug)]
struct EigArgs {
    #[command(flatten)]
    body: BodyArgs,
    #[command(flatten)]
    fluid: FluidArgs,
}

#[derive(Args, Debug)]
struct AddedMassArgs {
    #[command(flatten)]
    chain: ChainArgs,
    #[arg(long, value_name = "T|T1,T2,...", allow_hyphen_values = true,
          help = joint_help("Joint angles in radians", "default all 0"))]
    theta: Option<String>,
    #[command(flatten)]
    fluid: FluidArgs,
}

#[derive(Args, Debug)]
struct IntervalsArgs {
    #[command(flatten)]
    chain: ChainArgs,
    #[arg(help = format!("Upper end of the search (0 < k_max <= {})", limits::K_MAX_SEARCH))]
    #[arg(long = "k-max", value_name = "KMAX", allow_hyphen_values = true)]
    k_max: String,
    #[command(flatten)]
    fluid: FluidArgs,
}

#[derive(Args, Debug)]
struct LimitArgs {
    #[arg(long, value_name = "B", allow_hyphen_values = true,
          help = format!("Aspect ratio b/a ({} to {})", limits::B_MIN, limits::B_MAX))]
    b: String,
    #[arg(help = format!(
        "Largest N of the ladder {:?} ({} to {}; default {})",
        linkfish::limit::LADDER, linkfish::limit::MIN_N_MAX, limits::MAX_LINKS, linkfish::limit::DEFAULT_N_MAX))]
    #[arg(long = "n-max", value_name = "N", allow_hyphen_values = true)]
    n_max: Option<String>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Format {
    Json,
    Csv,
}

#[derive(Args, Debug)]
struct MapArgs {
    #[arg(long, value_name = "N", allow_hyphen_values = true,
          help = format!("Number of links N (2 to {}; long chains on grids of bounded cost)", limits::MAX_LINKS))]
    links: String,
    #[arg(long, value_name = "LO:HI:COUNT", allow_hyphen_values = true, help = format!(
        "b axis as LO:HI:COUNT ({} to {}, at most {} values)",
        limits::B_MIN, limits::B_MAX, limits::GRID_AXIS_MAX))]
    b: String,
    #[arg(long, value_name = "LO:HI:COUNT", allow_hyphen_values = true, help = format!(
        "k axis as LO:HI:COUNT (0 to {}, at most {} values; at most {} cells in all)",
        limits::K_MAX, limits::GRID_AXIS_MAX, limits::GRID_CELLS_MAX))]
    k: String,
    /// Output format (csv: b,k,verdict,growth_rate, one line per cell, as the figures' map files)
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
    #[command(flatten)]
    fluid: FluidArgs,
}

#[derive(Args, Debug)]
struct SimulateArgs {
    #[command(flatten)]
    body: BodyArgs,
    #[arg(long, value_name = "T|T1,T2,...", allow_hyphen_values = true,
          help = joint_help("Initial joint angles in radians", "default all 0"))]
    theta0: Option<String>,
    #[arg(help = format!("Final time (0 < t_end <= {})", limits::T_END_MAX))]
    #[arg(long = "t-end", value_name = "T", allow_hyphen_values = true)]
    t_end: String,
    #[arg(help = format!(
        "Number of equally spaced samples from 0 to t_end inclusive (2 to {}; default {})",
        limits::SAMPLES_MAX, linkfish::simulate::DEFAULT_SAMPLES))]
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    samples: Option<String>,
    #[arg(help = format!("Relative tolerance of the integrator ({:e} to {:e}; default {:e})",
        limits::RTOL_MIN, limits::RTOL_MAX, DEFAULT_RTOL))]
    #[arg(long, value_name = "R", allow_hyphen_values = true)]
    rtol: Option<String>,
    #[arg(help = format!(
        "Initial speed of every link along link ceil(N/2)'s axis (0 < U <= {}; default {})",
        limits::SPEED_MAX, linkfish::paper::SPEED))]
    #[arg(long, value_name = "U", allow_hyphen_values = true)]
    speed: Option<String>,
    #[command(flatten)]
    fluid: FluidArgs,
    #[arg(long, value_name = METHOD[0].as_str(), help = METHOD[1].as_str(), allow_hyphen_values = true)]
    method: Option<String>,
}

fn axis(name: &str, text: &str) -> Result<[f64; 3], Failure> {
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 3 {
        return Err(Error::input(
            format!("{name} range"),
            format!("'{text}'"),
            "must be LO:HI:COUNT",
        )
        .into());
    }
    Ok([
        number(&format!("{name} lower end"), parts[0])?,
        number(&format!("{name} upper end"), parts[1])?,
        number(&format!("{name} count"), parts[2])?,
    ])
}

/// A result as one line of JSON (non-finite numbers, which JSON lacks, as `null`).
fn to_json(value: &impl serde::Serialize) -> String {
    // The results are plain structs of numbers and strings: serialising cannot fail.
    serde_json::to_string(value).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
}

fn run(cli: Cli) -> Result<String, Failure> {
    match cli.command {
        Command::Eig(a) => {
            let (links, b) = a.body.chain.parse()?;
            let (hydro, gap) = a.fluid.parse()?;
            let k = opt_joints("k", &a.body.k)?;
            let model = EigenRequest {
                links,
                b,
                k,
                hydro,
                gap,
            }
            .model()?;
            let s = stability::spectrum(&model)?;
            Ok(to_json(&SpectrumResult::new(&model, &s)))
        }
        Command::Intervals(a) => {
            let (links, b) = a.chain.parse()?;
            let (hydro, gap) = a.fluid.parse()?;
            let k_max = number("k_max", &a.k_max)?;
            let req = IntervalsRequest {
                links,
                b,
                k_max,
                hydro,
                gap,
            };
            let (iv, fluid) = (req.run()?, req.fluid()?);
            Ok(to_json(&IntervalsResult::new(
                links as usize,
                b,
                k_max,
                fluid,
                &iv,
            )))
        }
        Command::Map(a) => {
            let (hydro, gap) = a.fluid.parse()?;
            let req = MapRequest {
                links: number("links", &a.links)?,
                b: axis("b", &a.b)?,
                k: axis("k", &a.k)?,
                hydro,
                gap,
            };
            let (links, b, k) = req.parts()?;
            let fluid = req.fluid()?;
            let m = map::stability_map_in(links, &b, &k, fluid)?;
            match a.format {
                Format::Json => Ok(to_json(&MapResult::new(links, fluid, m))),
                Format::Csv => Ok(map_csv(&m.b, &m.k, &m.verdict, &m.growth_rate)?
                    .trim_end()
                    .to_string()),
            }
        }
        Command::Simulate(a) => {
            let (links, b) = a.body.chain.parse()?;
            let (hydro, gap) = a.fluid.parse()?;
            let req = SimulationRequest {
                links,
                b,
                k: opt_joints("k", &a.body.k)?,
                theta0: opt_joints("theta0", &a.theta0)?,
                t_end: number("t_end", &a.t_end)?,
                samples: opt_number("samples", &a.samples)?,
                rtol: opt_number("rtol", &a.rtol)?,
                speed: opt_number("speed", &a.speed)?,
                hydro,
                gap,
                method: a.method.clone(),
            };
            let config = req.config()?;
            let tr = simulate::simulate(&config);
            let doc = to_json(&TrajectoryResult::new(&config, &tr));
            match tr.error {
                // The samples computed before the failure are kept on stdout.
                Some(e) => {
                    print_stdout(&doc);
                    Err(Failure::internal(e.to_string()))
                }
                None => Ok(doc),
            }
        }
        Command::AddedMass(a) => {
            let (links, b) = a.chain.parse()?;
            let (hydro, gap) = a.fluid.parse()?;
            let theta = opt_joints("theta", &a.theta)?;
            let req = AddedMassRequest {
                links,
                b,
                theta,
                hydro,
                gap,
            };
            let (model, theta, m) = req.run()?;
            Ok(to_json(&AddedMassResult::new(&model, theta, &m)))
        }
        Command::Limit(a) => {
            let req = LimitRequest {
                b: number("b", &a.b)?,
                n_max: opt_number("n_max", &a.n_max)?,
            };
            Ok(to_json(&LimitResult::new(&req.run()?)))
        }
        Command::Figures(a) => crate::figures::run(&a),
        Command::Snapshot(a) => crate::snapshot::run(&a),
    }
}

fn print_stdout(text: &str) {
    let mut out = std::io::stdout().lock();
    // A closed pipe (`| head`) is not an error worth a panic.
    let _ = writeln!(out, "{text}");
    let _ = out.flush();
}

/// Parses the arguments, runs the subcommand, and maps failures to exit statuses.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                print_stdout(e.to_string().trim_end());
                return ExitCode::SUCCESS;
            }
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                use clap::CommandFactory;
                let names: Vec<String> = Cli::command()
                    .get_subcommands()
                    .map(|c| c.get_name().to_string())
                    .collect();
                eprintln!(
                    "error: a subcommand is required ({}); see linkfish --help",
                    names.join(", ")
                );
                return ExitCode::from(2);
            }
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            eprintln!("error: {first}");
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(text) => {
            print_stdout(&text);
            ExitCode::SUCCESS
        }
        Err(f) => {
            eprintln!("error: {f}");
            ExitCode::from(f.status())
        }
    }
}

//! Argument parsing and output of the `linkfish` command-line tool. Validation itself lives in
//! the core (`linkfish::request`), so the CLI and the wasm API accept the same inputs.

use clap::{Args, Parser, Subcommand, ValueEnum};
use linkfish::params::{JointValues, limits};
use linkfish::request::{
    AddedMassRequest, EigenRequest, IntervalsRequest, LimitRequest, MapRequest, SimulationRequest,
    joint_values, number,
};
use linkfish::simulate::DEFAULT_RTOL;
use linkfish::{Error, map, simulate, stability};
use serde_json::{Value, json};
use std::io::Write;
use std::process::ExitCode;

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
    /// One view (map, eigen, animation, energy, snapshots, verdict) for one state as SVG, the
    /// static copy of a <linkfish-view> element; prints a JSON line about the file written
    Snapshot(crate::snapshot::SnapshotArgs),
}

/// The body as every subcommand that takes one names it: N, b and the stiffness.
#[derive(Args, Debug)]
struct BodyArgs {
    #[arg(long, value_name = "N", allow_hyphen_values = true,
          help = format!("Number of links N (1 to {})", limits::MAX_LINKS))]
    links: String,
    #[arg(long, value_name = "B", allow_hyphen_values = true,
          help = format!("Aspect ratio b/a of each ellipse ({} to {})", limits::B_MIN, limits::B_MAX))]
    b: String,
    /// Joint stiffness: one value for every joint, or N-1 comma-separated values (not for N = 1)
    #[arg(long, value_name = "K|K1,K2,...", allow_hyphen_values = true)]
    k: Option<String>,
}

impl BodyArgs {
    /// `(links, b, k)` as the core's requests take them.
    fn parse(&self) -> Result<(f64, f64, Option<JointValues>), Failure> {
        Ok((
            number("links", &self.links)?,
            number("b", &self.b)?,
            self.k
                .as_deref()
                .map(|k| joint_values("k", k))
                .transpose()?,
        ))
    }
}

/// The fluid model: `--hydro decoupled|coupled` and `--gap G`.
#[derive(Args, Debug)]
struct FluidArgs {
    /// Added mass: decoupled (each ellipse alone, the paper's model; default) or coupled (exact
    /// potential flow around all the ellipses)
    #[arg(long, value_name = "decoupled|coupled", allow_hyphen_values = true)]
    hydro: Option<String>,
    #[arg(long, value_name = "G", allow_hyphen_values = true, help = format!(
        "Gap between neighbouring tips in the straight chain, hinges midway (0 to {}, default 0; \
         the coupled model needs at least {} for b <= 0.8, rising with b to {} at \
         b = {})", limits::GAP_MAX, linkfish::hydro::min_gap(0.8),
         linkfish::hydro::min_gap(linkfish::hydro::B_MAX_COUPLED), linkfish::hydro::B_MAX_COUPLED))]
    gap: Option<String>,
}

impl FluidArgs {
    fn parse(&self) -> Result<(Option<String>, Option<f64>), Failure> {
        let gap = self.gap.as_deref().map(|g| number("gap", g)).transpose()?;
        Ok((self.hydro.clone(), gap))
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
    #[arg(long, value_name = "N", allow_hyphen_values = true,
          help = format!("Number of links N (1 to {})", limits::MAX_LINKS))]
    links: String,
    /// Aspect ratio b/a of each ellipse
    #[arg(long, value_name = "B", allow_hyphen_values = true)]
    b: String,
    /// Joint angles in radians: one value for every joint, or N-1 comma-separated values
    /// (default all 0)
    #[arg(long, value_name = "T|T1,T2,...", allow_hyphen_values = true)]
    theta: Option<String>,
    #[command(flatten)]
    fluid: FluidArgs,
}

#[derive(Args, Debug)]
struct IntervalsArgs {
    #[arg(long, value_name = "N", allow_hyphen_values = true,
          help = format!("Number of links N (1 to {})", limits::MAX_LINKS))]
    links: String,
    /// Aspect ratio b/a
    #[arg(long, value_name = "B", allow_hyphen_values = true)]
    b: String,
    #[arg(help = format!("Upper end of the search (0 < k_max <= {})", limits::K_MAX_SEARCH))]
    #[arg(long = "k-max", value_name = "KMAX", allow_hyphen_values = true)]
    k_max: String,
    #[command(flatten)]
    fluid: FluidArgs,
}

#[derive(Args, Debug)]
struct LimitArgs {
    /// Aspect ratio b/a
    #[arg(long, value_name = "B", allow_hyphen_values = true)]
    b: String,
    #[arg(help = format!(
        "Largest N of the ladder 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, ... ({} to {}; default {})",
        linkfish::limit::MIN_N_MAX, limits::MAX_LINKS, linkfish::limit::DEFAULT_N_MAX))]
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
          help = format!("Number of links N (2 to {})", limits::MAX_LINKS_PAGE))]
    links: String,
    /// b axis as LO:HI:COUNT
    #[arg(long, value_name = "LO:HI:COUNT", allow_hyphen_values = true)]
    b: String,
    /// k axis as LO:HI:COUNT
    #[arg(long, value_name = "LO:HI:COUNT", allow_hyphen_values = true)]
    k: String,
    /// Output format
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
    #[command(flatten)]
    fluid: FluidArgs,
}

#[derive(Args, Debug)]
struct SimulateArgs {
    #[command(flatten)]
    body: BodyArgs,
    /// Initial joint angles in radians: one value for every joint, or N-1 comma-separated
    /// values (default all 0)
    #[arg(long, value_name = "T|T1,T2,...", allow_hyphen_values = true)]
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
    /// Time integrator: dop853 (adaptive explicit, the default) or gauss (Gauss-Legendre,
    /// order 6, fixed step: bounded energy error on very long runs)
    #[arg(long, value_name = "METHOD", allow_hyphen_values = true)]
    method: Option<String>,
}

/// A failure with its exit status.
struct Failure {
    status: u8,
    message: String,
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        let status = if matches!(e, Error::Input { .. }) {
            2
        } else {
            1
        };
        Failure {
            status,
            message: e.to_string(),
        }
    }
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

fn finite_or_null(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

fn run(cli: Cli) -> Result<String, Failure> {
    match cli.command {
        Command::Eig(a) => {
            let (links, b, k) = a.body.parse()?;
            let (hydro, gap) = a.fluid.parse()?;
            let req = EigenRequest {
                links,
                b,
                k,
                hydro,
                gap,
            };
            let model = req.model()?;
            let s = stability::spectrum(&model)?;
            let ev: Vec<[f64; 2]> = s.eigenvalues.iter().map(|z| [z.re, z.im]).collect();
            Ok(
                json!({"links": model.links(), "b": model.b(), "k": model.stiffness(),
                      "hydro": model.hydro().as_str(), "gap": model.gap(),
                      "eigenvalues": ev, "growth_rate": s.growth_rate,
                      "verdict": s.verdict.as_str()})
                .to_string(),
            )
        }
        Command::Intervals(a) => {
            let (hydro, gap) = a.fluid.parse()?;
            let req = IntervalsRequest {
                links: number("links", &a.links)?,
                b: number("b", &a.b)?,
                k_max: number("k_max", &a.k_max)?,
                hydro,
                gap,
            };
            let iv = req.run()?;
            let fluid = linkfish::request::fluid_from(&req.hydro, req.gap)?;
            Ok(
                json!({"links": req.links as usize, "b": req.b, "k_max": req.k_max,
                      "hydro": fluid.hydro.as_str(), "gap": fluid.gap,
                      "stable_intervals": iv})
                .to_string(),
            )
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
            let nb = m.b.len();
            match a.format {
                Format::Json => {
                    let rows = |f: &dyn Fn(usize) -> Value| -> Vec<Vec<Value>> {
                        (0..m.k.len())
                            .map(|ik| (0..nb).map(|ib| f(ik * nb + ib)).collect())
                            .collect()
                    };
                    Ok(
                        json!({"links": links, "hydro": fluid.hydro.as_str(), "gap": fluid.gap,
                              "b": m.b, "k": m.k,
                              "growth_rate": rows(&|i| json!(m.growth_rate[i])),
                              "verdict": rows(&|i| json!(m.verdict[i].as_str()))})
                        .to_string(),
                    )
                }
                Format::Csv => {
                    let mut out = String::from("b,k,growth_rate,verdict\n");
                    for (ik, kv) in m.k.iter().enumerate() {
                        for (ib, bv) in m.b.iter().enumerate() {
                            let i = ik * nb + ib;
                            out += &format!(
                                "{bv},{kv},{},{}\n",
                                m.growth_rate[i],
                                m.verdict[i].as_str()
                            );
                        }
                    }
                    Ok(out.trim_end().to_string())
                }
            }
        }
        Command::Simulate(a) => {
            let theta0 = a
                .theta0
                .as_deref()
                .map(|t| joint_values("theta0", t))
                .transpose()?;
            let opt = |name: &str, v: Option<&str>| v.map(|t| number(name, t)).transpose();
            let (links, b, k) = a.body.parse()?;
            let req = SimulationRequest {
                links,
                b,
                k,
                theta0,
                t_end: number("t_end", &a.t_end)?,
                samples: opt("samples", a.samples.as_deref())?,
                rtol: opt("rtol", a.rtol.as_deref())?,
                speed: opt("speed", a.speed.as_deref())?,
                hydro: a.fluid.parse()?.0,
                gap: a.fluid.parse()?.1,
                method: a.method.clone(),
            };
            let config = req.config()?;
            let tr = simulate::simulate(&config);
            let doc = json!({"t": tr.t, "kinetic_energy": tr.kinetic_energy, "energy": tr.energy,
                             "theta": tr.theta, "poses": tr.poses,
                             "energy_drift": finite_or_null(tr.energy_drift),
                             "momentum_drift": finite_or_null(tr.momentum_drift),
                             "self_intersection_time": tr.self_intersection_time,
                             "steps": tr.steps, "method": config.method.as_str(),
                             "error": tr.error.as_ref().map(|e| e.to_string())});
            match tr.error {
                // The samples computed before the failure are kept on stdout.
                Some(e) => {
                    print_stdout(&doc.to_string());
                    Err(Failure {
                        status: 1,
                        message: e.to_string(),
                    })
                }
                None => Ok(doc.to_string()),
            }
        }
        Command::AddedMass(a) => {
            let (hydro, gap) = a.fluid.parse()?;
            let theta = a
                .theta
                .as_deref()
                .map(|t| joint_values("theta", t))
                .transpose()?;
            let req = AddedMassRequest {
                links: number("links", &a.links)?,
                b: number("b", &a.b)?,
                theta,
                hydro,
                gap,
            };
            let (model, theta, m) = req.run()?;
            let rows: Vec<Vec<f64>> = (0..m.nrows())
                .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
                .collect();
            Ok(
                json!({"links": model.links(), "b": model.b(), "gap": model.gap(),
                      "hydro": model.hydro().as_str(), "theta": theta, "added_mass": rows})
                .to_string(),
            )
        }
        Command::Limit(a) => {
            let req = LimitRequest {
                b: number("b", &a.b)?,
                n_max: a.n_max.as_deref().map(|t| number("n_max", t)).transpose()?,
            };
            let l = req.run()?;
            Ok(
                json!({"b": l.b, "ladder": l.ladder, "kappa_limit": l.kappa_limit,
                      "kappa_limit_error": l.kappa_limit_error,
                      "continuum_intervals": l.continuum_intervals})
                .to_string(),
            )
        }
        Command::Figures(a) => crate::figures::run(&a).map_err(|e| Failure {
            status: e.status(),
            message: e.to_string(),
        }),
        Command::Snapshot(a) => crate::snapshot::run(&a).map_err(|e| Failure {
            status: e.status(),
            message: e.to_string(),
        }),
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
                eprintln!(
                    "error: a subcommand is required (eig, intervals, map, simulate, added-mass, limit, figures, snapshot); see linkfish --help"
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
            eprintln!("error: {}", f.message);
            ExitCode::from(f.status)
        }
    }
}

//! `linkfish`: the command-line front end of the linkfish core. Every subcommand prints one
//! JSON document (or CSV for `map --format csv`) on stdout. Bad input exits with status 2 and one
//! `error:` line on stderr, printing nothing on stdout.

#[cfg(not(target_arch = "wasm32"))]
mod cli;
#[cfg(not(target_arch = "wasm32"))]
mod figures;
#[cfg(not(target_arch = "wasm32"))]
mod snapshot;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {}

/// Why a subcommand failed, with its exit status: 2 for the user's input (nothing is printed
/// on stdout), 1 for a run that failed after starting.
#[derive(Debug)]
pub struct Failure {
    status: u8,
    message: String,
}

impl Failure {
    /// A failure of the user's input (exit status 2).
    pub(crate) fn input(message: impl Into<String>) -> Self {
        Failure {
            status: 2,
            message: message.into(),
        }
    }

    /// A failure after the input was accepted (exit status 1).
    pub(crate) fn internal(message: impl Into<String>) -> Self {
        Failure {
            status: 1,
            message: message.into(),
        }
    }

    /// The exit status.
    pub fn status(&self) -> u8 {
        self.status
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// The core's errors: its input errors are the user's (status 2), any other is a failure of
/// the run (status 1).
impl From<linkfish::Error> for Failure {
    fn from(e: linkfish::Error) -> Self {
        match e {
            linkfish::Error::Input { .. } => Failure::input(e.to_string()),
            _ => Failure::internal(e.to_string()),
        }
    }
}

//! The one error type of the core. Every message is a single line that names the offending
//! value and what is allowed, so that the CLI, the wasm API and the page can show it verbatim.

use std::fmt;

/// Everything that can go wrong in linkfish's core.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// An input is out of its accepted range, non-finite, or malformed.
    ///
    /// `name` is the input as the user knows it (`b`, `k`, `links`, ...), `value` is what was
    /// given, `allowed` describes the accepted range (see [`crate::params::limits`]).
    Input {
        /// The input's user-facing name.
        name: String,
        /// The value that was given, as text.
        value: String,
        /// What would have been accepted.
        allowed: String,
    },
    /// The eigenvalue iteration did not converge within its iteration cap.
    EigenNoConvergence {
        /// Size of the matrix.
        size: usize,
        /// The iteration cap that was reached.
        max_iterations: usize,
    },
    /// A matrix that must be invertible (the locked mass matrix) was singular or not finite.
    Singular {
        /// What was being factorised.
        what: &'static str,
    },
    /// The integrator stopped before `t_end`.
    Integration {
        /// The time reached.
        t: f64,
        /// Why it stopped.
        reason: String,
    },
}

impl Error {
    /// Shorthand for [`Error::Input`]. The value is shown as text on one line: control
    /// characters are escaped and anything past [`MAX_SHOWN_CHARS`] characters is cut.
    pub fn input(
        name: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Error::Input {
            name: one_line(&name.into()),
            value: one_line(&value.to_string()),
            allowed: allowed.into(),
        }
    }
}

/// Longest excerpt of a user's value quoted in an error message.
pub const MAX_SHOWN_CHARS: usize = 80;

/// Longest excerpt of a text input (a URL value, a command-line argument) in [`quoted`].
pub const MAX_QUOTED_CHARS: usize = 40;

/// A text input as an error message shows it: in quotes, on one line (control characters
/// escaped), cut to [`MAX_QUOTED_CHARS`] characters. Text from a URL may hold anything, of any
/// length; it is only ever shown as text.
pub fn quoted(text: &str) -> String {
    format!("'{}'", excerpt(text, MAX_QUOTED_CHARS))
}

fn one_line(text: &str) -> String {
    excerpt(text, MAX_SHOWN_CHARS)
}

fn excerpt(text: &str, max_chars: usize) -> String {
    let mut out = String::new();
    for (i, c) in text.chars().enumerate() {
        if i == max_chars {
            out.push_str("...");
            break;
        }
        if c.is_control() {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    out
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Input {
                name,
                value,
                allowed,
            } => {
                write!(f, "invalid {name} = {value}: {allowed}")
            }
            Error::EigenNoConvergence {
                size,
                max_iterations,
            } => write!(
                f,
                "eigenvalue iteration for a {size}x{size} matrix did not converge in {max_iterations} iterations"
            ),
            Error::Singular { what } => write!(f, "{what} is singular or not finite"),
            Error::Integration { t, reason } => {
                write!(f, "integration stopped at t = {t}: {reason}")
            }
        }
    }
}

impl std::error::Error for Error {}

/// Result alias used throughout the core.
pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_errors_stay_on_one_short_line() {
        let e = Error::input("b", "1\n2\r\u{7}", "must be a number").to_string();
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains("\\u{a}"), "{e}");
        let long = "x".repeat(1000);
        assert!(
            Error::input("b", &long, "must be a number")
                .to_string()
                .len()
                < 200
        );
    }
}

//! One error-to-exit convention for every binary:
//!
//! | code | [`Exit`] | meaning |
//! |---|---|---|
//! | 0 | [`Exit::Ok`] | the run succeeded; also `--help` and `--version` |
//! | 1 | [`Exit::RunError`] | a run error: a file missing or malformed, a config refused, a solve failed |
//! | 2 | [`Exit::Usage`] | a bad command line: clap's errors, checks after parsing ([`UsageError`]) |
//! | 3 | [`Exit::NotAchieved`] | ran, goal not achieved (`car-lap`, `pendulum`, `map-nav`, `config-run`) |
//!
//! A binary parses with [`parse`] and ends with [`finish`]:
//!
//! ```no_run
//! use std::process::ExitCode;
//! use mppi_harness::exit::{self, Exit, UsageError};
//!
//! #[derive(clap::Parser)]
//! struct Args {
//!     #[arg(long, default_value_t = 1)]
//!     seeds: u32,
//! }
//!
//! fn run(args: Args) -> Result<Exit, Box<dyn std::error::Error>> {
//!     if args.seeds > 10 {
//!         return Err(UsageError::new(format!("--seeds {}: at most 10", args.seeds)).into());
//!     }
//!     Ok(Exit::achieved(true))
//! }
//!
//! fn main() -> ExitCode {
//!     exit::finish(run(exit::parse()))
//! }
//! ```

use std::error::Error;
use std::fmt;
use std::process::ExitCode;

/// How a binary ends; [`Exit::code`] is its exit status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Exit {
    /// 0: the run succeeded (and `--help`, `--version`).
    Ok,
    /// 1: the run failed (I/O, a config refused, a solve error).
    RunError,
    /// 2: the command line is bad (clap's errors, [`UsageError`]).
    Usage,
    /// 3: the run finished but did not achieve its goal.
    NotAchieved,
}

impl Exit {
    /// The exit status: 0, 1, 2 or 3.
    pub const fn code(self) -> u8 {
        match self {
            Self::Ok => 0,
            Self::RunError => 1,
            Self::Usage => 2,
            Self::NotAchieved => 3,
        }
    }

    /// [`Exit::Ok`] when `achieved`, else [`Exit::NotAchieved`].
    pub const fn achieved(achieved: bool) -> Self {
        if achieved { Self::Ok } else { Self::NotAchieved }
    }

    /// The code of `error`: [`Exit::Usage`] for a [`UsageError`] or a clap error that goes to
    /// stderr, [`Exit::Ok`] for clap's `--help` and `--version`, else [`Exit::RunError`].
    pub fn of_error(error: &(dyn Error + 'static)) -> Self {
        if error.is::<UsageError>() {
            Self::Usage
        } else if let Some(e) = error.downcast_ref::<clap::Error>() {
            Self::of_clap(e)
        } else {
            Self::RunError
        }
    }

    /// The code of a clap error: [`Exit::Ok`] for `--help` and `--version` (printed to
    /// stdout), [`Exit::Usage`] for the others.
    pub fn of_clap(error: &clap::Error) -> Self {
        if error.use_stderr() { Self::Usage } else { Self::Ok }
    }
}

impl From<Exit> for ExitCode {
    fn from(exit: Exit) -> Self {
        Self::from(exit.code())
    }
}

/// A bad command line found after clap parsed it (values that only together are wrong, a
/// list with an item twice, ...): [`finish`] prints it and exits with 2.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UsageError(String);

impl UsageError {
    /// The error, with the message naming the option and its value.
    pub fn new(message: impl Into<String>) -> Self {
        Self(message.into())
    }
}

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl Error for UsageError {}

/// Parses the command line; on a clap error prints it (help and version to stdout, errors to
/// stderr) and exits with [`Exit::of_clap`]'s code: 0 for `--help`/`--version`, 2 otherwise.
pub fn parse<P: clap::Parser>() -> P {
    P::try_parse().unwrap_or_else(|e| {
        // Printing can only fail on a closed stream; the exit code says what happened.
        let _ = e.print();
        std::process::exit(Exit::of_clap(&e).code().into())
    })
}

/// Ends a binary: `Ok(exit)` is `exit`'s code; an error is printed to stderr as
/// `error: MESSAGE` (a clap error as clap prints it) and exits with [`Exit::of_error`]'s code.
pub fn finish<E: Into<Box<dyn Error>>>(result: Result<Exit, E>) -> ExitCode {
    match result {
        Ok(exit) => exit.into(),
        Err(e) => {
            let e: Box<dyn Error> = e.into();
            let exit = Exit::of_error(&*e);
            match e.downcast_ref::<clap::Error>() {
                Some(clap) => {
                    let _ = clap.print();
                }
                None => eprintln!("error: {e}"),
            }
            exit.into()
        }
    }
}

/// What a binary run by [`run_binary`] left: its exit code (`None` if a signal ended it),
/// stdout and stderr, for the tests that check the convention from outside.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ran {
    /// The exit code.
    pub code: Option<i32>,
    /// What it printed to stdout.
    pub stdout: String,
    /// What it printed to stderr.
    pub stderr: String,
}

/// Runs the binary at `path` (a test's `env!("CARGO_BIN_EXE_...")`) with `args` and waits.
///
/// # Panics
///
/// When the binary cannot be started.
pub fn run_binary(path: &str, args: &[&str]) -> Ran {
    let out = std::process::Command::new(path)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {path}: {e}"));
    let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
    Ran {
        code: out.status.code(),
        stdout: text(out.stdout),
        stderr: text(out.stderr),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[derive(Debug, clap::Parser)]
    #[command(name = "t", version)]
    struct Args {
        #[arg(long)]
        n: u32,
    }

    fn clap_error(args: &[&str]) -> clap::Error {
        <Args as clap::Parser>::try_parse_from(args).unwrap_err()
    }

    #[test]
    fn codes_are_the_documented_ones() {
        let codes = [Exit::Ok, Exit::RunError, Exit::Usage, Exit::NotAchieved].map(Exit::code);
        assert_eq!(codes, [0, 1, 2, 3]);
        assert_eq!(Exit::achieved(true), Exit::Ok);
        assert_eq!(Exit::achieved(false), Exit::NotAchieved);
    }

    #[test]
    fn errors_map_to_their_codes() {
        let usage: Box<dyn Error> = UsageError::new("--n 0: at least 1").into();
        assert_eq!(Exit::of_error(&*usage), Exit::Usage);
        assert_eq!(usage.to_string(), "--n 0: at least 1");
        let io: Box<dyn Error> = std::io::Error::other("missing").into();
        assert_eq!(Exit::of_error(&*io), Exit::RunError);
        let text: Box<dyn Error> = "a config refused".into();
        assert_eq!(Exit::of_error(&*text), Exit::RunError);
        let sendable: Box<dyn Error + Send + Sync> = UsageError::new("x").into();
        let plain: Box<dyn Error> = sendable;
        assert_eq!(Exit::of_error(&*plain), Exit::Usage);
    }

    #[test]
    fn clap_help_and_version_succeed_and_its_errors_are_usage() {
        assert_eq!(Exit::of_clap(&clap_error(&["t", "--help"])), Exit::Ok);
        assert_eq!(Exit::of_clap(&clap_error(&["t", "--version"])), Exit::Ok);
        assert_eq!(Exit::of_clap(&clap_error(&["t"])), Exit::Usage);
        assert_eq!(Exit::of_clap(&clap_error(&["t", "--n", "x"])), Exit::Usage);
        let after: Box<dyn Error> = Args::command()
            .error(clap::error::ErrorKind::ValueValidation, "--n: too large")
            .into();
        assert_eq!(Exit::of_error(&*after), Exit::Usage);
    }
}

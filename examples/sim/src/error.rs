//! The one error type of the simulator: a message for the user, printed on
//! one line, and exit code 2.

use std::fmt;
use std::path::Path;

/// A user-facing error: what was wrong and where (file, line or flag).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CliError(pub String);

/// Result with a [`CliError`].
pub type Result<T> = std::result::Result<T, CliError>;

impl CliError {
    /// An error with message `msg`.
    pub fn new(msg: impl Into<String>) -> Self {
        CliError(msg.into())
    }

    /// An error about the file at `path`.
    pub fn file(path: &Path, msg: impl fmt::Display) -> Self {
        CliError(format!("{}: {msg}", path.display()))
    }

    /// An error about line `line` (1-based) of the file at `path`.
    pub fn line(path: &Path, line: usize, msg: impl fmt::Display) -> Self {
        CliError(format!("{}:{line}: {msg}", path.display()))
    }

    /// An error about the command-line flag `flag` (e.g. `"--near"`).
    pub fn flag(flag: &str, msg: impl fmt::Display) -> Self {
        CliError(format!("{flag}: {msg}"))
    }
}

impl fmt::Display for CliError {
    /// The message with control characters escaped (a NUL in a file name
    /// or an OBJ line prints as `\u{0}`), so it stays one printable line.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&escape(&self.0))
    }
}

/// `s` with every control character (NUL, newline, escape, ...) written as
/// its Rust escape (`\u{0}`, `\n`, `\u{1b}`); everything else unchanged.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

impl std::error::Error for CliError {}

/// Prints one line on standard output. A closed pipe (`fixel-sim crc | head
/// -1`) ends the program quietly instead of panicking as `println!` would.
pub fn say(line: impl fmt::Display) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{line}").and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => Err(CliError::new(format!(
            "cannot write to standard output: {e}"
        ))),
    }
}

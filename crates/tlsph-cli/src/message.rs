//! The error message of the `tlsph` command, on one line (`tlsph: MESSAGE`), and the context a
//! run that stopped early adds to it. The Python module raises its exceptions with the same
//! text.

use std::path::Path;

/// The error and its causes on one line, leaving out a cause its parent already quotes.
pub fn one_line(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if !out.contains(&text) {
            if !out.is_empty() {
                out.push_str(": ");
            }
            out.push_str(&text);
        }
    }
    out
}

/// What the message of a run that stopped early (an instability, an interruption) says before
/// its error: where the outputs so far are, and for an interrupted run the command that
/// continues it.
pub fn stopped_run(dir: &Path, interrupted: bool) -> String {
    let dir = dir.display();
    if interrupted {
        format!("outputs so far are in {dir}; continue the run with `tlsph run --restart {dir}`")
    } else {
        format!("outputs so far are in {dir}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cause_its_parent_quotes_is_left_out() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let e = anyhow::Error::from(tlsph::Error::io("case.toml", io)).context("loading");
        assert_eq!(one_line(&e), "loading: case.toml: no such file");
    }
}

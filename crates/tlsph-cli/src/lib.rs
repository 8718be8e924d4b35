//! What the `tlsph` command shares with the Python module (`crates/tlsph-py`,
//! docs/python.md): the worker threads of a run ([`workers`]), the progress bar
//! ([`progress`]) and the error message on one line ([`message`]).

pub mod message;
pub mod progress;
pub mod workers;

//! The one error type the binary inspects: bad input from the user (exit code 2).

use std::fmt;

/// Bad input: the message names the value, the allowed range and the fix.
/// `main` maps an error whose chain holds this to exit code 2.
#[derive(Debug)]
pub struct BadInput(pub String);

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// Wraps any displayable error as [`BadInput`].
pub fn bad_input(err: impl fmt::Display) -> anyhow::Error {
    anyhow::Error::new(BadInput(err.to_string()))
}

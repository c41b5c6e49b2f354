// SPDX-License-Identifier: MIT OR Apache-2.0
//! The driver's one error type: a message and whether it was the user's input (exit status 2,
//! like clap's own usage errors) or something at run time (exit status 1).

use std::fmt;

/// An error of the driver, printed as `error: <message>` by `main`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CliError {
    /// `true` for bad flags or flag combinations (exit 2), `false` for run-time failures (exit 1).
    pub usage: bool,
    /// What went wrong, for a human.
    pub message: String,
}

impl CliError {
    /// A bad flag or flag combination.
    pub fn usage(message: impl Into<String>) -> CliError {
        CliError {
            usage: true,
            message: message.into(),
        }
    }

    /// A failure while running (I/O, memory, a kernel refusal that validation did not catch).
    pub fn runtime(message: impl Into<String>) -> CliError {
        CliError {
            usage: false,
            message: message.into(),
        }
    }

    /// The process exit status for this error.
    pub fn exit_code(&self) -> i32 {
        if self.usage { 2 } else { 1 }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {}

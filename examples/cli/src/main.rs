// SPDX-License-Identifier: MIT OR Apache-2.0
//! `granbed`: see the library crate `granbed_cli` for the commands.
use clap::Parser;

fn main() {
    let cli = granbed_cli::Cli::parse();
    if let Err(e) = granbed_cli::run(cli) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}

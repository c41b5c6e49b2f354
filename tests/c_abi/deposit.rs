// SPDX-License-Identifier: MIT OR Apache-2.0
//! The Rust twin of `examples/c/deposit.c`: the same scene through the kernel's Rust API, the
//! same report, byte for byte (`make -C examples test` compares them).
//!
//! `cargo run -q -p granbed-tests --example deposit -- [theta_c] [seed] [disks]`

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let theta = args.first().map_or(30.0, |a| a.parse().expect("theta_c"));
    let seed = args.get(1).map_or(1, |a| a.parse().expect("seed"));
    let disks = args.get(2).map_or(1000, |a| a.parse().expect("disks"));
    print!("{}", granbed_tests::report(theta, seed, disks));
}

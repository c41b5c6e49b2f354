// SPDX-License-Identifier: MIT OR Apache-2.0
//! The Rust twin of `examples/c/cd.c`: the same contact-dynamics scene through the kernel's
//! Rust API, the same report, byte for byte (`make -C examples test` and the test
//! `cd_drivers_agree_with_rust` compare them, in debug and release builds).
//!
//! `cargo run -q -p granbed-tests --example cd -- [width] [theta_c] [seed] [disks] [steps]`

use granbed_tests::CdScene;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let g = CdScene::GOLDEN;
    let scene = CdScene {
        width: args.first().map_or(g.width, |a| a.parse().expect("width")),
        theta_c_deg: args
            .get(1)
            .map_or(g.theta_c_deg, |a| a.parse().expect("theta_c")),
        seed: args.get(2).map_or(g.seed, |a| a.parse().expect("seed")),
        disks: args.get(3).map_or(g.disks, |a| a.parse().expect("disks")),
        steps: args.get(4).map_or(g.steps, |a| a.parse().expect("steps")),
    };
    print!("{}", granbed_tests::cd_report(&scene));
}

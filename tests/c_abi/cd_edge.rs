// SPDX-License-Identifier: MIT OR Apache-2.0
//! `cd_edge.c`: contact-dynamics inputs at the edge of validity through the C ABI (issue 6),
//! under AddressSanitizer and UndefinedBehaviorSanitizer, and (ignored, run by
//! `.ci/reliability.sh` through the `valgrind_reports_nothing` filter) under valgrind's
//! memcheck. A module of `main.rs`, so that it shares its build helpers.

use super::{C_FLAGS, SANITIZE, build, cc, out, root, run_sanitized, run_valgrind};

/// The case count of the driver's last line, checked against its "ok" lines.
fn cases(text: &str) -> usize {
    let last = text.lines().last().unwrap_or_default();
    let n: usize = last
        .strip_prefix("cd_edge: ")
        .and_then(|l| l.strip_suffix(" cases passed"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("unexpected end of output: {last}"));
    assert_eq!(n, text.lines().filter(|l| l.starts_with("ok ")).count());
    n
}

#[test]
fn cd_edge_inputs_under_sanitizers() {
    let o = out("cd_edge");
    let exe = o.join("cd_edge");
    build(
        &cc(),
        C_FLAGS,
        SANITIZE,
        &root().join("tests/c_abi/cd_edge.c"),
        &exe,
    );
    let text = run_sanitized(&exe, &[]);
    let n = cases(&text);
    assert!(n >= 190, "only {n} cases ran");
    // The statuses an edge input must produce, each at least once.
    for name in [
        "GB_STATUS_OK",
        "GB_STATUS_WIDTH_TOO_SMALL",
        "GB_STATUS_INVALID_ARGUMENT",
        "GB_STATUS_CAPACITY_EXCEEDED",
        "GB_STATUS_CONTACT_CAPACITY_EXCEEDED",
    ] {
        assert!(
            text.contains(&format!("-> {name}\n")),
            "no CD edge case returns {name}"
        );
    }
    // The groups of the driver all ran (their report lines).
    for what in [
        "single disk, theta_c 90",
        "single disk, theta_c 30",
        "single disk, theta_c 10, seed 3",
        "sliding into the pocket",
        "free fall theta 0.5",
        "free fall theta 1",
        "largest dt",
        "density 1e+300",
        "relaxation 1.9",
        "touch 1e-2",
        "mu_s 0",
    ] {
        assert!(text.contains(what), "no `{what}` line in:\n{text}");
    }
}

/// Ignored in the default suite (valgrind is not one of its requirements); the name contains
/// `valgrind_reports_nothing`, the filter `.ci/reliability.sh` runs.
#[test]
#[ignore = "needs valgrind; run by .ci/reliability.sh"]
fn valgrind_reports_nothing_for_cd_edge() {
    let o = out("valgrind");
    let exe = o.join("cd_edge");
    build(
        &cc(),
        C_FLAGS,
        &["-O2", "-g"],
        &root().join("tests/c_abi/cd_edge.c"),
        &exe,
    );
    let text = run_valgrind(&exe, &[]);
    assert!(cases(&text) >= 190);
}

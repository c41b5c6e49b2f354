// SPDX-License-Identifier: MIT OR Apache-2.0
//! CD snapshots through C: `tests/c_abi/cd_snapshot.c` under ASan and UBSan (and, from
//! `valgrind_reports_nothing`, under memcheck).
//!
//! The driver's resumed run must end on the hash the Rust API gives for the same scene
//! (computed here, by this build of the kernel, so a solver change does not break it); every
//! byte flip and truncation it tries must have been refused (counted from the snapshot length
//! it reports), and every `gb_cd_snapshot_*` function must have been refused at least once.

use super::*;

/// The scene run under valgrind: small, since each of the thousands of damaged snapshots
/// compares the whole target block.
pub(super) const VALGRIND_SCENE: CdScene = CdScene {
    width: 6.0,
    theta_c_deg: 30.0,
    seed: 3,
    disks: 6,
    steps: 2,
};

/// Checks what `cd_snapshot.c` printed for `scene`.
pub(super) fn check_output(scene: &CdScene, text: &str) {
    let report = granbed_tests::cd_report(scene);
    let want = report.lines().last().expect("report hash line");
    assert_eq!(
        text.lines().find(|l| l.starts_with("hash=")),
        Some(want),
        "resumed CD run of {:?} vs the Rust API",
        scene.args()
    );
    let last = text.lines().last().unwrap_or_default();
    let n: usize = last
        .strip_prefix("cd_snapshot: ")
        .and_then(|l| l.strip_suffix(" cases passed"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("unexpected end of output: {last}"));
    // "ok every byte of a <len>-byte CD snapshot flipped (...): <k> cases ..."
    let flips = text
        .lines()
        .find(|l| l.starts_with("ok every byte of a "))
        .expect("byte-flip line");
    let len: usize = flips["ok every byte of a ".len()..]
        .split('-')
        .next()
        .and_then(|v| v.parse().ok())
        .expect("snapshot length");
    assert!(len > 500, "snapshot of {len} bytes");
    assert!(
        flips.contains(&format!(": {} cases -> GB_STATUS_BAD_SNAPSHOT", 9 * len)),
        "{flips}"
    );
    assert!(
        text.contains(&format!(
            "(0..{} bytes): {len} cases -> GB_STATUS_BAD_SNAPSHOT",
            len - 1
        )),
        "truncations"
    );
    assert!(n >= 10 * len, "only {n} cases for a {len}-byte snapshot");
    assert!(
        text.lines().filter(|l| l.starts_with("ok forged ")).count() >= 15,
        "forged fields"
    );
    for status in [
        "GB_STATUS_OK",
        "GB_STATUS_NULL_ARGUMENT",
        "GB_STATUS_BUFFER_TOO_SMALL",
        "GB_STATUS_MISALIGNED",
        "GB_STATUS_NOT_INITIALIZED",
        "GB_STATUS_WRONG_KIND",
        "GB_STATUS_INVALID_ARGUMENT",
        "GB_STATUS_BAD_SNAPSHOT",
    ] {
        assert!(
            text.contains(&format!("-> {status}\n")),
            "no cd_snapshot.c case returns {status}"
        );
    }
    assert!(
        text.contains("GB_STATUS_CAPACITY_EXCEEDED)\n"),
        "no capacity refusal"
    );
    for p in header_protos(&header()) {
        if p.name.starts_with("gb_cd_snapshot_") {
            assert!(
                text.lines()
                    .any(|l| l.starts_with(&format!("ok {}(", p.name))
                        && !l.ends_with("-> GB_STATUS_OK")),
                "{} is never refused in cd_snapshot.c",
                p.name
            );
        }
    }
}

#[test]
fn cd_snapshot_under_sanitizers() {
    let o = out("cd_snapshot");
    let exe = o.join("cd_snapshot");
    build(
        &cc(),
        C_FLAGS,
        SANITIZE,
        &root().join("tests/c_abi/cd_snapshot.c"),
        &exe,
    );
    for s in CD_SCENES.iter().chain([&VALGRIND_SCENE]) {
        let a = s.args();
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        check_output(s, &run_sanitized(&exe, &a));
    }
}

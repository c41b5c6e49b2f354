// SPDX-License-Identifier: MIT OR Apache-2.0
//! CD snapshots lose nothing: a CD bed saved at any point of a scripted run (between
//! depositions, while a released disk is still falling, in the middle of a relaxation) and
//! restored continues bit for bit like the uninterrupted run (`CdRef::state_hash`, the
//! quiet-step count, the last step's statistics and what every later call returns); truncated,
//! byte-flipped, wrong-version, wrong-kind and wrong-capacity input is refused and leaves the
//! target bed untouched.
#![cfg(all(feature = "cd", feature = "ca", feature = "snapshot"))]
#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::*;
use granbed::cd::snapshot as cds;
use granbed::cd::{Body, CdContact, Slot, SweepOrder};
use granbed::{BedDef, BedState, Bottom, CdDef, CdLayout, CdState, Disk, Error, Lateral};

/// One call of a scripted run.
#[derive(Clone, Copy, Debug)]
enum Op {
    Deposit(usize),
    Release,
    Step,
    Settle(u32),
    ResetMotion,
    Relax,
}

/// Applies `op` and returns what the call returned, as text (compared between runs).
fn apply(h: &mut HeapCd, op: Op) -> String {
    let mut cd = h.cd();
    match op {
        Op::Deposit(n) => format!("{:?}", cd.deposit(n)),
        Op::Release => format!("{:?}", cd.release()),
        Op::Step => format!("{:?}", cd.step()),
        Op::Settle(n) => {
            let mut s = granbed::cd::RunSummary::default();
            let r = cd.run_until_settled(n, &mut s);
            format!("{r:?} {s:?}")
        }
        Op::ResetMotion => {
            cd.reset_motion();
            String::new()
        }
        Op::Relax => format!("{:?}", cd.relax(&mut [])),
    }
}

/// Everything that must be equal between two runs at the same point.
fn fingerprint(h: &HeapCd) -> (u64, u32, String, String) {
    let v = h.view();
    (
        v.state_hash(),
        v.state().quiet_steps(),
        format!("{:?}", v.state().last_step()),
        format!("{:?}", v.state().counters()),
    )
}

fn save(h: &HeapCd) -> Vec<u8> {
    let v = h.view();
    let mut buf = vec![0u8; cds::size(&v)];
    assert_eq!(cds::save(&v, &mut buf), Ok(buf.len()));
    buf
}

/// A fresh target of `extra` disk places above the base and `contacts` contact places.
fn target(def: &BedDef, cd: &CdDef, extra: usize, contacts: usize) -> (HeapCd, CdLayout) {
    let mut t = HeapCd::new(def, cd, extra, 0);
    let layout = CdLayout::for_def(def, cd, def.base_count() + extra, contacts).unwrap();
    t.contacts = vec![CdContact::ZERO; contacts];
    t.slots = vec![Slot::ZERO; contacts];
    (t, layout)
}

fn restore_into(bytes: &[u8], t: &mut HeapCd, layout: &CdLayout) -> Result<(), Error> {
    cds::restore(
        bytes,
        &mut t.st,
        &mut t.disks,
        &mut t.next,
        &mut t.grid,
        &mut t.cst,
        &mut t.bodies,
        &mut t.contacts,
        &mut t.slots,
        layout,
    )
    .map(|_| ())
}

struct Scene {
    name: &'static str,
    def: BedDef,
    cd: CdDef,
    extra: usize,
    ca: usize,
    ops: Vec<Op>,
}

fn scenes() -> Vec<Scene> {
    use Op::*;
    let base = BedDef {
        width: 8.0,
        theta_c_deg: 30.0,
        seed: 7,
        ..BedDef::default()
    };
    let mut shuffled = CdDef::default();
    shuffled.solver.order = SweepOrder::Shuffled;
    shuffled.mu_s = 0.5;
    let mut deposit = vec![Deposit(4), Release];
    deposit.extend([Step; 4]);
    deposit.extend([Settle(4000), Deposit(2), Release, Step, Step, Deposit(1)]);
    let mut walls = vec![Deposit(3), Release];
    walls.extend([Step; 3]);
    walls.extend([Settle(4000), Release, Step, Settle(4000)]);
    let mut sleeping = CdDef::default();
    sleeping.solver.sleep_steps = 3;
    sleeping.solver.wake = 1e-2;
    let mut sleepy = vec![Deposit(6), Release];
    sleepy.extend([Step; 6]);
    sleepy.extend([
        Settle(4000),
        Deposit(3),
        Release,
        Step,
        Step,
        Step,
        Settle(4000),
    ]);
    let mut relax = vec![ResetMotion];
    relax.extend([Step; 5]);
    relax.extend([Settle(300), Relax]);
    let mut v = vec![
        Scene {
            name: "deposition, periodic, base row, theta_c 30, seed 7",
            def: base,
            cd: CdDef::default(),
            extra: 10,
            ca: 0,
            ops: deposit,
        },
        Scene {
            name: "walls and floor, radii 0.4..0.6, mu_s 0.5, shuffled sweeps",
            def: BedDef {
                lateral: Lateral::Walls,
                bottom: Bottom::Floor,
                radius: 0.4,
                radius_max: 0.6,
                theta_c_deg: 20.0,
                seed: 3,
                ..base
            },
            cd: shuffled,
            extra: 8,
            ca: 0,
            ops: walls,
        },
        Scene {
            name: "relaxation of a 30-disk CA bed",
            def: BedDef {
                theta_c_deg: 60.0,
                seed: 5,
                ..base
            },
            cd: CdDef::default(),
            extra: 30,
            ca: 30,
            ops: relax,
        },
    ];
    // Cuts while disks sleep and wake: the rest counts and the frozen contacts are state
    // (docs/cd.md §11).
    if cfg!(feature = "sleep") {
        v.push(Scene {
            name: "deposition with sleeping (sleep_steps 3, wake 1e-2)",
            def: base,
            cd: sleeping,
            extra: 12,
            ca: 0,
            ops: sleepy,
        });
    }
    v
}

#[test]
#[cfg_attr(
    miri,
    ignore = "CD runs of hundreds of steps; miri_scenes.rs has a tiny one"
)]
fn restored_cd_runs_continue_bit_for_bit_at_every_cut_point() {
    for s in scenes() {
        // The uninterrupted run: the fingerprint after each call and what each call returned.
        let mut full = HeapCd::new(&s.def, &s.cd, s.extra, s.ca);
        let mut marks = vec![fingerprint(&full)];
        let mut outs = Vec::new();
        let mut falling_cuts = 0;
        for &op in &s.ops {
            outs.push(apply(&mut full, op));
            marks.push(fingerprint(&full));
        }
        for cut in 0..=s.ops.len() {
            let mut part = HeapCd::new(&s.def, &s.cd, s.extra, s.ca);
            for &op in &s.ops[..cut] {
                apply(&mut part, op);
            }
            let v = part.view();
            let n = v.bed().disks().len();
            if let Some(b) = v.bodies().get(n.wrapping_sub(1))
                && b.fixed == 0
                && (b.vx * b.vx + b.vy * b.vy).sqrt() > 1e-3
            {
                falling_cuts += 1;
            }
            let bytes = save(&part);
            // Into the same capacities and into larger ones: the same continuation.
            for (extra, contacts) in [(s.extra, part.contacts.len()), (s.extra + 5, 500)] {
                let (mut t, layout) = target(&s.def, &s.cd, extra, contacts);
                restore_into(&bytes, &mut t, &layout).unwrap();
                assert_eq!(fingerprint(&t), marks[cut], "{}: restored at {cut}", s.name);
                for (k, &op) in s.ops[cut..].iter().enumerate() {
                    let out = apply(&mut t, op);
                    assert_eq!(
                        out,
                        outs[cut + k],
                        "{}: call {} after a cut at {cut}",
                        s.name,
                        cut + k
                    );
                    assert_eq!(
                        fingerprint(&t),
                        marks[cut + k + 1],
                        "{}: after call {} from a cut at {cut}",
                        s.name,
                        cut + k
                    );
                }
            }
        }
        if s.ca == 0 {
            assert!(
                falling_cuts >= 2,
                "{}: cuts while a disk falls: {falling_cuts}",
                s.name
            );
        }
    }
}

/// The quiet-step count is part of the snapshot: a cut while the bed is settling makes
/// `run_until_settled` stop on the very step it stops on without the cut.
#[test]
#[cfg_attr(miri, ignore = "CD run")]
fn the_settle_progress_survives_a_cut() {
    let def = BedDef {
        width: 8.0,
        theta_c_deg: 30.0,
        seed: 7,
        ..BedDef::default()
    };
    let cd = CdDef::default();
    let mut h = HeapCd::new(&def, &cd, 6, 0);
    h.cd().deposit(3).unwrap();
    h.cd().release().unwrap();
    // Step until some but not all of the required quiet steps have passed.
    let need = cd.settle.steps;
    let mut guard = 0;
    while h.view().state().quiet_steps() < need / 2 {
        h.cd().step().unwrap();
        guard += 1;
        assert!(guard < 4000, "never quiet");
    }
    let q = h.view().state().quiet_steps();
    assert!(q > 0 && q < need);
    let bytes = save(&h);
    let (mut t, layout) = target(&def, &cd, 6, h.contacts.len());
    restore_into(&bytes, &mut t, &layout).unwrap();
    assert_eq!(t.view().state().quiet_steps(), q);
    let mut a = granbed::cd::RunSummary::default();
    let mut b = granbed::cd::RunSummary::default();
    assert_eq!(h.cd().run_until_settled(100, &mut a), Ok(true));
    assert_eq!(t.cd().run_until_settled(100, &mut b), Ok(true));
    assert_eq!(a.steps, (need - q) as u64);
    assert_eq!(a, b);
    assert_eq!(fingerprint(&h), fingerprint(&t));
}

/// The raw contents of a target, to see that a refused restore wrote nothing.
type Raw = (
    BedState,
    Vec<Disk>,
    Vec<u32>,
    Vec<u32>,
    CdState,
    Vec<Body>,
    Vec<CdContact>,
);

fn raw(t: &HeapCd) -> Raw {
    (
        t.st.clone(),
        t.disks.clone(),
        t.next.clone(),
        t.grid.clone(),
        t.cst.clone(),
        t.bodies.clone(),
        t.contacts.clone(),
    )
}

fn fix_checksum(b: &mut [u8]) {
    let n = b.len();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for chunk in b[..n - 8].chunks(8) {
        let mut w = [0u8; 8];
        w[..chunk.len()].copy_from_slice(chunk);
        for x in w {
            h ^= x as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    b[n - 8..].copy_from_slice(&h.to_le_bytes());
}

#[test]
#[cfg_attr(miri, ignore = "every truncation and bit flip of a snapshot")]
fn damaged_cd_snapshots_are_refused_and_the_target_is_untouched() {
    let def = BedDef {
        width: 8.0,
        theta_c_deg: 30.0,
        seed: 7,
        ..BedDef::default()
    };
    let cd = CdDef::default();
    let mut src = HeapCd::new(&def, &cd, 10, 0);
    src.cd().deposit(5).unwrap();
    src.cd().release().unwrap();
    src.cd().step().unwrap();
    src.cd().step().unwrap();
    let good = save(&src);
    assert!(src.view().contacts().len() > 5);
    // The target: a live CD bed of the same definition with its own history.
    let (mut t, layout) = target(&def, &cd, 10, 3 * 18 + 64);
    t.cd().deposit(2).unwrap();
    let before = raw(&t);
    let hash = t.view().state_hash();
    let refused = |t: &mut HeapCd, bytes: &[u8], want: Error, what: &str| {
        assert_eq!(restore_into(bytes, t, &layout), Err(want), "{what}");
        assert_eq!(
            cds::info(bytes).is_ok(),
            want != Error::BadSnapshot,
            "{what}: info"
        );
        assert_eq!(t.view().state_hash(), hash, "{what}: target changed");
        assert!(raw(t) == before, "{what}: target storage written");
    };
    // Every truncation.
    for n in 0..good.len() {
        refused(
            &mut t,
            &good[..n],
            Error::BadSnapshot,
            &format!("cut at {n}"),
        );
    }
    // Every byte, one bit flipped (the checksum catches it, or a field check does).
    for at in 0..good.len() {
        for bit in [0u8, 5] {
            let mut b = good.clone();
            b[at] ^= 1 << bit;
            refused(
                &mut t,
                &b,
                Error::BadSnapshot,
                &format!("bit {bit} of byte {at}"),
            );
        }
    }
    // Another version, another kind, another layout, checksum put right: refused.
    for (at, v) in [(8usize, 2u32), (8, 0), (12, 1), (12, 3), (16, 0x1234)] {
        let mut b = good.clone();
        b[at..at + 4].copy_from_slice(&v.to_le_bytes());
        fix_checksum(&mut b);
        refused(&mut t, &b, Error::BadSnapshot, &format!("{v} at {at}"));
    }
    // Forged fields that pass the checksum: a NaN velocity, an impulse index past the bodies,
    // contacts out of order, a base disk moved, a mobile base disk, a NaN CD definition.
    let fixed = 32 + 172 + 208 + 24 + 8 + 64 + 72;
    let len = src.view().bed().disks().len();
    let bodies_at = fixed + 24 * len;
    let contacts_at = bodies_at + 56 * len;
    let nc = src.view().contacts().len();
    let forge = |at: usize, bytes: &[u8]| {
        let mut b = good.clone();
        b[at..at + bytes.len()].copy_from_slice(bytes);
        fix_checksum(&mut b);
        b
    };
    for (what, b) in [
        (
            "NaN vx",
            forge(bodies_at + 56 * (len - 1), &f64::NAN.to_le_bytes()),
        ),
        (
            "contact i past bodies",
            forge(contacts_at, &(len as u32).to_le_bytes()),
        ),
        (
            "contact j past bodies",
            forge(contacts_at + 4, &(len as u32 + 7).to_le_bytes()),
        ),
        ("duplicate contact", {
            let mut b = good.clone();
            let (a, c) = (contacts_at + 64 * (nc - 2), contacts_at + 64 * (nc - 1));
            let first: Vec<u8> = b[a..a + 64].to_vec();
            b[c..c + 64].copy_from_slice(&first);
            fix_checksum(&mut b);
            b
        }),
        (
            "base disk moved",
            forge(32 + 172 + 208 + 24 + 8 + 64 + 72, &0.75f64.to_le_bytes()),
        ),
        (
            "base body mobile",
            forge(bodies_at + 48, &0u32.to_le_bytes()),
        ),
        ("NaN dt", forge(32 + 172 + 16, &f64::NAN.to_le_bytes())),
        (
            "sky-high disk",
            forge(fixed + 24 * (len - 1) + 8, &1e91f64.to_le_bytes()),
        ),
        (
            "NaN impulse",
            forge(contacts_at + 16 + 24, &f64::NAN.to_le_bytes()),
        ),
        (
            "steps u64::MAX",
            forge(32 + 172 + 208 + 24 + 8, &u64::MAX.to_le_bytes()),
        ),
    ] {
        refused(&mut t, &b, Error::BadSnapshot, what);
    }
    // A CA snapshot is not a CD snapshot, and the CA reader refuses a CD one.
    let mut ca = vec![0u8; granbed::snapshot::size(&src.bed())];
    granbed::snapshot::save(&src.bed(), &mut ca).unwrap();
    refused(&mut t, &ca, Error::BadSnapshot, "CA snapshot");
    assert_eq!(granbed::snapshot::info(&good), Err(Error::BadSnapshot));
    // Too few disk places, too few contact places: CapacityExceeded, nothing written.
    let small = CdLayout::for_def(&def, &cd, len - 1, 500).unwrap();
    let mut t2 = HeapCd::new(&def, &cd, len - 1 - def.base_count(), 0);
    let before2 = raw(&t2);
    assert_eq!(
        restore_into(&good, &mut t2, &small),
        Err(Error::CapacityExceeded)
    );
    assert!(raw(&t2) == before2);
    let few = CdLayout::for_def(&def, &cd, def.base_count() + 10, nc - 1).unwrap();
    let (mut t3, _) = target(&def, &cd, 10, nc - 1);
    let before3 = raw(&t3);
    assert_eq!(
        restore_into(&good, &mut t3, &few),
        Err(Error::CapacityExceeded)
    );
    assert!(raw(&t3) == before3);
    // Arrays shorter than the layout says: StorageTooSmall, nothing written.
    let (mut t4, l4) = target(&def, &cd, 10, 200);
    t4.slots.truncate(100);
    let before4 = raw(&t4);
    assert_eq!(
        restore_into(&good, &mut t4, &l4),
        Err(Error::StorageTooSmall)
    );
    assert!(raw(&t4) == before4);
    // A buffer too short for the snapshot: StorageTooSmall, nothing written.
    let mut short = vec![0xAAu8; good.len() - 1];
    assert_eq!(
        cds::save(&src.view(), &mut short),
        Err(Error::StorageTooSmall)
    );
    assert!(short.iter().all(|&b| b == 0xAA));
    // The good bytes still restore over the same target, to the saved bed.
    restore_into(&good, &mut t, &layout).unwrap();
    assert_eq!(t.view().state_hash(), src.view().state_hash());
    let i = cds::info(&good).unwrap();
    assert_eq!((i.len, i.contacts), (len, nc));
}

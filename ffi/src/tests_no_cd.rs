// SPDX-License-Identifier: MIT OR Apache-2.0
//! A build without the `cd` feature: every `gb_cd_*` function returns
//! `GB_STATUS_UNSUPPORTED`, even with good arguments
//! (`cargo test -p granbed-ffi --no-default-features --features ca,metrics,snapshot`).

use crate::bed::*;
use crate::cd::*;
use crate::def::*;
use crate::status::GbStatus;
use core::ptr::{null, null_mut};

#[test]
fn every_cd_function_is_unsupported() {
    let d = gb_bed_def_default();
    let c = gb_cd_def_default();
    assert_eq!(c.cookie, 0);
    assert_eq!(gb_cd_align(), gb_bed_align());
    let mut mem = [0u64; 64];
    let m = mem.as_mut_ptr();
    let (mut n, mut h, mut b, mut v) = (0usize, 0u64, null_mut(), null());
    // Safety: every pointer is NULL or a live local; nothing is dereferenced.
    unsafe {
        let bed = m.cast::<GbCdBed>();
        for s in [
            gb_cd_size(&d, &c, 100, 100, &mut n),
            gb_cd_init(m.cast(), 512, &d, &c, 100, 100, 0, &mut b),
            gb_cd_deinit(bed),
            gb_cd_as_bed(bed, &mut v),
            gb_cd_set_def(bed, &c),
            gb_cd_step(bed, &mut GbStepStats::default()),
            gb_cd_deposit(bed, 1, &mut GbRunSummary::default()),
            gb_cd_relax(bed, null_mut(), 0, &mut GbRelaxSummary::default()),
            gb_cd_release(bed, &mut n),
            gb_cd_run_until_settled(bed, 1, &mut GbRunSummary::default(), &mut 0),
            gb_cd_counters(bed, &mut GbCdCounters::default()),
            gb_cd_last_step(bed, &mut GbStepStats::default()),
            gb_cd_info(bed, &mut GbCdInfo::default()),
            gb_cd_state_hash(bed, &mut h),
            gb_cd_force_bearing(bed, 1e-6, &mut n),
            gb_cd_bodies(bed, null_mut(), 0, &mut n),
            gb_cd_forces(bed, null_mut(), 0, &mut n),
            gb_cd_net_forces(bed, null_mut(), 0, &mut n),
        ] {
            assert_eq!(s, GbStatus::Unsupported);
        }
    }
    assert_eq!((n, h), (0, 0));
    assert!(b.is_null() && v.is_null());
}

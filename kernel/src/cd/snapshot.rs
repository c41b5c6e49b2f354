// SPDX-License-Identifier: MIT OR Apache-2.0
//! Byte snapshots of a contact-dynamics bed: everything a CD bed is — the bed (definition,
//! disks, streams, counters), the bodies, the contact list with its impulses (the warm start of
//! the next step), and the [`CdState`] record (definition, counters, quiet-step count, the SWEEP
//! stream, the last step's statistics) — into a caller buffer, and back, so that a restored bed
//! continues bit for bit like the uninterrupted one.
//!
//! The format is the kernel's snapshot format (`crate::snapshot`: magic `b"GRANBED\0"`, format
//! version 1, kind, layout hash, payload length, payload, FNV-1a 64 checksum of everything
//! before it) with kind [`KIND_CD`] = 2 and its own layout hash ([`layout_hash`]), so a reader of
//! CA snapshots refuses a CD snapshot (wrong kind) and the other way round. Payload, all
//! little-endian:
//!
//! | bytes | field |
//! | --- | --- |
//! | 172 | the bed, exactly as in a CA snapshot (written and read by the same code, `crate::snapshot::format`): definition, capacity, grid, counts, stream draws, CA counters |
//! | 204 | the `CdDef`: 18 f64, 15 u32 (enums as their index) |
//! | 24 | contact capacity, contacts, bodies, `contacts_needed`, quiet steps, pad (u32) |
//! | 8 | SWEEP stream draws |
//! | 64 | the 8 `CdCounters` |
//! | 72 | the last `StepStats`: 5 f64, 8 u32 |
//! | 24 len | disks (x, y, r) |
//! | 56 bodies | bodies (vx, vy, w, angle, ux, uy: f64; fixed, rest: u32) |
//! | 64 contacts | contacts (i, j, image, case: u32; nx, ny, gap, pn, pt, m: f64) |
//!
//! Not saved, because it is rebuilt exactly or is scratch: the grid (rebuilt by inserting disks
//! `0..len` in order, which is the order both the CD step's rebuild and every insertion use),
//! the derived units (recomputed from the definition), the streams' internal state (PCG
//! jump-ahead from seed, id and draw count), the per-step [`Slot`] scratch and the
//! bodies' Krylov scratch (overwritten before use in every step).
//!
//! A deposition call (`CdMut::deposit(n)`) is one call: a snapshot is taken between calls. To cut
//! a deposition while a released disk is still falling, drive it with `release`, `step` and
//! `run_until_settled`: the quiet-step count is saved, so `run_until_settled` after a restore
//! stops on the same step as without the cut.
//!
//! [`restore`] reads and checks everything before writing anything; a truncated, corrupted,
//! wrong-version, wrong-kind or wrong-layout snapshot is `BadSnapshot`, a target with too few
//! disk or contact places `CapacityExceeded`, storage shorter than its layout `StorageTooSmall`,
//! and in every case the target storage is left untouched.

use super::def::{
    CdDef, ClosingLaw, Preconditioner, RollingRadius, SettleDef, SolverDef, SweepOrder, Units,
};
use super::state::{
    Body, CdContact, CdCounters, CdLayout, CdMut, CdRef, CdState, FLOOR, Slot, StepStats,
    WALL_LEFT, WALL_RIGHT,
};
use crate::def::{BedDef, Bottom, Lateral};
use crate::error::Error;
use crate::rng::{self, Stream};
use crate::snapshot::format::{
    self, BED_PAYLOAD, BedPart, DISK_BYTES, HEADER, Reader, Writer, bed_layout,
};
use crate::storage::{BedState, Disk};

/// Kind tag of a contact-dynamics bed.
pub const KIND_CD: u32 = 2;

const DEF_PAYLOAD: usize = 18 * 8 + 16 * 4;
const STATE_PAYLOAD: usize = 6 * 4 + 8 + 8 * 8 + 5 * 8 + 8 * 4;
const FIXED_PAYLOAD: usize = BED_PAYLOAD + DEF_PAYLOAD + STATE_PAYLOAD;
const BODY_BYTES: usize = 6 * 8 + 2 * 4;
const CONTACT_BYTES: usize = 4 * 4 + 6 * 8;

/// The field list of the version-1 CD payload; its hash is the layout hash.
const LAYOUT: &str = concat!(
    "v1 cd: bed[",
    bed_layout!(),
    "] cddef[diameter_m gravity dt v_max theta density mu_s alert_margin push_out tolerance max_factor \
relaxation speed release_gap touch projection sleep_speed wake:f64 rolling_radius max_sweeps order check_interval \
stall_sweeps cold_max_sweeps krylov krylov_every steps max_steps relax_max_steps krylov_growth \
projection_sweeps closing sleep_steps preconditioner:u32] \
state[contact_capacity n_contacts bodies_len contacts_needed quiet pad:u32 sweep:u64 \
counters[steps sweeps unconverged stalled speed_clamps settle_cap_hits released \
capacity_refusals]:u64 last[residual residual_max penetration_max kinetic_energy \
max_speed:f64 sweeps contacts active rolling converged stalled clamped krylov_iterations:u32]] \
disks:len*(x y r):f64 bodies:bodies_len*(vx vy w angle ux uy:f64 fixed rest:u32) \
contacts:n_contacts*(i j image case:u32 nx ny gap pn pt m:f64)"
);

/// Hash of the CD payload's field list (FNV-1a 64): a reader of another layout refuses.
pub fn layout_hash() -> u64 {
    format::layout_hash(LAYOUT)
}

/// Bytes a snapshot of `cd` takes.
pub fn size(cd: &CdRef<'_>) -> usize {
    HEADER
        + FIXED_PAYLOAD
        + DISK_BYTES * cd.bed.disks().len()
        + BODY_BYTES * cd.bodies.len()
        + CONTACT_BYTES * cd.contacts.len()
        + 8
}

fn write_def(w: &mut Writer<'_>, d: &CdDef) {
    // Exhaustive destructuring: a new field of CdDef, SolverDef or SettleDef does not compile
    // until it is saved here (and the layout string and the version say so).
    let CdDef {
        diameter_m,
        gravity,
        dt,
        v_max,
        theta,
        density,
        mu_s,
        rolling_radius,
        alert_margin,
        push_out,
        touch,
        projection,
        closing,
        solver,
        settle,
    } = *d;
    let SolverDef {
        tolerance,
        max_factor,
        max_sweeps,
        relaxation,
        order,
        check_interval,
        stall_sweeps,
        cold_max_sweeps,
        krylov,
        krylov_every,
        krylov_growth,
        preconditioner,
        projection_sweeps,
        sleep_steps,
        sleep_speed,
        wake,
    } = solver;
    let SettleDef {
        speed,
        steps,
        max_steps,
        relax_max_steps,
        release_gap,
    } = settle;
    for v in [
        diameter_m,
        gravity,
        dt,
        v_max,
        theta,
        density,
        mu_s,
        alert_margin,
        push_out,
        tolerance,
        max_factor,
        relaxation,
        speed,
        release_gap,
        touch,
        projection,
        sleep_speed,
        wake,
    ] {
        w.f64(v);
    }
    let rr = match rolling_radius {
        RollingRadius::Candidate => 0,
        RollingRadius::Reduced => 1,
        RollingRadius::Mean => 2,
        RollingRadius::Max => 3,
    };
    let ord = match order {
        SweepOrder::Forward => 0,
        SweepOrder::Alternating => 1,
        SweepOrder::Shuffled => 2,
    };
    let closing = match closing {
        ClosingLaw::Frictionless => 0,
        ClosingLaw::Full => 1,
    };
    let preconditioner = match preconditioner {
        Preconditioner::BlockJacobi => 0,
        Preconditioner::Tree => 1,
    };
    for v in [
        rr,
        max_sweeps,
        ord,
        check_interval,
        stall_sweeps,
        cold_max_sweeps,
        krylov,
        krylov_every,
        steps,
        max_steps,
        relax_max_steps,
        krylov_growth,
        projection_sweeps,
        closing,
        sleep_steps,
        preconditioner,
    ] {
        w.u32(v);
    }
}

fn read_def(r: &mut Reader<'_>) -> Result<CdDef, Error> {
    let mut f = [0.0f64; 18];
    for v in f.iter_mut() {
        *v = r.f64()?;
    }
    let mut u = [0u32; 16];
    for v in u.iter_mut() {
        *v = r.u32()?;
    }
    let rolling_radius = match u[0] {
        0 => RollingRadius::Candidate,
        1 => RollingRadius::Reduced,
        2 => RollingRadius::Mean,
        3 => RollingRadius::Max,
        _ => return Err(Error::BadSnapshot),
    };
    let order = match u[2] {
        0 => SweepOrder::Forward,
        1 => SweepOrder::Alternating,
        2 => SweepOrder::Shuffled,
        _ => return Err(Error::BadSnapshot),
    };
    let closing = match u[13] {
        0 => ClosingLaw::Frictionless,
        1 => ClosingLaw::Full,
        _ => return Err(Error::BadSnapshot),
    };
    let preconditioner = match u[15] {
        0 => Preconditioner::BlockJacobi,
        1 => Preconditioner::Tree,
        _ => return Err(Error::BadSnapshot),
    };
    Ok(CdDef {
        diameter_m: f[0],
        gravity: f[1],
        dt: f[2],
        v_max: f[3],
        theta: f[4],
        density: f[5],
        mu_s: f[6],
        rolling_radius,
        alert_margin: f[7],
        push_out: f[8],
        touch: f[14],
        projection: f[15],
        closing,
        solver: SolverDef {
            tolerance: f[9],
            max_factor: f[10],
            max_sweeps: u[1],
            relaxation: f[11],
            order,
            check_interval: u[3],
            stall_sweeps: u[4],
            cold_max_sweeps: u[5],
            krylov: u[6],
            krylov_every: u[7],
            krylov_growth: u[11],
            preconditioner,
            projection_sweeps: u[12],
            sleep_steps: u[14],
            sleep_speed: f[16],
            wake: f[17],
        },
        settle: SettleDef {
            speed: f[12],
            steps: u[8],
            max_steps: u[9],
            relax_max_steps: u[10],
            release_gap: f[13],
        },
    })
}

/// Writes a snapshot of `cd` into `out`; returns the bytes written.
/// `Err(StorageTooSmall)` (nothing written) when `out` is shorter than [`size`].
pub fn save(cd: &CdRef<'_>, out: &mut [u8]) -> Result<usize, Error> {
    let n = size(cd);
    if out.len() < n {
        return Err(Error::StorageTooSmall);
    }
    let st = cd.st;
    let mut w = Writer::start(&mut out[..n], KIND_CD, layout_hash());
    format::write_bed(&mut w, cd.bed.state());
    write_def(&mut w, &st.def);
    for v in [
        st.contact_capacity,
        cd.contacts.len() as u32,
        cd.bodies.len() as u32,
        st.contacts_needed,
        st.quiet,
        0,
    ] {
        w.u32(v);
    }
    w.u64(st.sweep.draws());
    let CdCounters {
        steps,
        sweeps,
        unconverged_steps,
        stalled_steps,
        speed_clamps,
        settle_cap_hits,
        released,
        capacity_refusals,
    } = st.counters;
    for v in [
        steps,
        sweeps,
        unconverged_steps,
        stalled_steps,
        speed_clamps,
        settle_cap_hits,
        released,
        capacity_refusals,
    ] {
        w.u64(v);
    }
    let StepStats {
        residual,
        residual_max,
        penetration_max,
        kinetic_energy,
        max_speed,
        sweeps,
        contacts,
        active,
        rolling,
        converged,
        stalled,
        clamped,
        krylov_iterations,
    } = st.last;
    for v in [
        residual,
        residual_max,
        penetration_max,
        kinetic_energy,
        max_speed,
    ] {
        w.f64(v);
    }
    for v in [
        sweeps,
        contacts,
        active,
        rolling,
        converged,
        stalled,
        clamped,
        krylov_iterations,
    ] {
        w.u32(v);
    }
    format::write_disks(&mut w, cd.bed.disks());
    for b in cd.bodies {
        for v in [b.vx, b.vy, b.w, b.angle, b.ux, b.uy] {
            w.f64(v);
        }
        w.u32(b.fixed);
        w.u32(b.rest);
    }
    for k in cd.contacts {
        w.u32(k.i);
        w.u32(k.j);
        w.u32(k.image as u32);
        w.u32(k.case);
        for v in [k.nx, k.ny, k.gap, k.pn, k.pt, k.m] {
            w.f64(v);
        }
    }
    w.seal();
    Ok(n)
}

/// What a CD snapshot holds, read and checked by [`info`] without writing anything.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CdInfo {
    /// The bed definition.
    pub bed_def: BedDef,
    /// The CD definition.
    pub cd_def: CdDef,
    /// Disks in the saved bed, base included: the smallest disk capacity it restores into.
    pub len: usize,
    /// Disk capacity of the saved bed.
    pub capacity: usize,
    /// Contacts in the saved list: the smallest contact capacity it restores into.
    pub contacts: usize,
    /// Contact capacity of the saved bed.
    pub contact_capacity: usize,
}

/// Everything [`restore`] needs from the bytes, all checked.
struct Parsed {
    info: CdInfo,
    bed: BedPart,
    bodies_len: u32,
    contacts_needed: u32,
    quiet: u32,
    sweep_draws: u64,
    counters: CdCounters,
    last: StepStats,
    /// Byte offset of the first disk.
    disks_at: usize,
}

/// Reads and checks a CD snapshot: format, checksum, both definitions, counts, every disk, body
/// and contact. `Ok` means [`restore`] succeeds into any storage made for `info.bed_def` and
/// `info.cd_def` with room for `info.len` disks and `info.contacts` contacts.
pub fn info(bytes: &[u8]) -> Result<CdInfo, Error> {
    parse(bytes).map(|p| p.info)
}

/// Counters no real run reaches (2^62): a forged counter above it could overflow a later
/// addition.
const COUNTER_MAX: u64 = 1 << 62;

fn parse(bytes: &[u8]) -> Result<Parsed, Error> {
    let bad = Error::BadSnapshot;
    let (mut r, plen) = Reader::open(bytes, KIND_CD, layout_hash(), FIXED_PAYLOAD)?;
    let bed = format::read_bed(&mut r, KIND_CD)?;
    let bed_def = bed.def;
    let (len, deposited) = (bed.len, (bed.len - bed.n_base) as u64);
    // The CD definition and state.
    let cd_def = read_def(&mut r)?;
    cd_def.validate(&bed_def).map_err(|_| bad)?;
    let (ccap, nc, nbod) = (r.u32()?, r.u32()?, r.u32()?);
    let (contacts_needed, quiet) = (r.u32()?, r.u32()?);
    if r.u32()? != 0 {
        return Err(bad);
    }
    let sweep_draws = r.u64()?;
    let mut k = [0u64; 8];
    for v in k.iter_mut() {
        *v = r.u64()?;
    }
    let counters = CdCounters {
        steps: k[0],
        sweeps: k[1],
        unconverged_steps: k[2],
        stalled_steps: k[3],
        speed_clamps: k[4],
        settle_cap_hits: k[5],
        released: k[6],
        capacity_refusals: k[7],
    };
    if k.iter().any(|&v| v > COUNTER_MAX)
        || counters.unconverged_steps > counters.steps
        || counters.stalled_steps > counters.unconverged_steps
        || counters.released > deposited
        || counters.settle_cap_hits > counters.released
        || sweep_draws > COUNTER_MAX
    {
        return Err(bad);
    }
    let lf = [r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?];
    let mut lu = [0u32; 8];
    for v in lu.iter_mut() {
        *v = r.u32()?;
    }
    let last = StepStats {
        residual: lf[0],
        residual_max: lf[1],
        penetration_max: lf[2],
        kinetic_energy: lf[3],
        max_speed: lf[4],
        sweeps: lu[0],
        contacts: lu[1],
        active: lu[2],
        rolling: lu[3],
        converged: lu[4],
        stalled: lu[5],
        clamped: lu[6],
        krylov_iterations: lu[7],
    };
    // Statistics are reported, never used by a step: NaN is allowed (an unconverged step of a
    // scene without contacts reports finite values, but nothing depends on it).
    if ccap as usize > u32::MAX as usize / 2 || nc > ccap || nbod > len {
        return Err(bad);
    }
    let need = (len as usize)
        .checked_mul(DISK_BYTES)
        .and_then(|a| a.checked_add((nbod as usize).checked_mul(BODY_BYTES)?))
        .and_then(|a| a.checked_add((nc as usize).checked_mul(CONTACT_BYTES)?))
        .and_then(|a| a.checked_add(FIXED_PAYLOAD))
        .ok_or(bad)?;
    if need != plen {
        return Err(bad);
    }
    // Disks: at a height `add_disk` accepts (`state::height_bound`).
    let gap = cd_def.settle.release_gap;
    let disks_at = format::check_disks(&mut r, &bed, bed_def.max_radius(), |i, y| {
        y.abs() <= super::state::height_bound(&bed_def, gap, i)
    })?;
    // Bodies: finite; the base row fixed; fixed disks at rest.
    let bodies_at = r.at;
    for i in 0..nbod as usize {
        let b = read_body(&mut r)?;
        let ok = [b.vx, b.vy, b.w, b.angle, b.ux, b.uy]
            .iter()
            .all(|x| x.is_finite())
            && b.fixed <= 1
            && (b.fixed == 0 || b.rest == 0)
            && (i >= bed.n_base as usize || b.fixed == 1)
            && (b.fixed == 0 || (b.vx == 0.0 && b.vy == 0.0 && b.w == 0.0));
        if !ok {
            return Err(bad);
        }
    }
    let body_fixed = |i: u32| -> Result<bool, Error> {
        let at = bodies_at + i as usize * BODY_BYTES + 48;
        let mut rr = Reader { buf: bytes, at };
        Ok(rr.u32()? != 0)
    };
    // Contacts: indices of bodies, a mobile candidate, walls only where the bed has them,
    // images -1, 0, 1 (0 for walls), a known case, finite values, keys strictly increasing.
    let walls = bed_def.lateral == Lateral::Walls;
    let floor = bed_def.bottom == Bottom::Floor;
    let mut prev: Option<(u32, u32, i32)> = None;
    for _ in 0..nc {
        let c = read_contact(&mut r)?;
        let j_ok = match c.j {
            WALL_LEFT | WALL_RIGHT => walls && c.image == 0,
            FLOOR => floor && c.image == 0,
            j => j < nbod && j != c.i && (-1..=1).contains(&c.image),
        };
        let ok = c.i < nbod
            && j_ok
            && !body_fixed(c.i)?
            && (c.case as usize) < super::local::Case::ALL.len()
            && [c.nx, c.ny, c.gap, c.pn, c.pt, c.m]
                .iter()
                .all(|x| x.is_finite());
        if !ok {
            return Err(bad);
        }
        let key = c.key();
        if prev.is_some_and(|p| p >= key) {
            return Err(bad);
        }
        prev = Some(key);
    }
    Ok(Parsed {
        info: CdInfo {
            bed_def,
            cd_def,
            len: len as usize,
            capacity: bed.capacity as usize,
            contacts: nc as usize,
            contact_capacity: ccap as usize,
        },
        bed,
        bodies_len: nbod,
        contacts_needed,
        quiet,
        sweep_draws,
        counters,
        last,
        disks_at,
    })
}

/// Restores a CD snapshot into caller storage made for `layout` (its disk capacity must hold the
/// saved disks and its contact capacity the saved contacts; larger capacities continue the same
/// way). Every array and both states are written only when every check has passed; on error
/// the target is untouched.
#[allow(clippy::too_many_arguments)]
pub fn restore<'a>(
    bytes: &[u8],
    bed_state: &'a mut BedState,
    disks: &'a mut [Disk],
    next: &'a mut [u32],
    grid: &'a mut [u32],
    state: &'a mut CdState,
    bodies: &'a mut [Body],
    contacts: &'a mut [CdContact],
    slots: &'a mut [Slot],
    layout: &CdLayout,
) -> Result<CdMut<'a>, Error> {
    let p = parse(bytes)?;
    let i = p.info;
    let mut bst = BedState::new(&i.bed_def, &layout.bed).map_err(|_| Error::BadSnapshot)?;
    let mut cst = CdState::new(&i.bed_def, &i.cd_def, layout).map_err(|_| Error::BadSnapshot)?;
    if i.len > layout.bed.capacity || i.contacts > layout.contacts {
        return Err(Error::CapacityExceeded);
    }
    let lb = &layout.bed;
    if disks.len() < lb.capacity
        || next.len() < lb.capacity
        || grid.len() < lb.grid_words
        || bodies.len() < lb.capacity
        || contacts.len() < layout.contacts
        || slots.len() < layout.contacts
    {
        return Err(Error::StorageTooSmall);
    }
    // All checks passed: write.
    let seed = i.bed_def.seed;
    p.bed.apply(&mut bst);
    cst.u = Units::new(&i.cd_def, &i.bed_def);
    cst.n_contacts = i.contacts as u32;
    cst.bodies_len = p.bodies_len;
    cst.contacts_needed = p.contacts_needed;
    cst.quiet = p.quiet;
    cst.sweep = Stream::at(seed, rng::SWEEP, p.sweep_draws);
    cst.counters = p.counters;
    cst.last = p.last;
    let mut r = Reader {
        buf: bytes,
        at: p.disks_at + DISK_BYTES * i.len,
    };
    for b in bodies[..p.bodies_len as usize].iter_mut() {
        *b = read_body(&mut r)?;
    }
    for c in contacts[..i.contacts].iter_mut() {
        *c = read_contact(&mut r)?;
    }
    *state = cst;
    *bed_state = bst;
    let bed = format::install_bed(bytes, p.disks_at, bed_state, disks, next, grid)?;
    CdMut::attach(bed, state, bodies, contacts, slots)
}

/// Reads a body as [`save`] writes it (the Krylov scratch is not saved: zero).
fn read_body(r: &mut Reader<'_>) -> Result<Body, Error> {
    Ok(Body {
        vx: r.f64()?,
        vy: r.f64()?,
        w: r.f64()?,
        angle: r.f64()?,
        ux: r.f64()?,
        uy: r.f64()?,
        fixed: r.u32()?,
        rest: r.u32()?,
        work: [0.0; super::state::WORK],
    })
}

/// Reads a contact as [`save`] writes it.
fn read_contact(r: &mut Reader<'_>) -> Result<CdContact, Error> {
    Ok(CdContact {
        i: r.u32()?,
        j: r.u32()?,
        image: r.u32()? as i32,
        case: r.u32()?,
        nx: r.f64()?,
        ny: r.f64()?,
        gap: r.f64()?,
        pn: r.f64()?,
        pt: r.f64()?,
        m: r.f64()?,
    })
}

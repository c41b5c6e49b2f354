! SPDX-License-Identifier: MIT OR Apache-2.0
!
! granbed.f90: Fortran 2008 interface to include/granbed.h over iso_c_binding.
!
! Written by hand, one interface per function of the header, in the header's order; the test
! suite (crate granbed-tests) checks every name, argument and constant against granbed.h and
! every derived type's size and offsets against C, so an interface that drifts from the header
! fails the build instead of silently passing wrong arguments.
!
! Mapping of the C types:
!   GbStatus (uint32_t) result      -> integer(c_int32_t)   (compare with the GB_STATUS_* values)
!   uint32_t / size_t by value      -> integer(c_int32_t) / integer(c_size_t), value
!   const struct GbX *def           -> type(GbX), intent(in)
!   struct GbX *out, size_t *out,   -> type(GbX) / integer(c_size_t) / integer(c_int64_t),
!   uint64_t *out  (one value)         intent(out)
!   GbBed *, void *mem, buffers     -> type(c_ptr), value   (c_loc(x), or c_null_ptr)
!   GbBed **out                     -> type(c_ptr), intent(out)
!   const char * result             -> type(c_ptr)          (gb_string() makes it a string)
! uint64_t values (seed, counters, hash) are integer(c_int64_t): same bits, signed reading.
!
! Compile: gfortran -std=f2018 -Wall -Wextra -fimplicit-none -Werror -c include/granbed.f90
module granbed
    use, intrinsic :: iso_c_binding, only: c_char, c_double, c_int32_t, c_int64_t, c_ptr, &
        c_size_t, c_associated, c_f_pointer
    implicit none
    private

    !> Version of the library this module belongs to (equal to the header's macros).
    integer, parameter, public :: GB_VERSION_MAJOR = 0
    integer, parameter, public :: GB_VERSION_MINOR = 1
    integer, parameter, public :: GB_VERSION_PATCH = 0
    character(len=*), parameter, public :: GB_VERSION_STRING = "0.1.0"

    !> GbStatus: the result of every fallible function (0 = success).
    integer(c_int32_t), parameter, public :: GB_STATUS_OK = 0_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_NULL_ARGUMENT = 1_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_BUFFER_TOO_SMALL = 2_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_MISALIGNED = 3_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_NOT_INITIALIZED = 4_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_UNINITIALIZED_DEF = 5_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_INVALID_ENUM = 6_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_UNSUPPORTED = 7_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_PANIC = 8_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_WRONG_KIND = 9_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_CONTACT_CAPACITY_EXCEEDED = 10_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_NON_FINITE = 100_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_THETA_OUT_OF_RANGE = 101_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_INVALID_RADIUS = 102_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_WIDTH_TOO_SMALL = 103_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_WIDTH_NOT_MULTIPLE = 104_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_INVALID_ARGUMENT = 105_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_CAPACITY_EXCEEDED = 106_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_STORAGE_TOO_SMALL = 107_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_BAND_EMPTY = 108_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_BAD_SNAPSHOT = 109_c_int32_t
    integer(c_int32_t), parameter, public :: GB_STATUS_INVARIANT = 110_c_int32_t

    !> GbLateral, GbBottom, GbBand: values of the enum-valued uint32_t fields.
    integer(c_int32_t), parameter, public :: GB_LATERAL_PERIODIC = 0_c_int32_t
    integer(c_int32_t), parameter, public :: GB_LATERAL_WALLS = 1_c_int32_t
    integer(c_int32_t), parameter, public :: GB_BOTTOM_BASE_ROW = 0_c_int32_t
    integer(c_int32_t), parameter, public :: GB_BOTTOM_FLOOR = 1_c_int32_t
    integer(c_int32_t), parameter, public :: GB_BAND_STANDARD = 0_c_int32_t
    integer(c_int32_t), parameter, public :: GB_BAND_BOTTOM70 = 1_c_int32_t

    !> GbRollingRadius, GbSweepOrder, GbClosingLaw, GbPreconditioner: values of
    !> GbCdDef%rolling_radius, GbCdDef%order, GbCdDef%closing and GbCdDef%preconditioner.
    integer(c_int32_t), parameter, public :: GB_ROLLING_RADIUS_CANDIDATE = 0_c_int32_t
    integer(c_int32_t), parameter, public :: GB_ROLLING_RADIUS_REDUCED = 1_c_int32_t
    integer(c_int32_t), parameter, public :: GB_ROLLING_RADIUS_MEAN = 2_c_int32_t
    integer(c_int32_t), parameter, public :: GB_ROLLING_RADIUS_MAX = 3_c_int32_t
    integer(c_int32_t), parameter, public :: GB_SWEEP_ORDER_FORWARD = 0_c_int32_t
    integer(c_int32_t), parameter, public :: GB_SWEEP_ORDER_ALTERNATING = 1_c_int32_t
    integer(c_int32_t), parameter, public :: GB_SWEEP_ORDER_SHUFFLED = 2_c_int32_t
    integer(c_int32_t), parameter, public :: GB_CLOSING_LAW_FRICTIONLESS = 0_c_int32_t
    integer(c_int32_t), parameter, public :: GB_CLOSING_LAW_FULL = 1_c_int32_t
    integer(c_int32_t), parameter, public :: GB_PRECONDITIONER_BLOCK_JACOBI = 0_c_int32_t
    integer(c_int32_t), parameter, public :: GB_PRECONDITIONER_TREE = 1_c_int32_t

    !> Everything a bed is made from; get one from gb_bed_def_default() (units: diameters,
    !> degrees; see granbed.h for ranges and defaults).
    type, bind(C), public :: GbBedDef
        real(c_double) :: width
        real(c_double) :: radius
        real(c_double) :: radius_max
        real(c_double) :: base_radius
        real(c_double) :: theta_c_deg
        integer(c_int64_t) :: seed
        integer(c_int32_t) :: grid_rows
        integer(c_int32_t) :: lateral
        integer(c_int32_t) :: bottom
        integer(c_int32_t) :: cookie
    end type GbBedDef

    !> Options of gb_bed_measure, gb_bed_contacts, gb_bed_angle_histogram; get one from
    !> gb_metrics_def_default().
    type, bind(C), public :: GbMetricsDef
        real(c_double) :: contact_tol
        integer(c_int32_t) :: samples_per_d
        integer(c_int32_t) :: band
        integer(c_int32_t) :: cookie
        integer(c_int32_t) :: reserved
    end type GbMetricsDef

    !> How the deposited disks came to rest (cumulative).
    type, bind(C), public :: GbCounters
        integer(c_int64_t) :: stuck_first
        integer(c_int64_t) :: stuck_after_fall
        integer(c_int64_t) :: stuck_second
        integer(c_int64_t) :: local_min
        integer(c_int64_t) :: floor
        integer(c_int64_t) :: rolled
        integer(c_int64_t) :: fell_off
        integer(c_int64_t) :: event_cap
    end type GbCounters

    !> Everything gb_bed_measure reports. p(q) and p_bulk(q) are indexed by q = 0..7 as in C.
    type, bind(C), public :: GbMetrics
        integer(c_int64_t) :: deposited
        integer(c_int64_t) :: contacts
        real(c_double) :: z
        real(c_double) :: p(0:7)
        integer(c_int64_t) :: bulk_disks
        real(c_double) :: z_bulk
        real(c_double) :: p_bulk(0:7)
        real(c_double) :: fabric(3)
        real(c_double) :: anisotropy
        real(c_double) :: theta_f_deg
        real(c_double) :: rho
        real(c_double) :: band_y0
        real(c_double) :: band_y1
        real(c_double) :: h_min
        real(c_double) :: h_mean
        real(c_double) :: h_max
        type(GbCounters) :: counters
        integer(c_int32_t) :: band_valid
        integer(c_int32_t) :: reserved
    end type GbMetrics

    !> One contact, from the lower disk j to the upper disk i (0-based disk indices, as in C).
    type, bind(C), public :: GbContact
        real(c_double) :: nx
        real(c_double) :: ny
        integer(c_int32_t) :: i
        integer(c_int32_t) :: j
    end type GbContact

    !> Position and radius of one disk.
    type, bind(C), public :: GbDisk
        real(c_double) :: x
        real(c_double) :: y
        real(c_double) :: r
    end type GbDisk

    !> Contact-dynamics parameters; get one from gb_cd_def_default() (units and ranges: granbed.h
    !> and docs/cd.md). mu_s defaults to +infinity (no sliding).
    type, bind(C), public :: GbCdDef
        real(c_double) :: diameter_m
        real(c_double) :: gravity
        real(c_double) :: dt
        real(c_double) :: v_max
        real(c_double) :: theta
        real(c_double) :: density
        real(c_double) :: mu_s
        real(c_double) :: alert_margin
        real(c_double) :: push_out
        real(c_double) :: tolerance
        real(c_double) :: max_factor
        real(c_double) :: relaxation
        real(c_double) :: settle_speed
        real(c_double) :: release_gap
        integer(c_int32_t) :: rolling_radius
        integer(c_int32_t) :: order
        integer(c_int32_t) :: max_sweeps
        integer(c_int32_t) :: cold_max_sweeps
        integer(c_int32_t) :: check_interval
        integer(c_int32_t) :: stall_sweeps
        integer(c_int32_t) :: krylov
        integer(c_int32_t) :: krylov_every
        integer(c_int32_t) :: settle_steps
        integer(c_int32_t) :: settle_max_steps
        integer(c_int32_t) :: relax_max_steps
        integer(c_int32_t) :: krylov_growth
        real(c_double) :: touch
        real(c_double) :: projection
        integer(c_int32_t) :: projection_sweeps
        integer(c_int32_t) :: closing
        real(c_double) :: sleep_speed
        real(c_double) :: wake
        integer(c_int32_t) :: sleep_steps
        integer(c_int32_t) :: preconditioner
        integer(c_int32_t) :: cookie
    end type GbCdDef

    !> What one contact-dynamics time step did.
    type, bind(C), public :: GbStepStats
        real(c_double) :: residual
        real(c_double) :: residual_max
        real(c_double) :: penetration_max
        real(c_double) :: kinetic_energy
        real(c_double) :: max_speed
        integer(c_int32_t) :: sweeps
        integer(c_int32_t) :: contacts
        integer(c_int32_t) :: active
        integer(c_int32_t) :: rolling
        integer(c_int32_t) :: converged
        integer(c_int32_t) :: stalled
        integer(c_int32_t) :: clamped
        integer(c_int32_t) :: reserved
    end type GbStepStats

    !> Summary of a run of steps (CD deposition or relaxation).
    type, bind(C), public :: GbRunSummary
        integer(c_int64_t) :: steps
        real(c_double) :: sweeps_mean
        real(c_double) :: residual_max
        real(c_double) :: penetration_max
        integer(c_int64_t) :: unconverged_steps
        integer(c_int64_t) :: settle_cap_hits
        integer(c_int64_t) :: sweeps
        real(c_double) :: residual_contact_max
        integer(c_int64_t) :: disks
        integer(c_int64_t) :: contacts_max
    end type GbRunSummary

    !> What gb_cd_relax reports.
    type, bind(C), public :: GbRelaxSummary
        type(GbRunSummary) :: run
        real(c_double) :: rho_before
        real(c_double) :: rho_after
        real(c_double) :: disp_max
        real(c_double) :: disp_mean
        integer(c_int32_t) :: settled
        integer(c_int32_t) :: reserved
    end type GbRelaxSummary

    !> Cumulative counters of a CD bed.
    type, bind(C), public :: GbCdCounters
        integer(c_int64_t) :: steps
        integer(c_int64_t) :: sweeps
        integer(c_int64_t) :: unconverged_steps
        integer(c_int64_t) :: stalled_steps
        integer(c_int64_t) :: speed_clamps
        integer(c_int64_t) :: settle_cap_hits
        integer(c_int64_t) :: released
        integer(c_int64_t) :: capacity_refusals
    end type GbCdCounters

    !> Derived quantities and contact bookkeeping of a CD bed.
    type, bind(C), public :: GbCdInfo
        real(c_double) :: alert_distance
        real(c_double) :: mu_r
        real(c_double) :: mass_mean
        integer(c_int64_t) :: contacts
        integer(c_int64_t) :: contact_capacity
        integer(c_int64_t) :: contacts_needed
        integer(c_int32_t) :: quiet_steps
        integer(c_int32_t) :: reserved
    end type GbCdInfo

    !> Motion state of one disk of a CD bed.
    type, bind(C), public :: GbBody
        real(c_double) :: vx
        real(c_double) :: vy
        real(c_double) :: w
        real(c_double) :: angle
        real(c_double) :: ux
        real(c_double) :: uy
        integer(c_int32_t) :: fixed
        integer(c_int32_t) :: rest
    end type GbBody

    !> One contact force of the last step (0-based disk indices, as in C).
    type, bind(C), public :: GbContactForce
        real(c_double) :: nx
        real(c_double) :: ny
        real(c_double) :: normal
        real(c_double) :: tangential
        real(c_double) :: torque
        real(c_double) :: mobilisation
        integer(c_int32_t) :: i
        integer(c_int32_t) :: j
        integer(c_int32_t) :: local_case
        integer(c_int32_t) :: image
    end type GbContactForce

    !> Net force and torque on one disk.
    type, bind(C), public :: GbNetForce
        real(c_double) :: fx
        real(c_double) :: fy
        real(c_double) :: torque
    end type GbNetForce

    public :: gb_status_string, gb_version, gb_bed_def_default, gb_bed_def_base_count, &
        gb_bed_align, gb_bed_size, gb_bed_init, gb_bed_deinit, gb_bed_deposit, gb_bed_len, &
        gb_bed_capacity, gb_bed_base_count, gb_bed_counters, gb_bed_state_hash, gb_bed_disks, &
        gb_metrics_def_default, gb_bed_measure, gb_bed_contacts, gb_bed_angle_histogram, &
        gb_bed_snapshot_size, gb_bed_snapshot_save, gb_bed_snapshot_restore_size, &
        gb_bed_snapshot_restore, gb_cd_def_default, gb_cd_align, gb_cd_size, gb_cd_init, &
        gb_cd_deinit, gb_cd_as_bed, gb_cd_set_def, gb_cd_step, gb_cd_deposit, gb_cd_relax, &
        gb_cd_release, gb_cd_run_until_settled, gb_cd_counters, gb_cd_last_step, gb_cd_info, &
        gb_cd_state_hash, gb_cd_force_bearing, &
        gb_cd_bodies, gb_cd_forces, gb_cd_net_forces, gb_cd_snapshot_size, &
        gb_cd_snapshot_save, gb_cd_snapshot_restore_size, gb_cd_snapshot_restore, gb_string

    interface
        !> Static text of a status number.
        function gb_status_string(status) bind(C, name="gb_status_string") result(text)
            import :: c_int32_t, c_ptr
            integer(c_int32_t), value :: status
            type(c_ptr) :: text
        end function gb_status_string

        !> The library version as static text.
        function gb_version() bind(C, name="gb_version") result(text)
            import :: c_ptr
            type(c_ptr) :: text
        end function gb_version

        !> A bed definition with every field at its default and the cookie set.
        function gb_bed_def_default() bind(C, name="gb_bed_def_default") result(def)
            import :: GbBedDef
            type(GbBedDef) :: def
        end function gb_bed_def_default

        !> Number of base disks a bed made from def starts with.
        function gb_bed_def_base_count(def, out_count) bind(C, name="gb_bed_def_base_count") &
                result(status)
            import :: c_int32_t, c_size_t, GbBedDef
            type(GbBedDef), intent(in) :: def
            integer(c_size_t), intent(out) :: out_count
            integer(c_int32_t) :: status
        end function gb_bed_def_base_count

        !> Alignment the memory given to gb_bed_init must have.
        function gb_bed_align() bind(C, name="gb_bed_align") result(align)
            import :: c_size_t
            integer(c_size_t) :: align
        end function gb_bed_align

        !> Exact bytes of a bed made from def with room for capacity disks (base included).
        function gb_bed_size(def, capacity, out_bytes) bind(C, name="gb_bed_size") result(status)
            import :: c_int32_t, c_size_t, GbBedDef
            type(GbBedDef), intent(in) :: def
            integer(c_size_t), value :: capacity
            integer(c_size_t), intent(out) :: out_bytes
            integer(c_int32_t) :: status
        end function gb_bed_size

        !> Places a new bed in the caller's memory [mem, mem + len).
        function gb_bed_init(mem, len, def, capacity, out) bind(C, name="gb_bed_init") &
                result(status)
            import :: c_int32_t, c_ptr, c_size_t, GbBedDef
            type(c_ptr), value :: mem
            integer(c_size_t), value :: len
            type(GbBedDef), intent(in) :: def
            integer(c_size_t), value :: capacity
            type(c_ptr), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_bed_init

        !> Marks the bed as released.
        function gb_bed_deinit(bed) bind(C, name="gb_bed_deinit") result(status)
            import :: c_int32_t, c_ptr
            type(c_ptr), value :: bed
            integer(c_int32_t) :: status
        end function gb_bed_deinit

        !> Deposits n disks by the critical-angle model (all or nothing).
        function gb_bed_deposit(bed, n) bind(C, name="gb_bed_deposit") result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            integer(c_size_t), value :: n
            integer(c_int32_t) :: status
        end function gb_bed_deposit

        !> Number of disks in the bed, base included.
        function gb_bed_len(bed, out_len) bind(C, name="gb_bed_len") result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            integer(c_size_t), intent(out) :: out_len
            integer(c_int32_t) :: status
        end function gb_bed_len

        !> Disk capacity of the bed, base included.
        function gb_bed_capacity(bed, out_capacity) bind(C, name="gb_bed_capacity") result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            integer(c_size_t), intent(out) :: out_capacity
            integer(c_int32_t) :: status
        end function gb_bed_capacity

        !> Number of fixed base disks.
        function gb_bed_base_count(bed, out_count) bind(C, name="gb_bed_base_count") &
                result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            integer(c_size_t), intent(out) :: out_count
            integer(c_int32_t) :: status
        end function gb_bed_base_count

        !> The bed's deposition counters.
        function gb_bed_counters(bed, out) bind(C, name="gb_bed_counters") result(status)
            import :: c_int32_t, c_ptr, GbCounters
            type(c_ptr), value :: bed
            type(GbCounters), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_bed_counters

        !> The kernel's 64-bit state hash (same bits in every language).
        function gb_bed_state_hash(bed, out_hash) bind(C, name="gb_bed_state_hash") result(status)
            import :: c_int32_t, c_int64_t, c_ptr
            type(c_ptr), value :: bed
            integer(c_int64_t), intent(out) :: out_hash
            integer(c_int32_t) :: status
        end function gb_bed_state_hash

        !> Copies the disks into out (c_loc of a GbDisk array of cap elements, or c_null_ptr
        !> with cap = 0 to query the count).
        function gb_bed_disks(bed, out, cap, out_count) bind(C, name="gb_bed_disks") &
                result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            type(c_ptr), value :: out
            integer(c_size_t), value :: cap
            integer(c_size_t), intent(out) :: out_count
            integer(c_int32_t) :: status
        end function gb_bed_disks

        !> Metric options with every field at its default and the cookie set.
        function gb_metrics_def_default() bind(C, name="gb_metrics_def_default") result(def)
            import :: GbMetricsDef
            type(GbMetricsDef) :: def
        end function gb_metrics_def_default

        !> Measures the bed.
        function gb_bed_measure(bed, def, out) bind(C, name="gb_bed_measure") result(status)
            import :: c_int32_t, c_ptr, GbMetricsDef, GbMetrics
            type(c_ptr), value :: bed
            type(GbMetricsDef), intent(in) :: def
            type(GbMetrics), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_bed_measure

        !> Lists the contacts into out (c_loc of a GbContact array of cap elements, or
        !> c_null_ptr with cap = 0 to count them).
        function gb_bed_contacts(bed, def, out, cap, out_count) bind(C, name="gb_bed_contacts") &
                result(status)
            import :: c_int32_t, c_ptr, c_size_t, GbMetricsDef
            type(c_ptr), value :: bed
            type(GbMetricsDef), intent(in) :: def
            type(c_ptr), value :: out
            integer(c_size_t), value :: cap
            integer(c_size_t), intent(out) :: out_count
            integer(c_int32_t) :: status
        end function gb_bed_contacts

        !> Histogram of contact directions over (-90, 90] in nbins bins (c_loc of an
        !> integer(c_int64_t) array, or c_null_ptr with nbins = 0).
        function gb_bed_angle_histogram(bed, def, bins, nbins, out_total) &
                bind(C, name="gb_bed_angle_histogram") result(status)
            import :: c_int32_t, c_int64_t, c_ptr, c_size_t, GbMetricsDef
            type(c_ptr), value :: bed
            type(GbMetricsDef), intent(in) :: def
            type(c_ptr), value :: bins
            integer(c_size_t), value :: nbins
            integer(c_int64_t), intent(out) :: out_total
            integer(c_int32_t) :: status
        end function gb_bed_angle_histogram

        !> Bytes gb_bed_snapshot_save writes for this bed.
        function gb_bed_snapshot_size(bed, out_bytes) bind(C, name="gb_bed_snapshot_size") &
                result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            integer(c_size_t), intent(out) :: out_bytes
            integer(c_int32_t) :: status
        end function gb_bed_snapshot_size

        !> Writes a snapshot of the bed into buf (c_loc of a byte buffer of len bytes).
        function gb_bed_snapshot_save(bed, buf, len, out_written) &
                bind(C, name="gb_bed_snapshot_save") result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            type(c_ptr), value :: buf
            integer(c_size_t), value :: len
            integer(c_size_t), intent(out) :: out_written
            integer(c_int32_t) :: status
        end function gb_bed_snapshot_save

        !> Bytes of bed memory a restore of the snapshot with room for capacity disks needs
        !> (capacity 0: the saved capacity).
        function gb_bed_snapshot_restore_size(snapshot, snapshot_len, capacity, out_bytes) &
                bind(C, name="gb_bed_snapshot_restore_size") result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: snapshot
            integer(c_size_t), value :: snapshot_len
            integer(c_size_t), value :: capacity
            integer(c_size_t), intent(out) :: out_bytes
            integer(c_int32_t) :: status
        end function gb_bed_snapshot_restore_size

        !> Restores a snapshot as a bed in mem (as gb_bed_init); mem is untouched on failure.
        function gb_bed_snapshot_restore(mem, len, snapshot, snapshot_len, capacity, out) &
                bind(C, name="gb_bed_snapshot_restore") result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: mem
            integer(c_size_t), value :: len
            type(c_ptr), value :: snapshot
            integer(c_size_t), value :: snapshot_len
            integer(c_size_t), value :: capacity
            type(c_ptr), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_bed_snapshot_restore

        !> A CD definition with every field at its default and the cookie set.
        function gb_cd_def_default() bind(C, name="gb_cd_def_default") result(def)
            import :: GbCdDef
            type(GbCdDef) :: def
        end function gb_cd_def_default

        !> Alignment of CD bed memory (equal to gb_bed_align()).
        function gb_cd_align() bind(C, name="gb_cd_align") result(align)
            import :: c_size_t
            integer(c_size_t) :: align
        end function gb_cd_align

        !> Exact bytes of a CD bed with disk_capacity disks (base included) and contact_capacity
        !> contacts.
        function gb_cd_size(bed_def, cd_def, disk_capacity, contact_capacity, out_bytes) &
                bind(C, name="gb_cd_size") result(status)
            import :: c_int32_t, c_size_t, GbBedDef, GbCdDef
            type(GbBedDef), intent(in) :: bed_def
            type(GbCdDef), intent(in) :: cd_def
            integer(c_size_t), value :: disk_capacity
            integer(c_size_t), value :: contact_capacity
            integer(c_size_t), intent(out) :: out_bytes
            integer(c_int32_t) :: status
        end function gb_cd_size

        !> Places a CD bed at mem (optionally ca_disks critical-angle disks deposited first).
        function gb_cd_init(mem, len, bed_def, cd_def, disk_capacity, contact_capacity, ca_disks, &
                out) bind(C, name="gb_cd_init") result(status)
            import :: c_int32_t, c_ptr, c_size_t, GbBedDef, GbCdDef
            type(c_ptr), value :: mem
            integer(c_size_t), value :: len
            type(GbBedDef), intent(in) :: bed_def
            type(GbCdDef), intent(in) :: cd_def
            integer(c_size_t), value :: disk_capacity
            integer(c_size_t), value :: contact_capacity
            integer(c_size_t), value :: ca_disks
            type(c_ptr), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_cd_init

        !> Marks the CD bed as released (optional).
        function gb_cd_deinit(bed) bind(C, name="gb_cd_deinit") result(status)
            import :: c_int32_t, c_ptr
            type(c_ptr), value :: bed
            integer(c_int32_t) :: status
        end function gb_cd_deinit

        !> The CD bed as a GbBed pointer for the gb_bed_* readers.
        function gb_cd_as_bed(bed, out_bed) bind(C, name="gb_cd_as_bed") result(status)
            import :: c_int32_t, c_ptr
            type(c_ptr), value :: bed
            type(c_ptr), intent(out) :: out_bed
            integer(c_int32_t) :: status
        end function gb_cd_as_bed

        !> Replaces the bed's CD definition (validated; unchanged on error).
        function gb_cd_set_def(bed, def) bind(C, name="gb_cd_set_def") result(status)
            import :: c_int32_t, c_ptr, GbCdDef
            type(c_ptr), value :: bed
            type(GbCdDef), intent(in) :: def
            integer(c_int32_t) :: status
        end function gb_cd_set_def

        !> One Moreau-Jean time step.
        function gb_cd_step(bed, out) bind(C, name="gb_cd_step") result(status)
            import :: c_int32_t, c_ptr, GbStepStats
            type(c_ptr), value :: bed
            type(GbStepStats), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_cd_step

        !> CD deposition of n disks.
        function gb_cd_deposit(bed, n, out) bind(C, name="gb_cd_deposit") result(status)
            import :: c_int32_t, c_ptr, c_size_t, GbRunSummary
            type(c_ptr), value :: bed
            integer(c_size_t), value :: n
            type(GbRunSummary), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_cd_deposit

        !> Releases the next disk of the drop sequence (no step); its index in out_index.
        function gb_cd_release(bed, out_index) bind(C, name="gb_cd_release") result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            integer(c_size_t), intent(out) :: out_index
            integer(c_int32_t) :: status
        end function gb_cd_release

        !> Steps until settled or max_steps steps; out_settled 1 if the last step settled it.
        function gb_cd_run_until_settled(bed, max_steps, out, out_settled) &
                bind(C, name="gb_cd_run_until_settled") result(status)
            import :: c_int32_t, c_ptr, GbRunSummary
            type(c_ptr), value :: bed
            integer(c_int32_t), value :: max_steps
            type(GbRunSummary), intent(out) :: out
            integer(c_int32_t), intent(out) :: out_settled
            integer(c_int32_t) :: status
        end function gb_cd_run_until_settled

        !> Relaxes the bed until settled; displacement: c_loc(array) with cap >= gb_bed_len, or
        !> c_null_ptr with cap 0.
        function gb_cd_relax(bed, displacement, cap, out) bind(C, name="gb_cd_relax") &
                result(status)
            import :: c_int32_t, c_ptr, c_size_t, GbRelaxSummary
            type(c_ptr), value :: bed
            type(c_ptr), value :: displacement
            integer(c_size_t), value :: cap
            type(GbRelaxSummary), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_cd_relax

        !> The bed's CD counters.
        function gb_cd_counters(bed, out) bind(C, name="gb_cd_counters") result(status)
            import :: c_int32_t, c_ptr, GbCdCounters
            type(c_ptr), value :: bed
            type(GbCdCounters), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_cd_counters

        !> Statistics of the last step.
        function gb_cd_last_step(bed, out) bind(C, name="gb_cd_last_step") result(status)
            import :: c_int32_t, c_ptr, GbStepStats
            type(c_ptr), value :: bed
            type(GbStepStats), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_cd_last_step

        !> Alert distance, mu_r, force unit, contact bookkeeping.
        function gb_cd_info(bed, out) bind(C, name="gb_cd_info") result(status)
            import :: c_int32_t, c_ptr, GbCdInfo
            type(c_ptr), value :: bed
            type(GbCdInfo), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_cd_info

        !> Hash of the whole CD bed.
        function gb_cd_state_hash(bed, out_hash) bind(C, name="gb_cd_state_hash") result(status)
            import :: c_int32_t, c_int64_t, c_ptr
            type(c_ptr), value :: bed
            integer(c_int64_t), intent(out) :: out_hash
            integer(c_int32_t) :: status
        end function gb_cd_state_hash

        !> Contacts whose normal force exceeds threshold (units of the mean disk weight).
        function gb_cd_force_bearing(bed, threshold, out_count) &
                bind(C, name="gb_cd_force_bearing") result(status)
            import :: c_double, c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            real(c_double), value :: threshold
            integer(c_size_t), intent(out) :: out_count
            integer(c_int32_t) :: status
        end function gb_cd_force_bearing

        !> Motion state of every disk (type(GbBody) array via c_loc).
        function gb_cd_bodies(bed, out, cap, out_count) bind(C, name="gb_cd_bodies") &
                result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            type(c_ptr), value :: out
            integer(c_size_t), value :: cap
            integer(c_size_t), intent(out) :: out_count
            integer(c_int32_t) :: status
        end function gb_cd_bodies

        !> Contact forces of the last step (type(GbContactForce) array).
        function gb_cd_forces(bed, out, cap, out_count) bind(C, name="gb_cd_forces") &
                result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            type(c_ptr), value :: out
            integer(c_size_t), value :: cap
            integer(c_size_t), intent(out) :: out_count
            integer(c_int32_t) :: status
        end function gb_cd_forces

        !> Net force and torque of every disk (type(GbNetForce) array).
        function gb_cd_net_forces(bed, out, cap, out_count) bind(C, name="gb_cd_net_forces") &
                result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            type(c_ptr), value :: out
            integer(c_size_t), value :: cap
            integer(c_size_t), intent(out) :: out_count
            integer(c_int32_t) :: status
        end function gb_cd_net_forces

        !> Bytes gb_cd_snapshot_save writes for this CD bed.
        function gb_cd_snapshot_size(bed, out_bytes) bind(C, name="gb_cd_snapshot_size") &
                result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            integer(c_size_t), intent(out) :: out_bytes
            integer(c_int32_t) :: status
        end function gb_cd_snapshot_size

        !> Writes a snapshot of the CD bed into buf (c_loc of a byte buffer of len bytes).
        function gb_cd_snapshot_save(bed, buf, len, out_written) &
                bind(C, name="gb_cd_snapshot_save") result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: bed
            type(c_ptr), value :: buf
            integer(c_size_t), value :: len
            integer(c_size_t), intent(out) :: out_written
            integer(c_int32_t) :: status
        end function gb_cd_snapshot_save

        !> Bytes of memory a restore of the CD snapshot needs (capacities 0: the saved ones).
        function gb_cd_snapshot_restore_size(snapshot, snapshot_len, disk_capacity, &
                contact_capacity, out_bytes) bind(C, name="gb_cd_snapshot_restore_size") &
                result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: snapshot
            integer(c_size_t), value :: snapshot_len
            integer(c_size_t), value :: disk_capacity
            integer(c_size_t), value :: contact_capacity
            integer(c_size_t), intent(out) :: out_bytes
            integer(c_int32_t) :: status
        end function gb_cd_snapshot_restore_size

        !> Restores a CD snapshot as a CD bed in mem (as gb_cd_init); mem is untouched on failure.
        function gb_cd_snapshot_restore(mem, len, snapshot, snapshot_len, disk_capacity, &
                contact_capacity, out) bind(C, name="gb_cd_snapshot_restore") result(status)
            import :: c_int32_t, c_ptr, c_size_t
            type(c_ptr), value :: mem
            integer(c_size_t), value :: len
            type(c_ptr), value :: snapshot
            integer(c_size_t), value :: snapshot_len
            integer(c_size_t), value :: disk_capacity
            integer(c_size_t), value :: contact_capacity
            type(c_ptr), intent(out) :: out
            integer(c_int32_t) :: status
        end function gb_cd_snapshot_restore
    end interface

    interface
        ! libc strlen, for gb_string (not part of granbed).
        function c_strlen(s) bind(C, name="strlen") result(n)
            import :: c_ptr, c_size_t
            type(c_ptr), value :: s
            integer(c_size_t) :: n
        end function c_strlen
    end interface

contains

    !> The NUL-terminated C string at p as a Fortran string ("" for c_null_ptr); use it with
    !> gb_status_string() and gb_version().
    function gb_string(p) result(s)
        type(c_ptr), intent(in) :: p
        character(len=:), allocatable :: s
        character(kind=c_char), pointer :: chars(:)
        integer(c_size_t) :: n, k
        if (.not. c_associated(p)) then
            s = ""
            return
        end if
        n = c_strlen(p)
        call c_f_pointer(p, chars, [n])
        allocate (character(len=n) :: s)
        do k = 1, n
            s(k:k) = chars(k)
        end do
    end function gb_string

end module granbed

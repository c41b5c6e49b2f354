! SPDX-License-Identifier: MIT OR Apache-2.0
!
! layout.f90: the size and field offsets of every bind(C) type of the Fortran module
! (include/granbed.f90), printed in the format of tests/c_abi/layout.c. The test
! `layout_tables_agree` (crate granbed-tests) requires the two outputs to be equal.
program layout
    use, intrinsic :: iso_c_binding, only: c_double, c_int32_t, c_int64_t, c_intptr_t, c_loc, c_ptr, c_size_t, c_sizeof
    use granbed
    implicit none
    integer(c_int32_t), target :: status
    type(GbBedDef), target :: bd
    type(GbMetricsDef), target :: md
    type(GbDisk), target :: dk
    type(GbContact), target :: ct
    type(GbCounters), target :: cn
    type(GbMetrics), target :: m

    status = GB_STATUS_OK
    bd = gb_bed_def_default()
    md = gb_metrics_def_default()
    dk = GbDisk(0.0_c_double, 0.0_c_double, 0.0_c_double)
    ct = GbContact(0.0_c_double, 0.0_c_double, 0_c_int32_t, 0_c_int32_t)
    cn = GbCounters(0_c_int64_t, 0_c_int64_t, 0_c_int64_t, 0_c_int64_t, 0_c_int64_t, &
        0_c_int64_t, 0_c_int64_t, 0_c_int64_t)
    m%counters = cn
    call size_line("GbStatus", c_sizeof(status))
    call size_line("GbBedDef", c_sizeof(bd))
    call offset_line("GbBedDef.width", c_loc(bd%width), c_loc(bd))
    call offset_line("GbBedDef.radius", c_loc(bd%radius), c_loc(bd))
    call offset_line("GbBedDef.radius_max", c_loc(bd%radius_max), c_loc(bd))
    call offset_line("GbBedDef.base_radius", c_loc(bd%base_radius), c_loc(bd))
    call offset_line("GbBedDef.theta_c_deg", c_loc(bd%theta_c_deg), c_loc(bd))
    call offset_line("GbBedDef.seed", c_loc(bd%seed), c_loc(bd))
    call offset_line("GbBedDef.grid_rows", c_loc(bd%grid_rows), c_loc(bd))
    call offset_line("GbBedDef.lateral", c_loc(bd%lateral), c_loc(bd))
    call offset_line("GbBedDef.bottom", c_loc(bd%bottom), c_loc(bd))
    call offset_line("GbBedDef.cookie", c_loc(bd%cookie), c_loc(bd))
    call size_line("GbMetricsDef", c_sizeof(md))
    call offset_line("GbMetricsDef.contact_tol", c_loc(md%contact_tol), c_loc(md))
    call offset_line("GbMetricsDef.samples_per_d", c_loc(md%samples_per_d), c_loc(md))
    call offset_line("GbMetricsDef.band", c_loc(md%band), c_loc(md))
    call offset_line("GbMetricsDef.cookie", c_loc(md%cookie), c_loc(md))
    call offset_line("GbMetricsDef.reserved", c_loc(md%reserved), c_loc(md))
    call size_line("GbDisk", c_sizeof(dk))
    call offset_line("GbDisk.x", c_loc(dk%x), c_loc(dk))
    call offset_line("GbDisk.y", c_loc(dk%y), c_loc(dk))
    call offset_line("GbDisk.r", c_loc(dk%r), c_loc(dk))
    call size_line("GbContact", c_sizeof(ct))
    call offset_line("GbContact.nx", c_loc(ct%nx), c_loc(ct))
    call offset_line("GbContact.ny", c_loc(ct%ny), c_loc(ct))
    call offset_line("GbContact.i", c_loc(ct%i), c_loc(ct))
    call offset_line("GbContact.j", c_loc(ct%j), c_loc(ct))
    call size_line("GbCounters", c_sizeof(cn))
    call offset_line("GbCounters.stuck_first", c_loc(cn%stuck_first), c_loc(cn))
    call offset_line("GbCounters.stuck_after_fall", c_loc(cn%stuck_after_fall), c_loc(cn))
    call offset_line("GbCounters.stuck_second", c_loc(cn%stuck_second), c_loc(cn))
    call offset_line("GbCounters.local_min", c_loc(cn%local_min), c_loc(cn))
    call offset_line("GbCounters.floor", c_loc(cn%floor), c_loc(cn))
    call offset_line("GbCounters.rolled", c_loc(cn%rolled), c_loc(cn))
    call offset_line("GbCounters.fell_off", c_loc(cn%fell_off), c_loc(cn))
    call offset_line("GbCounters.event_cap", c_loc(cn%event_cap), c_loc(cn))
    call size_line("GbMetrics", c_sizeof(m))
    call offset_line("GbMetrics.deposited", c_loc(m%deposited), c_loc(m))
    call offset_line("GbMetrics.contacts", c_loc(m%contacts), c_loc(m))
    call offset_line("GbMetrics.z", c_loc(m%z), c_loc(m))
    call offset_line("GbMetrics.p", c_loc(m%p), c_loc(m))
    call offset_line("GbMetrics.bulk_disks", c_loc(m%bulk_disks), c_loc(m))
    call offset_line("GbMetrics.z_bulk", c_loc(m%z_bulk), c_loc(m))
    call offset_line("GbMetrics.p_bulk", c_loc(m%p_bulk), c_loc(m))
    call offset_line("GbMetrics.fabric", c_loc(m%fabric), c_loc(m))
    call offset_line("GbMetrics.anisotropy", c_loc(m%anisotropy), c_loc(m))
    call offset_line("GbMetrics.theta_f_deg", c_loc(m%theta_f_deg), c_loc(m))
    call offset_line("GbMetrics.rho", c_loc(m%rho), c_loc(m))
    call offset_line("GbMetrics.band_y0", c_loc(m%band_y0), c_loc(m))
    call offset_line("GbMetrics.band_y1", c_loc(m%band_y1), c_loc(m))
    call offset_line("GbMetrics.h_min", c_loc(m%h_min), c_loc(m))
    call offset_line("GbMetrics.h_mean", c_loc(m%h_mean), c_loc(m))
    call offset_line("GbMetrics.h_max", c_loc(m%h_max), c_loc(m))
    call offset_line("GbMetrics.counters", c_loc(m%counters), c_loc(m))
    call offset_line("GbMetrics.band_valid", c_loc(m%band_valid), c_loc(m))
    call offset_line("GbMetrics.reserved", c_loc(m%reserved), c_loc(m))

contains

    subroutine size_line(name, n)
        character(len=*), intent(in) :: name
        integer(c_size_t), intent(in) :: n
        print '(A,A,I0)', name, " size ", n
    end subroutine size_line

    subroutine offset_line(name, field, base)
        character(len=*), intent(in) :: name
        type(c_ptr), intent(in) :: field, base
        print '(A,A,I0)', name, " ", transfer(field, 0_c_intptr_t) - transfer(base, 0_c_intptr_t)
    end subroutine offset_line

end program layout

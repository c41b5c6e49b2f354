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
    type(GbCdDef), target :: cdd
    type(GbStepStats), target :: ss
    type(GbRunSummary), target :: rs
    type(GbRelaxSummary), target :: rx
    type(GbCdCounters), target :: cc
    type(GbCdInfo), target :: ci
    type(GbBody), target :: bo
    type(GbContactForce), target :: cf
    type(GbNetForce), target :: nf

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
    call size_line("GbCdDef", c_sizeof(cdd))
    call offset_line("GbCdDef.diameter_m", c_loc(cdd%diameter_m), c_loc(cdd))
    call offset_line("GbCdDef.gravity", c_loc(cdd%gravity), c_loc(cdd))
    call offset_line("GbCdDef.dt", c_loc(cdd%dt), c_loc(cdd))
    call offset_line("GbCdDef.v_max", c_loc(cdd%v_max), c_loc(cdd))
    call offset_line("GbCdDef.theta", c_loc(cdd%theta), c_loc(cdd))
    call offset_line("GbCdDef.density", c_loc(cdd%density), c_loc(cdd))
    call offset_line("GbCdDef.mu_s", c_loc(cdd%mu_s), c_loc(cdd))
    call offset_line("GbCdDef.alert_margin", c_loc(cdd%alert_margin), c_loc(cdd))
    call offset_line("GbCdDef.push_out", c_loc(cdd%push_out), c_loc(cdd))
    call offset_line("GbCdDef.tolerance", c_loc(cdd%tolerance), c_loc(cdd))
    call offset_line("GbCdDef.max_factor", c_loc(cdd%max_factor), c_loc(cdd))
    call offset_line("GbCdDef.relaxation", c_loc(cdd%relaxation), c_loc(cdd))
    call offset_line("GbCdDef.settle_speed", c_loc(cdd%settle_speed), c_loc(cdd))
    call offset_line("GbCdDef.release_gap", c_loc(cdd%release_gap), c_loc(cdd))
    call offset_line("GbCdDef.rolling_radius", c_loc(cdd%rolling_radius), c_loc(cdd))
    call offset_line("GbCdDef.order", c_loc(cdd%order), c_loc(cdd))
    call offset_line("GbCdDef.max_sweeps", c_loc(cdd%max_sweeps), c_loc(cdd))
    call offset_line("GbCdDef.cold_max_sweeps", c_loc(cdd%cold_max_sweeps), c_loc(cdd))
    call offset_line("GbCdDef.check_interval", c_loc(cdd%check_interval), c_loc(cdd))
    call offset_line("GbCdDef.stall_sweeps", c_loc(cdd%stall_sweeps), c_loc(cdd))
    call offset_line("GbCdDef.krylov", c_loc(cdd%krylov), c_loc(cdd))
    call offset_line("GbCdDef.krylov_every", c_loc(cdd%krylov_every), c_loc(cdd))
    call offset_line("GbCdDef.settle_steps", c_loc(cdd%settle_steps), c_loc(cdd))
    call offset_line("GbCdDef.settle_max_steps", c_loc(cdd%settle_max_steps), c_loc(cdd))
    call offset_line("GbCdDef.relax_max_steps", c_loc(cdd%relax_max_steps), c_loc(cdd))
    call offset_line("GbCdDef.krylov_growth", c_loc(cdd%krylov_growth), c_loc(cdd))
    call offset_line("GbCdDef.touch", c_loc(cdd%touch), c_loc(cdd))
    call offset_line("GbCdDef.projection", c_loc(cdd%projection), c_loc(cdd))
    call offset_line("GbCdDef.projection_sweeps", c_loc(cdd%projection_sweeps), c_loc(cdd))
    call offset_line("GbCdDef.closing", c_loc(cdd%closing), c_loc(cdd))
    call offset_line("GbCdDef.cookie", c_loc(cdd%cookie), c_loc(cdd))
    call size_line("GbStepStats", c_sizeof(ss))
    call offset_line("GbStepStats.residual", c_loc(ss%residual), c_loc(ss))
    call offset_line("GbStepStats.residual_max", c_loc(ss%residual_max), c_loc(ss))
    call offset_line("GbStepStats.penetration_max", c_loc(ss%penetration_max), c_loc(ss))
    call offset_line("GbStepStats.kinetic_energy", c_loc(ss%kinetic_energy), c_loc(ss))
    call offset_line("GbStepStats.max_speed", c_loc(ss%max_speed), c_loc(ss))
    call offset_line("GbStepStats.sweeps", c_loc(ss%sweeps), c_loc(ss))
    call offset_line("GbStepStats.contacts", c_loc(ss%contacts), c_loc(ss))
    call offset_line("GbStepStats.active", c_loc(ss%active), c_loc(ss))
    call offset_line("GbStepStats.rolling", c_loc(ss%rolling), c_loc(ss))
    call offset_line("GbStepStats.converged", c_loc(ss%converged), c_loc(ss))
    call offset_line("GbStepStats.stalled", c_loc(ss%stalled), c_loc(ss))
    call offset_line("GbStepStats.clamped", c_loc(ss%clamped), c_loc(ss))
    call offset_line("GbStepStats.reserved", c_loc(ss%reserved), c_loc(ss))
    call size_line("GbRunSummary", c_sizeof(rs))
    call offset_line("GbRunSummary.steps", c_loc(rs%steps), c_loc(rs))
    call offset_line("GbRunSummary.sweeps_mean", c_loc(rs%sweeps_mean), c_loc(rs))
    call offset_line("GbRunSummary.residual_max", c_loc(rs%residual_max), c_loc(rs))
    call offset_line("GbRunSummary.penetration_max", c_loc(rs%penetration_max), c_loc(rs))
    call offset_line("GbRunSummary.unconverged_steps", c_loc(rs%unconverged_steps), c_loc(rs))
    call offset_line("GbRunSummary.settle_cap_hits", c_loc(rs%settle_cap_hits), c_loc(rs))
    call offset_line("GbRunSummary.sweeps", c_loc(rs%sweeps), c_loc(rs))
    call offset_line("GbRunSummary.residual_contact_max", c_loc(rs%residual_contact_max), c_loc(rs))
    call offset_line("GbRunSummary.disks", c_loc(rs%disks), c_loc(rs))
    call offset_line("GbRunSummary.contacts_max", c_loc(rs%contacts_max), c_loc(rs))
    call size_line("GbRelaxSummary", c_sizeof(rx))
    call offset_line("GbRelaxSummary.run", c_loc(rx%run), c_loc(rx))
    call offset_line("GbRelaxSummary.rho_before", c_loc(rx%rho_before), c_loc(rx))
    call offset_line("GbRelaxSummary.rho_after", c_loc(rx%rho_after), c_loc(rx))
    call offset_line("GbRelaxSummary.disp_max", c_loc(rx%disp_max), c_loc(rx))
    call offset_line("GbRelaxSummary.disp_mean", c_loc(rx%disp_mean), c_loc(rx))
    call offset_line("GbRelaxSummary.settled", c_loc(rx%settled), c_loc(rx))
    call offset_line("GbRelaxSummary.reserved", c_loc(rx%reserved), c_loc(rx))
    call size_line("GbCdCounters", c_sizeof(cc))
    call offset_line("GbCdCounters.steps", c_loc(cc%steps), c_loc(cc))
    call offset_line("GbCdCounters.sweeps", c_loc(cc%sweeps), c_loc(cc))
    call offset_line("GbCdCounters.unconverged_steps", c_loc(cc%unconverged_steps), c_loc(cc))
    call offset_line("GbCdCounters.stalled_steps", c_loc(cc%stalled_steps), c_loc(cc))
    call offset_line("GbCdCounters.speed_clamps", c_loc(cc%speed_clamps), c_loc(cc))
    call offset_line("GbCdCounters.settle_cap_hits", c_loc(cc%settle_cap_hits), c_loc(cc))
    call offset_line("GbCdCounters.released", c_loc(cc%released), c_loc(cc))
    call offset_line("GbCdCounters.capacity_refusals", c_loc(cc%capacity_refusals), c_loc(cc))
    call size_line("GbCdInfo", c_sizeof(ci))
    call offset_line("GbCdInfo.alert_distance", c_loc(ci%alert_distance), c_loc(ci))
    call offset_line("GbCdInfo.mu_r", c_loc(ci%mu_r), c_loc(ci))
    call offset_line("GbCdInfo.mass_mean", c_loc(ci%mass_mean), c_loc(ci))
    call offset_line("GbCdInfo.contacts", c_loc(ci%contacts), c_loc(ci))
    call offset_line("GbCdInfo.contact_capacity", c_loc(ci%contact_capacity), c_loc(ci))
    call offset_line("GbCdInfo.contacts_needed", c_loc(ci%contacts_needed), c_loc(ci))
    call offset_line("GbCdInfo.quiet_steps", c_loc(ci%quiet_steps), c_loc(ci))
    call offset_line("GbCdInfo.reserved", c_loc(ci%reserved), c_loc(ci))
    call size_line("GbBody", c_sizeof(bo))
    call offset_line("GbBody.vx", c_loc(bo%vx), c_loc(bo))
    call offset_line("GbBody.vy", c_loc(bo%vy), c_loc(bo))
    call offset_line("GbBody.w", c_loc(bo%w), c_loc(bo))
    call offset_line("GbBody.angle", c_loc(bo%angle), c_loc(bo))
    call offset_line("GbBody.ux", c_loc(bo%ux), c_loc(bo))
    call offset_line("GbBody.uy", c_loc(bo%uy), c_loc(bo))
    call offset_line("GbBody.fixed", c_loc(bo%fixed), c_loc(bo))
    call offset_line("GbBody.reserved", c_loc(bo%reserved), c_loc(bo))
    call size_line("GbContactForce", c_sizeof(cf))
    call offset_line("GbContactForce.nx", c_loc(cf%nx), c_loc(cf))
    call offset_line("GbContactForce.ny", c_loc(cf%ny), c_loc(cf))
    call offset_line("GbContactForce.normal", c_loc(cf%normal), c_loc(cf))
    call offset_line("GbContactForce.tangential", c_loc(cf%tangential), c_loc(cf))
    call offset_line("GbContactForce.torque", c_loc(cf%torque), c_loc(cf))
    call offset_line("GbContactForce.mobilisation", c_loc(cf%mobilisation), c_loc(cf))
    call offset_line("GbContactForce.i", c_loc(cf%i), c_loc(cf))
    call offset_line("GbContactForce.j", c_loc(cf%j), c_loc(cf))
    call offset_line("GbContactForce.local_case", c_loc(cf%local_case), c_loc(cf))
    call offset_line("GbContactForce.image", c_loc(cf%image), c_loc(cf))
    call size_line("GbNetForce", c_sizeof(nf))
    call offset_line("GbNetForce.fx", c_loc(nf%fx), c_loc(nf))
    call offset_line("GbNetForce.fy", c_loc(nf%fy), c_loc(nf))
    call offset_line("GbNetForce.torque", c_loc(nf%torque), c_loc(nf))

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

! SPDX-License-Identifier: MIT OR Apache-2.0
!
! cd.f90: the C driver's contact-dynamics scene (examples/c/cd.c) from Fortran, through the
! granbed module (include/granbed.f90). The CD bed lives in an allocatable integer(c_int64_t)
! array owned by this program; the library never allocates. Prints the same report as cd.c.
!
!   gfortran -std=f2018 -O2 -Jbuild -c include/granbed.f90 -o build/granbed_mod.o
!   gfortran -std=f2018 -O2 -Ibuild examples/fortran/cd.f90 build/granbed_mod.o
!            target/release/libgranbed.a -Wl,--gc-sections -o cd_f
!   ./cd_f [width] [theta_c] [seed] [disks] [steps]
program cd
    use, intrinsic :: iso_c_binding, only: c_double, c_int32_t, c_int64_t, c_intptr_t, c_loc, &
        c_null_ptr, c_ptr, c_size_t
    use granbed
    implicit none

    type(GbBedDef) :: def
    type(GbCdDef) :: cdef
    type(GbMetricsDef) :: mdef
    type(GbMetrics) :: m
    type(GbRunSummary) :: dep
    type(GbStepStats) :: last
    type(GbCdCounters) :: cnt
    type(GbContactForce), allocatable, target :: forces(:)
    type(GbBody), allocatable, target :: bodies(:)
    type(GbNetForce), allocatable, target :: net(:)
    integer(c_int64_t), allocatable, target :: mem(:)
    type(c_ptr) :: bed, view
    integer(c_size_t) :: disks, steps, base, cap, ccap, bytes, len, nforces, nbodies, nnet, bearing
    integer(c_size_t) :: k, fcap, bcap
    integer(c_int64_t) :: hash
    real(c_double) :: sum_normal, net_max
    character(len=64) :: arg
    character(len=:), allocatable :: rho

    def = gb_bed_def_default()
    cdef = gb_cd_def_default()
    mdef = gb_metrics_def_default()
    def%width = 8.0_c_double
    def%seed = 7_c_int64_t
    disks = 30_c_size_t
    steps = 10_c_size_t
    if (command_argument_count() >= 1) then
        call get_command_argument(1, arg)
        read (arg, *) def%width
    end if
    if (command_argument_count() >= 2) then
        call get_command_argument(2, arg)
        read (arg, *) def%theta_c_deg
    end if
    if (command_argument_count() >= 3) then
        call get_command_argument(3, arg)
        read (arg, *) def%seed
    end if
    if (command_argument_count() >= 4) then
        call get_command_argument(4, arg)
        read (arg, *) disks
    end if
    if (command_argument_count() >= 5) then
        call get_command_argument(5, arg)
        read (arg, *) steps
    end if
    ! The bottom-70 % band: the standard band is empty in beds this thin.
    mdef%band = GB_BAND_BOTTOM70

    call check(gb_bed_def_base_count(def, base), "gb_bed_def_base_count")
    cap = base + disks
    ccap = 3 * cap + 64
    call check(gb_cd_size(def, cdef, cap, ccap, bytes), "gb_cd_size")
    allocate (mem((bytes + 7) / 8))
    if (mod(transfer(c_loc(mem), 0_c_intptr_t), int(gb_cd_align(), c_intptr_t)) /= 0) then
        print '(A)', "CD bed memory misaligned"
        error stop 1
    end if
    call check(gb_cd_init(c_loc(mem), bytes, def, cdef, cap, ccap, 0_c_size_t, bed), "gb_cd_init")
    call check(gb_cd_deposit(bed, disks, dep), "gb_cd_deposit")
    do k = 1, steps
        call check(gb_cd_step(bed, last), "gb_cd_step")
    end do
    call check(gb_cd_last_step(bed, last), "gb_cd_last_step")
    call check(gb_cd_counters(bed, cnt), "gb_cd_counters")
    call check(gb_cd_as_bed(bed, view), "gb_cd_as_bed")
    call check(gb_bed_len(view, len), "gb_bed_len")
    call check(gb_bed_measure(view, mdef, m), "gb_bed_measure")

    call check(gb_cd_forces(bed, c_null_ptr, 0_c_size_t, nforces), "gb_cd_forces")
    call check(gb_cd_bodies(bed, c_null_ptr, 0_c_size_t, nbodies), "gb_cd_bodies")
    fcap = nforces
    bcap = nbodies
    allocate (forces(max(fcap, 1_c_size_t)), bodies(bcap), net(bcap))
    call check(gb_cd_forces(bed, c_loc(forces), fcap, nforces), "gb_cd_forces")
    call check(gb_cd_bodies(bed, c_loc(bodies), bcap, nbodies), "gb_cd_bodies")
    call check(gb_cd_net_forces(bed, c_loc(net), bcap, nnet), "gb_cd_net_forces")
    call check(gb_cd_force_bearing(bed, 1.0e-6_c_double, bearing), "gb_cd_force_bearing")
    sum_normal = 0.0_c_double
    do k = 1, nforces
        sum_normal = sum_normal + forces(k)%normal
    end do
    net_max = 0.0_c_double
    do k = 1, nnet
        if (bodies(k)%fixed /= 0) cycle
        net_max = max(net_max, abs(net(k)%fx), abs(net(k)%fy), abs(net(k)%torque))
    end do
    call check(gb_cd_state_hash(bed, hash), "gb_cd_state_hash")

    if (m%band_valid /= 0) then
        rho = r9(m%rho)
    else
        rho = "none"
    end if
    print '(A)', "granbed " // gb_string(gb_version()) // " cd"
    print '(A)', "scene width=" // r9(def%width) // " theta_c=" // r9(def%theta_c_deg) // &
        " seed=" // i0(def%seed) // " disks=" // i0(int(disks, c_int64_t)) // &
        " steps=" // i0(int(steps, c_int64_t))
    print '(A)', "deposit steps=" // i0(dep%steps) // " unconverged=" // i0(dep%unconverged_steps) &
        // " settle_cap_hits=" // i0(dep%settle_cap_hits) // " disks=" // i0(dep%disks)
    print '(A)', "bed len=" // i0(int(len, c_int64_t)) // " rho=" // rho
    print '(A)', "last contacts=" // i0(int(last%contacts, c_int64_t)) // &
        " active=" // i0(int(last%active, c_int64_t)) // &
        " rolling=" // i0(int(last%rolling, c_int64_t)) // &
        " converged=" // i0(int(last%converged, c_int64_t)) // &
        " kinetic_energy=" // r9(last%kinetic_energy) // &
        " penetration_max=" // r9(last%penetration_max)
    print '(A)', "forces count=" // i0(int(nforces, c_int64_t)) // &
        " force_bearing=" // i0(int(bearing, c_int64_t)) // &
        " sum_normal=" // r9(sum_normal) // " net_max=" // r9(net_max)
    print '(A)', "counters steps=" // i0(cnt%steps) // " sweeps=" // i0(cnt%sweeps) // &
        " unconverged=" // i0(cnt%unconverged_steps) // " stalled=" // i0(cnt%stalled_steps) // &
        " speed_clamps=" // i0(cnt%speed_clamps) // &
        " settle_cap_hits=" // i0(cnt%settle_cap_hits) // " released=" // i0(cnt%released)
    print '(A)', "hash=0x" // hex16(hash)
    call check(gb_cd_deinit(bed), "gb_cd_deinit")
    ! Main-program allocatables are never freed automatically; release them for valgrind.
    deallocate (mem, forces, bodies, net, rho)

contains

    !> Stops with the status text when a call failed.
    subroutine check(status, what)
        integer(c_int32_t), intent(in) :: status
        character(len=*), intent(in) :: what
        if (status /= GB_STATUS_OK) then
            print '(A)', what // ": " // gb_string(gb_status_string(status))
            error stop 1
        end if
    end subroutine check

    !> A real with 9 decimals, as C's "%.9f".
    function r9(x) result(s)
        real(c_double), intent(in) :: x
        character(len=:), allocatable :: s
        character(len=40) :: buf
        write (buf, '(F40.9)') x
        s = trim(adjustl(buf))
    end function r9

    !> An integer without padding, as C's "%d".
    function i0(n) result(s)
        integer(c_int64_t), intent(in) :: n
        character(len=:), allocatable :: s
        character(len=24) :: buf
        write (buf, '(I0)') n
        s = trim(buf)
    end function i0

    !> 16 upper-case hex digits of the 64 bits of n, as C's "%016" PRIX64.
    function hex16(n) result(s)
        integer(c_int64_t), intent(in) :: n
        character(len=16) :: s
        write (s, '(Z16.16)') n
    end function hex16

end program cd

! SPDX-License-Identifier: MIT OR Apache-2.0
!
! deposit.f90: the C driver's scene (default definition, 1000 disks) from Fortran, through the
! granbed module (include/granbed.f90). The bed lives in an allocatable integer(c_int64_t)
! array owned by this program; the library never allocates.
!
!   gfortran -std=f2018 -O2 -Jbuild -c include/granbed.f90 -o build/granbed_mod.o
!   gfortran -std=f2018 -O2 -Ibuild examples/fortran/deposit.f90 build/granbed_mod.o
!            target/release/libgranbed.a -Wl,--gc-sections -o deposit_f
!   ./deposit_f [theta_c] [seed] [disks]
program deposit
    use, intrinsic :: iso_c_binding, only: c_double, c_int32_t, c_int64_t, c_intptr_t, c_loc, &
        c_ptr, c_size_t
    use granbed
    implicit none

    type(GbBedDef) :: def
    type(GbMetricsDef) :: mdef
    type(GbMetrics) :: m
    integer(c_int64_t), allocatable, target :: mem(:)
    type(c_ptr) :: bed
    integer(c_size_t) :: disks, base, bytes, len
    integer(c_int64_t) :: hash
    integer :: q
    character(len=64) :: arg
    character(len=:), allocatable :: line

    def = gb_bed_def_default()
    mdef = gb_metrics_def_default()
    disks = 1000_c_size_t
    if (command_argument_count() >= 1) then
        call get_command_argument(1, arg)
        read (arg, *) def%theta_c_deg
    end if
    if (command_argument_count() >= 2) then
        call get_command_argument(2, arg)
        read (arg, *) def%seed
    end if
    if (command_argument_count() >= 3) then
        call get_command_argument(3, arg)
        read (arg, *) disks
    end if

    call check(gb_bed_def_base_count(def, base), "gb_bed_def_base_count")
    call check(gb_bed_size(def, base + disks, bytes), "gb_bed_size")
    allocate (mem((bytes + 7) / 8))
    if (mod(transfer(c_loc(mem), 0_c_intptr_t), int(gb_bed_align(), c_intptr_t)) /= 0) then
        print '(A)', "bed memory misaligned"
        error stop 1
    end if
    call check(gb_bed_init(c_loc(mem), bytes, def, base + disks, bed), "gb_bed_init")
    call check(gb_bed_deposit(bed, disks), "gb_bed_deposit")
    call check(gb_bed_measure(bed, mdef, m), "gb_bed_measure")
    call check(gb_bed_state_hash(bed, hash), "gb_bed_state_hash")
    call check(gb_bed_len(bed, len), "gb_bed_len")

    print '(A)', "granbed " // gb_string(gb_version())
    print '(A)', "scene width=" // r9(def%width) // " theta_c=" // r9(def%theta_c_deg) // &
        " seed=" // i0(def%seed) // " disks=" // i0(int(disks, c_int64_t))
    print '(A)', "bed len=" // i0(int(len, c_int64_t)) // " base=" // i0(int(base, c_int64_t)) // &
        " deposited=" // i0(m%deposited) // " contacts=" // i0(m%contacts) // &
        " bulk=" // i0(m%bulk_disks)
    print '(A)', "rho=" // r9(m%rho) // " z=" // r9(m%z) // " z_bulk=" // r9(m%z_bulk)
    print '(A)', "fabric xx=" // r9(m%fabric(1)) // " xy=" // r9(m%fabric(2)) // &
        " yy=" // r9(m%fabric(3)) // " anisotropy=" // r9(m%anisotropy) // &
        " theta_f=" // r9(m%theta_f_deg)
    print '(A)', "envelope h_min=" // r9(m%h_min) // " h_mean=" // r9(m%h_mean) // &
        " h_max=" // r9(m%h_max)
    line = "p"
    do q = 0, 7
        line = line // " " // r9(m%p(q))
    end do
    print '(A)', line
    print '(A)', "counters stuck_first=" // i0(m%counters%stuck_first) // &
        " stuck_after_fall=" // i0(m%counters%stuck_after_fall) // &
        " stuck_second=" // i0(m%counters%stuck_second) // &
        " local_min=" // i0(m%counters%local_min) // " floor=" // i0(m%counters%floor) // &
        " rolled=" // i0(m%counters%rolled) // " fell_off=" // i0(m%counters%fell_off) // &
        " event_cap=" // i0(m%counters%event_cap)
    print '(A)', "hash=0x" // hex16(hash)
    call check(gb_bed_deinit(bed), "gb_bed_deinit")
    ! Main-program allocatables are never freed automatically (they are implicitly saved);
    ! release them so that valgrind's leak check sees a clean exit.
    deallocate (mem, line)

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

end program deposit

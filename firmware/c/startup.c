/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * startup.c: the Cortex-M4F vector table and reset handler for the C firmware. The reset
 * handler enables the FPU (CPACR, coprocessors 10 and 11: the thumbv7em-none-eabihf archive and
 * -mfloat-abi=hard use it) and enters newlib's crt0 (_start), which clears .bss, sets up
 * semihosting (rdimon), calls main and passes its return value to exit().
 */
#include <stdint.h>

extern void _start(void);
extern uint32_t __stack_top;

void Reset_Handler(void)
{
    volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
    *cpacr |= 0xFu << 20;
    __asm volatile("dsb\n\tisb" ::: "memory");
    _start();
    for (;;) {
    }
}

/* Any fault or unexpected interrupt: report failure to the host and stop (SYS_EXIT, reason
 * 0x20024 = ADP_Stopped_InternalError), so QEMU exits non-zero instead of spinning. */
void Default_Handler(void)
{
    __asm volatile("mov r0, #0x18\n\tldr r1, =0x20024\n\tbkpt 0xab" ::: "r0", "r1", "memory");
    for (;;) {
    }
}

__attribute__((section(".vectors"), used)) void (*const vectors[16])(void) = {
    (void (*)(void))&__stack_top, Reset_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, 0, 0, 0, 0,
    Default_Handler, Default_Handler, 0, Default_Handler, Default_Handler,
};

/*
 * smfc_lpc1768.c -- minimal start-up for an LPC1768 (Cortex-M3) image of generated code: the
 * vector table, the reset handler (copy .data, zero .bss, call main) and the memcpy/memset
 * the compiler may call for struct copies. No vendor files, no C library.
 *
 * The symbols come from the generated linker script lpc1768.ld (flash 512 KB at 0x00000000,
 * local SRAM 32 KB at 0x10000000, initial stack pointer at its top). The LPC1768 boot ROM
 * only starts user code when the words 0..7 of the vector table sum to 0; flash tools
 * (lpc21isp, OpenOCD, flash magic) write that checksum into entry 7 when programming.
 */
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF /* integer code; the pragma for uniformity (gcc ignores it) */
#endif
#include <stddef.h>
#include <stdint.h>

extern uint32_t _sidata;
extern uint32_t _sdata;
extern uint32_t _edata;
extern uint32_t _sbss;
extern uint32_t _ebss;
extern uint32_t _estack;

int main(void);
void smfc_reset_handler(void);
void smfc_default_handler(void);
void SysTick_Handler(void) __attribute__((weak, alias("smfc_default_handler")));

void *memcpy(void *dst, const void *src, size_t n);
void *memset(void *dst, int c, size_t n);

void *memcpy(void *dst, const void *src, size_t n)
{
    unsigned char *d = (unsigned char *)dst;
    const unsigned char *s = (const unsigned char *)src;
    while (n-- > 0u) {
        *d++ = *s++;
    }
    return dst;
}

void *memset(void *dst, int c, size_t n)
{
    unsigned char *d = (unsigned char *)dst;
    while (n-- > 0u) {
        *d++ = (unsigned char)c;
    }
    return dst;
}

void smfc_default_handler(void)
{
    for (;;) {
    }
}

void smfc_reset_handler(void)
{
    uint32_t *src = &_sidata;
    uint32_t *dst = &_sdata;
    while (dst < &_edata) {
        *dst++ = *src++;
    }
    for (dst = &_sbss; dst < &_ebss; ++dst) {
        *dst = 0u;
    }
    (void)main();
    for (;;) {
    }
}

typedef void (*smfc_vector)(void);

/* Cortex-M3 system exceptions (0-15); the LPC1768 IRQs are not used by generated code */
__attribute__((section(".isr_vector"), used)) const smfc_vector smfc_vectors[16] = {
    (smfc_vector)(uintptr_t)&_estack, /* 0: initial stack pointer */
    smfc_reset_handler,               /* 1: reset */
    smfc_default_handler,             /* 2: NMI */
    smfc_default_handler,             /* 3: hard fault */
    smfc_default_handler,             /* 4: memory management fault */
    smfc_default_handler,             /* 5: bus fault */
    smfc_default_handler,             /* 6: usage fault */
    0,                                /* 7: boot ROM checksum (written by the flash tool) */
    0, 0, 0,                          /* 8-10: reserved */
    smfc_default_handler,             /* 11: SVCall */
    smfc_default_handler,             /* 12: debug monitor */
    0,                                /* 13: reserved */
    smfc_default_handler,             /* 14: PendSV */
    SysTick_Handler,                  /* 15: SysTick */
};

/* Reset and the vector table of the firmware image (cortex_m4.ld): no C
 * runtime start files, no static constructors. The image is linked and
 * inspected, not run (the harness runs under qemu-arm instead). */
#include <stdint.h>

extern uint32_t _stack_top, _data_load, _data_start, _data_end, _bss_start,
    _bss_end;
int main(void);

void Reset_Handler(void) __attribute__((noreturn));
void Reset_Handler(void) {
  const uint32_t* from = &_data_load;
  uint32_t* to = &_data_start;
  /* CPACR: full access to the FPU (coprocessors 10 and 11). */
  *(volatile uint32_t*)0xE000ED88u |= 0xFu << 20;
  while (to < &_data_end) *to++ = *from++;
  for (to = &_bss_start; to < &_bss_end;) *to++ = 0;
  main();
  for (;;) {
  }
}

static void DefaultHandler(void) {
  for (;;) {
  }
}

/* Initial stack pointer, reset, and the thirteen other system exceptions. */
__attribute__((section(".vectors"), used)) static void (*const kVectors[16])(
    void) = {(void (*)(void))(&_stack_top), Reset_Handler,  DefaultHandler,
             DefaultHandler, DefaultHandler, DefaultHandler, DefaultHandler,
             0,              0,              0,              0,
             DefaultHandler, DefaultHandler, 0,              DefaultHandler,
             DefaultHandler};

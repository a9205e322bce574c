/* The harness (harness.h) as a Linux EABI user-mode program for qemu-arm,
 * without a C runtime or semihosting: _start calls harness_main() and
 * exits, output goes through the write system call (svc #0, r7 = number). */
#include "../harness/harness.h"

/* Syscall3(a0, a1, a2, number): the EABI system call, number in r7 (saved:
 * it is the Thumb frame pointer), arguments in r0-r2, the result in r0. */
int Syscall3(int a0, int a1, int a2, int number);
__asm__(
    ".text\n"
    ".syntax unified\n"
    ".thumb\n"
    ".thumb_func\n"
    ".global Syscall3\n"
    "Syscall3:\n"
    "  push {r7}\n"
    "  mov r7, r3\n"
    "  svc #0\n"
    "  pop {r7}\n"
    "  bx lr\n");

enum { kSysExit = 1, kSysWrite = 4, kStdout = 1 };

void harness_write(const char* text, int size) {
  while (size > 0) {
    const int written = Syscall3(kStdout, (int)text, size, kSysWrite);
    if (written <= 0) return;
    text += written;
    size -= written;
  }
}

void _start(void) __attribute__((noreturn));
void _start(void) {
  Syscall3(harness_main(), 0, 0, kSysExit);
  for (;;) {
  }
}

/* The cross-target harness (harness.c): one C99 source, built for the host,
 * x86-64-v3, aarch64 and the Cortex-M4, that prints the C API's results as
 * bit patterns. The target supplies harness_write() and the entry point
 * (host_main.c; m4/linux_start.c) and no C library I/O is used, so that every
 * target prints the same text for the same values. */
#ifndef PROBECAL_TESTS_FIRMWARE_HARNESS_H_
#define PROBECAL_TESTS_FIRMWARE_HARNESS_H_

/* Writes `size` bytes to standard output. */
void harness_write(const char* text, int size);

/* Prints every result; returns the process's exit status: 0, or 1 when a
 * batched call's results differ from the per-reading calls'. */
int harness_main(void);

#endif /* PROBECAL_TESTS_FIRMWARE_HARNESS_H_ */

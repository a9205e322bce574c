/* The harness (harness.h) on a hosted target: stdout through stdio. */
#include <stdio.h>

#include "harness.h"

void harness_write(const char* text, int size) {
  fwrite(text, 1, (size_t)size, stdout);
}

int main(void) { return harness_main(); }

/* Host target of the equivalence harness: seed and steps from the command line. */
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>

void harness(uint32_t seed, uint32_t steps);
void putch(char c) { putchar(c); }
void finish(int code) { exit(code); }

int main(int argc, char **argv)
{
    harness(argc > 1 ? (uint32_t)strtoul(argv[1], 0, 0) : 1u, argc > 2 ? (uint32_t)strtoul(argv[2], 0, 0) : 10000u);
    return 0;
}

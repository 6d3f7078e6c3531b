/* check.h: the counting CHECK of the C unit tests, and the closing line ctest's output shows. */
#ifndef AEROARMA_CHECK_H
#define AEROARMA_CHECK_H

#include <stdio.h>

static int failures = 0, checks = 0;

/* Count a check; on failure print where and a printf-style message, and go on. */
#define CHECK(condition, ...)                             \
    do {                                                  \
        checks++;                                         \
        if (!(condition)) {                               \
            failures++;                                   \
            printf("FAILED %s:%d: ", __FILE__, __LINE__); \
            printf(__VA_ARGS__);                          \
            printf("\n");                                 \
        }                                                 \
    } while (0)

/* The closing line ('N passed, N failed') and the exit status of a test program. */
static int check_summary(void) {
    printf("%d passed, %d failed\n", checks - failures, failures);
    return failures != 0;
}

#endif

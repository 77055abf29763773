/* Shared helpers for the Check suites. */
#ifndef SF_TEST_H
#define SF_TEST_H
#include <check.h>
#include <stdlib.h>
#include <string.h>

#include "shellfrag.h"

/* Assert a status code and show the library's message when it differs. */
#define SF_ASSERT_RC(call, expected)                                                     \
    do {                                                                                 \
        int sf_rc_ = (call);                                                             \
        ck_assert_msg(sf_rc_ == (expected), "%s returned %d (%s), expected %d: %s", #call, \
                      sf_rc_, sf_strerror(sf_rc_), (int)(expected), sf_last_error());    \
    } while (0)
#define SF_ASSERT_OK(call) SF_ASSERT_RC(call, SF_OK)

/* Non-zero when running under valgrind (make check-valgrind): tests may shrink sizes. */
static inline int sf_test_under_valgrind(void) { return getenv("SF_TEST_VALGRIND") != NULL; }

/* A scratch directory for files written by tests (created on first use). */
const char *sf_test_tmpdir(void);
#endif

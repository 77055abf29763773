/* Shared helpers for the Check suites. */
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sf_test.h"

const char *sf_test_tmpdir(void)
{
    static char dir[256];
    if (!dir[0]) {
        const char *base = getenv("TMPDIR");
        snprintf(dir, sizeof dir, "%s/sf-test-%ld", base ? base : "/tmp", (long)getpid());
        mkdir(dir, 0700);
    }
    return dir;
}

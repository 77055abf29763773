/* Run-time version of the library (compare with the SF_VERSION_* macros). */
#include "sf_internal.h"

unsigned sf_version_number(void) { return SF_VERSION_NUMBER; }

const char *sf_version_string(void) { return SF_VERSION_STRING; }

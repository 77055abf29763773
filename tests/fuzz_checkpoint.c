/* libFuzzer harness: the simulation checkpoint reader (sf_sim_load_buffer). Built by
 * .ci/extra-fuzz.sh; seeds in tests/data/fuzz-checkpoint/. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "shellfrag.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sf_sim_t *s = NULL;
    int rc = sf_sim_load_buffer(&s, data, size);
    if (rc && s) abort(); /* a failed load must leave *out NULL */
    sf_sim_free(s);
    return 0;
}

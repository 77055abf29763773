/* libFuzzer harness: the mesh file reader (sf_mesh_load_buffer). Built by
 * .ci/extra-fuzz.sh; seeds in tests/data/fuzz-mesh/. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "shellfrag.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sf_mesh_t *m = NULL;
    int rc = sf_mesh_load_buffer(&m, data, size);
    if (rc && m) abort(); /* a failed load must leave *out NULL */
    sf_mesh_free(m);
    return 0;
}

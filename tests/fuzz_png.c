/* libFuzzer harness: PNG reader through libpng (sf_image_load_buffer), then the labeller
 * on what was read. Built by .ci/extra-fuzz.sh; seeds in tests/data/fuzz-png/. */
#include <stddef.h>
#include <stdint.h>

#include "shellfrag.h"
#include "fuzz_image_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_image(data, size);
    return 0;
}

/* Shared body of the image fuzz harnesses: load, and if the picture is small, analyse it
 * under both connectivities and check invariants that hold for any picture. */
#ifndef SF_FUZZ_IMAGE_COMMON_H
#define SF_FUZZ_IMAGE_COMMON_H
#include <stdlib.h>
#include <string.h>

static void fuzz_check(int ok)
{
    if (!ok) abort(); /* an invariant broke: libFuzzer reports it as a crash */
}

static void fuzz_image(const uint8_t *data, size_t size)
{
    sf_image_t *img = NULL;
    int rc = sf_image_load_buffer(&img, data, size);
    if (rc) {
        fuzz_check(img == NULL && sf_last_error()[0] != 0);
        return;
    }
    uint32_t w, h, maxval;
    fuzz_check(sf_image_get_size(img, &w, &h, &maxval) == SF_OK);
    if ((uint64_t)w * h <= (1u << 18)) {
        for (int conn = 4; conn <= 8; conn += 4) {
            sf_image_options o;
            fuzz_check(SF_IMAGE_OPTIONS_DEFAULT(&o) == SF_OK);
            o.connectivity = (uint32_t)conn;
            o.min_size = 1;
            o.keep_labels = 1;
            sf_image_scan_t *sc = NULL;
            fuzz_check(sf_image_scan(&sc, img, &o) == SF_OK);
            sf_image_summary s;
            s.struct_size = sizeof s;
            fuzz_check(sf_image_scan_get_summary(sc, &s) == SF_OK);
            fuzz_check(s.fragment_pixels == s.foreground_pixels);
            size_t n = 0, nl = 0;
            (void)sf_image_scan_copy_fragments(sc, NULL, 0, sizeof(sf_image_fragment), &n);
            fuzz_check(n == s.fragments);
            const uint32_t *lab = sf_image_scan_labels(sc, &nl);
            fuzz_check(nl == (size_t)w * h && lab != NULL);
            uint64_t fg = 0;
            for (size_t i = 0; i < nl; i++) {
                fuzz_check(lab[i] <= n);
                fg += lab[i] != 0;
            }
            fuzz_check(fg == s.foreground_pixels);
            sf_image_scan_free(sc);
        }
    }
    sf_image_free(img);
}
#endif

/**
 * @file shellfrag/sf_image.h
 * @brief Fragment analysis of scanned images: the experiments' pipeline (Wittel et al.
 *        section 2.2; physics notes 6.1 and 6.5).
 *
 * Thread safety: an sf_image_t and an sf_image_scan_t are immutable after creation;
 * const calls may be made from any number of threads at once. Errors: const calls never
 * write to a handle; details of a failure go to sf_last_error().
 *
 * Pipeline: read a grey image (PGM/PBM P1, P2, P4, P5 with 8 or 16 bit natively; PNG
 * grey, grey+alpha, RGB(A), palette, 1..16 bit through libpng; colour is converted to
 * luminance, alpha is composited over white), threshold it (Otsu's method by default,
 * or a fixed level; dark fragments on a light background by default), find the
 * connected components (8-connectivity by default) with a streaming labeller that
 * holds two rows of labels plus one record per fragment that is still open, and
 * measure each fragment:
 * - mass m = pixel count (times pixel_size^2);
 * - contour length A: the raw count of boundary pixel edges (biased: +27% on a disc),
 *   and the corner-count estimator used for S: the boundary is traced through the
 *   midpoints of the boundary pixel edges (marching squares); its straight (1 px) and
 *   diagonal (sqrt(2)/2 px) pieces and the corners between them are weighted with
 *   Vossepoel and Smeulders' coefficients, L = 0.980 n_straight + 0.703 n_diagonal -
 *   0.091 n_corner. On long straight lines its error is between -2.0% (axis-aligned) and
 *   +1.0%; averaged over directions it is unbiased (< 0.01%). On digital discs
 *   (bench/image_perimeter.c, 20 random sub-pixel centres each) the largest error is
 *   1.0% at radius 5 px, 0.7% at 10 px, 0.15% at 50 px and 0.03% at 200 px (tested:
 *   within 2% at 50 px); the raw edge count is 27% (4/pi - 1) too long at every radius.
 *   On an a x b axis-aligned rectangle it gives 0.980 (2(a + b) - 4) + 4 * 0.703 -
 *   8 * 0.091 = 0.980 * 2(a + b) - 1.836 px.
 * - radius of gyration R_g^2 = (1/m) sum |r - r_cm|^2 over pixel centres plus 1/6 (the
 *   second moment of a unit pixel), exact for axis-aligned rectangles: (a^2 + b^2)/12;
 * - S = R_g A / m (dimensionless, corner-count A), centroid, bounding box, and whether the
 *   fragment touches the image border.
 * Fragments are numbered 1..n in raster order of their first pixel (top row first, then
 * left to right). Dust (fewer than min_size pixels) is counted but not kept.
 *
 * Statistics go through the same code as the simulations' (log-binned histograms and
 * least-squares fits): tau from F(m) ~ m^-tau, alpha from <m> ~ R_g^alpha, beta from the
 * tail f(S) ~ S^-beta beyond the peak of f(S); plus the fraction of the foreground mass
 * that is kept (the paper analyses > 97%).
 */
#ifndef SHELLFRAG_SF_IMAGE_H
#define SHELLFRAG_SF_IMAGE_H
#include "sf_common.h"
#ifdef __cplusplus
extern "C" {
#endif

/** Largest accepted image side, in pixels (2^20). */
#define SF_IMAGE_MAX_SIDE 1048576u
/** Largest accepted image, width * height in pixels (2^31). */
#define SF_IMAGE_MAX_PIXELS 2147483648u

/** Opaque grey image (8 or 16 bit samples, values 0..maxval). Create with
 *  sf_image_load(), sf_image_load_buffer() or sf_image_create_grey(); free with
 *  sf_image_free(). */
typedef struct sf_image sf_image_t;

/** Opaque result of a fragment analysis. Create with sf_image_scan() or
 *  sf_image_scan_file(); free with sf_image_scan_free(). */
typedef struct sf_image_scan sf_image_scan_t;

/** Read an image file: PGM/PBM (P1, P2, P4, P5) or PNG, recognised by its magic bytes.
 *  @param[out] out  new image on success, NULL on failure; free with sf_image_free()
 *  @param[in]  path file name
 *  @return SF_OK, SF_EINVAL (NULL argument), SF_EIO (cannot open or read),
 *          SF_EFORMAT (unknown magic, bad header, truncated data, value above maxval),
 *          SF_ERANGE (width or height 0 or above SF_IMAGE_MAX_SIDE, or more than
 *          SF_IMAGE_MAX_PIXELS pixels: refused before allocating) or SF_ENOMEM.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_load(sf_image_t **out, const char *path);

/** Read an image from the bytes of a PGM/PBM or PNG file in memory.
 *  @param[out] out  new image on success, NULL on failure
 *  @param[in]  data the file's bytes; not retained after return
 *  @param[in]  size number of bytes
 *  @return as sf_image_load() (SF_EFORMAT for empty data).
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_load_buffer(sf_image_t **out, const void *data, size_t size);

/** Make an image from caller pixels (row-major, width * height values, copied).
 *  @param[out] out    new image on success, NULL on failure
 *  @param[in]  width  pixels per row, 1..SF_IMAGE_MAX_SIDE
 *  @param[in]  height rows, 1..SF_IMAGE_MAX_SIDE (width * height <= SF_IMAGE_MAX_PIXELS)
 *  @param[in]  maxval largest sample value, 1..65535 (stored with 8 bits if <= 255)
 *  @param[in]  pixels width * height samples, each <= maxval; not retained
 *  @return SF_OK, SF_EINVAL (NULL, maxval out of range, sample above maxval),
 *          SF_ERANGE (size) or SF_ENOMEM.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_create_grey(sf_image_t **out, uint32_t width, uint32_t height,
                                             uint32_t maxval, const uint16_t *pixels);

/** Free an image; NULL is a no-op. @since 0.1.0 */
SF_API void sf_image_free(sf_image_t *img);

/** Size and depth of an image.
 *  @param[out] width, height, maxval  each may be NULL
 *  @return SF_OK or SF_EINVAL (img NULL).
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_get_size(const sf_image_t *img, uint32_t *width,
                                          uint32_t *height, uint32_t *maxval);

/** Copy the samples, row-major, into a caller buffer of @p cap values.
 *  @param[out] n_out width * height (always written when img is valid)
 *  @return SF_OK, SF_EINVAL or SF_ERANGE (cap < *n_out; nothing copied).
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_copy_pixels(const sf_image_t *img, uint16_t *buf, size_t cap,
                                             size_t *n_out);

/** Write the image as binary PGM (P5, 8 or 16 bit by maxval); atomic (temporary file and
 *  rename: on failure an existing file is left unchanged).
 *  @return SF_OK, SF_EINVAL or SF_EIO. @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_save_pgm(const sf_image_t *img, const char *path);

/** Write the image as a grey PNG (8 or 16 bit by maxval, samples rescaled to the full
 *  range of the bit depth); atomic as sf_image_save_pgm().
 *  @return SF_OK, SF_EINVAL, SF_EIO or SF_ENOMEM. @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_save_png(const sf_image_t *img, const char *path);

/** Connectivity values for sf_image_options.connectivity. */
enum sf_image_connectivity { SF_IMAGE_CONN4 = 4, SF_IMAGE_CONN8 = 8 };

/** Threshold value for sf_image_options.threshold meaning "Otsu's method". */
#define SF_IMAGE_THRESHOLD_OTSU (-1)

/** Options of the fragment analysis. Fill with SF_IMAGE_OPTIONS_DEFAULT(); append-only. */
typedef struct sf_image_options {
    uint32_t struct_size;  /**< set by sf_image_options_default(); do not touch */
    int32_t threshold;     /**< SF_IMAGE_THRESHOLD_OTSU (default) or a level 0..maxval:
                                a pixel is foreground if value <= threshold (or > threshold
                                with invert) */
    uint32_t invert;       /**< 0: dark fragments on a light background (default);
                                1: light fragments on a dark background */
    uint32_t connectivity; /**< 8 (default) or 4 */
    uint64_t min_size;     /**< fragments with fewer pixels are dust: counted, not kept;
                                >= 1, default 5 ("a few pixels", paper section 2.2) */
    double pixel_size;     /**< length of a pixel side in the caller's unit; > 0,
                                default 1.0. Masses scale with its square */
    double mass_bin_factor;  /**< ratio of successive bin edges of F(m) and of the R_g
                                  bins for <m>(R_g); 1 < f <= 100, default 2.0 */
    double shape_bin_factor; /**< ratio of successive bin edges of f(S); 1 < f <= 100,
                                  default 1.1 */
    double fit_mass_min;   /**< tau is fitted over bins with centres in [fit_mass_min,
                                fit_mass_max] (mass units); 0 and 0 (default): all bins */
    double fit_mass_max;   /**< see fit_mass_min; 0 means no upper limit */
    uint32_t keep_labels;  /**< 1: keep a label image (4 bytes per pixel) for
                                sf_image_scan_write_labels_png(); default 0 */
    uint32_t exclude_border; /**< 1: fragments touching the image border are left out of
                                  the statistics (still listed); default 0 */
    /* since 0.1: append 8-byte fields here, never above; no implicit padding */
} sf_image_options;

/** Fill @p opts with defaults; pass sizeof(*opts) as @p struct_size.
 *  @return SF_OK, SF_EINVAL (NULL) or SF_EVERSION if struct_size is unknown.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_options_default(sf_image_options *opts, size_t struct_size);
/** Fill options with defaults (calls sf_image_options_default with sizeof). */
#define SF_IMAGE_OPTIONS_DEFAULT(p) sf_image_options_default((p), sizeof *(p))

/** Analyse an image in memory.
 *  @param[out] out  new result on success, NULL on failure; free with sf_image_scan_free()
 *  @param[in]  img  image (not retained)
 *  @param[in]  opts options (NULL = defaults); copied
 *  @return SF_OK, SF_EINVAL (NULL image, bad option, threshold above maxval),
 *          SF_EVERSION or SF_ENOMEM.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_scan(sf_image_scan_t **out, const sf_image_t *img,
                                      const sf_image_options *opts);

/** Analyse an image file without holding it in memory when it is a binary PGM/PBM (P4,
 *  P5): the file is read row by row (twice for Otsu's method), so memory stays near two
 *  rows of labels plus the fragment records. Other formats are loaded first.
 *  @return as sf_image_load() and sf_image_scan().
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_scan_file(sf_image_scan_t **out, const char *path,
                                           const sf_image_options *opts);

/** Free a result; NULL is a no-op. Invalidates nothing else. @since 0.1.0 */
SF_API void sf_image_scan_free(sf_image_scan_t *scan);

/** Summary of an analysis. Exponents are NaN when their fit is impossible (fewer than 3
 *  usable bins); the flags field then says which one failed. */
typedef struct sf_image_summary {
    uint32_t struct_size;    /**< set by the caller to sizeof(sf_image_summary) */
    uint32_t width;          /**< image width, pixels */
    uint32_t height;         /**< image height, pixels */
    uint32_t maxval;         /**< largest sample value of the image's format */
    int32_t threshold;       /**< level used (Otsu's result or the fixed one) */
    uint32_t connectivity;   /**< 4 or 8 */
    uint64_t fragments;      /**< fragments kept (>= min_size pixels) */
    uint64_t dust;           /**< components dropped as dust */
    uint64_t border_fragments; /**< kept fragments touching the image border */
    uint64_t foreground_pixels; /**< all foreground pixels */
    uint64_t fragment_pixels;   /**< pixels in kept fragments */
    double mass_fraction;    /**< fragment_pixels / foreground_pixels (NaN if none) */
    /** exponent of F(m) ~ m^-tau (NaN if not fitted) */
    double tau, tau_err;     /**< standard error of tau */
    /** exponent of <m> ~ R_g^alpha (NaN if not fitted) */
    double alpha, alpha_err; /**< standard error of alpha */
    /** exponent of f(S) ~ S^-beta beyond the peak of f(S) (NaN if not fitted) */
    double beta, beta_err;   /**< standard error of beta */
    double wall_s;           /**< wall-clock time of the analysis, seconds (a report,
                                  not a result) */
    uint32_t fit_failed;     /**< bit 0: tau, bit 1: alpha, bit 2: beta could not be fitted */
    uint32_t flags;          /**< 0 */
} sf_image_summary;

/** Copy the summary of @p scan into @p out (set out->struct_size to
 *  sizeof(sf_image_summary) first).
 *  @return SF_OK, SF_EINVAL or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_scan_get_summary(const sf_image_scan_t *scan,
                                                  sf_image_summary *out);

/** One fragment. Lengths are in pixel_size units, masses in pixel_size^2. */
typedef struct sf_image_fragment {
    uint32_t struct_size;     /**< sizeof(sf_image_fragment) of the library */
    uint32_t label;           /**< 1..n, raster order of the first pixel */
    uint64_t pixels;          /**< pixel count */
    double mass;              /**< pixels * pixel_size^2 */
    double perimeter_edges;   /**< raw boundary pixel-edge count * pixel_size */
    double perimeter;         /**< corner-count estimator * pixel_size (see @file) */
    double rg;                /**< radius of gyration * pixel_size */
    double shape;             /**< S = rg * perimeter / mass */
    /** centroid x (column index, left column 0; pixel centres at integer + 0) times
     *  pixel_size */
    double cx, cy;            /**< centroid y (row index, top row 0) * pixel_size */
    /** bounding box: smallest column index x, pixels, inclusive */
    uint32_t xmin, ymin;      /**< bounding box: smallest row index y, pixels, inclusive */
    /** bounding box: largest column index x, pixels, inclusive */
    uint32_t xmax, ymax;      /**< bounding box: largest row index y, pixels, inclusive */
    uint32_t touches_border;  /**< 1 if a pixel lies on the image border */
    uint32_t flags;           /**< 0 */
} sf_image_fragment;

/** Copy the fragment table (n records, label order).
 *  @param[out] buf       cap records of elem_size bytes each (may be NULL if cap is 0)
 *  @param[in]  elem_size sizeof(sf_image_fragment) as the caller knows it (>= the 0.1
 *                        size); each record's first elem_size bytes are written
 *  @param[out] n_out     number of fragments (always written when scan is valid)
 *  @return SF_OK, SF_EINVAL, SF_EVERSION (elem_size) or SF_ERANGE (cap < n; nothing copied).
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_scan_copy_fragments(const sf_image_scan_t *scan, void *buf,
                                                     size_t cap, size_t elem_size,
                                                     size_t *n_out);

/** Columns for sf_image_scan_copy_column(). */
enum sf_image_column {
    SF_IMAGE_COL_MASS = 0,            /**< mass */
    SF_IMAGE_COL_PERIMETER = 1,       /**< corner-count contour length */
    SF_IMAGE_COL_PERIMETER_EDGES = 2, /**< raw boundary edge count length */
    SF_IMAGE_COL_RG = 3,              /**< radius of gyration */
    SF_IMAGE_COL_SHAPE = 4,           /**< S */
    SF_IMAGE_COL_CX = 5,              /**< centroid x */
    SF_IMAGE_COL_CY = 6               /**< centroid y */
};

/** Copy one per-fragment quantity as a plain double array (label order), e.g. to feed
 *  masses, R_g and S into the statistics module.
 *  @param[in]  column one of enum sf_image_column
 *  @param[out] n_out  number of fragments (always written when scan is valid)
 *  @return SF_OK, SF_EINVAL (unknown column) or SF_ERANGE (cap < n; nothing copied).
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_scan_copy_column(const sf_image_scan_t *scan, int32_t column,
                                                  double *buf, size_t cap, size_t *n_out);

/** Histograms for sf_image_scan_copy_histogram(). */
enum sf_image_histogram {
    SF_IMAGE_HIST_MASS = 0,    /**< F(m): x = bin centre (mass), y = fragments per unit mass */
    SF_IMAGE_HIST_MEAN_MASS = 1, /**< x = mean R_g of the bin, y = mean mass <m> */
    SF_IMAGE_HIST_SHAPE = 2    /**< f(S): x = bin centre, y = fragments per unit S */
};

/** Copy a histogram used for the fits (only the non-empty bins).
 *  @param[out] x, y  cap values each (may be NULL if cap is 0)
 *  @param[out] n_out number of non-empty bins (always written when scan is valid)
 *  @return SF_OK, SF_EINVAL or SF_ERANGE (cap < n; nothing copied).
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_scan_copy_histogram(const sf_image_scan_t *scan, int32_t which,
                                                     double *x, double *y, size_t cap,
                                                     size_t *n_out);

/** Write fragments.csv-style text (header line, one line per kept fragment); atomic.
 *  @return SF_OK, SF_EINVAL or SF_EIO. @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_scan_write_csv(const sf_image_scan_t *scan, const char *path);

/** Write an RGB PNG of the label image for a visual check: background white, each kept
 *  fragment a colour derived from its label (dust is left white); atomic.
 *  @return SF_OK, SF_EINVAL, SF_ESTATE (the scan was made without keep_labels), SF_EIO
 *          or SF_ENOMEM. @since 0.1.0 */
SF_API SF_NODISCARD int sf_image_scan_write_labels_png(const sf_image_scan_t *scan,
                                                       const char *path);

/** Borrowed label image, row-major width * height: 0 background or dust, else the
 *  fragment label. NULL (with *n_out = 0) if the scan was made without keep_labels.
 *  Valid until sf_image_scan_free(). @since 0.1.0 */
SF_API const uint32_t *sf_image_scan_labels(const sf_image_scan_t *scan, size_t *n_out);

#ifdef __cplusplus
}
#endif
#endif /* SHELLFRAG_SF_IMAGE_H */

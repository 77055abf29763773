/**
 * @file shellfrag/sf_common.h
 * @brief Common definitions of libshellfrag: export macros, version, status codes,
 *        error messages and callback types.
 *
 * Thread safety: every function here may be called from any thread at any time.
 * sf_last_error() is thread-local: it reports the last failure on the calling thread.
 *
 * Thread contract of the whole library: one thread at a time per handle; distinct
 * handles are independent; immutable handles (meshes, fragment sets, statistics) may
 * be shared read-only by any number of threads; sf_sim_request_stop() is the only
 * call allowed on a busy handle. The only mutable global is the thread-local error slot.
 */
#ifndef SHELLFRAG_SF_COMMON_H
#define SHELLFRAG_SF_COMMON_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** @def SF_API
 *  Marks a public declaration (visibility default; dllexport/dllimport on Windows). */
/** @def SF_NODISCARD
 *  The status returned by a fallible function must be checked. */
/** @def SF_DEPRECATED
 *  Marks a function that is kept until the next soname bump; the message names its
 *  replacement. */
#if defined(_WIN32)
#  ifdef SF_BUILDING
#    define SF_API __declspec(dllexport)
#  else
#    define SF_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__)
#  define SF_API __attribute__((visibility("default")))
#else
#  define SF_API
#endif

#if defined(__GNUC__)
#  define SF_NODISCARD __attribute__((warn_unused_result))
#  define SF_DEPRECATED(msg) __attribute__((deprecated(msg)))
#else
#  define SF_NODISCARD
#  define SF_DEPRECATED(msg)
#endif

/** @name Version of the headers (compare with sf_version_number() at run time). */
/**@{*/
#define SF_VERSION_MAJOR 0 /**< major version */
#define SF_VERSION_MINOR 1 /**< minor version */
#define SF_VERSION_PATCH 0 /**< patch version */
#define SF_VERSION_STRING "0.1.0" /**< version as text */
/** version as MAJOR*10000 + MINOR*100 + PATCH */
#define SF_VERSION_NUMBER (SF_VERSION_MAJOR * 10000 + SF_VERSION_MINOR * 100 + SF_VERSION_PATCH)
/**@}*/

/** Version of the library that is linked, as MAJOR*10000 + MINOR*100 + PATCH.
 *  @since 0.1.0 */
SF_API unsigned sf_version_number(void);
/** Version of the library as a static string "MAJOR.MINOR.PATCH"; never NULL.
 *  @since 0.1.0 */
SF_API const char *sf_version_string(void);

/**
 * Status codes. SF_OK is 0, errors are negative. The values are pinned forever and the
 * list is append-only. X(name, value, text).
 */
#define SF_STATUS_MAP(X)                                                   \
    X(SF_OK, 0, "success")                                                 \
    X(SF_EINVAL, -1, "invalid argument")                                   \
    X(SF_ENOMEM, -2, "out of memory")                                      \
    X(SF_EVERSION, -3, "unsupported struct size or version")               \
    X(SF_ERANGE, -4, "buffer too small or value out of range")             \
    X(SF_EHULL, -5, "convex hull (Qhull) failed")                          \
    X(SF_ECANCELED, -6, "canceled by callback or stop request")            \
    X(SF_ESTATE, -7, "handle is in a state that does not allow this call") \
    X(SF_EINTERNAL, -8, "internal error")                                  \
    X(SF_EIO, -9, "input/output error")                                    \
    X(SF_EFORMAT, -10, "bad, truncated or corrupted file or data")         \
    X(SF_EUNSTABLE, -11, "unstable: time step above the stability limit, or the state diverged")            \
    X(SF_ENOTFOUND, -12, "no such item")

/** Status codes; see SF_STATUS_MAP. */
enum sf_status {
#define SF__STATUS_ENUM(name, value, text) name = value,
    SF_STATUS_MAP(SF__STATUS_ENUM)
#undef SF__STATUS_ENUM
    SF_STATUS_LAST_ = -12 /**< equals the last (most negative) code of SF_STATUS_MAP;
                               not a status of its own */
};

/** Static English text for a status code; never NULL ("unknown status" for others).
 *  @since 0.1.0 */
SF_API const char *sf_strerror(int status);

/** The detailed message of the last failed call on this thread, naming the bad value
 *  and the accepted range. Never NULL; "" if no call has failed on this thread. The
 *  text is owned by the library and valid until the next failing call on this thread.
 *  @since 0.1.0 */
SF_API const char *sf_last_error(void);

/** Clear this thread's error message. @since 0.1.0 */
SF_API void sf_clear_error(void);

/** Turn GSL's default abort-on-error handler off, process-wide, in the GSL this library
 *  links. The library never relies on it (it validates before calling GSL), but GSL
 *  code called by the application might. Changes global state of GSL: call it once at
 *  start-up, from one thread. The Python binding calls it at import.
 *  @since 0.1.0 */
SF_API void sf_gsl_abort_off(void);

/**
 * Progress report passed to progress callbacks. Readers check struct_size first;
 * fields are only appended.
 */
typedef struct sf_progress {
    uint32_t struct_size; /**< sizeof(sf_progress) of the library that filled it */
    uint32_t flags;       /**< 0 */
    uint64_t step;        /**< steps (or items) done so far */
    uint64_t step_total;  /**< steps expected, 0 if unknown */
    uint64_t broken;      /**< broken elements so far (simulations), else 0 */
    double time;          /**< simulated time (simulations), else 0 */
    double time_end;      /**< planned end time, 0 if unknown */
    double fraction;      /**< estimate of the fraction done in [0, 1], or -1 if unknown */
    double energy_kinetic; /**< kinetic energy (simulations), else 0 */
} sf_progress;

/** Progress callback: return non-zero to cancel (the call then returns SF_ECANCELED and
 *  leaves its handle consistent and resumable). Called on the caller's thread; only
 *  const accessors may be used on the handle inside it. */
typedef int (*sf_progress_fn)(const sf_progress *p, void *user);

/** Log levels for sf_log_fn (the @p level argument), most severe first. */
enum sf_log_level {
    SF_LOG_ERROR = 0, /**< an error */
    SF_LOG_WARN = 1,  /**< a warning */
    SF_LOG_INFO = 2,  /**< information */
    SF_LOG_DEBUG = 3  /**< debugging detail */
};

/** Logger: receives one line without newline. It must not call the library. */
typedef void (*sf_log_fn)(int level, const char *msg, void *user);

#ifdef __cplusplus
}
#endif
#endif /* SHELLFRAG_SF_COMMON_H */

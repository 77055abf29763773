/* Status texts, the thread-local error message, and the one failure helper. */
#include <stdio.h>

#include <gsl/gsl_errno.h>

#include "sf_internal.h"

/* The only mutable global of the library (STYLE.md C9): one message per thread. */
static _Thread_local char sf_tls_message[SF__ERRMSG_LEN];

const char *sf_strerror(int status)
{
    switch (status) {
#define SF__STATUS_CASE(name, value, text) \
    case value:                            \
        return text;
        SF_STATUS_MAP(SF__STATUS_CASE)
#undef SF__STATUS_CASE
    default:
        return "unknown status";
    }
}

const char *sf_last_error(void) { return sf_tls_message; }

void sf_clear_error(void) { sf_tls_message[0] = '\0'; }

int sf__vfail(char *handle_buf, int code, const char *fmt, va_list ap)
{
    char tmp[SF__ERRMSG_LEN];
    vsnprintf(tmp, sizeof tmp, fmt, ap);
    /* one line: the message is shown in logs and exceptions */
    for (char *c = tmp; *c; c++)
        if (*c == '\n' || *c == '\r') *c = ' ';
    memcpy(sf_tls_message, tmp, sizeof tmp);
    if (handle_buf) memcpy(handle_buf, tmp, sizeof tmp);
    return code;
}

int sf__fail(char *handle_buf, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    sf__vfail(handle_buf, code, fmt, ap);
    va_end(ap);
    return code;
}

void sf_gsl_abort_off(void) { gsl_set_error_handler_off(); }

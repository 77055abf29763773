/* The library-wide API contract: version, status texts, error messages (STYLE.md C13). */
#include <stdio.h>

#include "sf_test.h"

START_TEST(version_matches_header)
{
    ck_assert_uint_eq(sf_version_number(), SF_VERSION_NUMBER);
    ck_assert_str_eq(sf_version_string(), SF_VERSION_STRING);
    char buf[32];
    snprintf(buf, sizeof buf, "%d.%d.%d", SF_VERSION_MAJOR, SF_VERSION_MINOR, SF_VERSION_PATCH);
    ck_assert_str_eq(buf, SF_VERSION_STRING);
}
END_TEST

START_TEST(strerror_every_code)
{
#define CHECK_CODE(name, value, text) \
    ck_assert_str_eq(sf_strerror(value), text); \
    ck_assert_int_le(value, 0);
    SF_STATUS_MAP(CHECK_CODE)
#undef CHECK_CODE
    ck_assert_str_eq(sf_strerror(12345), "unknown status");
    ck_assert_ptr_nonnull(sf_strerror(-999));
}
END_TEST

START_TEST(codes_are_pinned)
{
    /* append-only: these values may never change */
    ck_assert_int_eq(SF_OK, 0);
    ck_assert_int_eq(SF_EINVAL, -1);
    ck_assert_int_eq(SF_ENOMEM, -2);
    ck_assert_int_eq(SF_EVERSION, -3);
    ck_assert_int_eq(SF_ERANGE, -4);
    ck_assert_int_eq(SF_EHULL, -5);
    ck_assert_int_eq(SF_ECANCELED, -6);
    ck_assert_int_eq(SF_ESTATE, -7);
    ck_assert_int_eq(SF_EINTERNAL, -8);
    ck_assert_int_eq(SF_EIO, -9);
    ck_assert_int_eq(SF_EFORMAT, -10);
    ck_assert_int_eq(SF_EUNSTABLE, -11);
    ck_assert_int_eq(SF_ENOTFOUND, -12);
}
END_TEST

START_TEST(last_error_never_null)
{
    sf_clear_error();
    ck_assert_ptr_nonnull(sf_last_error());
    ck_assert_str_eq(sf_last_error(), "");
}
END_TEST

START_TEST(options_struct_size_checked)
{
    sf_mesh_options o;
    SF_ASSERT_RC(sf_mesh_options_default(&o, 3), SF_EVERSION);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "struct_size=3"));
    SF_ASSERT_RC(sf_mesh_options_default(&o, sizeof o + 8), SF_EVERSION);
    SF_ASSERT_RC(sf_mesh_options_default(NULL, sizeof o), SF_EINVAL);
    SF_ASSERT_OK(SF_MESH_OPTIONS_DEFAULT(&o));
    ck_assert_uint_eq(o.struct_size, sizeof o);
    /* a create with an unknown size fails cleanly and sets *out = NULL */
    sf_mesh_t *m = (sf_mesh_t *)&o;
    o.struct_size = 5;
    SF_ASSERT_RC(sf_mesh_create(&m, &o), SF_EVERSION);
    ck_assert_ptr_null(m);
}
END_TEST

START_TEST(free_null_is_noop)
{
    sf_mesh_free(NULL);
}
END_TEST

static void *thread_fail(void *arg)
{
    (void)arg;
    sf_mesh_options o;
    if (sf_mesh_options_default(&o, 1) != SF_EVERSION) return (void *)1;
    return (void *)(strstr(sf_last_error(), "struct_size=1") ? 0 : (void *)1);
}

#include <pthread.h>
START_TEST(last_error_is_thread_local)
{
    sf_mesh_options o;
    SF_ASSERT_RC(sf_mesh_options_default(&o, 2), SF_EVERSION);
    pthread_t t;
    void *res = (void *)1;
    ck_assert_int_eq(pthread_create(&t, NULL, thread_fail, NULL), 0);
    pthread_join(t, &res);
    ck_assert_ptr_null(res);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "struct_size=2"));
}
END_TEST

Suite *sf_api_suite(void);
Suite *sf_api_suite(void)
{
    Suite *s = suite_create("api");
    TCase *c = tcase_create("core");
    tcase_add_test(c, version_matches_header);
    tcase_add_test(c, strerror_every_code);
    tcase_add_test(c, codes_are_pinned);
    tcase_add_test(c, last_error_never_null);
    tcase_add_test(c, free_null_is_noop);
    suite_add_tcase(s, c);
    TCase *e = tcase_create("errors");
    tcase_add_test(e, options_struct_size_checked);
    tcase_add_test(e, last_error_is_thread_local);
    suite_add_tcase(s, e);
    return s;
}

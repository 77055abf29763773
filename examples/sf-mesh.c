/* sf-mesh: build the shell mesh and print one JSON line describing it.
 *   sf-mesh [--nodes N] [--seed S] [--placement uniform|mindist[:F]] [--radius R]
 *           [--out FILE.vtp] [--save FILE]
 * --save writes the mesh itself (sf_mesh_save), for sf-impact and sf-pressure --mesh:
 * a 10^6-node mesh takes seconds to build, and runs on one mesh are then comparable.
 * Without flags: the library's default mesh (23,000 nodes, minimum distance 0.5). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <shellfrag.h>

static int usage(const char *msg)
{
    fprintf(stderr,
            "sf-mesh: %s\n"
            "usage: sf-mesh [--nodes N] [--seed S] [--placement uniform|mindist[:F]]\n"
            "               [--radius R] [--out FILE.vtp] [--save FILE]\n"
            "  --nodes N       points on the sphere, >= 4 (default 23000)\n"
            "  --seed S        RNG seed (default 1)\n"
            "  --placement P   uniform, or mindist with minimum distance F times the mean\n"
            "                  spacing, 0 < F <= 0.8 (default mindist:0.5)\n"
            "  --radius R      sphere radius > 0 (default 1)\n"
            "  --out FILE.vtp  also write the mesh for ParaView\n"
            "  --save FILE     also save the mesh itself (binary, exact), for the\n"
            "                  simulation drivers' --mesh FILE\n",
            msg);
    return 2;
}

static int fail(const char *what, int rc)
{
    fprintf(stderr, "sf-mesh: %s: %s: %s\n", what, sf_strerror(rc), sf_last_error());
    return 1;
}

static int parse_u64(const char *s, unsigned long long max, unsigned long long *out)
{
    char *end;
    errno = 0;
    if (!s || *s == '-') return -1;
    *out = strtoull(s, &end, 10);
    return (errno || end == s || *end || *out > max) ? -1 : 0;
}

static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    if (!s) return -1;
    *out = strtod(s, &end);
    return (errno || end == s || *end) ? -1 : 0;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    sf_mesh_options o;
    int rc = SF_MESH_OPTIONS_DEFAULT(&o);
    if (rc) return fail("options", rc);
    const char *out = NULL, *save = NULL;
    for (int k = 1; k < argc; k++) {
        const char *flag = argv[k], *val = k + 1 < argc ? argv[k + 1] : NULL;
        unsigned long long u;
        if (!strcmp(flag, "--help") || !strcmp(flag, "-h")) {
            usage("help");
            return 0;
        }
        if (!val) return usage("missing value after a flag");
        k++;
        if (!strcmp(flag, "--nodes")) {
            if (parse_u64(val, 4294967295ULL, &u)) return usage("--nodes needs an integer");
            o.n_points = (uint32_t)u;
        } else if (!strcmp(flag, "--seed")) {
            if (parse_u64(val, 18446744073709551615ULL, &u)) return usage("--seed needs an integer");
            o.seed = (uint64_t)u;
        } else if (!strcmp(flag, "--radius")) {
            if (parse_double(val, &o.radius)) return usage("--radius needs a number");
        } else if (!strcmp(flag, "--placement")) {
            if (!strcmp(val, "uniform")) {
                o.placement = SF_PLACEMENT_UNIFORM;
            } else if (!strcmp(val, "mindist")) {
                o.placement = SF_PLACEMENT_MINDIST;
            } else if (!strncmp(val, "mindist:", 8)) {
                o.placement = SF_PLACEMENT_MINDIST;
                if (parse_double(val + 8, &o.min_dist_frac))
                    return usage("--placement mindist:F needs a number F");
            } else {
                return usage("--placement must be uniform, mindist or mindist:F");
            }
        } else if (!strcmp(flag, "--out")) {
            out = val;
        } else if (!strcmp(flag, "--save")) {
            save = val;
        } else {
            return usage("unknown flag");
        }
    }

    double t0 = now();
    sf_mesh_t *m = NULL;
    rc = sf_mesh_create(&m, &o);
    double wall = now() - t0;
    if (rc) {
        /* invalid option values are usage errors too, reported with the library's text */
        if (rc == SF_EINVAL || rc == SF_EVERSION) {
            fprintf(stderr, "sf-mesh: %s\n", sf_last_error());
            return usage("invalid option value");
        }
        return fail("sf_mesh_create", rc);
    }
    sf_mesh_quality q;
    memset(&q, 0, sizeof q);
    q.struct_size = sizeof q;
    rc = sf_mesh_get_quality(m, &q);
    if (rc) {
        sf_mesh_free(m);
        return fail("sf_mesh_get_quality", rc);
    }
    if (out) {
        rc = sf_mesh_write_vtp(m, out);
        if (rc) {
            sf_mesh_free(m);
            return fail("sf_mesh_write_vtp", rc);
        }
    }
    if (save && (rc = sf_mesh_save(m, save))) {
        sf_mesh_free(m);
        return fail("sf_mesh_save", rc);
    }
    size_t n = sf_mesh_n_vertices(m);
    printf("{\"nodes\": %lu, \"triangles\": %lu, \"springs\": %lu, \"radius\": %.17g, "
           "\"seed\": %llu, \"placement\": \"%s\", \"min_dist_frac\": %.17g, "
           "\"area_sum\": %.17g, \"area_sum_over_4piR2\": %.17g, \"area_cv\": %.6g, "
           "\"min_spring\": %.17g, \"mean_spring\": %.17g, \"max_spring\": %.17g, "
           "\"min_dual\": %.17g, \"mean_dual\": %.17g, \"degree_min\": %u, \"degree_max\": %u, "
           "\"bytes_per_node\": %.1f, \"wall_s\": %.6f, \"out\": ",
           (unsigned long)n, (unsigned long)sf_mesh_n_triangles(m),
           (unsigned long)sf_mesh_n_springs(m), o.radius, (unsigned long long)o.seed,
           o.placement == SF_PLACEMENT_UNIFORM ? "uniform" : "mindist",
           o.placement == SF_PLACEMENT_UNIFORM ? 0.0 : o.min_dist_frac, q.area_sum,
           q.area_sum / (4.0 * 3.14159265358979323846 * o.radius * o.radius), q.area_cv,
           q.spring_min, q.spring_mean, q.spring_max, q.dual_min, q.dual_mean,
           (unsigned)q.degree_min, (unsigned)q.degree_max,
           (double)sf_mesh_memory_bytes(m) / (double)n, wall);
    if (out) {
        putchar('"');
        for (const char *c = out; *c; c++) {
            if (*c == '"' || *c == '\\') putchar('\\');
            if ((unsigned char)*c >= 0x20) putchar(*c);
        }
        putchar('"');
    } else {
        fputs("null", stdout);
    }
    puts("}");
    sf_mesh_free(m);
    return 0;
}

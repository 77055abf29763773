/* The convex hull of points on a sphere (their spherical Delaunay triangulation) through
 * Qhull's reentrant library, wrapped as STYLE.md C10 says: a qhT on the stack, messages
 * captured in a memory stream, every Qhull call trapped, all Qhull memory freed. */
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>

#include <libqhull_r/qhull_ra.h>

#include "sf_mesh_internal.h"

/* First line of Qhull's captured messages, for SF_EHULL. */
static void first_line(const char *msg, char *line, size_t cap)
{
    size_t k = 0;
    if (msg)
        while (msg[k] && msg[k] != '\n' && k + 1 < cap) {
            line[k] = msg[k];
            k++;
        }
    line[k] = '\0';
}

int sf__mesh_hull(const double *xyz, size_t n, const uint32_t *names, uint32_t *tri,
                 int *centre_out)
{
    const size_t nt = 2 * n - 4;
    char *msg = NULL;
    size_t msg_len = 0;
    FILE *errf = open_memstream(&msg, &msg_len);
    if (!errf) return sf__fail(NULL, SF_ENOMEM, "mesh: open_memstream failed for Qhull's messages");

    qhT qh_storage;
    qhT *qh = &qh_storage;
    qh_zero(qh, errf);
    /* Qhull only reads the points for "qhull Qt" (no scaling options): the cast is safe,
     * and xyz is left untouched while the qhT lives. */
    int exitcode = qh_new_qhull(qh, 3, (int)n, (coordT *)(uintptr_t)xyz, False, "qhull Qt",
                                NULL, errf);
    volatile int rc = SF_OK;
    volatile size_t t = 0;
    volatile int centre_outside = 0;
    volatile int missing = -1;
    if (exitcode == 0) {
        if (!setjmp(qh->errexit)) {
            qh->NOerrexit = False;
            if ((size_t)qh->num_vertices != n) {
                /* a point Qhull did not keep as a vertex: inside the hull or a near
                 * duplicate of another point */
                unsigned char *seen = calloc(n, 1);
                vertexT *vertex;
                if (seen) {
                    FORALLvertices {
                        int id = qh_pointid(qh, vertex->point);
                        if (id >= 0 && (size_t)id < n) seen[id] = 1;
                    }
                    for (size_t k = 0; k < n; k++)
                        if (!seen[k]) {
                            missing = (int)k;
                            break;
                        }
                    free(seen);
                }
                rc = SF_EINVAL;
            } else {
                facetT *facet;
                FORALLfacets {
                    if (t >= nt) {
                        rc = SF_EHULL;
                        break;
                    }
                    vertexT *vertex, **vertexp;
                    uint32_t id[3];
                    int k = 0;
                    int bad_id = 0;
                    FOREACHvertex_(facet->vertices) {
                        /* vertices are input points: their index is the offset in xyz */
                        ptrdiff_t d = (const double *)vertex->point - xyz;
                        if (d < 0 || d >= (ptrdiff_t)(3 * n)) bad_id = 1;
                        if (k < 3) id[k] = (uint32_t)(d / 3);
                        k++;
                    }
                    if (k != 3 || bad_id) {
                        rc = SF_EHULL;
                        break;
                    }
                    /* offset < 0: the centre is inside this facet's half-space. The
                     * winding is fixed later from the coordinates, which spares a
                     * cache miss on facet->normal per facet here. */
                    if (!(facet->offset < 0)) centre_outside = 1;
                    uint32_t *o = tri + 3 * t;
                    o[0] = id[0];
                    o[1] = id[1];
                    o[2] = id[2];
                    t++;
                }
            }
        } else {
            rc = SF_EHULL;
        }
        qh->NOerrexit = True;
    } else {
        rc = SF_EHULL;
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    fclose(errf);

    int out = rc;
    if (out == SF_EHULL) {
        char line[256];
        first_line(msg, line, sizeof line);
        if (exitcode != 0 || line[0])
            sf__fail(NULL, SF_EHULL, "Qhull failed (exit %d): %s", exitcode,
                     line[0] ? line : "no message");
        else
            sf__fail(NULL, SF_EHULL, "Qhull returned %zu triangular facets, expected %zu",
                     (size_t)t, nt);
    } else if (out == SF_EINVAL) {
        sf__fail(NULL, SF_EINVAL,
                 "input point %ld is not a vertex of the convex hull (near-duplicate of "
                 "another point?): need every point on the hull",
                 missing >= 0 ? (long)names[missing] : -1L);
    } else if (centre_outside) {
        if (centre_out) *centre_out = 1;
        out = sf__fail(NULL, SF_EINVAL,
                       "the sphere centre is not strictly inside the hull of the points (all "
                       "in one hemisphere?): need points all around the sphere");
    } else if (t != nt) {
        out = sf__fail(NULL, SF_EHULL, "Qhull returned %zu triangles, expected 2n-4 = %zu",
                       (size_t)t, nt);
    }
    free(msg);
    return out;
}

/* Mesh files: VTK XML PolyData for ParaView, and the exact binary save/load format.
 *
 * Binary format, version 1, little-endian throughout:
 *   header (64 bytes): magic "SFMESH\r\n" | u32 version | u32 header_size (64) |
 *     u64 n | f64 radius | u64 payload_bytes | u64 checksum | 16 reserved zero bytes
 *   payload: f64 xyz[n][3] | u32 triangles[2n-4][3] | u32 input_order[n]
 * The checksum is FNV-1a 64 over the header with the checksum field zeroed, then the
 * payload. Only the primary data is stored; load rebuilds every derived array with the
 * same code as create, so a loaded mesh is bitwise identical to the saved one, and a
 * file that passes the checksum but is not a closed outward mesh is still refused. */
#include <stdio.h>
#include <stdlib.h>

#include "sf_mesh_internal.h"

#define MESH_MAGIC "SFMESH\r\n"
#define MESH_VERSION 1u
#define HEADER_SIZE 64u
#define OFF_CHECKSUM 40u
/* Loaded vertices must lie on the sphere to this relative tolerance, */
#define LOAD_RADIUS_TOL 0.1 /* the largest point_tolerance create accepts */

static size_t payload_bytes(size_t n)
{
    return 24 * n + 12 * (2 * n - 4) + 4 * n;
}

/* ---- VTK XML PolyData (ASCII: opens in ParaView and any XML reader) ---- */

static int vtp_body(FILE *f, const void *ctx)
{
    const sf_mesh_t *m = ctx;
    fprintf(f, "<?xml version=\"1.0\"?>\n"
               "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
               "  <PolyData>\n"
               "    <Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
               "NumberOfStrips=\"0\" NumberOfPolys=\"%zu\">\n"
               "      <PointData Scalars=\"area\">\n"
               "        <DataArray type=\"Float64\" Name=\"area\" format=\"ascii\">\n",
            m->n, m->nt);
    for (size_t i = 0; i < m->n; i++) fprintf(f, "%.17g\n", m->node_area[i]);
    fprintf(f, "        </DataArray>\n"
               "        <DataArray type=\"UInt32\" Name=\"input_index\" format=\"ascii\">\n");
    for (size_t i = 0; i < m->n; i++) fprintf(f, "%u\n", m->input_order[i]);
    fprintf(f, "        </DataArray>\n"
               "      </PointData>\n"
               "      <CellData Scalars=\"triangle_area\">\n"
               "        <DataArray type=\"Float64\" Name=\"triangle_area\" format=\"ascii\">\n");
    for (size_t t = 0; t < m->nt; t++) fprintf(f, "%.17g\n", m->tri_area[t]);
    fprintf(f, "        </DataArray>\n"
               "      </CellData>\n"
               "      <Points>\n"
               "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (size_t i = 0; i < m->n; i++)
        fprintf(f, "%.17g %.17g %.17g\n", m->xyz[3 * i], m->xyz[3 * i + 1], m->xyz[3 * i + 2]);
    fprintf(f, "        </DataArray>\n"
               "      </Points>\n"
               "      <Polys>\n"
               "        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n");
    for (size_t t = 0; t < m->nt; t++)
        fprintf(f, "%u %u %u\n", m->tri[3 * t], m->tri[3 * t + 1], m->tri[3 * t + 2]);
    fprintf(f, "        </DataArray>\n"
               "        <DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n");
    for (size_t t = 0; t < m->nt; t++) fprintf(f, "%zu\n", 3 * (t + 1));
    fprintf(f, "        </DataArray>\n"
               "      </Polys>\n"
               "    </Piece>\n"
               "  </PolyData>\n"
               "</VTKFile>\n");
    return ferror(f) ? SF_EIO : SF_OK;
}

int sf_mesh_write_vtp(const sf_mesh_t *mesh, const char *path)
{
    if (!mesh || !path)
        return sf__fail(NULL, SF_EINVAL, "sf_mesh_write_vtp: %s is NULL", mesh ? "path" : "mesh");
    return sf__atomic_write(path, vtp_body, mesh, NULL, "sf_mesh_write_vtp");
}

/* ---- binary save ---- */

typedef struct save_ctx {
    const unsigned char *bytes;
    size_t size;
} save_ctx;

static int save_body(FILE *f, const void *ctx)
{
    const save_ctx *s = ctx;
    return fwrite(s->bytes, 1, s->size, f) == s->size ? SF_OK : SF_EIO;
}

int sf_mesh_save(const sf_mesh_t *mesh, const char *path)
{
    if (!mesh || !path)
        return sf__fail(NULL, SF_EINVAL, "sf_mesh_save: %s is NULL", mesh ? "path" : "mesh");
    const size_t n = mesh->n, pay = payload_bytes(n), total = HEADER_SIZE + pay;
    unsigned char *b = calloc(1, total);
    if (!b) return sf__fail(NULL, SF_ENOMEM, "sf_mesh_save: no memory for %zu bytes", total);
    memcpy(b, MESH_MAGIC, 8);
    sf__le_put_u32(b + 8, MESH_VERSION);
    sf__le_put_u32(b + 12, HEADER_SIZE);
    sf__le_put_u64(b + 16, n);
    sf__le_put_f64(b + 24, mesh->radius);
    sf__le_put_u64(b + 32, pay);
    unsigned char *p = b + HEADER_SIZE;
    for (size_t k = 0; k < 3 * n; k++, p += 8) sf__le_put_f64(p, mesh->xyz[k]);
    for (size_t k = 0; k < 3 * mesh->nt; k++, p += 4) sf__le_put_u32(p, mesh->tri[k]);
    for (size_t k = 0; k < n; k++, p += 4) sf__le_put_u32(p, mesh->input_order[k]);
    uint64_t h = sf__fnv1a64(sf__fnv1a64(SF__FNV1A64_OFFSET, b, HEADER_SIZE), b + HEADER_SIZE,
                             pay);
    sf__le_put_u64(b + OFF_CHECKSUM, h);
    save_ctx s = {b, total};
    int rc = sf__atomic_write(path, save_body, &s, NULL, "sf_mesh_save");
    free(b);
    return rc;
}

/* ---- load ---- */

int sf_mesh_load_buffer(sf_mesh_t **out, const void *data, size_t size)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_mesh_load_buffer: out is NULL");
    *out = NULL;
    if (!data) return sf__fail(NULL, SF_EINVAL, "sf_mesh_load_buffer: data is NULL");
    const unsigned char *b = data;
    if (size < HEADER_SIZE)
        return sf__fail(NULL, SF_EFORMAT, "mesh file: %zu bytes, need a %u-byte header", size,
                        HEADER_SIZE);
    if (memcmp(b, MESH_MAGIC, 8) != 0)
        return sf__fail(NULL, SF_EFORMAT, "mesh file: bad magic, not a shellfrag mesh file");
    uint32_t version = sf__le_get_u32(b + 8), hsize = sf__le_get_u32(b + 12);
    if (version != MESH_VERSION || hsize != HEADER_SIZE)
        return sf__fail(NULL, SF_EFORMAT, "mesh file: version %u (header %u bytes), need "
                        "version %u (%u bytes)", version, hsize, MESH_VERSION, HEADER_SIZE);
    uint64_t n64 = sf__le_get_u64(b + 16), pay64 = sf__le_get_u64(b + 32);
    double radius = sf__le_get_f64(b + 24);
    if (n64 < 4 || n64 > SF__MESH_MAX_POINTS)
        return sf__fail(NULL, SF_EFORMAT, "mesh file: n=%llu, need 4 <= n <= %u",
                        (unsigned long long)n64, SF__MESH_MAX_POINTS);
    const size_t n = (size_t)n64, pay = payload_bytes(n);
    if (pay64 != pay || size != HEADER_SIZE + pay)
        return sf__fail(NULL, SF_EFORMAT, "mesh file: %zu bytes (payload field %llu), need "
                        "%zu for n=%zu (truncated or padded?)", size,
                        (unsigned long long)pay64, HEADER_SIZE + pay, n);
    for (unsigned k = 48; k < HEADER_SIZE; k++)
        if (b[k]) return sf__fail(NULL, SF_EFORMAT, "mesh file: reserved header byte %u != 0", k);
    unsigned char head[HEADER_SIZE];
    memcpy(head, b, HEADER_SIZE);
    memset(head + OFF_CHECKSUM, 0, 8);
    uint64_t h = sf__fnv1a64(sf__fnv1a64(SF__FNV1A64_OFFSET, head, HEADER_SIZE),
                             b + HEADER_SIZE, pay);
    if (h != sf__le_get_u64(b + OFF_CHECKSUM))
        return sf__fail(NULL, SF_EFORMAT, "mesh file: checksum mismatch (corrupted)");
    if (!(radius > 0) || !sf__finite(radius))
        return sf__fail(NULL, SF_EFORMAT, "mesh file: radius=%g, need finite > 0", radius);

    sf_mesh_t *m = NULL;
    int rc = sf__mesh_alloc(&m, n, radius);
    if (rc) return rc;
    const unsigned char *p = b + HEADER_SIZE;
    for (size_t k = 0; k < 3 * n; k++, p += 8) m->xyz[k] = sf__le_get_f64(p);
    for (size_t k = 0; k < 3 * m->nt; k++, p += 4) m->tri[k] = sf__le_get_u32(p);
    for (size_t k = 0; k < n; k++, p += 4) m->input_order[k] = sf__le_get_u32(p);
    for (size_t i = 0; i < n && !rc; i++) {
        const double *x = m->xyz + 3 * i;
        double r = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        if (!(fabs(r / radius - 1.0) <= LOAD_RADIUS_TOL))
            rc = sf__fail(NULL, SF_EFORMAT, "mesh file: vertex %zu at |x|=%g, need radius %g",
                          i, r, radius);
    }
    if (!rc) { /* input_order must be a permutation: mark with the csr_off scratch */
        uint32_t *seen = m->csr_off;
        memset(seen, 0, sizeof *seen * (n + 1));
        for (size_t i = 0; i < n && !rc; i++) {
            uint32_t k = m->input_order[i];
            if (k >= n || seen[k]++)
                rc = sf__fail(NULL, SF_EFORMAT, "mesh file: input_order[%zu]=%u repeated or "
                              ">= n=%zu, need a permutation", i, k, n);
        }
    }
    if (!rc) rc = sf__mesh_build(m, 0, SF_EFORMAT, "mesh file");
    if (rc) {
        sf_mesh_free(m);
        return rc;
    }
    *out = m;
    return SF_OK;
}

int sf_mesh_load(sf_mesh_t **out, const char *path)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_mesh_load: out is NULL");
    *out = NULL;
    if (!path) return sf__fail(NULL, SF_EINVAL, "sf_mesh_load: path is NULL");
    unsigned char *buf;
    size_t size;
    int rc = sf__read_file(path, HEADER_SIZE + payload_bytes(SF__MESH_MAX_POINTS), "mesh file",
                           SF_EIO, "sf_mesh_load", &buf, &size);
    if (rc) return rc;
    rc = sf_mesh_load_buffer(out, buf, size);
    free(buf);
    return rc;
}

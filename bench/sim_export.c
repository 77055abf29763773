/* Export the integrator's network to a LAMMPS data file for bench_sim.sh, exactly as
 * perf-anchors 2.1 set LAMMPS up: our mesh (Hilbert order), node masses = Voronoi areas,
 * k = E h wbar / l0 (the library's default uniform cross-section), one quartic bond type
 * per spring with tangent stiffness k at l0 and breaking at l0 (1 + eps_c), geometry
 * scaled by S = 1.5 / l_min so quartic's built-in LJ core never acts, radial velocities
 * v0 * S. Prints the time step our integrator uses (zeta = 0) as JSON.
 *   sim_export N SEED EPS_C V0 OUT.data */
#include <stdio.h>
#include <stdlib.h>

#include "shellfrag.h"

int main(int argc, char **argv)
{
    if (argc != 6) { fprintf(stderr, "usage: sim_export N SEED EPS_C V0 OUT.data\n"); return 2; }
    sf_mesh_options mo;
    sf_sim_options so;
    if (SF_MESH_OPTIONS_DEFAULT(&mo) || SF_SIM_OPTIONS_DEFAULT(&so)) return 1;
    mo.n_points = (uint32_t)atol(argv[1]);
    mo.seed = so.seed = (uint64_t)atoll(argv[2]);
    so.eps_c = atof(argv[3]);
    so.v0 = atof(argv[4]);
    so.zeta = 0;
    sf_mesh_t *m = NULL;
    sf_sim_t *s = NULL;
    int rc = sf_mesh_create(&m, &mo);
    if (!rc) rc = sf_sim_create(&s, m, &so);
    if (rc) { fprintf(stderr, "sim_export: %s: %s\n", sf_strerror(rc), sf_last_error()); return 1; }
    size_t n, ne;
    const double *x = sf_mesh_vertices(m, &n), *l0 = sf_mesh_spring_lengths(m, &ne);
    const double *w = sf_mesh_spring_dual_lengths(m, NULL), *mass = sf_sim_masses(s, NULL);
    const double *v = sf_sim_velocities(s, NULL);
    const uint32_t *sp = sf_mesh_springs(m, NULL);
    double lmin = 1e300, lmax = 0, wbar = 0, lo = 1e300, hi = -1e300;
    for (size_t e = 0; e < ne; e++) {
        if (l0[e] < lmin) lmin = l0[e];
        if (l0[e] > lmax) lmax = l0[e];
        wbar += w[e] / (double)ne;
    }
    const double S = 1.5 / lmin;
    for (size_t i = 0; i < 3 * n; i++) { if (x[i] < lo) lo = x[i]; if (x[i] > hi) hi = x[i]; }
    FILE *fp = fopen(argv[5], "w");
    if (!fp) { perror(argv[5]); return 1; }
    fprintf(fp, "libshellfrag network N=%zu\n\n%zu atoms\n%zu bonds\n1 atom types\n%zu bond types\n\n",
            n, n, ne, ne);
    for (int d = 0; d < 3; d++)
        fprintf(fp, "%.10g %.10g %clo %chi\n", S * lo - 1, S * hi + 1, "xyz"[d], "xyz"[d]);
    fprintf(fp, "\nMasses\n\n1 1.0\n\nBond Coeffs # quartic\n\n");
    for (size_t e = 0; e < ne; e++) {
        /* E(u) = K u^2 (u - B1) u with u = r - Rc: dE/du = 0 at u0 = -L eps_c needs
         * B1 = 4 u0 / 3, and d2E/du2 = k there needs K = k / (4 u0^2) */
        double L = S * l0[e], u0 = -L * so.eps_c, k = so.young * so.thickness * wbar / l0[e];
        fprintf(fp, "%zu %.10g %.10g 0 %.10g 0\n", e + 1, k / (4 * u0 * u0), 4 * u0 / 3, L - u0);
    }
    fprintf(fp, "\nAtoms # bond\n\n");
    for (size_t i = 0; i < n; i++)
        fprintf(fp, "%zu 1 1 %.12g %.12g %.12g\n", i + 1, S * x[3 * i], S * x[3 * i + 1], S * x[3 * i + 2]);
    fprintf(fp, "\nVelocities\n\n");
    for (size_t i = 0; i < n; i++)
        fprintf(fp, "%zu %.12g %.12g %.12g\n", i + 1, S * v[3 * i], S * v[3 * i + 1], S * v[3 * i + 2]);
    fprintf(fp, "\nBonds\n\n");
    for (size_t e = 0; e < ne; e++) fprintf(fp, "%zu %zu %u %u\n", e + 1, e + 1, sp[2 * e] + 1, sp[2 * e + 1] + 1);
    fprintf(fp, "\nRmass\n\n");
    for (size_t i = 0; i < n; i++) fprintf(fp, "%zu %.12g\n", i + 1, mass[i]);
    if (fclose(fp) != 0) { perror(argv[5]); return 1; }
    /* ghosts must reach across the longest (stretched) bond for 2 MPI ranks */
    printf("{\"nodes\":%zu,\"springs\":%zu,\"dt\":%.12g,\"scale\":%.12g,\"skin\":%.6g,"
           "\"commcut\":%.6g}\n", n, ne, sf_sim_dt(s), S, S * wbar * 2, 3 * S * lmax);
    sf_sim_free(s);
    sf_mesh_free(m);
    return 0;
}

/* sf-pressure: a fixed internal pressure p0 from a stress-free start.
 *   sf-pressure --nodes N --seed S --p0 P [--mode all|intact|pulse:T] [--out DIR]
 *               [model flags]
 * Prints one JSON line (see sf_sim_flags.h); progress on stderr. */
#define _POSIX_C_SOURCE 200809L
#include "sf_sim_flags.h"

static int usage(void)
{
    fprintf(stderr, "usage: sf-pressure --nodes N --seed S --p0 P [--mode all|intact|pulse:T]\n"
                    "  [--v0 V]\n" SIM_FLAGS_USAGE);
    return 2;
}

int main(int argc, char **argv)
{
    run_cfg c;
    if (defaults(&c)) return 1;
    c.sim.p0 = 0.01;
    for (int i = 1; i < argc; i++) {
        int r = sim_flag(&c, argc, argv, &i);
        if (r < 0) return usage();
        if (r > 0) continue;
        double x;
        const char *f = argv[i], *a = i + 1 < argc ? argv[i + 1] : "";
        if (!strcmp(f, "--mode")) {
            if (!strcmp(a, "all")) c.sim.pressure_mode = SF_PRESSURE_ALL;
            else if (!strcmp(a, "intact")) c.sim.pressure_mode = SF_PRESSURE_INTACT;
            else if (!strncmp(a, "pulse:", 6) && num(a + 6, &x) && x > 0) {
                c.sim.pressure_mode = SF_PRESSURE_PULSE;
                c.sim.pulse_duration = x;
            } else {
                fprintf(stderr, "sf-pressure: --mode %s: need all, intact or pulse:T (T > 0)\n", a);
                return usage();
            }
        } else {
            const int known = !strcmp(f, "--p0") || !strcmp(f, "--v0");
            if (!known || !num(a, &x)) {
                flag_error("sf-pressure", f, a, known);
                return usage();
            }
            if (!strcmp(f, "--p0")) c.sim.p0 = x;
            else c.sim.v0 = x;
        }
        i++;
    }
    return run_and_report(&c, "sf-pressure");
}

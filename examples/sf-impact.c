/* sf-impact: radial impact (v0 on every node), optionally against a rigid wall.
 *   sf-impact --nodes N --seed S --v0 V [--eps-c E] [--wall [--wall-speed V]
 *             [--wall-gap G] [--wall-stiffness K]] [--out DIR] [model flags]
 * Prints one JSON line (see sf_sim_flags.h); progress on stderr. */
#define _POSIX_C_SOURCE 200809L
#include "sf_sim_flags.h"

static int usage(void)
{
    fprintf(stderr, "usage: sf-impact --nodes N --seed S --v0 V [--wall] [--wall-speed V]\n"
                    "  [--wall-gap G] [--wall-stiffness K]\n" SIM_FLAGS_USAGE);
    return 2;
}

int main(int argc, char **argv)
{
    run_cfg c;
    if (defaults(&c)) return 1;
    c.sim.v0 = 0.05;
    for (int i = 1; i < argc; i++) {
        int r = sim_flag(&c, argc, argv, &i);
        if (r < 0) return usage();
        if (r > 0) continue;
        double x;
        const char *f = argv[i], *a = i + 1 < argc ? argv[i + 1] : "";
        if (!strcmp(f, "--wall")) { c.sim.wall = 1; continue; }
        const int known = !strcmp(f, "--v0") || !strcmp(f, "--wall-speed") ||
                          !strcmp(f, "--wall-gap") || !strcmp(f, "--wall-stiffness");
        if (!known || !num(a, &x)) {
            flag_error("sf-impact", f, a, known);
            return usage();
        }
        if (!strcmp(f, "--v0")) c.sim.v0 = x;
        else if (!strcmp(f, "--wall-speed")) c.sim.wall_speed = x;
        else if (!strcmp(f, "--wall-gap")) c.sim.wall_gap = x;
        else c.sim.wall_stiffness = x;
        i++;
    }
    return run_and_report(&c, "sf-impact");
}

/* Defaults and validation of sf_sim_options (defaults explained in sf_sim.h). */
#include "sf_sim_internal.h"

#define SIM_OPTIONS_V1_SIZE (offsetof(sf_sim_options, t_max) + sizeof(double))
_Static_assert(sizeof(sf_sim_options) == 224, "ABI: sf_sim_options layout of 0.1.0");
_Static_assert(sizeof(sf_sim_energy) == 80, "ABI: sf_sim_energy layout of 0.1.0");
_Static_assert(sizeof(sf_sim_break) == 32, "ABI: sf_sim_break layout of 0.1.0");
_Static_assert(sizeof(sf_sim_network) == 16 + 7 * sizeof(void *), "ABI: sf_sim_network");

static const sf_sim_options sim_defaults = {
    .struct_size = sizeof(sf_sim_options),
    .threads = 0,
    .seed = 1,
    .young = 1.0,
    .density = 1.0,
    .thickness = 1.0,
    .radius = 0.0,
    .cross_section = SF_CROSS_SECTION_UNIFORM, /* model exploration 7.1 */
    .mass_rule = SF_MASS_VORONOI,
    .threshold_rule = SF_THRESHOLD_COMMON, /* the paper: disorder "solely" from the mesh */
    .break_rule = SF_BREAK_ALL,
    .eps_c = 0.02,
    .threshold_width = 0.2,
    .weibull_modulus = 5.0,
    .zeta = 0.5, /* model exploration 7.3: a relaxed final state needs dissipation */
    .gamma = 0.0,
    .bending = 0,
    .pressure_mode = SF_PRESSURE_INTACT, /* the reproduction study's choice (sf_sim.h) */
    .bend_scale = 1.0,
    .theta_c = 0.0,
    .p0 = 0.0,
    .pulse_duration = 0.0,
    .v0 = 0.0,
    .wall = 0,
    .stop_rule = SF_STOP_QUIET,
    .wall_speed = 0.0,
    .wall_gap = 0.0,
    .wall_stiffness = 0.0,
    .dt = 0.0,
    .dt_safety = 0.07, /* energy error < 1e-5, period error of the stiffest spring < 0.1% */
    .quiet_time = 0.0,
    .t_min = 0.0,
    .t_max = 0.0,
};

int sf_sim_options_default(sf_sim_options *opts, size_t struct_size)
{
    return sf__options_default(opts, struct_size, SIM_OPTIONS_V1_SIZE, sizeof *opts,
                               &sim_defaults, "sf_sim_options");
}

#define NEED(cond, ...) \
    do { if (!(cond)) return sf__fail(err, SF_EINVAL, __VA_ARGS__); } while (0)

int sf__sim_options_load(sf_sim_options *o, const sf_sim_options *user, char *err)
{
    int rc = sf__options_load(o, user, SIM_OPTIONS_V1_SIZE, sizeof *o, &sim_defaults,
                              "sf_sim_options");
    if (rc) return rc;
    NEED(o->threads <= 1024, "threads=%u, need 0..1024", o->threads);
    NEED(o->young > 0 && sf__finite(o->young), "young=%g, need a finite value > 0", o->young);
    NEED(o->density > 0 && sf__finite(o->density), "density=%g, need a finite value > 0",
         o->density);
    NEED(o->thickness > 0 && sf__finite(o->thickness), "thickness=%g, need a finite value > 0",
         o->thickness);
    NEED(o->radius >= 0 && sf__finite(o->radius), "radius=%g, need 0 (auto) or a finite value > 0",
         o->radius);
    NEED(o->cross_section == 0 || o->cross_section == 1,
         "cross_section=%d, need 0 (uniform) or 1 (voronoi)", (int)o->cross_section);
    NEED(o->mass_rule == 0 || o->mass_rule == 1, "mass_rule=%d, need 0 (voronoi) or 1 (barycentric)",
         (int)o->mass_rule);
    NEED(o->threshold_rule >= 0 && o->threshold_rule <= 2,
         "threshold_rule=%d, need 0 (common), 1 (uniform) or 2 (weibull)", (int)o->threshold_rule);
    NEED(o->break_rule == 0 || o->break_rule == 1,
         "break_rule=%d, need 0 (all) or 1 (most strained)", (int)o->break_rule);
    NEED(o->eps_c > 0 && o->eps_c < 10, "eps_c=%g, need 0 < eps_c < 10", o->eps_c);
    NEED(o->threshold_width > 0 && o->threshold_width < 1,
         "threshold_width=%g, need 0 < w < 1", o->threshold_width);
    NEED(o->weibull_modulus > 0 && sf__finite(o->weibull_modulus),
         "weibull_modulus=%g, need a finite value > 0", o->weibull_modulus);
    NEED(o->zeta >= 0 && o->zeta <= 10, "zeta=%g, need 0 <= zeta <= 10", o->zeta);
    NEED(o->gamma >= 0 && sf__finite(o->gamma), "gamma=%g, need a finite value >= 0", o->gamma);
    NEED(o->bending == 0 || o->bending == 1, "bending=%d, need 0 or 1", (int)o->bending);
    NEED(o->pressure_mode >= 0 && o->pressure_mode <= 2,
         "pressure_mode=%d, need 0 (all), 1 (intact) or 2 (pulse)", (int)o->pressure_mode);
    NEED(o->bend_scale >= 0 && sf__finite(o->bend_scale), "bend_scale=%g, need a finite value >= 0",
         o->bend_scale);
    NEED(o->theta_c >= 0 && sf__finite(o->theta_c), "theta_c=%g, need 0 (off) or a finite value > 0",
         o->theta_c);
    NEED(o->p0 >= 0 && sf__finite(o->p0), "p0=%g, need a finite value >= 0", o->p0);
    NEED(o->pulse_duration >= 0 && sf__finite(o->pulse_duration),
         "pulse_duration=%g, need a finite value >= 0", o->pulse_duration);
    NEED(o->pressure_mode != SF_PRESSURE_PULSE || o->pulse_duration > 0,
         "pulse_duration=%g, need > 0 with pressure_mode=pulse", o->pulse_duration);
    NEED(sf__finite(o->v0), "v0=%g, need a finite value", o->v0);
    NEED(o->wall == 0 || o->wall == 1, "wall=%d, need 0 or 1", (int)o->wall);
    NEED(o->stop_rule == 0 || o->stop_rule == 1, "stop_rule=%d, need 0 (quiet) or 1 (t_max)",
         (int)o->stop_rule);
    NEED(o->wall_speed >= 0 && sf__finite(o->wall_speed), "wall_speed=%g, need a finite value >= 0",
         o->wall_speed);
    NEED(o->wall_gap >= 0 && sf__finite(o->wall_gap), "wall_gap=%g, need a finite value >= 0",
         o->wall_gap);
    NEED(o->wall_stiffness >= 0 && sf__finite(o->wall_stiffness),
         "wall_stiffness=%g, need 0 (auto) or a finite value > 0", o->wall_stiffness);
    NEED(o->dt >= 0 && sf__finite(o->dt), "dt=%g, need 0 (auto) or a finite value > 0", o->dt);
    NEED(o->dt_safety > 0 && o->dt_safety <= 1, "dt_safety=%g, need 0 < dt_safety <= 1",
         o->dt_safety);
    NEED(o->quiet_time >= 0 && sf__finite(o->quiet_time),
         "quiet_time=%g, need 0 (auto) or a finite value > 0", o->quiet_time);
    NEED(o->t_min >= 0 && sf__finite(o->t_min), "t_min=%g, need a finite value >= 0", o->t_min);
    NEED(o->t_max >= 0 && sf__finite(o->t_max), "t_max=%g, need 0 (auto) or a finite value > 0",
         o->t_max);
    return SF_OK;
}

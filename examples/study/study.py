#!/usr/bin/env python3
"""The reproduction study (docs/reproduction.md): which configuration of the model options
reproduces the paper's DEM results, and how close it comes.

Every study is one `sf-sweep` run (resumable: re-running skips finished realizations) into
DATA/<name>; this script then adds what sf-sweep does not fit itself (tau with an
exponential cut-off, the crossing points of M_max/M_tot, the broken fraction) and writes
DATA/study.json and DATA/study.md (the tables of the report).

  study.py run    [--stage options|paper|size|all] [--reduced] [--data DIR] [--bin DIR]
  study.py report [--data DIR] [--doc docs/reproduction.md]
  study.py figures --nodes N [--data DIR] [--out DIR]   (Figs. 6B, 7, 8 of the paper's
      configuration at N, drawn by the gallery scripts from the study's result files)

--reduced (what `make reproduce` runs) uses fewer realizations and smaller N, so that the
whole study fits in an hour on two cores; the report states the sizes used."""
import argparse
import csv
import glob
import json
import math
import os
import subprocess
import sys
import time

import shellfrag

T_BREATH = 2 * math.pi / math.sqrt(2.0)  # breathing period, R = E = rho = h = 1

# Model configurations (sf-sweep flags). The option study varies one option at a time
# around the 0.1.0 defaults (uniform cross-section, Voronoi masses, spring dashpots
# zeta = 0.5, common eps_c = 0.02, quiet-time stop) on a minimum-distance 0.5 mesh, given
# explicitly so that the study does not change with later defaults. "chosen" is the
# configuration the study picked, which is now the library default (no flags).
BASE = ["--placement", "mindist:0.5"]
CONFIGS = {
    "chosen": [],
    "baseline": BASE,
    "literal": BASE + ["--cross-section", "voronoi", "--zeta", "0"],
    "literal_damped": BASE + ["--cross-section", "voronoi"],
    "undamped": BASE + ["--zeta", "0"],
    "global_damping": BASE + ["--zeta", "0", "--gamma", "0.05"],
    "weibull5": BASE + ["--thresholds", "weibull:5"],
    "uniform_band05": BASE + ["--thresholds", "uniform:0.5"],
    "barycentric": BASE + ["--mass", "barycentric"],
    # D = 1e-3 E h^3 / (12 (1 - nu^2)) = 9e-5 E h R^2, the model exploration's D = 1e-4
    # (the full D of h = R would be a thick shell and cut the stable dt 50-fold)
    "bending": BASE + ["--bending", "--bend-scale", "0.001"],
    "bending_combined": BASE + ["--bending", "--bend-scale", "0.001", "--theta-c", "0.1"],
    "poisson": ["--placement", "uniform"],
    "mindist07": ["--placement", "mindist:0.7"],
    "mindist03": ["--placement", "mindist:0.3"],
    "mindist02": ["--placement", "mindist:0.2"],
    "small_dt": BASE + ["--dt-safety", "0.07"],
    "long_run": BASE + ["--t-max", "%.6g" % (20 * T_BREATH)],
    "most_strained": BASE + ["--break", "max"],
    "mode_all": BASE + ["--mode", "all"],
    "mode_intact": BASE + ["--mode", "intact"],
    "mode_pulse": BASE + ["--mode", "pulse:%.6g" % (0.5 * T_BREATH)],
    "intact_literal": BASE + ["--mode", "intact", "--cross-section", "voronoi"],
    "intact_undamped": BASE + ["--mode", "intact", "--zeta", "0"],
    "intact_weibull5": BASE + ["--mode", "intact", "--thresholds", "weibull:5"],
    "intact_poisson": ["--mode", "intact", "--placement", "uniform"],
    "intact_mindist03": ["--mode", "intact", "--placement", "mindist:0.3"],
}
# Run settings shared by every study: a 4x larger step than the library default (checked
# by the "small_dt" study), ten breathing periods at most, quiet for three.
COMMON = ["--dt-safety", "0.3", "--t-max", "%.6g" % (10 * T_BREATH),
          "--quiet-time", "%.6g" % (3 * T_BREATH), "--bootstrap", "100"]
IMPACT_VALUES = "0.025:0.16:16:log"
PRESSURE_VALUES = "0.004:0.04:16:log"
# paper and finite-size stages: finer grids (E0 steps of 15 %) over the transitions found
# by the option study (v_c ~ 0.045, P_c ~ 0.0065 at N = 3000; v_c ~ 0.035 at 23,000)
FINE_VALUES = {"impact": "0.03:0.12:20:log", "pressure": "0.005:0.03:20:log"}
SIZE_VALUES_50K = {"impact": "0.022:0.08:12:log", "pressure": "0.004:0.016:12:log"}  # E_c and P_c fall with N

OPTION_STUDIES = ([("impact", c) for c in (
    "baseline", "literal", "literal_damped", "undamped", "global_damping", "weibull5",
    "uniform_band05", "barycentric", "bending", "bending_combined", "poisson", "mindist07",
    "mindist03", "mindist02",
    "small_dt", "long_run", "most_strained")] +
    [("pressure", c) for c in ("mode_all", "mode_intact", "mode_pulse", "intact_literal",
                               "intact_undamped", "intact_weibull5", "intact_poisson",
                               "intact_mindist03")])


def studies(stage, reduced, paper_config):
    """(name, load, config, N, R, values) of every study of a stage."""
    out = []
    if stage in ("options", "all"):
        n, r = (2000, 4) if reduced else (3000, 8)
        out += [("%s_%s_N%d" % (ld, c, n), ld, c, n, r, None) for ld, c in OPTION_STUDIES]
    if stage in ("paper", "all"):
        n = 10000 if reduced else 23000
        for ld, c in paper_config:
            # pressure runs at N = 23,000 take longer (serial pressure forces): one
            # realization fewer to fit the session
            r = 4 if reduced or ld == "impact" else 3
            out.append(("%s_%s_N%d" % (ld, c, n), ld, c, n, r, FINE_VALUES[ld]))
    if stage in ("size", "all"):
        sizes = (2000, 5000) if reduced else (5000, 10000, 50000)
        for n in sizes:
            r = 4 if reduced else (4 if n <= 10000 else 2)
            for ld, c in paper_config:
                values = SIZE_VALUES_50K[ld] if n > 23000 else FINE_VALUES[ld]
                name = "%s_%s_N%d" % (ld, c, n)
                if name not in [s[0] for s in out]:
                    out.append((name, ld, c, n, r, values))
    return out


# The configurations chosen by the options stage (see docs/reproduction.md).
PAPER_CONFIG = [("impact", "mindist03"), ("pressure", "intact_mindist03")]


def run_study(s, data, bindir):
    name, load, config, n, r, values = s
    out = os.path.join(data, name)
    values = values or (IMPACT_VALUES if load == "impact" else PRESSURE_VALUES)
    cmd = [os.path.join(bindir, "sf-sweep"), "--load", load, "--values", values,
           "--realizations", str(r), "--nodes", str(n), "--seed", "1", "--workers", "2",
           "--out", out] + COMMON + CONFIGS[config]
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines = p.stdout.strip().splitlines()
    if p.returncode != 0:
        sys.stderr.write(p.stderr[-2000:])
        if p.returncode != 1 or not lines:  # 1: some jobs failed; the rest is analysed
            raise SystemExit("study %s failed: %s" % (name, " ".join(cmd)))
    summary = json.loads(lines[-1])
    # jobs that failed (e.g. diverged: pressure mode ALL after break-up) are reported
    summary["failed_reasons"] = sorted({ln.split(": ", 3)[-1][:160] for ln in p.stderr.splitlines()
                                        if ln.startswith("sf-sweep: job")})[:5]
    summary.update(study=name, config=config, flags=CONFIGS[config], command=" ".join(
        ["sf-sweep"] + cmd[1:]), realizations=r, values_spec=values)
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f)
    print("%-32s %4d jobs ran in %6.0f s" % (name, summary["ran"], time.time() - t0), file=sys.stderr)


def read_csv(path):
    with open(path) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def crossing(rows, level):
    """Control value where <M_max/M_tot> first falls below level (log interpolation)."""
    for a, b in zip(rows, rows[1:]):
        if a["mmax"] >= level > b["mmax"]:
            t = (a["mmax"] - level) / (a["mmax"] - b["mmax"])
            return math.exp(math.log(a["control"]) + t * math.log(b["control"] / a["control"]))
    return None


def tau_fits(out, n_nodes, xc, rows):
    """tau for each control value between x_c and 4 x_c, from the node counts of the
    fragments (the largest of each realization left out) of at least 3 nodes: tau of
    F(m) ~ m^-tau exp(-m/m*) (discrete MLE, m* free), and tau_ls, the least-squares slope
    of the log-binned F(m) over 3..100 nodes (the window of the model exploration)."""
    counts = {}
    for path in glob.glob(os.path.join(out, "res_v*_r*.sfr")):
        res = shellfrag.SweepResult.load(path)
        info = res.info()
        counts.setdefault(info["value_index"], []).extend(list(res.node_counts)[1:])
    fits = []
    for k, row in enumerate(rows):
        if xc is None or not (xc < row["control"] <= 4 * xc) or k not in counts:
            continue
        c = [float(x) for x in counts[k] if x >= 3]
        if len(c) < 30:
            continue
        try:
            f = shellfrag.stats.fit_cutoff(c, 3, discrete=True)
            ls = shellfrag.stats.fit_powerlaw_ls(c, xmin=3, xmax=100, base=2.0)
        except shellfrag.ShellfragError:
            continue
        fits.append({"control": row["control"], "x": row["control"] / xc, "tau": f["tau"],
                     "tau_err": f["tau_err"], "m_star_nodes": f["m_star"], "n": len(c),
                     "tau_ls": ls["tau"], "tau_ls_err": ls["tau_err"]})
    return fits


def collapse_normalisations(out, xc, rows, r):
    """delta of the collapse F(m) <M>^delta vs m/<M> above x_c (as sf-sweep does) for two
    normalisations of F: fragments per shell per unit mass (sf-sweep's; mass conservation
    makes delta = 2 for it, see docs/reproduction.md) and the probability density (F
    divided by the fragments per shell in the histogram)."""
    fm = read_csv(os.path.join(out, "fm.csv"))
    curves_n, curves_p, mavg = [], [], []
    for row in rows:
        if xc is None or row["control"] <= xc or row["mavg"] <= 0:
            continue
        pts = [b for b in fm if b["control"] == row["control"] and b["count"] > 0]
        if len(pts) < 3:
            continue
        per_shell = sum(b["count"] for b in pts) / r
        curves_n.append(([b["center"] for b in pts], [b["density"] for b in pts]))
        curves_p.append(([b["center"] for b in pts], [b["density"] / per_shell for b in pts]))
        mavg.append(row["mavg"])
    if len(mavg) < 2:
        return None, None, None
    try:
        cn = shellfrag.stats.fit_collapse(curves_n, mavg)
        dp = shellfrag.stats.fit_collapse(curves_p, mavg)["delta"]
        # tau as the paper reads it off the rescaled plot: the slope of the collapsed
        # curves before the cut-off, m/<M> in [0.003, 0.3]
        xs = [x for c in cn["scaled"] for x in list(c[0])]
        ys = [y for c in cn["scaled"] for y in list(c[1])]
        tc = -shellfrag.stats.fit_loglog(xs, ys, xmin=0.003, xmax=0.3)["slope"]
        return cn["delta"], dp, tc
    except shellfrag.ShellfragError:
        return None, None, None


def analyse(data, name):
    out = os.path.join(data, name)
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    # the directory name is the study's (name = load_config_N<n>)
    s["study"] = name
    s["config"] = name[len(s["load"]) + 1:name.rindex("_N")]
    s["flags"] = CONFIGS.get(s["config"], s.get("flags"))
    rows = read_csv(os.path.join(out, "order_parameters.csv"))
    reals = read_csv(os.path.join(out, "realizations.csv"))
    xc = s.get("E_c", s.get("P_c"))
    s["x90"], s["x50"], s["x10"] = (crossing(rows, v) for v in (0.9, 0.5, 0.1))
    if s["x90"] and s["x10"] and s["x50"]:
        s["width"] = (s["x10"] - s["x90"]) / s["x50"]  # relative width in the control
    s["tau_fits"] = tau_fits(out, s["nodes"], xc, rows)
    near = [t for t in s["tau_fits"] if t["x"] <= 2.0]
    s["tau"] = sum(t["tau"] for t in near) / len(near) if near else None
    s["tau_ls"] = sum(t["tau_ls"] for t in near) / len(near) if near else None
    s["delta_number"], s["delta_prob"], s["tau_collapse"] = collapse_normalisations(
        out, xc, rows, s["realizations"])
    # abruptness: the largest step of <M_max/M_tot> between neighbouring values
    s["max_step"] = max((a["mmax"] - b["mmax"] for a, b in zip(rows, rows[1:])), default=0)
    s["mavg_peak"] = max(rows, key=lambda r: r["mavg"])["control"]
    s["rows"] = rows
    s["n_realizations_found"] = len(reals)
    return s


def fmt(v, e=None, p=2):
    if v is None:
        return "-"
    return ("%.*f" % (p, v)) + ("" if e is None else " ± %.*f" % (p, e))


def row_text(s):
    xc, xe = (s.get("E_c"), s.get("E_c_err")) if "E_c" in s else (s.get("P_c"), s.get("P_c_err"))
    return "| %s | `%s` | %d | %d | %s | %.2f | %s | %s | %s | %s | %s | %s | %s | %s |" % (
        s["study"], " ".join(s["flags"]) or "(library defaults)", s["nodes"], s["realizations"],
        "%.4f ± %.4f" % (xc, xe) if xc is not None else "- (%s)" % s.get("critical_fit"),
        s["max_step"], fmt(s.get("alpha_mmax"), s.get("alpha_mmax_err")),
        fmt(s.get("beta_mmax"), s.get("beta_mmax_err")),
        fmt(s.get("gamma_mavg"), s.get("gamma_mavg_err")),
        fmt(s.get("delta_collapse"), s.get("delta_collapse_err")), fmt(s["tau_collapse"]),
        fmt(s["tau_ls"]), fmt(s["tau"]), "%d of %d" % (s["missing"], s["jobs"]) if s.get("missing") else "0")


def report(data, doc=None):
    results = []
    for path in sorted(glob.glob(os.path.join(data, "*", "summary.json"))):
        results.append(analyse(data, os.path.basename(os.path.dirname(path))))
    with open(os.path.join(data, "study.json"), "w") as f:
        json.dump(results, f, indent=1)
    # sorted as in the report: the option study (by load, then name), then the chosen
    # configuration of each load by N (the paper's N and the finite-size series)
    chosen = {"%s_%s" % pc for pc in PAPER_CONFIG}
    is_chosen = [("%s_%s" % (s["load"], s["config"])) in chosen for s in results]
    options = [s for s, c in zip(results, is_chosen) if s["nodes"] <= 3000 or not c]
    series = sorted((s for s, c in zip(results, is_chosen) if c), key=lambda s: (s["load"], s["nodes"]))
    header = ["| study | flags (beyond the common ones) | N | R | x_c (E_c or P_c) | largest "
              "step of <M_max/M_tot> | alpha_mmax | beta_mmax | gamma_mavg | delta_collapse | "
              "tau (collapse slope) | tau (LS, 3-100 nodes) | tau (cut-off MLE) | failed jobs |",
              "|" + "---|" * 14]
    tables = {"OPTION_TABLE": header + [row_text(s) for s in options],
              "SIZE_TABLE": header + [row_text(s) for s in series]}
    lines = []
    for title, key in (("Option study", "OPTION_TABLE"), ("Chosen configuration by N", "SIZE_TABLE")):
        lines += ["", "### " + title, ""] + tables[key]
    text = "\n".join(lines) + "\n"
    with open(os.path.join(data, "study.md"), "w") as f:
        f.write(text)
    print(text)
    if doc:
        splice_tables(doc, tables)


def splice_tables(doc, tables):
    """Replace the lines between <!-- NAME --> and <!-- /NAME --> of the report doc by
    the table NAME (atomically: a temporary file renamed over the doc)."""
    with open(doc) as f:
        text = f.read().split("\n")
    for key, rows in tables.items():
        begin, end = "<!-- %s -->" % key, "<!-- /%s -->" % key
        if text.count(begin) != 1 or text.count(end) != 1 or text.index(begin) > text.index(end):
            raise SystemExit("%s: need exactly one line %s before one line %s" % (doc, begin, end))
        text = text[:text.index(begin) + 1] + rows + text[text.index(end):]
    with open(doc + ".tmp", "w") as f:
        f.write("\n".join(text))
    os.replace(doc + ".tmp", doc)


def sim_dict(flags):
    """The sf_sim_options (Python names) that the sf-sweep flags of a study set; analysis
    flags are skipped. Refuses what is not a simulation option (e.g. --placement)."""
    names = {"--dt-safety": "dt_safety", "--t-max": "t_max", "--quiet-time": "quiet_time",
             "--zeta": "zeta", "--gamma": "gamma", "--theta-c": "theta_c", "--eps-c": "eps_c"}
    sim, i = {}, 0
    while i < len(flags):
        f, v = flags[i], flags[i + 1] if i + 1 < len(flags) else None
        i += 2
        if f in names:
            sim[names[f]] = float(v)
        elif f == "--cross-section":
            sim["cross_section"] = v
        elif f == "--mass":
            sim["mass_rule"] = v
        elif f == "--break":
            sim["break_rule"] = "most_strained" if v == "max" else v
        elif f == "--mode":
            sim["pressure_mode"] = v.split(":")[0]
            if v.startswith("pulse:"):
                sim["pulse_duration"] = float(v[6:])
        elif f == "--thresholds":
            rule, _, w = v.partition(":")
            sim["threshold_rule"] = rule
            if rule != "common":
                sim["threshold_width" if rule == "uniform" else "weibull_modulus"] = float(w)
        elif f == "--bending":
            sim["bending"] = 1
            i -= 1
        elif f == "--placement" and v in ("mindist", "mindist:0.3"):
            pass  # the library's default mesh, which the gallery scripts use
        elif f != "--bootstrap":
            raise SystemExit("figures: %s %s is not a simulation option (the gallery scripts "
                             "use the default mesh)" % (f, v))
    return sim


def figures(data, out, n):
    """Figs. 6B, 7 and 8 for the paper configuration at N = n: a definitions file in the
    gallery's format (sweep.py) over the study's result directories, then the gallery."""
    figdata = os.path.join(data, "figdata_N%d" % n)
    os.makedirs(figdata, exist_ok=True)
    loads, r = {}, None
    for load, config in PAPER_CONFIG:
        name = "%s_%s_N%d" % (load, config, n)
        with open(os.path.join(data, name, "summary.json")) as f:
            summary = json.load(f)
        r = summary["realizations"]
        link = os.path.join(figdata, load)
        if os.path.islink(link):
            os.remove(link)
        os.symlink(os.path.join("..", name), link)
        loads[load] = {"realizations": r, "values": shellfrag.sweep.parse_values(summary.get(
            "values_spec", IMPACT_VALUES if load == "impact" else PRESSURE_VALUES)), "sim": sim_dict(COMMON + CONFIGS[config])}
    with open(os.path.join(figdata, "sweep.json"), "w") as f:
        json.dump({"nodes": n, "realizations": r, "sim": loads["impact"]["sim"], "loads": loads}, f, indent=1)
    gallery = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python")
    for script in ("fig7_critical.py", "fig8_collapse.py", "fig6_cracks.py"):
        subprocess.run([sys.executable, os.path.join(gallery, script), "--data", figdata, "--out", out],
                       check=True)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=("run", "report", "list", "figures"))
    p.add_argument("--stage", default="all", choices=("options", "paper", "size", "all"))
    p.add_argument("--reduced", action="store_true")
    p.add_argument("--only", default="", help="comma-separated study names (default all)")
    p.add_argument("--data", default=os.path.join("build", "study"))
    p.add_argument("--bin", default=os.path.join("build", "bin"))
    p.add_argument("--nodes", type=int, default=23000, help="figures: N of the paper stage")
    p.add_argument("--out", default=os.path.join("build", "study", "figures"), help="figures: PNG directory")
    p.add_argument("--doc", help="report: also write the tables into this file (docs/reproduction.md)"
                   " between its <!-- OPTION_TABLE --> and <!-- SIZE_TABLE --> markers")
    a = p.parse_args()
    todo = studies(a.stage, a.reduced, PAPER_CONFIG)
    if a.only:
        todo = [s for s in todo if s[0] in a.only.split(",")]
    if a.what == "list":
        for s in todo:
            print(s[0])
    elif a.what == "run":
        os.makedirs(a.data, exist_ok=True)
        for s in todo:
            run_study(s, a.data, a.bin)
        report(a.data, a.doc)
    elif a.what == "figures":
        figures(a.data, a.out, a.nodes)
    else:
        report(a.data, a.doc)


if __name__ == "__main__":
    main()

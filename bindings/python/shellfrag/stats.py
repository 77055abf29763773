"""Statistics of fragments (sf_stats): histograms, binned means, fits, critical point,
data collapse. Every function is pure and returns dicts of numbers or arrays (ndarrays
with numpy, lists or memoryviews without)."""
import ctypes
import math

from . import _protos
from ._arrays import as_doubles, column, copy_out, length, np
from ._errors import check
from ._handle import make_options, options_dict
from ._lib import C, lib

SIDES = {"above": C["SF_CRITICAL_ABOVE"], "below": C["SF_CRITICAL_BELOW"], "both": C["SF_CRITICAL_BOTH"]}
HIST_COLUMNS = ("lo", "hi", "center", "count", "density", "err")
BINNED_COLUMNS = ("center", "count", "xmean", "mean", "err")


def _result(cls):
    return cls(struct_size=ctypes.sizeof(cls))


def _hist_opts(options):
    return make_options(_protos.sf_hist_options, "sf_hist_options_default", options)


def _columns(table, names):
    return {name: column(table, j) for j, name in enumerate(names)}


def mass_summary(masses, include_largest=False, dust_mass=0.0):
    """Order parameters of one realization from its fragment masses (a dict as
    Fragments.summary(), with n_nodes = number of masses)."""
    m, n = as_doubles(masses)
    s = _result(_protos.sf_frags_summary)
    check(lib.sf_stats_mass_summary(m, n, int(bool(include_largest)), float(dust_mass), ctypes.byref(s)))
    return options_dict(s)


def group_means(control, values):
    """Means per control value. values: [n][n_q] rows (NaN = missing). Returns a list of
    dicts {control, n, mean: [n_q], err: [n_q], count: [n_q]} in increasing control."""
    c, n = as_doubles(control)
    nq = length(values[0]) if n else 0
    v, rows = as_doubles(values, nq)
    if rows != n:
        raise ValueError("values needs %d rows (one per control value), got %d" % (n, rows))
    width = 2 + 3 * nq
    table = copy_out(lambda buf, cap, n_out: lib.sf_stats_group_means(c, v, n, nq, buf, cap, n_out),
                     ctypes.c_double, width)
    rows = table.tolist() if hasattr(table, "tolist") else table
    return [{"control": r[0], "n": int(r[1]), "mean": r[2::3], "err": r[3::3],
             "count": [int(x) for x in r[4::3]]} for r in rows]


def histogram(x, lo=0.0, hi=0.0, base=2 ** 0.25, dust_mass=0.0, n_realizations=1.0):
    """Log-binned density of the positive values of x (F(m), f(S)): a dict of columns
    lo, hi, center, count, density, err (density = count / (width n_realizations))."""
    a, n = as_doubles(x)
    o = _hist_opts(dict(lo=lo, hi=hi, base=base, dust_mass=dust_mass, n_realizations=n_realizations))
    t = copy_out(lambda buf, cap, n_out: lib.sf_stats_histogram(a, n, ctypes.byref(o), buf, cap, n_out),
                 ctypes.c_double, C["SF_HIST_NCOL"])
    return _columns(t, HIST_COLUMNS)


def binned_mean(x, y, lo=0.0, hi=0.0, base=2 ** 0.25):
    """Mean of y on logarithmic bins of x (<m> against R_g): columns center, count,
    xmean, mean, err (non-empty bins only)."""
    a, n = as_doubles(x)
    b, ny = as_doubles(y)
    if ny != n:
        raise ValueError("x and y differ in length: %d and %d" % (n, ny))
    o = _hist_opts(dict(lo=lo, hi=hi, base=base))
    t = copy_out(lambda buf, cap, n_out: lib.sf_stats_binned_mean(a, b, n, ctypes.byref(o), buf, cap, n_out),
                 ctypes.c_double, C["SF_BINNED_NCOL"])
    return _columns(t, BINNED_COLUMNS)


def fit_loglog(x, y, w=None, xmin=0.0, xmax=math.inf):
    """Weighted least squares of ln y on ln x over xmin <= x <= xmax: slope, slope_err,
    intercept, r2, n_used."""
    a, n = as_doubles(x)
    b, _ = as_doubles(y)
    c = as_doubles(w)[0] if w is not None else None
    f = _result(_protos.sf_ls_fit)
    check(lib.sf_stats_fit_loglog(a, b, c, n, float(xmin), float(xmax), ctypes.byref(f)))
    return options_dict(f)


def fit_powerlaw_ls(x, xmin=0.0, xmax=math.inf, **hist):
    """tau by least squares on the log-binned density of x (slope = -tau); hist: the
    histogram options (lo, hi, base, dust_mass, n_realizations)."""
    a, n = as_doubles(x)
    o = _hist_opts(hist)
    f = _result(_protos.sf_ls_fit)
    check(lib.sf_stats_fit_powerlaw_ls(a, n, ctypes.byref(o), float(xmin), float(xmax), ctypes.byref(f)))
    d = options_dict(f)
    d["tau"], d["tau_err"] = -d["slope"], d["slope_err"]
    return d


def fit_powerlaw(x, discrete=False, n_bootstrap=0, max_candidates=100, seed=1, xmin=0.0, min_tail=50):
    """Maximum-likelihood power law (Clauset, Shalizi, Newman 2009) with x_min by the KS
    distance unless xmin > 0: tau, tau_err, xmin, ks, p_value (-1 without bootstrap),
    n, n_tail, loglik."""
    a, n = as_doubles(x)
    o = make_options(_protos.sf_powerlaw_options, "sf_powerlaw_options_default",
                     dict(discrete=int(bool(discrete)), n_bootstrap=n_bootstrap,
                          max_candidates=max_candidates, seed=seed, xmin=xmin, min_tail=min_tail))
    f = _result(_protos.sf_powerlaw_fit)
    check(lib.sf_stats_fit_powerlaw(a, n, ctypes.byref(o), ctypes.byref(f)))
    return options_dict(f)


def fit_cutoff(x, xmin, discrete=False):
    """MLE of p(m) ~ m^-tau exp(-m/m_star) over m >= xmin: tau, m_star, errors.
    discrete=True: integer data (e.g. node counts), xmin an integer >= 1."""
    a, n = as_doubles(x)
    f = _result(_protos.sf_cutoff_fit)
    fn = lib.sf_stats_fit_cutoff_discrete if discrete else lib.sf_stats_fit_cutoff
    check(fn(a, n, float(xmin), ctypes.byref(f)))
    return options_dict(f)


def fit_cutoff_ls(x, xmin=0.0, xmax=math.inf, **hist):
    """Least squares of ln F = ln A - tau ln m - m/m_star on the log-binned density."""
    a, n = as_doubles(x)
    o = _hist_opts(hist)
    f = _result(_protos.sf_cutoff_fit)
    check(lib.sf_stats_fit_cutoff_ls(a, n, ctypes.byref(o), float(xmin), float(xmax), ctypes.byref(f)))
    return options_dict(f)


def fit_critical(x, y, sigma=None, side="above", n_bootstrap=200, seed=1, xc_lo=0.0, xc_hi=0.0):
    """The x_c that makes ln y against ln|x - x_c| most linear (the paper's method):
    xc, xc_err, exponent_above/_below (y ~ |x - x_c|^-exponent) and their errors."""
    a, n = as_doubles(x)
    b, _ = as_doubles(y)
    s = as_doubles(sigma)[0] if sigma is not None else None
    o = make_options(_protos.sf_critical_options, "sf_critical_options_default",
                     dict(side=side, n_bootstrap=n_bootstrap, seed=seed, xc_lo=xc_lo, xc_hi=xc_hi),
                     {"side": SIDES})
    f = _result(_protos.sf_critical_fit)
    check(lib.sf_stats_fit_critical(a, b, s, n, ctypes.byref(o), ctypes.byref(f)))
    return options_dict(f)


def fit_collapse(curves, mavg):
    """delta_collapse that best collapses F(m) <M>^delta against m/<M>.
    curves: a list of (m, F) pairs (m increasing); mavg: <M> of each curve.
    Returns delta, delta_err, quality, n_pairs and "scaled": per curve (m/<M>, F <M>^delta)
    (skipped points, F <= 0, are left out)."""
    ms, fs, offsets = [], [], [0]
    for m, F in curves:
        m, F = list(m), list(F)
        if len(m) != len(F):
            raise ValueError("a curve's m and F differ in length: %d and %d" % (len(m), len(F)))
        ms.extend(m)
        fs.extend(F)
        offsets.append(len(ms))
    am, _ = as_doubles(ms)
    af, _ = as_doubles(fs)
    off = (ctypes.c_size_t * len(offsets))(*offsets)
    av, nc = as_doubles(mavg)
    if nc != len(curves):
        raise ValueError("mavg needs %d values (one per curve), got %d" % (len(curves), nc))
    scaled = (ctypes.c_double * max(1, 2 * len(ms)))()
    f = _result(_protos.sf_collapse_fit)
    check(lib.sf_stats_fit_collapse(am, af, off, len(curves), av, ctypes.byref(f), scaled))
    d = options_dict(f)
    out = []
    for k in range(len(curves)):
        pts = [(scaled[2 * i], scaled[2 * i + 1]) for i in range(offsets[k], offsets[k + 1])
               if fs[i] > 0]
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        out.append((np.array(xs), np.array(ys)) if np is not None else (xs, ys))
    d["scaled"] = out
    return d


def write_csv(path, columns, rows, comment=None):
    """Write rows [n][len(columns)] as CSV with a '#' comment and a header (atomic)."""
    names = list(columns)
    data, n = as_doubles(rows, len(names))
    check(lib.sf_stats_write_csv(str(path).encode(), None if comment is None else comment.encode(),
                                 ",".join(names).encode(), data, n, len(names)))

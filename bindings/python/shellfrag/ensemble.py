"""Realizations at several control values (E0, P0, p, ...): sf_ensemble.

Results are computed on demand from the records in increasing (control, realization)
order, so they do not depend on the order of add() calls or merges."""
import ctypes

from . import _protos
from ._arrays import as_doubles, column, copy_out, to_c_array
from ._errors import check
from ._handle import Handle, make_options, options_dict
from ._lib import C, lib
from .fragments import Fragments
from .stats import BINNED_COLUMNS, HIST_COLUMNS, SIDES, _hist_opts

#: keys of means() rows, with the sf_ensemble_column of each (errors follow as key_err)
MEANS = (("mmax_frac", "SF_ENS_MMAX"), ("m2nd_frac", "SF_ENS_M2ND"), ("n_fragments", "SF_ENS_NFRAG"),
         ("n_dust", "SF_ENS_NDUST"), ("mavg", "SF_ENS_MAVG"), ("mavg_with_largest", "SF_ENS_MAVG_ALL"),
         ("dust_mass_frac", "SF_ENS_DUST_FRAC"), ("mass_total", "SF_ENS_MTOT"))
REALIZATION = (("control", "SF_ENS_REAL_CONTROL"), ("n_fragments", "SF_ENS_REAL_NFRAG"),
               ("n_dust", "SF_ENS_REAL_NDUST"), ("mmax_frac", "SF_ENS_REAL_MMAX"),
               ("m2nd_frac", "SF_ENS_REAL_M2ND"), ("mavg", "SF_ENS_REAL_MAVG"),
               ("mavg_with_largest", "SF_ENS_REAL_MAVG_ALL"), ("dust_mass_frac", "SF_ENS_REAL_DUST_FRAC"),
               ("mass_total", "SF_ENS_REAL_MTOT"))
VALUES = {"mass": C["SF_ENS_VALUE_MASS"], "rg": C["SF_ENS_VALUE_RG"], "shape": C["SF_ENS_VALUE_SHAPE"]}
COLLAPSE_COLUMNS = ("control", "m", "F", "x", "y")
POOLED = float("nan")  # control value that selects every realization


def _flag(v):
    return int(bool(v))


class Ensemble(Handle):
    """ens = Ensemble(include_largest=False, dust_max_nodes=1, keep_fragments=True);
    ens.add(E0, fragments) per realization; then means(), histogram(E0), mass_vs_rg(E0),
    critical(side="both"), collapse(x_lo=...). control=POOLED (NaN) pools everything."""

    _free = "sf_ensemble_free"

    def __init__(self, **options):
        super().__init__()
        options = {k: (_flag(v) if isinstance(v, bool) else v) for k, v in options.items()}
        opts = make_options(_protos.sf_ensemble_options, "sf_ensemble_options_default", options)
        check(lib.sf_ensemble_create(ctypes.byref(self._h), ctypes.byref(opts)))
        self._next_id = {}

    @classmethod
    def _wrap(cls, create):
        """An Ensemble made by another module's constructor create(out_pointer)."""
        ens = cls.__new__(cls)
        Handle.__init__(ens)
        ens._next_id = {}
        check(create(ctypes.byref(ens._h)))
        return ens

    def _check(self, rc):
        check(rc, lambda: lib.sf_ensemble_errmsg(self._h).decode("utf-8", "replace"))

    def _id(self, control, realization):
        if realization is None:
            realization = self._next_id.get(control, 0)
            while lib.sf_ensemble_contains(self.handle, control, realization):
                realization += 1
        self._next_id[control] = realization + 1
        return realization

    def add(self, control, fragments, realization=None, node_counts=None, rg=None, shape=None):
        """One realization: a Fragments object, or fragment masses (plus optional
        node_counts, rg, shape of the same length). realization: its id (default: the
        next free one at this control value). A key may be added once."""
        control = float(control)
        rid = self._id(control, realization)
        if isinstance(fragments, Fragments):
            self._check(lib.sf_ensemble_add_frags(self.handle, control, rid, fragments.handle))
            return rid
        m, n = as_doubles(fragments)
        extra = []
        for name, values, ctype in (("node_counts", node_counts, ctypes.c_uint32), ("rg", rg, ctypes.c_double),
                                    ("shape", shape, ctypes.c_double)):
            if values is None:
                extra.append(None)
                continue
            arr, k = to_c_array(values, ctype)
            if k != n:
                raise ValueError("%s needs %d values (one per mass), got %d" % (name, n, k))
            extra.append(arr)
        self._check(lib.sf_ensemble_add_arrays(self.handle, control, rid, n, m, *extra))
        return rid

    def merge(self, other):
        """Add every realization of `other` (which is unchanged)."""
        self._check(lib.sf_ensemble_merge(self.handle, other.handle))

    def __len__(self):
        return lib.sf_ensemble_count(self.handle)

    def __contains__(self, key):
        control, realization = key
        return bool(lib.sf_ensemble_contains(self.handle, float(control), int(realization)))

    def controls(self):
        v = copy_out(lambda buf, cap, n: lib.sf_ensemble_copy_controls(self.handle, buf, cap, n),
                     ctypes.c_double)
        return list(v.tolist() if hasattr(v, "tolist") else v)

    def realizations(self):
        """One dict per realization (id, control, n_fragments, mmax_frac, ...)."""
        n = ctypes.c_size_t()
        rc = lib.sf_ensemble_copy_realizations(self.handle, None, None, 0, ctypes.byref(n))
        if rc not in (0, C["SF_ERANGE"]):
            self._check(rc)
        width = C["SF_ENS_REAL_NCOL"]
        ids, rows = (ctypes.c_uint64 * max(1, n.value))(), (ctypes.c_double * max(1, n.value * width))()
        if n.value:
            check(lib.sf_ensemble_copy_realizations(self.handle, ids, rows, n.value, ctypes.byref(n)))
        return [dict([("id", ids[i])] + [(k, rows[i * width + C[c]]) for k, c in REALIZATION])
                for i in range(n.value)]

    def means(self):
        """Per control value, increasing: {"control", "n", q, q + "_err"} for q in
        mmax_frac, m2nd_frac, n_fragments, n_dust, mavg, mavg_with_largest,
        dust_mass_frac, mass_total."""
        t = copy_out(lambda buf, cap, n: lib.sf_ensemble_copy_order_parameters(self.handle, buf, cap, n),
                     ctypes.c_double, C["SF_ENS_NCOL"])
        rows = t.tolist() if hasattr(t, "tolist") else t
        out = []
        for r in rows:
            d = {"control": r[C["SF_ENS_CONTROL"]], "n": int(r[C["SF_ENS_N"]])}
            for key, col in MEANS:
                d[key], d[key + "_err"] = r[C[col]], r[C[col] + 1]
            out.append(d)
        return out

    def values(self, control, which="mass", exclude_dust=False):
        """One per-fragment quantity (mass, rg, shape) pooled over the realizations."""
        w = VALUES[which]
        return copy_out(lambda buf, cap, n: lib.sf_ensemble_copy_values(
            self.handle, float(control), w, _flag(exclude_dust), buf, cap, n), ctypes.c_double)

    def _table(self, fn, control, exclude_dust, hist, names, width):
        o = _hist_opts(hist)
        t = copy_out(lambda buf, cap, n: fn(self.handle, float(control), ctypes.byref(o),
                                            _flag(exclude_dust), buf, cap, n), ctypes.c_double, width)
        return {name: column(t, j) for j, name in enumerate(names)}

    def histogram(self, control, exclude_dust=False, **hist):
        """F(m) per realization at `control`: columns lo, hi, center, count, density, err."""
        return self._table(lib.sf_ensemble_copy_histogram, control, exclude_dust, hist, HIST_COLUMNS,
                           C["SF_HIST_NCOL"])

    def shape_histogram(self, control, exclude_dust=False, **hist):
        """f(S) per realization: columns as histogram()."""
        return self._table(lib.sf_ensemble_copy_shape_histogram, control, exclude_dust, hist,
                           HIST_COLUMNS, C["SF_HIST_NCOL"])

    def mass_vs_rg(self, control, exclude_dust=False, **hist):
        """<m> on logarithmic R_g bins: columns center, count, xmean, mean, err."""
        return self._table(lib.sf_ensemble_copy_mass_vs_rg, control, exclude_dust, hist,
                           BINNED_COLUMNS, C["SF_BINNED_NCOL"])

    def _ls(self, fn, control, exclude_dust, lo, hi, hist):
        o = _hist_opts(hist)
        f = _protos.sf_ls_fit(struct_size=ctypes.sizeof(_protos.sf_ls_fit))
        check(fn(self.handle, float(control), ctypes.byref(o), _flag(exclude_dust), float(lo), float(hi),
                 ctypes.byref(f)))
        return options_dict(f)

    def fit_alpha_shape(self, control, rg_min, rg_max, exclude_dust=False, **hist):
        """alpha_shape = slope of ln <m> against ln R_g over [rg_min, rg_max]."""
        return self._ls(lib.sf_ensemble_fit_alpha_shape, control, exclude_dust, rg_min, rg_max, hist)

    def fit_beta_shape(self, control, s_min, s_max, exclude_dust=False, **hist):
        """beta_shape = -slope of ln f(S) over [s_min, s_max]."""
        return self._ls(lib.sf_ensemble_fit_beta_shape, control, exclude_dust, s_min, s_max, hist)

    def critical(self, side="above", **options):
        """x_c and the paper's exponents (alpha_mmax, beta_mmax, gamma_mavg, ...) from the
        means; options: n_bootstrap, seed, xc_lo, xc_hi, x_lo, x_hi."""
        o = make_options(_protos.sf_ensemble_critical_options, "sf_ensemble_critical_options_default",
                         dict(options, side=side), {"side": SIDES})
        f = _protos.sf_critical_exponents(struct_size=ctypes.sizeof(_protos.sf_critical_exponents))
        check(lib.sf_ensemble_fit_critical(self.handle, ctypes.byref(o), ctypes.byref(f)))
        return options_dict(f)

    def collapse(self, x_lo=0.0, x_hi=0.0, exclude_dust=False, **hist):
        """delta_collapse over the control values in [x_lo, x_hi] (both 0: all):
        delta, delta_err, quality, n_pairs and "curves": columns control, m, F, x, y."""
        o = _hist_opts(hist)
        f = _protos.sf_collapse_fit(struct_size=ctypes.sizeof(_protos.sf_collapse_fit))
        t = copy_out(lambda buf, cap, n: lib.sf_ensemble_fit_collapse(
            self.handle, ctypes.byref(o), _flag(exclude_dust), float(x_lo), float(x_hi), ctypes.byref(f),
            buf, cap, n), ctypes.c_double, C["SF_COLLAPSE_NCOL"])
        d = options_dict(f)
        d["curves"] = {name: column(t, j) for j, name in enumerate(COLLAPSE_COLUMNS)}
        return d

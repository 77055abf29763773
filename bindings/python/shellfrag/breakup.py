"""The binary break-up (shape) model of section 3.1 and Fig. 5 of the paper (sf_breakup)."""
import ctypes

from . import _protos
from ._arrays import column, copy_out
from ._errors import check
from ._handle import Handle, make_options, options_dict
from ._lib import C, lib

ENUMS = {
    "side_rule": {"proportional": C["SF_BREAKUP_SIDE_PROPORTIONAL"], "equal": C["SF_BREAKUP_SIDE_EQUAL"]},
    "initial_mass": {"uniform": C["SF_BREAKUP_MASS_UNIFORM"], "fixed": C["SF_BREAKUP_MASS_FIXED"]},
    "mode": {"full": C["SF_BREAKUP_MODE_FULL"], "stream": C["SF_BREAKUP_MODE_STREAM"]},
}
TABLES = {"mass": C["SF_BREAKUP_TABLE_MASS"], "rg": C["SF_BREAKUP_TABLE_RG"],
          "s": C["SF_BREAKUP_TABLE_S"], "mean_mass": C["SF_BREAKUP_TABLE_MEAN_MASS"]}
#: column names of each table (the last is "density" or, for mean_mass, "mean")
TABLE_COLUMNS = {"mass": ("lo", "hi", "center", "count", "density"),
                 "rg": ("lo", "hi", "center", "count", "density"),
                 "s": ("lo", "hi", "center", "count", "density"),
                 "mean_mass": ("lo", "hi", "center", "count", "mean")}
QUANTITIES = {"a": C["SF_BREAKUP_Q_A"], "b": C["SF_BREAKUP_Q_B"], "mass": C["SF_BREAKUP_Q_MASS"],
              "perimeter": C["SF_BREAKUP_Q_PERIMETER"], "rg": C["SF_BREAKUP_Q_RG"],
              "s": C["SF_BREAKUP_Q_S"], "generation": C["SF_BREAKUP_Q_GENERATION"],
              "initial": C["SF_BREAKUP_Q_INITIAL"]}


def breakup_options(**kwargs):
    """sf_breakup_options with defaults; side_rule, initial_mass and mode accept names."""
    return make_options(_protos.sf_breakup_options, "sf_breakup_options_default", kwargs, ENUMS)


def rectangle(a, b):
    """Shape quantities of an a x b rectangle: mass, perimeter, rg, s."""
    out = [ctypes.c_double() for _ in range(4)]
    check(lib.sf_breakup_rectangle(float(a), float(b), *[ctypes.byref(o) for o in out]))
    return dict(zip(("mass", "perimeter", "rg", "s"), (o.value for o in out)))


class Breakup(Handle):
    """Breakup(p=0.64, aspect_ratio=20, generations=30, n_initial=3000, seed=1, ...).run()
    then results(), table("mass" | "rg" | "s" | "mean_mass"), fragments("mass")."""

    _free = "sf_breakup_free"

    def __init__(self, **options):
        super().__init__()
        opts = breakup_options(**options)
        check(lib.sf_breakup_create(ctypes.byref(self._h), ctypes.byref(opts)))

    def _check(self, rc):
        check(rc, lambda: lib.sf_breakup_errmsg(self._h).decode("utf-8", "replace"))

    def run(self):
        """Run the model (again from scratch if called twice); returns self."""
        self._check(lib.sf_breakup_run(self.handle))
        return self

    def options(self):
        o = _protos.sf_breakup_options(struct_size=ctypes.sizeof(_protos.sf_breakup_options))
        check(lib.sf_breakup_get_options(self.handle, ctypes.byref(o)))
        return options_dict(o)

    def results(self):
        """tau (and tau_theory = 2 + ln p/ln 2), alpha_shape, beta_small_s, beta_large_s,
        their errors and fit windows, counts, masses."""
        r = _protos.sf_breakup_results(struct_size=ctypes.sizeof(_protos.sf_breakup_results))
        check(lib.sf_breakup_get_results(self.handle, ctypes.byref(r)))
        return options_dict(r)

    def table(self, which):
        """A table as a dict of columns (see TABLE_COLUMNS)."""
        w = TABLES[which]
        t = copy_out(lambda buf, cap, n: lib.sf_breakup_copy_table(self.handle, w, buf, cap, n),
                     ctypes.c_double, C["SF_BREAKUP_TABLE_COLS"])
        return {name: column(t, j) for j, name in enumerate(TABLE_COLUMNS[which])}

    def generation_counts(self):
        return copy_out(lambda buf, cap, n: lib.sf_breakup_copy_generation_counts(self.handle, buf, cap, n),
                        ctypes.c_uint64)

    @property
    def n_fragments(self):
        return self.results()["n_fragments"]

    def fragments(self, quantity, first=0, count=None):
        """One quantity (a, b, mass, perimeter, rg, s, generation, initial) of the final
        fragments first .. first+count-1 (full mode), as an owned array."""
        from ._arrays import owned
        if count is None:
            count = self.n_fragments - first
        buf = (ctypes.c_double * max(1, count))()
        self._check(lib.sf_breakup_copy_fragments(self.handle, QUANTITIES[quantity], first, count, buf))
        return owned(buf, ctypes.c_double, (count,)) if count else []

    @property
    def memory_bytes(self):
        return lib.sf_breakup_memory_bytes(self.handle)

"""Ensemble sweeps (sf_sweep): a swept value (v0 or p0) times R realizations, one result
file per realization, resumable, aggregated into an Ensemble with the Fig. 7/8 fits."""
import ctypes

from . import _protos
from ._arrays import as_doubles
from ._errors import check
from ._handle import Handle, make_options, options_dict
from ._lib import C, lib
from .ensemble import Ensemble
from .mesh import PLACEMENTS
from .simulation import progress_trampoline, sim_options

LOADS = {"impact": C["SF_SWEEP_IMPACT"], "pressure": C["SF_SWEEP_PRESSURE"]}
FILE_STATUS = {C["SF_SWEEP_FILE_OK"]: "ok", C["SF_SWEEP_FILE_MISSING"]: "missing",
               C["SF_SWEEP_FILE_CORRUPT"]: "corrupt", C["SF_SWEEP_FILE_FOREIGN"]: "foreign"}


def parse_values(spec):
    """"A:B:K", "A:B:K:log" or "v1,v2,..." as a list of floats."""
    n = ctypes.c_size_t()
    rc = lib.sf_sweep_parse_values(spec.encode(), None, 0, ctypes.byref(n))
    if rc not in (0, C["SF_ERANGE"]):
        check(rc)
    buf = (ctypes.c_double * max(1, n.value))()
    check(lib.sf_sweep_parse_values(spec.encode(), buf, n.value, ctypes.byref(n)))
    return list(buf[:n.value])


def seed(base_seed, k, r):
    """The seed of realization r of value index k (mesh and simulation)."""
    return lib.sf_sweep_seed(base_seed, k, r)


def result_name(k, r):
    """File name of the result of (k, r), e.g. "res_v0003_r0012.sfr"."""
    buf = ctypes.create_string_buffer(64)
    n = ctypes.c_size_t()
    check(lib.sf_sweep_result_name(k, r, buf, len(buf), ctypes.byref(n)))
    return buf.value.decode()


class SweepResult(Handle):
    """One realization's result: SweepResult.load(path), from_bytes(data), or from
    Sweep.run_job() / Sweep.result(). info() is the header; masses, node_counts, rg and
    shape are read-only views (decreasing mass)."""

    _free = "sf_sweep_result_free"

    @classmethod
    def load(cls, path):
        res = cls()
        check(lib.sf_sweep_result_load(ctypes.byref(res._h), str(path).encode()))
        return res

    @classmethod
    def from_bytes(cls, data):
        res = cls()
        data = bytes(data)
        check(lib.sf_sweep_result_load_buffer(ctypes.byref(res._h), data, len(data)))
        return res

    def save(self, path):
        check(lib.sf_sweep_result_save(self.handle, str(path).encode()))

    def info(self):
        rec = _protos.sf_sweep_record(struct_size=ctypes.sizeof(_protos.sf_sweep_record))
        check(lib.sf_sweep_result_info(self.handle, ctypes.byref(rec)))
        return options_dict(rec)

    masses = property(lambda self: self._array("sf_sweep_result_masses", ctypes.c_double))
    node_counts = property(lambda self: self._array("sf_sweep_result_node_counts", ctypes.c_uint32))
    rg = property(lambda self: self._array("sf_sweep_result_rg", ctypes.c_double))
    shape = property(lambda self: self._array("sf_sweep_result_shape", ctypes.c_double))


class Sweep(Handle):
    """Sweep(values, load="impact", n_nodes=2000, n_realizations=10, base_seed=1,
    sim=dict(zeta=0.5, ...)): job j is value k = j mod K, realization r = j // K.

    run_job(k, r, directory) runs one realization (and writes its result file);
    scan(directory) reads the files back into an Ensemble; analyse(ensemble) fits the
    critical point and the collapse (and writes CSV tables if given a directory)."""

    _free = "sf_sweep_free"

    def __init__(self, values, sim=None, **options):
        super().__init__()
        self._progress_exc = None
        opts = make_options(_protos.sf_sweep_options, "sf_sweep_options_default", options,
                            {"load": LOADS, "placement": PLACEMENTS})
        so = sim_options(**(sim or {}))
        v, n = as_doubles(values)
        check(lib.sf_sweep_create(ctypes.byref(self._h), ctypes.byref(opts), ctypes.byref(so), v, n))

    hash = property(lambda self: lib.sf_sweep_hash(self.handle))
    n_jobs = property(lambda self: lib.sf_sweep_n_jobs(self.handle))
    n_values = property(lambda self: lib.sf_sweep_n_values(self.handle))

    @property
    def values(self):
        return [lib.sf_sweep_value(self.handle, k) for k in range(self.n_values)]

    @property
    def controls(self):
        """Ensemble control of each value: E0 = M v0^2 / 2 (impact) or P0 (pressure)."""
        return [lib.sf_sweep_control(self.handle, k) for k in range(self.n_values)]

    def job(self, j):
        """(k, r) of job j."""
        k, r = ctypes.c_uint32(), ctypes.c_uint32()
        check(lib.sf_sweep_job(self.handle, j, ctypes.byref(k), ctypes.byref(r)))
        return k.value, r.value

    def run_job(self, k, r, directory=None, threads=0, progress=None, every=1000):
        """Run realization r of value k; returns its SweepResult, or None if the progress
        callback canceled it (a true return value). Exceptions in the callback cancel
        the job and are re-raised here."""
        res = SweepResult()
        fn = progress_trampoline(progress, self) if progress is not None else _protos.sf_progress_fn()
        self._progress_exc = None
        d = None if directory is None else str(directory).encode()
        rc = lib.sf_sweep_run_job(self.handle, k, r, d, threads, fn, int(every), None, ctypes.byref(res._h))
        exc, self._progress_exc = self._progress_exc, None
        if exc is not None:
            raise exc
        if rc == C["SF_ECANCELED"]:
            return None
        check(rc)
        return res

    def result(self, k, r, fragments, sim=None, wall_seconds=0.0):
        """A SweepResult of job (k, r) from a Fragments object (and its Simulation)."""
        res = SweepResult()
        check(lib.sf_sweep_result_create(ctypes.byref(res._h), self.handle, k, r, fragments.handle,
                                         None if sim is None else sim.handle, float(wall_seconds)))
        return res

    def matches(self, result, k, r):
        return lib.sf_sweep_result_match(self.handle, result.handle, k, r) == C["SF_SWEEP_FILE_OK"]

    def ensemble(self):
        """An empty Ensemble with the sweep's analysis options."""
        return Ensemble._wrap(lambda out: lib.sf_sweep_ensemble_create(self.handle, out))

    def add(self, result, ensemble):
        check(lib.sf_sweep_result_add(self.handle, result.handle, ensemble.handle))

    def scan(self, directory, ensemble=None):
        """Read every job's result file in `directory`. Returns (ensemble, report) where
        report has the counts (jobs, ok, missing, corrupt, foreign, added), "status" (one
        of ok/missing/corrupt/foreign per job) and "problems" [(path, status, reason)]."""
        if ensemble is None:
            ensemble = self.ensemble()
        problems = []

        def report(path, status, reason, _user):  # must not call the library: only record
            problems.append((path.decode("utf-8", "replace"), FILE_STATUS.get(status, status),
                             reason.decode("utf-8", "replace")))

        fn = _protos.sf_sweep_report_fn(report)
        n = self.n_jobs
        status = (ctypes.c_int32 * max(1, n))()
        counts = _protos.sf_sweep_counts(struct_size=ctypes.sizeof(_protos.sf_sweep_counts))
        check(lib.sf_sweep_scan(self.handle, str(directory).encode(), ensemble.handle, status, n, fn, None,
                                ctypes.byref(counts)))
        out = options_dict(counts)
        out["status"] = [FILE_STATUS.get(s, s) for s in status[:n]]
        out["problems"] = problems
        return ensemble, out

    def analyse(self, ensemble, directory=None):
        """Critical point (x_c, alpha_mmax, beta_mmax, gamma_mavg, ...) and delta_collapse
        of the ensemble; with a directory, also the CSV tables. Failed fits give NaN and
        their status in critical_status / collapse_status."""
        s = _protos.sf_sweep_summary(struct_size=ctypes.sizeof(_protos.sf_sweep_summary))
        d = None if directory is None else str(directory).encode()
        check(lib.sf_sweep_analyse(self.handle, ensemble.handle, d, ctypes.byref(s)))
        return options_dict(s)

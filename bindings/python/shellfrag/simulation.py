"""The force-and-break integrator (sf_sim): impact, pressure and wall loading of a shell."""
import collections
import ctypes
import weakref

from . import _protos
from ._arrays import as_doubles, to_c_array
from ._errors import check
from ._handle import Handle, make_options, options_dict
from ._lib import C, lib

ENUMS = {
    "cross_section": {"uniform": C["SF_CROSS_SECTION_UNIFORM"], "voronoi": C["SF_CROSS_SECTION_VORONOI"]},
    "mass_rule": {"voronoi": C["SF_MASS_VORONOI"], "barycentric": C["SF_MASS_BARYCENTRIC"]},
    "threshold_rule": {"common": C["SF_THRESHOLD_COMMON"], "uniform": C["SF_THRESHOLD_UNIFORM"],
                       "weibull": C["SF_THRESHOLD_WEIBULL"]},
    "break_rule": {"all": C["SF_BREAK_ALL"], "most_strained": C["SF_BREAK_MOST_STRAINED"]},
    "pressure_mode": {"all": C["SF_PRESSURE_ALL"], "intact": C["SF_PRESSURE_INTACT"],
                      "pulse": C["SF_PRESSURE_PULSE"]},
    "stop_rule": {"quiet": C["SF_STOP_QUIET"], "tmax": C["SF_STOP_TMAX"]},
}

#: What a progress callback receives (the fields of sf_progress).
Progress = collections.namedtuple(
    "Progress", "step step_total broken time time_end fraction energy_kinetic")

_SF_ECANCELED = C["SF_ECANCELED"]


def progress_trampoline(callback, holder):
    """The sf_progress_fn that calls callback(Progress); a true return value cancels.

    An exception raised by the callback must not unwind through C: it is stored in
    holder._progress_exc (holder is held weakly, so there is no reference cycle), the C
    call is canceled, and the caller re-raises it when the C call has returned. The
    returned CFUNCTYPE object must be kept alive by the caller while C may call it."""
    owner = weakref.ref(holder)

    def trampoline(p, _user):
        try:
            pr = ctypes.cast(p, ctypes.POINTER(_protos.sf_progress)).contents
            return 1 if callback(Progress(pr.step, pr.step_total, pr.broken, pr.time,
                                          pr.time_end, pr.fraction, pr.energy_kinetic)) else 0
        except BaseException as e:
            h = owner()
            if h is not None:
                h._progress_exc = e
            return 1

    return _protos.sf_progress_fn(trampoline)


def sim_options(**kwargs):
    """sf_sim_options with the library's defaults and the given fields; enum fields accept
    names, e.g. threshold_rule="weibull", pressure_mode="intact", stop_rule="tmax"."""
    return make_options(_protos.sf_sim_options, "sf_sim_options_default", kwargs, ENUMS)


class Simulation(Handle):
    """A spring network on a shell, loaded and integrated until it has broken.

    Simulation(mesh, v0=0.05, zeta=0.5, ...) builds on a Mesh; Simulation.from_network()
    on caller arrays; Simulation.load(path) from a checkpoint. step(n)/run() return True
    when they finished, False when a progress callback or request_stop() canceled them
    (the state stays consistent and resumable). An exception raised inside the callback
    cancels the call and is re-raised after it returns.

    positions, velocities, broken and masses are read-only zero-copy views that keep the
    simulation alive; they change in place during step()/run()."""

    _free = "sf_sim_free"

    def __init__(self, mesh=None, **options):
        super().__init__()
        self.mesh = mesh  # kept for fragments(); the C side copies what it needs
        self._network = None
        self._progress_fn = None  # the CFUNCTYPE object must outlive its use by C
        self._progress_exc = None
        if options.pop("_empty", False):
            return
        if mesh is None:
            raise TypeError("Simulation(mesh, **options): use from_network() or load() without a mesh")
        opts = sim_options(**options)
        check(lib.sf_sim_create(ctypes.byref(self._h), mesh.handle, ctypes.byref(opts)))

    @classmethod
    def from_network(cls, positions, masses, springs, stiffness, rest_lengths=None,
                     thresholds=None, triangles=None, **options):
        """A caller's network: positions [n][3], masses [n], springs [e][2],
        stiffness [e]; optional rest_lengths [e], thresholds [e], triangles [t][3]."""
        s = cls(_empty=True)
        x, n = as_doubles(positions, 3)
        m, nm = as_doubles(masses)
        sp, e = to_c_array(springs, ctypes.c_uint32, 2)
        k, nk = as_doubles(stiffness)
        if nm != n or nk != e:
            raise ValueError("masses need %d values (got %d), stiffness %d (got %d)" % (n, nm, e, nk))
        net = _protos.sf_sim_network(struct_size=ctypes.sizeof(_protos.sf_sim_network),
                                     n_nodes=n, n_springs=e)
        keep = [x, m, sp, k]
        net.positions, net.masses = ctypes.addressof(x), ctypes.addressof(m)
        net.springs, net.stiffness = ctypes.addressof(sp), ctypes.addressof(k)
        for name, values in (("rest_lengths", rest_lengths), ("thresholds", thresholds)):
            if values is not None:
                arr, cnt = as_doubles(values)
                if cnt != e:
                    raise ValueError("%s needs %d values, got %d" % (name, e, cnt))
                keep.append(arr)
                setattr(net, name, ctypes.addressof(arr))
        if triangles is not None:
            tri, nt = to_c_array(triangles, ctypes.c_uint32, 3)
            keep.append(tri)
            net.n_triangles, net.triangles = nt, ctypes.addressof(tri)
        opts = sim_options(**options)
        check(lib.sf_sim_create_network(ctypes.byref(s._h), ctypes.byref(net), ctypes.byref(opts)))
        s._network = (x, sp, e)  # initial positions and springs, for fragments()
        return s

    @classmethod
    def load(cls, path, mesh=None):
        """A checkpoint written by save(); pass its mesh to get fragments() afterwards."""
        s = cls(_empty=True)
        s.mesh = mesh
        check(lib.sf_sim_load(ctypes.byref(s._h), str(path).encode()))
        return s

    @classmethod
    def from_bytes(cls, data, mesh=None):
        s = cls(_empty=True)
        s.mesh = mesh
        buf = ctypes.create_string_buffer(bytes(data), len(data))
        check(lib.sf_sim_load_buffer(ctypes.byref(s._h), buf, len(data)))
        return s

    def _errmsg(self):
        return lib.sf_sim_errmsg(self._h).decode("utf-8", "replace") if self._h else ""

    def _check(self, rc):
        check(rc, self._errmsg)

    # ---- running -------------------------------------------------------------------
    def set_progress(self, callback, every=100):
        """Call callback(Progress) every `every` steps; a true return value cancels.
        callback=None removes it."""
        if callback is None:
            self._check(lib.sf_sim_set_progress(self.handle, 0, _protos.sf_progress_fn(), None))
            self._progress_fn = None
            return
        fn = progress_trampoline(callback, self)
        self._check(lib.sf_sim_set_progress(self.handle, int(every), fn, None))
        self._progress_fn = fn

    def _drive(self, rc):
        exc, self._progress_exc = self._progress_exc, None
        if exc is not None:
            raise exc
        if rc == _SF_ECANCELED:
            return False
        self._check(rc)
        return True

    def step(self, n=1):
        """Advance exactly n steps; False if canceled."""
        self._progress_exc = None
        return self._drive(lib.sf_sim_step(self.handle, int(n)))

    def run(self, progress=None, every=100):
        """Run until relaxed (stop_rule) or t_max; False if canceled. `progress`, if given,
        is installed as by set_progress(progress, every) for this and later calls."""
        if progress is not None:
            self.set_progress(progress, every)
        self._progress_exc = None
        return self._drive(lib.sf_sim_run(self.handle))

    def request_stop(self):
        """Make a running step()/run() return False after the current step."""
        lib.sf_sim_request_stop(self.handle)

    def set_output(self, directory, vtp_every=0, csv_every=0):
        d = None if directory is None else str(directory).encode()
        self._check(lib.sf_sim_set_output(self.handle, d, int(vtp_every), int(csv_every)))

    def write_vtp(self, path, labels=None):
        """One ParaView snapshot; labels: optional per-node integers (e.g. fragments)."""
        if labels is None:
            check(lib.sf_sim_write_vtp(self.handle, str(path).encode(), None, 0))
        else:
            arr, n = to_c_array(labels, ctypes.c_uint32)
            check(lib.sf_sim_write_vtp(self.handle, str(path).encode(), arr, n))

    def save(self, path):
        """Checkpoint the whole state (atomic); Simulation.load() continues bitwise."""
        check(lib.sf_sim_save(self.handle, str(path).encode()))

    # ---- state -----------------------------------------------------------------------
    n_nodes = property(lambda self: lib.sf_sim_n_nodes(self.handle))
    n_springs = property(lambda self: lib.sf_sim_n_springs(self.handle))
    n_broken = property(lambda self: lib.sf_sim_n_broken(self.handle))
    steps = property(lambda self: lib.sf_sim_steps(self.handle))
    time = property(lambda self: lib.sf_sim_time(self.handle))
    dt = property(lambda self: lib.sf_sim_dt(self.handle))
    dt_limit = property(lambda self: lib.sf_sim_dt_limit(self.handle))
    breathing_omega = property(lambda self: lib.sf_sim_breathing_omega(self.handle))
    memory_bytes = property(lambda self: lib.sf_sim_memory_bytes(self.handle))

    positions = property(lambda self: self._array("sf_sim_positions", ctypes.c_double, 3))
    velocities = property(lambda self: self._array("sf_sim_velocities", ctypes.c_double, 3))
    broken = property(lambda self: self._array("sf_sim_broken", ctypes.c_uint8, 0))
    masses = property(lambda self: self._array("sf_sim_masses", ctypes.c_double, 0))

    def set_positions(self, x):
        arr, n = as_doubles(x, 3)
        self._check(lib.sf_sim_set_positions(self.handle, arr, n))

    def set_velocities(self, v):
        arr, n = as_doubles(v, 3)
        self._check(lib.sf_sim_set_velocities(self.handle, arr, n))

    def energy(self):
        """The energy ledger as a dict (kinetic, elastic, ..., balance_error)."""
        e = _protos.sf_sim_energy(struct_size=ctypes.sizeof(_protos.sf_sim_energy))
        check(lib.sf_sim_get_energy(self.handle, ctypes.byref(e)))
        return options_dict(e)

    def breaks(self):
        """The break log: a list of dicts (spring, step, time, strain), in time order."""
        n = ctypes.c_size_t()
        rc = lib.sf_sim_copy_breaks(self.handle, None, 0, ctypes.byref(n))
        if rc not in (0, C["SF_ERANGE"]):
            check(rc)
        buf = (_protos.sf_sim_break * max(1, n.value))()
        if n.value:
            check(lib.sf_sim_copy_breaks(self.handle, buf, n.value, ctypes.byref(n)))
        return [{"spring": b.spring, "step": b.step, "time": b.time, "strain": b.strain}
                for b in buf[:n.value]]

    def fragments(self, **options):
        """The fragments of the current state (Fragments), from the mesh or the network."""
        from .fragments import Fragments
        if self.mesh is not None:
            return Fragments.from_mesh(self.mesh, self.broken, self.positions, self.velocities,
                                       **options)
        if self._network is None:
            raise ValueError("a loaded simulation needs its mesh: Simulation.load(path, mesh)")
        x0, springs, e = self._network
        return Fragments.from_graph(self.masses, x0, springs, self.broken, positions=self.positions,
                                    velocities=self.velocities, **options)

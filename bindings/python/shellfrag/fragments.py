"""Fragments of a broken network (sf_frags): connected components over intact springs."""
import ctypes

from . import _protos
from ._arrays import as_doubles, to_c_array
from ._errors import check
from ._handle import Handle, make_options, options_dict
from ._lib import lib


def frags_options(**kwargs):
    """sf_frags_options: include_largest (0/1), dust_max_nodes, density, thickness."""
    kwargs = {k: (int(v) if isinstance(v, bool) else v) for k, v in kwargs.items()}
    return make_options(_protos.sf_frags_options, "sf_frags_options_default", kwargs)


def _optional(values, ctype, width=None):
    if values is None:
        return None, 0
    return to_c_array(values, ctype, width)


class Fragments(Handle):
    """An immutable fragment set. Fragment 0 is the heaviest; fragments come in order of
    decreasing mass. Build with Fragments.from_mesh(), from_graph() or from_simulation().
    Per-fragment arrays are read-only zero-copy views that keep the set alive."""

    _free = "sf_frags_free"

    @classmethod
    def from_mesh(cls, mesh, broken, positions=None, velocities=None, **options):
        """Fragments of a broken mesh: broken [n_springs] flags; optional current
        positions and velocities [n][3]."""
        f = cls()
        b, nb = to_c_array(broken, ctypes.c_uint8)
        if nb != mesh.n_springs:
            raise ValueError("broken needs %d flags (one per spring), got %d" % (mesh.n_springs, nb))
        x, _ = _optional(positions, ctypes.c_double, 3)
        v, _ = _optional(velocities, ctypes.c_double, 3)
        opts = frags_options(**options)
        check(lib.sf_frags_create_mesh(ctypes.byref(f._h), mesh.handle, b, x, v, ctypes.byref(opts)))
        return f

    @classmethod
    def from_graph(cls, masses, positions0, edges=(), broken=None, edge_weight=None,
                   positions=None, velocities=None, **options):
        """Fragments of a caller's graph: masses [n], initial positions [n][3],
        edges [e][2]; optional broken [e] flags, edge_weight [e] (fracture surface of a
        broken edge, default 1), current positions and velocities [n][3]."""
        f = cls()
        m, n = as_doubles(masses)
        x0, n0 = as_doubles(positions0, 3)
        if n0 != n:
            raise ValueError("positions0 needs %d rows (one per mass), got %d" % (n, n0))
        e_arr, ne = to_c_array(edges, ctypes.c_uint32, 2)
        b, nb = _optional(broken, ctypes.c_uint8)
        w, nw = _optional(edge_weight, ctypes.c_double)
        for name, arr, cnt in (("broken", b, nb), ("edge_weight", w, nw)):
            if arr is not None and cnt != ne:
                raise ValueError("%s needs %d values (one per edge), got %d" % (name, ne, cnt))
        x, _ = _optional(positions, ctypes.c_double, 3)
        v, _ = _optional(velocities, ctypes.c_double, 3)
        opts = frags_options(**options)
        check(lib.sf_frags_create_graph(ctypes.byref(f._h), n, m, x0, x, v, ne,
                                        e_arr if ne else None, b, w, ctypes.byref(opts)))
        return f

    @classmethod
    def from_simulation(cls, sim, **options):
        return sim.fragments(**options)

    @property
    def count(self):
        return lib.sf_frags_count(self.handle)

    def __len__(self):
        return self.count

    @property
    def n_nodes(self):
        return lib.sf_frags_n_nodes(self.handle)

    node_fragment = property(lambda self: self._array("sf_frags_node_fragment", ctypes.c_uint32))
    masses = property(lambda self: self._array("sf_frags_masses", ctypes.c_double))
    node_counts = property(lambda self: self._array("sf_frags_node_counts", ctypes.c_uint32))
    first_nodes = property(lambda self: self._array("sf_frags_first_nodes", ctypes.c_uint32))
    com_initial = property(lambda self: self._array("sf_frags_com_initial", ctypes.c_double, 3))
    com = property(lambda self: self._array("sf_frags_com", ctypes.c_double, 3))
    rg_initial = property(lambda self: self._array("sf_frags_rg_initial", ctypes.c_double))
    rg = property(lambda self: self._array("sf_frags_rg", ctypes.c_double))
    gyration_initial = property(lambda self: self._array("sf_frags_gyration_initial", ctypes.c_double, 3))
    gyration = property(lambda self: self._array("sf_frags_gyration", ctypes.c_double, 3))
    fracture_area = property(lambda self: self._array("sf_frags_fracture_area", ctypes.c_double))
    broken_boundary = property(lambda self: self._array("sf_frags_broken_boundary", ctypes.c_uint32))
    shape = property(lambda self: self._array("sf_frags_shape", ctypes.c_double))
    momentum = property(lambda self: self._array("sf_frags_momentum", ctypes.c_double, 3))
    kinetic_energy = property(lambda self: self._array("sf_frags_kinetic_energy", ctypes.c_double))

    def summary(self):
        """The one-realization summary as a dict (n_fragments, mmax_frac, mavg, ...)."""
        s = _protos.sf_frags_summary(struct_size=ctypes.sizeof(_protos.sf_frags_summary))
        check(lib.sf_frags_get_summary(self.handle, ctypes.byref(s)))
        return options_dict(s)

    def write_csv(self, path):
        check(lib.sf_frags_write_csv(self.handle, str(path).encode()))

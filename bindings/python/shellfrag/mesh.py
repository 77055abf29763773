"""The shell mesh: random points on a sphere, Qhull hull, Voronoi dual (sf_mesh)."""
import ctypes

from . import _protos
from ._arrays import to_c_array, view
from ._errors import check
from ._handle import Handle, make_options
from ._lib import C, lib

PLACEMENTS = {"uniform": C["SF_PLACEMENT_UNIFORM"], "mindist": C["SF_PLACEMENT_MINDIST"]}


def mesh_options(**kwargs):
    """sf_mesh_options with the library's defaults and the given fields."""
    return make_options(_protos.sf_mesh_options, "sf_mesh_options_default", kwargs,
                        {"placement": PLACEMENTS})


class Mesh(Handle):
    """An immutable shell mesh. Mesh(n_points=5000, seed=1, placement="mindist", ...),
    Mesh.from_points(xyz, radius=1.0) or Mesh.load(path). Array properties are read-only
    zero-copy views that keep the mesh alive."""

    _free = "sf_mesh_free"

    def __init__(self, **options):
        super().__init__()
        if options.pop("_empty", False):
            return
        opts = mesh_options(**options)
        check(lib.sf_mesh_create(ctypes.byref(self._h), ctypes.byref(opts)))

    @classmethod
    def from_points(cls, xyz, **options):
        m = cls(_empty=True)
        arr, n = to_c_array(xyz, ctypes.c_double, 3)
        opts = mesh_options(**options)
        check(lib.sf_mesh_create_from_points(ctypes.byref(m._h), arr, n, ctypes.byref(opts)))
        return m

    @classmethod
    def load(cls, path):
        m = cls(_empty=True)
        check(lib.sf_mesh_load(ctypes.byref(m._h), str(path).encode()))
        return m

    def save(self, path):
        check(lib.sf_mesh_save(self.handle, str(path).encode()))

    def write_vtp(self, path):
        check(lib.sf_mesh_write_vtp(self.handle, str(path).encode()))

    @property
    def radius(self):
        return lib.sf_mesh_radius(self.handle)

    @property
    def n_vertices(self):
        return lib.sf_mesh_n_vertices(self.handle)

    @property
    def n_triangles(self):
        return lib.sf_mesh_n_triangles(self.handle)

    @property
    def n_springs(self):
        return lib.sf_mesh_n_springs(self.handle)

    vertices = property(lambda self: self._array("sf_mesh_vertices", ctypes.c_double, 3))
    triangles = property(lambda self: self._array("sf_mesh_triangles", ctypes.c_uint32, 3))
    springs = property(lambda self: self._array("sf_mesh_springs", ctypes.c_uint32, 2))
    spring_lengths = property(lambda self: self._array("sf_mesh_spring_lengths", ctypes.c_double, 0))
    spring_dual_lengths = property(
        lambda self: self._array("sf_mesh_spring_dual_lengths", ctypes.c_double, 0))
    spring_triangles = property(lambda self: self._array("sf_mesh_spring_triangles", ctypes.c_uint32, 2))
    node_areas = property(lambda self: self._array("sf_mesh_node_areas", ctypes.c_double, 0))
    triangle_areas = property(lambda self: self._array("sf_mesh_triangle_areas", ctypes.c_double, 0))
    input_order = property(lambda self: self._array("sf_mesh_input_order", ctypes.c_uint32, 0))

    @property
    def node_springs(self):
        """(offsets [n+1], index [2e]): the CSR node -> spring adjacency."""
        n = ctypes.c_size_t()
        idx = ctypes.c_void_p()
        off = lib.sf_mesh_node_springs(self.handle, ctypes.byref(idx), ctypes.byref(n))
        return (view(self, off, ctypes.c_uint32, (n.value + 1,)),
                view(self, idx.value, ctypes.c_uint32, (2 * self.n_springs,)))

    def quality(self):
        q = _protos.sf_mesh_quality()
        q.struct_size = ctypes.sizeof(q)
        check(lib.sf_mesh_get_quality(self.handle, ctypes.byref(q)))
        return {f: getattr(q, f) for f, _ in q._fields_ if f not in ("struct_size", "flags")}

    @property
    def memory_bytes(self):
        return lib.sf_mesh_memory_bytes(self.handle)

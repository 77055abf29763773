"""Fragment analysis of scanned images (sf_image): the experiments' pipeline."""
import ctypes

from . import _protos
from ._arrays import copy_out, np, owned, to_c_array, view
from ._errors import check
from ._handle import Handle, make_options, options_dict
from ._lib import C, lib

COLUMNS = {"mass": C["SF_IMAGE_COL_MASS"], "perimeter": C["SF_IMAGE_COL_PERIMETER"],
           "perimeter_edges": C["SF_IMAGE_COL_PERIMETER_EDGES"], "rg": C["SF_IMAGE_COL_RG"],
           "shape": C["SF_IMAGE_COL_SHAPE"], "cx": C["SF_IMAGE_COL_CX"], "cy": C["SF_IMAGE_COL_CY"]}
HISTOGRAMS = {"mass": C["SF_IMAGE_HIST_MASS"], "mean_mass": C["SF_IMAGE_HIST_MEAN_MASS"],
              "shape": C["SF_IMAGE_HIST_SHAPE"]}


def image_options(**kwargs):
    """sf_image_options; threshold="otsu" or a level, booleans accepted for flags."""
    if kwargs.get("threshold") == "otsu":
        kwargs["threshold"] = C["SF_IMAGE_THRESHOLD_OTSU"]
    kwargs = {k: (int(v) if isinstance(v, bool) else v) for k, v in kwargs.items()}
    return make_options(_protos.sf_image_options, "sf_image_options_default", kwargs)


class Image(Handle):
    """A grey image: Image.load(path) (PGM/PBM/PNG), Image.from_bytes(data) or
    Image.from_pixels(rows, maxval=255) with rows a 2-D sequence or ndarray."""

    _free = "sf_image_free"

    @classmethod
    def load(cls, path):
        img = cls()
        check(lib.sf_image_load(ctypes.byref(img._h), str(path).encode()))
        return img

    @classmethod
    def from_bytes(cls, data):
        img = cls()
        data = bytes(data)
        check(lib.sf_image_load_buffer(ctypes.byref(img._h), data, len(data)))
        return img

    @classmethod
    def from_pixels(cls, rows, maxval=255, width=None):
        """rows: [height][width] samples 0..maxval (or a flat sequence with width=)."""
        if width is None:
            if np is not None and isinstance(rows, np.ndarray):
                height, width = rows.shape
            else:
                rows = [list(r) for r in rows]
                height, width = len(rows), len(rows[0]) if rows else 0
        arr, n = to_c_array(rows, ctypes.c_uint16)
        if width == 0 or n % width:
            raise ValueError("pixels: %d samples do not fill rows of width %d" % (n, width))
        img = cls()
        check(lib.sf_image_create_grey(ctypes.byref(img._h), width, n // width, maxval, arr))
        return img

    @property
    def size(self):
        """(width, height, maxval)."""
        w, h, m = ctypes.c_uint32(), ctypes.c_uint32(), ctypes.c_uint32()
        check(lib.sf_image_get_size(self.handle, ctypes.byref(w), ctypes.byref(h), ctypes.byref(m)))
        return w.value, h.value, m.value

    def pixels(self):
        """The samples as an owned [height][width] array."""
        w, h, _ = self.size
        flat = copy_out(lambda buf, cap, n: lib.sf_image_copy_pixels(self.handle, buf, cap, n),
                        ctypes.c_uint16)
        return flat.reshape(h, w) if np is not None else flat.cast("B").cast("H", [h, w])

    def save_pgm(self, path):
        check(lib.sf_image_save_pgm(self.handle, str(path).encode()))

    def save_png(self, path):
        check(lib.sf_image_save_png(self.handle, str(path).encode()))

    def scan(self, **options):
        return Scan(self, **options)


class Scan(Handle):
    """The fragments of an image: Scan(image, threshold="otsu", connectivity=8,
    min_size=5, pixel_size=1.0, keep_labels=False, ...) or Scan.from_file(path, ...)."""

    _free = "sf_image_scan_free"

    def __init__(self, image=None, **options):
        super().__init__()
        if image is None:
            return
        opts = image_options(**options)
        check(lib.sf_image_scan(ctypes.byref(self._h), image.handle, ctypes.byref(opts)))

    @classmethod
    def from_file(cls, path, **options):
        """Streams binary PGM/PBM row by row; other formats are loaded first."""
        s = cls()
        opts = image_options(**options)
        check(lib.sf_image_scan_file(ctypes.byref(s._h), str(path).encode(), ctypes.byref(opts)))
        return s

    def summary(self):
        """fragments, dust, threshold, mass_fraction, tau, alpha, beta (and errors), ..."""
        s = _protos.sf_image_summary(struct_size=ctypes.sizeof(_protos.sf_image_summary))
        check(lib.sf_image_scan_get_summary(self.handle, ctypes.byref(s)))
        return options_dict(s)

    def __len__(self):
        return self.summary()["fragments"]

    def fragments(self):
        """The fragment table as a list of dicts (label order)."""
        cls = _protos.sf_image_fragment
        size = ctypes.sizeof(cls)
        n = ctypes.c_size_t()
        rc = lib.sf_image_scan_copy_fragments(self.handle, None, 0, size, ctypes.byref(n))
        if rc not in (0, C["SF_ERANGE"]):
            check(rc)
        buf = (cls * max(1, n.value))()
        if n.value:
            check(lib.sf_image_scan_copy_fragments(self.handle, buf, n.value, size, ctypes.byref(n)))
        return [options_dict(f) for f in buf[:n.value]]

    def column(self, name):
        """One per-fragment quantity (mass, perimeter, perimeter_edges, rg, shape, cx, cy)."""
        c = COLUMNS[name]
        return copy_out(lambda buf, cap, n: lib.sf_image_scan_copy_column(self.handle, c, buf, cap, n),
                        ctypes.c_double)

    def histogram(self, which):
        """(x, y) of the histogram used by a fit: "mass" (F(m)), "mean_mass" (<m>(R_g)),
        "shape" (f(S)); non-empty bins only."""
        w = HISTOGRAMS[which]
        n = ctypes.c_size_t()
        rc = lib.sf_image_scan_copy_histogram(self.handle, w, None, None, 0, ctypes.byref(n))
        if rc not in (0, C["SF_ERANGE"]):
            check(rc)
        x, y = (ctypes.c_double * max(1, n.value))(), (ctypes.c_double * max(1, n.value))()
        if n.value:
            check(lib.sf_image_scan_copy_histogram(self.handle, w, x, y, n.value, ctypes.byref(n)))
            return owned(x, ctypes.c_double, (n.value,)), owned(y, ctypes.c_double, (n.value,))
        return [], []

    @property
    def labels(self):
        """Borrowed [height][width] label image (needs keep_labels=True), else None."""
        n = ctypes.c_size_t()
        p = lib.sf_image_scan_labels(self.handle, ctypes.byref(n))
        if not p:
            return None
        s = self.summary()
        return view(self, p, ctypes.c_uint32, (s["height"], s["width"]))

    def write_csv(self, path):
        check(lib.sf_image_scan_write_csv(self.handle, str(path).encode()))

    def write_labels_png(self, path):
        check(lib.sf_image_scan_write_labels_png(self.handle, str(path).encode()))

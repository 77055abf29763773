"""Common machinery of the Python classes: options structs and handle lifetime."""
import ctypes

from ._arrays import view
from ._errors import check
from ._lib import lib


def make_options(struct_cls, default_fn_name, kwargs, enums=None):
    """Fill an options struct with the library's defaults, then apply keyword options.

    enums maps a field to {name: value} so that e.g. placement="uniform" works.
    Unknown keywords raise TypeError (a typo must not be ignored silently).
    """
    opts = struct_cls()
    check(getattr(lib, default_fn_name)(ctypes.byref(opts), ctypes.sizeof(opts)))
    names = {f for f, _ in struct_cls._fields_} - {"struct_size", "flags"}
    for key, value in kwargs.items():
        if key not in names:
            raise TypeError("unknown option %r; accepted: %s" % (key, ", ".join(sorted(names))))
        if enums and key in enums and isinstance(value, str):
            try:
                value = enums[key][value]
            except KeyError:
                raise ValueError("%s=%r; accepted: %s" % (key, value, ", ".join(enums[key])))
        setattr(opts, key, value)
    return opts


def options_dict(opts):
    return {f: getattr(opts, f) for f, _ in type(opts)._fields_ if f not in ("struct_size", "flags")}


class Handle:
    """Owns one library handle; freed deterministically by close(), `with` or __del__."""

    _free = None  # name of the sf_x_free function

    def __init__(self):
        self._h = ctypes.c_void_p()

    @property
    def handle(self):
        if not self._h:
            raise ValueError("%s is closed" % type(self).__name__)
        return self._h

    def _array(self, fn, ctype, width=0):
        """Read-only view of the borrowed array returned by lib.<fn>(handle, &n):
        shape (n, width), or (n,) for width 0. The view keeps this handle alive."""
        n = ctypes.c_size_t()
        p = getattr(lib, fn)(self.handle, ctypes.byref(n))
        return view(self, p, ctype, (n.value, width) if width else (n.value,))

    def close(self):
        if self._h:
            getattr(lib, self._free)(self._h)
            self._h = ctypes.c_void_p()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

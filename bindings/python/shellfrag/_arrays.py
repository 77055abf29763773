"""Zero-copy read-only views of borrowed arrays; numpy is optional.

With numpy: a read-only ndarray on the library's memory whose base keeps the owning
handle alive. Without numpy (or with SHELLFRAG_NO_NUMPY=1): a read-only memoryview of the
same memory, cast to the element format and shape, also keeping the owner alive.
"""
import ctypes
import os

try:
    if os.environ.get("SHELLFRAG_NO_NUMPY"):
        raise ImportError
    import numpy as np
except ImportError:  # the binding works without numpy
    np = None

HAVE_NUMPY = np is not None


def view(owner, address, ctype, shape):
    """A read-only view of `shape` elements of `ctype` at `address`, keeping owner alive."""
    count = 1
    for s in shape:
        count *= s
    if count == 0 or not address:
        buf = (ctype * 0)()
    else:
        buf = (ctype * count).from_address(address)
    buf._owner = owner  # the handle outlives every view of its memory
    if np is not None:
        a = np.frombuffer(buf, dtype=np.dtype(ctype)).reshape(shape)
        a.flags.writeable = False
        return a
    mv = memoryview(buf).toreadonly()
    fmt = {ctypes.c_double: "d", ctypes.c_uint32: "I", ctypes.c_uint8: "B", ctypes.c_int32: "i",
           ctypes.c_uint64: "Q", ctypes.c_float: "f"}[ctype]
    mv = mv.cast("B").cast(fmt, list(shape)) if count else mv
    return mv


def to_c_array(values, ctype, width=None):
    """Copy a sequence (or numpy array) into a new ctypes array; returns (array, rows)."""
    if np is not None and isinstance(values, np.ndarray):
        flat = np.ascontiguousarray(values, dtype=np.dtype(ctype)).ravel()
        arr = (ctype * flat.size)()
        ctypes.memmove(arr, flat.ctypes.data, flat.nbytes)
        n = flat.size
    else:
        flat = []
        for v in values:
            if width is not None and hasattr(v, "__len__"):
                flat.extend(v)
            else:
                flat.append(v)
        arr = (ctype * len(flat))(*flat)
        n = len(flat)
    rows = n // width if width else n
    return arr, rows


def tolist(v):
    """Plain nested lists from a view (numpy or memoryview)."""
    return v.tolist()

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
        if isinstance(values, memoryview):
            values = values.tolist()
        flat = []
        _flatten(values, flat)
        arr = (ctype * len(flat))(*flat)
        n = len(flat)
    rows = n // width if width else n
    return arr, rows


def _flatten(values, out):
    for v in values:
        if hasattr(v, "__len__") and not isinstance(v, (str, bytes)):
            _flatten(v, out)
        else:
            out.append(v)


def tolist(v):
    """Plain nested lists from a view (numpy or memoryview)."""
    return v.tolist()


_FORMATS = {ctypes.c_double: "d", ctypes.c_uint32: "I", ctypes.c_uint8: "B", ctypes.c_int32: "i",
            ctypes.c_uint64: "Q", ctypes.c_uint16: "H", ctypes.c_float: "f"}


def owned(buf, ctype, shape):
    """A writable array that owns the ctypes buffer `buf` (copied-out results).

    numpy: an ndarray on buf (no copy); without numpy: a memoryview cast to shape."""
    shape = tuple(shape)
    if np is not None:
        return np.frombuffer(buf, dtype=np.dtype(ctype)).reshape(shape)
    mv = memoryview(buf)
    count = 1
    for s in shape:
        count *= s
    if count == 0:
        return []
    return mv.cast("B").cast(_FORMATS[ctype], list(shape))


def copy_out(call, ctype, width=0):
    """Run a copy-out call `call(buf, cap, n_ptr)` twice: query the count, then copy.

    Returns an owned array of shape (n,) or (n, width) (a list when empty without numpy).
    The library's rule: *n_out is always set and cap < n copies nothing (SF_ERANGE)."""
    from ._errors import check  # late import: _errors imports _lib

    n = ctypes.c_size_t()
    rc = call(None, 0, ctypes.byref(n))
    if rc not in (0, -4):  # SF_OK, SF_ERANGE
        check(rc)
    rows = n.value
    shape = (rows, width) if width else (rows,)
    if rows == 0:
        return np.empty(shape, dtype=np.dtype(ctype)) if np is not None else []
    buf = (ctype * (rows * (width or 1)))()
    check(call(buf, rows, ctypes.byref(n)))
    return owned(buf, ctype, shape)


def column(table, j):
    """Column j of a 2-D owned table: an ndarray view, or a list without numpy."""
    if np is not None:
        return table[:, j]
    if isinstance(table, list):
        return []
    return [table[i, j] for i in range(table.shape[0])]


def as_doubles(values, width=None):
    """(ctypes double array, rows) from a sequence, nested sequence or ndarray."""
    return to_c_array(values, ctypes.c_double, width)


def length(values):
    """len() that works for ndarrays, memoryviews and sequences."""
    if hasattr(values, "shape"):
        return values.shape[0] if values.shape else 0
    return len(values)

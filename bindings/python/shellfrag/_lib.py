"""Loading libshellfrag and applying the one prototype table (STYLE.md C14).

Search order: $SHELLFRAG_LIBRARY; libshellfrag.so.<soversion> beside this package; the
build tree (build/lib of the repository this package sits in); the system library
(<prefix>/lib beside an installed <prefix>/lib/python3/dist-packages/shellfrag, the loader's
search by soname, ctypes.util.find_library). The import fails unless the library's version has our ABI.
"""
import ctypes
import ctypes.util
import os

from . import _protos

SOVERSION = "0.1"
ABI_MAJOR, ABI_MINOR = 0, 1


def _candidates():
    env = os.environ.get("SHELLFRAG_LIBRARY")
    if env:
        yield env
        return
    here = os.path.dirname(os.path.abspath(__file__))
    yield os.path.join(here, "libshellfrag.so." + SOVERSION)
    repo = os.path.abspath(os.path.join(here, "..", "..", ".."))
    yield os.path.join(repo, "build", "lib", "libshellfrag.so." + SOVERSION)
    # installed: the package sits in <prefix>/lib/python3/dist-packages, the library in
    # <prefix>/lib; then the dynamic loader's own search by soname, then find_library
    prefix_lib = os.path.abspath(os.path.join(here, "..", "..", ".."))
    yield os.path.join(prefix_lib, "libshellfrag.so." + SOVERSION)
    yield "libshellfrag.so." + SOVERSION
    found = ctypes.util.find_library("shellfrag")
    if found:
        yield found


def _load():
    errors = []
    for path in _candidates():
        if os.sep in path and not os.path.exists(path):
            errors.append("%s: not found" % path)
            continue
        try:
            return ctypes.CDLL(path), path
        except OSError as e:
            errors.append("%s: %s" % (path, e))
    raise ImportError("libshellfrag not found (set SHELLFRAG_LIBRARY): " + "; ".join(errors))


lib, path = _load()

for _name, (_res, _args) in _protos.PROTOS.items():
    try:
        _fn = getattr(lib, _name)
    except AttributeError:
        raise ImportError("%s lacks %s: library and binding versions differ" % (path, _name))
    _fn.restype = _res
    _fn.argtypes = _args

_v = lib.sf_version_number()
if (_v // 10000, (_v // 100) % 100) != (ABI_MAJOR, ABI_MINOR):
    raise ImportError("%s has version %s, this binding needs %d.%d.x"
                      % (path, lib.sf_version_string().decode(), ABI_MAJOR, ABI_MINOR))

# GSL's default handler aborts the process; the library never relies on it (STYLE.md C10).
lib.sf_gsl_abort_off()

C = _protos.CONSTANTS

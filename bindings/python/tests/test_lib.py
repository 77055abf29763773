"""The binding's contract with the library: loading, prototype table, errors."""
import ctypes
import os
import subprocess
import sys
import unittest

import shellfrag
from shellfrag import _lib, _protos

HERE = os.path.dirname(os.path.abspath(__file__))


def exported_symbols():
    out = subprocess.run(["nm", "-D", "--defined-only", _lib.path], check=True,
                         capture_output=True, text=True).stdout
    names = set()
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "TW":
            names.add(parts[2].split("@")[0])
    return {n for n in names if n.startswith("sf_")}


class TestLibrary(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        print("\n[python %s, numpy %s, library %s]" % (
            sys.version.split()[0], "yes" if shellfrag.HAVE_NUMPY else "no", _lib.path),
            file=sys.stderr)

    def test_version(self):
        self.assertEqual(shellfrag.__version__, "%d.%d.%d" % (
            _protos.CONSTANTS["SF_VERSION_MAJOR"], _protos.CONSTANTS["SF_VERSION_MINOR"],
            _protos.CONSTANTS["SF_VERSION_PATCH"]))

    def test_table_covers_every_exported_symbol(self):
        exported = exported_symbols()
        self.assertTrue(exported)
        self.assertEqual(sorted(exported - set(_protos.PROTOS)), [], "missing from _PROTOS")
        self.assertEqual(sorted(set(_protos.PROTOS) - exported), [], "in _PROTOS, not exported")

    def test_table_is_current(self):
        gen = os.path.join(HERE, "..", "gen_protos.py")
        r = subprocess.run([sys.executable, gen, "--check"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_restype_applied(self):
        # a forgotten restype would default to c_int and truncate pointers
        self.assertIs(_lib.lib.sf_strerror.restype, ctypes.c_char_p)
        self.assertIs(_lib.lib.sf_version_number.restype, ctypes.c_uint)

    def test_struct_sizes_match_library_defaults(self):
        # every options struct must be accepted at exactly its ctypes size
        for name, cls in _protos.STRUCTS.items():
            if not name.endswith("_options"):
                continue
            fn = name.replace("_options", "_options_default")
            if fn not in _protos.PROTOS:
                continue
            o = cls()
            rc = getattr(_lib.lib, fn)(ctypes.byref(o), ctypes.sizeof(o))
            self.assertEqual(rc, 0, "%s rejects sizeof=%d" % (fn, ctypes.sizeof(o)))
            self.assertEqual(o.struct_size, ctypes.sizeof(o))

    def test_error_carries_message(self):
        with self.assertRaises(shellfrag.VersionMismatch) as cm:
            shellfrag._errors.check(_lib.lib.sf_mesh_options_default(
                ctypes.byref(_protos.sf_mesh_options()), 3))
        self.assertIn("struct_size=3", str(cm.exception))
        self.assertEqual(cm.exception.status, _protos.CONSTANTS["SF_EVERSION"])


if __name__ == "__main__":
    unittest.main()


class TestLayout(unittest.TestCase):
    def test_ctypes_layout_matches_c(self):
        """Sizes and offsets of every public struct, C compiler against ctypes."""
        import shutil
        import tempfile
        cc = shutil.which("cc") or shutil.which("gcc")
        if not cc:
            self.skipTest("no C compiler to build layout_dump.c")
        inc = os.path.join(HERE, "..", "..", "..", "include")
        with tempfile.TemporaryDirectory() as d:
            exe = os.path.join(d, "layout_dump")
            subprocess.run([cc, "-std=c99", "-I", inc, os.path.join(HERE, "layout_dump.c"), "-o", exe],
                           check=True)
            out = subprocess.run([exe], check=True, capture_output=True, text=True).stdout
        for line in out.splitlines():
            name, field, off, size = line.split()
            cls = _protos.STRUCTS[name]
            if field == "-":
                self.assertEqual(ctypes.sizeof(cls), int(size), name)
            else:
                self.assertEqual(getattr(cls, field).offset, int(off), "%s.%s" % (name, field))
                self.assertEqual(getattr(cls, field).size, int(size), "%s.%s" % (name, field))

#!/usr/bin/env python3
"""Generate shellfrag/_protos.py, the binding's one prototype table, from the public headers.

Why generated: a hand-kept ctypes table drifts from the C headers (a forgotten restype
silently truncates pointers to int). The headers follow STYLE.md strictly (one declaration
per statement, fixed-width types), so a small parser is enough. The test suite regenerates
the table and fails if the committed file differs or misses an exported symbol.

Usage: gen_protos.py [--check]   (run from anywhere; paths are relative to this file)
"""
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
INCLUDE = os.path.join(HERE, "..", "..", "include", "shellfrag")
OUT = os.path.join(HERE, "shellfrag", "_protos.py")

SCALARS = {
    "int": "c_int", "unsigned": "c_uint", "unsigned int": "c_uint", "double": "c_double",
    "size_t": "c_size_t", "uint8_t": "c_uint8", "int32_t": "c_int32", "uint32_t": "c_uint32",
    "int64_t": "c_int64", "uint64_t": "c_uint64", "float": "c_float", "void": "None",
}


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", " ", text)


def ctype_of(decl, callbacks, for_return=False):
    """Map a C type (without the name) to the ctypes expression used in the table."""
    t = re.sub(r"\b(const|volatile|struct)\b", " ", decl)
    t = " ".join(t.split())
    stars = t.count("*")
    base = t.replace("*", "").strip()
    if stars == 0:
        if base in SCALARS:
            return SCALARS[base]
        if base in callbacks:
            return base  # a CFUNCTYPE defined in the table
        if base.endswith("_t"):
            raise ValueError("handle passed by value: %r" % decl)
        raise ValueError("unknown type %r" % decl)
    if stars == 1 and base == "char":
        return "c_char_p"
    return "c_void_p"  # handles, structs, arrays, out-pointers: addresses


def split_args(args):
    args = args.strip()
    if args in ("", "void"):
        return []
    out = []
    for a in args.split(","):
        a = a.strip()
        m = re.match(r"(.*?)([A-Za-z_][A-Za-z0-9_]*)\s*(\[\s*\d*\s*\])?$", a)
        if not m:
            raise ValueError("cannot parse argument %r" % a)
        typ, name, arr = m.group(1), m.group(2), m.group(3)
        if arr:
            typ += "*"
        if not typ.strip():  # unnamed argument
            typ, name = a, ""
        out.append((typ.strip(), name))
    return out


def parse(headers):
    functions, structs, callbacks, constants = {}, {}, {}, {}
    texts = []
    for h in headers:
        with open(h) as f:
            texts.append((os.path.basename(h), f.read()))
    # status codes from the X-macro
    for _, raw in texts:
        for name, value in re.findall(r"X\((SF_E?[A-Z_]+),\s*(-?\d+),", raw):
            constants[name] = int(value)
    for _, raw in texts:
        text = strip_comments(raw)
        for m in re.finditer(r"typedef\s+(\w[\w\s\*]*?)\(\s*\*\s*(\w+)\s*\)\s*\(([^)]*)\)\s*;", text):
            callbacks[m.group(2)] = (m.group(1).strip(), m.group(3))
        for m in re.finditer(r"enum\s+\w*\s*\{([^}]*)\}", text):
            for item in m.group(1).split(","):
                mm = re.match(r"\s*(SF_\w+)\s*=\s*(-?(?:0x[0-9a-fA-F]+|\d+))[uUlL]*\s*$", item)
                if mm:
                    constants[mm.group(1)] = int(mm.group(2), 0)
        for m in re.finditer(r"^\s*#\s*define\s+(SF_[A-Z0-9_]+)\s+\(?(-?(?:0x[0-9a-fA-F]+|\d+))[uUlL]*\)?\s*$",
                             text, flags=re.M):
            constants.setdefault(m.group(1), int(m.group(2), 0))
    for _, raw in texts:
        text = strip_comments(raw)
        for m in re.finditer(r"typedef\s+struct\s+(\w+)\s*\{(.*?)\}\s*(\w+)\s*;", text, flags=re.S):
            fields = []
            for stmt in m.group(2).split(";"):
                stmt = " ".join(stmt.split())
                if not stmt:
                    continue
                mm = re.match(r"(.*?\b[\w]+\s*\**)\s*((?:\w+\s*(?:\[\s*\d+\s*\])?\s*,\s*)*\w+\s*(?:\[\s*\d+\s*\])?)$", stmt)
                if not mm:
                    raise ValueError("cannot parse field %r in %s" % (stmt, m.group(3)))
                typ = mm.group(1)
                names = [n.strip() for n in mm.group(2).split(",")]
                # "double a, b" : the type is everything before the first name
                first = names[0]
                full = stmt[: stmt.rfind(mm.group(2))]
                typ = full.strip()
                for n in names:
                    am = re.match(r"(\w+)\s*\[\s*(\d+)\s*\]", n)
                    if am:
                        fields.append((am.group(1), "%s * %s" % (ctype_of(typ, callbacks), am.group(2))))
                    else:
                        fields.append((n, ctype_of(typ, callbacks)))
                del first
            structs[m.group(3)] = fields
        for m in re.finditer(r"SF_API\s+(?:SF_NODISCARD\s+)?(?:SF_DEPRECATED\([^)]*\)\s+)?([^;()]*?)\b(sf_\w+)\s*\(([^;]*?)\)\s*;", text, flags=re.S):
            ret, name, args = m.group(1), m.group(2), m.group(3)
            functions[name] = (ctype_of(ret, callbacks, True), [ctype_of(t, callbacks) for t, _ in split_args(args)])
    return functions, structs, callbacks, constants


def render(functions, structs, callbacks, constants):
    lines = [
        '"""Generated by bindings/python/gen_protos.py from include/shellfrag/*.h. Do not edit."""',
        "from ctypes import (CFUNCTYPE, POINTER, Structure, c_char_p, c_double, c_float, c_int, c_int32,",
        "                    c_int64, c_size_t, c_uint, c_uint8, c_uint32, c_uint64, c_void_p)",
        "",
        "CONSTANTS = {",
    ]
    for k in sorted(constants):
        lines.append("    %r: %d," % (k, constants[k]))
    lines.append("}")
    lines.append("")
    for name in sorted(structs):
        lines.append("class %s(Structure):" % name)
        lines.append("    _fields_ = [")
        for f, t in structs[name]:
            lines.append("        (%r, %s)," % (f, t))
        lines.append("    ]")
        lines.append("")
        lines.append("")
    for name in sorted(callbacks):
        ret, args = callbacks[name]
        cargs = [ctype_of(t, callbacks) for t, _ in split_args(args)]
        lines.append("%s = CFUNCTYPE(%s)" % (name, ", ".join([ctype_of(ret, callbacks)] + cargs)))
    lines.append("")
    lines.append("STRUCTS = {%s}" % ", ".join("%r: %s" % (n, n) for n in sorted(structs)))
    lines.append("")
    lines.append("# name: (restype, argtypes)")
    lines.append("PROTOS = {")
    for name in sorted(functions):
        ret, args = functions[name]
        lines.append("    %r: (%s, [%s])," % (name, ret, ", ".join(args)))
    lines.append("}")
    return "\n".join(lines) + "\n"


def render_layout_dump(structs, headers):
    """C program printing sizeof/offsetof of every public struct, one 'name field offset size'
    line each, so the test can compare the C layout with the ctypes one."""
    # every header by name: the umbrella may lag behind a new module's header
    lines = ["/* Generated by bindings/python/gen_protos.py. Do not edit. */",
             "#include <stddef.h>", "#include <stdio.h>"]
    lines += ['#include "shellfrag/%s"' % h for h in headers] + ["", "int main(void)", "{"]
    for name in sorted(structs):
        lines.append('    printf("%s - 0 %%zu\\n", sizeof(%s));' % (name, name))
        for f, _ in structs[name]:
            lines.append('    printf("%s %s %%zu %%zu\\n", offsetof(%s, %s), sizeof(((%s *)0)->%s));'
                         % (name, f, name, f, name, f))
    lines += ["    return 0;", "}"]
    return "\n".join(lines) + "\n"


LAYOUT = os.path.join(HERE, "tests", "layout_dump.c")


def main():
    headers = sorted(os.path.join(INCLUDE, f) for f in os.listdir(INCLUDE) if f.endswith(".h"))
    parsed = parse(headers)
    text = render(*parsed)
    layout = render_layout_dump(parsed[1], [os.path.basename(h) for h in headers])
    if "--check" in sys.argv:
        for path, want in ((OUT, text), (LAYOUT, layout)):
            with open(path) as f:
                if f.read() != want:
                    sys.stderr.write("%s is stale: run bindings/python/gen_protos.py\n" % path)
                    return 1
        return 0
    for path, want in ((OUT, text), (LAYOUT, layout)):
        with open(path, "w") as f:
            f.write(want)
    return 0


if __name__ == "__main__":
    sys.exit(main())

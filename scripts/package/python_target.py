"""CPython's headers for a target platform, and on Windows the import library of python3XX.dll.

The headers are CPython's own Include/ from its released source (sources.py) with the pyconfig.h
of the target:
- Windows: PC/pyconfig.h from the same source (PC/pyconfig.h.in since 3.13; the default build, with
  the GIL), used with MS_WIN64 defined, as MinGW builds do;
- Linux and macOS: the pyconfig.h that CPython's configure writes on this x86-64 Linux host. Every
  value the headers use for an extension module's layout (type sizes, byte order, Py_DEBUG,
  Py_TRACE_REFS, Py_GIL_DISABLED) is the same on the LP64 little-endian macOS targets; the HAVE_*
  features it sets select only the interpreter's own code.
Windows links a module against python3XX.dll through an import library. It is made from a .def that
lists every function and variable the headers export (PyAPI_FUNC / PyAPI_DATA), by zig's dlltool.
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sources  # noqa: E402


def _root(python, system):
    return sources.CACHE / "cross" / "python" / f"{python}-{system}"


def _configured_pyconfig(python):
    """pyconfig.h from CPython's configure, run once per version in the cache."""
    build = sources.CACHE / "cross" / "python" / f"{python}-configure"
    header = build / "pyconfig.h"
    if header.is_file():
        return header
    shutil.rmtree(build, ignore_errors=True)
    build.mkdir(parents=True)
    print(f"python_target: configuring CPython {python} for its pyconfig.h", file=sys.stderr, flush=True)
    tree = sources.source_tree(f"python{python}")
    result = subprocess.run([str(tree / "configure"), "--without-ensurepip", "--disable-test-modules"],
                            cwd=build, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "CC": "gcc"})
    if result.returncode != 0 or not header.is_file():
        raise SystemExit(f"python_target: CPython {python}'s configure failed:\n{result.stderr[-2000:]}")
    return header


def include_dir(python, system):
    """A folder with Python.h and the pyconfig.h of `system` ("linux", "windows", "macos")."""
    root = _root(python, system)
    include = root / "include"
    stamp = root / ".complete"
    if stamp.is_file():
        return include
    shutil.rmtree(root, ignore_errors=True)
    tree = sources.source_tree(f"python{python}")
    shutil.copytree(tree / "Include", include)
    if system == "windows":
        pc = tree / "PC" / "pyconfig.h"
        shutil.copy(pc if pc.is_file() else tree / "PC" / "pyconfig.h.in", include / "pyconfig.h")
    else:
        shutil.copy(_configured_pyconfig(python), include / "pyconfig.h")
    stamp.write_text("")
    return include


_DECLARATION = re.compile(r"PyAPI_(FUNC|DATA)\s*\((?:[^()]|\([^()]*\))*\)\s*\(?\s*\*?\s*([A-Za-z_]\w*)")


def exported_names(include):
    """{name: is_data} of every PyAPI_FUNC / PyAPI_DATA declared under `include`."""
    names = {}
    for header in sorted(pathlib.Path(include).rglob("*.h")):
        text = re.sub(r"/\*.*?\*/", " ", header.read_text(errors="replace"), flags=re.S)
        text = "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("#"))
        for kind, name in _DECLARATION.findall(text):
            if re.match(r"_?Py", name):
                names[name] = names.get(name, False) or kind == "DATA"
    return names


def import_library(python, dlltool):
    """libpython3XX.dll.a for linking a module against python3XX.dll (Windows)."""
    root = _root(python, "windows")
    library = root / f"libpython{python.replace('.', '')}.dll.a"
    if library.is_file():
        return library
    dll = f"python{python.replace('.', '')}.dll"
    names = exported_names(include_dir(python, "windows"))
    definition = root / f"python{python.replace('.', '')}.def"
    definition.write_text(f"LIBRARY {dll}\nEXPORTS\n" + "".join(
        f"    {name}{' DATA' if is_data else ''}\n" for name, is_data in sorted(names.items())))
    subprocess.run([str(dlltool), "-m", "i386:x86-64", "-d", str(definition), "-D", dll, "-l", str(library)],
                   check=True)
    return library


if __name__ == "__main__":
    python, system = sys.argv[1:3]
    print(include_dir(python, system))

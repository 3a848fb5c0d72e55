"""Finds the native core inside the add-on's own install, never anywhere else on the machine.

Two layouts are supported, and the core is always imported as ``<this package>.native`` so that
it cannot be confused with the legacy add-on, whose own module is also called ``surfsynth``:
- legacy add-on (Blender 3.4 - 4.x zip): a vendored copy of the built package in ``native/``;
- extension (Blender 4.2+): Blender installs the bundled wheel into the site-packages of the
  extensions folder that holds this add-on (``<extensions>/.local/lib/pythonX.Y/site-packages``).
"""
import ctypes
import importlib
import importlib.util
import os
import sys

ADDON_DIR = os.path.dirname(os.path.abspath(__file__))
MODULE_NAME = __package__ + ".native"
WHEEL_PACKAGE = "surfsynth"


def _wheel_package_dir():
    extensions_root = os.path.dirname(os.path.dirname(ADDON_DIR))
    python = f"python{sys.version_info.major}.{sys.version_info.minor}"
    return os.path.join(extensions_root, ".local", "lib", python, "site-packages", WHEEL_PACKAGE)


def _preload_bundled_tbb(package_dir):
    """The wheel carries the libtbb.so.12 the core was linked with, for Blenders that bundle an older
    TBB (4.2 ships libtbb.so.2). It is loaded only when the process cannot find one itself, so that
    a Blender that has its own libtbb.so.12 keeps a single TBB runtime."""
    bundled = os.path.join(package_dir, "libs", "libtbb.so.12")
    if not os.path.isfile(bundled):
        return
    try:
        ctypes.CDLL("libtbb.so.12")
    except OSError:
        ctypes.CDLL(bundled, mode=ctypes.RTLD_GLOBAL)


def _import_from_dir(package_dir):
    _preload_bundled_tbb(package_dir)
    spec = importlib.util.spec_from_file_location(
        MODULE_NAME, os.path.join(package_dir, "__init__.py"), submodule_search_locations=[package_dir])
    module = importlib.util.module_from_spec(spec)
    sys.modules[MODULE_NAME] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[MODULE_NAME]
        raise
    return module


def load_core():
    """Returns the core package (``surfsynth`` as built by the project). Raises ImportError with
    the places that were looked at when neither layout is present or the native module fails."""
    if MODULE_NAME in sys.modules:  # re-enabling the add-on: a native module cannot be loaded twice
        return sys.modules[MODULE_NAME]
    candidates = [os.path.join(ADDON_DIR, "native"), _wheel_package_dir()]
    for package_dir in candidates:
        if os.path.isfile(os.path.join(package_dir, "__init__.py")):
            try:
                return _import_from_dir(package_dir)
            except ImportError as exc:
                raise ImportError(f"SurfSynth: the native core in {package_dir} does not load: {exc}") from exc
    raise ImportError("SurfSynth: the native core is not installed with this add-on (looked in "
                      + " and ".join(candidates) + "); install the zip made by scripts/package.sh")

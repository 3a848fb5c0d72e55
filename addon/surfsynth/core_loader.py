"""Finds the native core inside the add-on's own install, never anywhere else on the machine.

Two layouts are supported, and the core is always imported as ``<this package>.native`` so that
it cannot be confused with the legacy add-on, whose own module is also called ``surfsynth``:
- legacy add-on (Blender 3.4 - 4.x zip): a vendored copy of the built package in ``native/``;
- extension (Blender 4.2+): Blender installs the bundled wheel into the site-packages of the
  extensions folder that holds this add-on (``<extensions>/.local/lib/pythonX.Y/site-packages``).
"""
import importlib
import importlib.util
import os
import platform
import sys

ADDON_DIR = os.path.dirname(os.path.abspath(__file__))
MODULE_NAME = __package__ + ".native"
WHEEL_PACKAGE = "surfsynth"


def _wheel_package_dirs():
    """Where Blender installs an extension's wheels: the site-packages of the extensions' `.local`
    (Blender's own answer, then the folder beside this add-on's repository)."""
    python = f"python{sys.version_info.major}.{sys.version_info.minor}"
    roots = []
    try:
        import bpy

        roots.append(bpy.utils.user_resource('EXTENSIONS', path=".local"))
    except (ImportError, TypeError, ValueError):  # the legacy add-on in Blender 3.4 - 4.1
        pass
    roots.append(os.path.join(os.path.dirname(os.path.dirname(ADDON_DIR)), ".local"))
    return list(dict.fromkeys(os.path.join(r, "lib", python, "site-packages", WHEEL_PACKAGE) for r in roots))


def _import_from_dir(package_dir):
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


def blender_platform():
    """This machine as Blender's extension platforms name it: linux-x64, windows-x64, macos-arm64..."""
    system = {"darwin": "macos", "win32": "windows"}.get(sys.platform, sys.platform)
    machine = platform.machine().lower()
    machine = {"x86_64": "x64", "amd64": "x64", "aarch64": "arm64"}.get(machine, machine)
    return f"{system}-{machine}"


def python_tag():
    return f"cp{sys.version_info.major}{sys.version_info.minor}"


def shipped_wheels():
    """The wheel file names the extension's manifest lists (empty for the legacy add-on)."""
    manifest = os.path.join(ADDON_DIR, "blender_manifest.toml")
    if not os.path.isfile(manifest):
        return []
    import tomllib

    with open(manifest, "rb") as f:
        return [os.path.basename(w) for w in tomllib.load(f).get("wheels", [])]


def missing_core_message(detail):
    """What a user reads when this Blender cannot load the core: the platform, Python and wheel
    looked for, what this package ships, and what to do."""
    looked_for = f"a surfsynth wheel tagged {python_tag()}-{python_tag()} for {blender_platform()}"
    native = os.path.join(ADDON_DIR, "native")
    vendored = sorted(n for n in os.listdir(native) if n.startswith("_core")) if os.path.isdir(native) else []
    if shipped_wheels():
        ships = ", ".join(shipped_wheels())
    elif vendored:
        ships = "the native core vendored in native/ (" + ", ".join(vendored) + ")"
    else:
        ships = "no native core"
    return (f"SurfSynth cannot run in this Blender ({blender_platform()}, Python "
            f"{sys.version_info.major}.{sys.version_info.minor}): it looked for {looked_for}; this package "
            f"ships {ships}. Install the SurfSynth zip made for your platform (surfsynth-<version>-"
            f"{blender_platform()}.zip for Blender 4.2 and later), or report this message. ({detail})")


def load_core():
    """Returns the core package (``surfsynth`` as built by the project). Raises ImportError with
    missing_core_message when neither layout is present or the native module fails to load."""
    if MODULE_NAME in sys.modules:  # re-enabling the add-on: a native module cannot be loaded twice
        return sys.modules[MODULE_NAME]
    candidates = [os.path.join(ADDON_DIR, "native"), *_wheel_package_dirs()]
    for package_dir in candidates:
        if os.path.isfile(os.path.join(package_dir, "__init__.py")):
            try:
                return _import_from_dir(package_dir)
            except ImportError as exc:
                raise ImportError(missing_core_message(f"the core in {package_dir} does not load: {exc}")) from exc
    raise ImportError(missing_core_message("looked in " + " and ".join(candidates)))

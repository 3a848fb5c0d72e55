"""Builds the native core's wheels: one per platform and CPython version, all on this Linux host.

Each wheel is built by scikit-build-core (pyproject.toml) through pip, with the Zig toolchain of its
platform (cross_deps.py), the target's CPython headers (python_target.py) and its tags given outright:
no interpreter of the target runs here. Objects shared by the two Python versions of a platform
come from ccache when it is installed.

Usage: python build_wheels.py OUT_DIR [--platforms linux-x64,windows-x64] [--pythons 3.11,3.13]
Run in a Python that has scikit-build-core, pybind11 and ziglang (package.sh makes one).
"""
import argparse
import os
import pathlib
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cross_deps  # noqa: E402
import platforms  # noqa: E402
import python_target  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cmake_defines(platform, python):
    """-C settings for scikit-build-core: the toolchain, the deps prefix, the Python of the target."""
    prefix = cross_deps.ensure(platform)
    include = python_target.include_dir(python, platform.system)
    defines = {
        "CMAKE_TOOLCHAIN_FILE": str(cross_deps.TOOLCHAIN),
        "SURFSYNTH_ZIG_BIN": str(cross_deps.zig_wrappers(platform)),
        "SURFSYNTH_ZIG_TARGET": platform.zig_target,
        "CMAKE_FIND_ROOT_PATH": str(prefix),
        "CMAKE_PREFIX_PATH": str(prefix),
        "SURFSYNTH_PYTHON_INCLUDE_DIR": str(include),
        "SURFSYNTH_PYTHON_EXTENSION_SUFFIX": platform.extension_suffix(python),
        "pybind11_DIR": pybind11_cmake_dir(),
    }
    if platform.system == "windows":
        dlltool = cross_deps.zig_wrappers(platform) / "dlltool"
        defines["SURFSYNTH_PYTHON_LIBRARY"] = str(python_target.import_library(python, dlltool))
    defines.update(cross_deps.compiler_cache()[0])
    return defines


def pybind11_cmake_dir():
    import pybind11

    return pybind11.get_cmake_dir()


def build_wheel(platform, python, out_dir):
    settings = {f"cmake.define.{k}": v for k, v in cmake_defines(platform, python).items()}
    settings["wheel.tags"] = platform.wheel_tags(python)
    settings["build-dir"] = str(cross_deps.checkout_build_dir(platform, f"wheel-{python}"))
    command = [sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-build-isolation", "--no-deps",
               "--wheel-dir", str(out_dir), "--quiet"]
    command += [f"--config-settings={k}={v}" for k, v in settings.items()]
    print(f"build_wheels: {platform.name} cp{python.replace('.', '')}", file=sys.stderr, flush=True)
    result = subprocess.run(command, cwd=ROOT, env=cross_deps.compiler_cache()[1])
    if result.returncode != 0:
        raise SystemExit(f"build_wheels: the {platform.name} wheel for CPython {python} failed")
    wheels = sorted(pathlib.Path(out_dir).glob(f"surfsynth-*-{platform.wheel_tags(python)}.whl"))
    if len(wheels) != 1:
        raise SystemExit(f"build_wheels: expected one {platform.wheel_tags(python)} wheel in {out_dir}")
    return wheels[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir")
    parser.add_argument("--platforms", default=",".join(p.name for p in platforms.PLATFORMS))
    parser.add_argument("--pythons", default=",".join(platforms.PYTHONS))
    args = parser.parse_args()
    out_dir = pathlib.Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    for name in args.platforms.split(","):
        platform = platforms.by_name(name)
        for python in args.pythons.split(","):
            print(build_wheel(platform, python, out_dir))


if __name__ == "__main__":
    main()

"""Cross-builds the native core's libraries for one platform with Zig's C/C++ compiler.

For each platform of platforms.py, into <cache>/cross/<platform>/prefix:
  TBB and OpenMesh as static libraries (so that each wheel stands alone: no DLL or dylib beside the
  module, and no clash with the TBB that Blender itself loads), Eigen's headers, and on request
  GoogleTest (for the C++ suite run under Wine). Each is built once and reused while its recipe holds.

Why Zig: one download from PyPI (the `ziglang` package) carries clang, lld, the libc headers and stubs
of every target (glibc at any version, MinGW-w64 with the UCRT, macOS's libSystem) and libc++, which it
links statically; no SDK, sysroot or second toolchain is needed for any of the four platforms.

Usage: python cross_deps.py PLATFORM [--with-gtest]    (run by build_wheels.py; needs `ziglang`)
"""
import argparse
import hashlib
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import platforms  # noqa: E402
import sources  # noqa: E402

TOOLCHAIN = pathlib.Path(__file__).resolve().parent / "zig_toolchain.cmake"
# Every C++ object of a cross build: the same floating-point results on every platform (no fused
# multiply-add where arm64 has it), and static code that may go into a shared module.
COMMON_FLAGS = "-ffp-contract=off"


def zig_executable():
    import ziglang  # the ziglang package of the build environment

    return pathlib.Path(ziglang.__file__).parent / "zig"


def platform_root(platform):
    return sources.CACHE / "cross" / platform.name


def checkout_build_dir(platform, name):
    """A build directory of this checkout's own sources: CMake refuses a build tree that another
    checkout configured, and two clones (a work tree and CI's clean clone) share one cache."""
    root = str(pathlib.Path(__file__).resolve().parents[2])
    key = hashlib.sha256(root.encode()).hexdigest()[:10]
    return platform_root(platform) / f"{name}-{key}"


def prefix(platform):
    return platform_root(platform) / "prefix"


def zig_wrappers(platform):
    """Writes cc, c++, ar, ranlib, rc (and dlltool) that call zig for this platform's target."""
    directory = platform_root(platform) / "zig-bin"
    directory.mkdir(parents=True, exist_ok=True)
    zig = zig_executable()
    tools = {"cc": f"cc -target {platform.zig_target}", "c++": f"c++ -target {platform.zig_target}",
             "ar": "ar", "ranlib": "ranlib", "rc": "rc", "dlltool": "dlltool"}
    for name, command in tools.items():
        path = directory / name
        text = f'#!/bin/sh\nexec "{zig}" {command} "$@"\n'
        if not path.is_file() or path.read_text() != text:
            path.write_text(text)
            path.chmod(0o755)
    return directory


def compiler_cache():
    """(CMake defines, environment) that let a build share objects through ccache, when installed:
    the two CPythons' wheels of a platform and its C++ suite compile the same core."""
    root = str(pathlib.Path(__file__).resolve().parents[2])
    if not shutil.which("ccache"):
        return {}, dict(os.environ)
    return {"CMAKE_CXX_COMPILER_LAUNCHER": "ccache"}, {**os.environ, "CCACHE_BASEDIR": root}


def toolchain_args(platform):
    """The CMake arguments that select the Zig toolchain of `platform`."""
    return [f"-DCMAKE_TOOLCHAIN_FILE={TOOLCHAIN}", f"-DSURFSYNTH_ZIG_BIN={zig_wrappers(platform)}",
            f"-DSURFSYNTH_ZIG_TARGET={platform.zig_target}", f"-DCMAKE_FIND_ROOT_PATH={prefix(platform)}",
            f"-DCMAKE_PREFIX_PATH={prefix(platform)}"]


# name: (source, CMake options). Static, position-independent, release; nothing else is built.
RECIPES = {
    "eigen3": ("eigen3", ["-DBUILD_TESTING=OFF", "-DEIGEN_BUILD_DOC=OFF", "-DEIGEN_BUILD_PKGCONFIG=OFF"]),
    "onetbb": ("onetbb", ["-DBUILD_SHARED_LIBS=OFF", "-DTBB_TEST=OFF", "-DTBB_EXAMPLES=OFF",
                          "-DTBBMALLOC_BUILD=OFF", "-DTBB_STRICT=OFF"]),
    "openmesh": ("openmesh", ["-DOPENMESH_BUILD_SHARED=OFF", "-DBUILD_APPS=OFF", "-DOPENMESH_DOCS=OFF",
                              "-DOPENMESH_BUILD_UNIT_TESTS=OFF", "-DSURFSYNTH_OPENMESH_CORE_ONLY=ON"]),
    "googletest": ("googletest", ["-DBUILD_GMOCK=OFF", "-Dgtest_force_shared_crt=ON"]),
}


def openmesh_core_only(tree):
    """The core links OpenMesh's Core library only: its Tools (decimater, subdividers...), half of its
    sources, are left out of the build (the option that marks it is in the recipe, so caches follow)."""
    lists = tree / "CMakeLists.txt"
    text = lists.read_text()
    for old, new in (("add_subdirectory (src/OpenMesh/Tools)", ""),
                     ("export(TARGETS OpenMeshCore OpenMeshTools ", "export(TARGETS OpenMeshCore ")):
        if old in text:
            text = text.replace(old, new or f"# {old}  (left out by surfsynth's cross_deps.py)")
    lists.write_text(text)


def build(platform, name, log):
    source, options = RECIPES[name]
    tree = sources.source_tree(source)
    if name == "openmesh":
        openmesh_core_only(tree)
    args = ["-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_POSITION_INDEPENDENT_CODE=ON",
            f"-DCMAKE_C_FLAGS={COMMON_FLAGS}", f"-DCMAKE_CXX_FLAGS={COMMON_FLAGS}",
            f"-DCMAKE_INSTALL_PREFIX={prefix(platform)}", *toolchain_args(platform), *options]
    recipe = hashlib.sha256(json.dumps([sources.SOURCES[source], args,
                                        TOOLCHAIN.read_text()]).encode()).hexdigest()
    stamp = prefix(platform) / f".{name}.recipe"
    if stamp.is_file() and stamp.read_text() == recipe:
        return
    build_dir = platform_root(platform) / "build" / name
    shutil.rmtree(build_dir, ignore_errors=True)
    print(f"cross_deps: {platform.name}: building {name}", file=sys.stderr, flush=True)
    for command in (["cmake", "-S", str(tree), "-B", str(build_dir), *args],
                    ["cmake", "--build", str(build_dir), "-j", str(os.cpu_count() or 2)],
                    ["cmake", "--install", str(build_dir)]):
        result = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT)
        if result.returncode != 0:
            raise SystemExit(f"cross_deps: {platform.name}: {name} failed at `{' '.join(command[:3])}`; "
                             f"see {log.name}")
    if name == "openmesh":
        static_openmesh(platform)
    stamp.write_text(recipe)


def static_openmesh(platform):
    """Outside Windows OpenMesh builds shared and static libraries and exports the shared ones; the
    wheels link the static archives it installs beside them, so its exported targets are pointed there
    and the shared libraries removed."""
    config_dir = prefix(platform) / "share" / "OpenMesh" / "cmake"
    targets = config_dir / "OpenMeshConfig.cmake"
    text = targets.read_text().replace("SHARED IMPORTED", "STATIC IMPORTED")
    targets.write_text(text)
    for release in config_dir.glob("OpenMeshConfig-*.cmake"):
        text = release.read_text()
        text = re.sub(r'\n\s*IMPORTED_SONAME_\w+ "[^"]*"', "", text)
        text = re.sub(r'lib/lib(OpenMesh\w+?)(\.so|\.dylib|\.[0-9.]+\.dylib)[0-9.]*"', r'lib/lib\1.a"', text)
        release.write_text(text)
    for library in (prefix(platform) / "lib").glob("libOpenMesh*"):
        if library.suffix != ".a":
            library.unlink()


def ensure(platform, with_gtest=False):
    """Builds what is missing for `platform`; returns its install prefix."""
    prefix(platform).mkdir(parents=True, exist_ok=True)
    log_path = platform_root(platform) / "build.log"
    with open(log_path, "a") as log:
        for name in ("eigen3", "onetbb", "openmesh") + (("googletest",) if with_gtest else ()):
            build(platform, name, log)
    return prefix(platform)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("platform", choices=[p.name for p in platforms.PLATFORMS])
    parser.add_argument("--with-gtest", action="store_true", help="also GoogleTest (the C++ suite)")
    args = parser.parse_args()
    print(ensure(platforms.by_name(args.platform), args.with_gtest))


if __name__ == "__main__":
    main()

"""Writes the Blender packages from the add-on's files and the built wheels (build_wheels.py):

  dist/surfsynth-<ver>-<platform>.zip   one extension per platform (Blender 4.2+), as Blender's own
                                        `extension build --split-platforms` lays it out: the manifest
                                        naming that platform and its wheels, the add-on at the root,
                                        the wheels for every CPython (3.11 and 3.13) in wheels/
  dist/surfsynth-legacy-<ver>.zip       the legacy add-on (Blender 3.4 - 4.1, and the CLI): surfsynth/
                                        with the core package vendored in native/, carrying the native
                                        module of every built platform whose file name is its own
                                        (Linux and Windows, each CPython): Python picks its own by suffix

Usage: python addon_zips.py DIST --platforms linux-x64,windows-x64,...
"""
import argparse
import os
import pathlib
import re
import sys
import zipfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import platforms  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
ADDON = ROOT / "addon" / "surfsynth"


def version():
    cmake = re.search(r"project\(surfsynth VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text()).group(1)
    bl_info = re.search(r'"version": \(([^)]*)\)', (ADDON / "__init__.py").read_text()).group(1)
    if ".".join(p.strip() for p in bl_info.split(",")) != cmake:
        raise SystemExit(f"addon_zips: bl_info's version ({bl_info}) differs from the project's {cmake}")
    return cmake


def write_zip(path, entries):
    """entries: (archive name, bytes) pairs; deterministic order and timestamps."""
    partial = path.with_suffix(".part")
    with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in entries:
            info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
            info.external_attr = 0o100644 << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
    partial.replace(path)
    print(f"addon_zips: {path.relative_to(ROOT) if path.is_relative_to(ROOT) else path} "
          f"({path.stat().st_size / 1e6:.1f} MB)")


def addon_files():
    return [(f.name, f.read_bytes()) for f in sorted(ADDON.glob("*.py"))]


def wheel_of(wheels_dir, ver, platform, python):
    path = wheels_dir / f"surfsynth-{ver}-{platform.wheel_tags(python)}.whl"
    if not path.is_file():
        raise SystemExit(f"addon_zips: {path} is missing (scripts/package/build_wheels.py builds it)")
    return path


def manifest_for(platform, wheel_names, ver):
    text = (ADDON / "blender_manifest.toml").read_text()
    text = re.sub(r'(?m)^version = ".*"$', f'version = "{ver}"', text)
    text = re.sub(r'(?m)^platforms = \[.*\]$', f'platforms = ["{platform.name}"]', text)
    wheels = ", ".join(f'"./wheels/{n}"' for n in wheel_names)
    return re.sub(r'(?m)^wheels = \[.*\]$', f"wheels = [{wheels}]", text)


def extension(dist, wheels_dir, ver, platform):
    wheels = [wheel_of(wheels_dir, ver, platform, py) for py in platforms.PYTHONS]
    entries = [("blender_manifest.toml", manifest_for(platform, [w.name for w in wheels], ver).encode())]
    entries += addon_files()
    entries += [(f"wheels/{w.name}", w.read_bytes()) for w in wheels]
    write_zip(dist / f"surfsynth-{ver}-{platform.name}.zip", entries)


def legacy(dist, wheels_dir, ver, built):
    """The add-on without a manifest (Blender 4.2+ would take the zip for an extension without its
    wheels); the core package from the first wheel, the native modules of every wheel whose suffix
    no other platform shares (macOS's two architectures share theirs, so macOS is left out)."""
    entries = [(f"surfsynth/{name}", data) for name, data in addon_files()]
    package, modules = {}, {}
    for platform in built:
        if platform.system == "macos":
            continue
        for python in platforms.PYTHONS:
            with zipfile.ZipFile(wheel_of(wheels_dir, ver, platform, python)) as wheel:
                for name in wheel.namelist():
                    if name.startswith("surfsynth/") and name.endswith(".py"):
                        package[name.split("/", 1)[1]] = wheel.read(name)
                    elif name.startswith("surfsynth/_core"):
                        modules[name.split("/", 1)[1]] = wheel.read(name)
    if not modules:
        print("addon_zips: no legacy zip: it carries the linux-x64 and windows-x64 cores, and neither was built")
        return
    entries += [(f"surfsynth/native/{n}", d) for n, d in sorted({**package, **modules}.items())]
    write_zip(dist / f"surfsynth-legacy-{ver}.zip", entries)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dist")
    parser.add_argument("--platforms", default=",".join(p.name for p in platforms.PLATFORMS))
    args = parser.parse_args()
    dist = pathlib.Path(args.dist).resolve()
    wheels_dir = dist / "wheels"
    ver = version()
    built = [platforms.by_name(n) for n in args.platforms.split(",")]
    for old in dist.glob("surfsynth-*.zip"):
        old.unlink()
    for platform in built:
        extension(dist, wheels_dir, ver, platform)
    legacy(dist, wheels_dir, ver, built)


if __name__ == "__main__":
    main()

#!/usr/bin/env bash
# Builds the native core with the project's own CMake build and packages the Blender add-on twice:
#   dist/surfsynth-legacy-<ver>.zip  legacy add-on (Blender 3.4 - 4.1: Preferences > Add-ons > Install),
#                                    the built package vendored in surfsynth/native/
#   dist/surfsynth-<ver>.zip         extension (Blender 4.2+: Get Extensions > Install from Disk),
#                                    the core as wheels/surfsynth-<ver>-cp311-cp311-manylinux_*.whl
# Usage: scripts/package.sh          (build dir: build/, override with SURFSYNTH_BUILD_DIR)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${SURFSYNTH_BUILD_DIR:-$ROOT/build}
DIST=$ROOT/dist
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH

if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=/usr/bin/python3.11
fi
cmake --build "$BUILD" --target _core -j "$(nproc)"

/usr/bin/python3 - "$ROOT" "$BUILD/python/surfsynth" "$DIST" <<'PY'
"""Stages and zips both packages; writes the wheel (zip + dist-info, PEP 427) by hand."""
import base64, glob, hashlib, os, re, shutil, subprocess, sys, zipfile

root, package_dir, dist = sys.argv[1:]
addon_dir = os.path.join(root, "addon", "surfsynth")
native = glob.glob(os.path.join(package_dir, "_core.cpython-*.so"))
if len(native) != 1:
    sys.exit(f"package: expected one native module in {package_dir}, found {native}")
native = native[0]
abi = re.search(r"cpython-(\d)(\d+)-", native)
python_tag = f"cp{abi.group(1)}{abi.group(2)}"

version = re.search(r'project\(surfsynth VERSION ([0-9.]+)', open(os.path.join(root, "CMakeLists.txt")).read()).group(1)
bl_version = re.search(r'"version": \(([^)]*)\)', open(os.path.join(addon_dir, "__init__.py")).read()).group(1)
if ".".join(p.strip() for p in bl_version.split(",")) != version:
    sys.exit(f"package: bl_info version ({bl_version}) differs from the project version {version}")

# The wheel's platform tag names the oldest glibc that can run the module: the newest GLIBC symbol it
# needs, raised to the glibc that distributions shipped with the libstdc++ its GLIBCXX symbols need
# (as auditwheel's manylinux policies pair them).
symbols = subprocess.run(["objdump", "-T", native], check=True, capture_output=True, text=True).stdout
glibc = max((tuple(map(int, v.split("."))) for v in re.findall(r"GLIBC_([0-9.]+)", symbols)), default=(2, 17))
glibcxx = max((int(v) for v in re.findall(r"GLIBCXX_3\.4\.([0-9]+)", symbols)), default=0)
GLIBC_FOR_GLIBCXX = {26: (2, 28), 28: (2, 31), 29: (2, 34), 30: (2, 35), 32: (2, 39)}
glibc = max([glibc] + [g for v, g in GLIBC_FOR_GLIBCXX.items() if v <= glibcxx])
platform_tag = f"manylinux_{glibc[0]}_{glibc[1]}_x86_64"
wheel_name = f"surfsynth-{version}-{python_tag}-{python_tag}-{platform_tag}.whl"


def addon_files():
    return [f for f in sorted(os.listdir(addon_dir)) if f.endswith(".py")]


def core_files():
    return sorted(glob.glob(os.path.join(package_dir, "*.py"))) + [native]


def write_zip(path, entries):
    """entries: (archive name, file path) pairs; deterministic order and timestamps."""
    if os.path.exists(path):
        os.remove(path)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name, source in entries:
            info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
            info.external_attr = (os.stat(source).st_mode & 0o777 | 0o100000) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            with open(source, "rb") as f:
                z.writestr(info, f.read())


def tbb_library():
    """The libtbb.so.12 the module links, shipped in the wheel for Blenders that bundle an older TBB
    (4.2 ships libtbb.so.2); core_loader.py loads it only when the process has no libtbb.so.12."""
    out = subprocess.run(["ldd", native], check=True, capture_output=True, text=True).stdout
    match = re.search(r"libtbb\.so\.12 => (\S+)", out)
    return os.path.realpath(match.group(1)) if match else None


os.makedirs(dist, exist_ok=True)
for old in glob.glob(os.path.join(dist, "surfsynth-*.whl")):  # a wheel of an earlier build or tag
    os.remove(old)
stage = os.path.join(dist, "stage")
shutil.rmtree(stage, ignore_errors=True)

# Legacy add-on: surfsynth/<add-on files> + surfsynth/native/<built package>; no manifest, or
# Blender 4.2+ would take the zip for an extension without its wheel.
legacy = [(f"surfsynth/{f}", os.path.join(addon_dir, f)) for f in addon_files()]
legacy += [(f"surfsynth/native/{os.path.basename(f)}", f) for f in core_files()]
legacy_zip = os.path.join(dist, f"surfsynth-legacy-{version}.zip")
write_zip(legacy_zip, legacy)

# Wheel: the package, the TBB runtime and the dist-info with a RECORD of hashes.
dist_info = f"surfsynth-{version}.dist-info"
entries = [(f"surfsynth/{os.path.basename(f)}", f) for f in core_files()]
tbb = tbb_library()
if tbb:
    entries.append(("surfsynth/libs/libtbb.so.12", tbb))
meta_dir = os.path.join(stage, dist_info)
os.makedirs(meta_dir)
with open(os.path.join(meta_dir, "METADATA"), "w") as f:
    f.write(f"Metadata-Version: 2.1\nName: surfsynth\nVersion: {version}\n"
            "Summary: Isotropic texture synthesis on subdivision surfaces from one sample image\n"
            "Requires-Python: ==3.11.*\nRequires-Dist: numpy\n")
with open(os.path.join(meta_dir, "WHEEL"), "w") as f:
    f.write(f"Wheel-Version: 1.0\nGenerator: surfsynth scripts/package.sh\nRoot-Is-Purelib: false\n"
            f"Tag: {python_tag}-{python_tag}-{platform_tag}\n")
with open(os.path.join(meta_dir, "top_level.txt"), "w") as f:
    f.write("surfsynth\n")
entries += [(f"{dist_info}/{n}", os.path.join(meta_dir, n)) for n in ("METADATA", "WHEEL", "top_level.txt")]
record = []
for name, source in entries:
    data = open(source, "rb").read()
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    record.append(f"{name},sha256={digest},{len(data)}")
record.append(f"{dist_info}/RECORD,,")
with open(os.path.join(meta_dir, "RECORD"), "w") as f:
    f.write("\n".join(record) + "\n")
entries.append((f"{dist_info}/RECORD", os.path.join(meta_dir, "RECORD")))
wheel_path = os.path.join(stage, wheel_name)
write_zip(wheel_path, entries)

# Extension: manifest, add-on files and wheels/ at the zip's root (what `blender --command extension
# build` makes); the manifest's version and wheel name are written from the build.
manifest = open(os.path.join(addon_dir, "blender_manifest.toml")).read()
manifest = re.sub(r'(?m)^version = ".*"$', f'version = "{version}"', manifest)
manifest = re.sub(r'(?m)^wheels = \[.*\]$', f'wheels = ["./wheels/{wheel_name}"]', manifest)
manifest_path = os.path.join(stage, "blender_manifest.toml")
with open(manifest_path, "w") as f:
    f.write(manifest)
extension = [("blender_manifest.toml", manifest_path)]
extension += [(f, os.path.join(addon_dir, f)) for f in addon_files()]
extension.append((f"wheels/{wheel_name}", wheel_path))
extension_zip = os.path.join(dist, f"surfsynth-{version}.zip")
write_zip(extension_zip, extension)
shutil.copy(wheel_path, os.path.join(dist, wheel_name))

for path in (legacy_zip, extension_zip, os.path.join(dist, wheel_name)):
    print(f"package: {os.path.relpath(path, root)} ({os.path.getsize(path) / 1e6:.1f} MB)")
PY

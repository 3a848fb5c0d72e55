"""The packages scripts/package.sh wrote to dist/: every wheel's tags, and how each native module
links (it must stand alone on its platform); the Linux wheels imported and run here; the extension
zips' manifests. Run by scripts/test.sh after packaging (SURFSYNTH_DIST, SURFSYNTH_PLATFORMS)."""
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tomllib
import zipfile

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "scripts" / "package"))
import binary_formats  # noqa: E402
import platforms  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIST = pathlib.Path(os.environ.get("SURFSYNTH_DIST", ROOT / "dist"))
BUILT = [platforms.by_name(n) for n in os.environ.get(
    "SURFSYNTH_PLATFORMS", ",".join(p.name for p in platforms.PLATFORMS)).split(",")]
VERSION = re.search(r"project\(surfsynth VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text()).group(1)
CASES = [(p, py) for p in BUILT for py in platforms.PYTHONS]
IDS = [f"{p.name}-cp{py.replace('.', '')}" for p, py in CASES]

# DLLs every Windows 10/11 has in System32 (the UCRT's API sets included); nothing else may be imported.
WINDOWS_SYSTEM_DLLS = re.compile(r"(kernel32|advapi32|user32|ntdll|bcrypt|ws2_32|shell32|ole32|ucrtbase|"
                                 r"api-ms-win-(crt|core)-[a-z0-9-]+)\.dll", re.I)


def wheel_path(platform, python):
    return DIST / "wheels" / f"surfsynth-{VERSION}-{platform.wheel_tags(python)}.whl"


def native_module(platform, python):
    with zipfile.ZipFile(wheel_path(platform, python)) as wheel:
        name = f"surfsynth/_core{platform.extension_suffix(python)}"
        assert name in wheel.namelist(), f"{wheel_path(platform, python).name} has no {name}"
        return wheel.read(name)


@pytest.mark.parametrize("platform,python", CASES, ids=IDS)
def test_wheel_has_its_tags_and_the_whole_package(platform, python):
    path = wheel_path(platform, python)
    assert path.is_file(), f"{path} was not built"
    with zipfile.ZipFile(path) as wheel:
        names = wheel.namelist()
        info = wheel.read(f"surfsynth-{VERSION}.dist-info/WHEEL").decode()
    assert f"Tag: {platform.wheel_tags(python)}" in info
    assert "Root-Is-Purelib: false" in info
    for module in ("__init__.py", "synthesis.py", "limits.py"):
        assert f"surfsynth/{module}" in names
    assert not [n for n in names if n.endswith((".dll", ".dylib")) or ".so." in n], "the module must stand alone"


@pytest.mark.parametrize("python", platforms.PYTHONS)
def test_linux_wheel_is_manylinux_2_28(python):
    platform = platforms.by_name("linux-x64")
    if platform not in BUILT:
        pytest.skip("linux-x64 not built")
    auditwheel = shutil.which("auditwheel", path=os.path.dirname(sys.executable)) or shutil.which("auditwheel")
    assert auditwheel, "auditwheel is installed by scripts/package.sh's build environment"
    out = subprocess.run([auditwheel, "show", str(wheel_path(platform, python))], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    text = " ".join(out.stdout.split())
    # auditwheel names the most compatible tag the wheel meets: manylinux_2_28 or an older glibc's.
    found = re.search(r'consistent with the following platform tag: "manylinux_(\d+)_(\d+)_x86_64"', text)
    assert found and (int(found.group(1)), int(found.group(2))) <= (2, 28), text
    dynamic = subprocess.run(["objdump", "-p", "-"], input=native_module(platform, python), capture_output=True)
    needed = re.findall(r"NEEDED\s+(\S+)", dynamic.stdout.decode()) if dynamic.returncode == 0 else None
    if needed is not None:
        assert set(needed) <= {"libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", "librt.so.1",
                               "ld-linux-x86-64.so.2"}, needed


@pytest.mark.parametrize("python", platforms.PYTHONS)
def test_windows_module_imports_only_python_and_system_dlls(python):
    platform = platforms.by_name("windows-x64")
    if platform not in BUILT:
        pytest.skip("windows-x64 not built")
    imports = binary_formats.pe_imports(native_module(platform, python))
    python_dll = f"python{python.replace('.', '')}.dll"
    assert python_dll in [i.lower() for i in imports], imports
    others = [i for i in imports if i.lower() != python_dll and not WINDOWS_SYSTEM_DLLS.fullmatch(i)]
    assert others == [], f"imports beyond {python_dll} and system DLLs: {others}"


@pytest.mark.parametrize("platform", [p for p in platforms.PLATFORMS if p.system == "macos"], ids=lambda p: p.name)
@pytest.mark.parametrize("python", platforms.PYTHONS)
def test_macos_module_links_only_the_system_and_finds_python_at_load_time(platform, python):
    if platform not in BUILT:
        pytest.skip(f"{platform.name} not built")
    binary = binary_formats.macho(native_module(platform, python))
    assert binary.cpu == ("arm64" if platform.name == "macos-arm64" else "x86_64")
    assert binary.file_type in (6, 8), "a dylib or bundle"
    assert binary.dylibs and all(d.startswith(("/usr/lib/", "/System/Library/")) for d in binary.dylibs), binary.dylibs
    assert not [d for d in binary.dylibs if "python" in d.lower()]
    assert binary.rpaths == []
    assert binary.install_name is None or binary.install_name.startswith("@rpath/"), binary.install_name
    python_symbols = {s: o for s, o in binary.binds.items() if s.startswith(("_Py", "__Py"))}
    assert len(python_symbols) > 50, "the module uses Python's C API"
    assert {s for s in binary.undefined if s.startswith(("_Py", "__Py"))} <= set(python_symbols)
    bound_elsewhere = [s for s, o in python_symbols.items() if o != binary_formats.FLAT_LOOKUP]
    assert bound_elsewhere == [], f"Python symbols bound to a library instead of the loading process: {bound_elsewhere[:5]}"
    if platform.name == "macos-arm64":
        assert binary.signature_flags is not None, "arm64 code must be signed"
        assert binary.signature_flags & binary_formats.CS_ADHOC, "an ad-hoc signature"


def _interpreters():
    found = {"3.11": "/usr/bin/python3.11"}
    pyenvs = [pathlib.Path.home() / ".pyenv", pathlib.Path("/root/.pyenv")]
    for candidate in [shutil.which("python3.13")] + sorted(p for r in pyenvs for p in r.glob("versions/3.13*/bin/python3.13")):
        if candidate and subprocess.run([str(candidate), "-c", "import venv"], capture_output=True).returncode == 0:
            found["3.13"] = str(candidate)
            break
    return found


@pytest.mark.parametrize("python", platforms.PYTHONS)
def test_linux_wheel_installs_and_synthesizes(python, tmp_path):
    platform = platforms.by_name("linux-x64")
    if platform not in BUILT:
        pytest.skip("linux-x64 not built")
    interpreter = _interpreters().get(python)
    if interpreter is None:
        pytest.skip(f"no CPython {python} on this machine to load the cp{python.replace('.', '')} wheel")
    target = tmp_path / "site"
    subprocess.run([interpreter, "-m", "pip", "install", "--quiet", "--no-deps", "--no-index", "--target",
                    str(target), str(wheel_path(platform, python))], check=True)
    numpy = subprocess.run([interpreter, "-c", "import numpy"], capture_output=True).returncode == 0
    if not numpy:
        subprocess.run([interpreter, "-m", "pip", "install", "--quiet", "--target", str(target), "numpy"], check=True)
    script = ("import numpy as np, surfsynth; s = (np.random.default_rng(0).random((32, 32, 3)) * 255).astype(np.uint8);"
              "r = surfsynth.synthesize_plane(s, size=24, levels=2, seed=1); print(surfsynth.__file__, np.asarray(r.face_colors).shape)")
    out = subprocess.run([interpreter, "-c", script], capture_output=True, text=True, cwd=tmp_path,
                         env={**os.environ, "PYTHONPATH": str(target)})
    assert out.returncode == 0, out.stderr
    assert str(target) in out.stdout


@pytest.mark.parametrize("platform", BUILT, ids=lambda p: p.name)
def test_extension_zip_per_platform_carries_both_wheels(platform):
    path = DIST / f"surfsynth-{VERSION}-{platform.name}.zip"
    assert path.is_file(), f"{path} was not written"
    with zipfile.ZipFile(path) as z:
        manifest = tomllib.loads(z.read("blender_manifest.toml").decode())
        names = set(z.namelist())
    assert manifest["version"] == VERSION
    assert manifest["platforms"] == [platform.name]
    expected = sorted(f"./wheels/{wheel_path(platform, py).name}" for py in platforms.PYTHONS)
    assert sorted(manifest["wheels"]) == expected
    for wheel in expected:
        assert wheel[2:] in names
    assert {"__init__.py", "core_loader.py", "operators.py"} <= names


def test_legacy_zip_is_written():
    path = DIST / f"surfsynth-legacy-{VERSION}.zip"
    assert path.is_file()
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
    assert "surfsynth/__init__.py" in names and "blender_manifest.toml" not in [n.split("/")[-1] for n in names]
    assert [n for n in names if n.startswith("surfsynth/native/_core")]

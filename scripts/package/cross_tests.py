"""Cross-builds the C++ test suite for a platform and runs it where this host can.

linux-x64 (glibc 2.28, Zig's libc++) runs natively; windows-x64 runs under Wine (Debian's wine64);
the macOS suites can only be built here, and say so. The suite includes Fingerprints.*, which checks
tests/data/fingerprints.txt: the outputs of every platform that runs equal the native build's bit for bit.

Usage: python cross_tests.py PLATFORM [--build-only]    (prints the suite's summary; exit 1 on failure)
"""
import argparse
import os
import pathlib
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cross_deps  # noqa: E402
import platforms  # noqa: E402
import sources  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def build_suite(platform):
    prefix = cross_deps.ensure(platform, with_gtest=True)
    build_dir = cross_deps.checkout_build_dir(platform, "tests")
    args = ["cmake", "-S", str(ROOT), "-B", str(build_dir), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
            "-DSURFSYNTH_BUILD_PYTHON=OFF", "-DSURFSYNTH_BUILD_TESTS=ON", *cross_deps.toolchain_args(platform)]
    defines, env = cross_deps.compiler_cache()
    args += [f"-D{k}={v}" for k, v in defines.items()]
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL, env=env)
    subprocess.run(["cmake", "--build", str(build_dir), "--target", "surfsynth_tests", "-j", str(os.cpu_count() or 2)],
                   check=True, env=env)
    suffix = ".exe" if platform.system == "windows" else ""
    return build_dir / "tests" / f"surfsynth_tests{suffix}"


def runner(platform):
    """The command prefix that runs the platform's executables here, or None."""
    if platform.system == "linux":
        return []
    if platform.system == "windows":
        wine = shutil.which("wine") or shutil.which("wine64")
        if wine is None:
            raise SystemExit("cross_tests: no wine here (Debian: apt-get install wine wine64)")
        return [wine]
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("platform", choices=[p.name for p in platforms.PLATFORMS])
    parser.add_argument("--build-only", action="store_true")
    args = parser.parse_args()
    platform = platforms.by_name(args.platform)
    suite = build_suite(platform)
    command = runner(platform)
    if args.build_only or command is None:
        why = "" if args.build_only else " (no way to run macOS code on this Linux host)"
        print(f"cross_tests: {platform.name}: built {suite}, not run{why}")
        return
    env = dict(os.environ)
    if platform.system == "windows":
        env.setdefault("WINEPREFIX", str(sources.CACHE / "wine"))
        env.setdefault("WINEDEBUG", "-all")
    result = subprocess.run(command + [str(suite), "--gtest_brief=1"], env=env, cwd=ROOT)
    print(f"cross_tests: {platform.name}: the C++ suite {'passed' if result.returncode == 0 else 'FAILED'}")
    sys.exit(0 if result.returncode == 0 else 1)


if __name__ == "__main__":
    main()

"""The core's layout and README.md's file table agree (docs/file_table.py makes the table)."""
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_readme_file_table_is_current_and_no_folder_is_over_twelve_files():
    run = subprocess.run([sys.executable, str(ROOT / "docs" / "file_table.py"), "--check"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr

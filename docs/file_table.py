"""README.md's table of the core's files, made from the folders and each header's first sentence.

    /usr/bin/python3 docs/file_table.py          # rewrites the table in README.md
    /usr/bin/python3 docs/file_table.py --check  # exit 1 when README.md's table is stale

The folders are the stages of the data flow, in its order; a folder missing here, or one holding more
than MAX_FILES_PER_FOLDER files, is an error, so the layout cannot drift from the table.
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
INCLUDE = ROOT / "core" / "include" / "surfsynth"
SOURCES = ROOT / "core" / "src"
README = ROOT / "README.md"
BEGIN = "<!-- file table: made by docs/file_table.py -->"
END = "<!-- end of file table -->"
MAX_FILES_PER_FOLDER = 12  # in each directory, include/ and src/ alike

# (folder, the stage it holds), in the order the data flows
STAGES = (
    ("base", "what every stage reads: limits and defaults, errors, progress, platform-equal arithmetic"),
    ("mesh", "mesh in: validation, repair, the OpenMesh type, size and quality figures"),
    ("remesh", "remeshing into the 2-colourable base G0 (§4.2), feature lines kept"),
    ("hierarchy", "the hierarchy both sides share, butterfly subdivision (§4.3), convolution and "
                  "pyramids written once for the analysis grid and the surface (§4.1-4.7)"),
    ("image", "the sample in: the valid sample on two triangular grids (§4.6), PNG rows"),
    ("synthesis", "coarse-to-fine synthesis (§5): neighbourhoods, count penalty, exact samplers and search"),
    ("synthesis/coherent", "the coherent search (beyond the paper): k-coherence sets, copies along the "
                           "surface, the sample read through them"),
    ("bake", "output: the synthesized surface baked onto the UV map"),
)


def first_sentence(header):
    """The header's leading comment up to its first top-level "." or ":" (parentheses skipped)."""
    lines = []
    for line in header.read_text(encoding="utf-8").splitlines():
        if not line.startswith("//"):
            if lines:
                break
            continue  # #pragma once before the comment
        lines.append(line[2:].strip())
    text = " ".join(lines)
    depth = 0
    for i, ch in enumerate(text):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if depth == 0 and ch in ".:" and (i + 1 == len(text) or text[i + 1] == " "):
            return text[:i]
    return text


def table():
    folders = {str(p.parent.relative_to(INCLUDE)) for p in INCLUDE.rglob("*.hpp")}
    folders |= {str(p.parent.relative_to(SOURCES)) for p in SOURCES.rglob("*.cpp")}
    unknown = folders - {name for name, _ in STAGES}
    if unknown:
        raise SystemExit(f"docs/file_table.py: folders {sorted(unknown)} have no stage in STAGES")
    rows = ["| folder (`core/include/surfsynth/`, `core/src/`) | header | what it is |", "|---|---|---|"]
    for folder, stage in STAGES:
        headers = sorted((INCLUDE / folder).glob("*.hpp"))
        for directory, files in ((INCLUDE, headers), (SOURCES, list((SOURCES / folder).glob("*.cpp")))):
            if len(files) > MAX_FILES_PER_FOLDER:
                raise SystemExit(f"docs/file_table.py: {directory / folder} holds {len(files)} files, "
                                 f"more than {MAX_FILES_PER_FOLDER}: split the stage")
        rows.append(f"| **`{folder}/`** | | {stage} |")
        rows += [f"| | `{h.name}` | {first_sentence(h)} |" for h in headers]
    return "\n".join(rows)


def with_table(readme_text):
    pattern = re.compile(re.escape(BEGIN) + ".*?" + re.escape(END), re.S)
    if not pattern.search(readme_text):
        raise SystemExit(f"README.md has no '{BEGIN}' ... '{END}' block")
    return pattern.sub(lambda _: f"{BEGIN}\n{table()}\n{END}", readme_text)


def main(argv):
    text = README.read_text(encoding="utf-8")
    new = with_table(text)
    if "--check" in argv:
        if new != text:
            print("README.md's file table is stale: run /usr/bin/python3 docs/file_table.py")
            return 1
        return 0
    README.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

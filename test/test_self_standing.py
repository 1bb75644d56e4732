"""The repository stands on its own: no tracked file names a folder outside it, and nothing
the project wrote into it records the machine it was built on.

A user's clone has nothing beside it; a path to a sibling folder of the repository, the work
tree the code was written in, or a home directory only works on the machine that wrote it.
Binary files are searched too, in UTF-8 and in the UTF-32 numpy uses for the header string of
a table file, so a table or a bag that recorded a build path is caught as well.
"""
from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

#: Absolute paths of build machines and developer homes, and the old environment variable that
#: pointed the code at a folder beside the repository.
OUTSIDE = re.compile(r"(?<![\w.])(?:/work/|/home/|/root/|/Users/)\w|FLUTTER_ROS_SHARED")
#: A relative path that climbs with ``..``.
CLIMB = re.compile(r"(?<![\w.])((?:\.\./)+)([\w.-]+)")


def tracked_files() -> list[Path]:
    out = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True)
    return [REPO / name for name in out.stdout.decode().split("\0") if name]


def _escapes(file: Path, ups: int) -> bool:
    """Does a path with ``ups`` leading ``../`` leave the repository, read from the file's own
    folder and from the repository root (docs name paths both ways)?"""
    depth = len(file.relative_to(REPO).parts) - 1
    return ups > depth or ups > 0 and depth == 0


def test_the_repository_is_a_git_checkout():
    files = tracked_files()
    assert len(files) > 100 and (REPO / "package.xml") in files


@pytest.mark.parametrize("encoding", ["utf-8", "utf-32-le"])
def test_no_tracked_file_names_a_path_outside_the_repository(encoding):
    offenders = []
    for file in tracked_files():
        if file == Path(__file__).resolve() or not file.is_file():
            continue
        data = file.read_bytes()
        # UTF-32 strings inside a binary (an npz member) start at any byte offset
        offsets = range(4) if encoding == "utf-32-le" else range(1)
        text = "\n".join(data[o:].decode(encoding, errors="ignore") for o in offsets)
        for match in OUTSIDE.finditer(text):
            offenders.append(f"{file.relative_to(REPO)}: {text[match.start():match.end() + 40]!r}")
        if encoding == "utf-8":
            # a relative symlink target (the venv's command links) is not a path to read
            text = "\n".join(line for line in text.splitlines() if "ln -s" not in line)
            for match in CLIMB.finditer(text):
                if _escapes(file, match.group(1).count("../")):
                    offenders.append(f"{file.relative_to(REPO)}: {match.group(0)!r}")
    assert not offenders, "paths outside the repository:\n" + "\n".join(offenders[:40])


def test_the_checker_finds_what_it_looks_for(tmp_path):
    """The two patterns catch what they are for (the test above cannot pass by matching
    nothing), in both encodings."""
    for text in ["/work/main/config/wings/a.yaml", "FLUTTER_ROS_SHARED=/x",
                 "/home/someone/wing.yaml", "/root/shared/x"]:
        assert OUTSIDE.search(text), text
        packed = text.encode("utf-32-le").decode("utf-32-le", errors="ignore")
        assert OUTSIDE.search(packed), text
    assert not OUTSIDE.search("config/wings/a.yaml and share/flutter_ros/config")
    sibling = "read " + "../" + "sibling/benchmarks/x.bdf"     # spelt so that this file names none
    ups = [m.group(1).count("../") for m in CLIMB.finditer(sibling)]
    assert ups == [1] and _escapes(REPO / "README.md", 1)
    # a doc one level down naming ../config stays inside; two levels up does not
    assert not _escapes(REPO / "docs" / "x.md", 1)
    assert _escapes(REPO / "docs" / "x.md", 2)


def test_bench_imports_nothing_from_the_tests():
    """bench/ scripts run without the test tree (an installed package has none)."""
    offenders = []
    for script in sorted((REPO / "bench").glob("*.py")):
        text = script.read_text()
        if re.search(r"""["']test["']|/ ?"test"|\btest/|^\s*(from|import) (reference|conftest|"""
                     r"""reference_data|air_data_source)\b""", text, re.M):
            offenders.append(script.name)
    assert not offenders


def test_the_bundled_table_names_its_wing_by_file_name_and_hash():
    """The header names the wing by file name and content hash, never by the path of the
    machine that built it; and the hash named is the shipped wing file's."""
    from solver_core.resources import config_path
    from solver_core.tables import load_table
    from solver_core.wing import load_wing
    from flutter_ros.make_flights import DEFAULT_TABLE

    table = load_table(DEFAULT_TABLE)
    source = table.metadata["structure_source"]
    assert source.startswith("ha145_aluminium.yaml "), source
    assert os.sep + "config" not in source
    wing = load_wing(config_path("wings", "ha145_aluminium.yaml"))
    assert table.wing_hash == wing.content_hash
    assert f"content {wing.content_hash[:16]}" in source

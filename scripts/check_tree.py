#!/usr/bin/env python3
"""Checks the repository's structural rules (docs/architecture.md); exit code 1 on a violation.

  1. The include rule: a header under include/flatquad/<room>/ includes only the rooms its room
     may include (ROOMS below; a room's detail/ folder belongs to the room).
  2. Deprecated forwarding headers are not included by anything in the repository.
  3. No header is 600 lines or longer.
  4. Every ERRATA citation names an item of docs/errata.md (1..N) or a section (1..3), every
     file that cites one points at docs/errata.md, and every test docs/errata.md names exists.
  5. Nothing refers to a file outside the repository.

Run from anywhere: scripts/check_tree.py [repository root]. CTest runs it (test repository_rules).
"""
import pathlib
import re
import subprocess
import sys

# room -> the rooms its headers may include (besides itself)
ROOMS = {
    "core": set(),
    "detail": {"core"},  # library-wide internals (autodiff)
    "spline": {"core"},
    "flatness": {"core"},
    "model": {"core", "flatness"},
    "trajectory": {"core", "spline", "flatness"},
    "geometry": {"core", "detail"},
    "nlp": {"core"},
    "solvers": {"core", "nlp"},
    "planning": {"core", "detail", "spline", "flatness", "model", "trajectory", "geometry",
                 "nlp", "solvers"},
    "control": {"core", "detail", "spline", "flatness", "model", "trajectory"},
    "simulation": {"core", "detail", "spline", "flatness", "model", "trajectory", "geometry",
                   "control"},
}
MAX_HEADER_LINES = 600
FORWARDING_MARK = "Deprecated forwarding header"
FORWARDING_TEST = "tests/repository/test_forwarding_headers.cpp"  # the one file that uses them
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]flatquad/([^">]+)[">]', re.M)
# (spelled in pieces so that the pattern does not match this file's own text)
OUTSIDE = re.compile(r"\.\./shared|" + "shared" + r"/paper|" + "ERRATA" + r"\.md|/work/")
CITATION = re.compile(
    r"ERRATA(?:'s)?(?P<what>(?:\s+(?:items?|sections?))?\s+[0-9][0-9, \-and]*)?")


def tracked_files(root):
    """The repository's files: git's list (tracked and untracked, not ignored), or outside a
    checkout every file but the build and output folders."""
    try:
        out = subprocess.run(["git", "-C", str(root), "ls-files", "-co", "--exclude-standard"],
                             capture_output=True, text=True, check=True).stdout.split("\n")
        return [root / f for f in out if f and (root / f).is_file()]
    except (OSError, subprocess.CalledProcessError):
        skip = {"build", "out", ".git", "__pycache__"}
        return [p for p in root.rglob("*")
                if p.is_file() and not skip.intersection(p.relative_to(root).parts)]


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parents[1])
    root = root.resolve()
    errors = []
    files = tracked_files(root)
    include_dir = root / "include" / "flatquad"

    def text_of(path):
        try:
            return path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            return None

    forwarding = set()
    for path in files:
        if path.suffix == ".hpp" and include_dir in path.parents:
            text = text_of(path) or ""
            if FORWARDING_MARK in text.split("\n", 1)[0]:
                forwarding.add(path.relative_to(include_dir).as_posix())

    for path in files:
        rel = path.relative_to(root).as_posix()
        text = text_of(path)
        if text is None:
            continue
        is_code = path.suffix in (".hpp", ".cpp", ".h", ".py", ".sh", ".txt", ".cmake", ".in")
        # 1-3: headers and includes
        if path.suffix in (".hpp", ".cpp") and rel not in ("include/flatquad/flatquad.hpp",):
            own = path.relative_to(include_dir).as_posix() if include_dir in path.parents else None
            if own in forwarding:
                continue
            room = own.split("/")[0] if own and "/" in own else None
            for m in INCLUDE.finditer(text):
                target = m.group(1)
                line = text.count("\n", 0, m.start()) + 1
                if target in forwarding and rel != FORWARDING_TEST:
                    errors.append(f"{rel}:{line}: includes the deprecated forwarding header "
                                  f"flatquad/{target}; include its new path")
                target_room = target.split("/")[0]
                if room and target_room != room and target_room not in ROOMS.get(room, set()):
                    errors.append(f"{rel}:{line}: {room}/ may not include {target_room}/ "
                                  f"(flatquad/{target}; docs/architecture.md)")
            if own and path.suffix == ".hpp":
                lines = text.count("\n")
                if lines >= MAX_HEADER_LINES:
                    errors.append(f"{rel}: {lines} lines; headers stay under {MAX_HEADER_LINES}")
        # 4: errata citations
        if rel != "docs/errata.md" and rel != "scripts/check_tree.py" and (
                is_code or path.suffix in (".md", ".yaml")):
            cited = False
            for m in CITATION.finditer(text):
                cited = True
                what = m.group("what") or ""
                line = text.count("\n", 0, m.start()) + 1
                numbers = [int(n) for n in re.findall(r"[0-9]+", what)]
                section = "section" in what
                limit = 3 if section else errata_items(root)
                for n in numbers:
                    if not 1 <= n <= limit:
                        errors.append(f"{rel}:{line}: ERRATA {'section' if section else 'item'} "
                                      f"{n} does not exist in docs/errata.md")
            if cited and "errata.md" not in text:
                errors.append(f"{rel}: cites ERRATA but does not say where it lives "
                              f"(a line pointing at docs/errata.md)")
        # 5: references outside the repository
        if rel != "scripts/check_tree.py":
            for m in OUTSIDE.finditer(text):
                line = text.count("\n", 0, m.start()) + 1
                errors.append(f"{rel}:{line}: refers to '{m.group(0)}', outside the repository")

    # 4b: the tests docs/errata.md names exist
    test_sources = "\n".join(text_of(p) or "" for p in files
                             if p.suffix == ".cpp" and (root / "tests") in p.parents)
    errata = (root / "docs" / "errata.md").read_text(encoding="utf-8")
    for suite, name in sorted(set(re.findall(r"`([A-Z][A-Za-z0-9]*)\.([A-Z][A-Za-z0-9]*)`", errata))):
        if not re.search(r"TEST(?:_F|_P)?\(\s*" + suite + r"\s*,\s*" + name + r"\s*\)", test_sources):
            errors.append(f"docs/errata.md: names the test {suite}.{name}, which does not exist")

    for e in errors:
        print(e)
    print(f"check_tree: {len(files)} files, {len(errors)} violations")
    return 1 if errors else 0


_items = None


def errata_items(root):
    global _items
    if _items is None:
        text = (root / "docs" / "errata.md").read_text(encoding="utf-8")
        _items = max(int(n) for n in re.findall(r"^\| ([0-9]+) \[[SO]\]", text, re.M))
    return _items


if __name__ == "__main__":
    sys.exit(main())

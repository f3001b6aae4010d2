#!/usr/bin/env python3
"""Checks the repository's text: every relative link of README.md and docs/ resolves in the
clone, and no text file names a machine's own folders (its work or temp directories, home
directories) or the reference folder outside the repository, nor the numbered rounds of work or
issues that history (git) keeps. The test suite runs it (ctest -L docs).

  scripts/check/docs.py            # prints each problem as FILE:LINE: what; exit status 1 if any
"""
import os
import re
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
# a machine's own folders, and the reference folder beside the clone (which a clone lacks)
MACHINE_PATH = re.compile(r"(?<![\w.])(/work/|/tmp/|/home/|/Users/|\.\./shared\b)")
# development history in the text: "session 7", "sessions 2-9", "(issue 3)", "Issue 12"
HISTORY = re.compile(r"\bsessions? \d+|\bissue #?\d+\b", re.IGNORECASE)

# where a machine path or the reference folder is the program's own behaviour, not a link:
# the parity test's default reference location, and the test scripts' scratch files
ALLOWED = {
    "tests/CMakeLists.txt": MACHINE_PATH,
    "tests/envs/model_parity_test.cpp": MACHINE_PATH,
    "scripts/check/docs.py": re.compile(r".*"),
}


def tracked_files():
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
        return [f for f in out.splitlines() if f]
    except (OSError, subprocess.CalledProcessError):
        files = []
        for d, _, names in os.walk(ROOT):
            if "/.git" in d or "/build" in d:
                continue
            files += [os.path.relpath(os.path.join(d, n), ROOT) for n in names]
        return files


def is_text(path):
    return path.endswith((".md", ".cpp", ".h", ".py", ".sh", ".cmake", ".txt", ".yaml", ".yml", ".tex")) or \
        os.path.basename(path) in ("CMakeLists.txt", "run", ".clang-format")


def main():
    problems = []
    for rel in tracked_files():
        path = os.path.join(ROOT, rel)
        # run data (metrics, logs) is what the program wrote, not text of the repository
        if "/runs/" in rel or not is_text(rel) or not os.path.isfile(path):
            continue
        with open(path, encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
        allowed = ALLOWED.get(rel)
        for n, line in enumerate(lines, 1):
            for pattern, what in ((MACHINE_PATH, "a machine's own path or the reference folder outside the clone"),
                                  (HISTORY, "development history (a numbered session or issue)")):
                m = pattern.search(line)
                if m and not (allowed is not None and (allowed is pattern or allowed.pattern == ".*")):
                    problems.append(f"{rel}:{n}: {what}: '{m.group(0)}'")
            if rel.endswith(".md"):
                for target in LINK.findall(line):
                    if re.match(r"^[a-z]+:", target) or target.startswith("#"):
                        continue
                    file_part = target.split("#", 1)[0]
                    if not file_part:
                        continue
                    resolved = os.path.normpath(os.path.join(os.path.dirname(path), file_part))
                    if not os.path.exists(resolved):
                        problems.append(f"{rel}:{n}: link to a file that does not exist: {target}")
    for p in problems:
        print(p)
    print(f"docs: {len(problems)} problem(s)" if problems else "docs: clean")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

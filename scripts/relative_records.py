#!/usr/bin/env python3
"""Rewrites the absolute paths in committed records (summary.json, case.yaml, study.md, logs, tables) so that
they hold nothing of the machine that wrote them (docs/workflow.md, "Paths in records"). pdamp writes relative
paths itself since 2026-12-22; this mends the records written before.

  relative_records.py RECORDED_ROOT FOLDER [--dry-run]     (from the repository's root)

RECORDED_ROOT is where the repository was on the machine that wrote the records (/work/main, say). A path
inside it becomes relative to the folder of the file that names it; any other absolute path under /work,
/tmp, /root or /home (a scratch folder outside the repository) becomes "(outside the repository)/..." with
its first component dropped, which says where it was without claiming to resolve. Prints one line per file
changed.
"""
import os
import re
import sys

PATH = re.compile(r"(/(?:work|tmp|root|home)/[^\s\"'`,():;\]\[{}]+)")


def rewrite(text, folder, root):
    def one(match):
        path = match.group(1)
        if path == root or path.startswith(root + "/"):
            return os.path.relpath(path, folder)
        rest = path.split("/", 2)[2] if path.count("/") >= 2 else path
        return "(outside the repository)/" + rest

    return PATH.sub(one, text)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    dry = "--dry-run" in sys.argv
    if len(args) != 2:
        sys.exit(__doc__)
    recorded_root, top = os.path.normpath(args[0]), args[1]
    for base, _, files in os.walk(top):
        for name in files:
            path = os.path.join(base, name)
            try:
                with open(path, encoding="utf-8") as f:
                    text = f.read()
            except (UnicodeDecodeError, OSError):
                continue  # binary: a plot
            # The folder as it was on the recording machine: the same place relative to the root.
            folder = os.path.join(recorded_root, os.path.relpath(os.path.abspath(base), os.path.abspath(".")))
            new = rewrite(text, folder, recorded_root)
            if new != text:
                print(path)
                if not dry:
                    with open(path, "w", encoding="utf-8") as f:
                        f.write(new)


if __name__ == "__main__":
    main()

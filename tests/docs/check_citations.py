#!/usr/bin/env python3
"""Every citation in the repository resolves inside it.

Checks, over the files git tracks (code, model files, docs, scripts):
  - "docs/NAME.md" and bare "NAME.md" names: the file exists (in docs/ or at the root);
  - "NAME.md §N[.M]": docs/NAME.md has a heading numbered N[.M];
  - nothing points outside the repository ("../shared", "spec/reference.md").
Exit 0 when all resolve; otherwise one line per problem (file:line: citation: rule), exit 1.
"""
import os
import re
import subprocess
import sys

root = sys.argv[1] if len(sys.argv) > 1 else os.getcwd()
listed = subprocess.run(["git", "ls-files"], cwd=root, capture_output=True, text=True)
if listed.returncode == 0:
    files = listed.stdout.split()
else:  # not a git checkout (a source archive): every file but the build folders
    files = [os.path.relpath(os.path.join(d, f), root)
             for d, subdirs, names in os.walk(root)
             if not os.path.relpath(d, root).startswith(("build", ".git", "out"))
             for f in names]
text_ext = (".cpp", ".h", ".xml", ".md", ".txt", ".py", ".sh", ".cmake", ".R", ".json", ".csv")
problems = []
headings = {}


def sections(doc):
    if doc not in headings:
        found = set()
        with open(os.path.join(root, "docs", doc), encoding="utf-8") as f:
            for line in f:
                m = re.match(r"#+\s+([0-9]+(?:\.[0-9]+)*)[\s.]", line)
                if m:
                    found.add(m.group(1))
        headings[doc] = found
    return headings[doc]


for path in files:
    if not path.endswith(text_ext) or path.startswith("tests/docs/"):
        continue
    full = os.path.join(root, path)
    if not os.path.isfile(full):
        continue
    with open(full, encoding="utf-8", errors="replace") as f:
        for number, line in enumerate(f, 1):
            where = f"{path}:{number}"
            for bad in ("../shared", "spec/reference.md", "spec/physics.md",
                        "spec/architecture.md"):
                if bad in line:
                    problems.append(f"{where}: '{bad}': points outside the repository")
            for m in re.finditer(r"\b([A-Za-z0-9_-]+\.md)\b(?: §([0-9]+(?:\.[0-9]+)*))?", line):
                name, section = m.group(1), m.group(2)
                if name in ("README.md", "CHANGELOG.md") and os.path.exists(os.path.join(root, name)):
                    continue
                in_docs = os.path.exists(os.path.join(root, "docs", name))
                beside = os.path.exists(os.path.join(os.path.dirname(full), name))
                if not in_docs and not beside and not os.path.exists(os.path.join(root, name)):
                    problems.append(f"{where}: '{name}': no such file in docs/")
                    continue
                if section and in_docs and section not in sections(name):
                    problems.append(f"{where}: '{name} §{section}': docs/{name} has no section "
                                    f"numbered {section}")

for p in problems:
    print(p)
print(f"{len(problems)} unresolved citations in {len(files)} files", file=sys.stderr)
sys.exit(1 if problems else 0)

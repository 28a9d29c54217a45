#!/usr/bin/env python3
"""bench/check_figures.py on small documents in a temporary repository: a document that keeps the
rule passes; one whose section lacks its date, its machine or a command with an existing program
fails, naming that section and what it lacks; a group heading with prose only is not a section.

  check_figures_test.py PATH/TO/check_figures.py
"""
import os
import subprocess
import sys
import tempfile

CHECKER = sys.argv[1]

GOOD = """# Benchmarks

Intro without figures.

## Cold start

Date: 2026-12-21. Machine: a 2-core test machine.

```sh
bench/tool.sh --flag          # a comment
/usr/bin/time -v build/bin/declared-exe --x 1 \\
    --y 2
```

## Builds

Prose only: a group heading.

### small

Date: 2026-12-24. Machine: the same.

```sh
ROUNDS=2 deploy/run.sh
```
"""

failures = []


def run(doc_text, repo):
    doc = os.path.join(repo, "doc.md")
    with open(doc, "w") as f:
        f.write(doc_text)
    p = subprocess.run([sys.executable, CHECKER, "--repo", repo, "--doc", doc,
                        "--build", os.path.join(repo, "no-build")], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def expect(name, doc_text, repo, code, *fragments):
    rc, out = run(doc_text, repo)
    if rc != code or not all(f in out for f in fragments):
        failures.append(f"{name}: exit {rc} (expected {code}), output lacks one of {fragments}:\n{out}")


with tempfile.TemporaryDirectory() as repo:
    os.makedirs(os.path.join(repo, "bench"))
    os.makedirs(os.path.join(repo, "deploy"))
    for script in ("bench/tool.sh", "deploy/run.sh"):
        open(os.path.join(repo, script), "w").close()
    with open(os.path.join(repo, "CMakeLists.txt"), "w") as f:
        f.write("add_executable(declared-exe main.cc)\n")

    expect("good", GOOD, repo, 0, "Cold start", "2026-12-21", "small", "2026-12-24")
    rc, out = run(GOOD, repo)
    if "Builds " in out:
        failures.append(f"the prose-only group heading was listed as a section:\n{out}")
    expect("no date", GOOD.replace("Date: 2026-12-21. ", ""), repo, 1,
           'section "Cold start"', "Date:")
    expect("an impossible date", GOOD.replace("2026-12-24", "2026-13-40"), repo, 1,
           'section "small"', "no such date")
    expect("no machine", GOOD.replace("Machine: the same.", ""), repo, 1,
           'section "small"', "Machine:")
    expect("a missing script", GOOD.replace("bench/tool.sh", "bench/gone.sh"), repo, 1,
           'section "Cold start"', "bench/gone.sh")
    expect("an undeclared executable", GOOD.replace("build/bin/declared-exe", "build/bin/nowhere"),
           repo, 1, 'section "Cold start"', "build/bin/nowhere")
    expect("no command", GOOD.replace("ROUNDS=2 deploy/run.sh", "ls -l"), repo, 1,
           'section "small"', "no command")
    # A built executable counts without a declaration.
    os.makedirs(os.path.join(repo, "no-build", "bin"))
    open(os.path.join(repo, "no-build", "bin", "built-only"), "w").close()
    expect("a built executable", GOOD.replace("build/bin/declared-exe", "build/bin/built-only"),
           repo, 0, "Cold start")

for failure in failures:
    print(failure)
print(f"check_figures_test: {len(failures)} failure(s)")
sys.exit(1 if failures else 0)

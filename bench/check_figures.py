#!/usr/bin/env python3
"""Checks that docs/benchmarks.md keeps its rule: every figure section says when it was measured
(a "Date:" line with a YYYY-MM-DD), on what (a "Machine:" with text after it) and how to reproduce it
(a fenced code block with at least one command whose program is a bench/ script, a build/bin/
executable or a deploy/ script that exists). Prints a table of the sections with their dates and
exits 1 naming every section that breaks the rule (2 for a bad argument or a missing file).

A figure section is a "###" heading, or a "##" heading without "###" under it, or a "##" heading
whose own text before its first "###" has a code block (a "##" with only prose above its "###"s
groups them and is not checked itself).

A build/bin/NAME program exists when the build folder has it or when a CMakeLists.txt of the
repository declares the executable NAME (so the check passes before everything is built).

  bench/check_figures.py [--doc docs/benchmarks.md] [--repo DIR] [--build DIR]
"""
import argparse
import datetime
import os
import re
import shlex
import sys

PROGRAM_PREFIXES = ("bench/", "build/bin/", "deploy/")
DATE_LINE = re.compile(r"^Date:(.*)$", re.MULTILINE)
DATE = re.compile(r"\b(\d{4})-(\d{2})-(\d{2})\b")
MACHINE = re.compile(r"\bMachine:\s*(\S[^\n]*)")
EXECUTABLE_DECLARATION = re.compile(
    r"\b(?:add_executable|spingrasp_bench|spingrasp_test)\(\s*([A-Za-z0-9_.+-]+)")
# Words that start a shell construct rather than name a program.
SHELL_WORDS = {"for", "do", "done", "while", "if", "then", "else", "fi", "set", "cd", "export",
               "echo", "wait", "in", "--"}
WRAPPERS = {"nice", "time", "/usr/bin/time", "env", "sudo"}


class Unit:
    def __init__(self, title, level, line):
        self.title, self.level, self.line = title, level, line
        self.text_lines = []
        self.children = 0

    @property
    def text(self):
        return "\n".join(self.text_lines)


def split_sections(markdown):
    """The "##" and "###" units in order; headings inside code blocks do not count."""
    units, current, in_code = [], None, False
    for number, line in enumerate(markdown.splitlines(), 1):
        if line.startswith("```"):
            in_code = not in_code
        heading = None if in_code else re.match(r"^(#{2,3}) (.+?)\s*$", line)
        if heading:
            level = len(heading.group(1))
            current = Unit(heading.group(2), level, number)
            if level == 3:
                parent = next((u for u in reversed(units) if u.level == 2), None)
                if parent:
                    parent.children += 1
            units.append(current)
        elif current:
            current.text_lines.append(line)
    return units


def code_blocks(text):
    blocks, block = [], None
    for line in text.splitlines():
        if line.startswith("```"):
            if block is None:
                block = []
            else:
                blocks.append("\n".join(block))
                block = None
        elif block is not None:
            block.append(line)
    return blocks


def programs(block):
    """The programs a code block runs: the first word of every simple command, past environment
    assignments and wrappers such as nice and /usr/bin/time -v."""
    joined = re.sub(r"\\\n", " ", block)
    found = []
    for line in joined.splitlines():
        line = re.sub(r"(^|\s)#.*$", "", line)       # a comment to the end of the line
        for command in re.split(r";|&&|\|\||\||&", line):
            try:
                words = shlex.split(command)
            except ValueError:
                words = command.split()
            while words and (re.match(r"^[A-Za-z_][A-Za-z0-9_]*=", words[0]) or words[0] in WRAPPERS):
                words.pop(0)
                while words and words[0].startswith("-"):   # the wrapper's own options (time -v)
                    words.pop(0)
            if words and words[0] not in SHELL_WORDS and words[0].startswith(PROGRAM_PREFIXES):
                found.append(words[0])
    return found


def declared_executables(repo):
    names = set()
    for root, dirs, files in os.walk(repo):
        dirs[:] = [d for d in dirs if not d.startswith((".", "build", "out"))]
        for name in files:
            if name == "CMakeLists.txt" or name.endswith(".cmake"):
                with open(os.path.join(root, name), encoding="utf-8") as f:
                    names.update(EXECUTABLE_DECLARATION.findall(f.read()))
    return names


def program_exists(program, repo, build, executables):
    if program.startswith("build/bin/"):
        name = program[len("build/bin/"):]
        return os.path.isfile(os.path.join(build, "bin", name)) or name in executables
    return os.path.isfile(os.path.join(repo, program))


def check_unit(unit, repo, build, executables):
    """(newest date or "", machine or "", [programs], [problems])."""
    problems = []
    dates = []
    for date_line in DATE_LINE.findall(unit.text):
        for y, m, d in DATE.findall(date_line):
            try:
                dates.append(datetime.date(int(y), int(m), int(d)))
            except ValueError:
                problems.append(f"no such date {y}-{m}-{d}")
    if not dates:
        problems.append('no "Date:" line with a YYYY-MM-DD date')
    machine = MACHINE.search(unit.text)
    if not machine:
        problems.append('no "Machine:" naming the machine')
    named = [p for block in code_blocks(unit.text) for p in programs(block)]
    missing = sorted({p for p in named if not program_exists(p, repo, build, executables)})
    for p in missing:
        problems.append(f"its command's program {p} exists neither in the repository nor in the build")
    if not any(p not in missing for p in named):
        if not named:
            problems.append("no command in a code block that runs a bench/, build/bin/ or deploy/ program")
        else:
            problems.append("no command whose program exists")
    newest = max(dates).isoformat() if dates else ""
    return newest, machine.group(1).strip() if machine else "", named, problems


def main(argv):
    repo_default = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repo", default=repo_default, help="repository root (default: this script's)")
    parser.add_argument("--doc", help="the document (default: REPO/docs/benchmarks.md)")
    parser.add_argument("--build", help="build folder (default: $SPINGRASP_BINARY_DIR, else REPO/build)")
    args = parser.parse_args(argv)
    doc = args.doc or os.path.join(args.repo, "docs", "benchmarks.md")
    build = args.build or os.environ.get("SPINGRASP_BINARY_DIR") or os.path.join(args.repo, "build")
    if not os.path.isdir(args.repo):
        print(f"check_figures: --repo {args.repo} is not a folder", file=sys.stderr)
        return 2
    try:
        with open(doc, encoding="utf-8") as f:
            markdown = f.read()
    except OSError as e:
        print(f"check_figures: cannot read {doc}: {e.strerror}", file=sys.stderr)
        return 2
    executables = declared_executables(args.repo)
    units = [u for u in split_sections(markdown)
             if u.level == 3 or u.children == 0 or code_blocks(u.text)]
    if not units:
        print(f"check_figures: {doc} has no figure sections (## or ### headings)", file=sys.stderr)
        return 1
    rows, failures, failing_units = [], [], 0
    for unit in units:
        date, machine, named, problems = check_unit(unit, args.repo, build, executables)
        rows.append((unit, date, machine, named))
        failing_units += bool(problems)
        for problem in problems:
            failures.append(f'{doc}:{unit.line}: section "{unit.title}": {problem}')
    width = min(64, max(len(u.title) for u in units))
    print(f"{'section':<{width}}  {'date':<10}  commands  machine")
    for unit, date, machine, named in rows:
        title = unit.title if len(unit.title) <= width else unit.title[:width - 3] + "..."
        print(f"{title:<{width}}  {date or '-':<10}  {len(named):>8}  {machine[:40] or '-'}")
    if failures:
        print("", file=sys.stderr)
        for failure in failures:
            print(failure, file=sys.stderr)
        print(f"check_figures: {failing_units} section(s) break the rule "
              "(a Date:, a Machine: and a command that reproduces the figures)", file=sys.stderr)
        return 1
    print(f"check_figures: {len(units)} sections, each with its date, machine and command")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

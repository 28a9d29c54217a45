#!/usr/bin/env python3
"""Lengths of the C++ functions under a folder, longest first: from the first line of a function's
signature to its closing brace, comments and blank lines included (what a reader scrolls through).
Functions are found at namespace and class level (lambdas and local classes count toward the
function that holds them).
  bench/function_lengths.py [FOLDER (planner)] [--top N (15)] [--limit L]
With --limit, exits 1 when a function is longer than L lines, naming each."""
import argparse
import pathlib
import re
import sys

CONTROL = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignof", "static_assert"}


def blank_out(text):
    """Comments, string and character literals replaced by spaces (newlines kept, so lines still count)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i)); i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(" " * (j - i)); i = j
        else:
            out.append(c); i += 1
    return "".join(out)


def matching(text, i):
    """Index of the brace closing the one at i."""
    depth = 0
    for j in range(i, len(text)):
        if text[j] == "{":
            depth += 1
        elif text[j] == "}":
            depth -= 1
            if depth == 0:
                return j
    return len(text) - 1


def function_name(head):
    """The function's name if `head` (text since the last ; { or }) is a function definition's head."""
    head = re.sub(r"\s+", " ", head).strip()
    if not head or head.startswith("#") or "(" not in head:
        return None
    if re.match(r"^(namespace|class|struct|union|enum|extern)\b", head) or "=" in head.split("(")[0]:
        return None
    # Constructors' initializer lists: the name is before the first "(".
    m = re.match(r"^(?:template ?<.*?> )?([^()]*?)([~\w:]+(?:operator\S*)?) ?\(", head)
    if not m or m.group(2) in CONTROL:
        return None
    return m.group(2)


def functions(path):
    text = blank_out(path.read_text())
    line_of = lambda k: text.count("\n", 0, k) + 1
    found, i, start, parens = [], 0, 0, 0
    while i < len(text):
        c = text[i]
        if c == "(":
            parens += 1
        elif c == ")":
            parens -= 1
        elif c == "{" and parens > 0:
            i = matching(text, i)  # a braced initializer inside parentheses (a constructor's initializer list)
        elif c in ";}":
            start = i + 1
        elif c == "{":
            head = text[start:i]
            name = function_name(head)
            if name is None and re.search(r"\b(namespace|class|struct|union|extern)\b[^;{]*$", head):
                start = i + 1  # descend: definitions inside
            else:
                end = matching(text, i)
                if name is not None:
                    first = start + len(head) - len(head.lstrip())
                    found.append((line_of(end) - line_of(first) + 1, f"{path}:{line_of(first)}", name))
                i, start = end, end + 1
        i += 1
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", nargs="?", default="planner")
    parser.add_argument("--top", type=int, default=15)
    parser.add_argument("--limit", type=int)
    args = parser.parse_args()
    found = []
    for p in sorted(pathlib.Path(args.folder).rglob("*")):
        if p.suffix in (".cc", ".h", ".cpp", ".hpp"):
            found += functions(p)
    found.sort(key=lambda f: (-f[0], f[1]))
    for lines, where, name in found[: args.top]:
        print(f"{lines:5d}  {name}  {where}")
    if args.limit is not None:
        over = [f for f in found if f[0] > args.limit]
        if over:
            print(f"{len(over)} function(s) over {args.limit} lines", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

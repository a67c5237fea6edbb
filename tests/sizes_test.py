#!/usr/bin/env python3
"""The code's size rules (docs/CONTRIBUTING.md): no source file over 600 lines, and no
function or class body over 200, in src/, include/, tests/ and tools/.

C++ and JavaScript bodies are found by matching braces, with comments, strings and raw
strings left out; a namespace's or an extern "C" block's braces are not a body. Python
bodies are the functions and classes of its syntax tree.

usage: sizes_test.py SOURCE_DIR     exits 1 and lists every file and body over its size
"""
import ast
import pathlib
import re
import sys

MAX_FILE_LINES = 600
MAX_BODY_LINES = 200
SOURCES = ("src", "include", "tests", "tools")
BRACED = {".cpp", ".h", ".js", ".mjs"}


def code_only(text):
    """`text` with comments, strings and raw strings blanked, newlines kept."""
    out, i, n = [], 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif (m := re.match(r'R"([^(\s]{0,16})\(', text[i:i + 20])) and text.startswith("R", i):
            end = text.find(")" + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif text[i] in "\"'`" and not (text[i] == "'" and i > 0 and text[i - 1].isalnum()):
            quote, j = text[i], i + 1
            while j < n and text[j] != quote and (quote == "`" or text[j] != "\n"):
                j += 2 if text[j] == "\\" else 1
            out.append("\n" * text.count("\n", i, min(j, n)))
            i = j + 1
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


def braced_bodies(text):
    """(first line, last line, what) of every brace block that is not a namespace's."""
    code = code_only(text)
    stack, line, head_start, found = [], 1, 0, []
    for k, ch in enumerate(code):
        if ch == "\n":
            line += 1
        elif ch == "{":
            head = code[head_start:k]
            stack.append((line, "namespace" in head or 'extern "C"' in head,
                          " ".join(head.split())[-60:]))
            head_start = k + 1
        elif ch == "}":
            if stack:
                start, is_namespace, head = stack.pop()
                if not is_namespace:
                    found.append((start, line, head))
            head_start = k + 1
        elif ch == ";":
            head_start = k + 1
    return found


def python_bodies(text):
    tree = ast.parse(text)
    return [(node.lineno, node.end_lineno, node.name) for node in ast.walk(tree)
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))]


def main(source):
    root = pathlib.Path(source)
    problems = []
    for top in SOURCES:
        for path in sorted((root / top).rglob("*")):
            if not path.is_file() or "node_modules" in path.parts:
                continue
            if path.suffix not in BRACED | {".py"}:
                continue
            text = path.read_text(errors="replace")
            rel = path.relative_to(root)
            lines = text.count("\n")
            if lines > MAX_FILE_LINES:
                problems.append(f"{rel}: {lines} lines (at most {MAX_FILE_LINES})")
            bodies = python_bodies(text) if path.suffix == ".py" else braced_bodies(text)
            for first, last, what in bodies:
                if last - first > MAX_BODY_LINES:
                    problems.append(f"{rel}:{first}: a body of {last - first} lines (at most "
                                    f"{MAX_BODY_LINES}): {what}")
    for p in problems:
        print(p)
    print(f"sizes: {len(problems)} over" if problems else "sizes: every file and body within")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))

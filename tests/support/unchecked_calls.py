#!/usr/bin/env python3
"""Lists the MPI, PETSc and HDF5 calls in Caldera's sources whose result is thrown away.

usage: unchecked_calls.py <file or folder>...   (exit 1 and one line per call when any is found)

A call counts as checked when it stands inside CALDERA_MPI(...), CALDERA_PETSC(...),
CALDERA_PETSC_AS(..., ...), PetscCall(...) (in functions that return a PetscErrorCode) or
h5::check(...), or when its value is used at all (assigned, compared, returned, a condition): the
code that uses it is read by a person. What is reported is a call that is a whole statement, its
error code dropped, outside a destructor (a destructor has no one to report a failure to).

Comments and string literals are blanked first, so that neither hides nor invents a call.
"""
import os
import re
import sys

# MPI_*, PETSc's classes and Petsc*, HDF5's H5*.
CALL = re.compile(r"\b(MPI_[A-Z]\w*|Petsc[A-Z]\w*|(?:Vec|Mat|KSP|SNES|PC|IS|DM|TS|SF)[A-Z]\w*|H5[A-Z]\w*)\s*\(")
# Macros and functions whose argument is checked.
CHECKERS = {"CALDERA_MPI", "CALDERA_PETSC", "CALDERA_PETSC_AS", "PetscCall", "PetscCallMPI", "check"}
# Names that match CALL but return no error code (or are not calls of the libraries at all).
NOT_ERROR_CODES = {
    "MPI_Wtime", "MPI_Wtick",
    "PetscObjectComm", "PetscFunctionReturn", "PetscFunctionBeginUser",
    "MPI_Abort",  # ends every rank: there is nothing left to report a failure to
    "PetscCall", "PetscCallMPI",  # the checks themselves
    "PetscHandle",  # Caldera's owner of PETSc objects (core/petsc_handle.hpp)
}


def blank(text):
    """Comments and string/char literals become spaces (newlines kept, so line numbers hold)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and (text[i - 1].isalnum()):  # a digit separator (1'000)
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (j - i - 1) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def closing(code, open_at):
    """Index just past the parenthesis that closes the one at open_at."""
    depth = 0
    for k in range(open_at, len(code)):
        if code[k] == "(":
            depth += 1
        elif code[k] == ")":
            depth -= 1
            if depth == 0:
                return k + 1
    return len(code)


def enclosing(code, at):
    """The (bracket, index) of every bracket still open at `at`, innermost first."""
    stack = []
    for k in range(at):
        ch = code[k]
        if ch in "({":
            stack.append((ch, k))
        elif ch in ")}" and stack:
            stack.pop()
    return list(reversed(stack))


def word_before(code, k):
    m = re.search(r"([A-Za-z_]\w*)\s*$", code[:k])
    return m.group(1) if m else ""


def in_destructor(code, braces):
    """Whether one of the blocks opened at `braces` is a destructor's body (~Name() {)."""
    for k in braces:
        start = max(code.rfind(";", 0, k), code.rfind("}", 0, k), code.rfind("{", 0, k)) + 1
        if re.search(r"~\s*\w+\s*\(\s*\)", code[start:k]):
            return True
    return False


KEYWORDS = {"return", "else", "do", "case", "throw"}


def scan(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        code = blank(f.read())
    found = []
    for m in CALL.finditer(code):
        name = m.group(1)
        if name in NOT_ERROR_CODES:
            continue
        before = code[: m.start()].rstrip()
        if before.endswith("::"):  # a qualified name (h5::Foo) is not the library's
            continue
        word = word_before(code, m.start())
        if (word and word not in KEYWORDS and code[: m.start()].endswith((word, word + " ", word + "\n"))) or \
                (before and before[-1] in "*&>" and not before.endswith("->")):
            continue  # a declaration or a definition (`PetscErrorCode KSPFoo(`, `operator MPI_Comm(`)
        opens = enclosing(code, m.start())
        if any(ch == "(" and word_before(code, k) in CHECKERS for ch, k in opens):
            continue
        # A whole statement: a statement boundary before it (`;`, a brace, a label, `else`, the `)`
        # of an `if`, or a cast to void), nothing but `;` after its parentheses.
        after = code[closing(code, m.end() - 1):].lstrip()
        statement = not before or before[-1] in ";{}:)" or word in {"else", "do"}
        if not (statement and after.startswith(";")):
            continue
        if in_destructor(code, [k for ch, k in opens if ch == "{"]):
            continue
        line = code.count("\n", 0, m.start()) + 1
        found.append(f"{path}:{line}: {name}(...): its error code is not checked")
    return found


def sources(paths):
    for p in paths:
        if os.path.isdir(p):
            for root, _, files in os.walk(p):
                for f in sorted(files):
                    if f.endswith((".cpp", ".hpp", ".h", ".cc")):
                        yield os.path.join(root, f)
        else:
            yield p


def main():
    found = [line for p in sources(sys.argv[1:]) for line in scan(p)]
    for line in found:
        print(line)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())

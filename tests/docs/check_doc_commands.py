#!/usr/bin/env python3
"""Every command line the docs show must be one the programs accept.

Reads the shell blocks (```sh ... ```) of the given Markdown files, finds each call of
`rayfarm VERB` or `rayfarm-worker` (with or without a build/bin/ or bin/ before it, after
sudo, timeout or variables), and holds its verb to `rayfarm --help` and every flag on it to
that verb's --help (deploy/program_help.py, which the deploy/k8s/ check uses too): a flag
renamed or removed in the code but not in the docs fails here, naming the file and line.
Exit 0 when all hold, 1 otherwise.

Usage: check_doc_commands.py BIN_DIR FILE.md...
"""
import os
import re
import shlex
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "deploy"))
from program_help import FlagBook, simple_commands  # noqa: E402

# What may stand before the program in a command: variables, and commands that run another.
WRAPPERS = {"sudo", "exec", "nohup", "time", "timeout", "env", "srun", "nice"}


def shell_lines(path):
    """(line number, text) of each line inside a ```sh or ```bash block, continuations joined,
    comments dropped."""
    inside = False
    pending, start = "", 0
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            stripped = line.strip()
            if stripped.startswith("```"):
                inside = not inside and stripped[3:].strip() in ("sh", "bash", "shell", "")
                continue
            if not inside:
                continue
            text = line.split(" #")[0].rstrip() if not stripped.startswith("#") else ""
            if not pending:
                start = number
            if text.endswith("\\"):
                pending += text[:-1] + " "
                continue
            yield start, pending + text
            pending = ""


def words_of(line):
    """The line's shell words; a `$(` or backquote opens a command of its own."""
    line = re.sub(r"\$\(|`", " ; ", line)
    try:
        return shlex.split(line)
    except ValueError:  # an unbalanced quote in prose-like text: words as written
        return line.split()


def commands(line):
    """(program, verb, flags) of each rayfarm or rayfarm-worker command of a shell line."""
    for words in simple_commands(words_of(line)):
        while words and (words[0] in WRAPPERS or re.match(r"^[A-Z_]+=", words[0])
                         or words[0].lstrip("-").isdigit()):
            words = words[1:]
        if not words:
            continue
        program = words[0].rsplit("/", 1)[-1]
        if program not in ("rayfarm", "rayfarm-worker"):
            continue
        rest = words[1:]
        verb = rest[0] if program == "rayfarm" and rest and not rest[0].startswith("-") else ""
        flags = []
        for word in rest:
            if word.startswith((">", "<", "2>")):
                break  # a redirection: what follows is the shell's
            if re.match(r"-[-a-zA-Z]", word):
                flags.append(word.split("=", 1)[0])
        yield program, verb, flags


def main():
    bin_dir, files = sys.argv[1], sys.argv[2:]
    book = FlagBook(os.path.join(bin_dir, "rayfarm"), os.path.join(bin_dir, "rayfarm-worker"))
    problems, checked = [], 0
    for path in files:
        for number, line in shell_lines(path):
            for program, verb, flags in commands(line):
                where = f"{path}:{number}"
                if verb and not book.has_verb(verb):
                    problems.append(f"{where}: 'rayfarm {verb}': no such verb in rayfarm --help")
                    continue
                known = book.flags(program, verb)
                for flag in flags:
                    checked += 1
                    if flag not in known:
                        problems.append(f"{where}: {program} {verb}: no flag {flag}")
    for p in problems:
        print(p, file=sys.stderr)
    print(f"check_doc_commands: {checked} flags in {len(files)} files checked, "
          f"{len(problems)} unknown")
    return 1 if problems or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Every command line the docs show must be one the programs accept.

Reads the shell blocks (```sh ... ```) of the given Markdown files, finds each call of
`rayfarm VERB` or `rayfarm-worker` (with or without a build/bin/ or bin/ before it), and holds
every --flag on that line to the `--help` of that verb: a flag renamed or removed in the code
but not in the docs fails here, naming the file and line. Exit 0 when all hold, 1 otherwise.

Usage: check_doc_commands.py BIN_DIR FILE.md...
"""
import re
import subprocess
import sys

# What may stand before the program in a command: variables, and commands that run another.
WRAPPERS = {"sudo", "exec", "nohup", "time", "timeout", "env", "srun", "nice"}
FLAG = re.compile(r"(?<![\w-])(--[a-z][a-z0-9-]*)")


def help_text(bin_dir, program, verb, cache):
    key = (program, verb)
    if key not in cache:
        args = [f"{bin_dir}/{program}"] + ([verb] if verb else []) + ["--help"]
        done = subprocess.run(args, capture_output=True, text=True, timeout=30)
        cache[key] = done.stdout if done.returncode == 0 else None
    return cache[key]


def shell_lines(path):
    """(line number, text) of each line inside a ```sh or ```bash block, continuations joined."""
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


def commands(line):
    """(program, verb, flags) of each rayfarm or rayfarm-worker command of a shell line."""
    for command in re.split(r"\s*(?:\|\||&&|;|\||\$\(|`)\s*", line):
        words = command.split()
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
        # Up to a redirection: what follows is the shell's.
        flags = []
        for word in rest:
            if word.startswith((">", "<", "2>")):
                break
            flags += FLAG.findall(word.split("=")[0])
        yield program, verb, flags


def main():
    bin_dir, files = sys.argv[1], sys.argv[2:]
    cache, problems, checked = {}, [], 0
    for path in files:
        for number, line in shell_lines(path):
            for words in commands(line):
                program, verb, flags = words
                text = help_text(bin_dir, program, verb, cache)
                where = f"{path}:{number}"
                # `rayfarm NOVERB --help` prints the main help: the verb must be listed there.
                main_help = help_text(bin_dir, program, "", cache) or ""
                if verb and not re.search(rf"^  {re.escape(verb)}\s", main_help, re.M):
                    text = None
                if text is None:
                    problems.append(f"{where}: '{program} {verb}' has no --help: not a verb")
                    continue
                for flag in flags:
                    checked += 1
                    if not re.search(rf"(?<![\w-]){re.escape(flag)}(?![\w-])", text):
                        problems.append(f"{where}: {program} {verb}: no flag {flag}")
    for p in problems:
        print(p, file=sys.stderr)
    print(f"check_doc_commands: {checked} flags in {len(files)} files checked, "
          f"{len(problems)} unknown")
    return 1 if problems or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())

"""What the built programs accept, read from their --help: for the checks that hold command
lines written elsewhere (deploy/k8s/ manifests, the docs' shell blocks) to the programs."""
import re
import subprocess

SEPARATORS = ("&&", ";", "||", "|")


def help_text(command):
    """The --help of `command` (a list of words), or None when it is not a command."""
    done = subprocess.run(command + ["--help"], capture_output=True, text=True, timeout=30)
    return done.stdout if done.returncode == 0 else None


def help_flags(text):
    """The flags a --help text lists: every --long and -s spelled in it."""
    return set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*|-[a-zA-Z])(?![\w-])", text))


class FlagBook:
    """--help of each program (and rayfarm's verbs), read once each."""

    def __init__(self, rayfarm, worker):
        self.paths = {"rayfarm": rayfarm, "rayfarm-worker": worker}
        self.texts = {}

    def text(self, program, verb=""):
        key = (program, verb)
        if key not in self.texts:
            self.texts[key] = help_text([self.paths[program]] + ([verb] if verb else []))
        return self.texts[key]

    def has_verb(self, verb):
        """Whether `rayfarm VERB` exists: its main help lists it (`rayfarm NOVERB --help`
        prints the main help and succeeds, so its own --help cannot tell)."""
        main = self.text("rayfarm") or ""
        return re.search(rf"^  {re.escape(verb)}\s", main, re.M) is not None

    def flags(self, program, verb=""):
        return help_flags(self.text(program, verb) or "")


def simple_commands(words):
    """Shell words split into simple commands at &&, ;, || and |."""
    line = []
    for word in words:
        if word in SEPARATORS:
            yield line
            line = []
        else:
            line.append(word)
    yield line

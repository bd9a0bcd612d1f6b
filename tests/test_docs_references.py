"""The hand-written docs stay true to the repository: the README's command-line synopsis is
argparse's own set of commands and options, and every file the docs name exists.

The synopsis is the indented block under "## Command line": one ``sdflang COMMAND ...``
line per command, continued by more-indented lines. An option given with a choice list
(``--target shadertoy|sdf``) must list exactly argparse's choices.

File names are found three ways: the targets of Markdown links and images (relative to
the page, ``#anchors`` checked against the target page's headings), paths into the
repository's top-level folders anywhere in the text (``examples/...``, ``docs/...``), and
the input files of the ``sdflang ...`` commands the docs show (the scene argument and the
``--channelN`` images).
"""

from __future__ import annotations

import argparse
import re
import shlex
from pathlib import Path

import pytest

from sdflang import cli

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").glob("*.md"))]
TOP_FOLDERS = ("examples", "docs", "scripts", "sdflang", "tests", "editors", "grammar", "templates", ".ci")
# The docs' name for "your own scene file", which the reader writes; no other input may be made up.
PLACEHOLDER_SCENES = {"scene.sdf"}

LINK = re.compile(r"!?\[[^\]\n]*\]\(([^)\s]+)\)")
REPO_PATH = re.compile(r"(?<![\w./-])((?:\.\./)?(?:%s)/[\w./-]*)" % "|".join(re.escape(f) for f in TOP_FOLDERS))
OPTION = re.compile(r"(?<![\w-])(--?[A-Za-z][\w-]*)")
CHOICES = re.compile(r"(--?[A-Za-z][\w-]*) ([\w-]+(?:\|[\w-]+)+)")
INPUT_OPTION = re.compile(r"--channel[0-3]")
OUTPUT_OPTIONS = {"-o", "--output", "--raw", "--json", "--plot"}


# --- the synopsis -------------------------------------------------------------------------

def synopsis() -> dict[str, str]:
    """Command name ('' for the top-level lines) -> the synopsis text of that command."""
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Command line"):]
    block = section[section.index("\n    "):]
    lines = []
    for line in block[1:].splitlines():
        if not line.startswith("    "):
            break
        lines.append(line.strip())
    commands: dict[str, str] = {}
    current = None
    for line in lines:
        if line.startswith("sdflang "):
            words = line.split()
            current = words[1] if not words[1].startswith("-") and words[1].isalpha() and words[1].islower() else ""
            commands[current] = (commands.get(current, "") + " " + " ".join(words[1:])).strip()
        else:
            assert current is not None, f"a continuation line before any command: {line!r}"
            commands[current] += " " + line
    return commands


def subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def documented_options(line: str, known: set[str] = frozenset()) -> set[str]:
    """The options a synopsis line names; ``--channelN`` stands for each known ``--channel<digit>``."""
    found = set()
    for option in OPTION.findall(line):
        numbered = {k for k in known if option.endswith("N") and re.fullmatch(re.escape(option[:-1]) + r"\d", k)}
        found |= numbered or {option}
    return found


def option_actions(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions if a.option_strings and not isinstance(a, argparse._HelpAction)]


PARSER = cli._build_parser()
COMMANDS = subcommands(PARSER)


def test_the_synopsis_has_every_command_and_no_other():
    assert set(synopsis()) == set(COMMANDS) | {""}  # "": the lines of sdflang itself


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_the_synopsis_lists_every_option_of_the_command_and_no_other(command):
    line = synopsis()[command]
    actions = option_actions(COMMANDS[command])
    known = {s for a in actions for s in a.option_strings}
    written = documented_options(line, known)
    missing = [a.option_strings[-1] for a in actions if not written & set(a.option_strings)]
    assert not missing, f"sdflang {command} has options the README's synopsis omits: {missing}"
    assert written <= known, f"the README's synopsis of {command} names options it lacks: {sorted(written - known)}"


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_the_synopsis_lists_each_options_choices(command):
    line = synopsis()[command]
    given = {option: set(choices.split("|")) for option, choices in CHOICES.findall(line)}
    for action in option_actions(COMMANDS[command]):
        if action.choices is None:
            continue
        spelled = [given[s] for s in action.option_strings if s in given]
        assert spelled, f"{command} {action.option_strings[-1]}: write its choices ({'|'.join(action.choices)})"
        assert spelled[0] == set(action.choices), f"{command} {action.option_strings[-1]}: {spelled[0]}"


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_the_synopsis_shows_whether_the_scene_is_optional(command):
    words = synopsis()[command].split()
    positional = [a for a in COMMANDS[command]._actions if not a.option_strings]
    if not positional:  # a command of no file (lsp): nothing but options after its name
        assert all(word.startswith("[") or word.startswith("-") for word in words[1:]), words
        return
    assert [a.dest for a in positional] == ["scene"]
    scene = words[1]
    if positional[0].nargs == "?":
        assert scene.startswith("[") and scene.strip("[]").startswith("SCENE"), scene
    else:
        assert scene.startswith("SCENE"), scene


def test_the_top_level_lines_are_the_parsers_own_options():
    top = synopsis()[""]
    assert documented_options(top) == {s for a in PARSER._actions for s in a.option_strings if s.startswith("--")}


# --- files the docs name ------------------------------------------------------------------

def slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[`*_]", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(page: Path) -> set[str]:
    text = page.read_text(encoding="utf-8")
    text = re.sub(r"^```.*?^```", "", text, flags=re.M | re.S)
    return {slug(m[1]) for m in re.finditer(r"^#{1,6} (.+)$", text, re.M)}


def links(page: Path) -> list[str]:
    return [target for target in LINK.findall(page.read_text(encoding="utf-8"))
            if not re.match(r"[a-z]+:", target)]


def repo_paths(page: Path) -> list[str]:
    found = []
    for match in REPO_PATH.finditer(page.read_text(encoding="utf-8")):
        path = match[1].rstrip(".,:;")
        if path.endswith("/."):
            path = path[:-1]
        found.append(path)
    return found


def command_lines(page: Path) -> list[str]:
    """The ``sdflang ...`` commands the page shows in code (fenced or indented), one per line."""
    commands = []
    fenced = False
    for line in page.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            fenced = not fenced
            continue
        if not (fenced or line.startswith("    ")):
            continue
        text = line.strip().lstrip("$ ")
        for prefix in ("sdflang ", "python -m sdflang "):
            if text.startswith(prefix):
                commands.append(text[len(prefix):])
    return commands


def command_inputs(command: str) -> list[str]:
    """The files a command reads: its scene argument (``*.sdf``) and ``--channelN`` images."""
    try:
        words = shlex.split(command.split("#")[0])
    except ValueError:
        return []
    inputs = []
    for before, word in zip([""] + words, words):
        if INPUT_OPTION.fullmatch(before):
            inputs.append(word)
        elif before not in OUTPUT_OPTIONS and word.endswith(".sdf"):
            inputs.append(word)
    return [w for w in inputs if not w.isupper() and w not in PLACEHOLDER_SCENES]


def _named(page: Path) -> str:
    return page.relative_to(ROOT).as_posix()


@pytest.mark.parametrize("page", PAGES, ids=_named)
def test_every_link_and_image_of_the_page_exists(page):
    broken = []
    for target in links(page):
        path, _, anchor = target.partition("#")
        file = (page.parent / path).resolve() if path else page
        if not file.exists():
            broken.append(target)
        elif anchor and file.suffix == ".md" and anchor not in anchors(file):
            broken.append(target)
    assert not broken, f"{_named(page)} links to what is not there: {broken}"


@pytest.mark.parametrize("page", PAGES, ids=_named)
def test_every_repository_path_the_page_names_exists(page):
    missing = [path for path in repo_paths(page)
               if not (ROOT / path).exists() and not (page.parent / path).exists()]
    assert not missing, f"{_named(page)} names files that do not exist: {missing}"


@pytest.mark.parametrize("page", PAGES, ids=_named)
def test_every_file_a_shown_command_reads_exists(page):
    missing = [(command, name) for command in command_lines(page) for name in command_inputs(command)
               if not (ROOT / name).exists()]
    assert not missing, f"{_named(page)} shows commands that read files that do not exist: {missing}"


def test_the_checks_see_the_readmes_commands_and_links():
    assert any(c.startswith("render ") and "--channel0" in c for c in command_lines(README))
    assert "docs/gallery.md" in links(README)
    assert slug("Debug views and what accuracy costs") in anchors(README)


def runnable(command: str) -> list[str] | None:
    """The command's words, or None where it has placeholders (SCENE, [--option ...], scene.sdf)."""
    words = shlex.split(command)
    if any(w.isupper() or w.startswith("[") or w in PLACEHOLDER_SCENES for w in words):
        return None
    return words


SHOWN_COMMANDS = [(page, words) for page in PAGES for command in command_lines(page)
                  if (words := runnable(command)) is not None]


def test_the_docs_show_commands_to_run():
    assert sum(1 for page, _ in SHOWN_COMMANDS if page == README) >= 4


@pytest.mark.parametrize("page, words", SHOWN_COMMANDS, ids=[" ".join(w[:2]) for _, w in SHOWN_COMMANDS])
def test_every_shown_command_runs_from_the_repository_root(page, words, tmp_path):
    import subprocess
    import sys

    outputs = []
    for index, (before, word) in enumerate(zip([""] + words, words)):
        if before in OUTPUT_OPTIONS:
            words[index] = str(tmp_path / Path(word).name)
            outputs.append(Path(words[index]))
    done = subprocess.run([sys.executable, "-m", "sdflang", *words], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, f"{_named(page)}: sdflang {' '.join(words)}\n{done.stderr}"
    assert all(path.is_file() for path in outputs)

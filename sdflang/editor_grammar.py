"""The TextMate grammar of sdflang (``editors/vscode/syntaxes/sdflang.tmLanguage.json``),
built from the same word lists as the Vim syntax file (:func:`sdflang.docs.keyword_groups`),
so that a new catalogue entry, function or setting is highlighted without a hand edit.

Scopes: every catalogue name (primitive, operator, combinator) is ``support.function.sdflang``,
a math function ``support.function.math.sdflang``; keywords ``keyword.other.sdflang``; a
settings call (``material(``, ``point(``, ``directional(``) ``support.class.settings.sdflang``;
an argument's name before ``:`` ``variable.parameter.sdflang``; settings symbols
(``soft``, ``triplanar``, ``iChannel0``) ``constant.other.symbol.sdflang``; ``pi``, ``tau``,
``time`` ``constant.language.sdflang``; an import's path ``string.quoted.double.sdflang``;
other names ``variable.other.sdflang``. Every
character outside white space matches some rule, so an editor shows no unscoped text in a
valid file. The regular expressions keep to what Oniguruma (VS Code) and Python's ``re``
read alike (tests/test_editor_grammar.py runs both).
"""

from __future__ import annotations

import json
import re

SCOPE = "source.sdflang"
# Keywords the parser knows only where they may appear (``param x = 1 in [0, 2] step 0.1``).
CONTEXT_KEYWORDS = ("in", "step")
SETTING_CALLS = ("material", "point", "directional")


def _words(words) -> str:
    return r"\b(" + "|".join(re.escape(w) for w in sorted(words, key=lambda w: (-len(w), w))) + r")\b"


def grammar(groups: dict[str, list[str]], generated_note: str) -> dict:
    """The grammar as a JSON object, from :func:`sdflang.docs.keyword_groups`."""
    name = r"[A-Za-z_][A-Za-z0-9_]*"
    patterns = [
        {"include": "#comments"},
        {"name": "string.quoted.double.sdflang", "match": r'"[^"]*"'},
        {"name": "constant.numeric.sdflang",
         "match": r"(?<![A-Za-z0-9_.])(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"},
        {"name": "support.class.settings.sdflang", "match": _words(SETTING_CALLS) + r"(?=\s*\()"},
        {"name": "keyword.other.sdflang", "match": _words([*groups["keywords"], *CONTEXT_KEYWORDS])},
        {"name": "variable.parameter.sdflang", "match": rf"\b{name}(?=\s*:)"},
        {"name": "support.function.sdflang", "match": _words(groups["shapes"])},
        {"name": "support.function.math.sdflang", "match": _words(groups["functions"])},
        {"name": "constant.language.sdflang", "match": _words(groups["constants"])},
        {"name": "variable.language.coordinate.sdflang", "match": _words(groups["coordinates"])},
        {"name": "constant.other.symbol.sdflang", "match": _words(groups["settings"])},
        {"name": "variable.other.sdflang", "match": rf"\b{name}\b"},
        {"name": "keyword.operator.tag.sdflang", "match": r"@"},
        {"name": "keyword.operator.arithmetic.sdflang", "match": r"[-+*/]"},
        {"name": "keyword.operator.assignment.sdflang", "match": r"="},
        {"name": "punctuation.separator.key-value.sdflang", "match": r":"},
        {"name": "punctuation.separator.comma.sdflang", "match": r","},
        {"name": "punctuation.accessor.sdflang", "match": r"\."},
        {"name": "punctuation.section.parens.sdflang", "match": r"[()]"},
        {"name": "punctuation.section.brackets.sdflang", "match": r"[\[\]]"},
    ]
    return {
        "$comment": generated_note,
        "name": "sdflang",
        "scopeName": SCOPE,
        "fileTypes": ["sdf"],
        "patterns": patterns,
        "repository": {
            "comments": {
                "patterns": [
                    {"name": "comment.line.double-slash.sdflang", "match": r"//.*$"},
                    {"name": "comment.block.sdflang", "begin": r"/\*", "end": r"\*/"},
                ]
            }
        },
    }


def grammar_text(groups: dict[str, list[str]], generated_note: str) -> str:
    return json.dumps(grammar(groups, generated_note), indent=2) + "\n"


# --- a small TextMate tokeniser, for the tests and for machines without node ------------------------


def tokenize(grammar_json: dict, text: str) -> list[list[tuple[int, int, tuple[str, ...]]]]:
    """Each line's tokens ``(start, end, scopes)``, by TextMate's rule: at each position the
    pattern whose match starts first wins (the earlier pattern on a tie); text no pattern
    matches gets only the root scope. Covers what this grammar uses: ``match`` patterns,
    one level of ``include`` and ``begin``/``end`` regions that may span lines."""
    root = grammar_json["scopeName"]
    rules = []
    for pattern in grammar_json["patterns"]:
        if "include" in pattern:
            rules += grammar_json["repository"][pattern["include"][1:]]["patterns"]
        else:
            rules.append(pattern)
    compiled = [(re.compile(r.get("match") or r["begin"]), r) for r in rules]
    out = []
    region = None  # the begin/end rule of an open region
    for line in text.split("\n"):
        line = line[:-1] if line.endswith("\r") else line
        tokens = []
        position = 0

        def emit(start, end, *scopes):
            if end > start:
                tokens.append((start, end, (root, *scopes)))

        while position < len(line):
            if region is not None:
                end = re.compile(region["end"]).search(line, position)
                stop = end.end() if end else len(line)
                emit(position, stop, region["name"])
                position = stop
                if end:
                    region = None
                continue
            best = None
            for pattern, rule in compiled:
                match = pattern.search(line, position)
                if match and match.end() > match.start() and (best is None or match.start() < best[0].start()):
                    best = (match, rule)
            if best is None:
                emit(position, len(line))
                break
            match, rule = best
            emit(position, match.start())
            emit(match.start(), match.end(), rule["name"])
            position = match.end()
            if "begin" in rule:
                region = rule
        out.append(tokens)
    return out

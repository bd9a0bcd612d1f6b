"""The compiler's own time against a baseline source tree, interleaved: docs/accuracy/cpu/compiler*.json.

For each node count in turn, ``sdflang bench --compile-time N`` runs with the baseline tree
(``--baseline``: a checkout of an earlier commit, e.g. ``git worktree add /tmp/base <commit>``)
and then with this one, so that both see the machine's load of the same minutes; the rows are
gathered into ``compiler-baseline.json`` (with the baseline's commit) and ``compiler.json``
(with this tree's ``--check-time`` run after them). ``scripts/accuracy_report.py report`` then
writes the section of docs/accuracy.md from them.

    python scripts/compile_time_runs.py --baseline /tmp/base10 [--counts 10,100,1000,10000,20000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _bench(tree: Path, arguments: list[str], out: Path) -> dict:
    """One ``sdflang bench`` run with the sources of ``tree`` (its folder first on sys.path)."""
    command = [sys.executable, "-c", "import sys; sys.path.insert(0, sys.argv.pop(1)); "
               "from sdflang.cli import main; sys.exit(main(sys.argv[1:]))",
               str(tree), "bench", *arguments, "--json", str(out)]
    done = subprocess.run(command, capture_output=True, text=True, cwd=tree)
    sys.stderr.write(done.stdout + done.stderr)
    if done.returncode != 0:
        raise SystemExit(f"bench failed in {tree} (exit {done.returncode})")
    return json.loads(out.read_text())


def _commit(tree: Path) -> str:
    return subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--baseline", required=True, help="the baseline source tree")
    parser.add_argument("--counts", default="10,100,1000,10000,20000")
    parser.add_argument("--repeat", default="5")
    parser.add_argument("--out", default=str(ROOT / "docs" / "accuracy" / "cpu"))
    parser.add_argument("--no-check-time", action="store_true", help="leave out this tree's --check-time run")
    args = parser.parse_args(argv)
    baseline, out = Path(args.baseline).resolve(), Path(args.out)
    documents = {"baseline": None, "this": None}
    with tempfile.TemporaryDirectory() as scratch:
        for count in args.counts.split(","):
            for name, tree in (("baseline", baseline), ("this", ROOT)):
                found = _bench(tree, ["--compile-time", count, "--repeat", args.repeat], Path(scratch) / "run.json")
                if documents[name] is None:
                    documents[name] = found
                else:
                    documents[name]["compile_time"] += found["compile_time"]
        if not args.no_check_time:
            checked = _bench(ROOT, ["--check-time"], Path(scratch) / "check.json")
            documents["this"].update(check_time=checked["check_time"], limits=checked["limits"])
    documents["baseline"]["commit"] = _commit(baseline)
    out.mkdir(parents=True, exist_ok=True)
    for name, file in (("baseline", "compiler-baseline.json"), ("this", "compiler.json")):
        (out / file).write_text(json.dumps(documents[name], indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())

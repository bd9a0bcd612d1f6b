"""A warning at ``marcher(form: tree | loop | grid)`` when the form applies to no union of the scene.

The forms rewrite large unions only (:mod:`sdflang.bvh`, :mod:`sdflang.instances`,
:mod:`sdflang.cull_grid`); a scene whose unions are all too small, or whose operands are not
what the form writes, is compiled flat. The warning says so, and why, for the union that came
nearest: its size against the form's threshold and, where some operands do not qualify,
the first of them and what keeps it out. It reads the same tests the forms' builders apply
(``stays_flat``, ``not_a_chain``, ``not_a_grid_operand``, ``union_instances``), on the
corrections the shadertoy target's plan makes.
"""

from __future__ import annotations

from typing import Optional

from . import bvh, cull_grid, instances
from .diagnostics import Diagnostic
from .options import value_of
from .scene import ShapeNode, walk

# What each form writes a union's operands as, for the warning's words.
OPERAND_WORDS = {
    "loop": "the same domain operators down to one primitive, every argument a constant",
    "grid": "domain operators down to one primitive, every argument a constant, exact outside a bounded box",
}


def form_warnings(analysis) -> tuple[Diagnostic, ...]:
    """The warning, at the value of ``marcher(form: ...)``, when the form the scene states applies
    to none of its unions (none otherwise, and none for ``flat``, ``auto`` or a form left to its default)."""
    scene = analysis.scene
    marcher = scene.settings.marcher
    span = dict(marcher.stated).get("form")
    form = value_of(marcher, "form")
    if span is None or form in ("flat", "auto"):
        return ()
    reason = _why_no_union(analysis, form, _corrected(analysis))
    if reason is None:
        return ()
    return (Diagnostic("warning", f"marcher(form: {form}) applies to no union of this scene: {reason}; "
                       "the scene is written flat", span),)


def _corrected(analysis) -> set:
    """``id`` of the nodes the shadertoy target's plan corrects (sdflang.march_plan.plan_shadertoy)."""
    if analysis.scene.dim == 2:
        return set()
    return set(analysis.corrections(analysis.marched_policy()[0]))


def _why_no_union(analysis, form: str, corrected: set) -> Optional[str]:
    """Words for why ``form`` applies to no union, or None where it applies to one."""
    names = tuple(bvh.REORDERABLE) if form == "tree" else ("union",)
    unions = [node for node in walk(analysis.scene.root) if isinstance(node, ShapeNode) and node.entry.name in names]
    if not unions:
        return f"it has no {' or '.join(names)}"
    if form == "tree":
        return _tree(analysis, unions)
    if form == "loop" and cull_grid.scene_loops(analysis.scene, corrected):  # within the data budget
        return None
    judge = _loop_union if form == "loop" else _grid_union
    nearest = None  # (qualifying operands, operands, words) of the union nearest to qualifying
    for node in unions:
        found = judge(analysis, node, corrected)
        if found[2] is None:
            return None
        nearest = max(nearest or found, found, key=lambda item: (item[0], item[1]))
    return nearest[2]


def _where(node) -> str:
    return f"{node.span.line}:{node.span.column}"


def _tree(analysis, unions: list) -> Optional[str]:
    nearest = None
    for node in unions:
        boxes = {i: analysis.node(child).bbox for i, child in enumerate(node.children)}
        problem = bvh.stays_flat(node, boxes)
        if problem is None:
            return None
        if nearest is None or len(node.children) > len(nearest[0].children):
            nearest = (node, problem)
    node, problem = nearest
    return f"the {'largest ' if len(unions) > 1 else ''}{node.entry.name}, at {_where(node)}: {problem}"


def _loop_union(analysis, node: ShapeNode, corrected: set) -> tuple:
    """(operands of its largest kind, operands, words)."""
    kinds: dict[tuple, int] = {}
    outside = None
    for child in node.children:
        nodes = instances.chain(child)
        problem = instances.not_a_chain(child) if nodes is None else (
            "the analysis corrects its distance" if any(id(part) in corrected for part in nodes) else None)
        if problem is None:
            key = instances.signature(nodes)
            kinds[key] = kinds.get(key, 0) + 1
        elif outside is None:
            outside = (child, problem)
    most = max(kinds.values(), default=0)
    if most >= instances.MIN_INSTANCES:
        return most, len(node.children), (f"the rows of the union at {_where(node)} do not fit the "
                                          f"{cull_grid.MAX_DATA} vec4 of constant data a shader may hold")
    return most, len(node.children), _operand_words(node, "loop", most, "of one kind", instances.MIN_INSTANCES, outside)


def _grid_union(analysis, node: ShapeNode, corrected: set) -> tuple:
    qualified = 0
    outside = None
    for child in node.children:
        problem = cull_grid.not_a_grid_operand(child, analysis.node(child), corrected)
        if problem is None:
            qualified += 1
        elif outside is None:
            outside = (child, problem)
    if qualified >= cull_grid.MIN_OPERANDS:  # then the union has as many operands
        return 0, 0, None
    return qualified, len(node.children), _operand_words(node, "grid", qualified, "grid operands",
                                                         cull_grid.MIN_OPERANDS, outside)


def _operand_words(node: ShapeNode, form: str, qualified: int, what: str, needed: int,
                   outside: Optional[tuple]) -> str:
    count = len(node.children)
    words = f"the union at {_where(node)} has {count} operands"
    if qualified == 0:
        words += ", none of them one the form can write"
    elif qualified < count:
        words += f", {qualified} {what}"
    words += f", and the form needs {needed} {what} ({OPERAND_WORDS[form]})"
    if outside is not None:
        child, problem = outside
        words += f"; the operand at {_where(child)} is not one: {problem}"
    return words

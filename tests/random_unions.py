"""Random unions of small exact primitives, the big scenes the culled forms' tests compare with
flat, and the scene functions those tests evaluate."""

import numpy as np


def random_union(count: int, seed: int, combinator: str = "union", extra: str = "", tagged: bool = False,
                 spread: float = 0.6, largest: float = 0.12) -> str:
    """``count`` small exact primitives (spheres, boxes, tori, capsules) at random places within
    ``spread`` of the origin, of random sizes up to ``largest``, as operands of ``combinator``;
    ``extra`` is appended to the operands, ``tagged`` gives them the ids 1, 2, 3 in turn."""
    rng = np.random.default_rng(seed)
    shapes = []
    for index in range(count):
        x, y, z = rng.uniform(-spread, spread, 3)
        r = rng.uniform(0.02, largest)
        kind = index % 4
        shape = (f"sphere({r:.4f})" if kind == 0 else f"box(({r:.4f}, {r * 0.7:.4f}, {r * 1.3:.4f}))" if kind == 1
                 else f"torus({r:.4f}, {r * 0.3:.4f})" if kind == 2 else f"capsule((0, 0, 0), (0, {r:.4f}, 0), {r * 0.4:.4f})")
        tag = f" @ id {index % 3 + 1}" if tagged else ""
        shapes.append(f"translate({shape}, ({x:.4f}, {y:.4f}, {z:.4f})){tag}")
    return f"{combinator}(\n    " + ",\n    ".join(shapes) + f"{extra}\n)\n"


def scene_functions(compiled) -> str:
    """The scene functions of a compile result (``sceneSDF``, ``sceneMaterial``, ...) with their
    helpers, in the form its plan writes them, for ``sdflang.gl.evaluate_points``."""
    from sdflang.emit_sdf import emit_scene_functions

    plan = compiled.plan
    helpers, emitted = emit_scene_functions(compiled.scene, True, plan.corrections, plan.hierarchies,
                                            instances=plan.instances)
    return "\n\n".join(helpers.sources() + [f.text() for f in emitted])

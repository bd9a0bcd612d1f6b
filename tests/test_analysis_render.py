"""End to end: what the local correction buys on the twisted cube of figure 5.27.

Three renders through ``sdflang render --view steps --raw`` (the real shader, real GL):

* full steps, ``marcher(step_factor: 1)``: the field as written, which overestimates by up
  to 3.73x: some rays jump through the cube (holes);
* the default, ``step_factor: auto``: the analysis's local correction;
* the reference, ``step_factor: global`` with a generous step limit: every step scaled by
  1/L, which the analysis proves safe, and no pixel stops at the step limit.

Full steps miss pixels that the reference hits, inside the cube's silhouette; the
corrected render (without over-relaxation, which may pass a grazing ray by) misses none
inside it. (The corrected field is a bound, so its hit test
``d < epsilon * t`` accepts points a few epsilon farther out: it may hit silhouette
pixels next to the reference's, never away from them.)
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
from scipy.ndimage import binary_dilation, binary_erosion

ROOT = Path(__file__).parent.parent
SCENE = "\n".join(line for line in (ROOT / "examples" / "fig5_27_twisted_cube.sdf").read_text().splitlines()
                  if not line.startswith("//"))
SIZE = "160x120"


def render(tmp_path: Path, step_factor: str, steps: int, relax: str = "auto", epsilon: float = 0.001) -> np.ndarray:
    scene = tmp_path / f"twisted_{step_factor}_{relax}_{epsilon}.sdf"
    scene.write_text(f"marcher(step_factor: {step_factor}, steps: {steps}, relax: {relax}, epsilon: {epsilon})\n{SCENE}\n")
    raw = tmp_path / f"twisted_{step_factor}_{relax}_{epsilon}.npy"
    process = subprocess.run([sys.executable, "-m", "sdflang", "render", str(scene), "--view", "steps", "--raw", str(raw),
                              "--size", SIZE, "-o", str(tmp_path / f"twisted_{step_factor}.png")],
                             capture_output=True, text=True, cwd=ROOT)
    assert process.returncode == 0, process.stderr
    return np.load(raw)


def test_twisted_cube_has_holes_at_full_steps_and_none_with_the_correction(tmp_path):
    reference = render(tmp_path, "global", 4000)
    assert not (reference[..., 2] > 0.5).any(), "the reference render must converge everywhere"
    truth = reference[..., 1] > 0.5
    assert truth.sum() > 2000

    # A second safe render (the field as written, every step times 0.1 < 1/L) agrees pixel
    # for pixel: the reference's hits are the shape's, not an accident of its settings.
    slow = render(tmp_path, "0.1", 4000)[..., 1] > 0.5
    assert np.array_equal(slow, truth)

    full = render(tmp_path, "1", 1000)[..., 1] > 0.5
    holes = truth & ~full
    assert holes.sum() >= 3, f"full steps should jump through the cube: {holes.sum()} holes"

    corrected = render(tmp_path, "auto", 1000, relax="1")
    assert not (corrected[..., 2] > 0.5).any()
    hit = corrected[..., 1] > 0.5
    # No hole: every pixel inside the reference's silhouette is hit. On the silhouette itself the
    # reference's test |d| < eps t on the field as written may take a ray that passes within eps
    # of the surface outside the cube's box, which the corrected field (never below the distance
    # to that box) and its hit test on the true field (eps / L on the corrected field) do not.
    inside = binary_erosion(truth)
    assert not (inside & ~hit).any(), f"the corrected render misses {(inside & ~hit).sum()} pixels inside the cube"
    assert (truth & ~hit).sum() <= 0.01 * truth.sum(), f"the corrected render misses {(truth & ~hit).sum()} silhouette pixels"
    # Those silhouette misses are the reference's tolerance, not holes: a strict render (epsilon
    # 1e-5, 100 times finer) hits none of them. (The corrected field's local bound, tighter than
    # 1/L, makes its hit test |d / l| < eps / L a test of the field as written at eps l / L < eps.)
    strict = render(tmp_path, "global", 4000, epsilon=0.00001)
    assert not (strict[..., 2] > 0.5).any()
    strict_hit = strict[..., 1] > 0.5
    assert not (strict_hit & ~hit).any(), f"the corrected render misses {(strict_hit & ~hit).sum()} pixels the strict render hits"
    relaxed = render(tmp_path, "auto", 1000)[..., 1] > 0.5  # the default: over-relaxed (Keinert)
    assert not (inside & ~relaxed).any(), f"the over-relaxed render misses {(inside & ~relaxed).sum()} pixels inside"
    extra = hit & ~truth
    assert not (extra & ~binary_dilation(truth, iterations=2)).any(), "extra hits away from the silhouette"
    print(f"twisted cube {SIZE}: reference hits {truth.sum()}, full-step holes {holes.sum()}, corrected holes 0, "
          f"silhouette misses {(truth & ~hit).sum()}, "
          f"corrected extra silhouette hits {extra.sum()}")

#!/usr/bin/env bash
# The GPU frame times of docs/accuracy.md (issues 12 and 13) and docs/showcase.md (issue 14), in
# one folder that a machine with a GPU times with nothing but Python, moderngl (EGL) and numpy:
#
#   bash scripts/gpu_bundle.sh DIR            # here, in a checkout with sdflang installed
#   bash DIR/run.sh OUT [SECONDS] [PARTS]     # on the GPU machine: the timings, into OUT
#
# PARTS is a comma-separated choice of march (the marcher against the thesis's figure 4.5 shader),
# aa (anti-aliasing at 1920x1080 and 1280x720), forms (1 to 1,000 primitives) and forms10k (10,000
# primitives, minutes of driver link), default march,aa,forms; SECONDS is each part's timing
# budget (default 15). SIZE=WxH makes every part render at that size (a smoke test on llvmpipe:
# SIZE=64x36). Then, back here, keep the run with the card's name and the commit in the note:
#
#   python scripts/gpu_analysis_buys.py record OUT/gpu_times.json "NOTE"
#   python scripts/scene_forms.py record OUT/scene_forms.json "NOTE"
#   python scripts/aa_cost.py record OUT/aa_gpu.json "NOTE" && python scripts/render_showcase.py --page
#   python scripts/accuracy_report.py report
set -euo pipefail
bundle=${1:?usage: bash scripts/gpu_bundle.sh DIR}
root="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$bundle"
old="$(mktemp -d)"
trap 'rm -rf "$old"' EXIT
# The marcher before it used the analysis (96f8ef8): the old_* cases of "what the analysis buys".
git -C "$root" archive 96f8ef8 sdflang templates grammar | tar -x -C "$old"
python3 "$root/scripts/gpu_analysis_buys.py" prepare "$bundle/march" --old "$old"
python3 "$root/scripts/aa_cost.py" bundle "$bundle/aa" --what-if
python3 "$root/scripts/scene_forms.py" prepare "$bundle/forms"
cat > "$bundle/run.sh" <<'RUN'
#!/usr/bin/env bash
# Times this bundle (scripts/gpu_bundle.sh): bash run.sh OUT [SECONDS] [PARTS]
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out=${1:?usage: bash run.sh OUT [SECONDS] [PARTS]}; seconds=${2:-15}; parts=",${3:-march,aa,forms},"
mkdir -p "$out"
# Drivers' shader caches off: a cached program links in no time.
export OUT="$out" PYTHONUNBUFFERED=1 MESA_SHADER_CACHE_DISABLE=true MESA_GLSL_CACHE_DISABLE=true __GL_SHADER_DISK_CACHE=0
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm --format=csv > "$out/card.txt"
if [[ $parts == *,march,* ]]; then
    SDF_SIZE=${SIZE:-1920x1080} python3 "$here/march/gpu_analysis_buys.py" time "$here/march" "$seconds" > "$out/march.log" 2>&1
    echo "march: $? ($out/gpu_times.json)"
fi
if [[ $parts == *,aa,* ]]; then
    python3 "$here/aa/aa_cost.py" time "$here/aa" --sizes "${SIZE:-1920x1080,1280x720}" --seconds "$seconds" \
        --json "$out/aa_gpu.json" > "$out/aa.log" 2>&1
    echo "aa: $? ($out/aa_gpu.json)"
fi
if [[ $parts == *,forms,* ]]; then
    python3 "$here/forms/scene_forms.py" time "$here/forms" --out "$out" --counts 1,10,100,1000 \
        --size "${SIZE:-1920x1080}" --seconds "$seconds" --timeout 60 > "$out/forms.log" 2>&1
    echo "forms: $? ($out/scene_forms.json)"
fi
if [[ $parts == *,forms10k,* ]]; then
    mkdir -p "$out/10k"
    python3 "$here/forms/scene_forms.py" time "$here/forms" --out "$out/10k" --counts 10000 \
        --size "${SIZE:-1920x1080}" --seconds "$seconds" --timeout 300 > "$out/forms10k.log" 2>&1
    echo "forms10k: $? ($out/10k/scene_forms.json)"
fi
RUN
echo "bundle in $bundle ($(du -sh "$bundle" | cut -f1)): bash $bundle/run.sh OUT [SECONDS] [PARTS]"

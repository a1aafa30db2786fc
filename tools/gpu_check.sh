#!/usr/bin/env bash
# GPU check: the `gpu` tests, the 3D benchmark and the render rate on a CUDA machine, in
# under 8 minutes (GPU_CHECK_T_TOTAL).
#
# For a machine with an NVIDIA GPU, Python 3.12 (with numpy, h5py, pytest, matplotlib,
# imageio, PyYAML and tqdm installed for that Python), no Taichi and no internet.  Taichi
# and dill come from wheels placed beside the tree, in ./wheels/ (untracked: .gitignore
# lists it).  Fetch them on a machine with internet, from the repository root:
#
#   pip download taichi==1.7.4 dill --no-deps --only-binary=:all: --python-version 3.12 \
#       --implementation cp --platform manylinux_2_27_x86_64 -d wheels
#
# (56.4 MB together; with the tracked tree, about 66 MB travel, under a 64 MiB limit on
# what may be copied.)  Taichi's own dependencies (numpy, colorama, rich) must be on the
# GPU machine already, or be fetched the same way.  Then, on the GPU machine, from the
# repository root:
#
#   bash tools/gpu_check.sh            # writes media/benchmark_gpu.md and gpu_check.log
#
# Nothing is installed into that Python (GPU_CHECK_PYTHON, default python3) and nothing
# is built: the wheels are unpacked into a folder of their own, .gpu-site/ (untracked),
# with pip's --target, and every stage runs that Python with the folder and this tree on
# PYTHONPATH.  The tree is importable as it is once taichi_sph/scenes points at scenes/
# (where an install maps it): the script makes that link if it is missing and removes
# it at the end.  (No venv: where python3 is itself a venv's interpreter, a venv made
# from it sees the base interpreter's packages, not that venv's; and no build, which
# would need a recent setuptools there.)  Where the machine has no Vulkan loader (GGUI
# needs one), GPU_CHECK_DEBS names a folder of .deb packages (libvulkan1 ...) to unpack
# into / first; see docs/gpu.md.
#
# Stages, each time-boxed with `timeout` (seconds: GPU_CHECK_T_SETUP, _T_TESTS,
# _T_BENCH, _T_RENDER; and all of them together within GPU_CHECK_T_TOTAL, 470 s: a stage
# gets what is left of that where it is less than its own box): the wheels and an import check of what the package needs;
# `pytest -m gpu` (Sod 1D/2D/3D accuracy and conservation, cpu vs cuda in f32, a
# headless GGUI frame); `taichi-sph bench` at
# 1e5, 1e6 and 1e7 particles in 3D, f32, mg83 then cd10; frames/s of movie frames drawn
# on the device from the fields of 1e6 particles in 2D (benchmarks/render_cost.py --fps;
# through GGUI where the machine has a Vulkan driver, else reading the image field; the
# target is >= 30 frames/s).  A stage that fails or runs
# out of time is reported and the next one still runs; the exit status is that of the
# first failure.  GPU_CHECK_ARCH=vulkan runs the same on a Vulkan device.
set -u
cd "$(dirname "$0")/.."
ARCH=${GPU_CHECK_ARCH:-cuda}
T_SETUP=${GPU_CHECK_T_SETUP:-60}
T_TESTS=${GPU_CHECK_T_TESTS:-200}
T_BENCH=${GPU_CHECK_T_BENCH:-150}
T_RENDER=${GPU_CHECK_T_RENDER:-60}
T_TOTAL=${GPU_CHECK_T_TOTAL:-470}
SIZES=${GPU_CHECK_SIZES:-1e5,1e6,1e7}
RENDER_N=${GPU_CHECK_RENDER_PARTICLES:-1e6}
PY=${GPU_CHECK_PYTHON:-python3}
SITE=$PWD/.gpu-site
WHEELS=${GPU_CHECK_WHEELS:-wheels}
LOG=gpu_check.log
export ARCH SIZES RENDER_N PY SITE WHEELS   # the stage functions run in a child bash
export PYTHONPATH="$SITE:$PWD${PYTHONPATH:+:$PYTHONPATH}"
# taichi_sph.scenes is scenes/ (pyproject.toml maps it): a link makes the tree importable
if [ ! -e taichi_sph/scenes ]; then
    ln -s ../scenes taichi_sph/scenes && trap 'rm -f taichi_sph/scenes' EXIT
fi
# NVIDIA's Vulkan driver where the loader would not find it on its own (a container that
# mounts the driver under /usr/local/nvidia): GGUI's headless window needs it
NV_ICD=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
if [ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" ] && [ -f "$NV_ICD" ] \
        && ! ls /usr/share/vulkan/icd.d/nvidia_icd*.json /etc/vulkan/icd.d/nvidia_icd*.json \
        > /dev/null 2>&1; then
    export VK_DRIVER_FILES=$NV_ICD
fi
OUT=media/benchmark_gpu.md
status=0
: > "$LOG"

stage() {          # stage NAME SECONDS COMMAND...: run it time-boxed, log, keep going
    local name=$1 secs=$2
    shift 2
    local t0=$SECONDS rc left=$((T_TOTAL - SECONDS - 15))  # 15 s: the kill and the report
    [ "$left" -lt "$secs" ] && secs=$left
    if [ "$secs" -lt 10 ]; then
        echo "== $name: not run, the ${T_TOTAL}s of the whole check are spent" | tee -a "$LOG"
        [ $status -eq 0 ] && status=124
        return 124
    fi
    echo "== $name (at most ${secs}s)" | tee -a "$LOG"
    if declare -F "$1" > /dev/null; then      # a function of this script: in a child bash
        export -f "$1"
        timeout --kill-after=10 "$secs" bash -c '"$@"' _ "$@" >> "$LOG" 2>&1
    else
        timeout --kill-after=10 "$secs" "$@" >> "$LOG" 2>&1
    fi
    rc=$?
    if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
        echo "   $name: out of time after $((SECONDS - t0))s" | tee -a "$LOG"
    elif [ $rc -ne 0 ]; then
        echo "   $name: failed (exit $rc) after $((SECONDS - t0))s; see $LOG" | tee -a "$LOG"
    else
        echo "   $name: ok in $((SECONDS - t0))s" | tee -a "$LOG"
    fi
    [ $rc -ne 0 ] && [ $status -eq 0 ] && status=$rc
    return $rc
}

setup() {
    if [ -n "${GPU_CHECK_DEBS:-}" ] && ! ldconfig -p | grep -q libvulkan; then
        for f in "$GPU_CHECK_DEBS"/*.deb; do dpkg -x "$f" / || return 1; done
        ldconfig
    fi
    if ! ls "$WHEELS"/taichi-1.7.4-*.whl > /dev/null 2>&1; then
        echo "no taichi wheel in $WHEELS/: see the header of tools/gpu_check.sh"
        return 2
    fi
    rm -rf "$SITE"
    "$PY" -m pip install -q --no-index --no-deps --no-compile --no-cache-dir \
        --target "$SITE" "$WHEELS"/taichi-1.7.4-*.whl "$WHEELS"/dill-*.whl || return 1
    "$PY" - <<'PYEOF' || return 1
import importlib, sys
missing = []
for name in ("numpy", "h5py", "pytest", "matplotlib", "imageio", "yaml", "tqdm",
             "colorama", "rich", "dill", "taichi", "taichi_sph.scenes"):
    try:
        importlib.import_module(name)
    except Exception as e:          # a broken install reads as missing, with its reason
        missing.append(f"{name} ({e})")
if missing:
    sys.exit("missing for " + sys.executable + ": " + ", ".join(missing))
import numpy, taichi
print("python", sys.version.split()[0], "numpy", numpy.__version__,
      "taichi", ".".join(map(str, taichi.__version__)))
PYEOF
    nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader || true
}

bench() {          # bench VISCOSITY FILE
    "$PY" -m taichi_sph bench --archs "$ARCH" --precisions f32 --dims 3 \
        --gpu-sizes "$SIZES" --viscosity "$1" --steps 10 --repeats 1 --out "$2"
}

stage setup "$T_SETUP" setup || { echo "setup failed: nothing else can run"; exit $status; }
export TAICHI_SPH_GPU_ARCH=$ARCH
stage "pytest -m gpu" "$T_TESTS" \
    "$PY" -m pytest -m gpu -q -p no:cacheprovider tests/test_gpu.py
mkdir -p media
tmp=$(mktemp -d)
export tmp
for visc in mg83 cd10; do
    stage "bench $visc" "$T_BENCH" bench "$visc" "$tmp/$visc.md"
done
render_fps() {     # render_fps [--no-ggui]
    "$PY" benchmarks/render_cost.py --fps 30 --particles "$RENDER_N" --arch "$ARCH" \
        --precision f32 --out "$tmp/render.md" "$@"
}
# through GGUI first; where a headless GGUI window cannot start, the image field itself
stage "render frames/s" "$T_RENDER" render_fps \
    || stage "render frames/s without GGUI" "$T_RENDER" render_fps --no-ggui
{
    echo "# GPU benchmark ($ARCH, 3D Sod tubes, f32)"
    echo
    gpu=$(nvidia-smi --query-gpu=name --format=csv,noheader 2>/dev/null | head -1)
    echo "Written by tools/gpu_check.sh on $(date -u +%Y-%m-%d) (${gpu:-$ARCH})."
    for visc in mg83 cd10; do
        echo
        echo "## $visc"
        echo
        if [ -s "$tmp/$visc.md" ]; then
            cat "$tmp/$visc.md"
        else       # the sizes that finished before the stage stopped, from its log
            echo "(the stage did not finish: the sizes it measured, from gpu_check.log)"
            echo
            awk -v s="== bench $visc " 'index($0, s) == 1 {on = 1; next}
                on && /^== / {on = 0} on && /particle-steps\/s$/ {print "    " $0}' "$LOG"
        fi
    done
    echo
    echo "## Movie frames drawn on the device (2D, $RENDER_N particles, density + AV heating)"
    echo
    cat "$tmp/render.md" 2>/dev/null || echo "(no result: see gpu_check.log)"
} > "$OUT"
rm -rf "$tmp"
echo "wrote $OUT; log in $LOG; total ${SECONDS}s"
exit $status

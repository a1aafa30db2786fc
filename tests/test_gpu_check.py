"""tools/gpu_check.sh without a GPU: what it does before any stage needs one."""
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _tree(tmp_path):
    (tmp_path / "tools").mkdir()
    shutil.copy(ROOT / "tools" / "gpu_check.sh", tmp_path / "tools")
    (tmp_path / "taichi_sph").mkdir()
    (tmp_path / "scenes").mkdir()
    return tmp_path


def test_without_the_wheels_it_stops_at_the_setup_and_says_where_to_get_them(tmp_path):
    tree = _tree(tmp_path)
    r = subprocess.run(["bash", "tools/gpu_check.sh"], cwd=tree, capture_output=True,
                       text=True, timeout=60,
                       env={"PATH": "/usr/bin:/bin", "GPU_CHECK_WHEELS": str(tree / "none")})
    assert r.returncode == 2, r.stdout + r.stderr
    assert "setup failed: nothing else can run" in r.stdout
    log = (tree / "gpu_check.log").read_text()
    assert f"no taichi wheel in {tree / 'none'}/" in log and "header of tools/gpu_check.sh" in log
    # the link that makes the tree importable is made for the run and removed after it,
    # and no result file is written
    assert not (tree / "taichi_sph" / "scenes").is_symlink()
    assert not (tree / "media" / "benchmark_gpu.md").exists()


def test_a_link_of_the_users_own_is_left_alone(tmp_path):
    tree = _tree(tmp_path)
    (tree / "taichi_sph" / "scenes").symlink_to("../scenes")
    subprocess.run(["bash", "tools/gpu_check.sh"], cwd=tree, capture_output=True, text=True,
                   timeout=60, env={"PATH": "/usr/bin:/bin",
                                    "GPU_CHECK_WHEELS": str(tree / "none")})
    assert (tree / "taichi_sph" / "scenes").is_symlink()

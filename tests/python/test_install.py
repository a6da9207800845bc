"""`cmake --install` puts the module where the Python it was built for imports it."""
import os
import pathlib
import subprocess
import sys

from conftest import SOURCE_DIR


def test_the_installed_module_imports_from_the_prefix(fresh_dir):
    build = os.environ["LAMINA_BUILD_DIR"]
    subdir = os.environ["LAMINA_PYTHON_INSTALL_DIR"]
    subprocess.run(["cmake", "--install", build, "--prefix", str(fresh_dir), "--component",
                    "python"], check=True, capture_output=True, timeout=120)
    site = fresh_dir / subdir
    assert list(site.glob("lamina.*.so"))
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    probe = subprocess.run(
        [sys.executable, "-c",
         "import lamina; print(lamina.__file__); print(lamina.Scene(%r).name)"
         % str(SOURCE_DIR / "scenes" / "drape.json")],
        env=env, capture_output=True, text=True, timeout=60)
    assert probe.returncode == 0, probe.stderr
    where, name = probe.stdout.split()
    assert pathlib.Path(where).parent == site and name == "drape"

"""The C kernels under AddressSanitizer and UndefinedBehaviorSanitizer.

The three extensions of src/setup.py (the camera's loops, the scan runs, the control step) are
built once more with -fsanitize=address,undefined into a temporary package, and their tests
(each kernel against its Python definition, and the fuzz test of arbitrary readings) run
against that build in a subprocess, the sanitizer runtime preloaded into the interpreter. Any
sanitizer report fails the test: an out-of-bounds access, an overflow, a bad cast of a float.
"""

import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

REPO = Path(__file__).resolve().parents[2]
SANITIZE = '-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer'
#: The tests that drive the kernels: compiled against Python, and arbitrary input.
KERNEL_TESTS = ['tests/core/controller/test_control_kernel.py',
                'tests/core/controller/test_perception.py',
                'tests/core/controller/test_readings.py',
                'tests/core/world/test_camera.py',
                'tests/core/controller/test_fuzz.py']
MODULES = ('sbot_core.world._camera', 'sbot_core.controller._perception',
           'sbot_core.controller._control')

pytestmark = pytest.mark.slow


def _asan_runtime() -> str:
    found = subprocess.run(['gcc', '-print-file-name=libasan.so'], capture_output=True,
                           text=True).stdout.strip()
    assert os.path.isabs(found), 'gcc has no AddressSanitizer runtime (libasan)'
    return found


@pytest.mark.skipif(shutil.which('gcc') is None, reason='no gcc to build with')
def test_the_kernels_pass_their_tests_under_address_and_undefined_sanitizers(tmp_path):
    lib = tmp_path / 'lib'
    shutil.copytree(REPO / 'src' / 'sbot_core', lib / 'sbot_core',
                    ignore=shutil.ignore_patterns('*.so', '__pycache__'))
    build = subprocess.run(
        [sys.executable, 'setup.py', '-q', 'build_ext', '--build-lib', str(lib),
         '--build-temp', str(tmp_path / 'objects')], cwd=REPO / 'src', capture_output=True,
        text=True, timeout=900,
        env={**os.environ, 'CFLAGS': SANITIZE, 'LDFLAGS': '-fsanitize=address,undefined'})
    assert build.returncode == 0, build.stderr
    assert len(list(lib.rglob('_*.so'))) == len(MODULES)

    env = {**os.environ, 'LD_PRELOAD': _asan_runtime(),
           'PYTHONPATH': os.pathsep.join([str(lib), str(REPO / 'tests')]),
           # CPython's own allocations are not this test's: no leak report; stop at the first
           # error of either sanitizer.
           'ASAN_OPTIONS': 'detect_leaks=0:halt_on_error=1',
           'UBSAN_OPTIONS': 'print_stacktrace=1:halt_on_error=1'}
    probe = subprocess.run(
        [sys.executable, '-c', f'import importlib\nfor m in {MODULES!r}:\n'
         '    print(importlib.import_module(m).__file__)'],
        capture_output=True, text=True, env=env, timeout=120)
    assert probe.returncode == 0, probe.stderr
    assert all(Path(f).is_relative_to(lib) for f in probe.stdout.split()), probe.stdout

    # Without the suite's conftest (which would put src/ first on the path): these tests need
    # none of its fixtures.
    run = subprocess.run(
        [sys.executable, '-m', 'pytest', '-q', '--noconftest', '-p', 'no:cacheprovider',
         '-o', 'addopts=', *KERNEL_TESTS], cwd=REPO, capture_output=True, text=True, env=env,
        timeout=3000)
    report = run.stdout + run.stderr
    assert 'runtime error:' not in report and 'Sanitizer' not in report, report[-6000:]
    assert run.returncode == 0, report[-6000:]
    assert ' passed' in run.stdout and ' skipped' not in run.stdout, run.stdout[-2000:]

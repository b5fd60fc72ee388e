"""The core's compiled kernels; everything else is in pyproject.toml."""

from setuptools import Extension, setup

#: No fused multiply-add: every product and sum rounded as numpy and Python round it
#: (bit-identical to the references the tests compare against).
COMPILE_ARGS = ['-O2', '-ffp-contract=off', '-std=c11', '-Wall', '-Wextra',
                '-Wno-unused-parameter']

setup(ext_modules=[
    Extension('sbot_core._kernels', ['sbot_core/_kernels.c'], depends=['sbot_core/_scan_runs.h'],
              extra_compile_args=COMPILE_ARGS),
    Extension('sbot_core._control', ['sbot_core/_control.c'],
              depends=['sbot_core/_scan_runs.h'], extra_compile_args=COMPILE_ARGS),
])

"""The core's compiled kernels; everything else is in pyproject.toml."""

from setuptools import Extension, setup

#: No fused multiply-add: every product and sum rounded as numpy and Python round it
#: (bit-identical to the references the tests compare against).
COMPILE_ARGS = ['-O2', '-ffp-contract=off', '-std=c11', '-Wall', '-Wextra',
                '-Wno-unused-parameter']

HEADERS = ['sbot_core/_buffer_format.h', 'sbot_core/_scan_runs.h']

setup(ext_modules=[
    Extension('sbot_core._kernels', ['sbot_core/_kernels.c'], depends=HEADERS,
              extra_compile_args=COMPILE_ARGS),
    Extension('sbot_core._control', ['sbot_core/_control.c'], depends=HEADERS,
              extra_compile_args=COMPILE_ARGS),
])

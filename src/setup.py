"""The core's compiled kernels; everything else is in pyproject.toml."""

from setuptools import Extension, setup

setup(ext_modules=[Extension(
    'sbot_core._kernels', ['sbot_core/_kernels.c'],
    # No fused multiply-add: every product and sum rounded as numpy rounds it (bit-identical
    # to the numpy references the tests compare against).
    extra_compile_args=['-O2', '-ffp-contract=off', '-std=c11', '-Wall', '-Wextra',
                        '-Wno-unused-parameter'])])

"""The core's compiled kernels; everything else is in pyproject.toml."""

from setuptools import Extension, setup

#: No fused multiply-add: every product and sum rounded as numpy and Python round it
#: (bit-identical to the references the tests compare against).
COMPILE_ARGS = ['-O2', '-ffp-contract=off', '-std=c11', '-Wall', '-Wextra',
                '-Wno-unused-parameter']

HEADERS = ['include/buffer_format.h', 'include/scan_runs.h']


def extension(name: str) -> Extension:
    """sbot_core.<package>._<module> from sbot_core/<package>/_<module>.c."""
    return Extension(name, [name.replace('.', '/') + '.c'], depends=HEADERS,
                     include_dirs=['include'], extra_compile_args=COMPILE_ARGS)


setup(ext_modules=[extension('sbot_core.world._camera'),
                   extension('sbot_core.controller._perception'),
                   extension('sbot_core.controller._control')])

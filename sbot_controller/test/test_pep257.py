# Copyright 2026 Swarm chain-formation team
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""ament_pep257 over the package (colcon test), with the project's docstring convention.

The project's docstrings start with their summary on the first line, say why rather than
what (so not always in the imperative), may wrap the summary over lines, and may begin with an
identifier in its own case: D205, D208, D209, D213, D400, D401, D403, D415 are not checked.
"""

from ament_pep257.main import main
import pytest

CONVENTION = ['--add-ignore', 'D205', 'D208', 'D209', 'D213', 'D400', 'D401', 'D403', 'D415']


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    assert main(argv=['.', 'test', *CONVENTION]) == 0, 'Found code style errors / warnings'

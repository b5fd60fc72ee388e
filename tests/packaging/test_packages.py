"""The workspace as a stock ROS 2 install meets it: every package colcon finds from the
repository root, every import each package makes declared in its package.xml, and a colcon
build from the root that builds the core with its C extensions."""

import ast
from pathlib import Path
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

REPO = Path(__file__).resolve().parents[2]
#: package -> (folder, Python package folder)
PACKAGES = {'sbot_core': ('src', 'src/sbot_core'), 'sbot_sim': ('sbot_sim', 'sbot_sim/sbot_sim'),
            'sbot_controller': ('sbot_controller', 'sbot_controller/sbot_controller'),
            'experiment_manager': ('experiment_manager',
                                   'experiment_manager/experiment_manager')}
#: imported module -> its rosdep key (ROS packages are their own keys)
ROSDEP = {'numpy': 'python3-numpy', 'yaml': 'python3-yaml', 'pybullet': 'python3-pybullet-pip',
          'rosbags': 'python3-rosbags-pip', 'mcap': 'python3-mcap-pip',
          'matplotlib': 'python3-matplotlib',
          'PIL': 'python3-pil', 'psutil': 'python3-psutil', 'tqdm': 'python3-tqdm',
          'dask': 'python3-dask-pip', 'distributed': 'python3-distributed-pip'}
ROS_PACKAGES = {'rclpy', 'rcl_interfaces', 'builtin_interfaces', 'std_msgs', 'std_srvs',
                'geometry_msgs', 'rosgraph_msgs', 'visualization_msgs', 'ament_index_python',
                'rosidl_runtime_py', 'swarm_interfaces', 'sbot_core', 'sbot_sim',
                'sbot_controller', 'launch', 'launch_ros'}
#: (package, module) imported but deliberately not a dependency, and why.
NOT_DEPENDENCIES = {
    ('sbot_core', 'rcl_interfaces'): 'fields.ros_descriptor, called only by the ROS nodes',
    ('sbot_core', 'compression'): 'zstd chunks of foreign MCAP files, optional (3.14+)',
    ('sbot_core', 'backports'): 'zstd chunks of foreign MCAP files, optional',
    ('sbot_core', 'lz4'): 'lz4 chunks of foreign MCAP files, optional',
}


def imports(folder: Path) -> set[str]:
    found = set()
    for path in folder.rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                found.update(alias.name.split('.')[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.split('.')[0])
    return found


def declared(package_xml: Path) -> set[str]:
    root = ET.parse(package_xml).getroot()
    return {e.text for e in root if e.tag in ('depend', 'exec_depend', 'build_depend')}


@pytest.mark.parametrize('package', PACKAGES)
def test_every_import_is_declared_in_package_xml(package):
    folder, code = PACKAGES[package]
    deps = declared(REPO / folder / 'package.xml')
    missing = []
    used = imports(REPO / code)
    if (REPO / folder / 'launch').is_dir():     # its launch files run with its dependencies
        used |= imports(REPO / folder / 'launch')
    for module in sorted(used - set(sys.stdlib_module_names) - {package}):
        if (package, module) in NOT_DEPENDENCIES:
            continue
        key = module if module in ROS_PACKAGES else ROSDEP.get(module)
        assert key is not None, f'{package} imports {module}: add its rosdep key to ROSDEP'
        if key not in deps:
            missing.append(f'{module} ({key})')
    assert not missing, f'{package}/package.xml does not declare: {", ".join(missing)}'


def test_pip_keys_that_rosdistro_lacks_are_in_the_workspace_rosdep_file():
    import yaml
    ours = yaml.safe_load((REPO / 'rosdep' / 'sbot.yaml').read_text())
    pip_keys = set()
    for folder, _ in PACKAGES.values():
        keys = declared(REPO / folder / 'package.xml')
        pip_keys |= {key for key in keys if key.endswith('-pip')}
    assert pip_keys, 'no package declares a pip dependency'
    assert not pip_keys - set(ours), f'rosdep/sbot.yaml lacks {sorted(pip_keys - set(ours))}'


def _copy_of_the_repository(dest: Path) -> Path:
    files = subprocess.run(['git', 'ls-files', '-co', '--exclude-standard'], cwd=REPO,
                           capture_output=True, text=True, check=True).stdout.split()
    for name in files:
        if (REPO / name).is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, dest / name)
    return dest


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.timeout(2400)      # a build of the interfaces from scratch, then the lint tests
def test_colcon_lists_and_builds_the_workspace_from_its_root(tmp_path):
    """What a ROS user types first: colcon list, colcon build and colcon test in the
    repository root."""
    root = _copy_of_the_repository(tmp_path / 'ws')
    venv = Path(sys.prefix)
    env = {'PATH': f'{venv}/bin:/usr/bin:/bin', 'HOME': str(tmp_path),
           'AMENT_PREFIX_PATH': str(venv), 'CMAKE_PREFIX_PATH': str(venv)}
    listed = subprocess.run(['colcon', 'list', '--names-only'], cwd=root, env=env,
                            capture_output=True, text=True, timeout=120)
    assert listed.returncode == 0 and 'ERROR' not in listed.stderr, listed.stderr
    assert sorted(listed.stdout.split()) == sorted(['swarm_interfaces', *PACKAGES])
    built = subprocess.run(
        ['colcon', 'build', '--cmake-args', f'-DPython3_EXECUTABLE={sys.executable}',
         '-DBUILD_TESTING=OFF'], cwd=root, env=env, capture_output=True, text=True,
        timeout=900)
    assert built.returncode == 0, built.stdout[-3000:] + built.stderr[-3000:]
    site = root / 'install' / 'sbot_core' / 'lib' / 'python3.11' / 'site-packages'
    for extension in ('world/_camera', 'controller/_perception', 'controller/_control'):
        assert list(site.glob(f'sbot_core/{extension}.*.so')), extension
    for package, exe in (('sbot_sim', 'sim'), ('sbot_controller', 'controller'),
                         ('experiment_manager', 'experiment')):
        assert (root / 'install' / package / 'lib' / package / exe).exists(), exe
    for share in ('sbot_core', 'sbot_sim', 'sbot_controller', 'experiment_manager'):
        assert (root / 'install' / share / 'share' / 'ament_index' / 'resource_index' /
                'packages' / share).exists(), share
    share = root / 'install' / 'experiment_manager' / 'share' / 'experiment_manager'
    for installed in ('launch/trial.launch.py', 'launch/controller.launch.py',
                      'launch/sim.launch.py', 'rviz/swarm.rviz', 'foxglove/swarm_layout.json'):
        assert (share / installed).is_file(), installed
    # Each Python package's lint tests, as ament packages have them.
    tested = subprocess.run(['colcon', 'test', '--packages-skip', 'swarm_interfaces'],
                            cwd=root, env=env, capture_output=True, text=True, timeout=900)
    assert tested.returncode == 0, tested.stdout[-3000:] + tested.stderr[-3000:]
    results = subprocess.run(['colcon', 'test-result', '--verbose'], cwd=root, env=env,
                             capture_output=True, text=True, timeout=120)
    assert results.returncode == 0, results.stdout[-3000:]
    summary = results.stdout.strip().splitlines()[-1]
    assert summary == f'Summary: {2 * len(PACKAGES)} tests, 0 errors, 0 failures, 0 skipped', \
        results.stdout[-3000:]

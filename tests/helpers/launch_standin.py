"""A small stand-in of the `launch` and `launch_ros` API, for the launch files' tests.

No launch wheel exists for this environment, so the launch files run against this: the
classes they use, with the real ones' keyword names (a misspelt one is a TypeError here, as
it is there), and `run`, which does what `ros2 launch FILE name:=value ...` does up to
starting processes: declare the arguments (a given one overrides its default, an undeclared
one is an error), perform the substitutions, execute the OpaqueFunctions, and return the Node
actions that would be started.
"""

from collections.abc import Mapping
import importlib.util
from pathlib import Path
import sys
import types

import yaml


class LaunchContext:
    def __init__(self, configurations: Mapping[str, str]) -> None:
        self.launch_configurations = dict(configurations)


class SubstitutionFailure(Exception):
    """launch.substitutions.substitution_failure.SubstitutionFailure."""


class LaunchDescription:
    def __init__(self, initial_entities=None, *, deprecated_reason=None) -> None:
        self.entities = list(initial_entities or [])


class DeclareLaunchArgument:
    def __init__(self, name: str, *, default_value=None, description=None, choices=None,
                 **kwargs) -> None:
        if not isinstance(name, str) or not name:
            raise TypeError('DeclareLaunchArgument: name must be a non-empty string')
        if choices is not None and default_value is not None and default_value not in choices:
            raise RuntimeError(f'default value {default_value!r} of {name} not in choices')
        self.name, self.default_value = name, default_value
        self.description, self.choices = description, choices


class LaunchConfiguration:
    def __init__(self, variable_name: str, *, default=None) -> None:
        self.variable_name, self.default = variable_name, default

    def perform(self, context: LaunchContext) -> str:
        if self.variable_name in context.launch_configurations:
            return context.launch_configurations[self.variable_name]
        if self.default is not None:
            return self.default
        raise SubstitutionFailure(f"launch configuration '{self.variable_name}' does not exist")


class OpaqueFunction:
    def __init__(self, *, function, args=None, kwargs=None, **rest) -> None:
        if not callable(function):
            raise TypeError('OpaqueFunction: function must be callable')
        self.function, self.args, self.kwargs = function, list(args or []), dict(kwargs or {})

    def execute(self, context: LaunchContext):
        return self.function(context, *self.args, **self.kwargs)


#: launch.actions.ExecuteProcess's keyword arguments that a Node passes on.
EXECUTE_PROCESS_KEYWORDS = frozenset({
    'cwd', 'env', 'additional_env', 'shell', 'sigterm_timeout', 'sigkill_timeout',
    'emulate_tty', 'output', 'output_format', 'cached_output', 'log_cmd', 'on_exit', 'respawn',
    'respawn_delay', 'respawn_max_retries', 'prefix', 'name'})


class Node:
    """launch_ros.actions.Node: what it would start, as given."""

    def __init__(self, *, executable, package=None, name=None, namespace=None, exec_name=None,
                 parameters=None, remappings=None, ros_arguments=None, arguments=None,
                 **kwargs) -> None:
        unknown = set(kwargs) - EXECUTE_PROCESS_KEYWORDS
        if unknown:
            raise TypeError(f'Node: unexpected keyword arguments {sorted(unknown)}')
        if parameters is not None and not isinstance(parameters, list):
            raise TypeError('Node: parameters must be a list')
        for item in parameters or []:
            if not isinstance(item, (str, Path, dict)):
                raise TypeError(f'Node: a parameter entry is a file or a dict, not {item!r}')
        self.package, self.executable, self.node_name = package, executable, name
        self.namespace, self.parameters = namespace, list(parameters or [])
        self.arguments, self.remappings = list(arguments or []), list(remappings or [])
        self.ros_arguments, self.kwargs = list(ros_arguments or []), kwargs


def modules() -> dict[str, types.ModuleType]:
    """The fake modules, by import name."""
    def module(name: str, **members) -> types.ModuleType:
        made = types.ModuleType(name)
        made.__dict__.update(members)
        return made
    actions = module('launch.actions', DeclareLaunchArgument=DeclareLaunchArgument,
                     OpaqueFunction=OpaqueFunction)
    substitutions = module('launch.substitutions', LaunchConfiguration=LaunchConfiguration)
    launch = module('launch', LaunchDescription=LaunchDescription, LaunchContext=LaunchContext,
                    actions=actions, substitutions=substitutions)
    ros_actions = module('launch_ros.actions', Node=Node)
    launch_ros = module('launch_ros', actions=ros_actions)
    return {'launch': launch, 'launch.actions': actions, 'launch.substitutions': substitutions,
            'launch_ros': launch_ros, 'launch_ros.actions': ros_actions}


def install(monkeypatch) -> None:
    """Put the stand-in in sys.modules for one test."""
    for name, made in modules().items():
        monkeypatch.setitem(sys.modules, name, made)


def load(path: Path) -> types.ModuleType:
    """Import a launch file as `ros2 launch` does (by path, under a name of its own)."""
    spec = importlib.util.spec_from_file_location(f'launch_file_{path.stem.split(".")[0]}',
                                                  path)
    found = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(found)
    return found


def declared(description: LaunchDescription) -> dict[str, DeclareLaunchArgument]:
    return {e.name: e for e in description.entities if isinstance(e, DeclareLaunchArgument)}


def run(path: Path, arguments: Mapping[str, str] | None = None) -> list[Node]:
    """The Node actions `ros2 launch PATH name:=value ...` would start."""
    description = load(path).generate_launch_description()
    assert isinstance(description, LaunchDescription), 'not a LaunchDescription'
    given = dict(arguments or {})
    known = declared(description)
    undeclared = set(given) - set(known)
    if undeclared:
        raise KeyError(f'{path.name} declares no argument {sorted(undeclared)}')
    context = LaunchContext({})
    nodes: list[Node] = []

    def visit(entities) -> None:
        for entity in entities or []:
            if isinstance(entity, DeclareLaunchArgument):
                if entity.name in given:
                    value = given[entity.name]
                elif entity.default_value is not None:
                    value = entity.default_value
                else:
                    raise RuntimeError(f"required launch argument '{entity.name}' not given")
                if entity.choices is not None and value not in entity.choices:
                    raise RuntimeError(f'{entity.name}:={value} is not one of {entity.choices}')
                context.launch_configurations[entity.name] = value
            elif isinstance(entity, OpaqueFunction):
                visit(entity.execute(context))
            elif isinstance(entity, Node):
                nodes.append(entity)
            else:
                raise TypeError(f'the stand-in does not know {type(entity).__name__}')
    visit(description.entities)
    return nodes


def command(node, params_dir) -> list[str]:
    """What launch_ros.actions.Node execs: the executable, its arguments, then --ros-args with
    the namespace and one --params-file per entry (a dict written as a `/**` file)."""
    from experiment_manager.graph.processes import executable
    cmd = [str(executable(node.package, node.executable)), *node.arguments, '--ros-args']
    if node.namespace:
        cmd += ['-r', f'__ns:={node.namespace}']
    for i, entry in enumerate(node.parameters):
        if isinstance(entry, dict):
            path = params_dir / f'launch_params_{id(node)}_{i}.yaml'
            path.write_text(yaml.safe_dump({'/**': {'ros__parameters': entry}}))
            entry = path
        cmd += ['--params-file', str(entry)]
    return cmd

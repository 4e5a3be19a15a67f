# Copyright 2026 pm_joint_ros developers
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

"""Scenario files: where they are found, and reading and checking them.

A scenario file is a ROS 2 parameter file (``node: ros__parameters: ...``, with ``/**`` for values
shared by both nodes). The offline study reads it with :func:`load_scenario`; the nodes get the
same file from rcl, and check it with the same specs and builders (``parameters.py``).
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Sequence, Union

import yaml

from .parameters import (NODE_PARAMETERS, ParameterError, Value, build_controller, build_plant,
                         resolve)


@dataclass(frozen=True)
class Scenario:
    """A scenario file, checked: the plant's and the controller's parameter values."""

    name: str
    path: Path
    plant: Dict[str, Value]
    controller: Dict[str, Value]

    @property
    def control_rate(self) -> float:
        return float(self.controller['control_rate'])


def read_yaml(path: Path, what: str) -> Any:
    """The document of a YAML file; ParameterError naming it (and the line) if unreadable."""
    try:
        return yaml.safe_load(path.read_text())
    except OSError as err:
        raise ParameterError(f'{path}: cannot read the {what}: {err.strerror}') from None
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' at line {mark.line + 1}' if mark is not None else ''
        raise ParameterError(f'{path}: malformed YAML{where}: '
                             f'{getattr(err, "problem", None) or err}') from None


def check_entries(document: Any, keys: Sequence[str]) -> Dict[str, Any]:
    """``document`` if a mapping of some of ``keys``; ParameterError naming the first other."""
    if not isinstance(document, dict):
        raise ParameterError('expected a mapping with ' + ', '.join(keys))
    unknown = sorted(set(document) - set(keys))
    if unknown:
        raise ParameterError(f"unknown entry '{unknown[0]}': expected one of " + ', '.join(keys))
    return document


def read_parameter_file(path: Union[str, Path]) -> Dict[str, Dict[str, Any]]:
    """``{node: {name: value}}`` of a ROS 2 parameter file, ``/**`` merged under each node."""
    path = Path(path)
    document = read_yaml(path, 'scenario file')
    if not isinstance(document, dict):
        raise ParameterError(f'{path}: expected a ROS 2 parameter file '
                             '(node: ros__parameters: ...), got no mapping')
    sections: Dict[str, Dict[str, Any]] = {}
    for node, body in document.items():
        if not isinstance(body, dict) or not isinstance(body.get('ros__parameters'), dict):
            raise ParameterError(f"{path}: section '{node}' has no 'ros__parameters' mapping")
        sections[str(node).strip('/')] = body['ros__parameters']
    shared = sections.pop('**', {})
    everyone = {s.name for specs in NODE_PARAMETERS.values() for s in specs}
    unknown = sorted(set(shared) - everyone)
    if unknown:
        raise ParameterError(f"{path}: '/**': unknown parameter '{unknown[0]}'")
    result = {}
    for node in set(sections) | set(NODE_PARAMETERS):
        own = {s.name for s in NODE_PARAMETERS.get(node, ())}
        result[node] = {**{k: v for k, v in shared.items() if k in own}, **sections.get(node, {})}
    return result


def load_scenario(path: Union[str, Path]) -> Scenario:
    """Read and check a scenario file; every error names the file and the parameter."""
    path = Path(path)
    sections = read_parameter_file(path)
    checked = {}
    for node, specs in NODE_PARAMETERS.items():
        try:
            checked[node] = resolve(specs, sections[node])
            (build_plant if node == 'plant' else build_controller)(checked[node])
        except (ParameterError, ValueError) as err:
            raise ParameterError(f'{path}: {node}: {err}') from None
    return Scenario(path.stem, path, checked['plant'], checked['controller'])


def config_dir() -> Path:
    """The scenario files: the source tree's config/, else the installed share/pm_joint_ros/config.

    Installed, the share folder is found through the ament index (colcon), or else under the
    interpreter's prefix (pip).
    """
    source = Path(__file__).resolve().parent.parent.parent / 'config'
    if source.is_dir():
        return source
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
        try:
            return Path(get_package_share_directory('pm_joint_ros')) / 'config'
        except PackageNotFoundError:
            pass
    except ImportError:
        pass
    return Path(sys.prefix) / 'share' / 'pm_joint_ros' / 'config'


def scenario_path(name_or_path: str) -> Path:
    """A scenario given as a file path or as the stem of a file in config/."""
    path = Path(name_or_path)
    if path.suffix in ('.yaml', '.yml') or path.exists():
        return path
    return config_dir() / f'{name_or_path}.yaml'

"""A bag folder: its .mcap file, metadata.yaml, and the trial.yaml sidecar with the trial's
specification (written when recording starts, so it survives a killed recorder)."""

import os
from pathlib import Path
from typing import Final

import yaml

from sbot_core.bags.errors import BagError, describe
from sbot_core.experiments.trial_spec import load_spec

TRIAL_SPEC_FILE = 'trial.yaml'       # sidecar in the bag folder
CUSTOM_DATA_KEY = 'trial_spec'       # metadata.yaml custom_data key, YAML text of the spec
RECOVERY_KEY = 'recovered'           # custom_data key a recovered bag gets
BAG_VERSION: Final = 9                   # rosbag2 metadata version written by Jazzy
TRUNCATED_SUFFIX = '.truncated'      # recover_bag keeps the damaged original under this suffix


def check_bag_folder(path: Path) -> None:
    """Raise BagError for the cases rosbags reports only obscurely."""
    if not path.exists():
        raise BagError(path, 'no such bag folder or file')
    if path.is_dir() and not (path / 'metadata.yaml').exists():
        if any(mcap_files(path)):
            raise BagError(path, 'has no metadata.yaml: the recording was interrupted before '
                           'the bag was closed; `experiment score --recover` rebuilds it from '
                           'the .mcap')
        raise BagError(path, 'not a rosbag2 bag folder (no metadata.yaml)')


def mcap_files(path: Path) -> list[Path]:
    return sorted(p for p in path.glob('*.mcap') if p.is_file())


def read_spec_file(bag_path) -> dict:
    """The sidecar trial.yaml of a bag folder ({} when there is none)."""
    path = Path(bag_path)
    sidecar = (path if path.is_dir() else path.parent) / TRIAL_SPEC_FILE
    if not sidecar.exists():
        return {}
    try:
        return load_spec(sidecar.read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError) as exc:
        raise BagError(path, f'unreadable {TRIAL_SPEC_FILE}: {describe(exc)}') from exc


def write_text_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + '.tmp')
    tmp.write_text(text, encoding='utf-8')
    os.replace(tmp, path)

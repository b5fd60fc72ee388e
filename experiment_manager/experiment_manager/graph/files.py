"""Where a trial writes: its bag, and beside it a log folder with one log per process, the
controllers' parameter file, the Fast DDS peers profile and the trial's specification (which
the recorder stores in the bag, so a bag says how it was made)."""

from dataclasses import dataclass
from pathlib import Path

from sbot_core.experiments.trial_spec import TrialSpec
import yaml

from experiment_manager.graph.errors import TrialFailed


@dataclass(frozen=True)
class TrialFiles:
    bag: Path
    log_dir: Path

    @property
    def spec_file(self) -> Path:
        return self.log_dir / 'trial.yaml'

    @property
    def controller_params(self) -> Path:
        return self.log_dir / 'controller_params.yaml'

    @property
    def peers_profile(self) -> Path:
        return self.log_dir / 'fastdds_peers.xml'

    def log(self, name: str) -> Path:
        return self.log_dir / f'{name}.log'

    @classmethod
    def prepare(cls, spec: TrialSpec, bag: Path, log_dir: Path | None = None) -> 'TrialFiles':
        """Make the folders and write the specification; the bag must not exist (the recorder
        creates it), the logs default to `<bag>_logs`."""
        bag = Path(bag)
        if bag.exists():
            raise TrialFailed(f'bag {bag} exists already; choose another --bag or remove it')
        bag.parent.mkdir(parents=True, exist_ok=True)
        files = cls(bag, Path(log_dir) if log_dir else bag.with_name(bag.name + '_logs'))
        files.log_dir.mkdir(parents=True, exist_ok=True)
        files.spec_file.write_text(yaml.safe_dump(spec.to_dict(), sort_keys=False))
        return files

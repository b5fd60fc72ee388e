"""Parameter sweeps without ROS and without Dask: the grid, the trial function, the results file.

A sweep file (YAML) names the fixed TrialSpec fields and the grid axes:

    name: goal_search
    fixed:                     # TrialSpec fields shared by every trial
      duration: 1000.0         # [s]
      robots: 10
      stop_on_success: true
    grid:                      # axes shared by every sub-grid: TrialSpec field -> values
      p_expl_to_chain: [0.001, 0.01, 0.1]
      p_chain_to_expl: [0.001, 0.01, 0.1]
      seed: {count: 100}       # seeds 0..99; or {start: 5, count: 10}; or a list
    grids:                     # optional: the sweep is the union of these sub-grids; each
      - strategy: [static, aligning, moving]      # adds (or replaces) axes of `grid`
        prey_distance: [1.80, 2.25, 2.70]
      - strategy: [moving]
        prey_distance: [3.15, 3.60, 4.05]

Any TrialSpec field may be an axis (a scalar is a one-value axis); a field is either fixed or an
axis, never both. Every trial is validated as a TrialSpec when the grid is expanded, so a typo
stops the sweep before anything runs. Trials are ordered seed first (all cells with seed 0, then
all with seed 1, ...), so a sweep stopped half way, or run with --limit, covers every cell.

A trial's id is a hash of its full specification: the same trial has the same id in every run,
on every machine, which is what resuming relies on. `run_trial` is the pure function the engine
runs per trial (spec dict in, one result row out); it never raises for a failing trial, it
returns a row with status `error` and the error text instead.

The results file, its columns and its rows are `results_file` (re-exported here).
"""

import contextlib
import dataclasses
import datetime
import hashlib
import itertools
import json
import os
from pathlib import Path
import socket
import sys
import time
import traceback

import yaml

from sbot_core.experiments.inspection import orphan_audit
from sbot_core.experiments.results_file import (  # noqa: F401 (re-exported)
    backup_path, COLUMNS, latest_rows, MODES, ORPHAN_FIELDS, parse_row, read_results,
    ResultsFile, SCORE_FIELDS, SPEC_FIELDS, STATUS_ERROR, STATUS_OK, SweepError)
from sbot_core.experiments.trial_spec import SpecError, TrialSpec


# ----------------------------------------------------------------------------------------------
# the grid


@dataclasses.dataclass(frozen=True)
class Trial:
    trial_id: str
    spec: TrialSpec

    def spec_dict(self) -> dict:
        return spec_dict(self.spec)


def spec_dict(spec: TrialSpec) -> dict:
    """spec.to_dict() (every TrialSpec field is a scalar), without asdict's deep copies."""
    return {name: getattr(spec, name) for name in SPEC_FIELDS}


def trial_id(spec: TrialSpec | dict) -> str:
    """Stable id of a trial: the first 16 hex digits of the SHA-1 of its canonical JSON spec."""
    data = spec_dict(spec if isinstance(spec, TrialSpec) else TrialSpec.from_dict(spec))
    text = json.dumps(data, sort_keys=True, separators=(',', ':'))
    return hashlib.sha1(text.encode('utf-8')).hexdigest()[:16]


@dataclasses.dataclass(frozen=True)
class SweepConfig:
    name: str
    fixed: dict
    grids: tuple            # of dicts: field -> tuple of values
    path: Path | None = None
    description: str = ''

    def trials(self) -> list[Trial]:
        """Every trial of the sweep, validated, without duplicates, seed-major order."""
        where = str(self.path) if self.path else 'sweep'
        found: dict[str, tuple] = {}
        for g, axes in enumerate(self.grids):
            names = list(axes)
            for values in itertools.product(*(axes[n] for n in names)):
                data = dict(self.fixed)
                data.update(zip(names, values))
                try:
                    spec = TrialSpec(**data)
                except (SpecError, TypeError) as exc:
                    raise SweepError(f'{where}, grid {g + 1}: {exc}') from None
                key = trial_id(spec)
                if key not in found:
                    found[key] = (spec.seed, len(found), spec)
        ordered = sorted(found.items(), key=lambda item: item[1][:2])
        return [Trial(key, spec) for key, (_, _, spec) in ordered]

    def size(self) -> int:
        return len(self.trials())


def _axis_values(name: str, value, where: str) -> tuple:
    if name == 'seed' and isinstance(value, dict):
        unknown = set(value) - {'start', 'count'}
        count, start = value.get('count'), value.get('start', 0)
        if unknown or not isinstance(count, int) or not isinstance(start, int) or count < 1 \
                or start < 0:
            raise SweepError(f'{where}: seed must be a list of integers or '
                             f'{{start: S, count: N}} with N >= 1, not {value!r}')
        return tuple(range(start, start + count))
    values = tuple(value) if isinstance(value, (list, tuple)) else (value,)
    if not values:
        raise SweepError(f'{where}: axis {name} has no values')
    if isinstance(value, dict):
        raise SweepError(f'{where}: axis {name} must be a value or a list of values')
    return tuple(TrialSpec.coerce(name, v) for v in values)


def _check_fields(mapping, where: str) -> None:
    if not isinstance(mapping, dict):
        raise SweepError(f'{where}: expected a mapping of TrialSpec fields, '
                         f'got {type(mapping).__name__}')
    unknown = sorted(set(mapping) - set(SPEC_FIELDS))
    if unknown:
        raise SweepError(f'{where}: unknown field(s) {", ".join(unknown)}; '
                         f'known: {", ".join(SPEC_FIELDS)}')


def sweep_from_dict(data: dict, path: Path | None = None) -> SweepConfig:
    where = str(path) if path else 'sweep'
    if not isinstance(data, dict):
        raise SweepError(f'{where}: a sweep file is a mapping (name, fixed, grid, grids)')
    unknown = sorted(set(data) - {'name', 'description', 'fixed', 'grid', 'grids'})
    if unknown:
        raise SweepError(f'{where}: unknown key(s) {", ".join(unknown)}; '
                         'known: name, description, fixed, grid, grids')
    name = data.get('name') or (path.stem if path else 'sweep')
    if not isinstance(name, str) or not name.replace('_', '').replace('-', '').isalnum():
        raise SweepError(f'{where}: name must be a word of letters, digits, - and _, '
                         f'not {name!r}')
    fixed = data.get('fixed') or {}
    _check_fields(fixed, f'{where}: fixed')
    base = data.get('grid') or {}
    _check_fields(base, f'{where}: grid')
    subs = data.get('grids')
    if subs is None:
        subs = [{}]
    if not isinstance(subs, list) or not subs:
        raise SweepError(f'{where}: grids must be a non-empty list of sub-grids')
    grids = []
    for g, sub in enumerate(subs):
        sub = sub or {}
        _check_fields(sub, f'{where}: grids[{g}]')
        merged = dict(base)
        merged.update(sub)
        both = sorted(set(merged) & set(fixed))
        if both:
            raise SweepError(f'{where}: {", ".join(both)} is both fixed and a grid axis')
        grids.append({n: _axis_values(n, v, f'{where}: grid axis {n}')
                      for n, v in merged.items()})
    fixed = {n: TrialSpec.coerce(n, v) for n, v in fixed.items()}
    return SweepConfig(name=name, fixed=fixed, grids=tuple(grids), path=path,
                       description=str(data.get('description') or ''))


def load_sweep(path) -> SweepConfig:
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding='utf-8'))
    except OSError as exc:
        raise SweepError(f'{path}: cannot read the sweep file: {exc.strerror or exc}') from None
    except yaml.YAMLError as exc:
        raise SweepError(f'{path}: not valid YAML: {exc}') from None
    return sweep_from_dict(data, path)


def default_results_path(config: SweepConfig, ros: bool = False) -> Path:
    return Path('results') / f'{config.name}{"_ros" if ros else ""}.csv'


def bag_root(results_path: Path) -> Path:
    """Folder of a ROS-graph sweep's bags: next to the results file, one bag per trial id."""
    results_path = Path(results_path)
    return results_path.with_name(results_path.stem + '_bags')


# ----------------------------------------------------------------------------------------------
# one trial (runs on a worker)


def _error_text(exc: BaseException) -> str:
    text = f'{type(exc).__name__}: {exc}'.strip()
    frames = traceback.extract_tb(exc.__traceback__)
    if frames:
        last = frames[-1]
        text += f' (at {Path(last.filename).name}:{last.lineno} in {last.name})'
    return ' '.join(text.split())


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')


def base_row(spec_dict: dict, mode: str) -> dict:
    row = {c: '' for c in COLUMNS}
    row.update({k: spec_dict.get(k, '') for k in SPEC_FIELDS})
    row['mode'] = mode
    row['host'] = socket.gethostname()
    with contextlib.suppress(Exception):
        row['trial_id'] = trial_id(spec_dict)
    return row


def error_row(spec_dict: dict, mode: str, exc: BaseException, wall_time: float = 0.0) -> dict:
    row = base_row(spec_dict, mode)
    row.update(status=STATUS_ERROR, error=_error_text(exc), wall_time=round(wall_time, 3),
               finished_at=_now())
    return row


@contextlib.contextmanager
def _quiet_fd(fd: int):
    """Send what C code writes to file descriptor `fd` to /dev/null for a while."""
    try:
        (sys.stdout if fd == 1 else sys.stderr).flush()
        saved = os.dup(fd)
    except (OSError, ValueError, AttributeError):
        yield
        return
    try:
        with open(os.devnull, 'w') as null:
            os.dup2(null.fileno(), fd)
            yield
    finally:
        _flush_c_stdio()      # what C stdio buffered goes to /dev/null, not to the worker log
        os.dup2(saved, fd)
        os.close(saved)


def _import_headless():
    """headless.run_headless, imported without pybullet's build banner (printed to stderr at
    import) in every worker's log."""
    if 'pybullet' not in sys.modules:
        with _quiet_fd(2):
            import pybullet  # noqa: F401
    from sbot_core.experiments.headless import run_headless
    return run_headless


def _flush_c_stdio() -> None:
    with contextlib.suppress(Exception):
        import ctypes
        ctypes.CDLL(None).fflush(None)


def run_trial(spec_dict: dict, mode: str = 'headless', bags: str | None = None) -> dict:
    """Run one headless trial and return its results row (a dict over COLUMNS).

    A pure function of its arguments, so the engine may run it anywhere. Never raises for a
    trial that fails: the row then has status 'error' and the error text. ROS-graph trials
    (mode 'ros') are experiment_manager.sweep_ros.run_ros_trial's, which a ROS workspace has.
    """
    started = time.perf_counter()
    try:
        if mode != 'headless':
            raise ValueError(f'run_trial runs headless trials, not {mode!r} ones '
                             '(ROS-graph trials: experiment_manager.sweep_ros)')
        spec = TrialSpec.from_dict(dict(spec_dict))
        result = _import_headless()(spec)
        row = base_row(spec.to_dict(), mode)
        row.update(orphan_audit(result.positions, result.colours, result.nest,
                                spec.controller_params().t_control))
        return finished_row(row, result.score, started)
    except Exception as exc:  # recorded, never raised: one bad trial must not stop a sweep
        return error_row(spec_dict, mode, exc, time.perf_counter() - started)


def finished_row(row: dict, score, started: float) -> dict:
    """A results row completed with a trial's score (TrialScore) and its wall time."""
    scores = score.to_json_dict()
    row.update({k: scores[k] for k in SCORE_FIELDS})
    row.update(status=STATUS_OK, wall_time=round(time.perf_counter() - started, 3),
               finished_at=_now())
    return row

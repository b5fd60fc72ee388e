"""A sweep's results file: its columns, its rows typed, and the CSV written row by row.

One row per trial in the order trials finished, written and flushed as each finishes, with the
full specification, the score, the wall time and the error. A kill loses at most the trials
that were running: a line it cut is repaired on the next open, and readers skip it. A trial run
twice (resumed after an error) has several rows; `latest_rows` keeps the one that counts.
"""

import csv
import dataclasses
import fcntl
import io
import math
import os
from pathlib import Path

from sbot_core.experiments.trial_spec import TrialSpec
from sbot_core.fields import field_type

#: TrialSpec fields, in declaration order: the spec columns of the results file.
SPEC_FIELDS = tuple(f.name for f in dataclasses.fields(TrialSpec))
_SPEC_TYPES = {f.name: field_type(f) for f in dataclasses.fields(TrialSpec)}
#: Score columns (TrialScore.to_json_dict keys that the spec does not already give).
SCORE_FIELDS = ('success', 'completion_time', 'chains', 'max_distance', 'steps', 't_exp')
#: Orphan columns (inspection.orphan_audit): [s] the longest time one robot stayed lit and cut
#: off from the nest, and how many were so at the end. Headless rows have them.
ORPHAN_FIELDS = ('longest_orphan_run', 'orphans_final')
#: Bookkeeping columns first, then the spec, the score, and what only ROS-graph trials have.
COLUMNS = (('trial_id', 'status', 'error', 'mode', 'wall_time', 'finished_at', 'host')
           + SPEC_FIELDS + SCORE_FIELDS + ORPHAN_FIELDS + ('bag', 'command_faults', 'intruders'))
STATUS_OK = 'ok'
STATUS_ERROR = 'error'
MODES = ('headless', 'ros')
_FLOAT_COLUMNS = {'wall_time', 'completion_time', 'max_distance', 't_exp', 'longest_orphan_run'}
_INT_COLUMNS = {'chains', 'steps', 'command_faults', 'orphans_final', 'intruders'}
_BOOL_COLUMNS = {'success'}


class SweepError(ValueError):
    """A sweep file or results file that cannot be used; the message says where and why."""


def _parse_bool(text: str):
    low = text.strip().lower()
    if low in ('true', '1', 'yes'):
        return True
    if low in ('false', '0', 'no'):
        return False
    return None


def parse_row(raw: dict) -> dict:
    """Typed values of one CSV row: spec fields by their TrialSpec types, scores as numbers;
    empty cells become None."""
    row: dict = {}
    for key, text in raw.items():
        if key is None:
            continue
        text = '' if text is None else text
        kind = _SPEC_TYPES.get(key)
        if text == '':
            row[key] = None
        elif key in _BOOL_COLUMNS or kind is bool:
            row[key] = _parse_bool(text)
        elif key in _INT_COLUMNS or kind is int:
            try:
                row[key] = int(float(text))
            except ValueError:
                row[key] = None
        elif key in _FLOAT_COLUMNS or kind is float:
            try:
                row[key] = float(text)
            except ValueError:
                row[key] = None
        else:
            row[key] = text
    return row


def _format(value) -> str:
    if value is None:
        return ''
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    return str(value)


def read_results(path) -> list[dict]:
    """Every complete row of a results file, typed (see parse_row). A row cut by a kill in the
    middle of a write is left out."""
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise SweepError(f'{path}: cannot read the results file: {exc.strerror or exc}') \
            from None
    return parse_results(text, path)


def parse_results(text: str, path) -> list[dict]:
    """read_results of a results file's text already read (`path` names it in errors)."""
    if text and not text.endswith('\n'):
        text = text[:text.rfind('\n') + 1]
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames is None:
        return []
    if 'trial_id' not in reader.fieldnames or 'status' not in reader.fieldnames:
        raise SweepError(f'{path}: not a sweep results file (no trial_id and status columns)')
    return [parse_row(raw) for raw in reader
            if raw.get('trial_id') and raw.get('status') in (STATUS_OK, STATUS_ERROR)
            and None not in raw]


def _older_columns(header: tuple, columns: tuple) -> bool:
    """Whether `header` is what an older version wrote: today's columns in today's order, some
    of the newer ones missing (columns are only ever added)."""
    return set(header) < set(columns) and \
        [c for c in columns if c in header] == list(header)


def backup_path(path: Path) -> Path:
    """Where an upgraded results file keeps its content as it was (see _upgrade)."""
    return path.with_name(path.name + '.before-upgrade')


def _upgrade(path: Path, handle, text: str, writer: csv.DictWriter) -> None:
    """Rewrite a locked results file under today's header, its rows kept as they are. The old
    content goes to backup_path first, so a kill in the middle of the rewrite loses nothing."""
    rows = list(csv.DictReader(io.StringIO(text)))
    backup = backup_path(path)
    with open(backup, 'w', encoding='utf-8', newline='') as copy:
        copy.write(text)
        copy.flush()
        os.fsync(copy.fileno())
    handle.seek(0)
    handle.truncate()
    writer.writeheader()
    writer.writerows({c: raw.get(c) or '' for c in writer.fieldnames} for raw in rows)
    handle.flush()
    os.fsync(handle.fileno())


class ResultsFile:
    """The results CSV of one sweep, opened for appending by one process at a time.

    open() takes an exclusive lock (a second sweep on the same file is refused), repairs a last
    line cut by a kill, checks the header, and reads the rows already there; append() writes one
    row and flushes it, so a killed sweep loses at most the trials that were running.
    """

    def __init__(self, path, columns=COLUMNS) -> None:
        self.path = Path(path)
        self.columns = tuple(columns)
        self.rows: list[dict] = []
        self.repaired = False
        #: the file was written by an older version with fewer columns and was rewritten
        #: with today's (the new columns empty in its rows)
        self.upgraded = False
        self._file: io.TextIOBase | None = None
        self._writer: csv.DictWriter | None = None

    def open(self) -> 'ResultsFile':
        self.path.parent.mkdir(parents=True, exist_ok=True)
        handle = open(self.path, 'a+', newline='', encoding='utf-8')
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            raise SweepError(f'{self.path}: another sweep is writing this results file') \
                from None
        try:
            handle.seek(0)
            text = handle.read()
            if text and not text.endswith('\n'):
                # the last row was cut by a kill: drop it, that trial runs again
                keep = text[:text.rfind('\n') + 1]
                handle.truncate(len(keep.encode('utf-8')))
                text = keep
                self.repaired = True
            handle.seek(0, os.SEEK_END)
            writer = csv.DictWriter(handle, fieldnames=self.columns, extrasaction='ignore',
                                    lineterminator='\n')
            if text.strip():
                header = tuple(next(csv.reader(io.StringIO(text))))
                if header != self.columns:
                    if not _older_columns(header, self.columns):
                        raise SweepError(
                            f'{self.path}: written with other columns than this version of '
                            'the sweep writes; continue it with its own version or choose '
                            'another --results')
                    _upgrade(self.path, handle, text, writer)
                    self.upgraded = True
                    self.rows = read_results(self.path)     # as rewritten
                else:
                    self.rows = parse_results(text, self.path)
            else:
                handle.seek(0)
                handle.truncate()
                writer.writeheader()
                handle.flush()
        except BaseException:
            handle.close()
            raise
        self._file, self._writer = handle, writer
        return self

    def finished_ids(self, include_errors: bool = True) -> set[str]:
        """Ids with a row (ok, or also error unless include_errors is False)."""
        return {r['trial_id'] for r in self.rows
                if r['status'] == STATUS_OK or (include_errors and r['status'] == STATUS_ERROR)}

    def append(self, row: dict) -> None:
        if self._writer is None or self._file is None:
            raise SweepError(f'{self.path}: the results file is not open')
        self._writer.writerow({c: _format(row.get(c)) for c in self.columns})
        self._file.flush()
        self.rows.append(parse_row({c: _format(row.get(c)) for c in self.columns}))

    def close(self) -> None:
        handle, self._file, self._writer = self._file, None, None
        if handle is not None:
            handle.flush()
            os.fsync(handle.fileno())
            handle.close()

    def __enter__(self) -> 'ResultsFile':
        return self.open()

    def __exit__(self, *exc) -> None:
        self.close()


def latest_rows(rows: list[dict]) -> list[dict]:
    """One row per trial id: its last ok row, or its last error row when it never succeeded."""
    chosen: dict[str, dict] = {}
    for row in rows:
        key = row['trial_id']
        old = chosen.get(key)
        if old is None or row['status'] == STATUS_OK or old['status'] != STATUS_OK:
            chosen[key] = row
    return list(chosen.values())

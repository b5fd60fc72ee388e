"""Left-over Fast DDS shared-memory files: the dead ones go, the live and young ones stay."""

import fcntl
import os
import time

from experiment_manager.shm_cleanup import remove_zombie_segments


def _files(directory, name: str, age_s: float, port: bool = False) -> list:
    segment, lock = directory / name, directory / f'{name}_el'
    segment.write_bytes(b'\0' * 64)
    lock.touch()
    files = [segment, lock]
    if port:
        files.append(directory / f'sem.{name}_mutex')
        files[-1].touch()
    old = time.time() - age_s
    for path in files:
        os.utime(path, (old, old))
    return files


def test_only_old_files_whose_lock_nobody_holds_are_removed(tmp_path):
    dead = _files(tmp_path, 'fastrtps_port7001', age_s=120, port=True)
    live = _files(tmp_path, 'fastrtps_port7002', age_s=120, port=True)
    young = _files(tmp_path, 'fastrtps_0123456789abcdef', age_s=1)
    lockless = _files(tmp_path, 'fastrtps_port7003', age_s=120, port=True)
    lockless[1].unlink()                         # an older clean-up took only the lock
    other = tmp_path / 'sem.mp-unrelated'
    other.touch()
    holder = os.open(live[1], os.O_RDWR)
    fcntl.flock(holder, fcntl.LOCK_EX)          # a live Fast DDS process holds its lock
    try:
        assert remove_zombie_segments(tmp_path) == 5     # dead: 3 files, lockless: 2
    finally:
        os.close(holder)
    assert not any(p.exists() for p in dead + lockless)
    assert all(p.exists() for p in live + young) and other.exists()
    assert remove_zombie_segments(tmp_path, min_age_s=0.0) == 5   # now nobody holds them


def test_a_missing_directory_is_nothing_to_clean(tmp_path):
    assert remove_zombie_segments(tmp_path / 'absent') == 0

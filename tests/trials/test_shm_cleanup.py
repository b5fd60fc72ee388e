"""Left-over Fast DDS shared-memory segments: the dead ones go, the live and young ones stay."""

import fcntl
import os
import time

from experiment_manager.shm_cleanup import remove_zombie_segments


def _segment(directory, name: str, age_s: float) -> tuple:
    segment, lock = directory / name, directory / f'{name}_el'
    segment.write_bytes(b'\0' * 64)
    lock.touch()
    old = time.time() - age_s
    os.utime(lock, (old, old))
    return segment, lock


def test_only_old_segments_whose_lock_nobody_holds_are_removed(tmp_path):
    dead = _segment(tmp_path, 'fastrtps_port7001', age_s=120)
    live = _segment(tmp_path, 'fastrtps_port7002', age_s=120)
    young = _segment(tmp_path, 'fastrtps_0123456789abcdef', age_s=1)
    other = tmp_path / 'sem.mp-unrelated'
    other.touch()
    holder = os.open(live[1], os.O_RDWR)
    fcntl.flock(holder, fcntl.LOCK_EX)          # a live Fast DDS process holds its lock
    try:
        assert remove_zombie_segments(tmp_path) == 1
    finally:
        os.close(holder)
    assert not dead[0].exists() and not dead[1].exists()
    assert live[0].exists() and live[1].exists()
    assert young[0].exists() and young[1].exists()
    assert other.exists()
    assert remove_zombie_segments(tmp_path, min_age_s=0.0) == 2   # now nobody holds them


def test_a_missing_directory_is_nothing_to_clean(tmp_path):
    assert remove_zombie_segments(tmp_path / 'absent') == 0

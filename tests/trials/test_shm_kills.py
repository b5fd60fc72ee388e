"""Fast DDS processes killed again and again leave nothing behind in /dev/shm."""

import fcntl
import os
import subprocess
import sys
import time

import pytest

from experiment_manager.shm_cleanup import remove_zombie_segments, SHM_DIR


NODE = (
    'import time, rclpy\n'
    'from std_msgs.msg import String\n'
    'rclpy.init()\n'
    'node = rclpy.create_node("shm_probe")\n'
    'node.create_publisher(String, "shm_probe", 10)\n'
    'print("up", flush=True)\n'
    'time.sleep(60)\n')


@pytest.mark.skipif(not SHM_DIR.is_dir(), reason='no /dev/shm')
def test_processes_killed_again_and_again_leave_nothing_in_dev_shm(ros_domain):
    """Each SIGKILLed Fast DDS process leaves its ports, mutexes and segments; the clean-up
    (the vendor's `fastdds shm clean` here) removes every one of them, every time."""
    left = set()
    for _ in range(4):
        before = set(os.listdir(SHM_DIR))
        proc = subprocess.Popen([sys.executable, '-c', NODE], stdout=subprocess.PIPE,
                                text=True)
        try:
            assert proc.stdout.readline().strip() == 'up'
            time.sleep(0.5)
            created = {n for n in set(os.listdir(SHM_DIR)) - before if 'fastrtps_' in n}
        finally:
            proc.kill()
            proc.wait(timeout=10)
        assert len(created) >= 4, created        # ports, their locks and mutexes, segments
        remove_zombie_segments(min_age_s=0.0)
        # Other processes on the machine may have made some of these files meanwhile: what
        # stays must belong to a lock a live process holds.
        left |= {name for name in created & set(os.listdir(SHM_DIR)) if not _held(name)}
    assert not left, sorted(left)


def _held(name: str) -> bool:
    """Whether the lock of a Fast DDS file's port or segment is held by a live process."""
    base = name.removeprefix('sem.').removesuffix('_mutex').removesuffix('_el')
    try:
        fd = os.open(SHM_DIR / f'{base}_el', os.O_RDWR)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return True
    finally:
        os.close(fd)
    return False

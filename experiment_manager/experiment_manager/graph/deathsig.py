"""Run a command that dies with the process that started it.

    python -I -S deathsig.py SIGNAL PARENT_PID COMMAND [ARGUMENT...]

Linux sends SIGNAL to the command when its parent ends, however it ends, SIGKILL included
(PR_SET_PDEATHSIG, which exec keeps). Strictly when the parent's *thread* that started it ends:
a trial's processes are started by the thread that then waits for them. A script of the
standard library only, so this interpreter lives milliseconds before the command replaces it.
"""

import ctypes
import os
import sys

PR_SET_PDEATHSIG = 1


def main(argv: list[str]) -> int:
    if len(argv) < 4:
        print('usage: deathsig.py SIGNAL PARENT_PID COMMAND [ARGUMENT...]', file=sys.stderr)
        return 2
    sig, parent, command = int(argv[1]), int(argv[2]), argv[3:]
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, sig, 0, 0, 0) != 0:
        print(f'deathsig: prctl: {os.strerror(ctypes.get_errno())}', file=sys.stderr)
        return 1
    if os.getppid() != parent:
        return 1        # the parent ended before the signal was armed: nobody to serve
    try:
        os.execvp(command[0], command)
    except OSError as exc:
        print(f'deathsig: {command[0]}: {exc.strerror}', file=sys.stderr)
        return 127


if __name__ == '__main__':
    sys.exit(main(sys.argv))

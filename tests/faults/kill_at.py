#!/usr/bin/python3
"""Sends SIGKILL to a running process at a chosen moment.

Usage:
  kill_at.py PID after SECONDS         kill SECONDS after the call
  kill_at.py PID write FILE K DELAY    kill DELAY seconds after the K-th appearance of FILE
                                       (the temporary file of a checkpoint being written)

Polls every 0.2 ms. Prints `killed`, or `finished` when the process had ended before the
moment came (write mode gives up after 600 s).
"""
import os
import signal
import sys
import time


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie (ended, not yet waited for) still answers: look at its state
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def main():
    pid, mode = int(sys.argv[1]), sys.argv[2]
    start = time.monotonic()
    if mode == "after":
        moment = start + float(sys.argv[3])
        watched = None
        while time.monotonic() < moment:
            if not alive(pid):
                print("finished")
                return
            time.sleep(0.0002)
    else:
        watched, k, delay = sys.argv[3], int(sys.argv[4]), float(sys.argv[5])
        seen, present = 0, False
        while seen < k:
            if not alive(pid) or time.monotonic() - start > 600:
                print("finished")
                return
            now = os.path.exists(watched)
            if now and not present:
                seen += 1
            present = now
            if seen < k:
                time.sleep(0.0002)
        if delay > 0:
            time.sleep(delay)
    if not alive(pid):
        print("finished")
        return
    os.kill(pid, signal.SIGKILL)
    print("killed")


if __name__ == "__main__":
    main()

"""Helpers of the integration tests: node processes with the same environment as
``./tss`` on a private ROS domain, and polling waits (never sleep-and-hope)."""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def loopback_env() -> dict:
    """The DDS settings of ``./tss`` (the Fast DDS loopback profile, which the rmw must
    leave alone), for processes started from a test."""
    from tss_bringup.mission import dds_env

    return dds_env()


def node_env(domain: int) -> dict:
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain)
    env.update(loopback_env())
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    return env


class NodeProcess:
    """A node run as ``python -m module --ros-args ...`` (or an executable path) on its
    own domain, with its output in a log file."""

    def __init__(self, module: str, params: dict, domain: int, log: Path, params_files=()):
        """``params_files`` are read before ``params``, which override them."""
        from tss_bringup.mission import node_command

        cmd = node_command(module, params)
        at = cmd.index("--ros-args") + 1
        for f in reversed(params_files):
            cmd[at:at] = ["--params-file", str(f)]
        self.log_path = log
        self.proc = subprocess.Popen(cmd, env=node_env(domain), stdout=open(log, "w"),
                                     stderr=subprocess.STDOUT, start_new_session=True)

    def log(self) -> str:
        return self.log_path.read_text()

    def stop(self, timeout: float = 10.0) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(2)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.proc.returncode


def wait_until(pred, timeout: float, step: float = 0.05) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(step)
    return pred()


def wait_for_service(client, proc: NodeProcess, timeout: float = 60.0) -> None:
    """Wait for a service while its node process lives; fail with the node's log otherwise."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if client.wait_for_service(timeout_sec=0.5):
            return
        if proc.proc.poll() is not None:
            raise AssertionError(f"node exited with {proc.proc.returncode}:\n{proc.log()}")
    raise AssertionError(f"service not available after {timeout} s:\n{proc.log()}")


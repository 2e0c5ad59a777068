"""A :class:`~tss_bringup.bagio.BagWriter` in a child process, so that writing a bag
overlaps the simulation instead of adding to it.

The ``mcap`` writer's per-message Python work (about 20 us a message, seven messages
per output instant of a default run) and the state messages' CDR were the largest
costs ``./tss simulate`` added to the core.  :class:`BagWriterProcess` takes the same
calls as a ``BagWriter`` (:meth:`add_topic`, :meth:`write`, :meth:`write_snapshot`,
``custom_data``, :meth:`close`, ``counts``), queues them and sends them in batches
through a pipe to ``python -m tss_bringup.bag_process``, which makes the same calls, in
the same order, on a ``BagWriter`` of its own: the bag is the one the parent would have
written itself, byte for byte.

Failures:

- a bag directory that exists and is not empty is refused at once, as by ``BagWriter``;
- an error in the child (a full disk, an unknown type) is raised as
  :class:`~tss_bringup.bagio.BagError` at the parent's next write or at :meth:`close`,
  with the child's message; the child still closes what it wrote;
- a parent that dies without closing leaves the child to finish the bag with everything
  it received (an end of input is a close), so the bag is readable (what the parent
  still held is lost);
- the child ignores SIGINT: a Ctrl-C reaches the parent, whose ``finally`` closes the bag.
"""

from __future__ import annotations

import os
import pickle
import queue
import select
import signal
import subprocess
import sys
import threading
from pathlib import Path

from tss_bringup.bagio import BagError, BagWriter, check_new_bag_dir
from tss_dynamics import cdr
from tss_dynamics.interface import pack_snapshot, unpack_snapshot

BATCH = 256
"""Calls queued before a batch goes to the child (a default run's batch is ~200 kB)."""
MAX_BATCHES = 64
"""Batches the parent holds for the child before a write waits (the child starts, imports
and loads its kernels for a second or two while the simulation is already running)."""


class BagWriterProcess:
    """Write a bag through a child process; the arguments are :class:`~tss_bringup.bagio.BagWriter`'s
    (``path``, ``chunk_size``, ``custom_data``). ``custom_data`` is the parent's dict, as it
    stands at :meth:`close`."""

    def __init__(self, path, *, chunk_size: int = 256 * 1024, custom_data: dict | None = None):
        self.path = Path(path)
        check_new_bag_dir(self.path)
        self.mcap_path = self.path / f"{self.path.name}_0.mcap"
        self.custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self._counts: dict[str, int] = {}
        self._queue: list = []
        self._error: str | None = None
        self._replied = False
        self._pipe_gone = False
        self.closed = False
        self._proc = subprocess.Popen([sys.executable, "-m", __name__], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, env=os.environ.copy())
        self._batches: queue.Queue = queue.Queue(MAX_BATCHES)
        self._pump = threading.Thread(target=self._pump_batches, name="bag-pipe", daemon=True)
        self._pump.start()
        self._call("__init__", str(self.path), chunk_size, dict(self.custom_data))
        self._send()

    # ---- the BagWriter calls --------------------------------------------------------
    def add_topic(self, topic: str, msgtype: str, **kwargs) -> None:
        """As :meth:`BagWriter.add_topic <tss_bringup.bagio.BagWriter.add_topic>`."""
        self._call("add_topic", topic, msgtype, kwargs)
        self._counts.setdefault(topic, 0)

    def write(self, topic: str, log_time_ns: int, data: bytes, publish_time_ns: int | None = None) -> None:
        """As :meth:`BagWriter.write <tss_bringup.bagio.BagWriter.write>`; queued, sent in batches."""
        self._enqueue(("write", (topic, int(log_time_ns), bytes(data), publish_time_ns)), (topic,))

    def write_snapshot(self, log_time_ns: int, snapshot, sizes: dict) -> None:
        """As :meth:`BagWriter.write_snapshot <tss_bringup.bagio.BagWriter.write_snapshot>`:
        the snapshot goes packed (:func:`~tss_dynamics.interface.pack_snapshot`) and the
        child encodes its messages, so that their CDR overlaps the simulation too."""
        self._enqueue(("snapshot", (int(log_time_ns), pack_snapshot(snapshot), sizes)), cdr.SNAPSHOT_TOPICS)

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic."""
        return dict(self._counts)

    def close(self) -> None:
        """Send what is queued and the final ``custom_data``, and wait for the child to
        finish the bag; raises :class:`~tss_bringup.bagio.BagError` if it could not."""
        if self.closed:
            return
        self.closed = True
        try:
            self._call("close", dict(self.custom_data))
            self._send()
        except BagError:
            pass                          # kept in self._error
        self._batches.put(None)           # the pump sends what is left, then closes the pipe
        self._pump.join()
        reply = self._take_reply(block=True)
        self._proc.stdout.close()
        self._proc.wait()
        if self._error is None and self._proc.returncode != 0:
            self._error = f"the bag writer process ended with code {self._proc.returncode}"
        if self._error is None and reply and reply.get("counts") != self._counts:
            self._error = (f"the bag {self.path} holds {reply.get('counts')} messages per topic, "
                           f"not the {self._counts} written")
        if self._error:
            raise BagError(self._error)

    # ---- the pipe -------------------------------------------------------------------
    def _call(self, name: str, *args) -> None:
        self._queue.append((name, args))

    def _enqueue(self, item: tuple, topics) -> None:
        """Queue one write call carrying a message on each of ``topics``: refused on a
        closed bag or an undeclared topic, counted, and sent once a batch is full."""
        if self.closed:
            raise BagError(f"bag {self.path} is closed")
        missing = [t for t in topics if t not in self._counts]
        if missing:
            raise BagError(f"topics {missing} were not declared with add_topic()")
        self._queue.append(item)
        for topic in topics:
            self._counts[topic] += 1
        if len(self._queue) >= BATCH:
            self._send()

    def _send(self) -> None:
        """Hand the queued calls to the pump thread; raise the child's error if there is one."""
        batch, self._queue = self._queue, []
        self._take_reply(block=False)
        if self._pipe_gone and self._error is None:
            self._take_reply(block=True)
            self._error = self._error or f"the bag writer process for {self.path} has gone"
        if self._error:
            raise BagError(self._error)
        self._batches.put(batch)

    def _pump_batches(self) -> None:
        """The pump thread: pickle each batch into the child's pipe (the writes release
        the GIL, so the simulation goes on while the child reads); close the pipe at the end."""
        stdin = self._proc.stdin
        while (batch := self._batches.get()) is not None:
            if self._pipe_gone:
                continue
            try:
                pickle.dump(batch, stdin, protocol=pickle.HIGHEST_PROTOCOL)
                stdin.flush()
            except OSError:
                self._pipe_gone = True
        try:
            stdin.close()
        except OSError:
            pass

    def _take_reply(self, block: bool) -> dict | None:
        """Read the child's reply if there is one (or wait for it): an ``error`` is kept."""
        if self._replied or (not block and not select.select([self._proc.stdout], [], [], 0)[0]):
            return None
        self._replied = True
        try:
            reply = pickle.load(self._proc.stdout)
        except (EOFError, pickle.UnpicklingError):
            return None
        if reply.get("error") and self._error is None:
            self._error = reply["error"]
        return reply


def serve(inp, out) -> int:
    """The child: apply every batch of calls read from ``inp`` to one ``BagWriter``; an end
    of input closes the bag too. Writes one reply to ``out``, a dict with either the
    ``counts`` per topic or the first ``error``, as soon as there is an error."""
    writer, error = None, None
    while True:
        try:
            batch = pickle.load(inp)
        except EOFError:
            break
        if error:
            continue                      # drain, so that the parent never blocks on a full pipe
        try:
            for name, args in batch:
                if name == "write":
                    writer.write(*args)
                elif name == "snapshot":
                    writer.write_snapshot(args[0], unpack_snapshot(args[1]), args[2])
                elif name == "add_topic":
                    writer.add_topic(args[0], args[1], **args[2])
                elif name == "__init__":
                    writer = BagWriter(args[0], chunk_size=args[1], custom_data=args[2])
                elif name == "close":
                    writer.custom_data = args[0]
        except Exception as exc:          # reported to the parent, which raises it
            error = str(exc) or type(exc).__name__
            _reply(out, {"error": error})
    if writer is not None:
        try:
            writer.close()
        except BagError as exc:
            if not error:
                error = str(exc)
                _reply(out, {"error": error})
    if not error:
        _reply(out, {"counts": writer.counts if writer else {}})
    return 1 if error else 0


def _reply(out, reply: dict) -> None:
    try:
        pickle.dump(reply, out)
        out.flush()
    except OSError:                       # the parent has gone; the bag is finished anyway
        pass


def main() -> int:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    replies = os.fdopen(os.dup(1), "wb")      # the replies have the pipe to themselves:
    os.dup2(2, 1)                             # anything printed goes to stderr
    sys.stdout = sys.stderr
    return serve(sys.stdin.buffer, replies)


if __name__ == "__main__":
    sys.exit(main())

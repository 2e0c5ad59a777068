"""Message definitions and type hashes as rosbag2 (Jazzy) stores them, from the installed
interface files (no ROS imports).

rosbag2's recorder writes one MCAP schema per type: the installed ``.msg`` text of the
type verbatim (comments kept), then each dependency once, depth first, each after the
separator ``"\\n" + "=" * 80 + "\\nMSG: pkg/msg/Type\\n"``; the dependencies of a
definition are the non-primitive field types found in it, visited in sorted order
(rosbag2_cpp ``LocalMessageDefinitionSource::get_full_text``).  Its channels carry
``topic_type_hash``, the type's RIHS01 hash, which rosidl writes into the installed
``share/<pkg>/msg/<Type>.json`` (the hash rclpy reports for a publisher).
"""

from __future__ import annotations

import json
import os
import re
from functools import lru_cache
from pathlib import Path

SEPARATOR = "=" * 80
"""The line rosbag2 puts between the definitions of a type and its dependencies."""

# the field types of a .msg text: the first word of a line, with an optional array suffix
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_PRIMITIVES = frozenset(("bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16",
                         "uint16", "int32", "uint32", "int64", "uint64", "string"))


class DefinitionNotFound(LookupError):
    """No installed interface file for a type; the message names the type and where it looked."""


def share_dirs(package: str) -> list[Path]:
    """Where ``share/<package>`` may be: every ament prefix, then the package's source
    directory in this checkout (for ``tss_msgs`` before an install)."""
    dirs = [Path(p) / "share" / package for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    for parent in Path(__file__).resolve().parents:
        for cand in (parent / "src" / package, parent / package):
            if (cand / "package.xml").is_file():
                dirs.append(cand)
                return dirs
    return dirs


def normalize(name: str, package: str = "") -> str:
    """``pkg/Type``, ``pkg/msg/Type`` or ``Type`` (in ``package``) as ``pkg/msg/Type``."""
    parts = name.split("/")
    if len(parts) == 1:
        parts = [package, parts[0]]
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or not all(parts):
        raise DefinitionNotFound(f"message type name {name!r} is not pkg/msg/Type")
    return "/".join(parts)


def _interface_file(msgtype: str, suffix: str) -> Path:
    pkg, kind, name = normalize(msgtype).split("/")
    tried = [d / kind / f"{name}{suffix}" for d in share_dirs(pkg)]
    for f in tried:
        if f.is_file():
            return f
    raise DefinitionNotFound(f"no installed {name}{suffix} for {msgtype} (looked in "
                             f"{', '.join(str(f.parent) for f in tried) or 'no ament prefix'})")


@lru_cache(maxsize=None)
def msg_text(msgtype: str) -> str:
    """The installed ``.msg`` text of ``pkg/msg/Type``, verbatim."""
    return _interface_file(msgtype, ".msg").read_text()


def dependencies(text: str, package: str) -> list[str]:
    """The non-primitive field types of a ``.msg`` text as written (``Type`` made
    ``package/Type``), sorted and each once: the order rosbag2 visits them in."""
    found = set()
    for m in _FIELD_TYPE.finditer(text):
        t = m.group(1)
        if t not in _PRIMITIVES:
            found.add(t if "/" in t else f"{package}/{t}")
    return sorted(found)


@lru_cache(maxsize=None)
def message_definition(msgtype: str) -> str:
    """The full ``ros2msg`` schema text of ``pkg/msg/Type`` as rosbag2 writes it.

    Raises
    ------
    DefinitionNotFound
        A type (or one it depends on) has no installed ``.msg`` file.
    """
    seen: set[str] = set()

    def full(name: str, depth: int) -> str:
        if depth <= 0:
            raise DefinitionNotFound(f"definition of {msgtype} nests too deeply")
        text = msg_text(name)
        out = text
        for dep in dependencies(text, name.split("/")[0]):
            dep = normalize(dep)
            if dep not in seen:
                seen.add(dep)
                out += f"\n{SEPARATOR}\nMSG: {dep}\n" + full(dep, depth - 1)
        return out

    return full(normalize(msgtype), 50)


@lru_cache(maxsize=None)
def type_hash(msgtype: str) -> str:
    """The RIHS01 hash of ``pkg/msg/Type`` from its installed type description (``.json``)."""
    name = normalize(msgtype)
    doc = json.loads(_interface_file(name, ".json").read_text())
    for entry in doc.get("type_hashes", []):
        if entry.get("type_name") == name:
            return entry["hash_string"]
    raise DefinitionNotFound(f"the type description of {name} holds no hash of it")

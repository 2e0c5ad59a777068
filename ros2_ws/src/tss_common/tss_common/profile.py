"""The sampled deployment profile and its CSV file: the one reader
(:func:`read_profile_table`, wrapped by :func:`read_profile_csv` and by the dynamics for
``deployment.kind: profile``) and the one writer (:func:`write_profile_csv`).

CSV format: lines starting with ``# `` hold
``key: value`` metadata (objective, cost, final_state_error_m, scenario, ...), then the
header line

    t_s,length_m,velocity_m_s,acceleration_m_s2,tension_n,theta_rad,theta_dot_rad_s

then one row per sample, times increasing.  ``velocity_m_s`` is the pay-out velocity
L' (positive deploys).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

PROFILE_COLUMNS = ("t_s", "length_m", "velocity_m_s", "acceleration_m_s2", "tension_n",
                   "theta_rad", "theta_dot_rad_s")
"""Header of a planner profile CSV, in order."""
COLUMNS = PROFILE_COLUMNS
HEADER = ",".join(COLUMNS)
ATTRIBUTES = ("t", "length", "velocity", "acceleration", "tension", "theta", "theta_dot")
"""The :class:`Profile` attribute of each of :data:`PROFILE_COLUMNS`, in order."""
COLUMN_OF = dict(zip(ATTRIBUTES, PROFILE_COLUMNS))
"""Profile attribute -> its column name, the one naming of a profile's columns
(``length`` -> ``length_m``): files, plans and ``ProfileLaw.columns`` alike."""
_TEXT_KEYS = {"objective", "scenario", "message", "solver_status", "solver_statuses", "created_by",
              "model"}


class ProfileFormatError(ValueError):
    """A profile CSV cannot be read (missing file or column, bad row, no rows)."""


def read_profile_table(path, required=PROFILE_COLUMNS) -> tuple[dict, dict]:
    """Read a profile CSV into text metadata and columns: the one parser of the format
    (:func:`read_profile_csv` and the dynamics' ``ProfileLaw.read_csv`` wrap it).

    Format: lines starting with ``#`` are comments, ``# key: value`` ones before the
    header become metadata; then the header (the names of :data:`PROFILE_COLUMNS`, in
    any order) and one row per sample, SI units.

    Parameters
    ----------
    path : str or Path
    required : sequence of str
        Columns the file must have.

    Returns
    -------
    (dict, dict)
        The metadata as text ``{key: value}``, and the columns ``{name: ndarray}``.

    Raises
    ------
    ProfileFormatError
        Missing file, missing column, a row of the wrong width, a non-numeric value or
        no rows, with the file and line in the message.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ProfileFormatError(f"cannot read deployment profile {path}: {exc.strerror}") from None
    metadata, body = {}, []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            item = stripped[1:].strip()
            if ":" in item and not body:
                key, value = item.split(":", 1)
                metadata[key.strip()] = value.strip()
            continue
        body.append((lineno, line))
    if not body:
        raise ProfileFormatError(f"{path}: no header line and no rows; not a profile CSV")
    head_no, head = body[0]
    header = [h.strip() for h in next(csv.reader(io.StringIO(head)))]
    for need in required:
        if need not in header:
            raise ProfileFormatError(f"{path}:{head_no}: header lacks column {need!r} "
                                  f"(expected {','.join(PROFILE_COLUMNS)})")
    rows = []
    for lineno, line in body[1:]:
        cells = next(csv.reader(io.StringIO(line)))
        if len(cells) != len(header):
            raise ProfileFormatError(f"{path}:{lineno}: {len(cells)} values for {len(header)} columns")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            raise ProfileFormatError(f"{path}:{lineno}: not a number in {line.strip()!r}") from None
    if not rows:
        raise ProfileFormatError(f"{path}: the profile has a header but no rows")
    data = np.array(rows)
    return metadata, {name: data[:, j] for j, name in enumerate(header)}


@dataclass
class Profile:
    """A deployment profile sampled in time.

    Attributes
    ----------
    t : ndarray
        Sample times from 0 [s].
    length : ndarray
        Tether length L [m].
    velocity : ndarray
        Pay-out velocity L' [m/s].
    acceleration : ndarray
        L'' [m/s^2].
    tension : ndarray
        Tether tension T [N].
    theta : ndarray
        In-plane angle from the local vertical [rad].
    theta_dot : ndarray
        theta' [rad/s].
    metadata : dict
        ``key: value`` pairs written as ``# key: value`` comment lines.
    """

    t: np.ndarray
    length: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    tension: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    metadata: dict = field(default_factory=dict)

    def __post_init__(self):
        arrays = [np.asarray(getattr(self, a), dtype=float) for a in ATTRIBUTES]
        n = arrays[0].size
        if any(a.ndim != 1 or a.size != n for a in arrays):
            raise ValueError("every profile column must be a 1-D array of the same length")
        if n == 0:
            raise ValueError("a profile needs at least one sample")
        if np.any(np.diff(arrays[0]) <= 0):
            raise ValueError("profile times must increase strictly")
        for name, a in zip(ATTRIBUTES, arrays):
            setattr(self, name, a)

    def __len__(self) -> int:
        return self.t.size

    def columns(self) -> np.ndarray:
        """The samples as an array of shape (n, 7) in :data:`COLUMNS` order."""
        return np.column_stack([getattr(self, a) for a in ATTRIBUTES])

    def velocity_at(self, t: np.ndarray) -> np.ndarray:
        """Pay-out velocity linearly interpolated at times ``t`` [s] -> [m/s]."""
        return np.interp(t, self.t, self.velocity)


def sample_times(duration_s: float, rate_hz: float) -> np.ndarray:
    """Times ``0, 1/f, 2/f, ...`` up to and including ``duration_s`` [s]."""
    n = int(math.floor(duration_s * rate_hz + 1e-9))
    t = np.arange(n + 1) / rate_hz
    if duration_s - t[-1] > 1e-9 * max(1.0, duration_s):
        t = np.append(t, duration_s)
    else:
        t[-1] = duration_s
    return t


def profile_metrics(profile: Profile) -> dict:
    """Figures of physics.md §7 for a profile (compare with its table).

    Returns
    -------
    dict
        ``peak_swing_m`` (max |L sin theta|), ``peak_angle_deg`` (max |theta|),
        ``start_velocity_m_s``, ``tension_min_n``, ``tension_max_n``,
        ``final_tension_n``, ``peak_acceleration_m_s2`` (max |L''|).
    """
    p = profile
    return {
        "peak_swing_m": float(np.max(np.abs(p.length * np.sin(p.theta)))),
        "peak_angle_deg": float(np.degrees(np.max(np.abs(p.theta)))),
        "start_velocity_m_s": float(p.velocity[0]),
        "tension_min_n": float(np.min(p.tension)),
        "tension_max_n": float(np.max(p.tension)),
        "final_tension_n": float(p.tension[-1]),
        "peak_acceleration_m_s2": float(np.max(np.abs(p.acceleration))),
    }


def _text(value) -> str:
    if isinstance(value, float):
        return repr(value)
    return " ".join(str(value).split())


def write_profile_csv(path, result_or_profile, digits: int = 12) -> Path:
    """Write a profile (or a :class:`~tss_planner.planner.PlanResult`'s) as CSV.

    Parameters
    ----------
    path : str or Path
        Output file; parent folders are created.
    result_or_profile : Profile or PlanResult
        A result contributes its summary to the metadata.
    digits : int
        Significant digits of the samples (17 keeps every double exactly).

    Returns
    -------
    Path
        The file written.
    """
    profile = getattr(result_or_profile, "profile", result_or_profile)
    if not isinstance(profile, Profile):
        raise ValueError("there is no profile to write (the plan failed or the object is not "
                         "a Profile)")
    meta = dict(profile.metadata)
    meta_of = getattr(result_or_profile, "metadata", None)
    if callable(meta_of):
        meta.update(meta_of())
    lines = [f"# {k}: {_text(v)}" for k, v in meta.items()]
    lines.append(HEADER)
    for row in profile.columns():
        lines.append(",".join(f"{v:.{digits}g}" for v in row))
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    return out


def _parse_value(key: str, text: str):
    if key in _TEXT_KEYS:
        return text
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def read_profile_csv(path) -> Profile:
    """Read a profile CSV written by :func:`write_profile_csv` (the parser is
    :func:`read_profile_table`; every column is required).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Profile
        Metadata values are numbers or booleans where they parse as such (text keys
        such as ``objective`` and ``scenario`` stay strings).

    Raises
    ------
    ValueError
        If the file is missing, lacks a column, has rows of the wrong width,
        non-numeric entries, no rows or times that do not increase.
    """
    meta, columns = read_profile_table(path, COLUMNS)
    try:
        return Profile(*(columns[name] for name in COLUMNS),
                       metadata={k: _parse_value(k, v) for k, v in meta.items()})
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None

"""Node parameters declared with a ParameterDescriptor, so ``ros2 param describe``
says what each one is: a description with its SI unit, its range where it has one,
and whether it is read-only.

Every parameter of the project's nodes is read once, when the node starts, so they
are declared read-only unless a caller says otherwise: setting one on a running node
is refused instead of silently doing nothing.
"""

from __future__ import annotations

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException

INT64_MAX = 2**63 - 1


def descriptor(name: str, default, description: str, *, unit: str = "", low=None, high=None,
               read_only: bool = True) -> ParameterDescriptor:
    """The descriptor of parameter ``name``.

    Parameters
    ----------
    default : bool, int, float or str
        The default value (its type selects the kind of range).
    description : str
        What the parameter does; ``unit`` is appended as `` [unit]``.
    unit : str
        SI unit of a physical quantity (``m``, ``s``, ``m/s``, ``N``, ``Hz``, ``bytes``).
    low, high : int or float, optional
        Inclusive bounds; one given alone leaves the other side open.
    read_only : bool
        The node reads the value at start only.
    """
    if not description:
        raise ValueError(f"parameter {name} needs a description")
    d = ParameterDescriptor(name=name, description=f"{description} [{unit}]" if unit else description,
                            read_only=read_only)
    if low is not None or high is not None:
        if isinstance(default, bool) or not isinstance(default, (int, float)):
            raise ValueError(f"parameter {name}: a range needs a numeric default")
        if isinstance(default, int):
            d.integer_range = [IntegerRange(from_value=int(-INT64_MAX if low is None else low),
                                            to_value=int(INT64_MAX if high is None else high), step=0)]
        else:
            d.floating_point_range = [FloatingPointRange(
                from_value=float("-inf") if low is None else float(low),
                to_value=float("inf") if high is None else float(high), step=0.0)]
    return d


def declare(node, name: str, default, description: str, **kw):
    """Declare ``name`` on ``node`` with its :func:`descriptor`; returns its value.

    Raises
    ------
    ValueError
        A value given for it is outside its range (one sentence naming the range).
    """
    d = descriptor(name, default, description, **kw)
    try:
        return node.declare_parameter(name, default, d).value
    except InvalidParameterValueException:
        rng = (d.integer_range or d.floating_point_range)[0]
        raise ValueError(f"parameter {name} must lie in [{rng.from_value}, {rng.to_value}] "
                         f"({d.description})") from None

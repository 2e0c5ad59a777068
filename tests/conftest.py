"""Fixtures of the integration tests: a private ROS domain per test, node processes,
and an rclpy context of the test's own."""

from __future__ import annotations

import pytest

from rosproc import NodeProcess


def pytest_collection_modifyitems(config, items):
    """Modules marked ``long_module`` first, each kept whole and in order: ``./tss test``
    hands whole modules to its workers (``--dist loadfile``) in collection order, so a
    long module collected last would run alone at the end of the suite."""
    items.sort(key=lambda item: item.get_closest_marker("long_module") is None)


@pytest.fixture
def ros_domain():
    """A ROS_DOMAIN_ID no other test on this machine holds (domain_coordinator)."""
    import domain_coordinator

    with domain_coordinator.domain_id() as did:
        yield int(did)


@pytest.fixture(scope="module")
def module_domain():
    """A free ROS_DOMAIN_ID shared by the tests of one module (one mission bag each)."""
    import domain_coordinator

    with domain_coordinator.domain_id() as did:
        yield int(did)


@pytest.fixture
def start_node(tmp_path, ros_domain):
    procs = []

    def start(module: str, name: str, **params) -> NodeProcess:
        p = NodeProcess(module, params, ros_domain, tmp_path / f"{name}.log")
        procs.append(p)
        return p

    yield start
    for p in procs:
        p.stop()


@pytest.fixture
def ros_context(ros_domain):
    """An rclpy context of its own on the test's domain."""
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_domain)
    yield ctx
    ctx.try_shutdown()

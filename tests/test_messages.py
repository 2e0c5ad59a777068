"""The project's interfaces import after set-up and carry the documented fields."""

from tss_msgs.msg import DeploymentProfile, SatelliteState, TetherState, WinchCommand
from tss_msgs.srv import PlanDeployment


def test_messages_have_the_documented_fields():
    expected = {
        TetherState: ["header", "model", "deployed_length", "deployment_velocity", "distance",
                      "in_plane_angle", "in_plane_angle_rate", "out_of_plane_angle", "node_positions",
                      "node_velocities",
                      "node_arc_length", "axial_force", "tension_master", "tension_subsatellite",
                      "slack_elements"],
        SatelliteState: ["header", "name", "pose", "twist"],
        WinchCommand: ["header", "velocity", "acceleration", "control_period", "velocities", "accelerations"],
        DeploymentProfile: ["header", "objective", "time", "length", "velocity", "acceleration",
                            "tension", "in_plane_angle", "in_plane_rate", "cost", "final_state_error"],
        PlanDeployment.Request: ["initial_length", "final_length", "duration", "tension_min",
                                 "tension_max", "objective", "collocation_points", "from_state",
                                 "initial_velocity", "initial_angle", "initial_angle_rate",
                                 "start_time", "strict"],
        PlanDeployment.Response: ["success", "message", "profile", "cost", "final_state_error",
                                  "solve_time", "iterations", "solver_status",
                                  "collocation_points"],
    }
    for cls, fields in expected.items():
        assert list(cls.get_fields_and_field_types()) == fields, cls.__name__


def test_every_interface_field_is_documented():
    """Each field line of a .msg/.srv file has a comment above it (units, frame)."""
    from pathlib import Path
    root = Path(__file__).resolve().parent.parent / "ros2_ws" / "src" / "tss_msgs"
    files = sorted(root.glob("msg/*.msg")) + sorted(root.glob("srv/*.srv"))
    assert len(files) == 5
    for f in files:
        prev = ""
        for line in f.read_text().splitlines():
            s = line.strip()
            if s and not s.startswith("#") and s != "---":
                assert prev.startswith("#"), f"{f.name}: field '{s}' has no comment"
            if s:
                prev = s

"""Start the nodes of one scenario run on a full ROS 2 install, with the same parameters ``run_scenario`` uses
(crane_bringup.stack), plus the recorder:

    ros2 launch crane_bringup scenario_run.launch.py scenario:=demo run:=zvd record:=true

Then plan and execute the move yourself (``ros2 service call /crane/plan_move ...``, ``ros2 action send_goal
/crane/execute_move ...``) or use ``ros2 run crane_bringup run_scenario`` which does all of it.
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from crane_bringup import stack
from crane_bringup.scenario import load_scenario


def nodes_for(scenario: str, run: str, record: bool, output: str) -> list:
    """The launch_ros Node actions of ``run`` in ``scenario`` (the first run when ``run`` is empty)."""
    sc = load_scenario(scenario)
    spec = next((r for r in sc.runs if r.name == run), None) if run else sc.runs[0]
    if spec is None:
        raise ValueError(f"run:={run}: not in {sc.name} (runs: {', '.join(r.name for r in sc.runs)})")
    actions = [
        Node(package="crane_sim", executable="sim_node", namespace="crane", parameters=[stack.sim_params(spec)],
             output="screen"),
        Node(package="crane_planner", executable="planner_node", namespace="crane",
             parameters=[stack.planner_params(spec)], output="screen"),
        Node(package="crane_controller", executable="controller_node", namespace="crane",
             parameters=[stack.controller_params(spec)], output="screen"),
    ]
    if spec.estimator != "none":
        actions.append(Node(package="crane_estimator", executable="estimator_node", namespace="crane",
                            parameters=[stack.estimator_params(spec)], output="screen"))
    if record:
        actions.append(Node(package="crane_bringup", executable="record",
                            parameters=[stack.recorder_params(spec, output or f"bags/{sc.name}/{spec.name}")],
                            output="screen"))
    return actions


def _setup(context, *args, **kwargs):
    return nodes_for(LaunchConfiguration("scenario").perform(context), LaunchConfiguration("run").perform(context),
                     LaunchConfiguration("record").perform(context).lower() == "true",
                     LaunchConfiguration("output").perform(context))


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument("scenario", default_value="demo", description="scenario name or file"),
        DeclareLaunchArgument("run", default_value="", description="run name ('' = the first run)"),
        DeclareLaunchArgument("record", default_value="false", description="also start the recorder"),
        DeclareLaunchArgument("output", default_value="", description="bag directory ('' = bags/<scenario>/<run>)"),
        OpaqueFunction(function=_setup),
    ])

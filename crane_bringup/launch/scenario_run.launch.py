"""Start the nodes of one scenario run on a full ROS 2 install, with the same parameters ``run_scenario`` uses
(crane_bringup.launch_plan, from crane_bringup.stack), plus the recorder:

    ros2 launch crane_bringup scenario_run.launch.py scenario:=demo run:=zvd record:=true
    ros2 launch crane_bringup scenario_run.launch.py scenario:=operator_hoang run:=zvd record:=true

For a planned run, plan and execute the move yourself (``ros2 service call /crane/plan_move ...``, ``ros2 action
send_goal /crane/execute_move ...``) or use ``ros2 run crane_bringup run_scenario`` which does all of it. An
operator session needs nothing more: the controller plays its script (written beside the bag) in lockstep.
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from crane_bringup.launch_plan import processes


def nodes_for(scenario: str, run: str, record: bool, output: str, modbus_port: int = 5020) -> list:
    """The launch_ros Node actions of ``run`` in ``scenario`` (the first run when ``run`` is empty)."""
    return [Node(package=p.package, executable=p.executable, namespace="crane", parameters=[p.params],
                 output="screen") for p in processes(scenario, run, record, output, modbus_port)]


def _setup(context, *args, **kwargs):
    return nodes_for(LaunchConfiguration("scenario").perform(context), LaunchConfiguration("run").perform(context),
                     LaunchConfiguration("record").perform(context).lower() == "true",
                     LaunchConfiguration("output").perform(context),
                     int(LaunchConfiguration("modbus_port").perform(context)))


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument("scenario", default_value="demo", description="scenario name or file"),
        DeclareLaunchArgument("run", default_value="", description="run name ('' = the first run)"),
        DeclareLaunchArgument("record", default_value="false", description="also start the recorder"),
        DeclareLaunchArgument("output", default_value="", description="bag directory ('' = bags/<scenario>/<run>)"),
        DeclareLaunchArgument("modbus_port", default_value="5020",
                              description="plant: modbus runs: vfd_sim's Modbus TCP port on 127.0.0.1"),
        OpaqueFunction(function=_setup),
    ])
